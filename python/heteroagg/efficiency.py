"""Two-particle aggregation cross sections and efficiencies (SPEC §5, paper Fig. 3).

Particle α sits at the origin, β starts upstream at z = −10a on a grid of cell centres covering
x, y ∈ (0, ζ·2a) (the quadrant x > 0, y > 0). Every node is one DEM encounter
(:mod:`heteroagg.encounter`). The efficiency is the paper's eq 10,

    η = Σ_aggregated y_k ΔA / ∫_Smol y dS,   ∫_Smol y dS = (2a)³/3,

with timeouts counted as missed. Nodes run in parallel on a rayon pool inside the engine (the GIL
is released); the map is evaluated in chunks for progress reporting, and Ctrl-C stops it within
one DEM step.
Results do not depend on the number of threads.

Units: surface potentials in volts (SI); table coordinates x, y in particle radii.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import polars as pl

from heteroagg import _core
from heteroagg.encounter import DemOptions, _params, core_params

__all__ = [
    "EfficiencyMap",
    "efficiency_map",
    "efficiency_ab",
    "efficiency_curve",
    "plot_efficiency_curve",
    "read_efficiency_map",
    "evaluate_nodes",
]

SMOLUCHOWSKI_FLUX = 8.0 / 3.0  # ∫ y dS over the quarter disk of radius 2 (radii)


def _threads(threads: int | None) -> int:
    if threads is None:
        return max(1, os.cpu_count() or 1)
    if not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads: must be a positive integer, got {threads!r}")
    return int(threads)


def evaluate_nodes(
    psi_alpha: float,
    psi_beta: float,
    xs: Sequence[float],
    ys: Sequence[float],
    params=None,
    options: DemOptions | None = None,
    threads: int | None = None,
    z_start: float = -10.0,
    chunks: int = 1,
    progress: Callable[[int], None] | None = None,
) -> pl.DataFrame:
    """Run the two-sphere encounters at the nodes (x, y) (radii), β from z = z_start (radii).

    The nodes are split into ``chunks`` interleaved batches (each batch runs in parallel in the
    engine); ``progress(n_done)`` is called after each batch. Returns a polars table with x, y,
    outcome, steps, rejected, strain, contact_strain, wall_s, min_gap, final_gap (radii).
    """
    params = _params(params)
    options = options or DemOptions()
    xs = np.asarray(xs, dtype=float).ravel()
    ys = np.asarray(ys, dtype=float).ravel()
    if xs.shape != ys.shape:
        raise ValueError("xs: xs and ys must have the same length")
    for name, v in (("psi_alpha", psi_alpha), ("psi_beta", psi_beta), ("z_start", z_start)):
        if not math.isfinite(v):
            raise ValueError(f"{name}: must be finite, got {v!r}")
    if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys))):
        raise ValueError("xs: node coordinates must be finite")
    n = len(xs)
    nthreads = _threads(threads)
    chunks = max(1, min(int(chunks), max(n, 1)))
    cp = core_params(params)
    co = options._core(float(params.radius), float(params.lubrication_cutoff))
    cols: dict[str, list] = {}
    order: list[np.ndarray] = []
    done = 0
    for c in range(chunks):
        idx = np.arange(c, n, chunks)
        if idx.size == 0:
            continue
        # Longest first: starts near the flow axis (small y) are the slow, grazing ones, so the
        # pool ends a batch on short encounters (results are independent of the order).
        idx = idx[np.argsort(ys[idx], kind="stable")]
        out = _core.dem_two_sphere_nodes(
            cp,
            co,
            options.integrator,
            float(psi_alpha),
            float(psi_beta),
            xs[idx].tolist(),
            ys[idx].tolist(),
            float(z_start),
            nthreads,
        )
        for k, v in out.items():
            cols.setdefault(k, []).extend(v)
        order.append(idx)
        done += idx.size
        if progress is not None:
            progress(done)
    perm = np.concatenate(order) if order else np.zeros(0, dtype=int)
    inv = np.argsort(perm, kind="stable")
    table = pl.DataFrame(
        {
            "x": xs[perm][inv],
            "y": ys[perm][inv],
            "outcome": [cols["outcome"][i] for i in inv] if n else [],
            "steps": np.asarray(cols.get("steps", []), dtype=np.int64)[inv],
            "rejected": np.asarray(cols.get("rejected", []), dtype=np.int64)[inv],
            "strain": np.asarray(cols.get("strain", []), dtype=float)[inv],
            "contact_strain": [cols["contact_strain"][i] for i in inv] if n else [],
            "wall_s": np.asarray(cols.get("wall_s", []), dtype=float)[inv],
            "min_gap": np.asarray(cols.get("min_gap", []), dtype=float)[inv],
            "final_gap": np.asarray(cols.get("final_gap", []), dtype=float)[inv],
        },
        schema_overrides={"outcome": pl.Utf8, "contact_strain": pl.Float64},
    )
    return table


@dataclass
class EfficiencyMap:
    """An aggregation cross section (SPEC §5). ``table``: x, y (radii), outcome, steps, strain,
    wall_s, ...; ``efficiency``: eq 10; in adaptive mode also ``efficiency_error`` (estimated
    absolute error) and ``boundary`` (bisected capture-boundary points, radii)."""

    psi_alpha: float
    psi_beta: float
    grid: int
    side: float
    efficiency: float
    table: pl.DataFrame
    params: dict
    options: dict
    adaptive: bool = False
    efficiency_error: float | None = None
    boundary: pl.DataFrame | None = None
    wall_s: float = 0.0
    threads: int = 1
    version: str = field(default_factory=lambda: _core.__version__)

    @property
    def counts(self) -> dict[str, int]:
        vc = self.table["outcome"].value_counts()
        return {r["outcome"]: int(r["count"]) for r in vc.iter_rows(named=True)}

    def metadata(self) -> dict:
        return {
            "psi_alpha": self.psi_alpha,
            "psi_beta": self.psi_beta,
            "grid": self.grid,
            "side": self.side,
            "efficiency": self.efficiency,
            "efficiency_error": self.efficiency_error,
            "adaptive": self.adaptive,
            "params": self.params,
            "options": self.options,
            "wall_s": self.wall_s,
            "threads": self.threads,
            "version": self.version,
        }

    def write_parquet(self, path) -> None:
        """Write the node table with the metadata (json under key ``heteroagg``); atomic."""
        import pyarrow.parquet as pq

        path = os.fspath(path)
        tab = self.table.to_arrow()
        meta = dict(tab.schema.metadata or {})
        meta[b"heteroagg"] = json.dumps(self.metadata()).encode()
        tab = tab.replace_schema_metadata(meta)
        d = os.path.dirname(os.path.abspath(path))
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".parquet", dir=d)
        os.close(fd)
        try:
            pq.write_table(tab, tmp)
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    def plot(self, ax=None):
        """The cross section like paper Fig. 3a/b: aggregated / missed / timeout nodes in the
        (x, y) quadrant (radii), the Smoluchowski quarter circle of radius 2 drawn dotted."""
        from heteroagg._mpl import pyplot

        plt = pyplot()

        if ax is None:
            _, ax = plt.subplots(figsize=(4.2, 4.0))
        t = self.table
        style = {
            "aggregated": dict(marker="s", color="k", label="aggregated"),
            "missed": dict(marker="s", facecolor="none", edgecolor="0.6", label="missed"),
            "timeout": dict(marker="x", color="tab:red", label="timeout"),
        }
        for outcome, st in style.items():
            sub = t.filter(pl.col("outcome") == outcome)
            if sub.height:
                ax.scatter(sub["x"].to_numpy(), sub["y"].to_numpy(), s=18, **st)
        if self.boundary is not None and self.boundary.height:
            b = self.boundary.sort("x")
            ax.plot(b["x"].to_numpy(), b["y"].to_numpy(), ".", color="tab:blue", ms=3,
                    label="boundary")
        th = np.linspace(0, np.pi / 2, 200)
        ax.plot(2 * np.cos(th), 2 * np.sin(th), ":", color="k", label="Smoluchowski")
        ax.set_xlim(0, self.side)
        ax.set_ylim(0, self.side)
        ax.set_aspect("equal")
        ax.set_xlabel("x / a")
        ax.set_ylabel("y / a")
        ax.set_title(
            f"Ψα = {1e3 * self.psi_alpha:+.0f} mV, Ψβ = {1e3 * self.psi_beta:+.0f} mV,"
            f" η = {self.efficiency:.3f}"
        )
        return ax


def read_efficiency_map(path) -> EfficiencyMap:
    """Read a map written by :meth:`EfficiencyMap.write_parquet`."""
    import pyarrow.parquet as pq

    tab = pq.read_table(os.fspath(path))
    meta = json.loads((tab.schema.metadata or {})[b"heteroagg"])
    return EfficiencyMap(
        psi_alpha=meta["psi_alpha"],
        psi_beta=meta["psi_beta"],
        grid=meta["grid"],
        side=meta["side"],
        efficiency=meta["efficiency"],
        efficiency_error=meta.get("efficiency_error"),
        adaptive=meta.get("adaptive", False),
        table=pl.from_arrow(tab),
        params=meta["params"],
        options=meta["options"],
        wall_s=meta.get("wall_s", 0.0),
        threads=meta.get("threads", 1),
        version=meta["version"],
    )


def grid_efficiency(table: pl.DataFrame, cell: float) -> float:
    """Eq 10 on a grid of cell centres: Σ_aggregated y ΔA / (8/3) (radii)."""
    agg = table.filter(pl.col("outcome") == "aggregated")
    return float(agg["y"].sum()) * cell * cell / SMOLUCHOWSKI_FLUX


def _captured(outcomes) -> np.ndarray:
    return np.asarray([o == "aggregated" for o in outcomes])


def _adaptive(psi_alpha, psi_beta, params, options, threads, side, columns, scan, tol, progress):
    """Capture boundary by bisection along y on columns x_k = k·side/columns (k = 0..columns).

    Each column is scanned at ``scan`` cell-centre heights; every change between captured and
    not captured is bisected to ``tol`` (radii). The column integral ∫ y dy over the captured
    intervals is exact given the boundary points; the x integral is the trapezoid rule, whose
    error is estimated by Richardson against the rule on every second column.
    """
    xs_col = np.linspace(0.0, side, columns + 1)
    dy = side / scan
    ys_scan = (np.arange(scan) + 0.5) * dy
    X, Y = np.meshgrid(xs_col, ys_scan, indexing="ij")
    tables = []
    t0 = evaluate_nodes(psi_alpha, psi_beta, X.ravel(), Y.ravel(), params, options, threads,
                        chunks=2, progress=progress)
    tables.append(t0)
    cap = _captured(t0["outcome"].to_list()).reshape(columns + 1, scan)
    # Brackets (column, y_low(status s), y_high(status !s)).
    brackets = []
    for k in range(columns + 1):
        for j in range(scan - 1):
            if cap[k, j] != cap[k, j + 1]:
                brackets.append([k, ys_scan[j], ys_scan[j + 1], bool(cap[k, j])])
    while brackets and (brackets[0][2] - brackets[0][1]) > tol:
        xm = np.array([xs_col[b[0]] for b in brackets])
        ym = np.array([0.5 * (b[1] + b[2]) for b in brackets])
        t = evaluate_nodes(psi_alpha, psi_beta, xm, ym, params, options, threads,
                           progress=progress)
        tables.append(t)
        c = _captured(t["outcome"].to_list())
        for b, cm, y in zip(brackets, c, ym, strict=False):
            if cm == b[3]:
                b[1] = y
            else:
                b[2] = y
    bnd = {k: [] for k in range(columns + 1)}
    for b in brackets:
        bnd[b[0]].append((0.5 * (b[1] + b[2]), b[3]))
    # Column integrals I(x) = ∫ y dy over the captured set.
    integ = np.zeros(columns + 1)
    for k in range(columns + 1):
        edges = [0.0] + [y for y, _ in sorted(bnd[k])] + [side]
        status = [bool(cap[k, 0])]
        for _ in bnd[k]:
            status.append(not status[-1])
        for (lo, hi), s in zip(zip(edges[:-1], edges[1:], strict=False), status, strict=False):
            if s:
                integ[k] += 0.5 * (hi * hi - lo * lo)
    h = side / columns
    trap = h * (integ.sum() - 0.5 * (integ[0] + integ[-1]))
    if columns % 2 == 0:
        ic = integ[::2]
        trap2 = 2 * h * (ic.sum() - 0.5 * (ic[0] + ic[-1]))
        quad_err = abs(trap - trap2) / 3.0
    else:
        quad_err = float("nan")
    bis_err = sum(y * (tol / 2) for k in bnd for y, _ in bnd[k]) * h
    eta = trap / SMOLUCHOWSKI_FLUX
    err = (quad_err + bis_err) / SMOLUCHOWSKI_FLUX
    boundary = pl.DataFrame(
        {
            "x": [xs_col[k] for k in bnd for _ in bnd[k]],
            "y": [y for k in bnd for y, _ in bnd[k]],
        },
        schema={"x": pl.Float64, "y": pl.Float64},
    )
    return eta, err, pl.concat(tables), boundary


def efficiency_map(
    psi_alpha: float,
    psi_beta: float,
    params=None,
    grid: int = 20,
    threads: int | None = None,
    adaptive: bool = False,
    options: DemOptions | None = None,
    zeta: float = 1.2,
    progress: Callable[[int, int], None] | None = None,
    chunks: int = 4,
    adaptive_columns: int = 16,
    adaptive_tol: float = 1e-3,
) -> EfficiencyMap:
    """Aggregation cross section and efficiency of a pair α, β (SPEC §5, paper eq 10).

    Parameters
    ----------
    psi_alpha, psi_beta : surface potentials of α (at the origin) and β (started at z = −10a), V.
    params : :class:`heteroagg.PhysicalParams` (SI); default Table 1. Its psi_a/psi_b are not used.
    grid : nodes per side; the cell centres cover x, y ∈ (0, ζ·2a).
    threads : rayon threads (default: all cores). Results do not depend on it.
    adaptive : if True, locate the capture boundary by bisection along y on ``adaptive_columns``
        + 1 columns (``grid`` scan heights each) to ``adaptive_tol`` radii, integrate eq 10 over
        the captured intervals and report ``efficiency_error`` (bisection + Richardson estimate
        of the x quadrature).
    options : :class:`heteroagg.encounter.DemOptions`.
    progress : ``progress(done, total)`` callback between chunks.

    Returns :class:`EfficiencyMap`.
    """
    import time

    params = _params(params)
    if not isinstance(grid, (int, np.integer)) or grid < 1:
        raise ValueError(f"grid: must be a positive integer, got {grid!r}")
    if not (math.isfinite(zeta) and zeta > 0):
        raise ValueError(f"zeta: must be finite and > 0, got {zeta!r}")
    options = options or DemOptions()
    nthreads = _threads(threads)
    side = 2.0 * zeta
    t_start = time.perf_counter()
    if adaptive:
        def prog(done):
            if progress is not None:
                progress(done, -1)  # the total is not known in advance

        eta, err, table, boundary = _adaptive(
            psi_alpha, psi_beta, params, options, nthreads, side, int(adaptive_columns),
            int(grid), float(adaptive_tol), prog,
        )
    else:
        cell = side / grid
        c = (np.arange(grid) + 0.5) * cell
        X, Y = np.meshgrid(c, c, indexing="xy")
        total = grid * grid
        table = evaluate_nodes(
            psi_alpha, psi_beta, X.ravel(), Y.ravel(), params, options, nthreads,
            chunks=chunks,
            progress=None if progress is None else (lambda d: progress(d, total)),
        )
        eta, err, boundary = grid_efficiency(table, cell), None, None
    from dataclasses import asdict, is_dataclass

    pdict = asdict(params) if is_dataclass(params) else dict(core_params(params))
    return EfficiencyMap(
        psi_alpha=float(psi_alpha),
        psi_beta=float(psi_beta),
        grid=int(grid),
        side=side,
        efficiency=float(eta),
        table=table,
        params={k: (float(v) if isinstance(v, (int, float)) else v) for k, v in pdict.items()},
        options=options.to_dict(),
        adaptive=bool(adaptive),
        efficiency_error=err,
        boundary=boundary,
        wall_s=time.perf_counter() - t_start,
        threads=nthreads,
    )


def efficiency_ab(params=None, grid: int = 20, zeta: float = 1.2,
                  threads: int | None = None) -> float:
    """η_AB, the aggregation efficiency (eq 10) of the unlike pair of a population: the
    ``grid`` × ``grid`` :func:`efficiency_map` of Ψ_A = ``params.psi_a`` against
    Ψ_B = ``params.psi_b`` (:class:`heteroagg.PhysicalParams`, SI; default Table 1) over the
    offsets of the Monte Carlo's disk of radius ζ·2a. It sets the initial monomer decay of
    eq 12. Dimensionless; ~1–3 s on 2 cores at the default grid."""
    params = _params(params)
    return efficiency_map(params.psi_a, params.psi_b, params, grid=grid, threads=threads,
                          zeta=zeta).efficiency


def efficiency_curve(
    psis: Sequence[float],
    like: bool = True,
    params=None,
    grid: int = 20,
    threads: int | None = None,
    options: DemOptions | None = None,
    adaptive: bool = False,
) -> pl.DataFrame:
    """η against |Ψ| (paper Fig. 3c). Like pairs: Ψα = Ψβ = Ψ; unlike: Ψα = +|Ψ|, Ψβ = −|Ψ|.

    ``psis`` in V. Returns a polars table psi, psi_alpha, psi_beta, efficiency, aggregated
    (node count), timeouts, wall_s; plot it with :func:`plot_efficiency_curve`.
    """
    rows = []
    for p in psis:
        p = abs(float(p))
        pa, pb = (p, p) if like else (p, -p)
        m = efficiency_map(pa, pb, params, grid=grid, threads=threads, options=options,
                           adaptive=adaptive)
        c = m.counts
        rows.append(
            {
                "psi": p,
                "psi_alpha": pa,
                "psi_beta": pb,
                "like": bool(like),
                "efficiency": m.efficiency,
                "aggregated": c.get("aggregated", 0),
                "timeouts": c.get("timeout", 0),
                "wall_s": m.wall_s,
            }
        )
    return pl.DataFrame(rows)


def plot_efficiency_curve(curves: pl.DataFrame | Sequence[pl.DataFrame], ax=None):
    """Plot η against |Ψ| in mV (paper Fig. 3c) for one or more :func:`efficiency_curve` tables."""
    from heteroagg._mpl import pyplot

    plt = pyplot()

    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 3.5))
    if isinstance(curves, pl.DataFrame):
        curves = [curves]
    for df in curves:
        like = bool(df["like"][0]) if df.height else True
        ax.plot(1e3 * df["psi"].to_numpy(), df["efficiency"].to_numpy(), "o-",
                label="like" if like else "unlike")
    ax.set_xlabel("|Ψ| / mV")
    ax.set_ylabel("η")
    ax.legend()
    return ax
