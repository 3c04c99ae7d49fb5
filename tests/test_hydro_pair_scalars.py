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


def _exact_xa_sums(k_max):
    """S^XA_k and S^XG_k (k <= k_max) from the axisymmetric recurrences in exact rationals.

    Independent of the engine: reference two_sphere_series.md §1a, §1e (λ = 1).
    """
    from fractions import Fraction as Fr
    from math import comb

    P = {(1, 0, 0): Fr(1)}
    V = {(1, 0, 0): Fr(1)}
    for k in range(1, k_max + 1):
        for n in range(1, k_max - k + 3):
            for p in range(n - 1, k + 1):
                q = k - p
                sp = Fr(0)
                sv = Fr(0)
                for m in range(1, q + 1):
                    c = comb(n + m, n)
                    alpha = Fr(n * (2 * n + 1) * (2 * n * m - n - m + 2),
                               2 * (n + 1) * (2 * m - 1) * (n + m))  # fmt: skip
                    beta = Fr(n * (2 * n - 1), 2 * (n + 1))
                    gamma = Fr(n * (4 * n * n - 1), 2 * (n + 1) * (2 * m + 1))
                    pm = P.get((m, q - m, p - n - 1), 0)
                    term = alpha * P.get((m, q - m, p - n + 1), 0) - beta * pm
                    term -= gamma * V.get((m, q - m - 2, p - n + 1), 0)
                    sp += c * term
                    sv += c * pm
                if sp:
                    P[(n, p, q)] = sp
                v = sp - Fr(2 * n, (n + 1) * (2 * n + 3)) * sv
                if v:
                    V[(n, p, q)] = v
    s_xa = [sum(P.get((1, k - q, q), 0) for q in range(k + 1)) for k in range(k_max + 1)]
    s_xg = [Fr(3, 4) * sum(P.get((2, k - q, q), 0) for q in range(k + 1))
            for k in range(k_max + 1)]  # fmt: skip
    return s_xa, s_xg


def test_exact_rational_far_field_series():
    # Direct far-field series (§2) from exact S_k: X11A = Σ_even S^XA_k s^-k, X12A = -Σ_odd,
    # X11G = Σ_odd S^XG_k s^-k, X12G = -Σ_even. Truncation at k = 36 leaves < 1e-15 at s >= 6.
    s_xa, s_xg = _exact_xa_sums(36)
    assert [float(v) for v in s_xa[:6]] == [1, 1.5, 2.25, 2.375, 93 / 16, 387 / 32]
    assert float(s_xg[2]) == 3.75
    for s in (6.0, 10.0):

        def series(coef, parity, s=s):
            return sum(float(c) * s**-k for k, c in enumerate(coef) if k % 2 == parity)

        out = hydro.pair_scalars(s)
        assert math.isclose(out["X11A"], series(s_xa, 0), rel_tol=1e-12)
        assert math.isclose(out["X12A"], -series(s_xa, 1), rel_tol=1e-12)
        assert math.isclose(out["X11G"], series(s_xg, 1), rel_tol=1e-12)
        assert math.isclose(out["X12G"], -series(s_xg, 0), rel_tol=1e-12)
