"""What the DEM step tolerance buys in an encounter of a large cluster (``bench tolerance``).

The largest cluster of a run's last snapshot meets an A monomer placed as the Monte Carlo places
it (SPEC §4: offset (x, y), upstream at −sign(y)(5R_i + R_j)). The encounter is integrated to
a fixed strain at each tolerance (``max_strain``: it ends as a timeout there, so every run
stops at the same strain and the states can be compared), and the table gives the accepted and
rejected steps, the wall time and the deviation of the final positions from those of the
tightest tolerance: largest and rms over the particles, and of the cluster's shape after the
best rigid superposition (Kabsch).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def superposed_deviation(p, q) -> np.ndarray:
    """Per-particle distance between two point sets after the rigid motion of p that best
    superposes it on q (least squares, Kabsch; reflections excluded)."""
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    if p.shape != q.shape or p.ndim != 2 or p.shape[1] != 3:
        raise ValueError("p, q: need two (n, 3) arrays of the same shape")
    p0, q0 = p - p.mean(0), q - q.mean(0)
    u, _, vt = np.linalg.svd(p0.T @ q0)
    d = np.sign(np.linalg.det(u @ vt))
    rot = u @ np.diag([1.0, 1.0, d]) @ vt
    return np.linalg.norm(p0 @ rot - q0, axis=1)


def largest_cluster(run: str):
    """(positions in radii relative to the centre of mass, types 0/1, params, id, size) of the
    largest cluster in the last snapshot of a run directory (its results, or its checkpoint when
    that is newer, as `heteroagg plot` reads it)."""
    from pathlib import Path

    import polars as pl

    from heteroagg import PhysicalParams
    from heteroagg.cli import _latest_result

    res = _latest_result(Path(run))
    pa = res.particles
    if pa.height == 0:
        raise ValueError(f"{run}: no cluster snapshots")
    last = pa.filter(pl.col("snapshot") == pa["snapshot"].max())
    cid = last.group_by("id").len().sort(["len", "id"], descending=[True, False])["id"][0]
    c = last.filter(pl.col("id") == cid).sort("index")
    x = c.select("x", "y", "z").to_numpy()
    params = PhysicalParams.from_dict(res.params)
    return x - x.mean(0), c["type"].to_numpy(), params, int(cid), c.height


def bench_tolerance(run: str, tolerances: Sequence[float] = (2.5e-5, 1e-4, 4e-4, 1.6e-3),
                    offset: tuple[float, float] = (2.0, 3.0), strain: float = 20.0) -> dict:
    """Steps, wall time and deviation from the tightest tolerance (radii) of one encounter of
    the largest cluster of ``run`` with an A monomer at ``offset`` (radii), to ``strain``."""
    from heteroagg.encounter import DemOptions, simulate_encounter

    if len(tolerances) < 2:
        raise ValueError("tolerances: need at least two")
    x, types, params, cid, size = largest_cluster(run)
    a = params.radius
    r_out = float(np.max(np.linalg.norm(x, axis=1))) + 1.0
    ox, oy = (float(v) for v in offset)
    if oy == 0.0:
        raise ValueError("offset: y must not be 0 (the monomer would not be carried past)")
    xj = np.array([[ox, oy, -np.sign(oy) * (5.0 * r_out + 1.0)]])
    ti = ["A" if t == 0 else "B" for t in types]
    runs = {}
    for tol in sorted(float(t) for t in tolerances):
        opts = DemOptions(tol=tol, max_strain=strain, max_wall_s=float("inf"))
        runs[tol] = simulate_encounter(x * a, xj * a, ti, ["A"], params, opts)
    ref_tol = min(runs)
    ref = runs[ref_tol]
    print(f"{run}: cluster {cid} (P = {size}, R_outer = {r_out:.2f} a) + A monomer at "
          f"({ox:g}, {oy:g}) a, to γ̇t = {strain:g}; deviations from tol = {ref_tol:g}")
    print("| tol (a) | outcome | steps | rejected | wall (s) | max dev (a) | rms dev (a) "
          "| shape max dev (a) |\n|---:|---|---:|---:|---:|---:|---:|---:|")
    rows = []
    for tol, r in runs.items():
        pos = np.vstack([r.positions_i, r.positions_j]) / a
        pref = np.vstack([ref.positions_i, ref.positions_j]) / a
        dev = np.linalg.norm(pos - pref, axis=1)
        shape = superposed_deviation(r.positions_i / a, ref.positions_i / a)
        row = {"tol": tol, "outcome": r.outcome, "steps": r.steps, "rejected": r.rejected,
               "wall_s": r.wall_s, "max_dev": float(dev.max()),
               "rms_dev": float(np.sqrt(np.mean(dev ** 2))), "shape_max_dev": float(shape.max())}
        rows.append(row)
        print(f"| {tol:.3g} | {r.outcome} | {r.steps} | {r.rejected} | {r.wall_s:.1f} | "
              f"{row['max_dev']:.2e} | {row['rms_dev']:.2e} | {row['shape_max_dev']:.2e} |")
    return {"run": str(run), "cluster": cid, "size": size, "rows": rows}


def add_tolerance_parser(sub) -> None:
    p = sub.add_parser("tolerance", help="steps and accuracy of a large-cluster encounter "
                                         "against the DEM step tolerance")
    p.add_argument("run", help="run directory (checkpoint or results)")
    p.add_argument("--tolerances", type=float, nargs="+", default=[2.5e-5, 1e-4, 4e-4, 1.6e-3])
    p.add_argument("--offset", type=float, nargs=2, default=[2.0, 3.0], metavar=("X", "Y"))
    p.add_argument("--strain", type=float, default=20.0)
    p.set_defaults(func=lambda a: bench_tolerance(a.run, a.tolerances, tuple(a.offset),
                                                  a.strain))
