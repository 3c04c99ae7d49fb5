"""Figs 4–6 helpers: realization averages, monomer-decay slopes (against an independent
least-squares fit and against the ballistic initial rate), eq 12, and the plots."""

import math

import matplotlib

matplotlib.use("Agg")

import heteroagg as ha
import numpy as np
import polars as pl
import pytest
from heteroagg import plots_mc


@pytest.fixture(scope="module")
def results():
    out = []
    for x_a in (0.5, 0.85):
        cfg = ha.SimulationConfig(x_a=x_a, n_particles=2000, strain_end=2e3,
                                  encounter_model="ballistic", surface_orientations=2,
                                  surface_darts=200)
        out += ha.run_realizations(cfg, range(4), threads=2)
    return out


def test_average_and_slopes(results):
    groups = plots_mc.group_results(results)
    assert list(groups) == [(0.5, 10.0), (0.85, 10.0)]
    avg = plots_mc.average_timeseries(groups[(0.5, 10.0)])
    enc = avg["encounter"].to_numpy()
    assert enc[0] == 0 and np.all(np.diff(enc) == 10)
    at50 = pl.col("encounter") == 50
    manual = np.mean([r.timeseries.filter(at50)["mean_size"][0] for r in groups[(0.5, 10.0)]])
    assert avg.filter(at50)["mean_size"][0] == pytest.approx(manual)
    fits = plots_mc.monomer_decay_slopes(results)
    # independent fit over encounters 10..80
    sub = avg.filter((avg["encounter"] > 0) & (avg["encounter"] <= 80))
    slope = np.polyfit(sub["time"].to_numpy(), sub["monomer_a"].to_numpy(), 1)[0]
    assert fits["slope"][0] == pytest.approx(slope, rel=1e-12)
    # Ballistic: every monomer pair aggregates, so d(n_A/n_A0)/dt|0 = −β11 n_tot0 with
    # β11 = (4/3)γ̇ζ³(2a)³, i.e. −8ζ³φγ̇/π, independent of x_A. 80 encounters deplete 2000
    # monomers by ~8 %, so the chord slope is within ~10 % of the initial one; tolerance 15 %.
    expect = -8 * 1.2**3 * 1e-4 * 10.0 / math.pi
    for s in fits["slope"]:
        assert s == pytest.approx(expect, rel=0.15)


def test_eq12():
    a, g, phi = 500e-9, 10.0, 1e-4
    n_tot0 = phi / (4 / 3 * math.pi * a**3)
    k = 0.8 * 4 / 3 * g * (2 * a) ** 3
    assert plots_mc.eq12_rate(0.75, eta_ab=0.8) == pytest.approx(k * n_tot0**2 * 0.75 * 0.25)
    assert plots_mc.eq12_rate(1.0) == 0.0
    with pytest.raises(ValueError):
        plots_mc.eq12_rate(0.5, eta_ab=-1)


def test_plots(results):
    ax = plots_mc.plot_monomer_decay(results, eta_ab=1.0)
    assert len(ax.lines) == 4 and ax.child_axes
    ax = plots_mc.plot_mean_size(results)
    assert len(ax.lines) == 2
    fig = plots_mc.plot_size_classes(results)
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) == 4
    with pytest.raises(ValueError):
        plots_mc.plot_mean_size([])


def test_mean_size_realizations_and_plateau(results):
    """`realizations=True` adds one thin line per realization; `plateau=True` puts a dot at
    the plateau onset of a realization that levels off (⟨P⟩ = 1 + A(1 − e^(−s/τ)): onset
    τ ln 10 + window/2, analysis tested in test_analysis_*) and none on those still growing."""
    import dataclasses

    ax = plots_mc.plot_mean_size(results, realizations=True)
    assert len(ax.lines) == 2 + 8
    s = np.linspace(0.0, 1e5, 1001)
    tau = 1e4
    base = results[4]  # x_A = 0.85
    ts = pl.DataFrame({"encounter": np.arange(s.size) * 10, "strain": s,
                       "mean_size": 1 + 1.5 * (1 - np.exp(-s / tau))})
    levelled = dataclasses.replace(base, timeseries=ts)
    ax = plots_mc.plot_mean_size([levelled], plateau=True)
    dots = [ln for ln in ax.lines if ln.get_marker() == "o"]
    assert len(dots) == 1
    assert dots[0].get_xdata()[0] == pytest.approx(tau * math.log(10) + 1e4 / 2, rel=0.01)
    # keyword arguments reach plateau_onset: another window moves the dot, a hold longer than
    # the run after the onset removes it
    ax = plots_mc.plot_mean_size([levelled], plateau={"window": 2e4})
    dots = [ln for ln in ax.lines if ln.get_marker() == "o"]
    assert dots[0].get_xdata()[0] == pytest.approx(tau * math.log(10) + 2e4 / 2, rel=0.01)
    ax = plots_mc.plot_mean_size([levelled], plateau={"hold": 8e4})
    assert not [ln for ln in ax.lines if ln.get_marker() == "o"]
    ax = plots_mc.plot_mean_size(results[:4], plateau=True)  # ballistic: still growing
    assert not [ln for ln in ax.lines if ln.get_marker() == "o"]


def test_plot_capture_fraction(results):
    from types import SimpleNamespace

    from heteroagg.analysis import capture_fraction

    # ballistic: every encounter aggregates, so every pooled point is at 1 with its interval
    ax = plots_mc.plot_capture_fraction(results, bins=4)
    lines = [c for c in ax.containers]
    assert len(lines) == 4  # 2 compositions × (A monomer, cluster)
    for c in lines:
        y = c[0].get_ydata()
        assert y.size > 0 and np.all(y == 1.0)
    assert ax.get_yscale() == "log"
    # hand-built realizations: the points are the pooled capture fractions; a bin with
    # encounters but no aggregation is drawn at its upper bound
    ev = pl.DataFrame({"strain": [1.0, 2.0, 3.0, 11.0, 12.0], "size_i": [1] * 5,
                       "n_a_i": [1] * 5, "size_j": [3] * 5, "n_a_j": [2] * 5,
                       "outcome": ["aggregated", "missed", "missed", "missed", "missed"]})
    cfg = ha.SimulationConfig(x_a=0.85, n_particles=50, strain_end=20.0)
    runs = [SimpleNamespace(config=cfg, params={"shear_rate": 10.0}, events=ev)] * 2
    ax = plots_mc.plot_capture_fraction(runs, bins=[0.0, 10.0, 20.0], partners=("A",))
    pooled = capture_fraction([ev, ev], [0.0, 10.0, 20.0], "A")
    (bar,) = ax.containers
    assert bar[0].get_ydata().tolist() == [pooled["fraction"][0]] == [2 / 6]
    marks = [ln for ln in ax.lines if ln.get_marker() == "v"]
    assert len(marks) == 1 and marks[0].get_ydata().tolist() == [pooled["high"][1]]
    assert marks[0].get_xdata().tolist() == [15.0]
    with pytest.raises(ValueError, match="bins"):
        plots_mc.plot_capture_fraction(runs, bins=0)


def test_aggregation_budget_series_and_plot(results):
    from heteroagg.analysis import aggregation_budget

    r = results[0]
    b = plots_mc.aggregation_budget_series(r, 0.1, 500.0)
    end = float(r.events["strain"][-1])
    assert b["strain"][-1] == end and b.height >= 2
    # each row is aggregation_budget of the run cut at that strain
    e = float(b["strain"][0])
    ref = aggregation_budget(r.timeseries.filter(pl.col("strain") <= e),
                             r.events.filter(pl.col("strain") <= e), 0.1, 500.0)
    assert (b["recent"][0], b["allowed"][0]) == (ref.recent, ref.allowed)
    assert np.allclose(b["ratio"].to_numpy(), (b["recent"] / b["allowed"]).to_numpy())
    ax = plots_mc.plot_aggregation_budget(results[:2], window=500.0)
    assert [ln.get_ydata().size for ln in ax.lines[:2]] == [
        plots_mc.aggregation_budget_series(x, 0.1, 500.0).height for x in results[:2]]
    assert r.plot("budget", window=500.0).get_yscale() == "log"


def test_plot_capture_by_surface(results):
    from heteroagg.analysis import capture_by_surface

    groups = plots_mc.group_results(results)
    ax = plots_mc.plot_capture_by_surface(results, bins=[0.0, 0.3, 0.6, 1.0], min_encounters=1)
    assert len(ax.containers) == len(groups)
    for bar, rs in zip(ax.containers, groups.values(), strict=True):
        t = capture_by_surface(rs, [0.0, 0.3, 0.6, 1.0])
        want = t.filter(t["aggregated"] > 0)["fraction"].to_list()
        assert bar[0].get_ydata().tolist() == want and want  # ballistic: all 1
