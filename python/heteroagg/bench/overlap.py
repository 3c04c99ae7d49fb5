"""How much a second core could shorten one realization by running its encounters out of order
(``bench overlap``), measured on the event log of a run.

The Monte Carlo is sequential: encounter m is drawn from the population left by encounter
m − 1. An encounter that misses changes only its own two aggregates (their coordinates after
the DEM), so a later encounter that involves neither of them, with no aggregation in between,
would have been simulated from the same input however the earlier one ended. Encounters could
therefore run concurrently, each started once every earlier encounter that touched one of its
aggregates, and the last aggregation before it, has finished. The schedule here assumes these
dependencies are known in advance (an oracle: a real scheduler would find some of them only
after starting the encounter and lose that work) and neglects the rare change of the drawn pair
through the radii of the earlier aggregates, so it is an upper bound on the speed-up.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence

import numpy as np


def encounter_dependencies(id_i: Sequence[int], id_j: Sequence[int],
                           aggregated: Sequence[bool]) -> list[tuple[int, ...]]:
    """For each encounter, the earlier encounters it must wait for: the last one that involved
    either of its aggregates (by id) and the last aggregation event before it."""
    last: dict[int, int] = {}
    last_agg = -1
    deps = []
    for m, (a, b, agg) in enumerate(zip(id_i, id_j, aggregated, strict=True)):
        d = {last[k] for k in (int(a), int(b)) if k in last}
        if last_agg >= 0:
            d.add(last_agg)
        deps.append(tuple(sorted(d)))
        last[int(a)] = last[int(b)] = m
        if agg:
            last_agg = m
    return deps


def overlapped_wall_time(wall: Sequence[float], deps: Sequence[tuple[int, ...]],
                         workers: int = 2, lookahead: int = 64) -> float:
    """Makespan (s) of the encounters on ``workers`` cores, list-scheduled in encounter order:
    whenever a core is free it takes the first encounter whose dependencies have finished,
    among the ``lookahead`` encounters from the oldest unfinished one on (encounters further
    ahead would need the state of too many unfinished ones)."""
    if workers < 1 or lookahead < 1:
        raise ValueError("workers and lookahead must be ≥ 1")
    w = np.asarray(wall, dtype=float)
    n = w.size
    done = np.zeros(n, dtype=bool)
    started = np.zeros(n, dtype=bool)
    running: list[tuple[float, int]] = []
    t, oldest = 0.0, 0
    while oldest < n:
        m = oldest
        while len(running) < workers and m < min(n, oldest + lookahead):
            if not started[m] and all(done[d] for d in deps[m]):
                started[m] = True
                heapq.heappush(running, (t + w[m], m))
            m += 1
        t, m = heapq.heappop(running)
        done[m] = True
        while oldest < n and done[oldest]:
            oldest += 1
    return t


def bench_overlap(runs: Sequence[str], from_strain: float = 0.0,
                  workers: Sequence[int] = (2, 4), lookahead: int = 64) -> dict:
    """Per run: the summed engine time of its encounters from ``from_strain`` on, and the
    makespan of :func:`overlapped_wall_time` on each number of workers."""
    from pathlib import Path

    from heteroagg.analysis import engine_seconds
    from heteroagg.cli import _latest_result

    out = {}
    for run in runs:
        res = _latest_result(Path(run))
        ev = res.events.filter(res.events["strain"] >= from_strain)
        deps = encounter_dependencies(ev["id_i"], ev["id_j"],
                                      (ev["outcome"] == "aggregated").to_list())
        wall = engine_seconds(ev)  # CPU time where recorded: the encounters on a dedicated core
        seq = float(wall.sum())
        print(f"{run}: {ev.height} encounters from γ̇t = {from_strain:g} "
              f"({int((ev['outcome'] == 'aggregated').sum())} aggregated)")
        print("| cores | engine time (s) | speed-up |\n|---:|---:|---:|")
        print(f"| 1 | {seq:.0f} | 1.00 |")
        row = {"encounters": ev.height, "sequential_s": seq}
        for k in workers:
            t = overlapped_wall_time(wall, deps, k, lookahead)
            print(f"| {k} | {t:.0f} | {seq / t:.2f} |")
            row[f"workers_{k}_s"] = t
        out[str(run)] = row
    return out


def add_overlap_parser(sub) -> None:
    p = sub.add_parser("overlap", help="upper bound on running one realization's encounters "
                                       "out of order on several cores (from its event log)")
    p.add_argument("runs", nargs="+", help="run directories (checkpoint or results)")
    p.add_argument("--from-strain", type=float, default=0.0)
    p.add_argument("--workers", type=int, nargs="+", default=[2, 4])
    p.add_argument("--lookahead", type=int, default=64)
    p.set_defaults(func=lambda a: bench_overlap(a.runs, a.from_strain, a.workers, a.lookahead))
