"""`SimulationResult.plot(kind)`: every kind draws through its `heteroagg.plots` function."""

import matplotlib

matplotlib.use("Agg")

import heteroagg as ha
import numpy as np
import pytest
from heteroagg import plots


@pytest.fixture(scope="module")
def result():
    cfg = ha.SimulationConfig(x_a=0.85, n_particles=200, strain_end=5e3,
                              encounter_model="ballistic", snapshot_every=20,
                              surface_orientations=2, surface_darts=200)
    return ha.Simulation(cfg).run()


@pytest.mark.parametrize("kind", sorted(ha.SimulationResult.PLOTS))
def test_every_kind_draws(result, kind):
    # the run is 5e3 long: the budget needs a plateau window shorter than the default 1e4
    out = result.plot(kind, **({"window": 500.0} if kind == "budget" else {}))
    figure = out if kind in ("size_classes", "clusters") else out.figure
    assert figure.axes
    plots._pyplot().close("all")


def test_plot_is_the_plots_function(result):
    # the default: ⟨P⟩ against γ̇t of this run, as plots.plot_mean_size draws it
    ax = result.plot()
    ref = plots.plot_mean_size(result)
    mine = [(ln.get_xdata().tolist(), ln.get_ydata().tolist()) for ln in ax.lines]
    theirs = [(ln.get_xdata().tolist(), ln.get_ydata().tolist()) for ln in ref.lines]
    assert mine == theirs and mine
    assert np.allclose(ax.lines[0].get_ydata(), result.timeseries["mean_size"].to_numpy())
    # keyword arguments pass through; an Axes is drawn into
    fig, given = plots._pyplot().subplots()
    assert result.plot("mass_radius", ax=given, p_min=5) is given
    plots._pyplot().close("all")


def test_plot_errors(result):
    with pytest.raises(ValueError, match="kind"):
        result.plot("histogram")
    _, ax = plots._pyplot().subplots()
    with pytest.raises(ValueError, match="ax"):
        result.plot("size_classes", ax=ax)
    plots._pyplot().close("all")
