"""``bench plateau``: engine time at strain marks and to the plateau test's first pass."""

import heteroagg as ha
import numpy as np
import polars as pl
import pytest
from heteroagg.bench.plateau import bench_plateau, plateau_reached_at, time_at_strains


def _result(ts, ev):
    return type("R", (), {"timeseries": ts, "events": ev})()


def test_time_at_strains_sums_the_encounters_up_to_each_mark():
    # 10 encounters at γ̇t = 1..10; CPU time recorded for the last 6 (the first 4 come from an
    # old checkpoint: NaN, their wall time counts); encounter 7 was paused (wall 50 s).
    s = np.arange(1.0, 11.0)
    wall = np.r_[np.full(4, 2.0), np.full(6, 1.0)]
    wall[6] = 50.0
    cpu = np.r_[np.full(4, np.nan), np.full(6, 1.0)]
    out = ["aggregated", "missed"] * 5
    ev = pl.DataFrame({"strain": s, "wall_time": wall, "cpu_time": cpu, "outcome": out})
    ts = pl.DataFrame({"strain": [0.0, 2.0, 4.0, 6.0, 8.0, 10.0],
                       "mean_size": [1.0, 1.1, 1.2, 1.3, 1.4, 1.5]})
    rows = time_at_strains(_result(ts, ev), [3.0, 7.0, 10.0, 11.0])
    assert [r["strain"] for r in rows] == [3.0, 7.0, 10.0]  # 11 is beyond the run
    assert [r["encounters"] for r in rows] == [3, 7, 10]
    assert [r["aggregations"] for r in rows] == [2, 4, 5]
    assert [r["mean_size"] for r in rows] == [1.1, 1.3, 1.5]
    assert [r["engine_s"] for r in rows] == [6.0, 8.0 + 3.0, 8.0 + 6.0]
    assert [r["wall_s"] for r in rows] == [6.0, 8.0 + 52.0, 8.0 + 55.0]


def test_saturating_growth_passes_at_onset_plus_hold():
    # <P> = 1 + A(1 - exp(-s/τ)): plateau_onset is τ ln(1/f) + window/2 (test_analysis_growth),
    # and with the data up to any later sample the onset is the same, so the test first passes
    # at the first sample at least `hold` past it.
    tau, f, w, hold, ds = 2000.0, 0.1, 1000.0, 3000.0, 10.0
    s = np.arange(0.0, 2e4 + ds / 2, ds)
    ts = pl.DataFrame({"strain": s, "mean_size": 1.0 + 1.5 * (1.0 - np.exp(-s / tau))})
    onset, at = plateau_reached_at(ts, f, w, hold)
    assert onset == pytest.approx(tau * np.log(1 / f) + w / 2, abs=ds)
    assert at == s[np.searchsorted(s, onset + hold - 1e-9)]
    # growth that never slows below the fraction does not pass
    lin = pl.DataFrame({"strain": s, "mean_size": 1.0 + 1e-4 * s})
    assert plateau_reached_at(lin, f, w, hold) is None


def test_bench_finds_where_a_stop_at_plateau_run_stopped(tmp_path, capsys):
    # the ballistic run of test_simulation_plateau_stop.py, stopped by its own test, and the
    # same run to the end: the bench's scan of the full run finds the stop's sample
    base = ha.SimulationConfig(x_a=0.5, n_particles=400, seed=1, strain_end=1e4,
                               encounter_model="ballistic", sample_every=5, snapshot_every=50,
                               surface_orientations=2, surface_darts=100)
    stop = base.replace(stop_at_plateau=True, plateau_fraction=0.7, plateau_window=1000.0,
                        plateau_hold=250.0)
    stopped = ha.Simulation(stop).run()
    full = ha.Simulation(base).run()
    full.write_parquet(tmp_path / "full")
    out = bench_plateau([str(tmp_path / "full")], step=2000.0, fraction=0.7, window=1000.0,
                        hold=250.0)
    row = out[str(tmp_path / "full")]
    end = float(stopped.timeseries["strain"][-1])
    assert row["plateau"]["passed_at"] == end
    n = stopped.events.height
    ev = full.events.head(n)
    assert row["plateau"]["engine_s"] == pytest.approx(float(ev["cpu_time"].sum()), rel=1e-12)
    assert row["plateau"]["wall_s"] == pytest.approx(float(ev["wall_time"].sum()), rel=1e-12)
    text = capsys.readouterr().out
    assert f"passed the test at γ̇t = {end:.4g}" in text
    assert "| 2000 |" in text and "| 8000 |" in text
    # the allowance column is analysis.aggregation_budget of the run up to each mark
    from heteroagg.analysis import aggregation_budget
    mark = next(r for r in row["marks"] if r["strain"] == 4000.0)
    b = aggregation_budget(full.timeseries.filter(pl.col("strain") <= 4000.0),
                           full.events.filter(pl.col("strain") <= 4000.0), 0.7, 1000.0)
    assert (mark["recent"], mark["allowed"]) == (b.recent, b.allowed)
    assert f"| {b.recent} / {b.allowed:.2f} |" in text
