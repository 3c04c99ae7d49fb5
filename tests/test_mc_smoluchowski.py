"""Ballistic Monte Carlo (every encounter aggregates, R = a P^{1/3}) against the discrete
Smoluchowski equation with the shear kernel β_ij = (4/3)γ̇ζ³(R_i + R_j)³ (SPEC §6), solved here
independently with scipy.

In units of n0 = N0/ΔV0 and the strain τ = γ̇t the equation reads
dn_k/dτ = c [½ Σ_{i+j=k} K_ij n_i n_j − n_k Σ_j K_kj n_j],  c = ζ³φ/π,
K_ij = (i^{1/3} + j^{1/3})³ = i + 3 i^{2/3} j^{1/3} + 3 i^{1/3} j^{2/3} + j (separable terms, so
the gain is four convolutions). The MC with volume doubling approximates the infinite system.

Tolerances: the realization average must agree with the ODE within max(3 σ_mean, 3 %) at every
checked strain (σ_mean estimated from the realizations' spread); with N0 = 2000 and 10
realizations σ_mean ≈ 0.6 % for ⟨P⟩ at γ̇t = 1e4, and the finite-N bias measured with 200–4000
particles and up to 200 realizations is below 0.4 %. A wrong kernel (e.g. the ζ³ factor or
the radius law off) changes ⟨P⟩(1e4) by tens of per cent.
"""

import heteroagg as ha
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import fftconvolve

ZETA = 1.2
PHI = 1e-4


def smoluchowski(strains, kmax=1500):
    """n_k(τ)/n0 for a monodisperse start, at the given strains."""
    k = np.arange(1, kmax + 1, dtype=float)
    k13, k23 = np.cbrt(k), np.cbrt(k) ** 2
    c = ZETA**3 * PHI / np.pi

    def rhs(_t, n):
        a1, a13, a23 = k * n, k13 * n, k23 * n
        g = fftconvolve(a1, n) + 3 * fftconvolve(a23, a13)
        g = 2 * g  # the two remaining terms are the mirror images of these
        gain = np.zeros_like(n)
        gain[1:] = 0.5 * g[: kmax - 1]
        loss = n * (k * n.sum() + 3 * k23 * a13.sum() + 3 * k13 * a23.sum() + a1.sum())
        return c * (gain - loss)

    n0 = np.zeros(kmax)
    n0[0] = 1.0
    sol = solve_ivp(rhs, (0.0, max(strains)), n0, t_eval=strains, rtol=1e-9, atol=1e-15)
    assert sol.success
    n = sol.y
    mass = (k[:, None] * n).sum(axis=0)
    assert np.all(np.abs(mass - 1) < 1e-6), "size cutoff too small"
    return 1.0 / n.sum(axis=0), n[0]


def step_values(ts, column, strains):
    """State at each strain (the value of the last sample at or before it; sample_every = 1)."""
    s = ts["strain"].to_numpy()
    v = ts[column].to_numpy()
    return v[np.searchsorted(s, strains, side="right") - 1]


def compare(n_particles, seeds, strain_end, rel_tol):
    strains = np.array([1e3, 2e3, 5e3, strain_end])
    mean_ode, mono_ode = smoluchowski(strains)
    cfg = ha.SimulationConfig(x_a=0.5, n_particles=n_particles, volume_fraction=PHI, zeta=ZETA,
                              strain_end=strain_end, encounter_model="ballistic",
                              sample_every=1, snapshot_every=10**9)
    results = ha.run_realizations(cfg, seeds, threads=2)
    p = np.array([step_values(r.timeseries, "mean_size", strains) for r in results])
    x_a = round(0.5 * n_particles) / n_particles
    m = np.array([x_a * step_values(r.timeseries, "monomer_a", strains)
                  + (1 - x_a) * step_values(r.timeseries, "monomer_b", strains)
                  for r in results])
    for name, mc, ode in (("mean_size", p, mean_ode), ("monomer", m, mono_ode)):
        avg = mc.mean(axis=0)
        sem = mc.std(axis=0, ddof=1) / np.sqrt(len(seeds))
        tol = np.maximum(3 * sem, rel_tol * ode)
        assert np.all(np.abs(avg - ode) <= tol), (name, avg, ode, sem)
    return p.mean(axis=0), mean_ode


def test_ballistic_reproduces_smoluchowski():
    mc, ode = compare(2000, range(100, 110), 1e4, 0.03)
    # the kinetics is non-trivial over the range: ⟨P⟩ grows from 1 to about 6.7
    assert 6.0 < ode[-1] < 7.5 and ode[0] < 1.5


def test_wrong_kernel_would_fail():
    """Sanity check that the comparison discriminates: doubling φ (kernel prefactor ×2) moves
    ⟨P⟩(1e4) far outside the tolerance."""
    strains = np.array([1e4])
    mean_ode, _ = smoluchowski(strains)
    cfg = ha.SimulationConfig(x_a=0.5, n_particles=400, volume_fraction=2 * PHI, zeta=ZETA,
                              strain_end=1e4, encounter_model="ballistic", sample_every=1,
                              snapshot_every=10**9)
    r = ha.run_realizations(cfg, range(3), threads=2)
    p = np.mean([step_values(x.timeseries, "mean_size", strains)[0] for x in r])
    assert p > 1.5 * mean_ode[0]


@pytest.mark.slow
def test_ballistic_reproduces_smoluchowski_large():
    compare(4000, range(200, 220), 1e4, 0.015)
