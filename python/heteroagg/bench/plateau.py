"""Engine time of long realizations on their way to the plateau of ⟨P⟩ (``bench plateau``).

The figure asked of a size-stabilising realization (x_A = 0.85) is the time it takes to reach
its plateau. The run knows it has reached it at the first time-series sample at which
:func:`heteroagg.analysis.plateau_reached` passes (``stop_at_plateau`` stops there), so that is
where the clock is read. Engine time is the summed CPU time of the encounters
(:func:`heteroagg.analysis.engine_seconds`): the run's time on a dedicated core, whatever
paused it or shared its core. Wall time is printed beside it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def time_at_strains(result, marks: Sequence[float]) -> list[dict]:
    """Per strain mark γ̇t (up to the strain reached): encounters and aggregation events up to
    it, ⟨P⟩ at the last sample at or before it, and the summed engine and wall seconds of the
    encounters at or before it."""
    from heteroagg.analysis import engine_seconds

    ev = result.events
    s = ev["strain"].to_numpy()
    engine = np.cumsum(engine_seconds(ev))
    wall = np.cumsum(ev["wall_time"].to_numpy())
    agg = np.cumsum(ev["outcome"].to_numpy() == "aggregated")
    ts_s = result.timeseries["strain"].to_numpy()
    size = result.timeseries["mean_size"].to_numpy()
    rows = []
    for m in marks:
        if s.size == 0 or m > s[-1] or m < ts_s[0]:
            continue
        k = int(np.searchsorted(s, m, side="right"))  # encounters with strain ≤ m
        j = int(np.searchsorted(ts_s, m, side="right")) - 1
        rows.append({"strain": float(m), "encounters": k,
                     "aggregations": int(agg[k - 1]) if k else 0,
                     "mean_size": float(size[j]),
                     "engine_s": float(engine[k - 1]) if k else 0.0,
                     "wall_s": float(wall[k - 1]) if k else 0.0})
    return rows


def plateau_reached_at(timeseries, fraction: float = 0.1, window: float | None = 1e4,
                       hold: float = 2e4) -> tuple[float, float] | None:
    """(onset, strain at which the test first passes): the first time-series sample k at which
    :func:`heteroagg.analysis.plateau_reached` of the samples up to k finds a plateau, and that
    onset; None if it passes nowhere. This is where a ``stop_at_plateau`` run with the same
    test stops."""
    from heteroagg.analysis import plateau_reached

    s = np.asarray(timeseries["strain"], dtype=float)
    # an onset lies past the centre of the first window, so no sample before hold + half a
    # window past the start can pass
    first = int(np.searchsorted(s, s[0] + hold + 0.5 * (window or 0.0)))
    for k in range(max(first, 1), s.size):
        onset = plateau_reached(timeseries[: k + 1], fraction, window, hold=hold)
        if onset is not None:
            return onset, float(s[k])
    return None


def bench_plateau(runs: Sequence[str], step: float = 1e4, fraction: float = 0.1,
                  window: float = 1e4, hold: float = 2e4) -> dict:
    """Per run directory: the engine time at every ``step`` of strain, and the plateau test
    (``fraction``, ``window``, ``hold``: the defaults of ``stop_at_plateau``) with the engine
    time to the sample where it passes, or the state reached if it has not."""
    from pathlib import Path

    import polars as pl

    from heteroagg.analysis import aggregation_budget, engine_seconds
    from heteroagg.cli import _latest_result

    out = {}
    for run in runs:
        res = _latest_result(Path(run))
        ev = res.events
        c = res.config
        end = float(ev["strain"][-1]) if ev.height else 0.0
        marks = list(np.arange(step, end, step)) + [end]
        rows = time_at_strains(res, marks)
        engine = float(engine_seconds(ev).sum())
        wall = float(ev["wall_time"].sum())
        print(f"{run}: x_A = {c.x_a:g}, N0 = {c.n_particles}, seed {c.seed}, "
              f"encounter_tolerance {c.encounter_tolerance:g}; {ev.height} encounters to "
              f"γ̇t = {end:.4g}")
        print("| γ̇t | ⟨P⟩ | encounters | aggregations | aggregations in the last window / "
              "allowed | engine time (s) | wall time (s) |")
        print("|---:|---:|---:|---:|---:|---:|---:|")
        for r in rows:
            try:  # the plateau test's allowance at this mark (analysis.aggregation_budget)
                b = aggregation_budget(res.timeseries.filter(pl.col("strain") <= r["strain"]),
                                       ev.filter(pl.col("strain") <= r["strain"]), fraction,
                                       window)
                r["recent"], r["allowed"] = b.recent, b.allowed
                budget = f"{b.recent} / {b.allowed:.2f}"
            except ValueError:  # no full window with growth yet
                r["recent"] = r["allowed"] = None
                budget = ""
            print(f"| {r['strain']:.4g} | {r['mean_size']:.3f} | {r['encounters']} | "
                  f"{r['aggregations']} | {budget} | {r['engine_s']:.0f} | {r['wall_s']:.0f} |")
        reached = plateau_reached_at(res.timeseries, fraction, window, hold)
        row: dict = {"strain": end, "engine_s": engine, "wall_s": wall, "marks": rows,
                     "stop_reason": res.stop_reason}
        if reached is None:
            print(f"plateau (rate ≤ {fraction:g} of peak over windows of {window:g}, held "
                  f"{hold:g}): not reached; engine time so far {engine:.0f} s "
                  f"({engine / 3600:.2f} h)")
            row["plateau"] = None
        else:
            onset, at = reached
            (t,) = time_at_strains(res, [at])
            print(f"plateau from γ̇t = {onset:.4g}, passed the test at γ̇t = {at:.4g} after "
                  f"{t['engine_s']:.0f} s ({t['engine_s'] / 3600:.2f} h) of engine time "
                  f"({t['wall_s']:.0f} s wall)")
            row["plateau"] = {"onset": onset, "passed_at": at, "engine_s": t["engine_s"],
                              "wall_s": t["wall_s"]}
        out[str(run)] = row
    return out


def add_plateau_parser(sub) -> None:
    p = sub.add_parser("plateau", help="engine time of long runs toward the plateau of <P> "
                                       "(table by strain, time to the plateau test's pass)")
    p.add_argument("runs", nargs="+", help="run directories (checkpoint or results)")
    p.add_argument("--step", type=float, default=1e4, help="strain between rows (default 1e4)")
    p.add_argument("--fraction", type=float, default=0.1)
    p.add_argument("--window", type=float, default=1e4)
    p.add_argument("--hold", type=float, default=2e4)
    p.set_defaults(func=_run)


def _run(args) -> None:
    """The tables are the output (no JSON dump)."""
    bench_plateau(args.runs, args.step, args.fraction, args.window, args.hold)
