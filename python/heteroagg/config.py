"""Physical parameters of the system (SPEC §1, paper Table 1), in SI units.

`PhysicalParams` holds the material, electrostatic and flow parameters shared by every part of
the model. Simulation-level settings (volume fraction, encounter factor ζ, population size) live
in the simulation configuration, not here.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, fields
from typing import Any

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
            name = f.name
            raw = getattr(self, name)
            if isinstance(raw, bool) or not isinstance(raw, numbers.Real):
                raise ValueError(f"{name}: must be a real number, got {raw!r}")
            value = float(raw)
            if not math.isfinite(value):
                raise ValueError(f"{name}: must be finite, got {raw!r}")
            lo, lo_incl, hi, hi_incl = _BOUNDS[name]
            if value < lo or (value == lo and not lo_incl):
                op = ">=" if lo_incl else ">"
                raise ValueError(f"{name}: must be {op} {lo:g}, got {value!r}")
            if hi is not None and (value > hi or (value == hi and not hi_incl)):
                op = "<=" if hi_incl else "<"
                raise ValueError(f"{name}: must be {op} {hi:g}, got {value!r}")
            object.__setattr__(self, name, value)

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
