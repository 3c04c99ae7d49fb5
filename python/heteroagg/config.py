"""Validated, frozen configuration objects, SI units.

`PhysicalParams` (SPEC §1, paper Table 1) holds the material, electrostatic and flow parameters
shared by every part of the model. `SimulationConfig` (SPEC §6) holds the settings of one Monte
Carlo realization: population, volume fraction, encounter factor ζ, seed, end conditions,
sampling and snapshot intervals, encounter model.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

#: Vacuum permittivity ε_0 (F/m), CODATA 2022; same value as the Rust engine.
VACUUM_PERMITTIVITY = 8.8541878188e-12
#: Boltzmann constant k_B (J/K), exact SI value.
BOLTZMANN = 1.380649e-23

# field -> (lower bound, inclusive?, upper bound or None, upper inclusive?)
_BOUNDS: dict[str, tuple[float, bool, float | None, bool]] = {
    "radius": (0.0, False, None, False),
    "psi_a": (-math.inf, False, None, False),
    "psi_b": (-math.inf, False, None, False),
    "kappa": (0.0, False, None, False),
    "hamaker": (0.0, True, None, False),
    "relative_permittivity": (0.0, False, None, False),
    "z0": (0.0, False, None, False),
    "retardation_wavelength": (0.0, False, None, False),
    "viscosity": (0.0, False, None, False),
    "shear_rate": (0.0, False, None, False),
    "lubrication_cutoff": (0.0, True, None, False),
    "youngs_modulus": (0.0, False, None, False),
    "poisson_ratio": (0.0, True, 0.5, False),
    "temperature": (0.0, False, None, False),
}

# The fields the Rust pair interaction (`colloid::ColloidParams`) takes.
_COLLOID_FIELDS = (
    "radius",
    "hamaker",
    "z0",
    "retardation_wavelength",
    "kappa",
    "relative_permittivity",
    "youngs_modulus",
    "poisson_ratio",
)


@dataclass(frozen=True)
class PhysicalParams:
    """Physical parameters, all SI (paper Table 1 defaults; SPEC §1).

    Attributes:
        radius: particle radius a (m), all particles equal.
        psi_a: surface potential Ψ_A of the cationic (majority) particles (V).
        psi_b: surface potential Ψ_B of the anionic (minority) particles (V).
        kappa: reciprocal Debye length κ (1/m).
        hamaker: Hamaker constant A_H (J), ≥ 0.
        relative_permittivity: relative permittivity ε_r of the medium (−).
        z0: minimum approach distance of the van der Waals law (m).
        retardation_wavelength: retardation wavelength λ of the Gregory law (m).
        viscosity: fluid viscosity μ (Pa s).
        shear_rate: shear rate γ̇ (1/s) of the flow u∞ = γ̇ y e_z.
        lubrication_cutoff: lubrication cutoff gap δ (m), ≥ 0.
        youngs_modulus: Young's modulus E of the particles (Pa).
        poisson_ratio: Poisson ratio ν of the particles, 0 ≤ ν < 0.5.
        temperature: temperature T (K), used for Pe and kT reporting only.

    Invalid values raise ``ValueError`` naming the field.
    """

    radius: float = 500e-9
    psi_a: float = 0.040
    psi_b: float = -0.040
    kappa: float = 1e8
    hamaker: float = 0.97e-20
    relative_permittivity: float = 80.1
    z0: float = 0.165e-9
    retardation_wavelength: float = 100e-9
    viscosity: float = 1e-3
    shear_rate: float = 10.0
    lubrication_cutoff: float = 0.1e-9
    youngs_modulus: float = 3.4e9
    poisson_ratio: float = 0.35
    temperature: float = 298.15

    def __post_init__(self) -> None:
        for f in fields(self):
            lo, lo_incl, hi, hi_incl = _BOUNDS[f.name]
            value = _real(f.name, getattr(self, f.name), lo, hi, lo_open=not lo_incl,
                          hi_open=not hi_incl)
            object.__setattr__(self, f.name, value)

    # ---- derived quantities -------------------------------------------------------------
    @property
    def kT(self) -> float:  # noqa: N802 (conventional symbol)
        """Thermal energy k_B T (J)."""
        return BOLTZMANN * self.temperature

    @property
    def debye_length(self) -> float:
        """Debye length 1/κ (m)."""
        return 1.0 / self.kappa

    @property
    def force_scale(self) -> float:
        """Viscous force scale 6πμa²γ̇ (N)."""
        return 6.0 * math.pi * self.viscosity * self.radius**2 * self.shear_rate

    @property
    def energy_scale(self) -> float:
        """Convective energy scale 6πμa³γ̇ (J) used to normalise the pair potentials (Fig. 2)."""
        return 6.0 * math.pi * self.viscosity * self.radius**3 * self.shear_rate

    @property
    def peclet(self) -> float:
        """Péclet number Pe = 6πμa³γ̇ / (k_B T) (−); ≈ 6 at 10 1/s (SPEC §1)."""
        return self.energy_scale / self.kT

    @property
    def effective_modulus(self) -> float:
        """Contact modulus E* = E / (2 (1 − ν²)) (Pa) of two equal spheres (SPEC §3.3)."""
        return self.youngs_modulus / (2.0 * (1.0 - self.poisson_ratio**2))

    # ---- conversions --------------------------------------------------------------------
    def replace(self, **changes: Any) -> PhysicalParams:
        """Copy with some fields changed (validated); unknown names raise ``ValueError``."""
        unknown = sorted(set(changes) - {f.name for f in fields(self)})
        if unknown:
            raise ValueError(f"{unknown[0]}: unknown PhysicalParams field")
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, float]:
        """Plain dict of all fields (SI)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PhysicalParams:
        """Build from a dict; missing fields take defaults, unknown keys raise ``ValueError``."""
        if not isinstance(d, dict):
            raise ValueError(f"d: expected a dict, got {type(d).__name__}")
        unknown = sorted(set(d) - {f.name for f in fields(cls)})
        if unknown:
            raise ValueError(f"{unknown[0]}: unknown PhysicalParams field")
        return cls(**d)

    def colloid_dict(self) -> dict[str, float]:
        """The subset of fields taken by the engine's pair interaction (SPEC §3)."""
        return {name: getattr(self, name) for name in _COLLOID_FIELDS}


#: Encounter models known to the engine.
ENCOUNTER_MODELS = ("sd-dem", "ballistic")

#: Fields of :class:`SimulationConfig` for the plateau stop (evaluated in Python, not the engine).
PLATEAU_FIELDS = ("stop_at_plateau", "plateau_fraction", "plateau_window", "plateau_hold")

#: Default local error tolerance of the encounter DEM per step, radii (the ``tol`` of
#: :class:`heteroagg.encounter.DemOptions` and of the engine's DEM).
DEFAULT_ENCOUNTER_TOLERANCE = 1e-4


def _is_int(v: Any) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def _is_real(v: Any) -> bool:
    """A real number that is not a bool (Python or numpy ints and floats, fractions)."""
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def _real(name: str, raw: Any, lo: float | None = None, hi: float | None = None,
          lo_open: bool = True, hi_open: bool = False) -> float:
    """``raw`` as a float, or ValueError naming ``name``: a finite real number (not a bool)
    within [lo, hi], each end open or closed as asked (None: no bound)."""
    try:
        v = float(raw) if _is_real(raw) else math.nan
    except OverflowError:  # an int beyond the float range
        v = math.inf
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be a finite real number, got {raw!r}")
    if lo is not None and math.isfinite(lo) and (v < lo or (lo_open and v == lo)):
        raise ValueError(f"{name}: must be {'>' if lo_open else '≥'} {lo:g}, got {v!r}")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise ValueError(f"{name}: must be {'<' if hi_open else '≤'} {hi:g}, got {v!r}")
    return v


@dataclass(frozen=True)
class SimulationConfig:
    """Configuration of a Monte Carlo realization (SPEC §6), validated on construction.

    Parameters
    ----------
    x_a : fraction of A (majority, cationic) primaries, 0 ≤ x_a ≤ 1; n_A = round(x_a N0).
    n_particles : initial number of primary particles N0 (≥ 2).
    volume_fraction : solid volume fraction φ (0 < φ < 1); ΔV = N0 (4/3)πa³/φ.
    zeta : encounter cross-section factor ζ of eq 1 (> 0).
    seed : seed of the realization (int ≥ 0); the run is a pure function of (seed, config).
    strain_end : stop when the next encounter would fall beyond this strain γ̇t (> 0).
    max_encounters : stop after this many encounters (None: no limit).
    wall_time_limit : wall-clock limit of one run session in seconds (None: no limit); the run
        writes a checkpoint and can be resumed. An SD-DEM encounter still running at the limit
        is suspended into the checkpoint and continued on resume (same result bit for bit).
    sample_every : time-series sampling interval in encounters (≥ 1); a completed run also
        records its final state.
    snapshot_every : cluster snapshot interval in encounters (≥ 1).
    encounter_model : "sd-dem" (Stokesian-dynamics DEM) or "ballistic" (validation: every
        encounter aggregates, R = a P^{1/3}).
    restructure_strain : strain γ̇Δt integrated after first contact (SPEC §4, ≥ 0).
    max_encounter_strain : strain limit of one encounter (SPEC §4, > 0).
    encounter_tolerance : local error tolerance of the encounter DEM per step, in radii a
        (step doubling, SPEC §4; default 1e-4, in (0, 0.01]). The step count of an encounter
        goes as its inverse square root; the relative tolerance on the gaps of approaching
        pairs is not changed by it. docs/performance.md measures what a looser value costs in
        accuracy for encounters of large clusters.
    checkpoint_every : seconds of wall time between periodic checkpoints (> 0).
    contact_gap : contact definition of the snapshot structure analysis, m: two primaries touch
        when their surface gap h ≤ contact_gap (SPEC §7). None: the model's own definition,
        h ≤ 0 for "sd-dem" (bonded pairs overlap by a fraction of a nm) and h ≤ 1e-9 a for
        "ballistic" (it places touching pairs at exactly 2a, up to rounding).
    surface_orientations : random views per cluster of the dart method for φ_A (paper: 100).
    surface_darts : darts per view (paper: 10⁵). The dart streams of snapshot s derive from
        (seed, s) (:func:`snapshot_seed`), so results stay reproducible and resumable.
    stop_at_plateau : end the run (``stop_reason == "plateau"``) at the first time-series
        sample at which :func:`heteroagg.analysis.plateau_reached` with the three settings below
        reports a plateau of ⟨P⟩, the size stabilisation of Fig. 5. The test runs after every
        sample, so the end does not depend on chunking, checkpoints or resumes. It costs an
        engine call and a test per sample, ≈ 0.3 ms at a few hundred samples (a ballistic
        N0 = 400 run sampled every 5 encounters: 1.2·10⁴ instead of 6·10⁴ encounters/s), nothing
        next to SD-DEM encounters.
    plateau_fraction : growth rate at or below this fraction of its peak, in (0, 1).
    plateau_window : strain window γ̇t of the growth rate (> 0).
    plateau_hold : strain γ̇t the run must go on past the onset (≥ 0).
    """

    x_a: float = 0.5
    n_particles: int = 200
    volume_fraction: float = 1e-4
    zeta: float = 1.2
    seed: int = 0
    strain_end: float = 2e4
    max_encounters: int | None = None
    wall_time_limit: float | None = None
    sample_every: int = 10
    snapshot_every: int = 100
    encounter_model: str = "sd-dem"
    restructure_strain: float = 10.0
    max_encounter_strain: float = 500.0
    encounter_tolerance: float = DEFAULT_ENCOUNTER_TOLERANCE
    checkpoint_every: float = 60.0
    contact_gap: float | None = None
    surface_orientations: int = 100
    surface_darts: int = 100_000
    stop_at_plateau: bool = False
    plateau_fraction: float = 0.1
    plateau_window: float = 1e4
    plateau_hold: float = 2e4

    def __post_init__(self) -> None:
        def real(name: str, lo: float | None = None, hi: float | None = None,
                 lo_open: bool = True, hi_open: bool = False) -> None:
            object.__setattr__(self, name, _real(name, getattr(self, name), lo, hi, lo_open,
                                                 hi_open))

        def integer(name: str, lo: int, optional: bool = False) -> None:
            v = getattr(self, name)
            if optional and v is None:
                return
            if not _is_int(v) or v < lo:
                raise ValueError(f"{name}: must be an integer ≥ {lo}, got {v!r}")
            object.__setattr__(self, name, int(v))

        real("x_a", 0.0, 1.0, lo_open=False)
        integer("n_particles", 2)
        real("volume_fraction", 0.0, 1.0, hi_open=True)
        real("zeta", 0.0)
        integer("seed", 0)
        if self.seed >= 2**64:
            raise ValueError(f"seed: must be < 2**64, got {self.seed}")
        real("strain_end", 0.0)
        integer("max_encounters", 1, optional=True)
        if self.wall_time_limit is not None:
            real("wall_time_limit", 0.0)
        integer("sample_every", 1)
        integer("snapshot_every", 1)
        if self.encounter_model not in ENCOUNTER_MODELS:
            raise ValueError(
                f"encounter_model: must be one of {ENCOUNTER_MODELS}, got {self.encounter_model!r}"
            )
        real("restructure_strain", 0.0, lo_open=False)
        real("max_encounter_strain", 0.0)
        real("encounter_tolerance", 0.0, 0.01)
        real("checkpoint_every", 0.0)
        if self.contact_gap is not None:
            real("contact_gap")
        integer("surface_orientations", 1)
        if self.surface_orientations > 2**32 - 1:
            raise ValueError(f"surface_orientations: must be < 2**32, got "
                             f"{self.surface_orientations}")
        integer("surface_darts", 1)
        if self.surface_darts >= 2**64:
            raise ValueError(f"surface_darts: must be < 2**64, got {self.surface_darts}")
        if not isinstance(self.stop_at_plateau, bool):
            raise ValueError(f"stop_at_plateau: must be True or False, got "
                             f"{self.stop_at_plateau!r}")
        real("plateau_fraction", 0.0, 1.0, hi_open=True)
        real("plateau_window", 0.0)
        real("plateau_hold", 0.0, lo_open=False)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of the fields (JSON-serialisable)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SimulationConfig:
        """Inverse of :meth:`to_dict`; unknown keys raise ValueError."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise ValueError(f"config: unknown fields {sorted(unknown)}")
        return cls(**d)

    def replace(self, **changes: Any) -> SimulationConfig:
        """Copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)
