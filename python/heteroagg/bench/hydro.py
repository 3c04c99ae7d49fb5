"""Hydrodynamics: SD velocities against the bare dense algebra, faer threads (``bench hydro``,
``bench hydro-threads``)."""

from __future__ import annotations

import resource
import statistics
import time

import numpy as np

from heteroagg import _core, hydro


def compact_cluster(n, seed=0, min_gap=1e-3, max_gap=0.3):
    """Seeded compact random cluster of ``n`` unit spheres (positions in radii).

    Spheres are added one at a time next to a random existing sphere at a gap drawn
    log-uniformly in [min_gap, max_gap]; of 8 trial positions the one closest to the centroid
    that overlaps nothing (centre distance >= 2 + min_gap) is kept, so the cluster is compact
    with many near-contact pairs.
    """
    rng = np.random.default_rng(seed)
    pos = np.zeros((1, 3))
    while len(pos) < n:
        centroid = pos.mean(axis=0)
        best, best_d = None, np.inf
        for _ in range(8):
            base = pos[rng.integers(len(pos))]
            v = rng.normal(size=3)
            v /= np.linalg.norm(v)
            gap = np.exp(rng.uniform(np.log(min_gap), np.log(max_gap)))
            c = base + (2.0 + gap) * v
            if np.min(np.linalg.norm(pos - c, axis=1)) < 2.0 + min_gap * 0.999:
                continue
            d = np.linalg.norm(c - centroid)
            if d < best_d:
                best, best_d = c, d
        if best is not None:
            pos = np.vstack([pos, best])
    return pos


def bench_hydro(sizes, repeats, parallel=True, seed=1):
    """Rows (N, smallest gap, t_call, t_dense) and peak RSS (MiB) after the run.

    The full call and the bare dense algebra are timed alternately (call, floor, call, ...), so
    that the drift of a shared machine's speed affects both medians alike."""
    rows = []
    for n in sizes:
        x = compact_cluster(n, seed=seed)
        rng = np.random.default_rng(seed + n)
        f = rng.normal(size=(n, 3))
        hydro.velocities(x, forces=f, shear_rate=1.0, parallel=parallel)  # warm-up (tables)
        calls, dense = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            hydro.velocities(x, forces=f, shear_rate=1.0, parallel=parallel)
            calls.append(time.perf_counter() - t0)
            dense.append(_core.hydro_time_dense_algebra(n, parallel))
        d = np.linalg.norm(x[:, None] - x[None], axis=-1)[np.triu_indices(n, 1)]
        rows.append((n, float(d.min()) - 2.0 if n > 1 else float("nan"),
                     statistics.median(calls), statistics.median(dense)))
    peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return rows, peak_mib


def _cmd_hydro(args):
    sizes = [int(s) for s in args.sizes.split(",")]
    rows, peak = bench_hydro(sizes, args.repeats, parallel=not args.sequential, seed=args.seed)
    mode = "sequential" if args.sequential else "parallel"
    print(f"### heteroagg.hydro.velocities ({mode}, median of {args.repeats} calls)\n")
    print("| N | min gap (a) | full call (ms) | bare dense algebra (ms) | ratio |")
    print("|---:|---:|---:|---:|---:|")
    for n, gap, tc, td in rows:
        print(f"| {n} | {gap:.1e} | {1e3 * tc:.2f} | {1e3 * td:.2f} | {tc / td:.2f} |")
    print(f"\nPeak RSS after the run (N up to {max(sizes)}): {peak:.0f} MiB")
    return None


def bench_dense_threads(sizes, repeats, threads=2):
    """Rows (N, sequential s, threaded s): the bare dense algebra of one solve with faer
    sequential and with ``threads`` threads forced (the solver itself uses threads only from
    ``PARALLEL_MIN_SPHERES`` spheres), timed alternately; medians."""
    rows = []
    for n in sizes:
        _core.hydro_time_dense_algebra(n, threads=1)  # warm-up
        seq, par = [], []
        for _ in range(repeats):
            seq.append(_core.hydro_time_dense_algebra(n, threads=1))
            par.append(_core.hydro_time_dense_algebra(n, threads=threads))
        rows.append((n, statistics.median(seq), statistics.median(par)))
    return rows


def _cmd_hydro_threads(args):
    sizes = [int(s) for s in args.sizes.split(",")]
    rows = bench_dense_threads(sizes, args.repeats, args.threads)
    print(f"### Threads inside one solve: bare dense algebra, median of {args.repeats}\n")
    print(f"| N | sequential (ms) | {args.threads} threads (ms) | speed-up |")
    print("|---:|---:|---:|---:|")
    for n, ts, tp in rows:
        print(f"| {n} | {1e3 * ts:.2f} | {1e3 * tp:.2f} | {ts / tp:.2f} |")
    return None


def add_hydro_threads_parser(sub) -> None:
    p = sub.add_parser("hydro-threads",
                       help="dense algebra of one solve: sequential against forced threads")
    p.add_argument("--sizes", default="40,60,80,100,150,200", help="comma-separated N values")
    p.add_argument("--repeats", type=int, default=9, help="timings per size (median)")
    p.add_argument("--threads", type=int, default=2)
    p.set_defaults(func=_cmd_hydro_threads)


def add_hydro_parser(sub) -> None:
    p = sub.add_parser("hydro", help="Stokesian-dynamics velocities vs bare dense algebra")
    p.add_argument("--sizes", default="2,10,50,100,200", help="comma-separated N values")
    p.add_argument("--repeats", type=int, default=5, help="calls per size (median reported)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--sequential", action="store_true", help="parallel = False")
    p.set_defaults(func=_cmd_hydro)
