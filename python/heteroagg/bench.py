"""Benchmarks: ``python -m heteroagg.bench <subcommand>``.

Subcommands: ``hydro`` (SD velocities vs the bare dense algebra), ``mc`` (ballistic MC
events per second), ``sweep`` (local pool vs serial, Dask overhead), ``analysis`` (structure
analysis), ``efficiency`` (one efficiency map on 1 and 2 threads, implicit vs explicit
DEM), ``population`` (SD-DEM Monte Carlo: encounter cost by cluster size, one long
realization, parallel efficiency). Subcommands register through
``add_<name>_parser(subparsers)`` functions
(see ``SUBCOMMANDS``).
Timings on a shared machine are noisy: medians of repeats are reported.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from heteroagg import _core, hydro


def bench_mc(n_particles: int = 1000, strain_end: float = 1e4, repeats: int = 5,
             x_a: float = 0.5) -> dict:
    """Ballistic Monte Carlo throughput: encounters per second of one realization (median over
    ``repeats`` seeds, including the conversion of the tables to polars), and the wall time of
    2 realizations on 1 and on 2 threads (after one warm-up run)."""
    from heteroagg.simulation import SimulationConfig, run_realizations

    # Engine throughput: the snapshots keep a token dart analysis (its cost at real settings is
    # in docs/figures.md).
    cfg = SimulationConfig(x_a=x_a, n_particles=n_particles, strain_end=strain_end,
                           encounter_model="ballistic", surface_orientations=1,
                           surface_darts=100)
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


# ---- sweep ------------------------------------------------------------------------------------
def _sweep_configs(n_runs: int, n_particles: int, strain_end: float, snapshot_every: int):
    from heteroagg.config import SimulationConfig

    return [
        SimulationConfig(
            x_a=0.5,
            n_particles=n_particles,
            seed=seed,
            strain_end=strain_end,
            snapshot_every=snapshot_every,
            encounter_model="ballistic",
            surface_orientations=1,
            surface_darts=100,
        )
        for seed in range(1, n_runs + 1)
    ]


def _serial(configs, out: Path) -> float:
    """Run the configs one after another in this process (same work as a sweep worker)."""
    from heteroagg.config import PhysicalParams
    from heteroagg.sweep import run_one

    params = PhysicalParams().to_dict()
    t0 = time.perf_counter()
    for cfg in configs:
        run_one(cfg.to_dict(), params, str(out))
    return time.perf_counter() - t0


def _timed_sweep(configs, out: Path, **kw) -> float:
    from heteroagg.sweep import run_sweep

    t0 = time.perf_counter()
    run_sweep(configs, out, **kw)
    return time.perf_counter() - t0


def bench_sweep(
    n_runs: int = 8,
    workers: int = 2,
    n_particles: int = 4000,
    strain_end: float = 2e4,
    snapshot_every: int = 2000,
    repeats: int = 3,
    dask: bool = True,
) -> list[dict]:
    """Sweep throughput: `n_runs` short ballistic runs serially, on the local process pool
    (`workers` processes; cold = including pool start-up, warm = pool already running) and the
    per-run scheduling overhead of the warm pool and of a Dask LocalCluster (`workers` worker
    processes, one thread each) on trivial runs.

    Parallel efficiency = T_serial / (workers · T_pool). Overhead per run =
    (workers · T_executor − T_serial) / n_runs for runs of negligible cost, i.e. the worker time
    an executor spends beyond doing the same work in-process. Returns one dict per row (times
    in seconds, medians over `repeats`).
    """
    from heteroagg.sweep import default_executor

    configs = _sweep_configs(n_runs, n_particles, strain_end, snapshot_every)
    trivial = _sweep_configs(n_runs, 20, 1.0, 100)  # no encounters: cost is all overhead
    tmp = Path(tempfile.mkdtemp(prefix="heteroagg-bench-"))

    def fresh(name: str) -> Path:
        d = tmp / name
        shutil.rmtree(d, ignore_errors=True)
        return d

    times: dict[str, list[float]] = {
        k: []
        for k in ("serial", "cold", "warm", "t_serial", "t_pool", "t_dask")
        + ("cpu_serial", "cpu_cold", "cpu_warm")
    }
    try:
        _serial(configs[:1], fresh("warmup"))  # imports, page cache
        with default_executor(workers) as pool:
            _timed_sweep(trivial, fresh("warmup"), executor=pool)  # start the workers
            for _ in range(repeats):
                times["serial"].append(_serial(configs, fresh("serial")))
                times["cold"].append(
                    _timed_sweep(configs, fresh("cold"), max_workers=workers)
                )
                times["warm"].append(_timed_sweep(configs, fresh("warm"), executor=pool))
                for name in ("serial", "cold", "warm"):
                    times[f"cpu_{name}"].append(_engine_cpu(tmp / name))
                times["t_serial"].append(_serial(trivial, fresh("t_serial")))
                times["t_pool"].append(_timed_sweep(trivial, fresh("t_pool"), executor=pool))
        if dask:
            from dask.distributed import Client, LocalCluster

            with (
                LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                ) as cluster,
                Client(cluster) as client,
            ):
                ex = client.get_executor()
                _timed_sweep(trivial, fresh("warmup"), executor=ex)
                for _ in range(repeats):
                    times["t_dask"].append(_timed_sweep(trivial, fresh("t_dask"), executor=ex))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    med = {k: statistics.median(v) for k, v in times.items() if v}
    rows = [
        {"case": f"{n_runs} ballistic runs (N0={n_particles}), serial", "seconds": med["serial"],
         "engine_cpu": med["cpu_serial"], "efficiency": None},
        {"case": f"same, pool of {workers} (cold: incl. start-up)", "seconds": med["cold"],
         "engine_cpu": med["cpu_cold"], "efficiency": med["serial"] / (workers * med["cold"])},
        {"case": f"same, pool of {workers} (warm)", "seconds": med["warm"],
         "engine_cpu": med["cpu_warm"], "efficiency": med["serial"] / (workers * med["warm"])},
        {"case": f"overhead per run, local pool ({n_runs} trivial runs)",
         "seconds": (workers * med["t_pool"] - med["t_serial"]) / n_runs, "engine_cpu": None,
         "efficiency": None},
    ]
    if "t_dask" in med:
        rows.append(
            {"case": f"overhead per run, Dask LocalCluster ({workers} procs)",
             "seconds": (workers * med["t_dask"] - med["t_serial"]) / n_runs,
             "engine_cpu": None, "efficiency": None}
        )
    return rows


def _engine_cpu(out: Path) -> float:
    """Σ engine CPU seconds of the runs of a sweep directory (from the manifests)."""
    return sum(
        json.loads(p.read_text())["cpu_seconds"] for p in (out / "_runs").glob("*.json")
    )


def _format_rows(rows: list[dict]) -> str:
    lines = [
        "| case | median wall (s) | engine CPU (s) | parallel efficiency |",
        "|---|---:|---:|---:|",
    ]
    for r in rows:
        eff = "" if r["efficiency"] is None else f"{r['efficiency']:.2f}"
        cpu = "" if r["engine_cpu"] is None else f"{r['engine_cpu']:.2f}"
        lines.append(f"| {r['case']} | {r['seconds']:.3f} | {cpu} | {eff} |")
    return "\n".join(lines)


def add_sweep_parser(sub) -> None:
    p = sub.add_parser("sweep", help="sweep throughput: local pool vs serial, Dask overhead")
    p.add_argument("--runs", type=int, default=8)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--n-particles", type=int, default=4000)
    p.add_argument("--strain-end", type=float, default=2e4)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--no-dask", action="store_true", help="skip the Dask LocalCluster rows")
    p.set_defaults(func=_run_sweep)


def _run_sweep(args) -> dict:
    for name in ("runs", "workers", "n_particles", "repeats"):
        if getattr(args, name) < 1:
            raise ValueError(f"--{name.replace('_', '-')}: must be ≥ 1")
    rows = bench_sweep(
        n_runs=args.runs,
        workers=args.workers,
        n_particles=args.n_particles,
        strain_end=args.strain_end,
        repeats=args.repeats,
        dask=not args.no_dask,
    )
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    print(_format_rows(rows), file=sys.stderr)
    return {"benchmark": "sweep", "cores": os.cpu_count(), "load_average_1min": load,
            "rows": rows}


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


def bench_snapshots(n_particles: int = 200, strain_end: float = 2e4, orientations: int = 20,
                    darts: int = 4000, repeats: int = 3) -> dict:
    """Snapshot-analysis overhead of the MC engine (SPEC §7): wall time of a ballistic run with
    snapshots every 100 encounters minus that of the same run without snapshots, per snapshot
    (medians over ``repeats``), with the mean number and size of the snapshot clusters."""
    from heteroagg.simulation import Simulation, SimulationConfig

    def run(**kw):
        cfg = SimulationConfig(x_a=0.5, n_particles=n_particles, seed=1, strain_end=strain_end,
                               encounter_model="ballistic", **kw)
        t0 = time.perf_counter()
        r = Simulation(cfg).run()
        return time.perf_counter() - t0, r

    base = statistics.median(run(snapshot_every=10**12)[0] for _ in range(repeats))
    walls, r = [], None
    for _ in range(repeats):
        w, r = run(surface_orientations=orientations, surface_darts=darts)
        walls.append(w)
    c = r.clusters
    n_snap = max(c["snapshot"].n_unique(), 1)
    wall = statistics.median(walls)
    return {
        "n_particles": n_particles, "strain_end": strain_end, "orientations": orientations,
        "darts": darts, "snapshots": n_snap, "clusters_per_snapshot": c.height / n_snap,
        "mean_cluster_size": float(c["size"].mean()) if c.height else 0.0,
        "run_without_snapshots_s": base, "run_with_snapshots_s": wall,
        "seconds_per_snapshot": (wall - base) / n_snap,
    }


def add_snapshots_parser(sub) -> None:
    p = sub.add_parser("snapshots", help="snapshot structure-analysis overhead of the MC")
    p.add_argument("--n-particles", type=int, default=200)
    p.add_argument("--strain-end", type=float, default=2e4)
    p.add_argument("--orientations", type=int, default=20)
    p.add_argument("--darts", type=int, default=4000)
    p.add_argument("--repeats", type=int, default=3)
    p.set_defaults(func=lambda a: bench_snapshots(a.n_particles, a.strain_end, a.orientations,
                                                  a.darts, a.repeats))
# ---- population (SD-DEM Monte Carlo) ----------------------------------------------------------
#: Size classes of an encounter by P_i + P_j (inclusive bounds).
SIZE_CLASSES = ((2, 2), (3, 5), (6, 10), (11, 20), (21, 50), (51, None))


def _load() -> float | None:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else None


def encounter_cost_by_size(events) -> list[dict]:
    """Per size class of P_i + P_j: count, median and mean wall time per encounter (s) and
    encounters per hour (3600 / median), from the events table of an SD-DEM run."""
    import polars as pl

    ev = events.with_columns((pl.col("size_i") + pl.col("size_j")).alias("p_sum"))
    rows = []
    for lo, hi in SIZE_CLASSES:
        sel = ev.filter(pl.col("p_sum") >= lo)
        if hi is not None:
            sel = sel.filter(pl.col("p_sum") <= hi)
        label = f"{lo}" if hi == lo else (f"{lo}–{hi}" if hi is not None else f"> {lo - 1}")
        if sel.height == 0:
            rows.append({"class": label, "count": 0, "median_s": None, "mean_s": None,
                         "per_hour_median": None, "aggregated_fraction": None})
            continue
        w = sel["wall_time"].to_numpy()
        med = float(np.median(w))
        rows.append({"class": label, "count": sel.height, "median_s": med,
                     "mean_s": float(w.mean()),
                     "per_hour_median": 3600.0 / med if med > 0 else None,
                     "aggregated_fraction": float((sel["outcome"] == "aggregated").mean())})
    return rows


def _plateau(ts, events=None) -> dict:
    """Growth of ⟨P⟩ over the first and the last third of the strain reached: d⟨P⟩/d(γ̇t); the
    plateau onset (:func:`heteroagg.analysis.plateau_onset`, rate ≤ 0.1 of its peak for the rest
    of the run) and, with the events table, the engine wall time spent up to it."""
    from heteroagg.analysis import plateau_onset

    s = ts["strain"].to_numpy()
    p = ts["mean_size"].to_numpy()
    if len(s) < 6:
        return {"early_slope": None, "late_slope": None, "levelled_off": None,
                "plateau_onset_strain": None, "wall_s_to_plateau": None}
    n = len(s) // 3
    early = float(np.polyfit(s[:n], p[:n], 1)[0])
    late = float(np.polyfit(s[-n:], p[-n:], 1)[0])
    onset = plateau_onset(ts)
    wall = None
    if onset is not None and events is not None and events.height:
        sel = events["strain"].to_numpy() <= onset
        wall = float(events["wall_time"].to_numpy()[sel].sum())
    return {"early_slope": early, "late_slope": late,
            "levelled_off": bool(late < 0.1 * early),
            "plateau_onset_strain": onset, "wall_s_to_plateau": wall}


def bench_population(n_particles: int = 200, x_a: float = 0.85, budget_s: float = 720.0,
                     seed: int = 1, strain_end: float = 2e4, checkpoint: str | None = None,
                     parallel_particles: int = 60, parallel_encounters: int = 150,
                     skip_long: bool = False) -> dict:
    """SD-DEM population benchmarks (SPEC §6):

    (b) one realization (``n_particles``, ``x_a``, default shear rate) run for at most
    ``budget_s`` of wall time toward ``strain_end`` with a checkpoint (continue with
    ``Simulation.resume``); reports the strain, encounters and ⟨P⟩ reached, the ⟨P⟩ growth over
    the first and last third, and a linear extrapolation of the wall time to ``strain_end`` from
    the wall time per unit strain of the last third;
    (a) encounter cost by size class (P_i + P_j) from that run's events table;
    (c) 2 realizations (``parallel_particles``, ``parallel_encounters`` encounters each) on 1 and
    on 2 threads: parallel efficiency t₁ / (2 t₂). The 1-minute load average is recorded next to
    every figure.
    """
    from heteroagg.simulation import Simulation, SimulationConfig, run_realizations

    out: dict = {"cpu_count": os.cpu_count()}
    if not skip_long:
        cfg = SimulationConfig(x_a=x_a, n_particles=n_particles, seed=seed,
                               strain_end=strain_end, wall_time_limit=budget_s,
                               checkpoint_every=60.0)
        ck = checkpoint or os.path.join(tempfile.gettempdir(), f"pop_bench_{x_a}_{seed}.ckpt")
        load0 = _load()
        t0 = time.perf_counter()
        res = Simulation(cfg).run(checkpoint=ck, resume=True)
        wall = time.perf_counter() - t0
        ts = res.timeseries
        ev = res.events
        strain = float(ev["strain"][-1]) if ev.height else 0.0
        wt = ev["wall_time"].to_numpy()
        cum = np.cumsum(wt)
        es = ev["strain"].to_numpy()
        n3 = max(1, len(es) // 3)
        ds = es[-1] - es[-n3] if len(es) > n3 else 0.0
        wall_per_strain = float(wt[-n3:].sum() / ds) if ds > 0 else None
        out["realization"] = {
            "x_a": x_a, "n_particles": n_particles, "seed": seed, "budget_s": budget_s,
            "wall_s": wall, "engine_wall_s_sum": float(cum[-1]) if len(cum) else 0.0,
            "stop_reason": res.stop_reason, "strain": strain, "encounters": ev.height,
            "aggregated": int((ev["outcome"] == "aggregated").sum()),
            "timeouts": int((ev["outcome"] == "timeout").sum()),
            "mean_size": float(ts["mean_size"][-1]),
            "n_aggregates": int(ts["n_aggregates"][-1]),
            "checkpoint": ck, "load_start": load0, "load_end": _load(),
            "wall_s_per_unit_strain_last_third": wall_per_strain,
            "extrapolated_wall_s_to_strain_end": (
                None if wall_per_strain is None
                else float(cum[-1] + wall_per_strain * max(strain_end - strain, 0.0))),
            **_plateau(ts, ev),
        }
        out["by_size"] = encounter_cost_by_size(ev)
    pcfg = SimulationConfig(x_a=x_a, n_particles=parallel_particles,
                            max_encounters=parallel_encounters)
    walls = {}
    for threads in (1, 2):
        load = _load()
        t0 = time.perf_counter()
        run_realizations(pcfg, [11, 12], threads=threads)
        walls[threads] = {"wall_s": time.perf_counter() - t0, "load": load}
    out["parallel"] = {
        "n_particles": parallel_particles, "encounters": parallel_encounters, "x_a": x_a,
        "two_realizations": walls,
        "parallel_efficiency": walls[1]["wall_s"] / (2 * walls[2]["wall_s"]),
    }
    return out


def add_population_parser(sub) -> None:
    p = sub.add_parser("population", help="SD-DEM Monte Carlo: cost by size, long run, parallel")
    p.add_argument("--n-particles", type=int, default=200)
    p.add_argument("--x-a", type=float, default=0.85)
    p.add_argument("--budget", type=float, default=720.0, help="wall seconds of the long run")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--strain-end", type=float, default=2e4)
    p.add_argument("--checkpoint", default=None)
    p.add_argument("--parallel-particles", type=int, default=60)
    p.add_argument("--parallel-encounters", type=int, default=150)
    p.add_argument("--skip-long", action="store_true")
    p.set_defaults(func=lambda a: bench_population(
        a.n_particles, a.x_a, a.budget, a.seed, a.strain_end, a.checkpoint,
        a.parallel_particles, a.parallel_encounters, a.skip_long))


#: Subcommand registrars; other benchmarks add theirs here.
SUBCOMMANDS = [add_hydro_parser, add_hydro_threads_parser, add_mc_parser, add_sweep_parser,
               add_analysis_parser, add_efficiency_parser, add_snapshots_parser,
               add_population_parser]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m heteroagg.bench")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in SUBCOMMANDS:
        add(sub)
    args = parser.parse_args(argv)
    result = args.func(args)
    if result is not None:
        print(json.dumps(result, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
