"""SD-DEM Monte Carlo: encounter cost by cluster size, one long realization, parallel
efficiency (``bench population``)."""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np

#: Size classes of an encounter by P_i + P_j (inclusive bounds).
SIZE_CLASSES = ((2, 2), (3, 5), (6, 10), (11, 20), (21, 50), (51, None))


def _load() -> float | None:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else None


def encounter_cost_by_size(events) -> list[dict]:
    """Per size class of P_i + P_j: count, median and mean engine time per encounter (s:
    :func:`heteroagg.analysis.engine_seconds`, the CPU time where recorded) and encounters per
    hour (3600 / median), from the events table of an SD-DEM run."""
    import polars as pl

    from heteroagg.analysis import engine_seconds

    ev = events.with_columns((pl.col("size_i") + pl.col("size_j")).alias("p_sum"),
                             pl.Series("engine_s", engine_seconds(events)))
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
        w = sel["engine_s"].to_numpy()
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
