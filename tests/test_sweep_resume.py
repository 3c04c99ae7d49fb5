"""Sweep resume: finished runs are skipped, interrupted runs continue from their checkpoints."""

import time
from concurrent.futures import Executor, ThreadPoolExecutor

import polars as pl
import pytest
from heteroagg._core import McEngine
from heteroagg.config import PhysicalParams
from heteroagg.simulation import Simulation, SimulationConfig, without_timings
from heteroagg.sweep import (
    TABLES,
    checkpoint_path,
    load_sweep,
    manifest_path,
    read_manifest,
    run_id,
    run_sweep,
    table_path,
)


def tiny(x_a=0.5, seed=1, **kw):
    kw.setdefault("strain_end", 2e4)
    kw.setdefault("n_particles", 30)
    kw.setdefault("surface_orientations", 4)
    kw.setdefault("surface_darts", 300)
    return SimulationConfig(x_a=x_a, seed=seed, encounter_model="ballistic", **kw)


class NoSubmit(Executor):
    """An executor that fails if anything is submitted to it."""

    def submit(self, fn, /, *args, **kwargs):
        raise AssertionError("a finished run was sent to the executor")


def _files(out):
    return {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}


def test_rerun_skips_finished_runs(tmp_path):
    runs = [tiny(0.5, 1), tiny(0.85, 2), (tiny(0.5, 1), PhysicalParams(shear_rate=50.0))]
    with ThreadPoolExecutor(2) as ex:
        first = run_sweep(runs, tmp_path, executor=ex)
    before = _files(tmp_path)
    assert len(before) == 3 * (len(TABLES) + 1)
    t0 = time.perf_counter()
    again = run_sweep(runs, tmp_path, executor=NoSubmit())
    elapsed = time.perf_counter() - t0
    assert again == first
    assert _files(tmp_path) == before  # nothing rewritten (same modification times)
    # only manifests and file existence are checked: well below one run's cost
    assert elapsed < 0.5

    # a run whose table file disappeared counts as unfinished and is redone
    lost = table_path(tmp_path, "events", tiny(0.85, 2), PhysicalParams())
    lost.unlink()
    with ThreadPoolExecutor(1) as ex:
        run_sweep(runs, tmp_path, executor=ex)
    assert lost.is_file()
    after = _files(tmp_path)
    unchanged = [p for p in before if "0.85" not in p.as_posix() and "_runs" not in p.parts]
    assert all(after[p] == before[p] for p in unchanged)


def _frames(out, rid):
    return {
        t: load_sweep(out, t).filter(pl.col("run_id") == rid).collect() for t in TABLES
    }


def test_interrupted_run_resumes_from_checkpoint(tmp_path):
    """A run stopped by its wall-time limit keeps its checkpoint and no tables; the next sweep
    resumes it, and the result equals that of an uninterrupted run."""
    # ~250 encounters with volume doublings, ~0.3 s: long enough to be cut at 5 ms
    cfg = tiny(0.5, 3, n_particles=40, strain_end=5e4)
    rid = run_id(cfg)
    with ThreadPoolExecutor(1) as ex:
        with pytest.warns(RuntimeWarning, match="wall_time_limit"):
            run_sweep([cfg.replace(wall_time_limit=0.005)], tmp_path / "cut", executor=ex)
        m = read_manifest(manifest_path(tmp_path / "cut", rid))
        assert m["status"] == "interrupted" and m["stop_reason"] == "wall_time_limit"
        ckpt = checkpoint_path(tmp_path / "cut", rid)
        assert ckpt.is_file()
        partial = McEngine.load(str(ckpt)).progress()
        assert partial["done"] is None
        assert not (tmp_path / "cut" / "timeseries").exists()

        run_sweep([cfg], tmp_path / "cut", executor=ex)
        run_sweep([cfg], tmp_path / "whole", executor=ex)
    m = read_manifest(manifest_path(tmp_path / "cut", rid))
    assert m["status"] == "done" and m["resumed"] is True
    assert not ckpt.exists()
    assert read_manifest(manifest_path(tmp_path / "whole", rid))["resumed"] is False

    cut, whole = _frames(tmp_path / "cut", rid), _frames(tmp_path / "whole", rid)
    direct = Simulation(cfg).run()
    assert whole["events"].height == direct.events.height > 100
    assert partial["encounters"] < direct.events.height
    for t in TABLES:
        a, b = cut[t], whole[t]
        if t == "events":
            a, b = without_timings(a), without_timings(b)
        assert a.height > 0 and a.equals(b), t


def test_failed_run_is_reported_and_retried(tmp_path):
    """A run that raises is recorded as failed, does not stop the others, and is retried by the
    next sweep."""
    good = tiny(0.5, 1)
    bad_ckpt = tiny(0.5, 2)
    rid = run_id(bad_ckpt)
    path = checkpoint_path(tmp_path, rid)
    path.parent.mkdir(parents=True)
    path.write_bytes(b"not a checkpoint")
    with ThreadPoolExecutor(2) as ex:
        with pytest.raises(RuntimeError, match=f"1 of 2 run.*{rid}"):
            run_sweep([good, bad_ckpt], tmp_path, executor=ex)
        assert read_manifest(manifest_path(tmp_path, run_id(good)))["status"] == "done"
        m = read_manifest(manifest_path(tmp_path, rid))
        assert m["status"] == "failed" and "checkpoint" in m["error"]
        path.unlink()
        run_sweep([good, bad_ckpt], tmp_path, executor=ex)
    assert read_manifest(manifest_path(tmp_path, rid))["status"] == "done"
