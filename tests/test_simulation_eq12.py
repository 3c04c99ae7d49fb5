"""Early-time monomer decay of SD-DEM Monte Carlo runs against paper eq 12 (SPEC §7).

How eq 1 and eq 12 fit together. The MC proposes an i–j encounter with frequency
f_ij = (4/3)γ̇ζ³(R_i+R_j)³/ΔV (eq 1) and samples the upstream offset in the disk of radius
ζ(R_i+R_j) with density ∝ |y| (the flux of the undisturbed shear flow through that disk). For two
monomers the probability that the encounter aggregates is therefore

    p = ∫_captured |y| dS / ∫_{disk ζ2a} |y| dS = [η (2a)³/3] / [ζ³ (2a)³/3] = η/ζ³,

where η is the efficiency of eq 10, normalised by the Smoluchowski section ∫_{disk 2a} |y| dS
(the map's grid covers ζ·2a so that captured offsets beyond 2a are counted). The rate of A–B
monomer aggregations per volume is then f_AB·ΔV·p/ΔV = η (4/3)γ̇(2a)³ n_A n_B: ζ³ cancels and
the MC initial rate is eq 12, dn_A/dt = −k n_A0 n_B0 = −k n_tot,0² x_A(1−x_A),
k = η_AB (4/3)γ̇(2a)³, provided the offset sampler and the map agree. Like pairs (A–A, B–B at
±40 mV) do not aggregate (η = 0), so early on only A–B encounters remove monomers.

Two checks, both with η_AB from an adaptive efficiency map computed here:
1. p_MC, the aggregated fraction of A–B monomer–monomer encounters in the first 80 encounters
   of many realizations, against η_AB/ζ³ (binomial error; this isolates the offset sampler and
   the encounter model from the time scale).
2. The paper's Fig. 4 measurement: the least-squares slope of the realization-averaged n_A/n_A0
   over the first 8 samples (80 encounters) against the slope that eq 12 predicts for the same
   sample times. The prediction integrates the monomer-only mean-field law
   dm_A/dt = −k n_B0 m_A m_B, dm_B/dt = −k n_A0 m_A m_B (m = n/n_0) and fits it the same way, so
   the curvature of the decay over the window is not mistaken for a disagreement. Left out of
   the prediction: monomers captured by dimers (few dimers exist over 80 encounters; the test
   measures their share and adds it to the tolerance). Statistical error of the slope: bootstrap
   over realizations; tolerance 3σ plus that share.
"""

import math

import heteroagg as ha
import numpy as np
import pytest
from heteroagg.efficiency import efficiency_map
from heteroagg.plots_mc import eq12_rate, monomer_decay_slopes
from scipy.integrate import solve_ivp

ZETA = 1.2
N_FIT = 8


@pytest.fixture(scope="module")
def eta_ab():
    params = ha.PhysicalParams()
    m = efficiency_map(params.psi_a, params.psi_b, params, grid=12, threads=2, adaptive=True,
                       adaptive_columns=12, adaptive_tol=2e-3, zeta=ZETA)
    # η must be well inside (0, 1·ζ³) and its quadrature error small against the MC error.
    assert 0.3 < m.efficiency < 1.5
    assert m.efficiency_error < 0.01 * m.efficiency
    return m.efficiency, m.efficiency_error


def run(x_a, n_particles, seeds):
    cfg = ha.SimulationConfig(x_a=x_a, n_particles=n_particles, zeta=ZETA, max_encounters=80,
                              sample_every=10, encounter_model="sd-dem", strain_end=1e6)
    return ha.run_realizations(cfg, seeds, threads=2)


def monomer_events(results):
    """Counts over all realizations: A–B monomer–monomer encounters and their aggregations, and
    A monomers lost in aggregations with larger aggregates."""
    n_ab = n_ab_agg = lost_to_clusters = 0
    for r in results:
        ev = r.events
        mono = (ev["size_i"] == 1) & (ev["size_j"] == 1)
        unlike = ev["n_a_i"] != ev["n_a_j"]
        agg = ev["outcome"] == "aggregated"
        n_ab += int((mono & unlike).sum())
        n_ab_agg += int((mono & unlike & agg).sum())
        a_mono_i = (ev["size_i"] == 1) & (ev["n_a_i"] == 1) & (ev["size_j"] > 1)
        a_mono_j = (ev["size_j"] == 1) & (ev["n_a_j"] == 1) & (ev["size_i"] > 1)
        lost_to_clusters += int(((a_mono_i | a_mono_j) & agg).sum())
        # like monomer pairs never aggregate (η_AA = η_BB = 0 at ±40 mV)
        assert int((mono & ~unlike & agg).sum()) == 0
    return n_ab, n_ab_agg, lost_to_clusters


def predicted_slope(x_a, eta, times, params):
    """Least-squares slope of the monomer-only eq 12 law at the given sample times (1/s)."""
    a, g, phi = params.radius, params.shear_rate, 1e-4
    n_tot0 = phi / (4.0 / 3.0 * math.pi * a**3)
    k = eta * (4.0 / 3.0) * g * (2 * a) ** 3
    na0, nb0 = x_a * n_tot0, (1 - x_a) * n_tot0

    def rhs(_t, m):
        r = k * m[0] * m[1]
        return [-r * nb0, -r * na0]

    sol = solve_ivp(rhs, (0.0, times[-1]), [1.0, 1.0], t_eval=times, rtol=1e-10, atol=1e-12)
    assert sol.success
    initial = -eq12_rate(x_a, params, eta) / na0  # d(n_A/n_A0)/dt at t = 0
    return float(np.polyfit(times, sol.y[0], 1)[0]), float(initial)


def bootstrap_slope_sigma(results, n_boot=400, seed=0):
    t = np.array([r.timeseries.filter(r.timeseries["encounter"] > 0)["time"].to_numpy()[:N_FIT]
                  for r in results])
    m = np.array([r.timeseries.filter(r.timeseries["encounter"] > 0)["monomer_a"].to_numpy()
                  [:N_FIT] for r in results])
    rng = np.random.default_rng(seed)
    slopes = []
    for _ in range(n_boot):
        idx = rng.integers(0, len(results), len(results))
        slopes.append(np.polyfit(t[idx].mean(axis=0), m[idx].mean(axis=0), 1)[0])
    return float(np.std(slopes)), t.mean(axis=0)


def check_eq12(x_a, n_particles, seeds, eta_ab):
    eta, eta_err = eta_ab
    params = ha.PhysicalParams()
    results = run(x_a, n_particles, seeds)
    assert all(r.events.height == 80 for r in results)

    n_ab, n_agg, lost = monomer_events(results)
    p_mc = n_agg / n_ab
    p_ref = eta / ZETA**3
    sigma_p = math.sqrt(p_ref * (1 - p_ref) / n_ab)
    assert abs(p_mc - p_ref) < 3 * sigma_p + eta_err / ZETA**3, (p_mc, p_ref, sigma_p, n_ab)

    fit = monomer_decay_slopes(results, n_fit=N_FIT).row(0, named=True)
    sigma, times = bootstrap_slope_sigma(results)
    expected, initial = predicted_slope(x_a, eta, times, params)
    # share of A monomers lost to dimers and larger aggregates (not in the monomer-only law)
    lost_share = lost / max(1, lost + n_agg)
    tol = 3 * sigma + lost_share * abs(expected) + abs(expected) * eta_err / eta
    assert abs(fit["slope"] - expected) < tol, (fit["slope"], expected, sigma, lost_share)
    return {"p_mc": p_mc, "p_ref": p_ref, "sigma_p": sigma_p, "n_ab": n_ab,
            "slope": fit["slope"], "expected": expected, "initial_eq12": initial,
            "sigma": sigma, "lost_share": lost_share}


def test_monomer_decay_matches_eq12_x05(eta_ab):
    out = check_eq12(0.5, 200, list(range(40)), eta_ab)
    # The measurement is sharp enough to see a missing ζ³ (factor 1.73) or a wrong η by > 20 %.
    assert out["sigma"] < 0.07 * abs(out["expected"])
    assert out["sigma_p"] < 0.05 * out["p_ref"]


@pytest.mark.slow
def test_monomer_decay_matches_eq12_compositions(eta_ab):
    for x_a in (0.5, 0.75, 0.85):
        check_eq12(x_a, 200, list(range(100, 220)), eta_ab)
