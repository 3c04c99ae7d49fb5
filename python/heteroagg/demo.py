"""``heteroagg demo``: the package's main job on the built-in defaults (paper Table 1).

It computes, prints and plots real results of the engine, in a couple of minutes on a laptop:

1. the physical scales of the default suspension (Péclet number, Debye length, force scales);
2. the pair potentials of like and unlike particles (paper Fig. 2);
3. the Batchelor–Green relative-motion functions A, B, G, H of two spheres from the Stokesian
   dynamics solver (SPEC §2, §5);
4. the aggregation-efficiency map of a ±40 mV pair on the paper's 20×20 grid (Fig. 3a/b);
5. a Monte Carlo population run for x_A = 0.85 (Figs 4–6).

Figures and tables go to ``--out`` (default ``heteroagg-demo/``).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np


def relative_motion_functions(s_values, shear_rate: float = 1.0) -> dict[str, np.ndarray]:
    """Batchelor–Green A, B, G, H of two equal spheres at centre distances ``s`` (radii).

    Recipes of ``reference/fts_assembly.md`` §5, evaluated with :func:`heteroagg.hydro.velocities`
    (radius = viscosity = 1). The imposed flow is the project's simple shear u∞ = γ̇ y e_z; the
    pair is put on the extensional axis (e_y + e_z)/√2 for A and on the flow axis for B, where the
    strain-rate tensor has the needed components.
    """
    from heteroagg import hydro

    s_values = np.atleast_1d(np.asarray(s_values, dtype=float))
    out = {k: np.empty_like(s_values) for k in ("A", "B", "G", "H")}
    g = shear_rate
    for i, s in enumerate(s_values):
        # A: pair along the extensional axis e = (0, 1, 1)/√2, where e·E∞·e = γ̇/2.
        e = np.array([0.0, 1.0, 1.0]) / np.sqrt(2.0)
        x = np.array([-0.5 * s * e, 0.5 * s * e])
        u, _ = hydro.velocities(x, shear_rate=g)
        rel = (u[1] - u[0]) @ e / s  # = (1 − A) e·E∞·e
        out["A"][i] = 1.0 - rel / (0.5 * g)
        # B: pair along e_y; E∞·e_y = (γ̇/2) e_z, (1 − B) of it survives beyond rotation.
        e = np.array([0.0, 1.0, 0.0])
        x = np.array([-0.5 * s * e, 0.5 * s * e])
        u, _ = hydro.velocities(x, shear_rate=g)
        du = u[1] - u[0]
        omega = np.array([0.5 * g, 0.0, 0.0])
        du_strain = du - np.cross(omega, s * e)
        out["B"][i] = 1.0 - du_strain[2] / (0.5 * g * s)
        # G, H: equal and opposite unit forces along / across the line of centres.
        e = np.array([1.0, 0.0, 0.0])
        x = np.array([-0.5 * s * e, 0.5 * s * e])
        for key, fhat in (("G", e), ("H", np.array([0.0, 1.0, 0.0]))):
            f = np.array([-fhat, fhat])
            u, _ = hydro.velocities(x, forces=f)
            out[key][i] = 3.0 * np.pi * (u[1] - u[0]) @ fhat
    return out


def run_demo(out: Path, grid: int = 20, n_particles: int = 100, strain_end: float = 1e4,
             threads: int | None = None) -> dict:
    """Run the demo, write figures into ``out`` and return the computed numbers."""
    import matplotlib

    matplotlib.use("Agg")
    from heteroagg._mpl import pyplot

    plt = pyplot()

    import heteroagg as ha
    from heteroagg import plots

    out.mkdir(parents=True, exist_ok=True)
    phys = ha.PhysicalParams()
    results: dict = {}

    print(f"heteroagg {ha.__version__} demo — defaults of paper Table 1")
    print(f"  radius a = {phys.radius * 1e9:.0f} nm, shear rate = {phys.shear_rate:g} 1/s, "
          f"Pe = {phys.peclet:.2f}, Debye length = {phys.debye_length * 1e9:.1f} nm")
    print(f"  force scale 6πμa²γ̇ = {phys.force_scale:.3e} N; "
          f"contact force ±40 mV = {ha.colloid.force(0.0, 0.04, -0.04, phys):.3e} N")

    # Fig. 2: pair potentials.
    fig, ax = plt.subplots(figsize=(5, 3.5))
    plots.plot_pair_potentials(phys, ax=ax)
    fig.tight_layout()
    fig.savefig(out / "pair_potentials.png", dpi=120)
    plt.close(fig)

    # Relative motion of a sphere pair in shear (exact two-sphere hydrodynamics).
    s = np.array([2.01, 2.05, 2.1, 2.5, 3.0, 4.0, 6.0])
    rm = relative_motion_functions(s)
    results["relative_motion"] = {"s": s, **rm}
    print("\n  Batchelor–Green relative-motion functions (Stokesian dynamics, N = 2):")
    print("      s        A         B         G         H")
    for i, si in enumerate(s):
        print(f"  {si:6.3f}  {rm['A'][i]:8.5f}  {rm['B'][i]:8.5f}  {rm['G'][i]:8.5f}  "
              f"{rm['H'][i]:8.5f}")
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for k in ("A", "B", "G", "H"):
        ax.plot(s - 2.0, rm[k], "o-", label=k)
    ax.set_xscale("log")
    ax.set_xlabel("gap h/a")
    ax.set_ylabel("relative-motion function")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "relative_motion.png", dpi=120)
    plt.close(fig)

    # Fig. 3: efficiency map of an unlike pair.
    t0 = time.perf_counter()
    m = ha.efficiency_map(phys.psi_a, phys.psi_b, phys, grid=grid, threads=threads)
    dt = time.perf_counter() - t0
    results["efficiency"] = m.efficiency
    print(f"\n  aggregation efficiency η(+40 mV, −40 mV) on a {grid}×{grid} grid: "
          f"{m.efficiency:.3f}   ({dt:.1f} s)")
    m.write_parquet(out / "efficiency_map.parquet")
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    m.plot(ax=ax)
    fig.tight_layout()
    fig.savefig(out / "efficiency_map.png", dpi=120)
    plt.close(fig)

    # Figs 4–6: a short Monte Carlo run at x_A = 0.85.
    # Reduced dart settings for the snapshot φ_A (the paper's 100 × 10⁵ cost about a second per
    # cluster; docs/figures.md).
    cfg = ha.SimulationConfig(x_a=0.85, n_particles=n_particles, seed=1, strain_end=strain_end,
                              surface_orientations=20, surface_darts=4000)
    t0 = time.perf_counter()
    res = ha.Simulation(cfg, phys).run(progress=True)
    dt = time.perf_counter() - t0
    last = res.timeseries.tail(1).to_dicts()[0]
    results["mean_size"] = last["mean_size"]
    print(f"\n  Monte Carlo, x_A = 0.85, N0 = {n_particles}, γ̇t = {strain_end:g}: "
          f"{last['encounter']} encounters, ⟨P⟩ = {last['mean_size']:.2f}, "
          f"monomer A = {last['monomer_a']:.3f}, monomer B = {last['monomer_b']:.3f} ({dt:.0f} s)")
    res.write_parquet(out / "run_xa085")
    from heteroagg import plots_mc

    fig = plots_mc.plot_size_classes(res)
    fig.tight_layout()
    fig.savefig(out / "size_classes.png", dpi=120)
    plt.close(fig)
    print(f"\n  figures and tables written to {out}/")
    return results


def add_demo_parser(sub) -> None:
    p = sub.add_parser("demo", help="run the demo on the built-in defaults (paper Table 1)")
    p.add_argument("--out", type=Path, default=Path("heteroagg-demo"), help="output directory")
    p.add_argument("--grid", type=int, default=20, help="efficiency-map grid size")
    p.add_argument("--n-particles", type=int, default=100, help="primaries in the MC run")
    p.add_argument("--strain-end", type=float, default=1e4, help="strain γ̇t of the MC run")
    p.add_argument("--threads", type=int, default=None)
    p.set_defaults(func=_cmd_demo)


def _cmd_demo(args: argparse.Namespace) -> int:
    run_demo(args.out, grid=args.grid, n_particles=args.n_particles, strain_end=args.strain_end,
             threads=args.threads)
    return 0
