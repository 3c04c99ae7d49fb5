"""Figures 3–10 (heteroagg.plots): every figure function writes a non-empty PNG from small
ballistic results; the data helpers compute the right binned means/std and ⟨φ_A⟩(t) on
hand-made tables; runs load from result directories and from a sweep."""

from types import SimpleNamespace

import heteroagg as ha
import numpy as np
import polars as pl
import pytest
from heteroagg import plots

FAST = dict(n_particles=50, strain_end=8e3, encounter_model="ballistic", snapshot_every=20,
            surface_orientations=4, surface_darts=500)


@pytest.fixture(scope="module")
def results():
    out = []
    for x_a in (0.5, 0.85):
        for seed in (1, 2):
            out.append(ha.Simulation(ha.SimulationConfig(x_a=x_a, seed=seed, **FAST)).run())
    fast = ha.PhysicalParams(shear_rate=50.0)
    out.append(ha.Simulation(ha.SimulationConfig(x_a=0.5, seed=1, **FAST), fast).run())
    homo = ha.PhysicalParams(psi_a=0.0, psi_b=0.0)
    out.append(ha.Simulation(ha.SimulationConfig(x_a=0.5, seed=3, **FAST), homo).run())
    return out


def _png(fig_or_ax, path):
    fig = getattr(fig_or_ax, "figure", fig_or_ax)
    fig.savefig(path)
    plots._pyplot().close(fig)
    assert path.stat().st_size > 2000
    with open(path, "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"


def _fake_map(pa, pb, radius):
    """A map whose aggregated nodes are the grid cells inside the quarter circle `radius`."""
    n, side = 8, 2.4
    c = (np.arange(n) + 0.5) * side / n
    x, y = (v.ravel() for v in np.meshgrid(c, c))
    inside = np.hypot(x, y) < radius
    table = pl.DataFrame({"x": x, "y": y,
                          "outcome": np.where(inside, "aggregated", "missed")})
    cell = side / n
    eta = float(np.sum(y[inside]) * cell**2 / (8 / 3))
    return SimpleNamespace(psi_alpha=pa, psi_beta=pb, side=side, efficiency=eta, table=table)


@pytest.mark.parametrize("name", ["monomer_decay", "mean_size", "size_classes", "gallery",
                                  "surface", "surface_accessible", "coordination", "angle",
                                  "anisotropy", "mass_radius"])
def test_figures_write_png(results, name, tmp_path):
    hetero, _ = plots.split_homoaggregation(results)
    draw = {
        "monomer_decay": lambda: plots.plot_monomer_decay(hetero, eta_ab=None),
        "mean_size": lambda: plots.plot_mean_size(hetero),
        "size_classes": lambda: plots.plot_size_classes(hetero[2:4]),
        "gallery": lambda: plots.plot_cluster_gallery(results, per_composition=2),
        "surface": lambda: plots.plot_surface_composition(results),
        "surface_accessible": lambda: plots.plot_surface_composition(
            results, column="phi_a_accessible"),
        "coordination": lambda: plots.plot_coordination(results),
        "angle": lambda: plots.plot_three_particle_angle(results),
        "anisotropy": lambda: plots.plot_shape_anisotropy(results),
        "mass_radius": lambda: plots.plot_mass_radius(results, p_min=5),
    }[name]
    _png(draw(), tmp_path / f"{name}.png")


def test_shape_columns_come_from_the_stored_coordinates(results):
    from heteroagg import analysis
    from heteroagg.plots_figures import _cluster_rows

    r = results[2]  # x_A = 0.85, seed 1
    rows = _cluster_rows([r], shape=True)
    assert rows.height == r.clusters.height and rows["anisotropy"].null_count() == 0
    last = rows.filter(pl.col("snapshot") == rows["snapshot"].max()).sort("size").row(
        -1, named=True)
    p = r.particles.filter((pl.col("snapshot") == last["snapshot"]) & (pl.col("id") == last["id"]))
    xyz = p.select("x", "y", "z").to_numpy()
    assert last["size"] == p.height >= 3
    assert last["anisotropy"] == pytest.approx(analysis.shape_anisotropy(xyz, 1.0, True), 1e-12)
    assert last["R_g1"] ** 2 + last["R_g2"] ** 2 + last["R_g3"] ** 2 == pytest.approx(
        last["r_g"] ** 2, rel=1e-12)


def test_efficiency_figures(tmp_path):
    maps = [_fake_map(0.0, 0.0, 1.0), _fake_map(0.002, 0.002, 0.6),
            _fake_map(0.04, -0.04, 2.2), _fake_map(0.01, -0.01, 1.5)]
    _png(plots.plot_efficiency_maps(maps[:2]), tmp_path / "a.png")
    ax = plots.plot_efficiency_curves(maps)
    lines = [ln for ln in ax.get_lines() if ln.get_label().startswith(("like", "unlike"))]
    like = next(ln for ln in lines if ln.get_label().startswith("like"))
    unlike = next(ln for ln in lines if ln.get_label().startswith("unlike"))
    np.testing.assert_allclose(like.get_xdata(), [0.0, 2.0])
    np.testing.assert_allclose(unlike.get_xdata(), [10.0, 40.0])
    np.testing.assert_allclose(unlike.get_ydata(), [maps[3].efficiency, maps[2].efficiency])
    _png(ax, tmp_path / "c.png")
    with pytest.raises(ValueError, match="maps"):
        plots.plot_efficiency_maps([])


def test_homoaggregation_split(results):
    hetero, homo = plots.split_homoaggregation(results)
    assert len(homo) == 1 and len(hetero) == 5
    ax = plots.plot_three_particle_angle(results)
    assert any("homoaggregation" in t.get_text() for t in ax.get_legend().get_texts())
    plots._pyplot().close("all")


def test_binned_structure_hand_made():
    df = pl.DataFrame({
        "x_a": [0.5] * 7 + [0.85] * 3,
        "shear_rate": [10.0] * 10,
        "size": [2, 2, 3, 5, 6, 7, 12, 2, 4, 4],
        "n_c_minority": [1.0, 2.0, 1.5, 2.0, np.nan, 3.0, 4.0, 1.0, 2.0, 3.0],
    })
    out = plots.binned_structure(df, "n_c_minority", bins=[2, 3, 5, 10, 20])
    a = out.filter(pl.col("x_a") == 0.5)
    assert a["p_lo"].to_list() == [2, 3, 5, 10]
    assert a["count"].to_list() == [2, 1, 2, 1]           # NaN left out of [5, 10)
    np.testing.assert_allclose(a["mean"], [1.5, 1.5, 2.5, 4.0])
    np.testing.assert_allclose(a["std"], [np.std([1.0, 2.0]), 0.0, np.std([2.0, 3.0]), 0.0])
    np.testing.assert_allclose(a["p_mean"], [2.0, 3.0, 6.0, 12.0])
    b = out.filter(pl.col("x_a") == 0.85)
    assert b["p_lo"].to_list() == [2, 3]
    np.testing.assert_allclose(b["mean"], [1.0, 2.5])
    np.testing.assert_allclose(b["std"], [0.0, 0.5])
    with pytest.raises(ValueError, match="bins"):
        plots.binned_structure(df, "n_c_minority", bins=[3, 2])
    with pytest.raises(ValueError, match="column"):
        plots.binned_structure(df, "nope")


def test_phi_a_timeseries_hand_made():
    def run(seed, phis):
        clusters = pl.DataFrame({"snapshot": [0, 0, 1, 1], "encounter": [100, 100, 200, 200],
                                 "size": [2, 3, 4, 2], "phi_a": phis})
        events = pl.DataFrame({"encounter": np.arange(200), "strain": np.arange(200) * 2.0})
        return SimpleNamespace(clusters=clusters, events=events,
                               config=SimpleNamespace(x_a=0.8, seed=seed),
                               params={"shear_rate": 10.0, "psi_a": 0.04, "psi_b": -0.04})
    r1, r2 = run(1, [0.5, 0.7, 0.8, 0.9]), run(2, [0.4, 0.6, 1.0, 0.9])
    out = plots.phi_a_timeseries([r1, r2])
    assert out["snapshot"].to_list() == [0, 1]
    # per run: mean over the snapshot's clusters; then mean over runs
    np.testing.assert_allclose(out["phi_a"], [(0.6 + 0.5) / 2, (0.85 + 0.95) / 2])
    # strain of the encounter that completed the snapshot (index encounter − 1)
    np.testing.assert_allclose(out["strain"], [198.0, 398.0])
    np.testing.assert_allclose(out["time"], [19.8, 39.8])


def test_load_runs_and_write_figures(results, tmp_path):
    runs = tmp_path / "runs"
    for k, r in enumerate(results):
        r.write_parquet(runs / f"run{k}")
    loaded = plots.load_runs(runs)
    assert len(loaded) == len(results)
    assert {(r.config.x_a, r.seed) for r in loaded} == {(r.config.x_a, r.seed) for r in results}
    written = plots.write_figures(runs, tmp_path / "fig", formats=("png",))
    assert written["fig3_efficiency"] == []
    for name in ("fig2_potentials", "fig4_monomer_decay", "fig5_mean_size",
                 "fig6_size_classes", "fig7_clusters", "fig8_surface_composition",
                 "fig9_coordination", "fig10_three_particle_angle", "mass_radius"):
        assert len(written[name]) == 1 and written[name][0].stat().st_size > 2000, name
    with pytest.raises(ValueError, match="runs"):
        plots.load_runs(tmp_path / "missing")


def test_public_place():
    for name in ("plot_pair_potentials", "plot_monomer_decay", "plot_cluster_3d",
                 "plot_cluster_projection", "plot_coordination", "write_figures"):
        assert name in plots.__all__ and callable(getattr(plots, name))


def test_mass_radius_fit_is_fractal_dimension(results):
    from heteroagg.analysis import fractal_dimension, last_appearances
    from heteroagg.plots_mc import group_results

    hetero, _ = plots.split_homoaggregation(results)
    ax = plots.plot_mass_radius(hetero, p_min=5)
    labels = [ln.get_label() for ln in ax.lines if ln.get_label().startswith("d_f")]
    groups = group_results(hetero)
    expected = []
    for rs in groups.values():
        tables = [r.clusters for r in rs]
        if sum(int((last_appearances(t)["size"] >= 5).sum())
               for t in tables) >= 3:
            f = fractal_dimension(tables, 5)
            expected.append(f"d_f = {f.d_f:.2f} ± {f.d_f_error:.2f} (P ≥ 5, {f.clusters} "
                            f"clusters, R² = {f.r_squared:.2f})")
    assert expected and labels == expected
    # every aggregate once: the dots are the last appearances of all clusters of the group
    dots = [ln for ln in ax.lines if ln.get_linestyle() == "None"]
    n_last = [sum(r.clusters["id"].n_unique() for r in rs) for rs in groups.values()]
    assert [ln.get_xdata().size for ln in dots] == n_last
