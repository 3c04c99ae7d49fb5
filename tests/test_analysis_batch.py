"""analyse_clusters on a particles table: row by row equal to the single-cluster functions and
to brute-force references."""

import numpy as np
import polars as pl
import pytest
from _clusters import A, B, brute_angles, brute_contacts, octahedron, random_cluster
from heteroagg import analysis as an


def _table():
    clusters = {
        (0, 3): octahedron(),
        (0, 1): (np.array([[0.0, 0, 0], [1.9999, 0, 0], [3.9998, 0, 0]]), np.array([A, B, A])),
        (0, 2): (np.array([[5.0, 5, 5]]), np.array([B])),  # monomer
        (1, 0): random_cluster(30, 1),
        (1, 4): (random_cluster(12, 2)[0], np.zeros(12, dtype=np.int64)),  # no B
        (2, 0): random_cluster(50, 3),
    }
    rows = []
    for (snap, agg), (pos, t) in clusters.items():
        shift = np.array([10.0 * agg, -3.0 * snap, 0.0])
        for p, ti in zip(pos + shift, t, strict=True):
            rows.append((snap, agg, int(ti), *p))
    rng = np.random.default_rng(0)
    rows = [rows[i] for i in rng.permutation(len(rows))]  # unsorted input
    df = pl.DataFrame(rows, schema=["snapshot", "aggregate", "type", "x", "y", "z"], orient="row")
    return df, clusters


def test_rows_match_single_cluster_functions():
    df, clusters = _table()
    opts = dict(orientations=12, darts=3000, seed=5)
    res = an.analyse_clusters(df, 1.0, methods=("paper", "accessible"), **opts)
    keys = sorted(k for k, (p, _) in clusters.items() if len(p) >= 2)
    assert list(zip(res["snapshot"], res["aggregate"], strict=True)) == keys
    for row, key in zip(res.iter_rows(named=True), keys, strict=True):
        # Same particles in the table's row order within the cluster.
        sub = df.filter((pl.col("snapshot") == key[0]) & (pl.col("aggregate") == key[1]))
        pos, t = sub.select("x", "y", "z").to_numpy(), sub["type"].to_numpy()
        nc = brute_contacts(pos, 1.0, 0.0).sum(axis=1)
        counts = (len(t), int(np.sum(t == A)), int(np.sum(t == B)))
        assert (row["P"], row["n_A"], row["n_B"]) == counts
        assert row["R_outer"] == pytest.approx(an.outer_radius(pos, 1.0), rel=1e-13)
        assert row["R_g"] == pytest.approx(an.radius_of_gyration(pos), rel=1e-13)
        th = brute_angles(pos, t, 1.0, 0.0)
        assert row["n_theta"] == th.size
        if np.any(t == B):
            assert row["n_c_minority_mean"] == pytest.approx(nc[t == B].mean(), rel=1e-14)
        else:
            assert row["n_c_minority_mean"] is None
        if th.size:
            assert row["theta_mean"] == pytest.approx(th.mean(), abs=1e-10)
            assert row["theta_std"] == pytest.approx(th.std(), abs=1e-9)
        else:
            assert row["theta_mean"] is None and row["theta_std"] is None
        assert 0.0 <= row["phi_a"] <= 1.0 and 0.0 <= row["phi_a_accessible"] <= 1.0
    # Row 0 uses the same random streams as a single call with the same seed.
    first = df.filter((pl.col("snapshot") == keys[0][0]) & (pl.col("aggregate") == keys[0][1]))
    single = an.surface_composition(
        first.select("x", "y", "z").to_numpy(), first["type"].to_numpy(), 1.0, **opts
    )
    assert res["phi_a"][0] == single
    # Octahedron row: buried B.
    octa = res.filter((pl.col("snapshot") == 0) & (pl.col("aggregate") == 3)).row(0, named=True)
    assert octa["n_c_minority_mean"] == 6.0 and octa["phi_a_accessible"] == 1.0
    assert octa["theta_mean"] == pytest.approx((12 * 90 + 3 * 180) / 15, abs=1e-10)
    no_b = res.filter(pl.col("n_B") == 0).row(0, named=True)
    assert no_b["phi_a"] == 1.0


def test_options_and_schema():
    df, _ = _table()
    res = an.analyse_clusters(df, 1.0, orientations=4, darts=500, min_size=1)
    assert res.height == 6
    assert res["phi_a_accessible"].null_count() == 6
    mono = res.filter(pl.col("P") == 1).row(0, named=True)
    assert mono["phi_a"] == 0.0 and mono["R_outer"] == 1.0 and mono["R_g"] == 0.0
    assert an.analyse_clusters(df, 1.0, methods=(), min_size=1000).height == 0
    res2 = an.analyse_clusters(
        df.with_columns(pl.col("type").replace_strict({0: "A", 1: "B"}, return_dtype=pl.String)),
        1.0,
        orientations=4,
        darts=500,
        min_size=1,
    )
    assert res2.equals(res)
    sph = an.analyse_clusters(df, 1.0, methods=(), include_sphere_inertia=True)
    plain = an.analyse_clusters(df, 1.0, methods=())
    np.testing.assert_allclose(sph["R_g"] ** 2, plain["R_g"] ** 2 + 0.6, rtol=1e-13)
    assert sph["phi_a"].null_count() == sph.height
