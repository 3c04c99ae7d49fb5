"""Sweep output layout: hive partitions, per-run files, manifests, run identity, bad input."""

import hashlib
import json
from concurrent.futures import ThreadPoolExecutor

import polars as pl
import pytest
from heteroagg.config import PhysicalParams
from heteroagg.simulation import Simulation, SimulationConfig, without_timings
from heteroagg.sweep import (
    TABLES,
    load_sweep,
    manifest_path,
    partition_dir,
    read_manifest,
    run_id,
    run_sweep,
    sweep_status,
    table_path,
)


def tiny(x_a=0.5, seed=1, **kw):
    """A ballistic run of 30 primaries, ~100 encounters, a few ms."""
    kw.setdefault("strain_end", 2e4)
    kw.setdefault("surface_orientations", 4)
    kw.setdefault("surface_darts", 300)
    return SimulationConfig(
        x_a=x_a, n_particles=30, seed=seed, encounter_model="ballistic", **kw
    )


FAST = PhysicalParams(shear_rate=50.0)


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    """Sweep on the default process pool: 2 compositions × 2 seeds at 10 1/s as bare configs,
    plus one (config, params) pair at 50 1/s."""
    out = tmp_path_factory.mktemp("sweep")
    runs = [tiny(x, s) for x in (0.5, 0.85) for s in (1, 2)] + [(tiny(0.85, 1), FAST)]
    paths = run_sweep(runs, out, max_workers=2)
    return out, runs, paths


def test_layout_files_and_manifests(sweep_dir):
    out, runs, paths = sweep_dir
    default = PhysicalParams()
    assert len(paths) == len(runs)
    for run, path in zip(runs, paths, strict=True):
        cfg, phys = run if isinstance(run, tuple) else (run, default)
        rid = run_id(cfg, phys)
        assert path == manifest_path(out, rid)
        m = read_manifest(path)
        assert m["status"] == "done" and m["run_id"] == rid
        assert m["rayon_num_threads"] == "1"  # set by the pool initializer
        assert SimulationConfig.from_dict(m["config"]) == cfg
        assert PhysicalParams.from_dict(m["params"]) == phys
        for table in TABLES:
            f = table_path(out, table, cfg, phys)
            assert f.is_file()
            assert f.relative_to(out).as_posix() == m["files"][table]
            assert f.parent.relative_to(out / table) == partition_dir(cfg, phys)
        # no checkpoint or temporary file is left behind
    assert not any((out / "_checkpoints").iterdir())
    assert not any((out / "_tmp").iterdir())
    d = table_path(out, "timeseries", tiny(0.85, 1), FAST).parent.relative_to(out)
    assert d.as_posix() == "timeseries/x_a=0.85/shear_rate=50.0/seed=1"


def test_hive_columns_and_content(sweep_dir):
    """The hive scan has the partition keys as typed columns and each run's rows equal a direct
    run of the same configuration."""
    out, runs, _ = sweep_dir
    lf = pl.scan_parquet(out / "timeseries", hive_partitioning=True)
    schema = lf.collect_schema()
    assert schema["x_a"] == pl.Float64 and schema["shear_rate"] == pl.Float64
    assert schema["seed"] == pl.Int64 and schema["run_id"] == pl.String
    df = lf.collect()
    keys = set(df.select("x_a", "shear_rate", "seed").unique().iter_rows())
    assert keys == {(0.5, 10.0, 1), (0.5, 10.0, 2), (0.85, 10.0, 1), (0.85, 10.0, 2),
                    (0.85, 50.0, 1)}
    lazy = load_sweep(out).collect().select(df.columns).sort("run_id", "encounter")
    assert df.sort("run_id", "encounter").equals(lazy)

    cfg, phys = tiny(0.85, 1), FAST
    direct = Simulation(cfg, phys).run()
    for table in TABLES:
        got = (
            load_sweep(out, table)
            .filter(pl.col("run_id") == run_id(cfg, phys))
            .drop("run_id", "x_a", "shear_rate", "seed")
            .collect()
        )
        want = getattr(direct, table)
        if table == "events":  # wall-clock time of an encounter is not reproducible
            got, want = without_timings(got), without_timings(want)
        assert got.height > 0
        assert got.equals(want), table
    # the 50 1/s physical parameters reached the run: t = strain / γ̇
    ts = load_sweep(out).filter(pl.col("shear_rate") == 50.0).collect()
    assert ts["strain"].max() > 0
    assert (ts["time"] * 50.0 - ts["strain"]).abs().max() <= 1e-9 * ts["strain"].max()

    status = sweep_status(out)
    assert status.height == 5 and (status["status"] == "done").all()


def test_partition_values_round_trip(tmp_path):
    """Partition directory names parse back to exactly the same floats and ints."""
    xs = [0.5, 0.85, 0.1 + 0.2, 1.0, 0.0, 1 / 3]
    rates = [10.0, 50.0, 1e-5, 123456.789]
    expected = set()
    for i, (x, g) in enumerate(zip(xs, rates * 2, strict=False)):
        cfg, phys = tiny(x, seed=i), PhysicalParams(shear_rate=g)
        d = tmp_path / "timeseries" / partition_dir(cfg, phys)
        d.mkdir(parents=True)
        pl.DataFrame({"v": [i]}).write_parquet(d / "r.parquet")
        expected.add((x, g, i))
    got = set(load_sweep(tmp_path).select("x_a", "shear_rate", "seed").collect().iter_rows())
    assert got == expected
    # also with polars' own type inference on the plain directory scan
    lf = pl.scan_parquet(tmp_path / "timeseries", hive_partitioning=True)
    assert set(lf.select("x_a", "shear_rate", "seed").collect().iter_rows()) == expected


def test_run_id_definition_and_stability():
    """run_id = sha256 of the canonical JSON of config (without operational fields, without
    the plateau settings while the plateau stop is off and without the encounter tolerance at
    its default) and params, first 16 hex digits; equal
    for equal runs, independent of wall_time_limit and checkpoint_every, different for any
    change that alters the result."""
    cfg, phys = tiny(0.85, 3), PhysicalParams()
    body = {"config": cfg.to_dict(), "params": phys.to_dict()}
    del body["config"]["wall_time_limit"], body["config"]["checkpoint_every"]
    for k in ("stop_at_plateau", "plateau_fraction", "plateau_window", "plateau_hold"):
        del body["config"][k]
    del body["config"]["encounter_tolerance"]
    text = json.dumps(body, sort_keys=True, separators=(",", ":"))
    assert run_id(cfg, phys) == hashlib.sha256(text.encode()).hexdigest()[:16]
    assert run_id(cfg) == run_id(tiny(0.85, 3), PhysicalParams())
    assert run_id(cfg) == run_id(cfg.replace(wall_time_limit=5.0, checkpoint_every=1.0))
    variants = [
        cfg.replace(x_a=0.8),
        cfg.replace(seed=4),
        cfg.replace(n_particles=31),
        cfg.replace(strain_end=2.1e4),
        cfg.replace(encounter_model="sd-dem"),
        cfg.replace(sample_every=5),
        cfg.replace(stop_at_plateau=True),
        cfg.replace(encounter_tolerance=4e-4),
    ]
    ids = {run_id(c) for c in variants} | {run_id(cfg, phys.replace(shear_rate=50.0))}
    ids |= {run_id(cfg, phys.replace(kappa=2e8))}
    assert len(ids) == len(variants) + 2 and run_id(cfg) not in ids


def test_duplicates_run_once(tmp_path):
    cfg = tiny(0.5, 7)
    with ThreadPoolExecutor(1) as ex:
        paths = run_sweep([cfg, (cfg, None), (cfg, PhysicalParams())], tmp_path, executor=ex)
    assert len(set(paths)) == 1 and len(paths) == 3
    assert len(list((tmp_path / "timeseries").rglob("*.parquet"))) == 1


def test_bad_input(tmp_path):
    with pytest.raises(ValueError, match="configs"):
        run_sweep(tiny(), tmp_path)
    with pytest.raises(ValueError, match=r"configs\[1\]"):
        run_sweep([tiny(), {"x_a": 0.5}], tmp_path)
    with pytest.raises(ValueError, match=r"configs\[0\]"):
        run_sweep([(tiny(), "fast")], tmp_path)
    with pytest.raises(ValueError, match="params"):
        run_sweep([tiny()], tmp_path, params={"shear_rate": 10.0})
    with pytest.raises(ValueError, match="max_workers"):
        run_sweep([tiny()], tmp_path, max_workers=0)
    with pytest.raises(ValueError, match="table"):
        load_sweep(tmp_path, "nonsense")
    with pytest.raises(ValueError, match="out_dir"):
        load_sweep(tmp_path / "missing")


def test_runs_with_empty_tables_scan_together(tmp_path):
    """A run without encounters (empty events/clusters/particles) and a normal run form one
    readable dataset per table."""
    empty, full = tiny(0.5, 2, strain_end=1.0), tiny(0.5, 1)
    with ThreadPoolExecutor(2) as ex:
        run_sweep([empty, full], tmp_path, executor=ex)
    for table in TABLES:
        df = load_sweep(tmp_path, table).collect()
        assert set(df["run_id"]) <= {run_id(empty), run_id(full)}
        assert df.filter(pl.col("run_id") == run_id(full)).height > 0, table
    events = load_sweep(tmp_path, "events").collect()
    assert run_id(empty) not in set(events["run_id"])
    ts = load_sweep(tmp_path).filter(pl.col("run_id") == run_id(empty)).collect()
    assert ts.height == 1 and ts["encounter"].to_list() == [0]
