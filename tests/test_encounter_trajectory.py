"""DEM against the independent two-sphere trajectory analysis (SPEC §5, Batchelor–Green)."""

from dataclasses import replace

import heteroagg as ha
import numpy as np
import pytest
from _bg_trajectory import (
    bg_functions_from_solver,
    boundary_y,
    pair_force_si,
    trajectory,
)
from heteroagg.efficiency import evaluate_nodes


@pytest.fixture(scope="module")
def phys():
    return ha.PhysicalParams()


def test_reference_functions_match_table(reference, phys):
    """The A, B, G, H used by the reference trajectories agree with relative_motion_equal.csv
    (5 significant digits) where the cutoff is inactive."""
    ref = reference("relative_motion_equal.csv")
    A, B, G, H = bg_functions_from_solver(ref["s"], phys.lubrication_cutoff / phys.radius)
    for name, got in (("A", A), ("B", B), ("G", G), ("H", H)):
        assert np.allclose(got, ref[name], rtol=2e-4, atol=2e-5), name


def test_reference_force_law_matches_package(phys):
    """The test's own SPEC §3 force law agrees with heteroagg.colloid.force."""
    h = np.array([-1e-9, -1e-10, 0.0, 1e-10, 1e-9, 1e-8, 5e-8, 2e-7])
    for psi in ((0.04, -0.04), (0.04, 0.04), (0.0, 0.0)):
        mine = np.array([pair_force_si(x, *psi, phys) for x in h])
        pkg = np.asarray(ha.colloid.force(h, psi[0], psi[1], phys))
        assert np.allclose(pkg, mine, rtol=1e-6, atol=1e-22), psi


# Nodes of the 8×8 grid (cell centres, radii) on three columns, unlike ±40 mV.
CELL = 2.4 / 8
NODES = [((i + 0.5) * CELL, (j + 0.5) * CELL) for i in (0, 2, 4) for j in range(8)]


@pytest.fixture(scope="module")
def dem_unlike(phys):
    xs, ys = zip(*NODES, strict=False)
    return evaluate_nodes(0.04, -0.04, xs, ys, phys, threads=2)


def test_dem_outcomes_match_trajectory_analysis(phys, dem_unlike):
    """Same capture decision on every node whose reference trajectory is not marginal (the
    boundary itself is compared in the next test)."""
    bg = {}
    for (x, y), o in zip(NODES, dem_unlike["outcome"].to_list(), strict=False):
        ref, strain, _ = trajectory(x, y, 0.04, -0.04, phys)
        bg[(x, y)] = ref
        dem = "missed" if o == "timeout" else o
        ref = "missed" if ref == "timeout" else ref
        assert dem == ref, (x, y, o, ref)
    assert any(v == "aggregated" for v in bg.values())
    assert any(v != "aggregated" for v in bg.values())


def test_capture_boundary_position(phys):
    """Boundary along y at x = 0.3a from the trajectory analysis and from DEM bisection agree
    within 0.01a (the bisection tolerance is 0.005a each)."""
    x = 0.3
    yb_ref = boundary_y(x, 0.04, -0.04, phys, 0.2, 2.3, tol=5e-3)
    lo, hi = 0.2, 2.3
    while hi - lo > 5e-3:
        mid = 0.5 * (lo + hi)
        o = evaluate_nodes(0.04, -0.04, [x], [mid], phys, threads=1)["outcome"][0]
        if o == "aggregated":
            lo = mid
        else:
            hi = mid
    yb_dem = 0.5 * (lo + hi)
    print(f"capture boundary at x = {x}: DEM y = {yb_dem:.4f}, trajectory y = {yb_ref:.4f}")
    assert abs(yb_dem - yb_ref) < 0.01


def test_no_force_near_head_on_starts_touch(phys):
    """SPEC §5: with δ = 0.1 nm and no colloidal force (Ψ = 0, A_H = 0) the frozen lubrication
    lets the straining flow close the last gap for near head-on starts. On the 4×4 cell centres
    of the 20×20 grid nearest the origin, report which nodes touch; the DEM and the trajectory
    analysis must agree node by node, and the near head-on node (0.06, 0.06) touches."""
    bare = replace(phys, hamaker=0.0)
    c = (np.arange(4) + 0.5) * 0.12
    nodes = [(x, y) for y in c for x in c]
    xs, ys = zip(*nodes, strict=False)
    dem = evaluate_nodes(0.0, 0.0, xs, ys, bare, threads=2)
    touched = []
    outs = zip(nodes, dem["outcome"].to_list(), dem["min_gap"].to_list(), strict=True)
    for (x, y), o, g in outs:
        ref, _, sol = trajectory(x, y, 0.0, 0.0, bare)
        g_ref = np.linalg.norm(sol.y, axis=0).min() - 2.0
        assert o == ref, (x, y, o, ref, g, g_ref)
        if o == "aggregated":
            touched.append((x, y))
        else:
            # Smallest gap of the passing trajectories agrees to 10% or 0.01 nm (2e-5 a; gaps
            # below δ = 2e-4 a close at the frozen lubrication rate).
            assert g == pytest.approx(g_ref, rel=0.1, abs=2e-5), (x, y)
    print("touching nodes without any force (x, y):", touched)
    assert (0.06, 0.06) in touched
