"""Benchmarks: ``python -m heteroagg.bench <subcommand>``.

Subcommands register through ``add_<name>_parser(subparsers)`` functions (see ``SUBCOMMANDS``):
``mc`` (ballistic Monte Carlo throughput), ``hydro`` (one SD velocities call against the bare
dense algebra), ``efficiency`` (one efficiency map on 1 and 2 threads, implicit vs explicit DEM).
Timings on a shared machine are noisy: medians of repeats are reported.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import sys
import time
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from heteroagg import _core, hydro


def bench_mc(n_particles: int = 1000, strain_end: float = 1e4, repeats: int = 5,
             x_a: float = 0.5) -> dict:
    """Ballistic Monte Carlo throughput: encounters per second of one realization (median over
    ``repeats`` seeds, including the conversion of the tables to polars), and the wall time of
    2 realizations on 1 and on 2 threads (after one warm-up run)."""
    from heteroagg.simulation import SimulationConfig, run_realizations

    cfg = SimulationConfig(x_a=x_a, n_particles=n_particles, strain_end=strain_end,
                           encounter_model="ballistic")
    run_realizations(cfg, [12345], threads=1)  # warm-up
    rates, events = [], []
    for seed in range(repeats):
        t0 = time.perf_counter()
        (r,) = run_realizations(cfg, [seed], threads=1)
        dt = time.perf_counter() - t0
        rates.append(r.events.height / dt)
        events.append(r.events.height)
    # engine alone (no table conversion): one McEngine advanced to the end
    from heteroagg import _core
    from heteroagg.simulation import _core_config, _default_params, _params_to_dict

    engine_rates = []
    for seed in range(repeats):
        core = _core_config(cfg.replace(seed=seed), _params_to_dict(_default_params()))
        eng = _core.McEngine(core)
        t0 = time.perf_counter()
        eng.advance(2**62)
        dt = time.perf_counter() - t0
        engine_rates.append(eng.progress()["encounters"] / dt)
    walls = {}
    for threads in (1, 2):
        samples = []
        for k in range(repeats):
            t0 = time.perf_counter()
            run_realizations(cfg, [100 + 2 * k, 101 + 2 * k], threads=threads)
            samples.append(time.perf_counter() - t0)
        walls[threads] = statistics.median(samples)
    return {
        "model": "ballistic",
        "n_particles": n_particles,
        "strain_end": strain_end,
        "median_events": statistics.median(events),
        "events_per_second_median": statistics.median(rates),
        "engine_events_per_second_median": statistics.median(engine_rates),
        "two_realizations_wall_s": {"1_thread": walls[1], "2_threads": walls[2]},
        "parallel_efficiency": walls[1] / (2 * walls[2]),
    }


def add_mc_parser(sub) -> None:
    p = sub.add_parser("mc", help="ballistic Monte Carlo events per second")
    p.add_argument("--n-particles", type=int, default=1000)
    p.add_argument("--strain-end", type=float, default=1e4)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--x-a", type=float, default=0.5)
    p.set_defaults(func=lambda a: bench_mc(a.n_particles, a.strain_end, a.repeats, a.x_a))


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


def add_hydro_parser(sub) -> None:
    p = sub.add_parser("hydro", help="Stokesian-dynamics velocities vs bare dense algebra")
    p.add_argument("--sizes", default="2,10,50,100,200", help="comma-separated N values")
    p.add_argument("--repeats", type=int, default=5, help="calls per size (median reported)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--sequential", action="store_true", help="parallel = False")
    p.set_defaults(func=_cmd_hydro)


def bench_efficiency(grid: int = 20, repeats: int = 1, soft_nodes: int = 3) -> dict:
    """Wall time of one grid×grid efficiency map (SPEC §5) for like 0 mV, like 5 mV and unlike
    ±40 mV on 1 and 2 threads in the same run (median of ``repeats``), the speed-up, steps and
    time per encounter; and accepted steps of the implicit (default) against the explicit
    integrator on a softened contact (E = 3.4 MPa) for a few captured unlike starts."""
    from heteroagg.config import PhysicalParams
    from heteroagg.efficiency import efficiency_map
    from heteroagg.encounter import DemOptions, simulate_encounter

    phys = PhysicalParams()
    cases = [("like 0 mV", 0.0, 0.0), ("like 5 mV", 0.005, 0.005),
             ("unlike ±40 mV", 0.04, -0.04)]
    efficiency_map(0.04, -0.04, phys, grid=2, threads=1)  # warm-up
    rows = []
    for label, pa, pb in cases:
        walls, m = {}, None
        for threads in (1, 2):
            samples = []
            for _ in range(repeats):
                m = efficiency_map(pa, pb, phys, grid=grid, threads=threads)
                samples.append(m.wall_s)
            walls[threads] = statistics.median(samples)
        t = m.table
        rows.append({
            "case": label,
            "efficiency": m.efficiency,
            "aggregated": int((t["outcome"] == "aggregated").sum()),
            "timeouts": int((t["outcome"] == "timeout").sum()),
            "wall_1_thread_s": walls[1],
            "wall_2_threads_s": walls[2],
            "speedup": walls[1] / walls[2],
            "steps_per_encounter_mean": float(t["steps"].mean()),
            "steps_per_encounter_max": int(t["steps"].max()),
            "ms_per_encounter_mean": 1e3 * float(t["wall_s"].mean()),
        })
    soft = replace(phys, youngs_modulus=3.4e6)
    opts = DemOptions(overlap_tolerance=60e-9, closure_guard=5e-9, max_wall_s=600.0)
    a = phys.radius
    soft_rows = []
    for x, y in [(0.3, 0.6), (0.9, 0.9), (0.3, 1.2)][:soft_nodes]:
        pi, pj = np.zeros((1, 3)), np.array([[x, y, -10.0]]) * a
        out = {}
        for integ in ("implicit", "explicit"):
            r = simulate_encounter(pi, pj, "A", "B", soft, replace(opts, integrator=integ))
            gap = float(np.linalg.norm(r.positions_j[0] - r.positions_i[0]) - 2 * a)
            out[integ] = (r.outcome, r.steps, r.rejected, r.wall_s, gap)
        soft_rows.append({"node": [x, y], **{
            f"{k}_{n}": v for k, vals in out.items()
            for n, v in zip(("outcome", "steps", "rejected", "wall_s", "final_gap_m"), vals,
                            strict=True)}})
    return {"grid": grid, "maps": rows, "softened_contact_E_Pa": 3.4e6, "softened": soft_rows}


def _markdown_efficiency(res: dict) -> str:
    g = res["grid"]
    lines = [f"| case ({g}×{g}) | η | aggregated | timeouts | 1 thread (s) | 2 threads (s) "
             "| speed-up | steps/encounter (mean, max) | ms/encounter |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in res["maps"]:
        lines.append(
            f"| {r['case']} | {r['efficiency']:.3f} | {r['aggregated']} | {r['timeouts']} "
            f"| {r['wall_1_thread_s']:.2f} | {r['wall_2_threads_s']:.2f} | {r['speedup']:.2f} "
            f"| {r['steps_per_encounter_mean']:.0f}, {r['steps_per_encounter_max']} "
            f"| {r['ms_per_encounter_mean']:.1f} |")
    lines += ["", f"Softened contact (E = {res['softened_contact_E_Pa']:.1e} Pa), unlike ±40 mV:",
              "", "| node (x, y)/a | implicit steps (rejected) | implicit wall (s) "
              "| explicit steps (rejected) | explicit wall (s) | final gap impl./expl. (nm) |",
              "|---|---:|---:|---:|---:|---:|"]
    for r in res["softened"]:
        lines.append(
            f"| {r['node'][0]}, {r['node'][1]} | {r['implicit_steps']} ({r['implicit_rejected']})"
            f" | {r['implicit_wall_s']:.3f} | {r['explicit_steps']} ({r['explicit_rejected']})"
            f" | {r['explicit_wall_s']:.3f} | {1e9 * r['implicit_final_gap_m']:.3f} / "
            f"{1e9 * r['explicit_final_gap_m']:.3f} |")
    return "\n".join(lines)


def _cmd_efficiency(args) -> dict:
    res = bench_efficiency(args.grid, args.repeats, args.soft_nodes)
    print(_markdown_efficiency(res), file=sys.stderr)
    return res


def add_efficiency_parser(sub) -> None:
    p = sub.add_parser("efficiency", help="efficiency-map wall time, 1 vs 2 threads")
    p.add_argument("--grid", type=int, default=20)
    p.add_argument("--repeats", type=int, default=1, help="maps per case (median reported)")
    p.add_argument("--soft-nodes", type=int, default=3, help="softened-contact encounters")
    p.set_defaults(func=_cmd_efficiency)


#: Subcommand registrars; other benchmarks add theirs here.
SUBCOMMANDS = [add_mc_parser, add_hydro_parser, add_efficiency_parser]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m heteroagg.bench")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in SUBCOMMANDS:
        add(sub)
    args = parser.parse_args(argv)
    if getattr(args, "repeats", 1) < 1:
        parser.error("--repeats must be >= 1")
    out = args.func(args)
    if isinstance(out, dict):
        print(json.dumps(out, indent=2))
        return 0
    return int(out or 0)


if __name__ == "__main__":
    sys.exit(main())
