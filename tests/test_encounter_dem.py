"""Encounter DEM (SPEC §4): end conditions, bonded pairs, integrators, convergence, error paths."""

from dataclasses import replace

import heteroagg as ha
import numpy as np
import pytest
from _bg_trajectory import pair_force_si
from heteroagg.encounter import DemOptions, simulate_encounter
from scipy.optimize import brentq

A = 500e-9


@pytest.fixture(scope="module")
def phys():
    return ha.PhysicalParams()


def _pair(x, y, z=-10.0):
    return np.array([[0.0, 0.0, 0.0]]) * A, np.array([[x, y, z]]) * A


def test_far_pair_is_missed_at_mirror_position(phys):
    pi, pj = _pair(2.3, 2.3)
    r = simulate_encounter(pi, pj, "A", "B", phys)
    assert r.outcome == "missed"
    assert r.contact_strain is None
    # Relative motion ≈ affine, z: −10 → +10 at speed y = 2.3: strain ≈ 20/2.3 within the
    # hydrodynamic slow-down near the closest approach (s ≈ 3.3, a few per cent).
    assert 20 / 2.3 < r.strain < 1.15 * 20 / 2.3
    assert r.positions_j[0, 2] - r.positions_i[0, 2] >= 10 * A
    assert r.time_s == pytest.approx(r.strain / phys.shear_rate)


def test_unlike_capture_forms_bonded_doublet_at_equilibrium_overlap(phys):
    pi, pj = _pair(0.3, 0.6)
    r = simulate_encounter(pi, pj, "A", "B", phys)
    assert r.outcome == "aggregated"
    assert r.strain == pytest.approx(r.contact_strain + 10.0, abs=1e-9)
    # Equilibrium overlap from the SPEC §3 force law (coded in the test): F(h_eq) = 0.
    h_eq = brentq(lambda h: pair_force_si(h, 0.04, -0.04, phys), -5e-9, -1e-12, xtol=1e-16)
    gap = np.linalg.norm(r.positions_j[0] - r.positions_i[0]) - 2 * A
    assert gap == pytest.approx(h_eq, rel=0.02)
    # The bond relaxation time is ~1e-13 s (1e-12 strain): steps are set by accuracy, so an
    # encounter with 10 strain of restructuring takes O(1e3) steps, not 1e13.
    assert r.steps < 5000, r
    assert r.max_step >= 0.02


def test_timeout_is_reported_separately(phys):
    # Small offset in y: slow relative motion, the strain limit is reached before the mirror.
    pi, pj = _pair(2.3, 0.05)
    r = simulate_encounter(pi, pj, "A", "A", phys, DemOptions(max_strain=20.0), psi=(0.04, 0.04))
    assert r.outcome == "timeout"
    assert r.strain == pytest.approx(20.0)


def test_explicit_and_implicit_agree_on_softened_contact(phys):
    # Soft particles (E = 3.4 MPa): bonded overlap ~5 nm, bond stiffness 1e3× lower, so the
    # explicit Euler of the paper is affordable; both must give the same doublet.
    soft = replace(phys, youngs_modulus=3.4e7)
    opts = DemOptions(restructure_strain=1.0, overlap_tolerance=30e-9)
    pi, pj = _pair(0.3, 0.6)
    imp = simulate_encounter(pi, pj, "A", "B", soft, opts)
    exp = simulate_encounter(pi, pj, "A", "B", soft, replace(opts, integrator="explicit"))
    assert imp.outcome == exp.outcome == "aggregated"
    gi = np.linalg.norm(imp.positions_j[0] - imp.positions_i[0]) - 2 * A
    ge = np.linalg.norm(exp.positions_j[0] - exp.positions_i[0]) - 2 * A
    assert gi == pytest.approx(ge, rel=0.02)
    assert imp.contact_strain == pytest.approx(exp.contact_strain, rel=1e-3)
    assert exp.steps > 5 * imp.steps


def test_halving_tolerances_keeps_outcomes_and_structures(phys):
    """Convergence (SPEC §4): nodes within 0.08a of the ±40 mV capture boundary at x = 0.3a
    (y_b = 1.781a, test_encounter_trajectory), default vs halved tolerances."""
    base = DemOptions(restructure_strain=2.0)
    fine = base.refined(0.5)
    for y in (1.70, 1.76, 1.80, 1.86):
        pi, pj = _pair(0.3, y)
        r1 = simulate_encounter(pi, pj, "A", "B", phys, base)
        r2 = simulate_encounter(pi, pj, "A", "B", phys, fine)
        assert r1.outcome == r2.outcome, (y, r1, r2)
        if r1.outcome == "aggregated":
            # Contact strain within 1e-3 relative; the doublet keeps its bond length (2% of the
            # 0.53 nm overlap) and its position after the restructuring strain agrees to 1e-3 a.
            assert r1.contact_strain == pytest.approx(r2.contact_strain, rel=1e-3)
            g1 = np.linalg.norm(r1.positions_j[0] - r1.positions_i[0]) - 2 * A
            g2 = np.linalg.norm(r2.positions_j[0] - r2.positions_i[0]) - 2 * A
            assert g1 == pytest.approx(g2, rel=0.02)
            d12 = np.abs((r1.positions_j - r2.positions_j) / A).max()
            assert d12 < 1e-3, (y, d12)
        else:
            # The run ends at the first step past the mirror plane, so final positions differ
            # by up to a step; the closest approach is the structural quantity: within 2%.
            assert r1.min_gap == pytest.approx(r2.min_gap, rel=0.02), y


def test_nan_input_raises_value_error_naming_the_argument(phys):
    pi, pj = _pair(0.3, 0.6)
    pj[0, 1] = np.nan
    with pytest.raises(ValueError, match="positions_j"):
        simulate_encounter(pi, pj, "A", "B", phys)


def test_overlapping_start_names_the_encounter(phys):
    pi, pj = _pair(0.0, 0.5, z=-1.9)
    with pytest.raises(ValueError, match=r"overlapping start.*encounter \(n_i = 1, n_j = 1"):
        simulate_encounter(pi, pj, "A", "B", phys)


def test_bad_types_and_options(phys):
    pi, pj = _pair(0.3, 0.6)
    with pytest.raises(ValueError, match="types_j"):
        simulate_encounter(pi, pj, "A", "C", phys)
    with pytest.raises(ValueError, match="tol"):
        DemOptions(tol=-1.0)
    with pytest.raises(ValueError, match="integrator"):
        DemOptions(integrator="rk4")
    for bad in (0.0, -5.0, float("nan")):
        with pytest.raises(ValueError, match="max_wall_s"):
            DemOptions(max_wall_s=bad)


def test_no_wall_clock_limit_gives_the_same_encounter(phys):
    # math.inf switches the per-encounter wall-clock limit off (the Monte Carlo's setting); a
    # limit that is not reached changes nothing, one that is reached raises, naming it.
    pi, pj = _pair(0.3, 0.6)
    r_inf = simulate_encounter(pi, pj, "A", "B", phys, DemOptions(max_wall_s=float("inf")))
    r_def = simulate_encounter(pi, pj, "A", "B", phys)
    assert r_inf.outcome == r_def.outcome and r_inf.steps == r_def.steps
    np.testing.assert_array_equal(r_inf.positions_j, r_def.positions_j)
    with pytest.raises(ha.HeteroaggError, match="wall-clock limit"):
        simulate_encounter(pi, pj, "A", "B", phys, DemOptions(max_wall_s=1e-9))


def test_numerical_failure_raises_heteroagg_error(phys):
    # A step floor above any feasible step: the first closing step cannot be taken.
    pi, pj = _pair(0.0, 0.5, z=-2.5)
    opts = DemOptions(min_step=0.05, initial_step=0.1, max_step=0.1, closure_fraction=0.01)
    with pytest.raises(ha.HeteroaggError, match=r"encounter \(n_i = 1.*step collapsed"):
        simulate_encounter(pi, pj, "A", "B", phys, opts)


def test_clusters_interact_within_and_across(phys):
    """A bonded A–B doublet meets a B monomer: the doublet stays bonded through the encounter
    (intra-cluster forces act) and the outcome is reported for the inter-cluster contact."""
    h_eq = brentq(lambda h: pair_force_si(h, 0.04, -0.04, phys), -5e-9, -1e-12, xtol=1e-16)
    d = 2 * A + h_eq
    pi = np.array([[-0.5 * d, 0.0, 0.0], [0.5 * d, 0.0, 0.0]])
    pj = np.array([[0.4 * A, 1.0 * A, -12 * A]])
    r = simulate_encounter(pi, pj, ["A", "B"], ["B"], phys, DemOptions(restructure_strain=3.0))
    gap = np.linalg.norm(r.positions_i[0] - r.positions_i[1]) - 2 * A
    assert gap == pytest.approx(h_eq, rel=0.05)
    assert r.outcome in ("aggregated", "missed")
