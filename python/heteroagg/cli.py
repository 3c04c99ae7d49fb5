"""Command line interface: ``heteroagg <subcommand>``.

Subcommands register themselves through ``add_<name>_parser(subparsers)`` functions that set
``func`` on their parser; ``main`` dispatches to it.

    heteroagg run --x-a 0.85 --n-particles 200 --seed 1 --strain-end 2e4 --model ballistic \\
        --out DIR [--resume]
    heteroagg status DIR [DIR ...] [--window W --fraction F --hold H]
    heteroagg plot DIR [DIR ...] [--out FIGDIR]
    heteroagg efficiency-map --psi-alpha 40 --psi-beta -40 --out map.parquet --plot map.png
    heteroagg figures --runs DIR --out FIGDIR
    heteroagg reproduce [--quick] --out DIR

Physical inputs are SI (shear rate in 1/s, radius in m). ``heteroagg run`` treats Ctrl-C and
SIGTERM (a batch scheduler's notice before it kills a job) alike: the engine stops within one
DEM step, the checkpoint is written (with the SD-DEM encounter in progress suspended in it), and
the exit status is 130 (SIGINT) or 143 (SIGTERM); ``--resume`` continues exactly where it
stopped, inside that encounter.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import signal
import sys
from collections.abc import Sequence
from pathlib import Path

from heteroagg.demo import add_demo_parser
from heteroagg.reproduce import add_figures_parser, add_reproduce_parser
from heteroagg.sweep import add_sweep_parser

log = logging.getLogger("heteroagg.cli")

#: File name of the run checkpoint inside the output directory.
CHECKPOINT_NAME = "checkpoint.hamc"


def _physical_params(shear_rate: float | None, radius: float | None):
    from heteroagg.simulation import _default_params

    p = _default_params()
    changes = {k: v for k, v in (("shear_rate", shear_rate), ("radius", radius)) if v is not None}
    if not changes:
        return p
    if hasattr(p, "replace"):
        return p.replace(**changes)
    import dataclasses

    return dataclasses.replace(p, **changes)


#: ``heteroagg run`` options that set :class:`~heteroagg.config.SimulationConfig` fields
#: (option dest -> field). Their parser default is None: only options given on the command line
#: are applied, the rest take the config's defaults; with ``--resume`` a given option must agree
#: with the checkpoint's configuration.
_RUN_CONFIG_OPTIONS = {
    "x_a": "x_a", "n_particles": "n_particles", "seed": "seed", "strain_end": "strain_end",
    "max_encounters": "max_encounters", "model": "encounter_model",
    "volume_fraction": "volume_fraction", "zeta": "zeta", "sample_every": "sample_every",
    "snapshot_every": "snapshot_every", "restructure_strain": "restructure_strain",
    "max_encounter_strain": "max_encounter_strain", "checkpoint_every": "checkpoint_every",
    "surface_orientations": "surface_orientations", "surface_darts": "surface_darts",
    "contact_gap": "contact_gap", "encounter_tolerance": "encounter_tolerance",
}


def add_run_parser(sub) -> None:
    from heteroagg.config import SimulationConfig

    d = SimulationConfig()  # the defaults shown in --help
    p = sub.add_parser(
        "run", help="run one Monte Carlo realization (SPEC §6)",
        description="Run one Monte Carlo realization (SPEC §6), or continue one with --resume "
                    "(its configuration is read from the checkpoint; options given with "
                    "--resume must agree with it, except --wall-time-limit and the plateau "
                    "options, which apply to the session).")
    p.add_argument("--x-a", type=float, default=None,
                   help="fraction of A (majority) particles (required for a new run)")
    p.add_argument("--n-particles", type=int, default=None,
                   help=f"initial primaries N0 (default {d.n_particles})")
    p.add_argument("--seed", type=int, default=None, help=f"default {d.seed}")
    p.add_argument("--strain-end", type=float, default=None,
                   help=f"final strain γ̇t (default {d.strain_end:g})")
    p.add_argument("--max-encounters", type=int, default=None)
    p.add_argument("--wall-time-limit", type=float, default=None,
                   help="seconds per session (with --resume: replaces the stored limit)")
    p.add_argument("--model", choices=("sd-dem", "ballistic"), default=None,
                   help=f"encounter model (default {d.encounter_model})")
    p.add_argument("--volume-fraction", type=float, default=None,
                   help=f"default {d.volume_fraction:g}")
    p.add_argument("--zeta", type=float, default=None, help=f"default {d.zeta:g}")
    p.add_argument("--sample-every", type=int, default=None,
                   help=f"encounters (default {d.sample_every})")
    p.add_argument("--snapshot-every", type=int, default=None,
                   help=f"encounters (default {d.snapshot_every})")
    p.add_argument("--restructure-strain", type=float, default=None,
                   help=f"default {d.restructure_strain:g}")
    p.add_argument("--max-encounter-strain", type=float, default=None,
                   help=f"default {d.max_encounter_strain:g}")
    p.add_argument("--encounter-tolerance", type=float, default=None,
                   help=f"local error tolerance of the encounter DEM per step, radii (default "
                        f"{d.encounter_tolerance:g}; see docs/performance.md)")
    p.add_argument("--checkpoint-every", type=float, default=None,
                   help=f"seconds (default {d.checkpoint_every:g})")
    p.add_argument("--surface-orientations", type=int, default=None,
                   help=f"views per cluster of the φ_A dart method (default "
                        f"{d.surface_orientations})")
    p.add_argument("--surface-darts", type=int, default=None,
                   help=f"darts per view (default {d.surface_darts})")
    p.add_argument("--contact-gap", type=float, default=None,
                   help="contact definition h ≤ gap, m (default: the model's)")
    p.add_argument("--shear-rate", type=float, default=None, help="1/s (default 10)")
    p.add_argument("--radius", type=float, default=None, help="m (default 500e-9)")
    p.add_argument("--until-plateau", action=argparse.BooleanOptionalAction, default=None,
                   help="stop at the first sample at which analysis.plateau_reached reports a "
                        "plateau of <P> (stop_reason 'plateau')")
    p.add_argument("--plateau-fraction", type=float, default=None,
                   help=f"plateau: rate at or below this fraction of its peak (default "
                        f"{d.plateau_fraction:g})")
    p.add_argument("--plateau-window", type=float, default=None,
                   help=f"plateau: strain window of the growth rate (default "
                        f"{d.plateau_window:g})")
    p.add_argument("--plateau-hold", type=float, default=None,
                   help=f"plateau: strain the run must go on past the onset (default "
                        f"{d.plateau_hold:g})")
    p.add_argument("--out", type=Path, required=True, help="output directory")
    p.add_argument("--resume", action="store_true",
                   help=f"continue from OUT/{CHECKPOINT_NAME} with its stored configuration")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar (default: if stderr is a terminal); without it a "
                        "progress line is logged at every checkpoint")
    p.set_defaults(func=cmd_run)


def _given_config_options(args: argparse.Namespace) -> dict:
    """SimulationConfig field -> value for the options set on the command line."""
    return {field: getattr(args, dest) for dest, field in _RUN_CONFIG_OPTIONS.items()
            if getattr(args, dest) is not None}


def _session_options(args: argparse.Namespace) -> dict:
    """The options that also apply to a resumed run (SimulationConfig field -> value): the
    wall-time limit and the plateau stop."""
    given = {"wall_time_limit": args.wall_time_limit, "stop_at_plateau": args.until_plateau,
             "plateau_fraction": args.plateau_fraction, "plateau_window": args.plateau_window,
             "plateau_hold": args.plateau_hold}
    return {k: v for k, v in given.items() if v is not None}


def _resume_conflicts(sim, args: argparse.Namespace) -> list[str]:
    """Options given with --resume that disagree with the checkpoint's configuration."""
    stored = [(dest, getattr(sim.config, field)) for dest, field in _RUN_CONFIG_OPTIONS.items()]
    stored += [(dest, getattr(sim.params, dest)) for dest in ("shear_rate", "radius")]
    return [f"--{dest.replace('_', '-')} {getattr(args, dest)} (checkpoint: {value})"
            for dest, value in stored
            if getattr(args, dest) is not None and getattr(args, dest) != value]


@contextlib.contextmanager
def _sigterm_as_interrupt():
    """Treat SIGTERM (what batch schedulers send before they kill a job) like Ctrl-C while the
    block runs: the engine stops within one DEM step and the checkpoint is written. Yields a
    dict whose "received" entry tells whether it was SIGTERM."""
    state = {"received": False}

    def handler(signum, frame):
        state["received"] = True
        raise KeyboardInterrupt(f"signal {signum}")

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave SIGTERM alone
        yield state
        return
    try:
        yield state
    finally:
        signal.signal(signal.SIGTERM, previous)


def cmd_run(args: argparse.Namespace) -> int:
    with _sigterm_as_interrupt() as term:
        rc = _run(args)
    return 128 + signal.SIGTERM if rc == 130 and term["received"] else rc


def _run(args: argparse.Namespace) -> int:
    from heteroagg.simulation import Simulation, SimulationConfig

    out: Path = args.out
    ck = out / CHECKPOINT_NAME
    if args.x_a is None and not (args.resume and ck.exists()):
        print("error: --x-a is required for a new run"
              + (f" (no checkpoint in {out} to resume)" if args.resume else ""),
              file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    progress = sys.stderr.isatty() if args.progress is None else args.progress
    if not progress:
        # Batch runs (no terminal): the checkpoint lines are the progress report.
        sim_log = logging.getLogger("heteroagg.simulation")
        if sim_log.getEffectiveLevel() > logging.INFO:
            sim_log.setLevel(logging.INFO)
    try:
        if args.resume and ck.exists():
            sim = Simulation.from_checkpoint(ck)
            conflicts = _resume_conflicts(sim, args)
            if conflicts:
                print(f"error: {ck}: options disagree with the run being resumed: "
                      + "; ".join(conflicts), file=sys.stderr)
                return 2
            session = _session_options(args)
            if session:
                # When to stop, not how the run goes: the new settings apply.
                sim = Simulation(sim.config.replace(**session), sim.params)
            log.info("resuming %s with its stored configuration", ck)
            result = sim.run(progress=progress, checkpoint=ck, resume=True)
        else:
            if ck.exists():
                print(f"error: {ck} exists; use --resume to continue it or choose another --out",
                      file=sys.stderr)
                return 2
            cfg = SimulationConfig(**_session_options(args), **_given_config_options(args))
            params = _physical_params(args.shear_rate, args.radius)
            result = Simulation(cfg, params).run(progress=progress, checkpoint=ck)
    except KeyboardInterrupt:
        print(f"interrupted; checkpoint in {ck} (continue with --resume)", file=sys.stderr)
        return 130
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    result.write_parquet(out)
    ts = result.timeseries
    print(f"{result.stop_reason}: {result.events.height} encounters, "
          f"γ̇t = {ts['strain'][-1]:.6g}, <P> = {ts['mean_size'][-1]:.4g}; results in {out}")
    if not result.complete:
        print("incomplete run: continue with --resume", file=sys.stderr)
    return 0


def add_status_parser(sub) -> None:
    p = sub.add_parser("status", help="state of runs from their checkpoints (nothing is run)")
    p.add_argument("runs", type=Path, nargs="+",
                   help="run directories (with checkpoint.hamc) or checkpoint files")
    p.add_argument("--window", type=float, default=None,
                   help="strain window of the growth rate of <P> (default: the run's "
                        "plateau_window if it stops at the plateau, else 1/10 of the run)")
    p.add_argument("--fraction", type=float, default=None,
                   help="plateau: rate at or below this fraction of its peak (default: the "
                        "run's plateau_fraction if it stops at the plateau, else 0.1)")
    p.add_argument("--hold", type=float, default=None,
                   help="plateau: strain the run must go on past the onset (default: the "
                        "run's plateau_hold if it stops at the plateau, else 0)")
    p.set_defaults(func=cmd_status)


def _hours(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 600 else f"{seconds:.0f} s ({seconds / 3600:.2g} h)"


def _cpu_summary(events) -> str:
    """", engine time on a dedicated core …": the CPU time of the encounters (wall time where
    it was not recorded), with the share of pauses and core sharing in the wall time."""
    import numpy as np

    from heteroagg.analysis import engine_seconds

    if "cpu_time" not in events.columns or events.height == 0:
        return ""
    cpu = np.asarray(events["cpu_time"], dtype=float)
    engine = float(engine_seconds(events).sum())
    wall = float(events["wall_time"].sum())
    text = f", on a dedicated core {_hours(engine)}"
    if not np.all(np.isfinite(cpu)):
        text += f" (CPU time of {int(np.isfinite(cpu).sum())} of {cpu.size} encounters)"
    elif wall > 0:
        text += f" ({100 * (1 - engine / wall):.0f} % of the wall time was pause or sharing)"
    return text


def cmd_status(args: argparse.Namespace) -> int:
    import time

    from heteroagg.simulation import read_checkpoint

    rc = 0
    for run in args.runs:
        ck = run / CHECKPOINT_NAME if run.is_dir() else run
        try:
            result, p = read_checkpoint(ck)
        except (ValueError, OSError) as exc:
            print(f"{run}: error: {exc}", file=sys.stderr)
            rc = 2
            continue
        c = result.config
        shear = result.params.get("shear_rate", float("nan"))
        stop = c.stop_at_plateau
        window = args.window if args.window is not None else (
            c.plateau_window if stop else None)
        fraction = args.fraction if args.fraction is not None else (
            c.plateau_fraction if stop else 0.1)
        hold = args.hold if args.hold is not None else (c.plateau_hold if stop else 0.0)
        at_plateau = result.stop_reason == "plateau"
        state = (f"complete ({p['done']})" if p["done"]
                 else "complete (plateau)" if at_plateau else "resumable")
        doublings = p["doublings"]
        print(f"{run}: x_A = {c.x_a:g}, N0 = {c.n_particles}, seed {c.seed}, "
              f"{c.encounter_model}, γ̇ = {shear:g} 1/s")
        print(f"  {state}: {p['encounters']} encounters, γ̇t = {p['strain']:.4g} of "
              f"{c.strain_end:.4g} ({100 * p['strain'] / c.strain_end:.1f} %), "
              f"<P> = {p['mean_size']:.4g}, {p['n_aggregates']} aggregates (largest "
              f"P = {p['largest']}), {p['aggregation_events']} aggregation events, "
              f"{doublings} volume doubling{'' if doublings == 1 else 's'}")
        age = time.time() - ck.stat().st_mtime
        print(f"  engine wall time {_hours(float(result.events['wall_time'].sum()))}"
              f"{_cpu_summary(result.events)}; checkpoint written {_hours(age)} ago")
        if p.get("pending_cpu_time", 0.0) > 0.0:
            print(f"  encounter {p['encounters'] + 1} suspended part way after "
                  f"{_hours(p['pending_cpu_time'])} of CPU time; a resumed run continues it")
        print(f"  {_growth_summary(result.timeseries, window, fraction, hold)}")
        print(f"  {_capture_summary(result.events, window)}")
        if not (p["done"] or at_plateau):
            print(f"  {_budget_summary(result, window, fraction)}")
            print(f"  {_plateau_projection(result, window, fraction, hold)}")
    return rc


def _plateau_projection(result, window: float | None, fraction: float, hold: float) -> str:
    """One line on :func:`heteroagg.analysis.plateau_eta`: the soonest the plateau test could
    pass, and what getting there costs at the engine time per unit strain the run is spending
    now (:func:`heteroagg.analysis.engine_cost`: since its population last changed, or over the
    last window)."""
    from heteroagg.analysis import plateau_eta

    ts, ev = result.timeseries, result.events
    if ts.height < 3 or ev.height == 0:
        return "plateau projection: too few samples"
    eta = plateau_eta(ts, ev, fraction, window, hold)
    if eta is None:
        return "plateau projection: <P> has not grown"
    proj = eta.projection
    line = (f"if it aggregates no more: plateau onset γ̇t = {proj.onset:.4g}, reported from "
            f"γ̇t = {proj.reported_at:.4g}")
    if eta.cost is None:
        return line + " (reached)"
    cost = eta.cost
    end = float(ev["strain"][-1])  # the last encounter (the last sample may be earlier)
    basis = (f"since the population last changed at γ̇t = {cost.since:.4g}, "
             f"{cost.encounters} encounters" if cost.basis == "population"
             else f"of the last {end - cost.since:.3g}")
    return (line + f" ({eta.remaining_strain:.3g} more strain, {_hours(eta.seconds)} at "
            f"the {cost.seconds_per_strain:.3g} s per unit strain {basis})")


def _growth_summary(ts, window: float | None, fraction: float, hold: float) -> str:
    """One line on the growth of <P>: the rate over the last full window relative to its peak
    and the plateau onset of :func:`heteroagg.analysis.plateau_reached` (same arguments), the
    test of ``stop_at_plateau``."""
    from heteroagg.analysis import default_window, plateau_reached, relative_growth_rate

    if ts.height < 3:
        return "growth of <P>: too few samples"
    w = default_window(ts["strain"]) if window is None else float(window)
    _, rel = relative_growth_rate(ts, window)
    if rel.size == 0:
        return f"growth of <P>: no full window of {w:.3g} with growth"
    last = rel[-1]
    onset = plateau_reached(ts, fraction, window, hold=hold)
    where = (f"plateau from γ̇t = {onset:.4g}" if onset is not None
             else f"no plateau (rate ≤ {fraction:g} of peak{f', held {hold:.3g}' if hold else ''})")
    return (f"growth of <P> over windows of {w:.3g}: last window {last:.2f} of the peak rate; "
            f"{where}")


def _budget_summary(result, window: float | None, fraction: float) -> str:
    """One line on :func:`heteroagg.analysis.aggregation_budget`: the aggregation events per
    window the plateau test tolerates now, against those of the last window."""
    from heteroagg.analysis import aggregation_budget

    try:
        b = aggregation_budget(result.timeseries, result.events, fraction, window)
    except ValueError as exc:
        return f"aggregation budget: {exc}"
    return (f"aggregation budget: ≤ {b.allowed:.3g} aggregations per {b.window:.3g} of strain "
            f"keep the growth at {fraction:g} of its peak (<P> rises {b.step:.3g} with each); "
            f"the last {b.window:.3g} had {b.recent}")


def _capture_summary(events, window: float | None) -> str:
    """One line on the shielding per encounter: the fraction of the A monomers met by clusters
    that they captured (:func:`heteroagg.analysis.capture_fraction`), in the first and the last
    window of strain (default a tenth of the run)."""
    from heteroagg.analysis import capture_fraction, default_window

    if events.height == 0:
        return "A monomers captured by clusters: no encounters"
    s = events["strain"]
    end = float(s.max())
    w = min(default_window([0.0, end]) if window is None else float(window), end)
    if not w > 0:
        return "A monomers captured by clusters: no strain yet"
    t = capture_fraction(events, [0.0, w, end - w, end] if end > 2 * w
                         else [0.0, w, end], "A")

    def part(row):
        n, k = row["encounters"], row["aggregated"]
        return f"{k} of {n} ({k / n:.2g})" if n else "none met"

    rows = list(t.iter_rows(named=True))
    return (f"A monomers captured by clusters: {part(rows[0])} in the first {w:.3g} of strain, "
            f"{part(rows[-1])} in the last")


def add_plot_parser(sub) -> None:
    p = sub.add_parser(
        "plot", help="Figs 4–6 from result directories",
        description="Figs 4–6 from result directories, and the aggregated fraction of cluster "
                    "encounters against γ̇t (capture_fraction). A directory whose checkpoint "
                    "is newer than its results (a run still going, or stopped by Ctrl-C or "
                    "SIGTERM) is plotted from the checkpoint: the state it has reached.")
    p.add_argument("dirs", type=Path, nargs="+", help="result directories (realizations)")
    p.add_argument("--out", type=Path, default=None, help="figure directory (default: first DIR)")
    p.add_argument("--eta-ab", type=float, default=None,
                   help="η_AB for the eq 12 curve of Fig. 4 (default: the 20×20 efficiency "
                        "map of the first run's Ψ_A, Ψ_B, physical parameters and ζ, computed "
                        "here; SD-DEM runs only)")
    p.add_argument("--realizations", action="store_true",
                   help="Fig. 5: draw every realization next to the mean")
    p.add_argument("--plateau", action="store_true",
                   help="Fig. 5: mark the plateau onset of each realization that has one")
    p.add_argument("--plateau-window", type=float, default=None,
                   help="strain window of the plateau test (default: 1/10 of each run)")
    p.add_argument("--plateau-hold", type=float, default=0.0,
                   help="strain a run must go on past its plateau onset (default 0)")
    p.add_argument("--format", default="png")
    p.set_defaults(func=cmd_plot)


def _latest_result(directory: Path):
    """The results of a run directory, or the state in its checkpoint if that is newer (the run
    was resumed or interrupted after its results were written, or has none yet)."""
    from heteroagg.io import RESULT_TABLES, read_results
    from heteroagg.simulation import read_checkpoint

    ck = directory / CHECKPOINT_NAME
    tables = [directory / f"{name}.parquet" for name in RESULT_TABLES]
    if ck.is_file():
        if not all(t.is_file() for t in tables) or (
                ck.stat().st_mtime > max(t.stat().st_mtime for t in tables)):
            return read_checkpoint(ck)[0]
    return read_results(directory)


def _eq12_efficiency(result) -> float | None:
    """η_AB of a run's unlike pair for the eq 12 curve (:func:`heteroagg.efficiency_ab` at its
    stored physical parameters and ζ), or None for ballistic runs, whose encounters all
    aggregate, and runs without stored potentials."""
    from heteroagg.config import PhysicalParams
    from heteroagg.efficiency import efficiency_ab
    from heteroagg.simulation import _params_from_dict

    params = _params_from_dict(result.params)
    if result.config.encounter_model != "sd-dem" or not isinstance(params, PhysicalParams):
        print("Fig. 4: no eq 12 curve (ballistic run or no stored potentials; set --eta-ab)",
              file=sys.stderr)
        return None
    eta = efficiency_ab(params, zeta=result.config.zeta)
    print(f"Fig. 4: eq 12 with η_AB = {eta:.4f} (20×20 efficiency map, Ψ_A = "
          f"{1e3 * params.psi_a:+g} mV, Ψ_B = {1e3 * params.psi_b:+g} mV)", file=sys.stderr)
    return eta


def cmd_plot(args: argparse.Namespace) -> int:
    from heteroagg import plots_mc

    try:
        results = [_latest_result(d) for d in args.dirs]
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = args.out or args.dirs[0]
    out.mkdir(parents=True, exist_ok=True)
    plt = plots_mc._pyplot()
    written = []
    eta = args.eta_ab if args.eta_ab is not None else _eq12_efficiency(results[0])
    ax = plots_mc.plot_monomer_decay(results, eta_ab=eta)
    written.append(out / f"fig4_monomer_decay.{args.format}")
    ax.figure.savefig(written[-1], dpi=150, bbox_inches="tight")
    plateau = ({"window": args.plateau_window, "hold": args.plateau_hold} if args.plateau
               else False)
    ax = plots_mc.plot_mean_size(results, realizations=args.realizations, plateau=plateau)
    written.append(out / f"fig5_mean_size.{args.format}")
    ax.figure.savefig(written[-1], dpi=150, bbox_inches="tight")
    fig = plots_mc.plot_size_classes(results)
    written.append(out / f"fig6_size_classes.{args.format}")
    fig.savefig(written[-1], dpi=150, bbox_inches="tight")
    ax = plots_mc.plot_capture_fraction(results)
    written.append(out / f"capture_fraction.{args.format}")
    ax.figure.savefig(written[-1], dpi=150, bbox_inches="tight")
    plt.close("all")
    for w in written:
        print(w)
    return 0


def add_efficiency_map_parser(sub) -> None:
    p = sub.add_parser(
        "efficiency-map",
        help="two-particle aggregation cross section and efficiency (SPEC §5, paper Fig. 3)",
    )
    p.add_argument("--psi-alpha", type=float, required=True, help="surface potential of α, mV")
    p.add_argument("--psi-beta", type=float, required=True, help="surface potential of β, mV")
    p.add_argument("--shear-rate", type=float, default=None, help="shear rate, 1/s (default 10)")
    p.add_argument("--grid", type=int, default=20, help="nodes per side (default 20)")
    p.add_argument("--threads", type=int, default=None, help="threads (default: all cores)")
    p.add_argument("--adaptive", action="store_true", help="bisect the capture boundary")
    p.add_argument("--integrator", choices=("implicit", "explicit"), default="implicit")
    p.add_argument("--out", default=None, help="write the node table to this parquet file")
    p.add_argument("--plot", default=None, help="save the map figure to this file (png, pdf)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_efficiency_map)


def cmd_efficiency_map(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from tqdm import tqdm

    from heteroagg.config import PhysicalParams
    from heteroagg.efficiency import efficiency_map
    from heteroagg.encounter import DemOptions

    params = PhysicalParams()
    if args.shear_rate is not None:
        params = replace(params, shear_rate=args.shear_rate)
    total = None if args.adaptive else args.grid * args.grid
    bar = tqdm(total=total, unit="node", disable=args.no_progress, file=sys.stderr)
    last = [0]

    def progress(done, _total):
        bar.update(done - last[0] if done >= last[0] else done)
        last[0] = done

    m = efficiency_map(
        args.psi_alpha * 1e-3,
        args.psi_beta * 1e-3,
        params,
        grid=args.grid,
        threads=args.threads,
        adaptive=args.adaptive,
        options=DemOptions(integrator=args.integrator),
        progress=progress,
        chunks=max(4, args.grid // 2),
    )
    bar.close()
    err = "" if m.efficiency_error is None else f" ± {m.efficiency_error:.4f}"
    print(
        f"psi_alpha = {args.psi_alpha:+g} mV, psi_beta = {args.psi_beta:+g} mV: "
        f"efficiency = {m.efficiency:.4f}{err}  ({m.counts}, {m.wall_s:.2f} s)"
    )
    if args.out:
        m.write_parquet(args.out)
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        from heteroagg._mpl import pyplot

        plt = pyplot()

        ax = m.plot()
        ax.figure.tight_layout()
        ax.figure.savefig(args.plot, dpi=150)
        plt.close(ax.figure)
    return 0


#: Subcommand registrars, in help order. Further subcommands add their function here.
SUBCOMMANDS = [
    add_demo_parser,
    add_run_parser,
    add_status_parser,
    add_plot_parser,
    add_sweep_parser,
    add_efficiency_map_parser,
    add_figures_parser,
    add_reproduce_parser,
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="heteroagg", description=__doc__.splitlines()[0])
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more logging")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    level = logging.WARNING - 10 * min(args.verbose, 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
