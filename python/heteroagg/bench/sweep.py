"""Parameter sweeps: local process pool against serial runs, Dask overhead (``bench sweep``)."""

from __future__ import annotations

import json
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path


def _sweep_configs(n_runs: int, n_particles: int, strain_end: float, snapshot_every: int):
    from heteroagg.config import SimulationConfig

    return [
        SimulationConfig(
            x_a=0.5,
            n_particles=n_particles,
            seed=seed,
            strain_end=strain_end,
            snapshot_every=snapshot_every,
            encounter_model="ballistic",
            surface_orientations=1,
            surface_darts=100,
        )
        for seed in range(1, n_runs + 1)
    ]


def _serial(configs, out: Path) -> float:
    """Run the configs one after another in this process (same work as a sweep worker)."""
    from heteroagg.config import PhysicalParams
    from heteroagg.sweep import run_one

    params = PhysicalParams().to_dict()
    t0 = time.perf_counter()
    for cfg in configs:
        run_one(cfg.to_dict(), params, str(out))
    return time.perf_counter() - t0


def _timed_sweep(configs, out: Path, **kw) -> float:
    from heteroagg.sweep import run_sweep

    t0 = time.perf_counter()
    run_sweep(configs, out, **kw)
    return time.perf_counter() - t0


def bench_sweep(
    n_runs: int = 8,
    workers: int = 2,
    n_particles: int = 4000,
    strain_end: float = 2e4,
    snapshot_every: int = 2000,
    repeats: int = 3,
    dask: bool = True,
) -> list[dict]:
    """Sweep throughput: `n_runs` short ballistic runs serially, on the local process pool
    (`workers` processes; cold = including pool start-up, warm = pool already running) and the
    per-run scheduling overhead of the warm pool and of a Dask LocalCluster (`workers` worker
    processes, one thread each) on trivial runs.

    Parallel efficiency = T_serial / (workers · T_pool). Overhead per run =
    (workers · T_executor − T_serial) / n_runs for runs of negligible cost, i.e. the worker time
    an executor spends beyond doing the same work in-process. Returns one dict per row (times
    in seconds, medians over `repeats`).
    """
    from heteroagg.sweep import default_executor

    configs = _sweep_configs(n_runs, n_particles, strain_end, snapshot_every)
    trivial = _sweep_configs(n_runs, 20, 1.0, 100)  # no encounters: cost is all overhead
    tmp = Path(tempfile.mkdtemp(prefix="heteroagg-bench-"))

    def fresh(name: str) -> Path:
        d = tmp / name
        shutil.rmtree(d, ignore_errors=True)
        return d

    times: dict[str, list[float]] = {
        k: []
        for k in ("serial", "cold", "warm", "t_serial", "t_pool", "t_dask")
        + ("cpu_serial", "cpu_cold", "cpu_warm")
    }
    try:
        _serial(configs[:1], fresh("warmup"))  # imports, page cache
        with default_executor(workers) as pool:
            _timed_sweep(trivial, fresh("warmup"), executor=pool)  # start the workers
            for _ in range(repeats):
                times["serial"].append(_serial(configs, fresh("serial")))
                times["cold"].append(
                    _timed_sweep(configs, fresh("cold"), max_workers=workers)
                )
                times["warm"].append(_timed_sweep(configs, fresh("warm"), executor=pool))
                for name in ("serial", "cold", "warm"):
                    times[f"cpu_{name}"].append(_engine_cpu(tmp / name))
                times["t_serial"].append(_serial(trivial, fresh("t_serial")))
                times["t_pool"].append(_timed_sweep(trivial, fresh("t_pool"), executor=pool))
        if dask:
            from dask.distributed import Client, LocalCluster

            with (
                LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                ) as cluster,
                Client(cluster) as client,
            ):
                ex = client.get_executor()
                _timed_sweep(trivial, fresh("warmup"), executor=ex)
                for _ in range(repeats):
                    times["t_dask"].append(_timed_sweep(trivial, fresh("t_dask"), executor=ex))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    med = {k: statistics.median(v) for k, v in times.items() if v}
    rows = [
        {"case": f"{n_runs} ballistic runs (N0={n_particles}), serial", "seconds": med["serial"],
         "engine_cpu": med["cpu_serial"], "efficiency": None},
        {"case": f"same, pool of {workers} (cold: incl. start-up)", "seconds": med["cold"],
         "engine_cpu": med["cpu_cold"], "efficiency": med["serial"] / (workers * med["cold"])},
        {"case": f"same, pool of {workers} (warm)", "seconds": med["warm"],
         "engine_cpu": med["cpu_warm"], "efficiency": med["serial"] / (workers * med["warm"])},
        {"case": f"overhead per run, local pool ({n_runs} trivial runs)",
         "seconds": (workers * med["t_pool"] - med["t_serial"]) / n_runs, "engine_cpu": None,
         "efficiency": None},
    ]
    if "t_dask" in med:
        rows.append(
            {"case": f"overhead per run, Dask LocalCluster ({workers} procs)",
             "seconds": (workers * med["t_dask"] - med["t_serial"]) / n_runs,
             "engine_cpu": None, "efficiency": None}
        )
    return rows


def _engine_cpu(out: Path) -> float:
    """Σ engine CPU seconds of the runs of a sweep directory (from the manifests)."""
    return sum(
        json.loads(p.read_text())["cpu_seconds"] for p in (out / "_runs").glob("*.json")
    )


def _format_rows(rows: list[dict]) -> str:
    lines = [
        "| case | median wall (s) | engine CPU (s) | parallel efficiency |",
        "|---|---:|---:|---:|",
    ]
    for r in rows:
        eff = "" if r["efficiency"] is None else f"{r['efficiency']:.2f}"
        cpu = "" if r["engine_cpu"] is None else f"{r['engine_cpu']:.2f}"
        lines.append(f"| {r['case']} | {r['seconds']:.3f} | {cpu} | {eff} |")
    return "\n".join(lines)


def add_sweep_parser(sub) -> None:
    p = sub.add_parser("sweep", help="sweep throughput: local pool vs serial, Dask overhead")
    p.add_argument("--runs", type=int, default=8)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--n-particles", type=int, default=4000)
    p.add_argument("--strain-end", type=float, default=2e4)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--no-dask", action="store_true", help="skip the Dask LocalCluster rows")
    p.set_defaults(func=_run_sweep)


def _run_sweep(args) -> dict:
    for name in ("runs", "workers", "n_particles", "repeats"):
        if getattr(args, name) < 1:
            raise ValueError(f"--{name.replace('_', '-')}: must be ≥ 1")
    rows = bench_sweep(
        n_runs=args.runs,
        workers=args.workers,
        n_particles=args.n_particles,
        strain_end=args.strain_end,
        repeats=args.repeats,
        dask=not args.no_dask,
    )
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    print(_format_rows(rows), file=sys.stderr)
    return {"benchmark": "sweep", "cores": os.cpu_count(), "load_average_1min": load,
            "rows": rows}
