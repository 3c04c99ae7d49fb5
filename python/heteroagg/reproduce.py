"""The paper end to end: efficiency maps (Fig 3), the population sweep (Figs 4–10) with the
homoaggregation reference (Ψ = 0), and every figure.

    heteroagg figures --runs DIR --out FIGDIR
    heteroagg reproduce [--quick] --out DIR [--model sd-dem|ballistic] [--workers N]

``reproduce`` writes ``DIR/efficiency/*.parquet`` (one map per surface-potential pair),
``DIR/runs/`` (a sweep, :func:`heteroagg.sweep.run_sweep` layout) and ``DIR/figures/``. Every
stage is resumable: finished maps and runs are skipped when the command is run again.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

log = logging.getLogger("heteroagg.reproduce")

__all__ = [
    "FULL",
    "QUICK",
    "ReproduceSettings",
    "add_figures_parser",
    "add_reproduce_parser",
    "reproduce",
    "reproduce_runs",
    "sd_dem_available",
]


@dataclass(frozen=True)
class ReproduceSettings:
    """Size of a reproduction. Potentials in V, strain γ̇t, shear rates in 1/s."""

    n_particles: int
    strain_end: float
    seeds: tuple[int, ...]
    compositions: tuple[float, ...] = (0.50, 0.75, 0.80, 0.85)
    high_shear_compositions: tuple[float, ...] = (0.50, 0.85)
    shear_rates: tuple[float, float] = (10.0, 50.0)
    snapshot_every: int = 100
    surface_orientations: int = 100
    surface_darts: int = 100_000
    map_grid: int = 20
    like_psis: tuple[float, ...] = (0.0, 0.0005, 0.001, 0.0015, 0.002, 0.0025, 0.003, 0.0035,
                                    0.004, 0.005)
    unlike_psis: tuple[float, ...] = (0.005, 0.010, 0.020, 0.030, 0.040)
    extra: dict = field(default_factory=dict)


#: The paper's size: N0 = 200, five seeds, γ̇t to 2·10⁴, 20 × 20 maps, 100 × 10⁵ darts.
FULL = ReproduceSettings(n_particles=200, strain_end=2e4, seeds=(1, 2, 3, 4, 5))

#: A reduced version that runs in minutes (sizes chosen from timings on 2 cores; docs/figures.md).
QUICK = ReproduceSettings(
    n_particles=60,
    strain_end=8e3,
    seeds=(1, 2),
    snapshot_every=20,
    surface_orientations=20,
    surface_darts=4000,
    map_grid=10,
    like_psis=(0.0, 0.001, 0.002, 0.003, 0.004),
    unlike_psis=(0.010, 0.040),
)


def sd_dem_available() -> bool:
    """True if this build has the Stokesian-dynamics DEM encounter model in the MC engine."""
    from heteroagg.simulation import Simulation, SimulationConfig

    try:
        Simulation(SimulationConfig(n_particles=2, encounter_model="sd-dem"))._engine(None, False)
    except ValueError:
        return False
    return True


def reproduce_runs(settings: ReproduceSettings, model: str) -> list[tuple[Any, Any]]:
    """(SimulationConfig, PhysicalParams) pairs of the population part: every composition at
    the first shear rate, the high-shear compositions at the second, and the homoaggregation
    reference (x_A = 0.5, Ψ_A = Ψ_B = 0) at the first shear rate, each for every seed."""
    from heteroagg.config import PhysicalParams, SimulationConfig

    common = dict(n_particles=settings.n_particles, strain_end=settings.strain_end,
                  encounter_model=model, snapshot_every=settings.snapshot_every,
                  surface_orientations=settings.surface_orientations,
                  surface_darts=settings.surface_darts, **settings.extra)
    runs = []
    g0, g1 = settings.shear_rates
    for rate, xs in ((g0, settings.compositions), (g1, settings.high_shear_compositions)):
        phys = PhysicalParams(shear_rate=rate)
        runs += [(SimulationConfig(x_a=x, seed=s, **common), phys) for x in xs
                 for s in settings.seeds]
    homo = PhysicalParams(shear_rate=g0, psi_a=0.0, psi_b=0.0)
    runs += [(SimulationConfig(x_a=0.5, seed=s, **common), homo) for s in settings.seeds]
    return runs


def _maps(settings: ReproduceSettings, out: Path, say) -> list:
    try:
        from heteroagg.efficiency import efficiency_map, read_efficiency_map
    except ImportError:
        say("efficiency maps: heteroagg.efficiency is not in this build; Fig 3 is skipped")
        return []
    from heteroagg.config import PhysicalParams

    d = out / "efficiency"
    d.mkdir(parents=True, exist_ok=True)
    pairs = [(p, p) for p in settings.like_psis] + [(p, -p) for p in settings.unlike_psis]
    maps = []
    for pa, pb in pairs:
        f = d / f"map_{pa * 1e3:+.2f}mV_{pb * 1e3:+.2f}mV_grid{settings.map_grid}.parquet"
        if f.is_file():
            maps.append(read_efficiency_map(f))
            continue
        t0 = time.perf_counter()
        m = efficiency_map(pa, pb, PhysicalParams(), grid=settings.map_grid)
        m.write_parquet(f)
        maps.append(m)
        say(f"efficiency map Ψα = {pa * 1e3:+.1f} mV, Ψβ = {pb * 1e3:+.1f} mV: "
            f"η = {m.efficiency:.3f} ({time.perf_counter() - t0:.1f} s)")
    return maps


def reproduce(out: str | Path, quick: bool = False, model: str | None = None,
              workers: int | None = None, settings: ReproduceSettings | None = None,
              maps: bool = True, progress: bool = False, say=print) -> dict[str, Any]:
    """Run the reproduction into ``out`` and write every figure to ``out/figures``.

    ``model``: encounter model of the population runs; default "sd-dem" if this build has it,
    else "ballistic" (announced loudly: the ballistic model makes every contact stick, so it
    shows no composition effect). ``settings`` overrides QUICK/FULL. Returns a dict with the
    timings (s) of each stage, the model and the written figure paths."""
    from heteroagg.plots import write_figures
    from heteroagg.sweep import run_sweep

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    s = settings or (QUICK if quick else FULL)
    if model is None:
        model = "sd-dem" if sd_dem_available() else "ballistic"
        if model == "ballistic":
            say("WARNING: the sd-dem encounter model is not available in this build; the "
                "population runs use encounter_model='ballistic' (every encounter aggregates), "
                "so Figs 4-10 show the engine, not the paper's heteroaggregation physics.")
    elif model == "ballistic":
        say("WARNING: encounter_model='ballistic' (every encounter aggregates): Figs 4-10 do "
            "not show the heteroaggregation physics of the paper.")
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    effmaps = _maps(s, out, say) if maps else []
    timings["efficiency_maps"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    runs = reproduce_runs(s, model)
    say(f"population: {len(runs)} runs ({model}, N0 = {s.n_particles}, γ̇t ≤ {s.strain_end:g}, "
        f"seeds {list(s.seeds)}) into {out / 'runs'}")
    run_sweep(runs, out / "runs", max_workers=workers, progress=progress)
    timings["population"] = time.perf_counter() - t1
    t2 = time.perf_counter()
    written = write_figures(out / "runs", out / "figures", maps=effmaps)
    timings["figures"] = time.perf_counter() - t2
    timings["total"] = time.perf_counter() - t0
    for name, paths in written.items():
        say(f"{name}: {', '.join(str(p) for p in paths) if paths else 'no data'}")
    say("timings (s): " + ", ".join(f"{k} {v:.1f}" for k, v in timings.items()))
    return {"model": model, "timings": timings, "figures": written}


# ------------------------------------------------------------------------------ command line
def _cmd_figures(args: argparse.Namespace) -> int:
    from heteroagg.plots import write_figures

    written = write_figures(Path(args.runs), Path(args.out), formats=tuple(args.formats))
    n = 0
    for name, paths in written.items():
        print(f"{name}: {', '.join(str(p) for p in paths) if paths else 'no data'}")
        n += bool(paths)
    return 0 if n else 1


def add_figures_parser(sub) -> None:
    p = sub.add_parser("figures", help="write every paper figure the stored results allow")
    p.add_argument("--runs", required=True,
                   help="sweep directory (run_sweep) or a directory of result directories")
    p.add_argument("--out", required=True, help="output directory for the PNG/PDF files")
    p.add_argument("--formats", nargs="+", default=["png", "pdf"])
    p.set_defaults(func=_cmd_figures)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    reproduce(args.out, quick=args.quick, model=args.model, workers=args.workers,
              maps=not args.no_maps, progress=not args.quiet)
    return 0


def add_reproduce_parser(sub) -> None:
    p = sub.add_parser("reproduce", help="run the paper end to end and write every figure")
    p.add_argument("--out", required=True, help="output directory (resumable)")
    p.add_argument("--quick", action="store_true",
                   help="reduced size (minutes) instead of the paper's (hours)")
    p.add_argument("--model", choices=("sd-dem", "ballistic"), default=None,
                   help="encounter model of the population runs (default: sd-dem if built)")
    p.add_argument("--workers", type=int, default=None, help="worker processes")
    p.add_argument("--no-maps", action="store_true", help="skip the efficiency maps (Fig 3)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_reproduce)


if __name__ == "__main__":
    from heteroagg.cli import main

    sys.exit(main(["reproduce", *sys.argv[1:]]))
