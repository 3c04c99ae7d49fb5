"""Cluster structure analysis timings (``bench analysis``)."""

from __future__ import annotations

import os
import time

import numpy as np


def random_aggregate(n: int, seed: int, x_b: float = 0.3, bond: float = 0.9999):
    """Random aggregate of ``n`` unit spheres (radius 1) grown by attaching each new sphere to a
    random member at centre distance 2·bond without overlapping the others; B fraction ``x_b``."""
    rng = np.random.default_rng(seed)
    pos = np.zeros((n, 3))
    k = 1
    while k < n:
        d = rng.normal(size=3)
        c = pos[rng.integers(k)] + 2.0 * bond * d / np.linalg.norm(d)
        if np.all(np.linalg.norm(pos[:k] - c, axis=1) >= 2.0 * bond * 0.9999):
            pos[k] = c
            k += 1
    return pos, (rng.random(n) < x_b).astype(np.int64)


def _median_time(fn, repeats: int) -> tuple[float, float]:
    """Median wall time and median process CPU time (all threads) of ``fn`` in seconds; on a
    loaded machine CPU time / threads is the better estimate of the idle-machine wall time."""
    wall, cpu = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return float(np.median(wall)), float(np.median(cpu))


def bench_analysis(args) -> list[tuple[str, tuple[float, float], str]]:
    import polars as pl

    from heteroagg import analysis as an

    rows = []
    pos, t = random_aggregate(100, 1)
    o, d = args.orientations, args.darts
    for method in ("paper", "accessible"):
        phi = an.surface_composition(pos, t, 1.0, method, o, d, 0)  # warm-up
        s = _median_time(lambda m=method: an.surface_composition(pos, t, 1.0, m, o, d, 0), 5)
        rows.append((f"surface_composition {method}, P=100, {o}x{d:g}", s, f"phi_A={phi:.3f}"))
    pos2, t2 = random_aggregate(200, 2)
    reps = 50
    s = _median_time(lambda: an.coordination_numbers(pos2, t2, 1.0), reps)
    rows.append(("coordination_numbers, P=200", s, ""))
    s = _median_time(lambda: an.three_particle_angles(pos2, t2, 1.0), reps)
    rows.append(("three_particle_angles, P=200", s, ""))
    big, tb = random_aggregate(20_000, 3)
    s = _median_time(lambda: an.coordination_numbers(big, tb, 1.0), 3)
    rows.append(("coordination_numbers, P=20000", s, "O(N) cell list"))
    n_cl = args.clusters
    frames = []
    for c in range(n_cl):
        p, ty = random_aggregate(100, 10 + c)
        cols = {"snapshot": 0, "aggregate": c, "type": ty}
        frames.append(pl.DataFrame(cols | {"x": p[:, 0], "y": p[:, 1], "z": p[:, 2]}))
    df = pl.concat(frames)
    s = _median_time(lambda: an.analyse_clusters(df, 1.0, orientations=o, darts=d), 1)
    note = f"{s[0] / n_cl:.3f} s/cluster wall"
    rows.append((f"analyse_clusters {n_cl} x P=100 (paper phi)", s, note))
    return rows


def add_analysis_parser(sub) -> None:
    p = sub.add_parser("analysis", help="cluster structure analysis (SPEC §7)")
    p.add_argument("--orientations", type=int, default=100)
    p.add_argument("--darts", type=int, default=100_000)
    p.add_argument("--clusters", type=int, default=8, help="clusters in the batch timing")
    p.add_argument("--threads", type=int, default=None, help="RAYON_NUM_THREADS (default: all)")
    p.set_defaults(func=_run_analysis)


def _run_analysis(args) -> None:
    if args.threads is not None:
        if args.threads < 1:
            raise SystemExit("--threads must be >= 1")
        os.environ["RAYON_NUM_THREADS"] = str(args.threads)  # read when the pool starts
    rows = bench_analysis(args)
    threads = os.environ.get("RAYON_NUM_THREADS", f"all ({os.cpu_count()} cpus)")
    print(f"threads: {threads}")
    print(f"{'benchmark':<52} {'wall [s]':>10} {'cpu [s]':>10}  note")
    for name, (wall, cpu), note in rows:
        print(f"{name:<52} {wall:>10.4g} {cpu:>10.4g}  {note}")
