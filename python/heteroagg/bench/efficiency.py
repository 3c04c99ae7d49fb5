"""One efficiency map on 1 and 2 threads, implicit against explicit DEM (``bench efficiency``)."""

from __future__ import annotations

import statistics
import sys
from dataclasses import replace

import numpy as np


def bench_efficiency(grid: int = 20, repeats: int = 1, soft_nodes: int = 3) -> dict:
    """Wall time of one grid×grid efficiency map (SPEC §5) for like 0 mV, like 5 mV and unlike
    ±40 mV on 1 and 2 threads in the same run (median of ``repeats``), the speed-up, steps and
    time per encounter; and accepted steps of the implicit (default) against the explicit
    integrator on a softened contact (E = 3.4 MPa) for a few captured unlike starts."""
    from heteroagg.config import PhysicalParams
    from heteroagg.efficiency import efficiency_map
    from heteroagg.encounter import DemOptions, simulate_encounter

    phys = PhysicalParams()
    cases = [("like 0 mV", 0.0, 0.0), ("like 5 mV", 0.005, 0.005),
             ("unlike ±40 mV", 0.04, -0.04)]
    efficiency_map(0.04, -0.04, phys, grid=2, threads=1)  # warm-up
    rows = []
    for label, pa, pb in cases:
        walls, m = {}, None
        for threads in (1, 2):
            samples = []
            for _ in range(repeats):
                m = efficiency_map(pa, pb, phys, grid=grid, threads=threads)
                samples.append(m.wall_s)
            walls[threads] = statistics.median(samples)
        t = m.table
        rows.append({
            "case": label,
            "efficiency": m.efficiency,
            "aggregated": int((t["outcome"] == "aggregated").sum()),
            "timeouts": int((t["outcome"] == "timeout").sum()),
            "wall_1_thread_s": walls[1],
            "wall_2_threads_s": walls[2],
            "speedup": walls[1] / walls[2],
            "steps_per_encounter_mean": float(t["steps"].mean()),
            "steps_per_encounter_max": int(t["steps"].max()),
            "ms_per_encounter_mean": 1e3 * float(t["wall_s"].mean()),
        })
    soft = replace(phys, youngs_modulus=3.4e6)
    opts = DemOptions(overlap_tolerance=60e-9, closure_guard=5e-9, max_wall_s=600.0)
    a = phys.radius
    soft_rows = []
    for x, y in [(0.3, 0.6), (0.9, 0.9), (0.3, 1.2)][:soft_nodes]:
        pi, pj = np.zeros((1, 3)), np.array([[x, y, -10.0]]) * a
        out = {}
        for integ in ("implicit", "explicit"):
            r = simulate_encounter(pi, pj, "A", "B", soft, replace(opts, integrator=integ))
            gap = float(np.linalg.norm(r.positions_j[0] - r.positions_i[0]) - 2 * a)
            out[integ] = (r.outcome, r.steps, r.rejected, r.wall_s, gap)
        soft_rows.append({"node": [x, y], **{
            f"{k}_{n}": v for k, vals in out.items()
            for n, v in zip(("outcome", "steps", "rejected", "wall_s", "final_gap_m"), vals,
                            strict=True)}})
    return {"grid": grid, "maps": rows, "softened_contact_E_Pa": 3.4e6, "softened": soft_rows}


def _markdown_efficiency(res: dict) -> str:
    g = res["grid"]
    lines = [f"| case ({g}×{g}) | η | aggregated | timeouts | 1 thread (s) | 2 threads (s) "
             "| speed-up | steps/encounter (mean, max) | ms/encounter |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in res["maps"]:
        lines.append(
            f"| {r['case']} | {r['efficiency']:.3f} | {r['aggregated']} | {r['timeouts']} "
            f"| {r['wall_1_thread_s']:.2f} | {r['wall_2_threads_s']:.2f} | {r['speedup']:.2f} "
            f"| {r['steps_per_encounter_mean']:.0f}, {r['steps_per_encounter_max']} "
            f"| {r['ms_per_encounter_mean']:.1f} |")
    lines += ["", f"Softened contact (E = {res['softened_contact_E_Pa']:.1e} Pa), unlike ±40 mV:",
              "", "| node (x, y)/a | implicit steps (rejected) | implicit wall (s) "
              "| explicit steps (rejected) | explicit wall (s) | final gap impl./expl. (nm) |",
              "|---|---:|---:|---:|---:|---:|"]
    for r in res["softened"]:
        lines.append(
            f"| {r['node'][0]}, {r['node'][1]} | {r['implicit_steps']} ({r['implicit_rejected']})"
            f" | {r['implicit_wall_s']:.3f} | {r['explicit_steps']} ({r['explicit_rejected']})"
            f" | {r['explicit_wall_s']:.3f} | {1e9 * r['implicit_final_gap_m']:.3f} / "
            f"{1e9 * r['explicit_final_gap_m']:.3f} |")
    return "\n".join(lines)


def _cmd_efficiency(args) -> dict:
    res = bench_efficiency(args.grid, args.repeats, args.soft_nodes)
    print(_markdown_efficiency(res), file=sys.stderr)
    return res


def add_efficiency_parser(sub) -> None:
    p = sub.add_parser("efficiency", help="efficiency-map wall time, 1 vs 2 threads")
    p.add_argument("--grid", type=int, default=20)
    p.add_argument("--repeats", type=int, default=1, help="maps per case (median reported)")
    p.add_argument("--soft-nodes", type=int, default=3, help="softened-contact encounters")
    p.set_defaults(func=_cmd_efficiency)
