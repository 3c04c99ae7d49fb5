"""`analysis.engine_cost`: the engine seconds per unit strain of a run's current population, and
the time `heteroagg status` projects from it."""

from types import SimpleNamespace

import numpy as np
import polars as pl
import pytest
from heteroagg import cli
from heteroagg.analysis import earliest_plateau, engine_cost, engine_seconds, plateau_eta


def _events(outcomes, walls, spacing=1.0):
    n = len(outcomes)
    return pl.DataFrame({"strain": spacing * np.arange(1, n + 1, dtype=float),
                         "outcome": outcomes, "wall_time": np.asarray(walls, dtype=float)})


def _run(n_agg=60, n_after=40, wall_before=1.0, wall_after=3.0):
    """n_agg aggregations (one per unit strain, 1 s each), then n_after misses of 3 s each."""
    return _events(["aggregated"] * n_agg + ["missed"] * n_after,
                   [wall_before] * n_agg + [wall_after] * n_after)


def test_cost_since_the_last_aggregation():
    ev = _run()
    c = engine_cost(ev, window=10.0)
    # 40 misses of 3 s after the aggregation at γ̇t = 60, the last at 100: 120 s over 40
    assert c.basis == "population"
    assert c.since == 60.0 and c.encounters == 40
    assert c.seconds_per_strain == pytest.approx(3.0, rel=1e-15)


def test_cpu_time_is_the_engine_time_where_recorded():
    # A paused encounter: 100 s of wall time, 3 s of CPU time. The first 60 encounters come from
    # an old checkpoint without CPU times (NaN) and count their wall time.
    ev = _run()
    cpu = np.r_[np.full(60, np.nan), np.full(40, 3.0)]
    wall = np.r_[np.ones(60), np.full(40, 3.0)]
    wall[80] = 100.0
    ev = ev.with_columns(pl.Series("wall_time", wall), pl.Series("cpu_time", cpu))
    np.testing.assert_array_equal(engine_seconds(ev), np.r_[np.ones(60), np.full(40, 3.0)])
    assert engine_cost(ev, window=10.0).seconds_per_strain == pytest.approx(3.0, rel=1e-15)
    # without the column (tables of older runs), the wall time
    np.testing.assert_array_equal(engine_seconds(ev.drop("cpu_time")), wall)
    assert engine_seconds({"wall_time": [2.0], "cpu_time": [np.nan]}).tolist() == [2.0]


def test_status_reports_the_engine_time_on_a_dedicated_core():
    ev = pl.DataFrame({"wall_time": [10.0, 30.0], "cpu_time": [10.0, 10.0]})
    assert cli._cpu_summary(ev) == (", on a dedicated core 20 s (50 % of the wall time was "
                                    "pause or sharing)")
    ev = pl.DataFrame({"wall_time": [10.0, 30.0], "cpu_time": [np.nan, 10.0]})
    assert cli._cpu_summary(ev) == ", on a dedicated core 20 s (CPU time of 1 of 2 encounters)"
    assert cli._cpu_summary(ev.drop("cpu_time")) == ""


def test_too_few_encounters_since_the_change_use_the_last_window():
    ev = _run(n_after=10)
    c = engine_cost(ev, window=20.0)  # 10 misses < min_encounters = 30
    assert c.basis == "window" and c.encounters == 20
    # the last 20 of strain: 10 aggregations of 1 s and 10 misses of 3 s
    assert c.seconds_per_strain == pytest.approx((10 * 1.0 + 10 * 3.0) / 20.0, rel=1e-15)
    assert c.since == 50.0
    # a lower threshold takes the population
    c = engine_cost(ev, window=20.0, min_encounters=10)
    assert c.basis == "population" and c.seconds_per_strain == pytest.approx(3.0, rel=1e-15)
    # no aggregation at all: the population is that of the start
    ev = _events(["missed"] * 50, [2.0] * 50)
    c = engine_cost(ev)
    assert c.basis == "population" and c.since == 1.0 and c.encounters == 49
    assert c.seconds_per_strain == pytest.approx(2.0, rel=1e-15)


def test_a_volume_doubling_changes_the_population():
    ev = _run(n_after=80)
    # the volume doubles between the samples at 100 and 110: the cost is measured from 110
    s = np.arange(0.0, 141.0, 10.0)
    ts = pl.DataFrame({"strain": s, "volume": np.where(s < 110.0, 1.0, 2.0),
                       "mean_size": 1.0 + s / 100.0})
    c = engine_cost(ev, ts, window=10.0)
    assert c.basis == "population" and c.since == 110.0 and c.encounters == 30
    assert c.seconds_per_strain == pytest.approx(3.0, rel=1e-15)
    # a plain mapping of arrays serves as well as a DataFrame
    assert engine_cost(ev, {k: ts[k].to_numpy() for k in ts.columns}, window=10.0) == c


def test_engine_cost_errors():
    with pytest.raises(ValueError, match="events: no encounters"):
        engine_cost(_events([], []))
    with pytest.raises(ValueError, match="min_encounters"):
        engine_cost(_run(), min_encounters=0)
    with pytest.raises(ValueError, match="window"):
        engine_cost(_run(n_after=5), window=-1.0)


def test_status_projection_uses_the_population_cost():
    # <P> grows to γ̇t = 60 and stays: the projected onset, and the time to reach it at 3 s
    # per unit strain (the cost since the last aggregation)
    ev = _run()
    s = np.arange(0.0, 101.0, 1.0)
    ts = pl.DataFrame({"strain": s, "volume": np.ones_like(s),
                       "mean_size": 1.0 + np.minimum(s, 60.0) / 60.0})
    line = cli._plateau_projection(SimpleNamespace(timeseries=ts, events=ev), 10.0, 0.1, 50.0)
    proj = earliest_plateau(ts, 0.1, 10.0, hold=50.0)
    more = proj.reported_at - 100.0
    assert more > 0
    assert line.endswith(f"({more:.3g} more strain, {cli._hours(3.0 * more)} at the 3 s per "
                         "unit strain since the population last changed at γ̇t = 60, "
                         "40 encounters)"), line


def _grown_then_flat(end=100.0):
    s = np.arange(0.0, end + 1.0, 1.0)
    return pl.DataFrame({"strain": s, "volume": np.ones_like(s),
                         "mean_size": 1.0 + np.minimum(s, 60.0) / 60.0})


def test_plateau_eta_prices_the_remaining_strain_at_the_population_cost():
    ev, ts = _run(), _grown_then_flat()
    eta = plateau_eta(ts, ev, 0.1, 10.0, hold=50.0)
    proj = earliest_plateau(ts, 0.1, 10.0, hold=50.0)
    assert eta.projection == proj
    # from the last encounter (γ̇t = 100) at 3 s per unit strain (the 40 misses since 60)
    assert eta.remaining_strain == pytest.approx(proj.reported_at - 100.0, rel=1e-15)
    assert eta.cost == engine_cost(ev, ts, 10.0)
    assert eta.seconds == pytest.approx(3.0 * eta.remaining_strain, rel=1e-14)


def test_plateau_eta_when_the_report_is_due_or_there_is_no_growth():
    # a run already past the soonest report: nothing remains, nothing is priced
    ev = _run(n_after=200)
    ts = _grown_then_flat(260.0)
    eta = plateau_eta(ts, ev, 0.1, 10.0, hold=50.0)
    assert eta.projection.reported_at < 260.0
    assert eta.remaining_strain == 0.0 and eta.cost is None and eta.seconds == 0.0
    flat = ts.with_columns(pl.lit(1.0).alias("mean_size"))
    assert plateau_eta(flat, ev, 0.1, 10.0) is None
    with pytest.raises(ValueError, match="events: no encounters"):
        plateau_eta(ts, _events([], []), 0.1, 10.0)
