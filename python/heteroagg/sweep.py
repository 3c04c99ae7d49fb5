"""Parameter sweeps: many independent Monte Carlo realizations on a process pool or a cluster.

A sweep is a list of runs, each a (`SimulationConfig`, `PhysicalParams`) pair. Every run is
identified by `run_id`, a hash of its configuration and physical parameters (SI), so rerunning a
sweep maps every run to the same files: finished runs are skipped and interrupted ones resume
from their checkpoints.

Output layout under ``out_dir``::

    <table>/x_a=<x_a>/shear_rate=<γ̇ in 1/s>/seed=<seed>/<run_id>.parquet   one file per run
    _runs/<run_id>.json          run manifest (config, params, status, files), written last
    _checkpoints/<run_id>.ckpt   engine checkpoint, kept while the run is unfinished
    _tmp/                        temporary files, renamed into place (atomic writes)

for the tables ``timeseries``, ``events``, ``clusters`` and ``particles``. The partition
directories are hive-style, so ``pl.scan_parquet(out_dir / "timeseries", hive_partitioning=True)``
(or `load_sweep`) reads the whole sweep lazily with ``x_a``, ``shear_rate`` and ``seed`` as
columns; every row also carries its ``run_id``.

Any `concurrent.futures.Executor` runs a sweep; the default is a process pool with one worker
per core and one Rust thread per worker. ``dask.distributed.Client(...).get_executor()`` runs
the same sweep on a Dask cluster (see docs/sweeps.md).
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import math
import multiprocessing
import os
import sys
import time
import traceback
import uuid
import warnings
from collections.abc import Iterable, Sequence
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

from heteroagg.config import DEFAULT_ENCOUNTER_TOLERANCE, PLATEAU_FIELDS, PhysicalParams

#: The result tables written per run.
TABLES: tuple[str, ...] = ("timeseries", "events", "clusters", "particles")
#: Hive partition keys, outermost first.
PARTITION_KEYS: tuple[str, ...] = ("x_a", "shear_rate", "seed")
#: Version of the on-disk layout (stored in each manifest).
LAYOUT_VERSION = 1

# Configuration fields that change how a run is executed but not its result: they do not enter
# the run identity, so e.g. raising the wall-time limit resumes the same run.
_OPERATIONAL_FIELDS = frozenset({"wall_time_limit", "checkpoint_every"})

RUNS_DIR = "_runs"
CHECKPOINT_DIR = "_checkpoints"
TMP_DIR = "_tmp"

#: Compositions x_A of the paper at γ̇ = 10 1/s (Figs 4–10).
PAPER_COMPOSITIONS: tuple[float, ...] = (0.50, 0.75, 0.80, 0.85)
#: Compositions x_A of the paper's γ̇ = 50 1/s runs (Fig. 5, empty symbols; the text says "two
#: population compositions" without naming them: the two extremes of the set are used).
PAPER_HIGH_SHEAR_COMPOSITIONS: tuple[float, ...] = (0.50, 0.85)
#: Shear rates of the paper (1/s).
PAPER_SHEAR_RATES: tuple[float, float] = (10.0, 50.0)
#: Number of realizations the paper averages over.
PAPER_SEEDS: tuple[int, ...] = (1, 2, 3, 4, 5)


# ---- run identity and layout ------------------------------------------------------------------
def _canonical_json(obj: Any) -> str:
    """Canonical JSON text: sorted keys, no whitespace, shortest round-trip floats."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _identity_dicts(config, params: PhysicalParams) -> dict[str, Any]:
    cfg = {k: v for k, v in config.to_dict().items() if k not in _OPERATIONAL_FIELDS}
    if not cfg.get("stop_at_plateau", False):
        # The plateau settings change a run only when its stop is on; without it the identity
        # is what it was before these fields existed.
        for k in PLATEAU_FIELDS:
            cfg.pop(k, None)
    if cfg.get("encounter_tolerance") == DEFAULT_ENCOUNTER_TOLERANCE:
        cfg.pop("encounter_tolerance")  # likewise: identities from before the field existed
    return {"config": cfg, "params": params.to_dict()}


def run_id(config, params: PhysicalParams | None = None) -> str:
    """Stable identifier of a run: the first 16 hex digits of the SHA-256 of the canonical JSON
    of its configuration and physical parameters (SI).

    Fields that do not change the result (``wall_time_limit``, ``checkpoint_every``, and the
    plateau settings while ``stop_at_plateau`` is off) are left out, so a run keeps its
    identity when only those change; so is ``encounter_tolerance`` at its default, which keeps
    the identities of runs from before the field existed.
    """
    params = PhysicalParams() if params is None else params
    text = _canonical_json(_identity_dicts(config, params))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _format_value(value: Any) -> str:
    """Partition value text that polars parses back to the same number (repr of floats)."""
    if isinstance(value, bool):
        raise ValueError(f"partition value: booleans are not supported, got {value!r}")
    if isinstance(value, int):
        return str(value)
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"partition value: must be finite, got {value!r}")
    return repr(v)


def partition_values(config, params: PhysicalParams) -> dict[str, Any]:
    """The hive partition values of a run: x_a, shear_rate (1/s) and seed."""
    return {
        "x_a": float(config.x_a),
        "shear_rate": float(params.shear_rate),
        "seed": int(config.seed),
    }


def partition_dir(config, params: PhysicalParams) -> Path:
    """Relative partition directory ``x_a=<v>/shear_rate=<v>/seed=<v>`` of a run."""
    vals = partition_values(config, params)
    return Path(*(f"{k}={_format_value(vals[k])}" for k in PARTITION_KEYS))


def table_path(out_dir: str | os.PathLike, table: str, config, params: PhysicalParams) -> Path:
    """Path of one result table of a run: ``out_dir/<table>/<partition>/<run_id>.parquet``."""
    if table not in TABLES:
        raise ValueError(f"table: must be one of {TABLES}, got {table!r}")
    name = f"{run_id(config, params)}.parquet"
    return Path(out_dir) / table / partition_dir(config, params) / name


def manifest_path(out_dir: str | os.PathLike, rid: str) -> Path:
    """Path of the manifest of run `rid`."""
    return Path(out_dir) / RUNS_DIR / f"{rid}.json"


def checkpoint_path(out_dir: str | os.PathLike, rid: str) -> Path:
    """Path of the checkpoint of run `rid` (exists while the run is unfinished)."""
    return Path(out_dir) / CHECKPOINT_DIR / f"{rid}.ckpt"


# ---- atomic file writes -----------------------------------------------------------------------
def _tmp_file(out_dir: Path, name: str) -> Path:
    # Temporary files go to out_dir/_tmp (same file system as their targets, so os.replace is
    # atomic) rather than next to the target: a stray file inside a table directory would
    # break directory scans of that table.
    tmp = out_dir / TMP_DIR
    tmp.mkdir(parents=True, exist_ok=True)
    return tmp / f"{name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp"


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _replace_into(tmp: Path, target: Path) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    os.replace(tmp, target)
    _fsync_dir(target.parent)


def _write_parquet_atomic(df, out_dir: Path, target: Path, metadata: dict[str, str]) -> None:
    tmp = _tmp_file(out_dir, target.name)
    try:
        try:
            df.write_parquet(tmp, metadata=metadata)
        except TypeError:  # polars without key-value metadata support
            df.write_parquet(tmp)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        _replace_into(tmp, target)
    finally:
        if tmp.exists():
            tmp.unlink()


def _write_json_atomic(obj: dict, out_dir: Path, target: Path) -> None:
    tmp = _tmp_file(out_dir, target.name)
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            json.dump(obj, fh, indent=1, sort_keys=True, allow_nan=False)
            fh.write("\n")
            fh.flush()
            os.fsync(fh.fileno())
        _replace_into(tmp, target)
    finally:
        if tmp.exists():
            tmp.unlink()


def read_manifest(path: str | os.PathLike) -> dict[str, Any] | None:
    """Read a run manifest; None if it is missing or unreadable."""
    try:
        with open(path, encoding="utf-8") as fh:
            m = json.load(fh)
    except (OSError, ValueError):
        return None
    return m if isinstance(m, dict) else None


def _finished_manifest(out_dir: Path, rid: str) -> dict[str, Any] | None:
    """The manifest of run `rid` if the run finished and all its table files exist."""
    m = read_manifest(manifest_path(out_dir, rid))
    if m is None or m.get("status") != "done" or m.get("run_id") != rid:
        return None
    files = m.get("files")
    if not isinstance(files, dict) or set(files) != set(TABLES):
        return None
    if not all((out_dir / rel).is_file() for rel in files.values()):
        return None
    return m


# ---- one run (executes in a worker) -----------------------------------------------------------
def _limit_threads() -> None:
    """Pool initializer: one Rust (rayon) and BLAS thread per worker process."""
    for var in ("RAYON_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = "1"


def _version() -> str:
    try:
        from heteroagg import __version__

        return str(__version__)
    except Exception:  # pragma: no cover - version lookup must never fail a run
        return "unknown"


def _prepare_table(df, rid: str, config, params: PhysicalParams):
    """Drop columns that duplicate the partition keys and prepend the run_id column."""
    import polars as pl

    vals = partition_values(config, params)
    for key in PARTITION_KEYS:
        if key in df.columns:
            col = df.get_column(key)
            if col.len() and not (col == vals[key]).all():
                raise ValueError(f"{key}: table column disagrees with the run configuration")
            df = df.drop(key)
    if "run_id" in df.columns:
        df = df.drop("run_id")
    return df.select(pl.lit(rid, dtype=pl.String).alias("run_id"), pl.all())


def run_one(config: dict[str, Any], params: dict[str, Any], out_dir: str) -> dict[str, Any]:
    """Run (or resume, or skip) one realization of a sweep and write its tables; returns its
    manifest.

    Takes plain dicts (``SimulationConfig.to_dict()``, ``PhysicalParams.to_dict()``, SI) and
    the output directory as a string, so it can be sent to any executor. Skips the run if its
    manifest says it finished; resumes from ``out_dir/_checkpoints/<run_id>.ckpt`` if present.
    """
    from heteroagg.simulation import Simulation, SimulationConfig

    # A realization is sequential: in a worker process (pool or Dask nanny) started without
    # the pool initializer, keep Rust to one thread. The calling process is left alone.
    if multiprocessing.parent_process() is not None:
        os.environ.setdefault("RAYON_NUM_THREADS", "1")
    cfg = SimulationConfig.from_dict(config)
    phys = PhysicalParams.from_dict(params)
    root = Path(out_dir)
    rid = run_id(cfg, phys)
    done = _finished_manifest(root, rid)
    if done is not None:
        done["skipped"] = True
        return done

    ckpt = checkpoint_path(root, rid)
    ckpt.parent.mkdir(parents=True, exist_ok=True)
    manifest: dict[str, Any] = {
        "run_id": rid,
        "layout_version": LAYOUT_VERSION,
        "heteroagg_version": _version(),
        "config": cfg.to_dict(),
        "params": phys.to_dict(),
        "partition": partition_values(cfg, phys),
        "host": os.uname().nodename if hasattr(os, "uname") else "",
        "pid": os.getpid(),
        "rayon_num_threads": os.environ.get("RAYON_NUM_THREADS"),
    }
    resumed = ckpt.is_file()
    t0, c0 = time.perf_counter(), time.thread_time()
    try:
        result = Simulation(cfg, phys).run(progress=False, checkpoint=ckpt, resume=True)
    except Exception as exc:
        manifest.update(
            status="failed",
            error=f"{type(exc).__name__}: {exc}",
            traceback=traceback.format_exc(),
            wall_seconds=time.perf_counter() - t0,
            resumed=resumed,
        )
        _write_json_atomic(manifest, root, manifest_path(root, rid))
        raise
    # wall and CPU seconds of this session of the simulation (CPU: this thread, which runs the
    # engine); their ratio shows how much the run competed for a core.
    wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    stop = result.stop_reason
    manifest.update(
        wall_seconds=wall, cpu_seconds=cpu, resumed=resumed, stop_reason=stop, skipped=False
    )
    if stop == "wall_time_limit":
        # Unfinished: keep the checkpoint, write no tables; the next sweep resumes it.
        manifest.update(status="interrupted")
        _write_json_atomic(manifest, root, manifest_path(root, rid))
        return manifest

    t1 = time.perf_counter()
    files: dict[str, str] = {}
    rows: dict[str, int] = {}
    meta = {
        "heteroagg.run_id": rid,
        "heteroagg.config": _canonical_json(cfg.to_dict()),
        "heteroagg.params": _canonical_json(phys.to_dict()),
        "heteroagg.version": manifest["heteroagg_version"],
        "heteroagg.stop_reason": json.dumps(stop),
    }
    for table in TABLES:
        df = _prepare_table(getattr(result, table), rid, cfg, phys)
        target = table_path(root, table, cfg, phys)
        _write_parquet_atomic(df, root, target, {**meta, "heteroagg.table": table})
        files[table] = target.relative_to(root).as_posix()
        rows[table] = df.height
    manifest.update(
        status="done",
        files=files,
        rows=rows,
        write_seconds=time.perf_counter() - t1,
        finished_at=time.time(),
    )
    # The manifest goes last: a run counts as finished only once all its tables are in place.
    _write_json_atomic(manifest, root, manifest_path(root, rid))
    if ckpt.exists():
        ckpt.unlink()
    return manifest


# ---- sweeps -----------------------------------------------------------------------------------
def _normalise(configs, params: PhysicalParams | None) -> list[tuple[Any, PhysicalParams]]:
    from heteroagg.config import SimulationConfig

    if params is not None and not isinstance(params, PhysicalParams):
        raise ValueError(f"params: expected PhysicalParams or None, got {type(params).__name__}")
    default = PhysicalParams() if params is None else params
    if isinstance(configs, (SimulationConfig, str, bytes)) or not isinstance(configs, Iterable):
        raise ValueError("configs: expected an iterable of SimulationConfig or (config, params)")
    runs = []
    for i, item in enumerate(configs):
        if isinstance(item, SimulationConfig):
            runs.append((item, default))
        elif (
            isinstance(item, Sequence)
            and len(item) == 2
            and isinstance(item[0], SimulationConfig)
            and isinstance(item[1], (PhysicalParams, type(None)))
        ):
            runs.append((item[0], default if item[1] is None else item[1]))
        else:
            raise ValueError(
                f"configs[{i}]: expected SimulationConfig or (SimulationConfig, PhysicalParams), "
                f"got {type(item).__name__}"
            )
    return runs


def _cpu_count() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _check_workers(max_workers: int | None) -> None:
    if max_workers is not None and (
        isinstance(max_workers, bool) or not isinstance(max_workers, int) or max_workers < 1
    ):
        raise ValueError(f"max_workers: must be a positive integer, got {max_workers!r}")


def default_executor(max_workers: int | None = None) -> cf.ProcessPoolExecutor:
    """Process pool with one worker per available core (or `max_workers`), one Rust thread per
    worker, started with "forkserver" (POSIX) or "spawn": forking a process that already runs
    Rust thread pools is unsafe."""
    _check_workers(max_workers)
    methods = multiprocessing.get_all_start_methods()
    method = "forkserver" if "forkserver" in methods and sys.platform != "darwin" else "spawn"
    return cf.ProcessPoolExecutor(
        max_workers=max_workers or _cpu_count(),
        mp_context=multiprocessing.get_context(method),
        initializer=_limit_threads,
    )


def run_sweep(
    configs,
    out_dir: str | os.PathLike,
    params: PhysicalParams | None = None,
    executor: cf.Executor | None = None,
    progress: bool = False,
    max_workers: int | None = None,
) -> list[Path]:
    """Run a sweep of independent realizations and write their tables under `out_dir`.

    Args:
        configs: `SimulationConfig` objects and/or (config, params) pairs.
        out_dir: output directory (created); layout in the module docstring.
        params: `PhysicalParams` (SI) of the bare configs; Table 1 defaults if None.
        executor: any `concurrent.futures.Executor` (e.g. ``dask.distributed.Client.
            get_executor()``); default: a process pool, one worker per core (`default_executor`).
            An executor passed in is not shut down.
        progress: show a progress bar over runs.
        max_workers: size of the default pool (ignored with `executor`).

    Returns:
        The manifest path ``out_dir/_runs/<run_id>.json`` of every run, in the order of
        `configs`. Runs whose manifest says they finished are skipped without being sent to the
        executor; interrupted runs resume from their checkpoints. Runs that stop at their
        ``wall_time_limit`` are left resumable (status "interrupted", with a warning).

    Raises:
        ValueError: malformed `configs`, `params` or `max_workers`.
        RuntimeError: some runs failed (the others still complete); their manifests have
            status "failed" and the error.
    """
    runs = _normalise(configs, params)
    _check_workers(max_workers)
    root = Path(out_dir)
    root.mkdir(parents=True, exist_ok=True)
    ids = [run_id(c, p) for c, p in runs]
    paths = [manifest_path(root, rid) for rid in ids]

    pending: dict[str, tuple[Any, PhysicalParams]] = {}
    for rid, run in zip(ids, runs, strict=True):
        if rid not in pending and _finished_manifest(root, rid) is None:
            pending[rid] = run

    from tqdm.auto import tqdm

    bar = tqdm(
        total=len(set(ids)),
        initial=len(set(ids)) - len(pending),
        unit="run",
        desc="sweep",
        disable=not progress,
    )
    failures: list[tuple[str, BaseException]] = []
    interrupted: list[str] = []
    own = executor is None and bool(pending)
    if own:
        executor = default_executor(max_workers or min(_cpu_count(), len(pending)))
    futures: dict[cf.Future, str] = {}
    try:
        for rid, (c, p) in pending.items():
            futures[executor.submit(run_one, c.to_dict(), p.to_dict(), str(root))] = rid
        for fut in cf.as_completed(futures):
            rid = futures[fut]
            try:
                manifest = fut.result()
            except Exception as exc:  # noqa: BLE001 - reported together below
                failures.append((rid, exc))
            else:
                if manifest.get("status") == "interrupted":
                    interrupted.append(rid)
            bar.update(1)
    except BaseException:
        # Ctrl-C or an error here: do not leave queued runs behind on an external executor
        # (runs already started keep their checkpoints and resume on the next sweep).
        for fut in futures:
            fut.cancel()
        raise
    finally:
        bar.close()
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    if interrupted:
        warnings.warn(
            f"{len(interrupted)} run(s) stopped at their wall_time_limit and can be resumed by "
            f"running the sweep again: {', '.join(sorted(interrupted))}",
            RuntimeWarning,
            stacklevel=2,
        )
    if failures:
        rid, exc = failures[0]
        if isinstance(exc, BrokenProcessPool):
            hint = (
                " (a worker process died; a script that calls run_sweep with the default pool "
                "needs an `if __name__ == \"__main__\":` guard)"
            )
        elif manifest_path(root, rid).is_file():
            hint = f" (see {manifest_path(root, rid)})"
        else:
            hint = ""
        raise RuntimeError(
            f"{len(failures)} of {len(pending)} run(s) failed; first: {rid}: "
            f"{type(exc).__name__}: {exc}{hint}"
        ) from exc
    return paths


def paper_sweep(
    strain_end: float | None = None,
    n_particles: int = 200,
    encounter_model: str = "sd-dem",
    seeds: Sequence[int] = PAPER_SEEDS,
    **config_kwargs: Any,
) -> list[tuple[Any, PhysicalParams]]:
    """The paper's set of realizations: x_A ∈ {0.50, 0.75, 0.80, 0.85} × 5 seeds at
    γ̇ = 10 1/s and x_A ∈ {0.50, 0.85} × 5 seeds at 50 1/s (Fig. 5), Table 1 parameters
    otherwise.

    Args:
        strain_end: final strain γ̇t of every run (the `SimulationConfig` default if None);
            the 10 and 50 1/s curves collapse against strain (Fig. 5).
        n_particles: initial number of primaries N0 (200 in the paper).
        encounter_model: "sd-dem" (the paper's model) or "ballistic".
        seeds: seeds of the realizations (five in the paper).
        **config_kwargs: further `SimulationConfig` fields common to all runs.

    Returns:
        A list of 30 (with the default seeds) (SimulationConfig, PhysicalParams) pairs.
    """
    from heteroagg.config import SimulationConfig

    seeds = list(seeds)
    if not seeds:
        raise ValueError("seeds: must not be empty")
    common = dict(config_kwargs, n_particles=n_particles, encounter_model=encounter_model)
    if strain_end is not None:
        common["strain_end"] = strain_end
    runs = []
    for shear_rate, compositions in (
        (PAPER_SHEAR_RATES[0], PAPER_COMPOSITIONS),
        (PAPER_SHEAR_RATES[1], PAPER_HIGH_SHEAR_COMPOSITIONS),
    ):
        phys = PhysicalParams(shear_rate=shear_rate)
        for x_a in compositions:
            for seed in seeds:
                runs.append((SimulationConfig(x_a=x_a, seed=seed, **common), phys))
    return runs


def load_sweep(out_dir: str | os.PathLike, table: str = "timeseries"):
    """Lazily read one result table of a whole sweep as a polars LazyFrame, with the partition
    columns x_a (Float64), shear_rate (Float64, 1/s), seed (Int64) and run_id."""
    import polars as pl

    if table not in TABLES:
        raise ValueError(f"table: must be one of {TABLES}, got {table!r}")
    base = Path(out_dir) / table
    if not base.is_dir():
        raise ValueError(f"out_dir: no {table!r} table under {out_dir}")
    return pl.scan_parquet(
        str(base / "**" / "*.parquet"),
        hive_partitioning=True,
        hive_schema={"x_a": pl.Float64, "shear_rate": pl.Float64, "seed": pl.Int64},
    )


def sweep_status(out_dir: str | os.PathLike):
    """One row per run manifest under `out_dir`: run_id, status, x_a, shear_rate, seed,
    encounter_model, wall_seconds (polars DataFrame)."""
    import polars as pl

    rows = []
    for path in sorted((Path(out_dir) / RUNS_DIR).glob("*.json")):
        m = read_manifest(path)
        if m is None:
            continue
        part = m.get("partition", {})
        rows.append(
            {
                "run_id": m.get("run_id"),
                "status": m.get("status"),
                "x_a": part.get("x_a"),
                "shear_rate": part.get("shear_rate"),
                "seed": part.get("seed"),
                "encounter_model": m.get("config", {}).get("encounter_model"),
                "wall_seconds": m.get("wall_seconds"),
            }
        )
    schema = {
        "run_id": pl.String,
        "status": pl.String,
        "x_a": pl.Float64,
        "shear_rate": pl.Float64,
        "seed": pl.Int64,
        "encounter_model": pl.String,
        "wall_seconds": pl.Float64,
    }
    return pl.DataFrame(rows, schema=schema)


# ---- command line -----------------------------------------------------------------------------
def add_sweep_parser(subparsers) -> None:
    """Register ``heteroagg sweep paper ...`` on an argparse subparsers object."""
    p = subparsers.add_parser("sweep", help="parameter sweeps of Monte Carlo realizations")
    sub = p.add_subparsers(dest="sweep_command", required=True)
    q = sub.add_parser(
        "paper",
        help="the paper's realizations (x_A 0.50/0.75/0.80/0.85 at 10 1/s, 0.50/0.85 at 50 1/s)",
    )
    q.add_argument("--out", required=True, help="output directory (rerun to resume)")
    q.add_argument(
        "--scheduler",
        default=None,
        help="Dask scheduler address (e.g. tcp://host:8786); default: local process pool",
    )
    q.add_argument("--model", choices=("sd-dem", "ballistic"), default="sd-dem")
    q.add_argument("--strain-end", type=float, default=None, help="final strain γ̇t per run")
    q.add_argument("--n-particles", type=int, default=200, help="initial primaries N0")
    q.add_argument("--seeds", type=int, default=len(PAPER_SEEDS), help="realizations per case")
    q.add_argument("--workers", type=int, default=None, help="local pool size (default: cores)")
    q.add_argument("--until-plateau", action="store_true",
                   help="stop each run once <P> levels off (SimulationConfig.stop_at_plateau, "
                        "its default settings); runs that keep growing end at --strain-end")
    q.add_argument("--no-progress", action="store_true", help="no progress bar")
    q.set_defaults(func=_run_sweep_paper)


def _run_sweep_paper(args) -> int:
    try:
        return _sweep_paper(args)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"interrupted; rerun the same command to resume {args.out}", file=sys.stderr)
        return 130


def _sweep_paper(args) -> int:
    if args.seeds < 1:
        raise ValueError(f"--seeds: must be ≥ 1, got {args.seeds}")
    runs = paper_sweep(
        strain_end=args.strain_end,
        n_particles=args.n_particles,
        encounter_model=args.model,
        seeds=range(1, args.seeds + 1),
        **({"stop_at_plateau": True} if args.until_plateau else {}),
    )
    client = None
    executor = None
    if args.scheduler:
        try:
            from dask.distributed import Client
        except ImportError as exc:
            raise ValueError(
                "--scheduler: needs dask.distributed (pip install 'heteroagg[dask]')"
            ) from exc
        client = Client(args.scheduler)
        executor = client.get_executor()
    t0 = time.perf_counter()
    try:
        paths = run_sweep(
            runs,
            args.out,
            executor=executor,
            progress=not args.no_progress,
            max_workers=args.workers,
        )
    finally:
        if client is not None:
            client.close()
    status = [read_manifest(p) or {} for p in paths]
    n_done = sum(m.get("status") == "done" for m in status)
    print(
        f"{n_done}/{len(paths)} runs finished in {args.out} ({time.perf_counter() - t0:.1f} s); "
        f"read with heteroagg.sweep.load_sweep({str(args.out)!r})"
    )
    return 0 if n_done == len(paths) else 1
