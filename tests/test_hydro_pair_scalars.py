"""heteroagg.hydro.pair_scalars against the reference tables (tests/data/reference/README.md)."""

import math

import numpy as np
import pytest
from heteroagg import hydro

NAMES = hydro.PAIR_SCALAR_NAMES


def _rel_err(value, ref, floor=0.1):
    return np.abs(value - ref) / np.maximum(np.abs(ref), floor)


def test_names_and_scalar_input():
    out = hydro.pair_scalars(2.5)
    assert tuple(out) == NAMES
    assert all(isinstance(v, float) for v in out.values())


def test_series_values(reference):
    # Independent K = 400 series, nine digits, converged to <= 3e-6 for s >= 2.01.
    ref = reference("two_sphere_series_values.csv")
    s = ref["s"]
    out = hydro.pair_scalars(s)
    for name in NAMES:
        err = _rel_err(out[name], ref[name])
        tol = np.where(s >= 2.01, 1e-5, 1e-4)
        assert np.all(err <= tol), (name, s[err > tol], err.max())


def test_line_of_centres_exact(reference):
    # Exact bispherical X11A +- X12A (12 digits).
    ref = reference("line_of_centres_exact.csv")
    s = ref["s"]
    out = hydro.pair_scalars(s)
    tol = np.where(s >= 2.01, 1e-5, 1e-4)
    total = out["X11A"] + out["X12A"]
    diff = out["X11A"] - out["X12A"]
    assert np.all(np.abs(total / ref["x11a_plus_x12a"] - 1) <= tol)
    assert np.all(np.abs(diff / ref["x11a_minus_x12a"] - 1) <= tol)


@pytest.mark.parametrize(
    "table", ["two_sphere_resistance_equal.csv", "two_sphere_resistance_equal_GHM.csv"]
)
def test_five_digit_tables(reference, table):
    # Every entry within 2e-3 relative with a 0.1 absolute floor (zero crossings of Y11H, Y12M);
    # the rows s <= 2.001 of these tables are near-field forms, not exact values.
    ref = reference(table)
    out = hydro.pair_scalars(ref["s"])
    for name, col in ref.items():
        if name == "s":
            continue
        err = _rel_err(out[name], col)
        assert err.max() <= 2e-3, (name, err.max())


def test_shapes_and_consistency():
    s = np.array([[2.05, 3.0], [4.0, 10.0]])
    out = hydro.pair_scalars(s)
    for name in NAMES:
        assert out[name].shape == (2, 2)
        assert out[name][1, 0] == hydro.pair_scalars(4.0)[name]
    assert hydro.pair_scalars([2.5, 3.5])["X11A"].shape == (2,)


def test_far_field_leading_terms():
    s = 100.0
    out = hydro.pair_scalars(s)
    assert math.isclose(out["X12A"], -1.5 / s - 19 / (8 * s**3), rel_tol=0, abs_tol=2e-9)
    assert math.isclose(out["Y12B"], 1.5 / s**2, rel_tol=0, abs_tol=2e-7)
    assert math.isclose(out["X12C"], -1 / s**3, rel_tol=0, abs_tol=2e-9)


@pytest.mark.parametrize("bad", [2.0, 1.0, -5.0, float("nan"), float("inf")])
def test_rejects_bad_scalar(bad):
    with pytest.raises(ValueError, match="s"):
        hydro.pair_scalars(bad)


def test_rejects_bad_array_entry():
    with pytest.raises(ValueError, match="s"):
        hydro.pair_scalars(np.array([2.5, 2.0, 3.0]))
    with pytest.raises(ValueError, match="s"):
        hydro.pair_scalars(np.array([2.5, np.nan]))
