"""Figures of the paper (Figs 2–10) from stored results, in one public place.

Fig 2 (pair potentials) is computed from :class:`PhysicalParams`; the population figures 4–6
(:mod:`heteroagg.plots_mc`) and the cluster renderings (:mod:`heteroagg.plots_structure`) are
re-exported here; Figs 3 and 7–10 and :func:`write_figures` (every figure the data allows, PNG
and PDF) are defined here. Results are :class:`heteroagg.SimulationResult` objects, or a
directory read with :func:`load_runs` (a sweep written by :func:`heteroagg.sweep.run_sweep` or a
directory of result directories written by ``SimulationResult.write_parquet``).
matplotlib is imported lazily (Agg backend when there is no display).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from heteroagg import colloid
from heteroagg._mpl import pyplot
from heteroagg.config import PhysicalParams

_pyplot = pyplot


def _label(psi_i: float, psi_j: float) -> str:
    return f"Ψα = {psi_i * 1e3:+.0f} mV, Ψβ = {psi_j * 1e3:+.0f} mV"


def plot_pair_potentials(
    params: PhysicalParams | None = None,
    psis: Sequence[tuple[float, float]] = ((0.040, 0.040), (0.040, -0.040)),
    ax=None,
    *,
    h_max: float | None = None,
    components: bool = True,
    n_points: int = 400,
):
    """Pair potentials normalised by the convective energy 6πμa³γ̇ against the gap (paper Fig. 2).

    Args:
        params: physical parameters (SI); defaults to ``PhysicalParams()`` (κa = 50).
        psis: pairs (Ψα, Ψβ) of surface potentials (V); default like (+40, +40) mV and unlike
            (+40, −40) mV, the two panels of the paper's Fig. 2.
        ax: matplotlib Axes to draw into; a new figure is made if None.
        h_max: largest gap shown (m); default 5 Debye lengths.
        components: also draw the van der Waals and double-layer parts (dashed, dotted).
        n_points: number of gaps sampled on [0, h_max].

    The gap axis is h in nm (bottom) and h/a (top). Returns the Axes.
    """
    p = params if params is not None else PhysicalParams()
    if not isinstance(p, PhysicalParams):
        raise ValueError(f"params: expected PhysicalParams or None, got {type(p).__name__}")
    pairs = [tuple(map(float, pair)) for pair in psis]
    if not pairs or any(len(pair) != 2 for pair in pairs):
        raise ValueError("psis: expected a non-empty sequence of (psi_i, psi_j) pairs")
    h_max = 5.0 * p.debye_length if h_max is None else float(h_max)
    if not (np.isfinite(h_max) and h_max > 0):
        raise ValueError(f"h_max: must be finite and > 0, got {h_max!r}")
    if int(n_points) < 2:
        raise ValueError(f"n_points: must be >= 2, got {n_points!r}")

    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4.0), layout="constrained")

    h = np.linspace(0.0, h_max, int(n_points))
    scale = p.energy_scale
    no_vdw = p.replace(hamaker=0.0)
    for psi_i, psi_j in pairs:
        (line,) = ax.plot(
            h * 1e9, colloid.potential(h, psi_i, psi_j, p) / scale, label=_label(psi_i, psi_j)
        )
        if components:
            color = line.get_color()
            ax.plot(
                h * 1e9,
                colloid.potential(h, psi_i, psi_j, no_vdw) / scale,
                ls=":",
                color=color,
                label="  double layer",
            )
    if components:
        # van der Waals alone (independent of the potentials).
        ax.plot(
            h * 1e9,
            colloid.potential(h, 0.0, 0.0, p) / scale,
            ls="--",
            color="0.4",
            label="van der Waals",
        )
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_xlim(0.0, h_max * 1e9)
    ax.set_xlabel("surface-to-surface distance h (nm)")
    ax.set_ylabel(r"$V^{\mathrm{coll}} / (6\pi\mu a^3\dot\gamma)$")
    radius_nm = p.radius * 1e9
    top = ax.secondary_xaxis("top", functions=(lambda x: x / radius_nm, lambda y: y * radius_nm))
    top.set_xlabel("h / a")
    ax.legend(
        title=f"κa = {p.kappa * p.radius:g}, γ̇ = {p.shear_rate:g} 1/s",
        fontsize="small",
        title_fontsize="small",
    )
    return ax




# --------------------------------------------------------------------------- Figs 3, 7–10
from heteroagg.plots_figures import *  # noqa: E402,F403
from heteroagg.plots_figures import __all__ as _figures_all  # noqa: E402
from heteroagg.plots_mc import *  # noqa: E402,F403
from heteroagg.plots_mc import __all__ as _mc_all  # noqa: E402
from heteroagg.plots_structure import *  # noqa: E402,F403
from heteroagg.plots_structure import __all__ as _structure_all  # noqa: E402

__all__ = ["plot_pair_potentials", *_mc_all, *_structure_all, *_figures_all]
