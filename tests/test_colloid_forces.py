"""Pair interaction (SPEC §3) against an independent numpy implementation of the formulas."""

import heteroagg as ha
import numpy as np
import pytest
from heteroagg import colloid
from scipy.optimize import brentq, minimize_scalar

EPS0 = 8.8541878188e-12  # F/m, CODATA 2022
MV = 1e-3


def reference(h, psi_i, psi_j, p):
    """(V, F) from the SPEC §3 formulas; works for complex h (complex-step derivatives).

    vdW: V = −C f/(h+z0), f = 1/(1+14h/λ), so F = −dV/dh = −C [f/(h+z0)² + (14/λ) f²/(h+z0)].
    EDL: V = K [Ψ_iΨ_j e^{−κh} − ¼ S e^{−2κh}], F = Kκ [Ψ_iΨ_j e^{−κh} − ½ S e^{−2κh}].
    Contact (h < 0): DLVO frozen at h = 0, F += (4/3) E* √(a/2) (−h)^{3/2},
    V = V(0) − F(0) h + (8/15) E* √(a/2) (−h)^{5/2}.
    """
    h = np.asarray(h)
    c = p.hamaker * p.radius / 12.0
    k = 2 * np.pi * p.relative_permittivity * EPS0 * p.radius
    cross = psi_i * psi_j
    s = psi_i**2 + psi_j**2

    def dlvo(x):
        f = 1.0 / (1.0 + 14.0 * x / p.retardation_wavelength)
        v_vdw = -c * f / (x + p.z0)
        f_vdw = -c * (f / (x + p.z0) ** 2 + 14.0 / p.retardation_wavelength * f**2 / (x + p.z0))
        e = np.exp(-p.kappa * x)
        v_edl = k * (cross * e - 0.25 * s * e**2)
        f_edl = k * p.kappa * (cross * e - 0.5 * s * e**2)
        return v_vdw + v_edl, f_vdw + f_edl

    e_star = p.youngs_modulus / (2 * (1 - p.poisson_ratio**2))
    sq_r = np.sqrt(p.radius / 2)
    v0, f0 = dlvo(0.0)
    neg = np.real(h) < 0
    hp = np.where(neg, 0.0, h)
    d = np.where(neg, -h, 0.0)
    v_pos, f_pos = dlvo(hp)
    v_neg = v0 + f0 * d + 8.0 / 15.0 * e_star * sq_r * d**2.5
    f_neg = f0 + 4.0 / 3.0 * e_star * sq_r * d**1.5
    return np.where(neg, v_neg, v_pos), np.where(neg, f_neg, f_pos)


def gaps():
    """Contact branch, the z0 scale, the Debye length and the far tail (m)."""
    return np.concatenate([-np.geomspace(3e-9, 1e-13, 30), [0.0], np.geomspace(1e-13, 2e-6, 120)])


PAIRS = [(40, 40), (40, -40), (5, 5), (30, -10), (-20, -20), (0, 0)]
OTHER = ha.PhysicalParams(
    radius=1e-6,
    kappa=3e7,
    hamaker=2e-20,
    z0=0.3e-9,
    retardation_wavelength=80e-9,
    relative_permittivity=78.0,
    youngs_modulus=1e9,
    poisson_ratio=0.2,
)
PARAMS = [ha.PhysicalParams(), OTHER]


@pytest.mark.parametrize("p", PARAMS, ids=["table1", "other"])
@pytest.mark.parametrize(("a", "b"), PAIRS)
def test_against_independent_formulas(p, a, b):
    h = gaps()
    psi_i, psi_j = a * MV, b * MV
    v_ref, f_ref = reference(h, psi_i, psi_j, p)
    scale_f = abs(reference(0.0, psi_i, psi_j, p)[1])
    scale_v = abs(reference(0.0, psi_i, psi_j, p)[0])
    f = colloid.force(h, psi_i, psi_j, p)
    v = colloid.potential(h, psi_i, psi_j, p)
    # Same formulas in different algebraic form: agreement to round-off. The absolute floor
    # (1e-13 of the contact value) covers the cancellation where like-pair F or V crosses zero.
    np.testing.assert_allclose(f, f_ref, rtol=1e-12, atol=1e-13 * scale_f)
    np.testing.assert_allclose(v, v_ref, rtol=1e-12, atol=1e-13 * scale_v)


@pytest.mark.parametrize("p", PARAMS, ids=["table1", "other"])
@pytest.mark.parametrize(("a", "b"), PAIRS)
def test_derivative_against_complex_step(p, a, b):
    # Complex step: dF/dh = Im F(h + i t)/t, exact to round-off for analytic F (t = 1e-30 m).
    h = gaps()
    h = h[h != 0.0]  # F is not differentiable at h = 0 (DMT contact)
    psi_i, psi_j = a * MV, b * MV
    t = 1e-30
    df_ref = np.imag(reference(h + 1j * t, psi_i, psi_j, p)[1]) / t
    df = colloid.force_derivative(h, psi_i, psi_j, p)
    scale = np.abs(df_ref).max()
    np.testing.assert_allclose(df, df_ref, rtol=1e-10, atol=1e-14 * scale)
    # The contact stiffness is the Hertz slope only: −2 E* √(a/2) √(−h).
    neg = h < 0
    e_star = p.youngs_modulus / (2 * (1 - p.poisson_ratio**2))
    hertz = -2.0 * e_star * np.sqrt(p.radius / 2) * np.sqrt(-h[neg])
    np.testing.assert_allclose(df[neg], hertz, rtol=1e-12)


@pytest.mark.parametrize(("a", "b"), PAIRS)
def test_derivatives_match_finite_differences(a, b):
    """dF/dh and F = −dV/dh by central differences of the package's own F and V."""
    p = ha.PhysicalParams()
    psi_i, psi_j = a * MV, b * MV
    h = gaps()
    h = h[h != 0.0]
    # step 1e-4 of the local length scale: truncation ~1e-8, round-off ~1e-12 (relative)
    step = 1e-4 * np.where(h < 0, -h, np.minimum(h + p.z0, p.debye_length))
    f = colloid.force(h, psi_i, psi_j, p)
    df = colloid.force_derivative(h, psi_i, psi_j, p)
    fd_f = (colloid.force(h + step, psi_i, psi_j, p) - colloid.force(h - step, psi_i, psi_j, p)) / (
        2 * step
    )
    fd_v = -(
        colloid.potential(h + step, psi_i, psi_j, p) - colloid.potential(h - step, psi_i, psi_j, p)
    ) / (2 * step)
    f_contact = abs(colloid.force(0.0, psi_i, psi_j, p))
    # Relative 1e-6, floored near the zero crossings of like-pair F and dF/dh.
    np.testing.assert_allclose(fd_v, f, rtol=1e-6, atol=1e-9 * f_contact)
    np.testing.assert_allclose(fd_f, df, rtol=1e-6, atol=1e-9 * np.abs(df).max())


def test_signs():
    p = ha.PhysicalParams()
    h = np.geomspace(1e-12, 1e-6, 400)
    # Unlike: attractive at every gap (both vdW and double layer attract).
    assert np.all(colloid.force(h, 0.04, -0.04, p) < 0)
    assert np.all(colloid.potential(h, 0.04, -0.04, p) < 0)
    # Like: double layer repulsion beyond a few nm; energy barrier; primary minimum at contact.
    # (beyond ~120 nm the retarded vdW tail wins again: shallow secondary minimum)
    far = h[(h > 3e-9) & (h < 100e-9)]
    assert np.all(colloid.force(far, 0.04, 0.04, p) > 0)
    assert colloid.potential(h, 0.04, 0.04, p).max() > 0
    assert colloid.potential(0.0, 0.04, 0.04, p) < 0
    # The sign of the like pair does not matter; i <-> j symmetric.
    assert colloid.force(5e-9, -0.02, -0.02, p) == colloid.force(5e-9, 0.02, 0.02, p)
    assert colloid.force(5e-9, 0.01, -0.03, p) == colloid.force(5e-9, -0.03, 0.01, p)
    # Uncharged: pure vdW attraction.
    assert np.all(colloid.force(h, 0.0, 0.0, p) < 0)
    # Overlap is repelled once the Hertz term beats the adhesion.
    assert colloid.force(-2e-9, 0.04, -0.04, p) > 0


@pytest.mark.parametrize(("a", "b"), [(40, -40), (40, 40), (5, 5)])
def test_continuous_at_contact(a, b):
    p = ha.PhysicalParams()
    psi_i, psi_j = a * MV, b * MV
    f0 = colloid.force(0.0, psi_i, psi_j, p)
    v0 = colloid.potential(0.0, psi_i, psi_j, p)
    df0 = colloid.force_derivative(0.0, psi_i, psi_j, p)
    k_h = 4.0 / 3.0 * p.effective_modulus * np.sqrt(p.radius / 2)
    for eps in (1e-12, 1e-15, 1e-18):
        # The jumps vanish like the one-sided Taylor terms (no step at h = 0):
        # F(ε) − F0 ≈ F'(0+) ε, F(−ε) − F0 = k_H ε^{3/2}, |V(±ε) − V0| ≈ |F0| ε.
        rf, rv = 1e-15 * abs(f0), 1e-15 * abs(v0)
        assert abs(colloid.force(eps, psi_i, psi_j, p) - f0) <= 1.01 * abs(df0) * eps + rf
        assert abs(colloid.force(-eps, psi_i, psi_j, p) - f0) <= 1.01 * k_h * eps**1.5 + rf
        for h in (-eps, eps):
            assert abs(colloid.potential(h, psi_i, psi_j, p) - v0) <= 1.01 * abs(f0) * eps + rv


def test_bonded_pair_equilibrium_overlap():
    p = ha.PhysicalParams()
    h_eq = brentq(lambda h: colloid.force(h, 0.04, -0.04, p), -10e-9, 0.0, xtol=1e-24)
    # Closed form: (−h)^{3/2} = |F(0)| / ((4/3) E* √(a/2)).
    _, f0 = reference(0.0, 0.04, -0.04, p)
    e_star = p.youngs_modulus / (2 * (1 - p.poisson_ratio**2))
    expect = (abs(f0) / (4.0 / 3.0 * e_star * np.sqrt(p.radius / 2))) ** (2.0 / 3.0)
    assert -h_eq == pytest.approx(expect, rel=1e-10)
    assert 0.4e-9 < -h_eq < 0.6e-9  # SPEC §3.3: "about 0.5 nm"
    assert abs(f0) == pytest.approx(1.5e-8, rel=0.1)  # SPEC §3: adhesion ≈ 1.5e-8 N
    # Stable: restoring stiffness and a potential minimum.
    assert colloid.force_derivative(h_eq, 0.04, -0.04, p) < 0
    v = colloid.potential(np.array([h_eq - 1e-11, h_eq, h_eq + 1e-11]), 0.04, -0.04, p)
    assert v[1] < v[0] and v[1] < v[2]


def test_like_pair_barriers():
    """Barrier maximum of the like pair against a dense scan of the reference formulas."""
    p = ha.PhysicalParams()
    for psi, lo, hi in ((5 * MV, 0.3, 1.0), (40 * MV, 300.0, 500.0)):
        h = np.linspace(0.0, 40e-9, 400001)
        v_ref = reference(h, psi, psi, p)[0].max()
        i = int(np.argmax(colloid.potential(h, psi, psi, p)))
        res = minimize_scalar(
            lambda x, psi=psi: -colloid.potential(x, psi, psi, p),
            bracket=(h[i - 1], h[i], h[i + 1]),
        )
        # the grid spacing (0.1 pm) puts the grid maximum within ~1e-9 (relative) of the peak
        assert -res.fun == pytest.approx(v_ref, rel=1e-8)
        assert lo < -res.fun / p.kT < hi


def test_broadcasting_and_scalars():
    p = ha.PhysicalParams()
    h = np.linspace(0, 20e-9, 5)
    psi_i = np.array([[0.04], [0.01], [-0.02]])
    psi_j = -0.04
    for fn in (colloid.force, colloid.potential, colloid.force_derivative):
        out = fn(h, psi_i, psi_j, p)
        assert out.shape == (3, 5)
        for r in range(3):
            for c in range(5):
                assert out[r, c] == fn(float(h[c]), float(psi_i[r, 0]), psi_j, p)
        assert isinstance(fn(1e-9, 0.04, -0.04), float)
        assert fn([], 0.04, 0.04, p).shape == (0,)
    # default params = Table 1
    assert colloid.force(1e-9, 0.04, -0.04) == colloid.force(1e-9, 0.04, -0.04, p)
    # lists are accepted; non-contiguous views too
    hh = np.linspace(0, 1e-8, 20)[::3]
    np.testing.assert_array_equal(
        colloid.force(hh, 0.04, 0.04), colloid.force(list(hh), [0.04] * len(hh), 0.04)
    )


def test_bad_input():
    with pytest.raises(ValueError, match="h"):
        colloid.force(np.nan, 0.04, 0.04)
    with pytest.raises(ValueError, match="psi_i"):
        colloid.potential(1e-9, "abc", 0.04)
    with pytest.raises(ValueError, match="psi_j"):
        colloid.force_derivative(1e-9, 0.04, np.inf)
    with pytest.raises(ValueError, match="broadcast"):
        colloid.force(np.zeros(3), np.zeros(4), 0.0)
    with pytest.raises(ValueError, match="params"):
        colloid.force(1e-9, 0.04, 0.04, params={"radius": 1e-6})
    with pytest.raises(ValueError, match="rel"):
        colloid.interaction_range(0.04, -0.04, rel=0.0)
    with pytest.raises(ValueError, match="rel"):
        colloid.interaction_range(0.04, -0.04, rel=1.5)
    with pytest.raises(ValueError, match="psi_i"):
        colloid.interaction_range([0.04, 0.01], -0.04)


@pytest.mark.parametrize(("a", "b"), [(40, -40), (40, 40), (5, 5), (0, 0)])
@pytest.mark.parametrize("rel", [1e-3, 1e-6, 1e-8])
def test_interaction_range_threshold(a, b, rel):
    p = ha.PhysicalParams()
    psi_i, psi_j = a * MV, b * MV
    r = colloid.interaction_range(psi_i, psi_j, p, rel=rel)
    thr = rel * abs(reference(0.0, psi_i, psi_j, p)[1])
    assert abs(reference(r, psi_i, psi_j, p)[1]) == pytest.approx(thr, rel=1e-8)
    beyond = r * np.linspace(1.0 + 1e-9, 30.0, 200000)
    assert np.all(np.abs(reference(beyond, psi_i, psi_j, p)[1]) < thr)


@pytest.mark.parametrize("rel", [1e-2, 1e-5, 1e-8])
def test_interaction_range_pure_double_layer(rel):
    # A_H = 0, Ψ_j = −Ψ_i: |F|/|F(0)| = (y + y²)/2 with y = e^{−κh}, so y = (√(1+8 rel) − 1)/2.
    p = ha.PhysicalParams(hamaker=0.0)
    y = (np.sqrt(1 + 8 * rel) - 1) / 2
    expect = -np.log(y) / p.kappa
    assert colloid.interaction_range(0.03, -0.03, p, rel=rel) == pytest.approx(expect, rel=1e-9)
