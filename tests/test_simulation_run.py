"""Simulation runs with the ballistic model: table schemas, Parquet round trip with metadata,
checkpoints (resume equals an uninterrupted run, Ctrl-C path, corrupt/mismatched files),
parallel realizations independent of the thread count."""

import json

import heteroagg as ha
import numpy as np
import polars as pl
import pyarrow.parquet as pq
import pytest
from _resume import interrupt_after_first_chunk
from heteroagg import Simulation, SimulationConfig
from heteroagg.simulation import without_timings

CFG = SimulationConfig(x_a=0.8, n_particles=120, seed=5, strain_end=8e3,
                       encounter_model="ballistic", sample_every=5, snapshot_every=40,
                       surface_orientations=4, surface_darts=500)


def drop_wall(df):
    return without_timings(df)


def assert_same(a, b):
    for name in ("timeseries", "events", "clusters", "particles"):
        assert drop_wall(getattr(a, name)).equals(drop_wall(getattr(b, name))), name


@pytest.fixture(scope="module")
def result():
    return Simulation(CFG).run()


def test_tables_schema(result):
    ts = result.timeseries
    assert ts.columns == ["encounter", "strain", "time", "aggregation_events", "n_aggregates",
                          "volume", "mean_size", "monomer_a", "monomer_b", "small", "large"]
    assert ts["encounter"].to_list()[:3] == [0, 5, 10]
    assert ts.row(0, named=True)["monomer_a"] == 1.0
    # ΔV0 = N0 (4/3)πa³/φ in m³; time = strain/γ̇ (10 s⁻¹ default)
    assert ts["volume"][0] == pytest.approx(120 * 4 / 3 * np.pi * (500e-9) ** 3 / 1e-4, rel=1e-12)
    assert np.allclose(ts["time"].to_numpy() * 10.0, ts["strain"].to_numpy(), rtol=1e-14)
    assert ts["strain"].max() <= CFG.strain_end
    ev = result.events
    assert ev.columns == ["encounter", "time", "strain", "id_i", "id_j", "size_i", "size_j",
                          "n_a_i", "n_b_i", "n_a_j", "n_b_j", "offset_x", "offset_y", "outcome",
                          "id_product", "steps", "encounter_strain", "wall_time", "cpu_time"]
    assert ev["outcome"].dtype == pl.Enum(["aggregated", "missed", "timeout"])
    assert (ev["outcome"] == "aggregated").all() and ev["id_product"].null_count() == 0
    assert ((ev["n_a_i"] + ev["n_b_i"]) == ev["size_i"]).all()
    # offsets inside the cross section ζ(R_i + R_j), R = P^{1/3} (units of a)
    cube_root = [ev[c].cast(pl.Float64) ** (1 / 3) for c in ("size_i", "size_j")]
    rho = 1.2 * (cube_root[0] + cube_root[1])
    assert ((ev["offset_x"] ** 2 + ev["offset_y"] ** 2).sqrt() <= rho).all()
    cl = result.clusters
    assert cl.columns == ["snapshot", "encounter", "id", "size", "n_a", "n_b", "r_outer", "r_g",
                          "n_c_minority", "theta_mean", "theta_std", "n_theta", "phi_a",
                          "phi_a_accessible"]
    assert (cl["size"] >= 2).all() and (cl["encounter"] % 40 == 0).all()
    pt = result.particles
    assert pt.columns == ["snapshot", "id", "index", "type", "x", "y", "z"]
    assert pt.height == cl["size"].sum()
    # each snapshot cluster is centred on its centre of mass
    com = pt.group_by(["snapshot", "id"]).agg(pl.col("x").mean().abs(), pl.col("y").mean().abs())
    assert com["x"].max() < 1e-9 and com["y"].max() < 1e-9
    assert result.seed == 5 and result.stop_reason == "strain_end" and result.complete


def test_parquet_round_trip(result, tmp_path):
    out = result.write_parquet(tmp_path / "res")
    back = ha.read_results(out)
    assert back.config == result.config and back.seed == 5
    assert back.params["radius"] == 500e-9 and back.stop_reason == "strain_end"
    for name in ("timeseries", "events", "clusters", "particles"):
        assert getattr(back, name).equals(getattr(result, name)), name
    md = pq.read_schema(out / "events.parquet").metadata
    assert json.loads(md[b"heteroagg.config"])["x_a"] == 0.8
    assert md[b"heteroagg.seed"] == b"5" and md[b"heteroagg.version"] == ha.__version__.encode()
    assert not list(out.glob(".*tmp*"))
    # rewriting over an existing directory works (files replaced atomically)
    result.write_parquet(out)
    (out / "clusters.parquet").unlink()
    with pytest.raises(ValueError, match="directory"):
        ha.read_results(out)


def test_resume_equals_uninterrupted(result, tmp_path):
    ck = tmp_path / "run.ckpt"
    calls = interrupt_after_first_chunk(CFG, ck, 37)
    assert ck.exists() and calls == [37]
    resumed = Simulation.resume(ck)
    assert_same(resumed, result)
    # run(resume=True) on a finished checkpoint returns the same complete result
    again = Simulation(CFG).run(checkpoint=ck, resume=True)
    assert_same(again, result)


def test_bad_checkpoints(tmp_path):
    ck = tmp_path / "a.ckpt"
    sim = Simulation(CFG.replace(max_encounters=30))
    sim.run(checkpoint=ck)
    with pytest.raises(ValueError, match="different configuration.*seed"):
        Simulation(CFG.replace(max_encounters=30, seed=6)).run(checkpoint=ck, resume=True)
    data = bytearray(ck.read_bytes())
    data[len(data) // 2] ^= 0xFF
    ck.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="corrupt checkpoint"):
        Simulation.resume(ck)
    with pytest.raises(ValueError, match="checkpoint"):
        Simulation.resume(tmp_path / "missing.ckpt")


def test_wall_time_limit_and_max_encounters(tmp_path):
    r = Simulation(CFG.replace(max_encounters=25)).run()
    assert r.events.height == 25 and r.stop_reason == "max_encounters"
    cfg = CFG.replace(strain_end=1e7, wall_time_limit=0.05, n_particles=400)
    ck = tmp_path / "w.ckpt"
    part = Simulation(cfg).run(checkpoint=ck)
    assert part.stop_reason == "wall_time_limit" and not part.complete and ck.exists()


def test_sd_dem_runs_real_encounters():
    """A few SD-DEM encounters of monomers: DEM steps are taken, and every aggregated encounter
    leaves a bonded pair at the DMT equilibrium overlap (|h| well under 1 nm = 0.002 a)."""
    cfg = CFG.replace(encounter_model="sd-dem", n_particles=6, x_a=0.5, max_encounters=4,
                      snapshot_every=1)
    r = Simulation(cfg).run()
    assert r.events.height == 4
    assert (r.events["steps"] > 0).all()
    agg = r.events.filter(pl.col("outcome") == "aggregated")
    for row in r.clusters.filter(pl.col("size") == 2).iter_rows(named=True):
        sel = (pl.col("snapshot") == row["snapshot"]) & (pl.col("id") == row["id"])
        p = r.particles.filter(sel)
        xyz = p.select("x", "y", "z").to_numpy()
        gap = np.linalg.norm(xyz[1] - xyz[0]) - 2.0
        assert -0.002 < gap <= 0.0
    assert set(r.events["outcome"].cast(pl.Utf8)) <= {"aggregated", "missed", "timeout"}
    assert agg.height == r.events["id_product"].is_not_null().sum()


def test_realizations_parallel_equals_sequential(result):
    seeds = [5, 11, 12]
    par = ha.run_realizations(CFG, seeds, threads=2)
    one = ha.run_realizations(CFG, seeds, threads=1)
    assert [r.seed for r in par] == seeds
    for a, b in zip(par, one, strict=True):
        assert_same(a, b)
    assert_same(par[0], result)
    assert not par[1].timeseries.equals(par[2].timeseries)
    with pytest.raises(ValueError, match="seeds"):
        ha.run_realizations(CFG, [-1])
    with pytest.raises(ValueError, match="threads"):
        ha.run_realizations(CFG, [1], threads=0)


def test_params_object(tmp_path):
    class P:
        radius = 1e-6
        shear_rate = 50.0

    r = Simulation(CFG.replace(max_encounters=20), P()).run()
    assert np.allclose(r.timeseries["time"].to_numpy() * 50.0, r.timeseries["strain"].to_numpy())
    assert r.timeseries["volume"][0] == pytest.approx(120 * 4 / 3 * np.pi * 1e-18 / 1e-4)
    class Bad:
        radius = -1.0
        shear_rate = 10.0

    with pytest.raises(ValueError, match="radius"):
        Simulation(CFG, Bad())


def test_progress_bar_runs(capsys):
    r = Simulation(CFG.replace(max_encounters=20)).run(progress=True)
    assert r.events.height == 20


def test_periodic_checkpoints(tmp_path):
    ck = tmp_path / "p.ckpt"
    seen = []
    sim = Simulation(CFG.replace(checkpoint_every=1e-9))
    sim.chunk_events = 10

    def cb(progress):
        seen.append((progress["encounters"], ck.exists()))

    sim.run(checkpoint=ck, callback=cb)
    # the checkpoint is written after the first chunk already (before the run ends)
    assert seen[0] == (10, False) and seen[1] == (20, True)
