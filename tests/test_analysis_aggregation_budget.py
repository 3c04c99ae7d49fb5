"""`analysis.aggregation_budget`: the aggregation events per window the plateau test tolerates,
on hand-built runs whose growth rate and population are known exactly."""

import numpy as np
import polars as pl
import pytest
from heteroagg.analysis import aggregation_budget, plateau_onset


def run(end=8000.0, n_final=101, p_final=6.0, agg_at=(7500.0, 7700.0, 7900.0)):
    """⟨P⟩ rises at exactly 1e-3 per unit strain to γ̇t = 5000, then stays at p_final;
    aggregation events at ``agg_at`` (and misses every 10 strain)."""
    s = np.arange(0.0, end + 1.0, 10.0)
    p = np.where(s <= 5000.0, 1.0 + s / 1000.0, p_final)
    ts = pl.DataFrame({"strain": s, "mean_size": p,
                       "n_aggregates": np.full(s.size, n_final)})
    es = np.sort(np.concatenate([s[1:], np.asarray(agg_at, dtype=float) + 0.5]))
    ev = pl.DataFrame({"strain": es, "outcome": np.where(np.isin(es, np.asarray(agg_at) + 0.5),
                                                         "aggregated", "missed")})
    return ts, ev


def test_budget_from_the_peak_rate_and_the_population():
    ts, ev = run()
    b = aggregation_budget(ts, ev, 0.1, 1000.0)
    # peak 1e-3 per unit strain (full windows inside the linear rise), ⟨P⟩ = 6 in 101 aggregates:
    # each event adds 6/100, so 0.1 × 1e-3 × 1000 / 0.06 events per window
    assert b.step == pytest.approx(0.06, rel=1e-15)
    assert b.allowed == pytest.approx(0.1 * 1e-3 * 1000.0 / 0.06, rel=1e-9)
    assert b.recent == 3 and b.window == 1000.0  # the events at 7500.5, 7700.5, 7900.5
    assert aggregation_budget(ts, ev, 0.5, 1000.0).allowed == pytest.approx(5 * b.allowed)


def test_events_at_the_budget_hold_the_growth_at_the_fraction():
    # a run whose ⟨P⟩ rises by `step` at each event, m events per window: its late growth
    # rate over peak is m step / (window peak); at m = allowed it sits at the fraction
    ts, ev = run()
    b = aggregation_budget(ts, ev, 0.1, 1000.0)
    m = b.allowed
    late = np.arange(8000.0, 30001.0, 10.0)
    rise = b.step * m * (late - 8000.0) / 1000.0
    ts2 = pl.concat([ts, pl.DataFrame({"strain": late[1:], "mean_size": 6.0 + rise[1:],
                                       "n_aggregates": np.full(late.size - 1, 101)})])
    # just above the budget's rate the test finds no plateau; just below, it does
    assert plateau_onset(ts2, 0.0999, 1000.0) is None
    assert plateau_onset(ts2, 0.1001, 1000.0) is not None


def test_budget_errors():
    ts, ev = run()
    with pytest.raises(ValueError, match="fraction"):
        aggregation_budget(ts, ev, 1.0, 1000.0)
    with pytest.raises(ValueError, match="single aggregate"):
        aggregation_budget(ts.with_columns(pl.lit(1).alias("n_aggregates")), ev, 0.1, 1000.0)
    with pytest.raises(ValueError, match="no full window"):
        aggregation_budget(ts.with_columns(pl.lit(1.0).alias("mean_size")), ev, 0.1, 1000.0)
    with pytest.raises(ValueError, match="events: no encounters"):
        aggregation_budget(ts, ev.head(0), 0.1, 1000.0)
