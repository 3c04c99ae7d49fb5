"""One encounter of two clusters: DEM on Stokesian dynamics with DLVO + adhesive contact (SPEC §4).

Units: the public functions take and return SI units (metres, seconds, volts). Internally the
engine works in radii and strain γ̇t; :class:`DemOptions` documents the unit of each field.

The default integrator is a linearly implicit (Rosenbrock–Euler) step that treats the colloidal
and contact forces implicitly through their Jacobian, with the hydrodynamics frozen over a step;
``integrator="explicit"`` is the explicit adaptive Euler of the paper (bound by the bond stiffness).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from heteroagg import _core
from heteroagg.config import DEFAULT_ENCOUNTER_TOLERANCE

__all__ = ["DemOptions", "EncounterResult", "simulate_encounter", "core_params"]


@dataclass(frozen=True)
class DemOptions:
    """Step control and end conditions of the encounter DEM (SPEC §4).

    Attributes
    ----------
    integrator : ``"implicit"`` (default, linearly implicit Euler) or ``"explicit"``.
    tol : local error tolerance per step, in particle radii (step doubling).
    rtol : relative tolerance on the gap of every pair not in contact: the gap error of a step
        must stay below rtol·(max(h, 0) + gap_floor).
    gap_floor : gap floor of that criterion, m (None: the lubrication cutoff δ of the params).
    extrapolate : use the locally extrapolated (second-order) result of the step doubling.
    max_step : largest step, in strain γ̇Δt.
    initial_step, min_step : first step and step floor, in strain (below the floor: error).
    closure_fraction : largest fraction of (max(h, 0) + closure_guard) a pair gap may close in
        one step (no tunnelling through the barrier or into overlap).
    closure_guard : guard length of the closure rule, m.
    overlap_tolerance : overlap −h (m) beyond which the run fails.
    contact_gap : two particles are in contact when h <= contact_gap (m), SPEC §3.
    restructure_strain : strain integrated after the first contact (SPEC §4).
    max_strain : strain limit without contact (timeout, counted as missed).
    max_steps : limit on step attempts; max_wall_s : wall-clock limit per encounter (s;
        ``math.inf`` for none — the Monte Carlo uses none, so its results do not depend on the
        machine's speed).
    force_cut : forces are dropped where |F| < force_cut·|F(0)| (SPEC §3.4).
    """

    integrator: str = "implicit"
    tol: float = DEFAULT_ENCOUNTER_TOLERANCE
    rtol: float = 0.02
    gap_floor: float | None = None
    extrapolate: bool = True
    max_step: float = 0.1
    initial_step: float = 1e-3
    min_step: float = 1e-13
    closure_fraction: float = 0.2
    closure_guard: float = 1e-9
    overlap_tolerance: float = 5e-9
    contact_gap: float = 0.0
    restructure_strain: float = 10.0
    max_strain: float = 500.0
    max_steps: int = 5_000_000
    max_wall_s: float = 120.0
    force_cut: float = 1e-9

    def __post_init__(self) -> None:
        if self.integrator not in ("implicit", "explicit"):
            raise ValueError(
                f"integrator: must be 'implicit' or 'explicit', got {self.integrator!r}"
            )
        if self.gap_floor is not None and not (
            math.isfinite(self.gap_floor) and self.gap_floor > 0
        ):
            raise ValueError(
                f"gap_floor: must be None or a finite number > 0, got {self.gap_floor}"
            )
        for name in (
            "tol",
            "rtol",
            "max_step",
            "initial_step",
            "min_step",
            "closure_guard",
            "overlap_tolerance",
            "max_strain",
        ):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: must be a finite number > 0, got {v!r}")
        if not (isinstance(self.max_wall_s, (int, float)) and self.max_wall_s > 0):
            raise ValueError(f"max_wall_s: must be > 0 (math.inf for no limit), "
                             f"got {self.max_wall_s!r}")
        if not 0 < self.closure_fraction < 1:
            raise ValueError(f"closure_fraction: must lie in (0, 1), got {self.closure_fraction}")
        if not 0 < self.force_cut < 1:
            raise ValueError(f"force_cut: must lie in (0, 1), got {self.force_cut}")
        if not (math.isfinite(self.restructure_strain) and self.restructure_strain >= 0):
            raise ValueError(f"restructure_strain: must be >= 0, got {self.restructure_strain}")
        if not math.isfinite(self.contact_gap):
            raise ValueError(f"contact_gap: must be finite, got {self.contact_gap}")
        if int(self.max_steps) < 1:
            raise ValueError(f"max_steps: must be >= 1, got {self.max_steps}")

    def refined(self, factor: float = 0.5) -> DemOptions:
        """Options with the step tolerances (tol, rtol, max_step, closure_fraction) scaled."""
        return replace(
            self,
            tol=self.tol * factor,
            rtol=self.rtol * factor,
            max_step=self.max_step * factor,
            closure_fraction=self.closure_fraction * factor,
        )

    def to_dict(self) -> dict:
        return asdict(self)

    def _core(self, radius: float, lubrication_cutoff: float) -> dict[str, float]:
        """Internal units for the engine: lengths in radii."""
        floor = lubrication_cutoff if self.gap_floor is None else self.gap_floor
        return {
            "tol": float(self.tol),
            "rtol": float(self.rtol),
            "gap_floor": floor / radius,
            "extrapolate": 1.0 if self.extrapolate else 0.0,
            "max_step": float(self.max_step),
            "initial_step": float(self.initial_step),
            "min_step": float(self.min_step),
            "closure_fraction": float(self.closure_fraction),
            "closure_guard": self.closure_guard / radius,
            "overlap_tolerance": self.overlap_tolerance / radius,
            "contact_gap": self.contact_gap / radius,
            "restructure_strain": float(self.restructure_strain),
            "max_strain": float(self.max_strain),
            "max_steps": float(int(self.max_steps)),
            "max_wall_s": float(self.max_wall_s),
            "force_cut": float(self.force_cut),
        }


def _params(params):
    if params is None:
        from heteroagg.config import PhysicalParams

        return PhysicalParams()
    return params


def core_params(params) -> dict[str, float]:
    """SI parameters of a :class:`heteroagg.PhysicalParams` as the engine's dictionary: the pair
    interaction fields plus viscosity, shear rate and lubrication cutoff."""
    d = {k: float(v) for k, v in params.colloid_dict().items()}
    for k in ("viscosity", "shear_rate", "lubrication_cutoff"):
        d[k] = float(getattr(params, k))
    return d


@dataclass(frozen=True)
class EncounterResult:
    """Outcome of one encounter (SPEC §4), SI units.

    outcome: "aggregated", "missed" or "timeout" (timeouts count as missed); steps / rejected:
    accepted and rejected steps; strain: γ̇t at the end; contact_strain: γ̇t of the first contact
    (None without contact); time_s / contact_time_s: the same in seconds; wall_s: wall time;
    min_gap: smallest gap between the clusters during the run (m); min_step / max_step: smallest
    and largest accepted step (strain);
    positions_i / positions_j: final coordinates (m), shapes (n_i, 3) and (n_j, 3).
    """

    outcome: str
    steps: int
    rejected: int
    strain: float
    contact_strain: float | None
    time_s: float
    contact_time_s: float | None
    wall_s: float
    min_gap: float
    min_step: float
    max_step: float
    positions_i: np.ndarray = field(repr=False)
    positions_j: np.ndarray = field(repr=False)

    @property
    def aggregated(self) -> bool:
        return self.outcome == "aggregated"


def _types(types, n: int, name: str) -> list[int]:
    out = []
    for t in np.atleast_1d(np.asarray(types, dtype=object)).tolist():
        if t in ("A", "a", 0):
            out.append(0)
        elif t in ("B", "b", 1):
            out.append(1)
        else:
            raise ValueError(f"{name}: particle types must be 'A'/'B' or 0/1, got {t!r}")
    if len(out) != n:
        raise ValueError(f"{name}: need one type per particle ({n}), got {len(out)}")
    return out


def _positions(p, name: str) -> np.ndarray:
    a = np.asarray(p, dtype=float)
    if a.ndim == 1 and a.size == 3:
        a = a.reshape(1, 3)
    if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] == 0:
        raise ValueError(f"{name}: must have shape (n, 3), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: contains NaN or infinite coordinates")
    return a


def simulate_encounter(
    positions_i,
    positions_j,
    types_i,
    types_j,
    params=None,
    options: DemOptions | None = None,
    psi: tuple[float, float] | None = None,
) -> EncounterResult:
    """Run one encounter of two clusters placed by the caller (SPEC §4).

    Parameters
    ----------
    positions_i, positions_j : (n, 3) particle centres, **metres**, in the flow frame
        u∞ = γ̇ y e_z. Cluster j must start up- or downstream of cluster i (z offset of the
        centres of mass ≠ 0); the run counts as missed when j has reached the mirror image of its
        start (relative z from z₀ to −z₀), e.g. SPEC §4 places j at z₀ = −sign(y)(5R_i + R_j).
    types_i, types_j : particle types, "A"/"B" (or 0/1).
    params : :class:`heteroagg.PhysicalParams` (SI); default Table 1.
    options : :class:`DemOptions`.
    psi : surface potentials (V) of types A and B; default (params.psi_a, params.psi_b).

    Returns :class:`EncounterResult` (SI). Raises ``ValueError`` for bad input (NaN, overlapping
    start) and ``heteroagg.HeteroaggError`` for numerical failure; both name the encounter.
    """
    params = _params(params)
    options = options or DemOptions()
    a = float(params.radius)
    pi = _positions(positions_i, "positions_i")
    pj = _positions(positions_j, "positions_j")
    ti = _types(types_i, len(pi), "types_i")
    tj = _types(types_j, len(pj), "types_j")
    if psi is None:
        psi = (params.psi_a, params.psi_b)
    psi = [float(v) for v in psi]
    if len(psi) != 2 or not all(math.isfinite(v) for v in psi):
        raise ValueError(f"psi: need two finite surface potentials (V), got {psi!r}")
    out = _core.dem_encounter(
        core_params(params),
        options._core(a, float(params.lubrication_cutoff)),
        options.integrator,
        psi,
        np.ascontiguousarray(pi / a),
        np.ascontiguousarray(pj / a),
        ti,
        tj,
    )
    g = float(params.shear_rate)
    cs = out["contact_strain"]
    return EncounterResult(
        outcome=out["outcome"],
        steps=int(out["steps"]),
        rejected=int(out["rejected"]),
        strain=float(out["strain"]),
        contact_strain=cs,
        time_s=float(out["strain"]) / g,
        contact_time_s=None if cs is None else cs / g,
        wall_s=float(out["wall_s"]),
        min_gap=float(out["min_gap"]) * a,
        min_step=float(out["min_dt"]),
        max_step=float(out["max_dt"]),
        positions_i=np.asarray(out["positions_i"]) * a,
        positions_j=np.asarray(out["positions_j"]) * a,
    )
