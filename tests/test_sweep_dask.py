"""A sweep on a real Dask cluster (2 worker processes) writes the same dataset as the local
process pool."""

import os

import polars as pl
import pytest
from heteroagg.config import PhysicalParams, SimulationConfig
from heteroagg.simulation import without_timings
from heteroagg.sweep import TABLES, load_sweep, read_manifest, run_sweep

distributed = pytest.importorskip("dask.distributed")


def _runs():
    cfgs = [
        SimulationConfig(
            x_a=x, n_particles=30, seed=s, strain_end=2e4, encounter_model="ballistic",
            surface_orientations=4, surface_darts=300,
        )
        for x in (0.5, 0.85)
        for s in (1, 2)
    ]
    return cfgs + [(cfgs[0], PhysicalParams(shear_rate=50.0))]


def _dataset(out, table):
    df = load_sweep(out, table).collect()
    if table == "events":  # wall-clock time per encounter is not reproducible
        df = without_timings(df)
    return df.sort(df.columns)


def test_dask_cluster_matches_local_pool(tmp_path):
    runs = _runs()
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        dask_paths = run_sweep(runs, tmp_path / "dask", executor=client.get_executor())
        # the runs executed in the cluster's worker processes, not here
        pids = {read_manifest(p)["pid"] for p in dask_paths}
        workers = client.run(lambda: __import__("os").getpid())
    local_paths = run_sweep(runs, tmp_path / "local", max_workers=2)

    assert [p.name for p in dask_paths] == [p.name for p in local_paths]
    assert pids <= set(workers.values()) and os.getpid() not in pids
    for table in TABLES:
        a, b = _dataset(tmp_path / "dask", table), _dataset(tmp_path / "local", table)
        assert a.height > 0, table
        assert a.equals(b), table
    ts = _dataset(tmp_path / "dask", "timeseries")
    assert ts["run_id"].n_unique() == 5
    assert set(ts["shear_rate"].unique()) == {10.0, 50.0}
    assert all(read_manifest(p)["status"] == "done" for p in dask_paths)
    # Dask worker processes run each realization with one Rust thread (unless set otherwise)
    threads = os.environ.get("RAYON_NUM_THREADS", "1")
    assert all(read_manifest(p)["rayon_num_threads"] == threads for p in dask_paths)
    assert pl.scan_parquet(tmp_path / "dask" / "events", hive_partitioning=True).select(
        pl.len()
    ).collect().item() == _dataset(tmp_path / "local", "events").height
