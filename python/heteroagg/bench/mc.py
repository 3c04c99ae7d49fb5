"""Ballistic Monte Carlo throughput: events per second (``bench mc``)."""

from __future__ import annotations

import statistics
import time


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
