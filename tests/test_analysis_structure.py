"""Coordination numbers, three-particle angles and size measures on constructed clusters with
known answers, and against brute-force implementations (tests/_clusters.py)."""

import numpy as np
import pytest
from _clusters import (
    A,
    B,
    brute_angles,
    brute_contacts,
    icosahedron,
    octahedron,
    random_cluster,
)
from heteroagg import analysis as an


def test_octahedron_coordination_and_angles():
    pos, t = octahedron()
    nc = an.coordination_numbers(pos, t, 1.0)
    assert nc.dtype.kind == "i"
    np.testing.assert_array_equal(nc, [6, 1, 1, 1, 1, 1, 1])
    assert an.minority_coordination(pos, t, 1.0) == 6.0
    th = np.sort(an.three_particle_angles(pos, t, 1.0))
    # 12 adjacent A pairs at d = 2√2 a: 2 asin(√2/2) = 90°; 3 opposite pairs at d = 4a: 180°.
    expected = np.sort(np.r_[np.full(12, 2 * np.degrees(np.arcsin(np.sqrt(2) / 2))), [180.0] * 3])
    np.testing.assert_allclose(expected, np.r_[[90.0] * 12, [180.0] * 3], atol=1e-12)
    np.testing.assert_allclose(th, expected, atol=1e-12)
    # A-centred angles: each A touches only the B.
    assert an.three_particle_angles(pos, t, 1.0, center=A, ends=B).size == 0


def test_icosahedron_shell():
    pos, t = icosahedron()
    nc = an.coordination_numbers(pos, t, 1.0, contact_gap=1e-9)
    # Icosahedron edge = 2a · 1.0515 > 2a: the shell particles do not touch each other.
    np.testing.assert_array_equal(nc, [12] + [1] * 12)
    th = an.three_particle_angles(pos, t, 1.0, contact_gap=1e-9)
    assert th.size == 66
    np.testing.assert_allclose(np.sort(th), brute_angles(pos, t, 1.0, 1e-9), atol=1e-10)


@pytest.mark.parametrize("bond", [1.0, 0.9999])
def test_linear_aba_chain(bond):
    d = 2.0 * bond
    pos = np.array([[-d, 0, 0], [0, 0, 0], [d, 0, 0]], dtype=float)
    t = np.array([A, B, A])
    np.testing.assert_array_equal(an.coordination_numbers(pos, t, 1.0), [1, 2, 1])
    th = an.three_particle_angles(pos, t, 1.0)
    # eq 13 with d_AA = 2d: exactly 180° for touching spheres, slightly less when overlapped.
    np.testing.assert_allclose(th, [2 * np.degrees(np.arcsin(min(2 * d / 4, 1.0)))], atol=1e-12)
    if bond == 1.0:
        assert th[0] == 180.0


def test_equilateral_triangle():
    pos = np.array([[0, 0, 0], [2, 0, 0], [1, np.sqrt(3), 0]], dtype=float)
    gap = 1e-9  # |r| = 2a up to rounding
    for t in ([B, A, A], [A, B, A], [A, A, B]):
        t = np.array(t)
        np.testing.assert_allclose(an.three_particle_angles(pos, t, 1.0, contact_gap=gap), [60.0])
        assert an.three_particle_angles(pos, t, 1.0, 0, 0, gap).size == 0
        assert an.three_particle_angles(pos, t, 1.0, 0, 1, gap).size == 0
    all_a = np.array([A, A, A])
    th = an.three_particle_angles(pos, all_a, 1.0, center=A, ends=A, contact_gap=gap)
    np.testing.assert_allclose(th, [60.0] * 3, atol=1e-9)


@pytest.mark.parametrize("kind", [A, B])
def test_lone_sphere(kind):
    pos, t = np.array([[1.0, -2.0, 3.0]]), np.array([kind])
    np.testing.assert_array_equal(an.coordination_numbers(pos, t, 0.5), [0])
    assert an.three_particle_angles(pos, t, 0.5).size == 0
    assert an.outer_radius(pos, 0.5) == 0.5
    assert an.radius_of_gyration(pos, 0.5) == 0.0
    assert an.radius_of_gyration(pos, 0.5, include_sphere_inertia=True) == pytest.approx(
        np.sqrt(0.6) * 0.5, rel=1e-15
    )
    mc = an.minority_coordination(pos, t, 0.5)
    assert (mc == 0.0) if kind == B else np.isnan(mc)


def test_contact_gap_boundary():
    pos = np.array([[0, 0, 0], [2.001, 0, 0]], dtype=float)
    t = np.array([A, B])
    np.testing.assert_array_equal(an.coordination_numbers(pos, t, 1.0), [0, 0])
    np.testing.assert_array_equal(an.coordination_numbers(pos, t, 1.0, 0.0011), [1, 1])
    np.testing.assert_array_equal(an.coordination_numbers(pos, t, 1.0, 0.0009), [0, 0])
    # Negative gap: only pairs overlapping by more than |gap| count.
    pos2 = np.array([[0, 0, 0], [1.999, 0, 0]], dtype=float)
    np.testing.assert_array_equal(an.coordination_numbers(pos2, t, 1.0, -0.0005), [1, 1])
    np.testing.assert_array_equal(an.coordination_numbers(pos2, t, 1.0, -0.002), [0, 0])


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("gap", [0.0, 1e-3, 0.3])
def test_random_clusters_against_brute_force(seed, gap):
    pos, t = random_cluster(120, seed)
    c = brute_contacts(pos, 1.0, gap)
    np.testing.assert_array_equal(an.coordination_numbers(pos, t, 1.0, gap), c.sum(axis=1))
    for center, ends in [(B, A), (A, A), (A, B), (B, B)]:
        np.testing.assert_allclose(
            np.sort(an.three_particle_angles(pos, t, 1.0, center, ends, gap)),
            brute_angles(pos, t, 1.0, gap, center, ends),
            atol=1e-10,
        )
    nc = c.sum(axis=1)
    assert an.minority_coordination(pos, t, 1.0, gap) == pytest.approx(nc[t == B].mean(), 1e-15)


def test_size_measures_against_numpy():
    pos, t = random_cluster(50, 7)
    cm = pos.mean(axis=0)
    r = np.linalg.norm(pos - cm, axis=1)
    assert an.outer_radius(pos, 1.0) == pytest.approx(r.max() + 1.0, rel=1e-14)
    assert an.radius_of_gyration(pos) == pytest.approx(np.sqrt(np.mean(r**2)), rel=1e-14)
    assert an.radius_of_gyration(pos, 1.0, True) == pytest.approx(
        np.sqrt(np.mean(r**2) + 0.6), rel=1e-14
    )


def test_si_units_scale_invariance():
    pos, t = random_cluster(60, 3)
    a = 1e-6  # metres
    np.testing.assert_array_equal(
        an.coordination_numbers(pos * a, t, a, 0.01 * a), an.coordination_numbers(pos, t, 1.0, 0.01)
    )
    np.testing.assert_allclose(
        an.three_particle_angles(pos * a, t, a, contact_gap=0.01 * a),
        an.three_particle_angles(pos, t, 1.0, contact_gap=0.01),
        atol=1e-9,
    )
    assert an.outer_radius(pos * a, a) == pytest.approx(a * an.outer_radius(pos, 1.0), rel=1e-12)


def test_sparse_far_flung_set():
    # Cell list must cope with a huge bounding box (adaptive cell size) and stay exact.
    pos = np.array([[0, 0, 0], [1.9999, 0, 0], [1e7, 1e7, -1e7], [1e7 + 2.0, 1e7, -1e7]])
    t = np.array([A, B, B, A])
    np.testing.assert_array_equal(an.coordination_numbers(pos, t, 1.0), [1, 1, 1, 1])
