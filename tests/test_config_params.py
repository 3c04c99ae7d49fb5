"""PhysicalParams: Table 1 defaults, derived quantities, validation, immutability, round trip."""

import dataclasses
import math

import heteroagg as ha
import numpy as np
import pytest
from heteroagg.config import BOLTZMANN, VACUUM_PERMITTIVITY, PhysicalParams

TABLE_1 = {
    "radius": 500e-9,
    "psi_a": 0.040,
    "psi_b": -0.040,
    "kappa": 1e8,
    "hamaker": 0.97e-20,
    "relative_permittivity": 80.1,
    "z0": 0.165e-9,
    "retardation_wavelength": 100e-9,
    "viscosity": 1e-3,
    "shear_rate": 10.0,
    "lubrication_cutoff": 0.1e-9,
    "youngs_modulus": 3.4e9,
    "poisson_ratio": 0.35,
    "temperature": 298.15,
}


def test_exported_at_top_level():
    assert ha.PhysicalParams is PhysicalParams


def test_defaults_are_table_1():
    p = PhysicalParams()
    assert p.to_dict() == TABLE_1
    assert p.kappa * p.radius == pytest.approx(50.0, rel=1e-15)


def test_constants():
    # CODATA: ε0 = 8.8541878188e-12 F/m (SPEC quotes 8.854e-12); k_B exact.
    assert VACUUM_PERMITTIVITY == pytest.approx(8.854e-12, rel=1e-4)
    assert BOLTZMANN == 1.380649e-23


def test_peclet_about_six_at_ten_per_second():
    p = PhysicalParams()
    # Independent evaluation of Pe = 6 π μ a³ γ̇ / (k_B T) with the Table 1 numbers.
    pe = 6 * np.pi * 1e-3 * (0.5e-6) ** 3 * 10.0 / (1.380649e-23 * 298.15)
    assert p.peclet == pytest.approx(pe, rel=1e-12)
    assert 5.5 < p.peclet < 6.5
    assert p.replace(shear_rate=50.0).peclet == pytest.approx(5 * pe, rel=1e-12)


def test_derived_scales():
    p = PhysicalParams()
    assert p.debye_length == pytest.approx(10e-9, rel=1e-15)
    # SPEC §3: hydrodynamic force scale ≈ 4.7e-14 N.
    assert p.force_scale == pytest.approx(6 * math.pi * 1e-3 * 0.25e-12 * 10, rel=1e-14)
    assert p.force_scale == pytest.approx(4.7e-14, rel=0.01)
    assert p.energy_scale == pytest.approx(p.force_scale * p.radius, rel=1e-14)
    assert p.kT == pytest.approx(4.1164e-21, rel=1e-4)
    assert p.effective_modulus == pytest.approx(3.4e9 / (2 * (1 - 0.35**2)), rel=1e-14)


def test_frozen():
    p = PhysicalParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.radius = 1e-6


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("radius", -1e-6),
        ("radius", 0.0),
        ("kappa", 0.0),
        ("hamaker", -1e-21),
        ("relative_permittivity", 0.0),
        ("z0", -1e-10),
        ("retardation_wavelength", 0.0),
        ("viscosity", -1.0),
        ("shear_rate", 0.0),
        ("lubrication_cutoff", -1e-10),
        ("youngs_modulus", 0.0),
        ("poisson_ratio", 0.5),
        ("poisson_ratio", -0.1),
        ("temperature", 0.0),
        ("psi_a", float("nan")),
        ("psi_b", float("inf")),
        ("radius", float("nan")),
        ("radius", "500e-9"),
        ("shear_rate", True),
        ("kappa", None),
    ],
)
def test_validation_names_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        PhysicalParams(**{field: value})
    with pytest.raises(ValueError, match=field):
        PhysicalParams().replace(**{field: value})


def test_boundary_values_accepted():
    p = PhysicalParams(hamaker=0.0, lubrication_cutoff=0.0, poisson_ratio=0.0, psi_a=0.0)
    assert p.hamaker == 0.0 and p.poisson_ratio == 0.0
    # numpy scalars and ints are coerced to float
    q = PhysicalParams(radius=np.float32(1e-6), shear_rate=50)
    assert type(q.radius) is float and type(q.shear_rate) is float


def test_replace():
    p = PhysicalParams()
    q = p.replace(shear_rate=50.0, psi_b=-0.02)
    assert q.shear_rate == 50.0 and q.psi_b == -0.02 and q.radius == p.radius
    assert p.shear_rate == 10.0
    with pytest.raises(ValueError, match="not_a_field"):
        p.replace(not_a_field=1.0)


def test_dict_round_trip():
    p = PhysicalParams(radius=1e-6, shear_rate=50.0, psi_a=0.01)
    d = p.to_dict()
    assert set(d) == set(TABLE_1)
    assert PhysicalParams.from_dict(d) == p
    assert PhysicalParams.from_dict({}) == PhysicalParams()
    with pytest.raises(ValueError, match="volume_fraction"):
        PhysicalParams.from_dict({**d, "volume_fraction": 1e-4})
    with pytest.raises(ValueError, match="kappa"):
        PhysicalParams.from_dict({**d, "kappa": -1.0})
    with pytest.raises(ValueError):
        PhysicalParams.from_dict([("radius", 1e-6)])


def test_colloid_dict_matches_engine_fields():
    d = PhysicalParams().colloid_dict()
    assert d == {k: TABLE_1[k] for k in d}
    assert len(d) == 8
