"""Cluster renderings: the berry picture draws one disc per particle, back to front, with φ_A in
the title; the 3-D picture one sphere per particle."""

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from _clusters import octahedron, random_cluster
from heteroagg import analysis as an
from heteroagg import plots_structure as ps
from matplotlib.patches import Circle


def test_projection_back_to_front():
    pos, t = random_cluster(25, 2)
    q, _ = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))
    ax = ps.plot_cluster_projection(pos, t, 1.0, rotation=q, orientations=10, darts=2000)
    discs = [p for p in ax.patches if isinstance(p, Circle)]
    assert len(discs) == 25
    depth = ps.project_cluster(pos, q)[:, 2]
    # Drawing order (zorder) sorted by depth: the front-most disc is drawn last.
    by_z = sorted(discs, key=lambda c: c.get_zorder())
    centres = np.array([c.center for c in by_z])
    view = ps.project_cluster(pos, q)
    order = [int(np.argmin(np.hypot(*(view[:, :2] - c).T))) for c in centres]
    assert np.all(np.diff(depth[order]) >= 0)
    colours = [matplotlib.colors.to_hex(c.get_facecolor()) for c in by_z]
    assert colours == [ps.TYPE_COLORS[t[i]] for i in order]
    phi = an.surface_composition(pos, t, 1.0, orientations=10, darts=2000)
    assert ax.get_title() == f"P = 25,  $\\phi_A$ = {phi:.2f}"
    plt.close("all")


def test_3d_and_compute_object(tmp_path):
    pos, t = octahedron()
    ax = ps.plot_cluster_3d(pos, t, 1.0, resolution=8)
    assert len(ax.collections) == 7
    ax = ps.plot_cluster_3d(pos, t, 1.0, style="scatter")
    assert len(ax.collections) == 1
    cs = an.ClusterStructure(1.0, orientations=10, darts=2000).compute(pos, t)
    assert cs.minority_coordination == 6.0 and cs.phi_a_accessible == 1.0
    np.testing.assert_allclose(np.sort(cs.angles), [90.0] * 12 + [180.0] * 3, atol=1e-12)
    ax = cs.plot("projection")
    assert f"{cs.phi_a:.2f}" in ax.get_title()
    ax.figure.savefig(tmp_path / "berry.png")
    cs.plot("3d").figure.savefig(tmp_path / "spheres.png")
    with pytest.raises(ValueError, match="style"):
        ps.plot_cluster_3d(pos, t, 1.0, style="wire")
    with pytest.raises(ValueError, match="rotation"):
        ps.plot_cluster_projection(pos, t, 1.0, rotation=np.ones((3, 3)))
    plt.close("all")
