"""Growth-rate and plateau-onset helpers on curves with known answers."""

import numpy as np
import polars as pl
import pytest
from heteroagg.analysis import (
    earliest_plateau,
    growth_rate,
    plateau_onset,
    plateau_reached,
    relative_growth_rate,
)


def saturating(tau=5000.0, amp=1.5, s_end=60000.0, n=3001):
    s = np.linspace(0.0, s_end, n)
    return pl.DataFrame({"strain": s, "mean_size": 1.0 + amp * (1.0 - np.exp(-s / tau))})


def test_growth_rate_of_a_straight_line_is_its_slope():
    s = np.linspace(0, 1e4, 101)
    s_, k = growth_rate({"strain": s, "mean_size": 1.0 + 3e-5 * s}, window=2000.0)
    assert np.allclose(k[np.isfinite(k)], 3e-5, rtol=1e-9)
    assert np.isfinite(k).sum() > 90


def test_growth_rate_of_the_exponential_matches_its_derivative():
    ts = saturating()
    s, k = growth_rate(ts, window=200.0)
    exact = 1.5 / 5000.0 * np.exp(-s / 5000.0)
    inner = (s > 200) & (s < 59800)
    # Window 200 ≪ τ: the least-squares slope equals the derivative to O((w/τ)²) ≈ 1e-4.
    assert np.allclose(k[inner], exact[inner], rtol=2e-3)


@pytest.mark.parametrize("fraction", [0.1, 0.05])
def test_plateau_onset_is_tau_ln_inverse_fraction(fraction):
    ts = saturating()
    onset = plateau_onset(ts, fraction=fraction, window=200.0)
    # The peak rate is the one of the first full window, centred at s = w/2 = 100:
    # k0 e^(−100/τ); the rate falls to `fraction` of it at τ ln(1/fraction) + 100. Sample
    # spacing 20, and the window slope differs from the derivative by O((w/τ)²): ±25.
    expect = 5000.0 * np.log(1.0 / fraction) + 100.0
    assert onset == pytest.approx(expect, abs=25.0)


def test_plateau_onset_none_while_still_growing():
    s = np.linspace(0, 1e4, 201)
    assert plateau_onset({"strain": s, "mean_size": 1.0 + 1e-4 * s}) is None
    # a staircase that keeps rising does not level off either
    rng = np.random.default_rng(1)
    steps = np.cumsum(rng.random(201) < 0.2) * 0.01
    assert plateau_onset({"strain": s, "mean_size": 1.0 + steps + 1e-5 * s}) is None


def test_bad_input_names_the_argument():
    ts = saturating()
    with pytest.raises(ValueError, match="fraction"):
        plateau_onset(ts, fraction=1.5)
    with pytest.raises(ValueError, match="window"):
        growth_rate(ts, window=-1.0)
    with pytest.raises(ValueError, match="timeseries"):
        growth_rate({"strain": [0.0, 1.0], "mean_size": [1.0, 1.1]})


def test_plateau_onset_hold_requires_the_run_to_go_on_past_it():
    ts = saturating()
    onset = plateau_onset(ts, fraction=0.1, window=200.0)
    end = float(np.asarray(ts["strain"])[-1])
    assert plateau_onset(ts, 0.1, 200.0, hold=end - onset) == onset
    assert plateau_onset(ts, 0.1, 200.0, hold=end - onset + 1.0) is None
    with pytest.raises(ValueError, match="hold"):
        plateau_onset(ts, hold=-1.0)


def test_relative_growth_rate_is_the_decaying_exponential():
    # Full windows of 200 are centred in [100, 59900]; the peak is the first, so the relative
    # rate is e^(−(s − 100)/τ) up to the O((w/τ)²) window correction, which cancels in the ratio.
    s, rel = relative_growth_rate(saturating(), 200.0)
    assert s[0] == pytest.approx(100.0) and s[-1] == pytest.approx(59900.0)
    assert rel[0] == 1.0
    # atol: the running sums of growth_rate cancel to ~1e-8 of the peak rate far out in the tail
    np.testing.assert_allclose(rel, np.exp(-(s - 100.0) / 5000.0), rtol=1e-6, atol=1e-7)
    assert relative_growth_rate({"strain": [0.0, 1.0, 2.0], "mean_size": [1.0, 1.0, 1.0]},
                                1.0)[0].size == 0


def ramp_onset(fraction, end, window):
    """Onset for a ramp that stops at `end` and stays flat: the least-squares slope over a
    window centred at end − v·window, relative to the ramp's, is 1/2 + 3v/2 − 2v³
    (|v| ≤ 1/2; the integral of the window's moment over the kink)."""
    roots = np.roots([-2.0, 0.0, 1.5, 0.5 - fraction])
    v = float(next(r.real for r in roots if abs(r.imag) < 1e-12 and abs(r.real) <= 0.5))
    return end - v * window


@pytest.mark.parametrize("fraction", [0.1, 0.3])
def test_earliest_plateau_of_a_ramp_that_is_still_growing(fraction):
    # A run that ends while ⟨P⟩ still rises at its peak rate: the projection continues it flat.
    s = np.arange(0.0, 10000.0 + 0.5, 1.0)
    ts = {"strain": s, "mean_size": 1.0 + 2e-4 * s}
    assert plateau_onset(ts, fraction, 1000.0) is None
    proj = earliest_plateau(ts, fraction, 1000.0, hold=3000.0)
    # sample spacing 1 (the onset is the sample after the last window above), and the discrete
    # least-squares slope differs from the continuous one by O(spacing/window): ±3
    assert proj.onset == pytest.approx(ramp_onset(fraction, 1e4, 1000.0), abs=3.0)
    assert proj.reported_at == proj.onset + 3000.0


def test_earliest_plateau_of_a_run_already_flat_is_its_onset():
    ts = saturating()
    onset = plateau_onset(ts, fraction=0.1, window=200.0)
    proj = earliest_plateau(ts, 0.1, 200.0, hold=1000.0)
    # the last half window is flat to 1e-5 of the peak rate: the continuation changes nothing
    assert proj.onset == onset and proj.reported_at == onset + 1000.0
    assert plateau_onset(ts, 0.1, 200.0, hold=1000.0) == onset


def test_earliest_plateau_is_postponed_by_a_late_aggregation():
    ts = saturating()
    p = np.asarray(ts["mean_size"]).copy()
    base = earliest_plateau(ts, 0.1, 200.0)
    p[-3:] += 0.05  # one aggregation event two samples before the end
    late = earliest_plateau({"strain": ts["strain"], "mean_size": p}, 0.1, 200.0)
    end = float(ts["strain"][-1])
    # the windows containing the jump, centred up to half a window past it, are above 0.1
    assert base.onset < end - 100.0 and end < late.onset <= end + 100.0 + 20.0


def test_plateau_reached_waits_for_an_aggregation_in_the_last_half_window():
    ts = saturating()  # sample spacing 20, window 200
    end = float(ts["strain"][-1])
    onset = plateau_onset(ts, 0.1, 200.0, hold=1000.0)
    # flat at the end: the continuation changes nothing, and both halves of the test agree
    assert plateau_reached(ts, 0.1, 200.0, hold=1000.0) == onset
    p = np.asarray(ts["mean_size"]).copy()
    p[-2:] += 0.006  # one aggregation event in the last two samples
    late = {"strain": ts["strain"], "mean_size": p}
    # The last full window (11 samples 20 apart) sees the jump h in its last two samples: its
    # least-squares slope is 9h/(110·20) = 2.5e-5, 0.083 of the peak rate 2.94e-4 (the first
    # full window's, 1.5/5000 e^(−1/50)), and plateau_onset still passes. Centred in a window
    # the jump gives 15h/(110·20) = 0.14 of the peak.
    assert plateau_onset(late, 0.1, 200.0, hold=1000.0) == onset
    # The windows centred up to half a window past the jump are above 0.1 of the peak rate,
    # so plateau_reached does not pass until the onset moves past it and is held again.
    assert plateau_reached(late, 0.1, 200.0, hold=1000.0) is None
    proj = earliest_plateau(late, 0.1, 200.0, hold=1000.0)
    assert end < proj.onset <= end + 120.0 and proj.reported_at > end
    # the rise in the same place but 2000 before the end is counted by both halves alike
    q = np.asarray(ts["mean_size"]).copy()
    q[-100:] += 0.006
    early = {"strain": ts["strain"], "mean_size": q}
    assert plateau_reached(early, 0.1, 200.0, hold=1000.0) == plateau_onset(
        early, 0.1, 200.0, hold=1000.0) is not None


def test_earliest_plateau_none_and_bad_input():
    flat = {"strain": [0.0, 1.0, 2.0, 3.0], "mean_size": [1.0] * 4}
    assert earliest_plateau(flat, 0.1, 1.0) is None
    with pytest.raises(ValueError, match="fraction"):
        earliest_plateau(saturating(), 0.0)
    with pytest.raises(ValueError, match="hold"):
        earliest_plateau(saturating(), hold=-2.0)
    with pytest.raises(ValueError, match="window"):
        earliest_plateau(saturating(), window=float("nan"))
    with pytest.raises(ValueError, match="timeseries"):
        earliest_plateau({"strain": [0.0, 1.0], "mean_size": [1.0, 1.1]})
