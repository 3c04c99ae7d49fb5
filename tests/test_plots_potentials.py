"""Paper Fig. 2: pair potentials normalised by 6πμa³γ̇."""

import heteroagg as ha
import numpy as np
import pytest
from heteroagg import colloid, plots


def test_writes_png(tmp_path):
    ax = plots.plot_pair_potentials()
    path = tmp_path / "fig2.png"
    ax.figure.savefig(path, dpi=60)
    data = path.read_bytes()
    assert len(data) > 1000 and data[:8] == b"\x89PNG\r\n\x1a\n"


def test_curves_are_normalised_potentials():
    import matplotlib.pyplot as plt

    p = ha.PhysicalParams(shear_rate=50.0)
    fig, ax = plt.subplots()
    out = plots.plot_pair_potentials(p, psis=((0.04, 0.04), (0.04, -0.04)), ax=ax, components=False)
    assert out is ax
    lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
    assert len(lines) == 2
    for ln, (a, b) in zip(lines, ((0.04, 0.04), (0.04, -0.04)), strict=True):
        h_nm = np.asarray(ln.get_xdata())
        y = np.asarray(ln.get_ydata())
        expect = colloid.potential(h_nm * 1e-9, a, b, p) / (
            6 * np.pi * p.viscosity * p.radius**3 * p.shear_rate
        )
        np.testing.assert_allclose(y, expect, rtol=1e-12)
        assert h_nm[0] == 0.0 and h_nm[-1] == pytest.approx(50.0)
    plt.close(fig)


def test_components_and_bad_input():
    import matplotlib.pyplot as plt

    ax = plots.plot_pair_potentials(psis=((0.005, 0.005),))
    # total, double layer, van der Waals
    assert len([ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]) == 3
    plt.close(ax.figure)
    with pytest.raises(ValueError, match="psis"):
        plots.plot_pair_potentials(psis=())
    with pytest.raises(ValueError, match="h_max"):
        plots.plot_pair_potentials(h_max=-1.0)
    with pytest.raises(ValueError, match="params"):
        plots.plot_pair_potentials(params={"radius": 1e-6})
