"""Cost of the snapshot structure observables to the Monte Carlo (``bench snapshots``)."""

from __future__ import annotations

import statistics
import time


def bench_snapshots(n_particles: int = 200, strain_end: float = 2e4, orientations: int = 20,
                    darts: int = 4000, repeats: int = 3) -> dict:
    """Snapshot-analysis overhead of the MC engine (SPEC §7): wall time of a ballistic run with
    snapshots every 100 encounters minus that of the same run without snapshots, per snapshot
    (medians over ``repeats``), with the mean number and size of the snapshot clusters."""
    from heteroagg.simulation import Simulation, SimulationConfig

    def run(**kw):
        cfg = SimulationConfig(x_a=0.5, n_particles=n_particles, seed=1, strain_end=strain_end,
                               encounter_model="ballistic", **kw)
        t0 = time.perf_counter()
        r = Simulation(cfg).run()
        return time.perf_counter() - t0, r

    base = statistics.median(run(snapshot_every=10**12)[0] for _ in range(repeats))
    walls, r = [], None
    for _ in range(repeats):
        w, r = run(surface_orientations=orientations, surface_darts=darts)
        walls.append(w)
    c = r.clusters
    n_snap = max(c["snapshot"].n_unique(), 1)
    wall = statistics.median(walls)
    return {
        "n_particles": n_particles, "strain_end": strain_end, "orientations": orientations,
        "darts": darts, "snapshots": n_snap, "clusters_per_snapshot": c.height / n_snap,
        "mean_cluster_size": float(c["size"].mean()) if c.height else 0.0,
        "run_without_snapshots_s": base, "run_with_snapshots_s": wall,
        "seconds_per_snapshot": (wall - base) / n_snap,
    }


def add_snapshots_parser(sub) -> None:
    p = sub.add_parser("snapshots", help="snapshot structure-analysis overhead of the MC")
    p.add_argument("--n-particles", type=int, default=200)
    p.add_argument("--strain-end", type=float, default=2e4)
    p.add_argument("--orientations", type=int, default=20)
    p.add_argument("--darts", type=int, default=4000)
    p.add_argument("--repeats", type=int, default=3)
    p.set_defaults(func=lambda a: bench_snapshots(a.n_particles, a.strain_end, a.orientations,
                                                  a.darts, a.repeats))
