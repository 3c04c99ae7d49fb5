"""Surface composition by the dart method (paper and probe-accessible variants), checked against
analytic projections (dimer), a pixel rasterisation of the same views (tests/_clusters.py), known
limits, and the binomial statistics of the dart estimate."""

import os
import subprocess
import sys

import numpy as np
import pytest
from _clusters import (
    A,
    B,
    icosahedron,
    lens_area,
    octahedron,
    random_cluster,
    raster_fraction,
    rotation_about_y,
)
from heteroagg import analysis as an
from scipy import integrate, stats

DIMER = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
DIMER_T = np.array([A, B])


@pytest.mark.parametrize("alpha", [0.0, 0.3, 0.7, 1.2, np.pi / 2])
def test_dimer_fixed_view_against_lens_formula(alpha):
    # Rotation about y by alpha: projected separation s = 2 cos(alpha), B (at +x) in front.
    # Visible area: B its whole disc π, A the disc minus the lens L(s); R = cos(alpha) + 1.
    darts = 400_000
    c = an.surface_counts(DIMER, DIMER_T, 1.0, rotations=rotation_about_y(alpha), darts=darts)
    s = 2.0 * np.cos(alpha)
    lens = lens_area(min(s, 2.0))
    phi = (np.pi - lens) / (2 * np.pi - lens)
    half = np.cos(alpha) + 1.0
    cover = (2 * np.pi - lens) / (2 * half) ** 2
    hits = int(c.hits_a[0] + c.hits_b[0])
    assert c.darts[0] == darts
    assert c.half_side[0] == pytest.approx(half, abs=1e-12)
    assert abs(c.phi_a[0] - phi) <= 4 * np.sqrt(phi * (1 - phi) / hits) + 1e-12
    assert abs(hits / darts - cover) <= 4 * np.sqrt(cover * (1 - cover) / darts)


@pytest.mark.parametrize("alpha", [0.3, 0.7, 1.2])
def test_dimer_fixed_view_accessible_against_rasterisation(alpha):
    # The probe's contact sets are spheres of radius 2a that overlap; the first one reached is
    # not always the one with the front-most centre (that shortcut would give the B the whole lens:
    # φ_A 0.37 instead of 0.43 at alpha = 0.3).
    q = rotation_about_y(alpha)
    darts = 400_000
    c = an.surface_counts(DIMER, DIMER_T, 1.0, "accessible", rotations=q, darts=darts)
    phi_c = raster_fraction(DIMER, DIMER_T, 1.0, q, 2.0, 800)[0]
    phi_f = raster_fraction(DIMER, DIMER_T, 1.0, q, 2.0, 1600)[0]
    hits = int(c.hits_a[0] + c.hits_b[0])
    tol = 4 * np.sqrt(phi_f * (1 - phi_f) / hits) + max(2 * abs(phi_c - phi_f), 3e-4)
    assert abs(c.phi_a[0] - phi_f) <= tol


@pytest.mark.parametrize("method, r_hit", [("paper", 1.0), ("accessible", 2.0)])
@pytest.mark.parametrize("seed", [11, 12])
def test_random_cluster_views_against_rasterisation(method, r_hit, seed):
    pos, t = random_cluster(30, seed, p_b=0.4)
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    darts = 1_000_000
    c = an.surface_counts(pos, t, 1.0, method, rotations=q, darts=darts, seed=seed)
    phi_c, cover_c, half = raster_fraction(pos, t, 1.0, q, r_hit, 600)
    phi_f, cover_f, _ = raster_fraction(pos, t, 1.0, q, r_hit, 1200)
    assert c.half_side[0] == pytest.approx(half, abs=1e-12)
    hits = int(c.hits_a[0] + c.hits_b[0])
    # Tolerance: 4σ binomial + twice the coarse-fine difference of the rasterisation (its
    # discretisation error estimate), floored at 3e-4.
    tol_phi = 4 * np.sqrt(phi_f * (1 - phi_f) / hits) + max(2 * abs(phi_c - phi_f), 3e-4)
    assert abs(c.phi_a[0] - phi_f) <= tol_phi
    tol_cov = 4 * np.sqrt(cover_f * (1 - cover_f) / darts) + max(2 * abs(cover_c - cover_f), 3e-4)
    assert abs(hits / darts - cover_f) <= tol_cov


def test_dart_statistical_error_matches_binomial():
    # Fixed view, independent seeds: the spread of φ_A must match sqrt(φ(1−φ)/hits).
    pos, t = random_cluster(40, 5, p_b=0.4)
    q = rotation_about_y(0.4)
    n_seeds, darts = 40, 20_000
    phis, hits = [], []
    for s in range(n_seeds):
        c = an.surface_counts(pos, t, 1.0, rotations=q, darts=darts, seed=100 + s)
        phis.append(c.phi_a[0])
        hits.append(c.hits_a[0] + c.hits_b[0])
    phis = np.array(phis)
    p = phis.mean()
    var_pred = p * (1 - p) / np.mean(hits)
    chi2 = (n_seeds - 1) * phis.var(ddof=1) / var_pred
    lo, hi = stats.chi2.ppf([1e-4, 1 - 1e-4], n_seeds - 1)
    assert lo < chi2 < hi, (chi2, lo, hi)


def _dimer_orientation_moments(darts):
    """Variance over random orientations of the per-view φ_A of the AB dimer, and the mean
    binomial variance φ(1−φ)/hits, with u = cos(axis, view) uniform (analytic lens areas)."""

    def parts(u):
        s = 2.0 * np.sqrt(1.0 - u * u)
        lens = lens_area(s)
        dev2 = (0.5 * lens / (2 * np.pi - lens)) ** 2  # (φ_k − 1/2)², both front cases
        phi = 0.5 + np.sqrt(dev2)
        hits = darts * (2 * np.pi - lens) / (2 * (1.0 + np.sqrt(1 - u * u))) ** 2
        return dev2, phi * (1 - phi) / hits

    v_or = integrate.quad(lambda u: parts(u)[0], 0, 1)[0]
    v_bin = integrate.quad(lambda u: parts(u)[1], 0, 1)[0]
    return v_or, v_bin


def _dimer_accessible_orientation_variance():
    """Orientation variance of the per-view φ_A of the AB dimer for the probe method, from
    rasterised views (400² pixels) at 41 values of u = cos(axis, view), Simpson's rule."""
    us = np.linspace(0.0, 1.0, 41)
    dev2 = [
        (raster_fraction(DIMER, DIMER_T, 1.0, rotation_about_y(np.arcsin(u)), 2.0, 400)[0] - 0.5)
        ** 2
        for u in us
    ]
    return integrate.simpson(dev2, x=us)


@pytest.mark.parametrize("method", ["paper", "accessible"])
def test_dimer_random_orientations_half(method):
    # By symmetry (A front as often as B) φ_A = 1/2. Error of the mean over M views: orientation
    # variance (paper: analytic lens areas; accessible: rasterised views, ~3.5x larger since the
    # front sphere takes up to 100% of the probe hits) + binomial variance (paper formula; it is
    # < 1e-3 of the total for both methods at 10⁵ darts).
    m, darts = 100, 100_000
    v_or, v_bin = _dimer_orientation_moments(darts)
    if method == "accessible":
        v_or = _dimer_accessible_orientation_variance()
    sigma = np.sqrt((v_or + v_bin) / m)
    phi = an.surface_composition(DIMER, DIMER_T, 1.0, method, m, darts, seed=3)
    assert abs(phi - 0.5) < 4 * sigma, (phi, sigma)


def test_dimer_spread_over_seeds_matches_prediction():
    # Tests the orientation sampling (uniform on SO(3)) and the dart statistics together.
    m, darts, n_seeds = 40, 4000, 40
    v_or, v_bin = _dimer_orientation_moments(darts)
    phis = np.array(
        [an.surface_composition(DIMER, DIMER_T, 1.0, "paper", m, darts, s) for s in range(n_seeds)]
    )
    chi2 = (n_seeds - 1) * phis.var(ddof=1) / ((v_or + v_bin) / m)
    lo, hi = stats.chi2.ppf([1e-4, 1 - 1e-4], n_seeds - 1)
    assert lo < chi2 < hi, (chi2, lo, hi)
    assert abs(phis.mean() - 0.5) < 4 * np.sqrt((v_or + v_bin) / m / n_seeds)


@pytest.mark.parametrize("method", ["paper", "accessible"])
@pytest.mark.parametrize("kind, expected", [(A, 1.0), (B, 0.0)])
def test_lone_sphere(method, kind, expected):
    assert an.surface_composition([[0, 0, 0]], [kind], 2.0, method, 10, 1000) == expected


@pytest.mark.parametrize("shell", [octahedron, icosahedron])
def test_buried_b_is_inaccessible(shell):
    # A B enclosed by a contact shell of A: every probe position touching B overlaps an A (the
    # direction to any point is within 60° of a shell site), so the probe never reaches B and
    # φ_A = 1 exactly; the paper's darts still see B through the gaps of the projection.
    pos, t = shell()
    acc = an.surface_composition(pos, t, 1.0, "accessible", 100, 20_000)
    paper = an.surface_composition(pos, t, 1.0, "paper", 100, 20_000)
    assert acc == 1.0
    assert paper < 0.995
    assert paper > 0.8  # sanity: B shows only through the central gaps (≈ 0.9 here)
    # The view along a body diagonal / face normal shows B in the central gap.
    n = np.array([1.0, 1.0, 1.0]) if shell is octahedron else pos[1] + pos[2] + pos[3]
    n = n / np.linalg.norm(n)
    e1 = np.cross(n, [0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.cross(n, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    q = np.array([e1, np.cross(n, e1), n])
    c = an.surface_counts(pos, t, 1.0, "paper", rotations=q, darts=200_000)
    if shell is octahedron:
        assert c.hits_b[0] > 0
    ca = an.surface_counts(pos, t, 1.0, "accessible", rotations=q, darts=200_000)
    assert ca.hits_b[0] == 0


def test_reproducible_and_seed_dependent():
    pos, t = random_cluster(25, 9)
    a1 = an.surface_composition(pos, t, 1.0, orientations=20, darts=5000, seed=4)
    a2 = an.surface_composition(pos, t, 1.0, orientations=20, darts=5000, seed=4)
    a3 = an.surface_composition(pos, t, 1.0, orientations=20, darts=5000, seed=5)
    assert a1 == a2
    assert a1 != a3
    # Mean of per-view ratios, views drawn from streams 0..K-1.
    c = an.surface_counts(pos, t, 1.0, orientations=20, darts=5000, seed=4)
    assert a1 == pytest.approx(np.mean(c.phi_a), rel=1e-14)
    c5 = an.surface_counts(pos, t, 1.0, orientations=5, darts=5000, seed=4)
    np.testing.assert_array_equal(c5.hits_a, c.hits_a[:5])


def test_random_rotations_uniform_on_so3():
    # Haar measure: for any fixed unit vector e, (Q e)_i is uniform on [−1, 1] for each row i
    # (Archimedes), and rows are orthonormal. Kolmogorov–Smirnov at p = 1e-4.
    q = an.random_rotations(4000, seed=21)
    assert q.shape == (4000, 3, 3)
    np.testing.assert_allclose(
        q @ q.transpose(0, 2, 1), np.broadcast_to(np.eye(3), q.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(q), 1.0, atol=1e-12)
    for e in (np.array([1.0, 0, 0]), np.array([0, 0, 1.0]), np.array([1.0, 2, -2]) / 3):
        for row in range(3):
            x = q[:, row, :] @ e
            assert stats.kstest(x, stats.uniform(-1, 2).cdf).pvalue > 1e-4


def test_explicit_rotations_reproduce_random_views():
    pos, t = random_cluster(20, 8)
    drawn = an.surface_counts(pos, t, 1.0, "accessible", orientations=6, darts=4000, seed=2)
    given = an.surface_counts(
        pos, t, 1.0, "accessible", rotations=an.random_rotations(6, 2), darts=4000, seed=2
    )
    for x, y in zip(drawn, given, strict=True):
        np.testing.assert_array_equal(x, y)


SCRIPT = """
import numpy as np, polars as pl
from heteroagg import analysis as an
rng = np.random.default_rng(0)
pos = np.cumsum(rng.normal(size=(40, 3)), axis=0)
t = (rng.random(40) < 0.4).astype(int)
out = [an.surface_composition(pos, t, 1.0, m, 32, 3000, 7) for m in ("paper", "accessible")]
df = pl.DataFrame({"snapshot": np.repeat([0, 1], 20),
                   "aggregate": np.tile(np.repeat([0, 1], 10), 2), "type": t,
                   "x": pos[:, 0], "y": pos[:, 1], "z": pos[:, 2]})
r = an.analyse_clusters(df, 1.0, methods=("paper", "accessible"), orientations=16, darts=2000)
print(repr(out), r["phi_a"].to_list(), r["phi_a_accessible"].to_list())
"""


def test_independent_of_thread_count():
    outs = []
    for n in ("1", "2", "3"):
        env = dict(os.environ, RAYON_NUM_THREADS=n)
        res = subprocess.run(
            [sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, check=True
        )
        outs.append(res.stdout)
    assert outs[0] == outs[1] == outs[2]
