"""Aggregation efficiency maps (SPEC §5): eq 10, determinism, I/O, and the paper's statements."""

from dataclasses import replace

import heteroagg as ha
import numpy as np
import polars as pl
import pytest
from heteroagg.efficiency import evaluate_nodes, read_efficiency_map


@pytest.fixture(scope="module")
def phys():
    return ha.PhysicalParams()


@pytest.fixture(scope="module")
def unlike8(phys):
    return ha.efficiency_map(0.04, -0.04, phys, grid=8, threads=2)


def test_efficiency_is_eq10_of_the_table(unlike8):
    m = unlike8
    t = m.table
    assert t.height == 64
    assert set(t.columns) >= {"x", "y", "outcome", "steps", "strain", "wall_s"}
    cell = 2.4 / 8
    # Nodes are the cell centres of (0, 2.4)².
    assert np.allclose(np.unique(t["x"].to_numpy()), (np.arange(8) + 0.5) * cell)
    agg = t.filter(pl.col("outcome") == "aggregated")
    eta = agg["y"].sum() * cell**2 / (2.0**3 / 3.0)
    assert m.efficiency == pytest.approx(eta, rel=1e-12)
    assert 0.0 < m.efficiency < 1.0


def test_results_do_not_depend_on_threads(phys, unlike8):
    m1 = ha.efficiency_map(0.04, -0.04, phys, grid=8, threads=1, chunks=3)
    assert m1.table["outcome"].to_list() == unlike8.table["outcome"].to_list()
    assert np.array_equal(m1.table["steps"].to_numpy(), unlike8.table["steps"].to_numpy())
    assert np.array_equal(m1.table["strain"].to_numpy(), unlike8.table["strain"].to_numpy())
    assert m1.efficiency == unlike8.efficiency


def test_like_pairs_at_40mV_never_aggregate(phys):
    m = ha.efficiency_map(0.04, 0.04, phys, grid=6, threads=2)
    assert m.efficiency == 0.0
    assert "aggregated" not in m.counts


def test_write_parquet_roundtrip_and_plot(tmp_path, unlike8):
    import matplotlib

    matplotlib.use("Agg")
    p = tmp_path / "map.parquet"
    unlike8.write_parquet(p)
    assert not [f for f in tmp_path.iterdir() if f.name.startswith(".tmp-")]
    m = read_efficiency_map(p)
    assert m.efficiency == unlike8.efficiency
    assert m.psi_alpha == 0.04 and m.psi_beta == -0.04 and m.grid == 8
    assert m.params["radius"] == 500e-9
    assert m.version == ha.__version__
    assert m.table.equals(unlike8.table)
    ax = unlike8.plot()
    assert ax.get_xlabel() == "x / a"


def test_adaptive_efficiency_consistent_with_grid(phys, unlike8):
    m = ha.efficiency_map(0.04, -0.04, phys, grid=8, threads=2, adaptive=True,
                          adaptive_columns=8, adaptive_tol=0.01)
    assert m.adaptive and m.efficiency_error is not None
    assert m.boundary.height > 0
    # The 8×8 grid resolves eq 10 to about a cell: |Δη| ≲ Σ_boundary y ΔA/2 / (8/3).
    cell = 2.4 / 8
    tol = 0.5 * 2.4 * 2.4 * cell / (8 / 3) + m.efficiency_error
    assert abs(m.efficiency - unlike8.efficiency) < tol


def test_invalid_arguments(phys):
    with pytest.raises(ValueError, match="grid"):
        ha.efficiency_map(0.04, -0.04, phys, grid=0)
    with pytest.raises(ValueError, match="threads"):
        ha.efficiency_map(0.04, -0.04, phys, grid=2, threads=0)
    with pytest.raises(ValueError, match="psi_alpha"):
        evaluate_nodes(float("nan"), 0.0, [1.0], [1.0], phys)


def test_efficiency_curve_table(phys):
    df = ha.efficiency_curve([0.04], like=True, params=phys, grid=4, threads=2)
    assert df.columns[:4] == ["psi", "psi_alpha", "psi_beta", "like"]
    assert df["efficiency"][0] == 0.0


@pytest.mark.slow
def test_paper_like_threshold_5mV_at_10_per_s(phys):
    m = ha.efficiency_map(0.005, 0.005, phys, grid=20)
    assert m.efficiency == 0.0


def test_like_threshold_rises_with_shear_rate(phys):
    """Paper: the stabilising potential rises slightly with the shear rate. On a 12×12 grid the
    like-pair efficiency vanishes between 4.0 and 4.5 mV at 10 s⁻¹ but only between 5 and 6 mV
    at 50 s⁻¹ (docs/physics.md): at 4.5 mV the 10 s⁻¹ map is empty, the 50 s⁻¹ map is not."""
    e10 = ha.efficiency_map(0.0045, 0.0045, phys, grid=12, threads=2).efficiency
    fast = replace(phys, shear_rate=50.0)
    e50 = ha.efficiency_map(0.0045, 0.0045, fast, grid=12, threads=2).efficiency
    assert e10 == 0.0
    assert e50 > 0.05
