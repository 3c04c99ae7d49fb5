"""Benchmarks: ``python -m heteroagg.bench <subcommand>``.

Subcommands: ``hydro`` (SD velocities vs the bare dense algebra), ``mc`` (ballistic MC
events per second), ``sweep`` (local pool vs serial, Dask overhead), ``analysis`` (structure
analysis), ``efficiency`` (one efficiency map on 1 and 2 threads, implicit vs explicit
DEM), ``population`` (SD-DEM Monte Carlo: encounter cost by cluster size, one long
realization, parallel efficiency), ``overlap`` (upper bound on one realization's speed-up from
running its encounters out of order, from a run's event log), ``tolerance`` (steps and
accuracy of a large-cluster encounter against the DEM step tolerance), ``plateau`` (engine time
of long runs toward the plateau of ⟨P⟩, and to the plateau test's pass), ``cpu-time`` (the
encounters' CPU time against their wall time on a core alone and shared). Each family is a module
of this package that registers its subcommand through an ``add_<name>_parser(subparsers)``
function (see ``SUBCOMMANDS``). Timings on a shared machine are noisy: medians of repeats are
reported.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence

from heteroagg.bench.analysis import add_analysis_parser, bench_analysis
from heteroagg.bench.cputime import add_cpu_time_parser, bench_cpu_time
from heteroagg.bench.efficiency import add_efficiency_parser, bench_efficiency
from heteroagg.bench.hydro import (
    add_hydro_parser,
    add_hydro_threads_parser,
    bench_dense_threads,
    bench_hydro,
    compact_cluster,
)
from heteroagg.bench.mc import add_mc_parser, bench_mc
from heteroagg.bench.overlap import add_overlap_parser, bench_overlap
from heteroagg.bench.plateau import add_plateau_parser, bench_plateau
from heteroagg.bench.population import add_population_parser, bench_population
from heteroagg.bench.snapshots import add_snapshots_parser, bench_snapshots
from heteroagg.bench.sweep import add_sweep_parser, bench_sweep
from heteroagg.bench.tolerance import add_tolerance_parser, bench_tolerance

__all__ = ["SUBCOMMANDS", "bench_analysis", "bench_cpu_time", "bench_dense_threads",
           "bench_efficiency",
           "bench_hydro", "bench_mc", "bench_overlap", "bench_plateau", "bench_population",
           "bench_snapshots", "bench_sweep", "bench_tolerance", "compact_cluster", "main"]

#: Subcommand registrars, one per benchmark module.
SUBCOMMANDS = [add_hydro_parser, add_hydro_threads_parser, add_mc_parser, add_sweep_parser,
               add_analysis_parser, add_efficiency_parser, add_snapshots_parser,
               add_population_parser, add_overlap_parser, add_tolerance_parser,
               add_plateau_parser, add_cpu_time_parser]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m heteroagg.bench")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in SUBCOMMANDS:
        add(sub)
    args = parser.parse_args(argv)
    result = args.func(args)
    if result is not None:
        print(json.dumps(result, indent=2, default=str))
    return 0
