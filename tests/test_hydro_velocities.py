"""heteroagg.hydro.velocities: limits, two-sphere exactness, Batchelor-Green, invariance, errors."""

import numpy as np
import pytest
from heteroagg import hydro
from heteroagg.bench import compact_cluster

PI = np.pi


def test_isolated_sphere_si_units():
    # U = F/(6πμa), Ω = T/(8πμa³) in SI units (a = 0.5 µm, μ = 1 mPa s).
    a, mu = 5e-7, 1e-3
    f = np.array([[1e-12, -2e-12, 3e-13]])
    t = np.array([[1e-19, 0.0, -2e-19]])
    u, w = hydro.velocities([[1e-6, 2e-6, -3e-6]], f, t, radius=a, viscosity=mu)
    np.testing.assert_allclose(u, f / (6 * PI * mu * a), rtol=1e-13)
    np.testing.assert_allclose(w, t / (8 * PI * mu * a**3), rtol=1e-13)


def test_free_sphere_in_shear_moves_with_fluid_and_spins():
    a, mu, g = 2.0, 0.7, 3.0
    x = np.array([[0.4, -1.5, 2.0]])
    u, w, s = hydro.velocities(x, shear_rate=g, radius=a, viscosity=mu, stresslets=True)
    np.testing.assert_allclose(u, [[0.0, 0.0, g * x[0, 1]]], atol=1e-14)
    np.testing.assert_allclose(w, [[g / 2, 0.0, 0.0]], atol=1e-14)
    e_inf = np.array([[0, 0, 0], [0, 0, g / 2], [0, g / 2, 0]])
    np.testing.assert_allclose(s[0], 20 / 3 * PI * mu * a**3 * e_inf, atol=1e-12)


def _pair_exact(s, d, forces, torques, shear_rate):
    """Independent two-sphere solve R_FU V = (F, T) + R_FE : E∞ built from pair_scalars and the
    KK tensor forms with d from each row sphere to its partner (fts_assembly.md §3)."""
    sc = hydro.pair_scalars(s)
    eye = np.eye(3)
    eps = np.zeros((3, 3, 3))  # Levi-Civita
    for i, j, k, v in [
        (0, 1, 2, 1),
        (1, 2, 0, 1),
        (2, 0, 1, 1),
        (0, 2, 1, -1),
        (2, 1, 0, -1),
        (1, 0, 2, -1),
    ]:
        eps[i, j, k] = v
    r = np.zeros((12, 12))
    e_inf = shear_rate * np.array([[0, 0, 0], [0, 0, 0.5], [0, 0.5, 0]])
    rhs = np.concatenate([forces[0], torques[0], forces[1], torques[1]]).astype(float)
    for row in range(2):
        n = d if row == 0 else -d
        nn = np.outer(n, n)
        for col in range(2):
            k = "11" if row == col else "12"
            A = 6 * PI * (sc["X" + k + "A"] * nn + sc["Y" + k + "A"] * (eye - nn))
            C = 8 * PI * (sc["X" + k + "C"] * nn + sc["Y" + k + "C"] * (eye - nn))
            B = 4 * PI * sc["Y" + k + "B"] * np.einsum("ijk,k->ij", eps, n)
            r[6 * row : 6 * row + 3, 6 * col : 6 * col + 3] = A
            r[6 * row + 3 : 6 * row + 6, 6 * col + 3 : 6 * col + 6] = C
            r[6 * row + 3 : 6 * row + 6, 6 * col : 6 * col + 3] = B
            r[6 * col : 6 * col + 3, 6 * row + 3 : 6 * row + 6] = B.T
            # strain coupling: F_col += G^{row,col}ᵀ : E (G is S_row <- U_col), T_col += Hᵀ : E
            G = (
                4
                * PI
                * (
                    sc["X" + k + "G"] * np.einsum("ij,k->ijk", nn - eye / 3, n)
                    + sc["Y" + k + "G"]
                    * (
                        np.einsum("i,jk->ijk", n, eye)
                        + np.einsum("j,ik->ijk", n, eye)
                        - 2 * np.einsum("i,j,k->ijk", n, n, n)
                    )
                )
            )
            H = (
                8
                * PI
                * sc["Y" + k + "H"]
                * (np.einsum("ikl,l,j->ijk", eps, n, n) + np.einsum("jkl,l,i->ijk", eps, n, n))
            )
            rhs[6 * col : 6 * col + 3] += np.einsum("ijk,ij->k", G, e_inf)
            rhs[6 * col + 3 : 6 * col + 6] += np.einsum("ijk,ij->k", H, e_inf)
    return np.linalg.solve(r, rhs)


@pytest.mark.parametrize("s", [2.001, 2.05, 2.5, 4.0, 6.5])
def test_two_spheres_equal_exact_result(s):
    d = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    x = np.array([[0.3, -0.2, 0.1], [0.3, -0.2, 0.1] + s * d])
    rng = np.random.default_rng(3)
    f, t = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    u, w = hydro.velocities(x, f, t, shear_rate=0.8, lubrication_cutoff=1e-6)
    v = _pair_exact(s, d, f, t, 0.8)
    u_inf = np.stack([[0, 0, 0.8 * xi[1]] for xi in x])
    np.testing.assert_allclose((u - u_inf).ravel(), v.reshape(2, 2, 3)[:, 0].ravel(), atol=1e-11)
    np.testing.assert_allclose(
        (w - [0.4, 0, 0]).ravel(), v.reshape(2, 2, 3)[:, 1].ravel(), atol=1e-11
    )


def _relative_motion(s):
    """Batchelor-Green G, H, A, B from the public API (shear u = γ̇ y e_z, γ̇ = 1)."""
    g_f = (
        3
        * PI
        * np.diff(hydro.velocities([[0, 0, 0], [s, 0, 0]], [[-1, 0, 0], [1, 0, 0]])[0][:, 0])[0]
    )
    h_f = (
        3
        * PI
        * np.diff(hydro.velocities([[0, 0, 0], [s, 0, 0]], [[0, -1, 0], [0, 1, 0]])[0][:, 1])[0]
    )
    # Extensional axis of E∞ = (e_y e_z + e_z e_y)/2: e = (0, 1, 1)/√2, e·E·e = 1/2.
    e = np.array([0, 1, 1]) / np.sqrt(2)
    u, _ = hydro.velocities([[0, 0, 0], s * e], shear_rate=1.0)
    a_f = 1 - (u[1] - u[0]) @ e / (s * 0.5)
    # Pair along y: ṙ_z = s/2 (vorticity) + (1 − B) s/2 (strain).
    u, _ = hydro.velocities([[0, 0, 0], [0, s, 0]], shear_rate=1.0)
    b_f = 2 - 2 * (u[1, 2] - u[0, 2]) / s
    return g_f, h_f, a_f, b_f


def test_batchelor_green_vs_reference(reference):
    ref = reference("relative_motion_equal.csv")
    for i, s in enumerate(ref["s"]):
        got = _relative_motion(s)
        for name, val in zip("GHAB", got, strict=True):
            # Table printed to 5 decimals: 1e-5 absolute (rounding + the reference's own scalars).
            assert abs(val - ref[name][i]) <= 1e-5, (s, name, val, ref[name][i])
    assert _relative_motion(2.025)[2] > 0.9  # strain sign (A > 0: slower than affine)


def test_batchelor_green_far_field_series():
    for s in [8.0, 12.0, 20.0]:
        g_f, h_f, a_f, b_f = _relative_motion(s)
        a_ser = 5 / s**3 - 8 / s**5 + 25 / s**6 - 35 / s**8 + 125 / s**9
        b_ser = (16 / s**5 + 10 / s**8) / 3
        assert abs(a_f - a_ser) < 30 / s**7
        assert abs(b_f - b_ser) < 30 / s**7
        assert abs(g_f - (1 - 1.5 / s + 1 / s**3 - 3.75 / s**4)) < 20 / s**5
        assert abs(h_f - (1 - 0.75 / s - 0.5 / s**3)) < 20 / s**5


def test_golden_pair_shear():
    # fts_assembly.md §6.7 (csv scalars at s = 2.5; 1e-4 relative to the largest component).
    e = np.ones(3) / np.sqrt(3)
    u, w, s = hydro.velocities([[0, 0, 0], 2.5 * e], shear_rate=1.0, stresslets=True)
    np.testing.assert_allclose(u[0], [0.07004009, 0.09042619, 0.09042619], atol=1.4e-4)
    np.testing.assert_allclose(u[1], [-0.07004009, -0.09042619, 1.35294949], atol=1.4e-4)
    np.testing.assert_allclose(w[1], [0.5, -0.02418692, 0.02418692], atol=5e-5)
    np.testing.assert_allclose(s[0][1, 2], 11.33761911, rtol=1e-4)


def _rot(rng):
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def test_rotation_and_permutation_invariance():
    rng = np.random.default_rng(7)
    x = compact_cluster(6, seed=4)
    f, t = rng.normal(size=(6, 3)), rng.normal(size=(6, 3))
    u, w = hydro.velocities(x, f, t)
    q = _rot(rng)
    ur, wr = hydro.velocities(x @ q.T + [1.0, -2.0, 0.5], f @ q.T, t @ q.T)
    np.testing.assert_allclose(ur, u @ q.T, atol=1e-12)
    np.testing.assert_allclose(wr, w @ q.T, atol=1e-12)
    perm = rng.permutation(6)
    up, wp = hydro.velocities(x[perm], f[perm], t[perm])
    np.testing.assert_allclose(up, u[perm], atol=1e-13)
    np.testing.assert_allclose(wp, w[perm], atol=1e-13)
    # Shear: rotation by π about the vorticity axis x maps u∞ = y e_z onto itself.
    us, ws = hydro.velocities(x, f, t, shear_rate=1.0)
    qx = np.diag([1.0, -1.0, -1.0])
    uq, wq = hydro.velocities(x @ qx.T, f @ qx.T, t @ qx.T, shear_rate=1.0)
    np.testing.assert_allclose(uq, us @ qx.T, atol=1e-12)
    np.testing.assert_allclose(wq, ws @ qx.T, atol=1e-12)


def test_continuity_across_lubrication_taper():
    d = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    ss = np.linspace(6.9, 8.1, 121)
    us = np.array(
        [
            hydro.velocities([[0, 0, 0], s * d], [[1, 0.3, 0], [0, 0, 0]], shear_rate=1.0)[0][1]
            for s in ss
        ]
    )
    steps = np.abs(np.diff(us, axis=0)).max(axis=1)
    # Smooth: no step exceeds twice the median step (a jump of 1e-4 would be ~10x larger).
    assert steps.max() < 2 * np.median(steps) + 1e-12


def test_parallel_equals_sequential():
    x = compact_cluster(20, seed=2)
    f = np.random.default_rng(0).normal(size=(20, 3))
    a = hydro.velocities(x, f, shear_rate=1.0, parallel=True)
    b = hydro.velocities(x, f, shear_rate=1.0, parallel=False)
    np.testing.assert_allclose(a[0], b[0], atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"positions": [[0, 0, 0], [1.9, 0, 0]]}, "positions"),
        ({"positions": [[0, 0, np.nan]]}, "positions"),
        ({"positions": [[0, 0]]}, "positions"),
        ({"positions": [[0, 0, 0]], "forces": [[1, 2]]}, "forces"),
        ({"positions": [[0, 0, 0]], "torques": [[1, 2, np.inf]]}, "torques"),
        ({"positions": [[0, 0, 0]], "radius": -1.0}, "radius"),
        ({"positions": [[0, 0, 0]], "viscosity": 0.0}, "viscosity"),
        ({"positions": [[0, 0, 0]], "shear_rate": np.nan}, "shear_rate"),
        ({"positions": [[0, 0, 0]], "lubrication_cutoff": 0.0}, "lubrication_cutoff"),
    ],
)
def test_bad_input_raises_value_error(kwargs, field):
    with pytest.raises(ValueError, match=field):
        hydro.velocities(**kwargs)


def test_slight_overlap_within_tolerance_is_accepted():
    u, _ = hydro.velocities([[0, 0, 0], [1.995, 0, 0]], [[1, 0, 0], [-1, 0, 0]])
    assert np.all(np.isfinite(u))
    # Squeezing flow: approach is strongly hindered (lubrication at the cutoff gap).
    assert u[0, 0] - u[1, 0] < 1e-2 / (6 * PI)
