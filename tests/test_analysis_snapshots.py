"""Structure observables stored in the clusters table of a run (SPEC §7): the columns exist, equal
a direct heteroagg.analysis call on the stored coordinates of the snapshot with the snapshot's
seed, the dart seed is the documented splitmix64 mix, resume stays bit-exact, settings are
validated and part of the run identity."""

import heteroagg as ha
import numpy as np
import polars as pl
import pytest
from _resume import interrupt_after_first_chunk
from heteroagg import Simulation, SimulationConfig
from heteroagg import analysis as an
from heteroagg.simulation import snapshot_seed

CFG = SimulationConfig(x_a=0.7, n_particles=80, seed=11, strain_end=1.2e4,
                       encounter_model="ballistic", snapshot_every=25,
                       surface_orientations=6, surface_darts=800)
NEW = ["n_c_minority", "theta_mean", "theta_std", "n_theta", "phi_a", "phi_a_accessible"]
MASK = 2**64 - 1


def splitmix64(x):
    z = (x + 0x9E3779B97F4A7C15) & MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


@pytest.fixture(scope="module")
def result():
    return Simulation(CFG).run()


def test_columns(result):
    c = result.clusters
    for name in NEW:
        assert name in c.columns
    assert c.height > 0 and c["snapshot"].n_unique() >= 3
    assert (c["size"] >= 2).all()
    # rows of a snapshot are in increasing id
    assert c.group_by("snapshot").agg(pl.col("id").diff().drop_nulls().min() > 0)[
        "id"].fill_null(True).all()
    phi = c["phi_a"].to_numpy()
    assert np.all((phi >= 0) & (phi <= 1))


def test_seed_is_splitmix(result):
    for seed, s in [(0, 0), (11, 3), (2**63 + 5, 12345)]:
        want = splitmix64(splitmix64(seed) ^ ((s * 0x9E3779B97F4A7C15) & MASK))
        assert snapshot_seed(seed, s) == want


@pytest.mark.parametrize("which", [0, -1])
def test_equals_direct_analysis(result, which):
    c, p = result.clusters, result.particles
    snaps = c["snapshot"].unique().sort().to_list()
    s = snaps[which]
    rows = c.filter(pl.col("snapshot") == s).sort("id")
    parts = p.filter(pl.col("snapshot") == s).sort(["id", "index"]).rename({"id": "aggregate"})
    direct = an.analyse_clusters(parts, 1.0, contact_gap=1e-9, methods=("paper", "accessible"),
                                 orientations=CFG.surface_orientations,
                                 darts=CFG.surface_darts, seed=snapshot_seed(CFG.seed, s))
    assert direct["aggregate"].to_list() == rows["id"].cast(pl.Int64).to_list()
    pairs = {"n_c_minority": "n_c_minority_mean", "theta_mean": "theta_mean",
             "theta_std": "theta_std", "phi_a": "phi_a", "phi_a_accessible": "phi_a_accessible"}
    for ours, theirs in pairs.items():
        a = rows[ours].to_numpy()
        b = direct[theirs].fill_null(np.nan).to_numpy()
        np.testing.assert_array_equal(a, b, err_msg=ours)  # bit-identical, NaN where undefined
    assert rows["n_theta"].to_list() == direct["n_theta"].to_list()
    np.testing.assert_allclose(rows["r_outer"].to_numpy(), direct["R_outer"].to_numpy(),
                               rtol=1e-12)


def test_ballistic_contacts_are_counted(result):
    # Every particle of a ballistic cluster touches another one at 2a (to rounding): with the
    # default tolerance 1e-9 a every B has at least one contact ...
    c = result.clusters.filter(pl.col("n_b") > 0)
    assert (c["n_c_minority"] >= 1).all()
    # ... while a contact definition 1e-6 a inside touching finds none.
    neg = Simulation(CFG.replace(contact_gap=-1e-6 * 500e-9, max_encounters=60)).run()
    nc = neg.clusters.filter(pl.col("n_b") > 0)["n_c_minority"].to_numpy()
    assert nc.size and np.all(nc == 0)


def test_resume_bit_exact(result, tmp_path):
    ck = tmp_path / "run.ckpt"
    interrupt_after_first_chunk(CFG, ck, 41)
    resumed = Simulation.resume(ck)
    for name in ("clusters", "particles", "timeseries"):
        assert getattr(resumed, name).equals(getattr(result, name)), name
    # a checkpoint does not resume under other dart settings
    with pytest.raises(ValueError, match="surface_darts"):
        Simulation(CFG.replace(surface_darts=801)).run(checkpoint=ck, resume=True)


@pytest.mark.parametrize("field,value", [("surface_darts", 0), ("surface_orientations", 0),
                                         ("surface_orientations", 2**32),
                                         ("contact_gap", float("nan")),
                                         ("surface_darts", 1.5)])
def test_validation(field, value):
    with pytest.raises(ValueError, match=field):
        SimulationConfig(**{field: value})


def test_contact_gap_below_minus_two_radii():
    with pytest.raises(ValueError, match="contact_gap"):
        Simulation(CFG.replace(contact_gap=-1.1e-6)).run()


def test_parquet_round_trip(result, tmp_path):
    back = ha.read_results(result.write_parquet(tmp_path / "r"))
    assert back.clusters.equals(result.clusters)
    assert back.config == result.config
