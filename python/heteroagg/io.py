"""Reading and writing simulation results (Parquet, one file per table).

Each file carries the configuration, seed, physical parameters (SI) and package version in its
Parquet key-value metadata (keys ``heteroagg.config``, ``heteroagg.seed``, ``heteroagg.params``,
``heteroagg.version``, ``heteroagg.stop_reason``, ``heteroagg.table``). Files are written to a
temporary name in the target directory and moved into place with ``os.replace``, so a reader
never sees a half-written table.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING

import polars as pl
import pyarrow.parquet as pq

if TYPE_CHECKING:
    from heteroagg.simulation import SimulationResult

__all__ = ["RESULT_TABLES", "read_results", "write_results"]

#: Tables of a SimulationResult, each stored as ``<name>.parquet``.
RESULT_TABLES = ("timeseries", "events", "clusters", "particles")


def _version() -> str:
    from heteroagg._core import __version__

    return __version__


def write_results(result: SimulationResult, directory: str | os.PathLike[str]) -> Path:
    """Write ``result`` as ``<table>.parquet`` files into ``directory`` (created if needed)."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    meta = {
        b"heteroagg.config": json.dumps(result.config.to_dict(), sort_keys=True).encode(),
        b"heteroagg.seed": str(result.seed).encode(),
        b"heteroagg.params": json.dumps(result.params, sort_keys=True).encode(),
        b"heteroagg.version": _version().encode(),
        b"heteroagg.stop_reason": json.dumps(result.stop_reason).encode(),
    }
    for name in RESULT_TABLES:
        table = getattr(result, name).to_arrow()
        md = dict(table.schema.metadata or {})
        md.update(meta)
        md[b"heteroagg.table"] = name.encode()
        table = table.replace_schema_metadata(md)
        final = d / f"{name}.parquet"
        tmp = d / f".{name}.parquet.tmp{os.getpid()}"
        try:
            pq.write_table(table, tmp)
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
            os.replace(tmp, final)
        finally:
            if tmp.exists():
                tmp.unlink()
    return d


def read_results(directory: str | os.PathLike[str]) -> SimulationResult:
    """Read a result directory written by :meth:`SimulationResult.write_parquet`.

    Raises ValueError (naming ``directory``) if a table is missing or its metadata does not
    belong to heteroagg or disagrees between tables."""
    from heteroagg.simulation import SimulationConfig, SimulationResult

    d = Path(directory)
    frames = {}
    meta0 = None
    for name in RESULT_TABLES:
        path = d / f"{name}.parquet"
        if not path.is_file():
            raise ValueError(f"directory: {path} is missing")
        try:
            table = pq.read_table(path)
        except Exception as exc:  # pyarrow raises several types for unreadable files
            raise ValueError(f"directory: cannot read {path}: {exc}") from exc
        md = table.schema.metadata or {}
        if b"heteroagg.config" not in md:
            raise ValueError(f"directory: {path} has no heteroagg metadata")
        key = (md[b"heteroagg.config"], md[b"heteroagg.seed"], md[b"heteroagg.params"])
        if meta0 is None:
            meta0 = md
        elif key != (meta0[b"heteroagg.config"], meta0[b"heteroagg.seed"],
                     meta0[b"heteroagg.params"]):
            raise ValueError(f"directory: {path} belongs to a different run")
        frames[name] = pl.from_arrow(table.replace_schema_metadata(None))
    config = SimulationConfig.from_dict(json.loads(meta0[b"heteroagg.config"]))
    return SimulationResult(
        config=config,
        params=json.loads(meta0[b"heteroagg.params"]),
        stop_reason=json.loads(meta0.get(b"heteroagg.stop_reason", b"null")),
        **frames,
    )


def result_metadata(directory: str | os.PathLike[str]) -> dict[str, str]:
    """Key-value metadata of a result directory (from ``timeseries.parquet``), decoded."""
    md = pq.read_schema(Path(directory) / "timeseries.parquet").metadata or {}
    return {k.decode(): v.decode() for k, v in md.items() if k.startswith(b"heteroagg.")}
