"""Gyration tensor, principal radii of gyration and relative shape anisotropy κ², against numpy's
symmetric eigen-solver on random clusters and the analytic values of constructed shapes."""

import numpy as np
import polars as pl
import pytest
from _clusters import octahedron, random_cluster
from heteroagg import analysis as an


def _numpy_moments(pos, own=0.0):
    d = pos - pos.mean(axis=0)
    s = d.T @ d / len(pos) + own * np.eye(3)
    return s, np.linalg.eigvalsh(s)


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("inertia", [False, True])
def test_random_clusters_against_numpy(seed, inertia):
    # Independent reference: numpy's LAPACK eigvalsh of the tensor built with numpy. The Rust
    # path uses nalgebra's Jacobi-type solver; both are backward stable, so agreement to
    # ~1e-12 of the largest moment is expected (moments here are O(10) a²).
    pos, _ = random_cluster(40, seed)
    s, lam = _numpy_moments(pos, 0.2 if inertia else 0.0)
    np.testing.assert_allclose(an.gyration_tensor(pos, 1.0, inertia), s, rtol=0, atol=1e-12)
    np.testing.assert_allclose(an.principal_radii(pos, 1.0, inertia) ** 2, lam, atol=1e-11)
    kappa = 1 - 3 * (lam[0] * lam[1] + lam[1] * lam[2] + lam[2] * lam[0]) / lam.sum() ** 2
    assert an.shape_anisotropy(pos, 1.0, inertia) == pytest.approx(kappa, abs=1e-12)
    assert np.sum(an.principal_radii(pos, 1.0, inertia) ** 2) == pytest.approx(
        an.radius_of_gyration(pos, 1.0, inertia) ** 2, rel=1e-13
    )


@pytest.mark.parametrize("n", [2, 5, 12])
def test_straight_chain_is_a_rod(n):
    pos = np.array([[0.0, 0.0, 2.0 * i] for i in range(n)]) @ _rotation().T
    r = an.principal_radii(pos)
    assert r[:2] == pytest.approx([0, 0], abs=1e-6)  # sqrt of round-off-sized moments
    assert r[2] == pytest.approx(2.0 * np.sqrt((n * n - 1) / 12), rel=1e-13)
    assert an.shape_anisotropy(pos) == pytest.approx(1.0, abs=1e-12)


def test_isotropic_and_planar_shapes():
    pos, _ = octahedron()
    pos = pos @ _rotation().T
    assert an.shape_anisotropy(pos) == pytest.approx(0.0, abs=1e-12)
    r = an.principal_radii(pos)
    assert np.ptp(r) < 1e-12
    # Regular hexagon in a plane: moments (0, λ, λ), κ² = 1/4.
    ang = np.arange(6) * np.pi / 3
    hexagon = np.c_[2 * np.cos(ang), 2 * np.sin(ang), np.zeros(6)] @ _rotation().T
    assert an.shape_anisotropy(hexagon) == pytest.approx(0.25, abs=1e-12)
    # A lone sphere: undefined without the sphere's own inertia, isotropic with it.
    one = np.array([[1.0, 2.0, 3.0]])
    assert np.isnan(an.shape_anisotropy(one))
    assert an.shape_anisotropy(one, 0.5, include_sphere_inertia=True) == pytest.approx(0, abs=1e-15)
    np.testing.assert_allclose(an.principal_radii(one, 0.5, True), np.sqrt(0.05))


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="radius"):
        an.principal_radii(np.zeros((2, 3)), radius=-1.0)
    with pytest.raises(ValueError, match="positions"):
        an.shape_anisotropy(np.zeros((0, 3)))
    with pytest.raises(ValueError, match="positions"):
        an.gyration_tensor(np.array([[0.0, np.nan, 0.0]]))


def test_batch_columns_and_compute_object():
    clusters = [random_cluster(30, s) for s in (4, 5)]
    rows = [
        (0, k, int(t), *p)
        for k, (pos, types) in enumerate(clusters)
        for p, t in zip(pos, types, strict=True)
    ]
    df = pl.DataFrame(rows, schema=["snapshot", "aggregate", "type", "x", "y", "z"], orient="row")
    res = an.analyse_clusters(df, 1.0, methods=())
    for row, (pos, types) in zip(res.iter_rows(named=True), clusters, strict=True):
        r = an.principal_radii(pos)
        assert [row["R_g1"], row["R_g2"], row["R_g3"]] == pytest.approx(r, rel=1e-13)
        assert row["anisotropy"] == pytest.approx(an.shape_anisotropy(pos), rel=1e-13)
        st = an.ClusterStructure(1.0, orientations=2, darts=100).compute(pos, types)
        np.testing.assert_array_equal(st.principal_radii, r)
        assert st.anisotropy == an.shape_anisotropy(pos)


def _rotation():
    # Rotation by 0.9 rad about (2, -1, 3)/|.| (Rodrigues), so no shape is axis-aligned.
    u = np.array([2.0, -1.0, 3.0]) / np.sqrt(14.0)
    k = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return np.eye(3) + np.sin(0.9) * k + (1 - np.cos(0.9)) * k @ k


def test_simulation_particles_table_is_accepted():
    # result.particles names the aggregate "id"; with the sphere term, R_g must equal the r_g the
    # engine stored in result.clusters for the same snapshot and aggregate.
    import heteroagg

    cfg = heteroagg.SimulationConfig(
        x_a=0.7, n_particles=60, seed=3, strain_end=5e3, encounter_model="ballistic",
        snapshot_every=20, surface_orientations=2, surface_darts=100,
    )
    res = heteroagg.Simulation(cfg).run()
    shape = an.analyse_clusters(res.particles, 1.0, methods=(), include_sphere_inertia=True)
    both = shape.join(
        res.clusters.select("snapshot", pl.col("id").cast(pl.Int64).alias("aggregate"), "r_g"),
        on=["snapshot", "aggregate"],
    )
    assert both.height == shape.height == res.clusters.height > 10
    np.testing.assert_allclose(both["R_g"], both["r_g"], rtol=1e-13)
    assert both["anisotropy"].is_between(0.0, 1.0).all()
