"""Benchmarks: ``python -m heteroagg.bench <subcommand>``.

Subcommands
-----------
hydro
    One full :func:`heteroagg.hydro.velocities` call (assembly + solve, shear + forces) on
    seeded compact random clusters of N = 2 … 200 spheres, against the bare dense algebra the
    solver formulation needs on matrices of the same sizes; prints a Markdown table.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import sys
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


def _median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def bench_hydro(sizes, repeats, parallel=True, seed=1):
    """Rows (N, lubricated pairs, t_call, t_dense, ratio) and peak RSS (MiB) after the run."""
    rows = []
    for n in sizes:
        x = compact_cluster(n, seed=seed)
        rng = np.random.default_rng(seed + n)
        f = rng.normal(size=(n, 3))
        hydro.velocities(x, forces=f, shear_rate=1.0, parallel=parallel)  # warm-up (tables)
        t_call = _median_time(
            lambda x=x, f=f: hydro.velocities(x, forces=f, shear_rate=1.0, parallel=parallel),
            repeats,
        )
        t_dense = statistics.median(
            _core.hydro_time_dense_algebra(n, parallel) for _ in range(repeats)
        )
        d = np.linalg.norm(x[:, None] - x[None], axis=-1)[np.triu_indices(n, 1)]
        rows.append((n, float(d.min()) - 2.0 if n > 1 else float("nan"), t_call, t_dense))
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
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python -m heteroagg.bench",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("hydro", help="Stokesian-dynamics velocities vs bare dense algebra")
    p.add_argument("--sizes", default="2,10,50,100,200", help="comma-separated N values")
    p.add_argument("--repeats", type=int, default=5, help="calls per size (median reported)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--sequential", action="store_true", help="parallel = False")
    p.set_defaults(func=_cmd_hydro)
    args = parser.parse_args(argv)
    if getattr(args, "repeats", 1) < 1:
        parser.error("--repeats must be >= 1")
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
