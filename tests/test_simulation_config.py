"""SimulationConfig validation and dict round trip (SPEC §8)."""

import math

import pytest
from heteroagg import SimulationConfig


def test_defaults_and_round_trip():
    c = SimulationConfig(x_a=0.85, seed=3, encounter_model="ballistic", max_encounters=50)
    assert c.n_particles == 200 and c.volume_fraction == 1e-4 and c.zeta == 1.2
    assert c.sample_every == 10 and c.snapshot_every == 100
    assert c.restructure_strain == 10.0 and c.max_encounter_strain == 500.0
    assert SimulationConfig().encounter_model == "sd-dem"
    d = c.to_dict()
    assert SimulationConfig.from_dict(d) == c
    assert isinstance(d["x_a"], float) and isinstance(d["n_particles"], int)
    with pytest.raises(ValueError, match="unknown fields"):
        SimulationConfig.from_dict({**d, "bogus": 1})
    with pytest.raises(AttributeError):
        c.x_a = 0.1  # frozen


@pytest.mark.parametrize(
    "field,value",
    [
        ("x_a", -0.1), ("x_a", 1.01), ("x_a", math.nan), ("x_a", "0.5"),
        ("n_particles", 1), ("n_particles", 2.5), ("n_particles", True),
        ("volume_fraction", 0.0), ("volume_fraction", 1.0),
        ("zeta", 0.0), ("zeta", math.inf), ("zeta", 10**400), ("zeta", True),
        ("seed", -1), ("seed", 1.5), ("seed", 2**64),
        ("strain_end", 0.0), ("strain_end", -5.0),
        ("max_encounters", 0), ("wall_time_limit", 0.0),
        ("sample_every", 0), ("snapshot_every", 0),
        ("encounter_model", "dem"), ("restructure_strain", -1.0),
        ("max_encounter_strain", 0.0), ("checkpoint_every", 0.0),
    ],
)
def test_invalid_fields_are_named(field, value):
    with pytest.raises(ValueError, match=field):
        SimulationConfig(**{field: value})


def test_integral_floats_are_normalised():
    c = SimulationConfig(x_a=1, strain_end=100, zeta=2)
    assert isinstance(c.x_a, float) and c.x_a == 1.0
    assert c.replace(seed=7).seed == 7
