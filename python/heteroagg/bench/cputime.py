"""Does the CPU time of the encounters measure a run's time on a dedicated core (``bench
cpu-time``)?

The same short SD-DEM realization (same seed: the same encounters and steps) runs twice on one
core: alone, and with a busy process pinned to that core. Alone, its summed CPU time should equal
its summed wall time; shared, the wall time roughly doubles while the CPU time should stay that
of the run alone (up to what the other process costs it in caches).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time


def _spin(stop) -> None:
    while not stop.is_set():
        for _ in range(100_000):
            pass


def _timed_run(cfg) -> dict:
    from heteroagg.simulation import Simulation

    t0 = time.perf_counter()
    res = Simulation(cfg).run()
    wall_call = time.perf_counter() - t0
    ev = res.events
    return {"encounters": ev.height, "steps": int(ev["steps"].sum()),
            "wall_s": float(ev["wall_time"].sum()), "cpu_s": float(ev["cpu_time"].sum()),
            "call_s": wall_call}


def bench_cpu_time(n_particles: int = 60, encounters: int = 200, x_a: float = 0.85,
                   seed: int = 11, core: int | None = None, repeats: int = 3) -> dict:
    """Σ wall_time and Σ cpu_time of one realization (``n_particles``, ``encounters``) on one core,
    alone and shared with a busy process, alternately ``repeats`` times each after one warm-up
    run (medians); ``core`` (default: the first this process may use)."""
    import statistics

    from heteroagg.simulation import SimulationConfig

    if not hasattr(os, "sched_setaffinity"):
        raise RuntimeError("bench cpu-time needs os.sched_setaffinity (Linux)")
    before = os.sched_getaffinity(0)
    core = min(before) if core is None else core
    cfg = SimulationConfig(x_a=x_a, n_particles=n_particles, seed=seed,
                           max_encounters=encounters, strain_end=1e6)
    os.sched_setaffinity(0, {core})
    runs: dict[str, list[dict]] = {"alone": [], "shared": []}
    try:
        _timed_run(cfg)  # warm-up: first-touch of the solver's buffers, imports
        ctx = mp.get_context("spawn")
        for _ in range(repeats):
            runs["alone"].append(_timed_run(cfg))
            stop = ctx.Event()
            spinner = ctx.Process(target=_spin, args=(stop,), daemon=True)
            spinner.start()
            os.sched_setaffinity(spinner.pid, {core})
            try:
                time.sleep(0.2)
                runs["shared"].append(_timed_run(cfg))
            finally:
                stop.set()
                spinner.join(5)
                if spinner.is_alive():
                    spinner.terminate()
    finally:
        os.sched_setaffinity(0, before)
    med = {k: {f: statistics.median(r[f] for r in v) for f in ("wall_s", "cpu_s", "call_s")}
           | {"encounters": v[0]["encounters"], "steps": v[0]["steps"]}
           for k, v in runs.items()}
    if any(r["steps"] != runs["alone"][0]["steps"] for v in runs.values() for r in v):
        raise RuntimeError("the runs differ (they should all be the same realization)")
    alone, shared = med["alone"], med["shared"]
    out = {"core": core, "repeats": repeats, "alone": alone, "shared": shared, "runs": runs,
           "alone_cpu_over_wall": alone["cpu_s"] / alone["wall_s"],
           "shared_wall_over_alone_wall": shared["wall_s"] / alone["wall_s"],
           "shared_cpu_over_alone_cpu": shared["cpu_s"] / alone["cpu_s"]}
    print(f"one realization (N0 = {n_particles}, x_A = {x_a:g}, seed {seed}, {alone['encounters']} "
          f"encounters, {alone['steps']} steps) on core {core}, medians of {repeats}")
    print("| core | Σ wall_time (s) | Σ cpu_time (s) | cpu / wall |\n|---|---:|---:|---:|")
    for name, r in (("alone", alone), ("shared with a busy process", shared)):
        print(f"| {name} | {r['wall_s']:.2f} | {r['cpu_s']:.2f} | {r['cpu_s'] / r['wall_s']:.3f} |")
    print(f"shared / alone: wall {out['shared_wall_over_alone_wall']:.3f}, "
          f"CPU {out['shared_cpu_over_alone_cpu']:.3f}")
    return out


def add_cpu_time_parser(sub) -> None:
    p = sub.add_parser("cpu-time", help="the encounters' CPU time against their wall time, on a "
                                        "core alone and shared with a busy process")
    p.add_argument("--n-particles", type=int, default=60)
    p.add_argument("--encounters", type=int, default=200)
    p.add_argument("--seed", type=int, default=11)
    p.add_argument("--core", type=int, default=None)
    p.add_argument("--repeats", type=int, default=3)
    p.set_defaults(func=lambda a: bench_cpu_time(a.n_particles, a.encounters, seed=a.seed,
                                                 core=a.core, repeats=a.repeats))
