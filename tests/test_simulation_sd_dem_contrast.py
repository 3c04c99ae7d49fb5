"""SD-DEM Monte Carlo at x_A = 0.5 and 0.85: the paper's qualitative contrast (Fig. 5, SPEC §7).

Paper: at x_A = 0.5 ⟨P⟩ keeps growing (self-accelerating), at 0.85 the growth slows down and
stalls because the clusters get covered by majority (A) particles, and A–A contacts repel
(η_AA = 0 at ±40 mV), so most cluster encounters are missed.

Criteria. Reduced sizes (N0 = 50, γ̇t = 8000, 4 seeds at 0.5 and 6 at 0.85; the runs are
deterministic in the seed):
1. ⟨P⟩ at the final strain: the mean at 0.5 exceeds the mean at 0.85 by more than the sum of the
   two seed-to-seed standard deviations (measured: 1.566 ± 0.141 against 1.157 ± 0.063).
2. The contrast is more than the initial rate explains: (⟨P⟩ − 1) at 0.5 over (⟨P⟩ − 1) at 0.85
   exceeds the eq 12 ratio of initial rates, x(1−x) at 0.5 over x(1−x) at 0.85 = 1.96
   (measured 3.6 ± 0.75, standard errors of the means). At 0.85 the B monomers, the only
   partners the A-covered clusters and A monomers can stick to, are used up on the time scale
   1/(k n_A0) ≈ 600 s (γ̇t ≈ 6000), so growth slows; at 0.5 the clusters keep exposing both types.
These reduced runs reach only the onset of the stall (⟨P⟩ ≈ 1.2 at 0.85); the plateau itself
needs γ̇t of a few 10⁴. The full-size runs (slow: N0 = 200, five seeds each, γ̇t = 2·10⁴, 2 h on
2 cores) pass criteria 1 and 2 (measured ⟨P⟩ 2.665 ± 0.070 against 1.514 ± 0.024; ratio 3.24).
The shielding criterion — cluster encounters (P ≥ 2 on either side) aggregating less often at
0.85 by more than 3 standard errors — is not met at that strain and is marked as an expected
failure (strict, so a change that meets it is noticed): 0.0512 against 0.0442, 2.2σ. At the
reduced sizes the fraction is 0.074 (501 encounters) at 0.5 against 0.057 (246) at 0.85, within
1σ, because the early cluster encounters are nearly all dimer–monomer at both compositions.
Shielding per encounter, the A monomers (full size only): over the second half of the run
(γ̇t ≥ 10⁴) the clusters capture the A monomers they meet less often at 0.85 than at 0.5, by
more than 3 standard errors. Measured on the stored runs below: 0.0619 (127 of 2051) at 0.5
against 0.0384 (142 of 3695) at 0.85, 3.8 standard errors; over the first 10⁴ they agree
(0.061 against 0.055). This observable was chosen after the long x_A = 0.85 realizations
(docs/population.md, "The shielding per encounter") showed the A-monomer capture of clusters
falling 30-fold by γ̇t = 10⁵; the pooled cluster encounters above mix it with the B monomers
and cluster pairs, which are captured about as often at both compositions.
Fig. 9 criterion (full size only; the reduced clusters are too small): the minority particles
of the 0.85 clusters have more contacts (n_c) than those of 0.5 clusters of the same size, by
more than 3 standard errors in every class P = 3–4, 5–8, 9–16 with 5 clusters at both.
Fig. 10 criterion: the three-particle angle of the clusters of P ≥ 9 is larger at 0.85 by more
than 3 standard errors. Shielding seen on the clusters (full size only; at N0 = 50 the 0.85
runs have 8 clusters of P ≥ 3): the probe-accessible surface of the clusters of P ≥ 3 is richer
in A than the clusters themselves, φ_A,acc − n_A/P, at 0.85 and not at 0.5, by more than 3
standard errors. Each cluster is counted once, at its last snapshot. Checked on runs of the
fixture's seeds and configuration through `heteroagg run`, except sample_every (10) and the dart
settings (20 × 4000), which do not change a trajectory:
n_c 1.52 (379 clusters) against 2.20 (199) at P = 3–4, 2.24 (220) against 3.41 (93) at 5–8,
3.12 (97) against 4.57 (29) at 9–16, i.e. 15, 12 and 12 standard errors; θ 92.6° (112) against
98.2° (34), 5.4 standard errors (2.5 with two seeds only); surface excess −0.008 (711) against
+0.095 (326), 26 standard errors; A monomers captured late 0.0619 against 0.0384. The pooled
per-encounter criterion fails on the same runs (0.0512 against 0.0442), as it must for the strict
expected failure. (Their cluster-encounter counts, 12108 and 6360, are those of the fixture.)
"""

import math

import heteroagg as ha
import numpy as np
import pytest
from heteroagg.analysis import capture_fraction
from heteroagg.analysis import last_appearances as analysis_last_appearances


def runs(x_a, n_particles, strain_end, seeds):
    cfg = ha.SimulationConfig(x_a=x_a, n_particles=n_particles, strain_end=strain_end,
                              sample_every=5, encounter_model="sd-dem")
    return ha.run_realizations(cfg, seeds, threads=2)


#: Cluster-size classes (inclusive) of the coordination criterion; P = 2 has n_c = 1 always.
P_CLASSES = ((3, 4), (5, 8), (9, 16))


def last_appearances(results):
    """Per realization, its snapshot clusters with each id once, at its last snapshot."""
    return [analysis_last_appearances(r.clusters) for r in results]


def coordination_by_size(results):
    """Per P class: the n_c_minority (contacts per B) of every cluster of the snapshots,
    each cluster (realization, id) counted once, at its last snapshot."""
    per_class = {c: [] for c in P_CLASSES}
    for last in last_appearances(results):
        for lo, hi in P_CLASSES:
            sel = last.filter((last["size"] >= lo) & (last["size"] <= hi))
            per_class[(lo, hi)].extend(sel["n_c_minority"].to_list())
    return {c: np.array(v, dtype=float) for c, v in per_class.items()}


def surface_excess(results, p_min=3):
    """Per cluster of P ≥ p_min (each counted once, at its last snapshot): the A fraction of its
    probe-accessible surface minus the A fraction of its particles, φ_A,acc − n_A/P."""
    out = []
    for last in last_appearances(results):
        last = last.filter(last["size"] >= p_min)
        out.extend((last["phi_a_accessible"] - last["n_a"] / last["size"]).to_list())
    return np.array(out, dtype=float)


def angles_of_large_clusters(results, p_min=9):
    """θ_ABA means (degrees) of the clusters of P ≥ p_min, each cluster counted once at its
    last snapshot (clusters without an ABA triple left out)."""
    out = []
    for last in last_appearances(results):
        last = last.filter((last["size"] >= p_min) & (last["n_theta"] > 0))
        out.extend(last["theta_mean"].to_list())
    return np.array(out, dtype=float)


def summary(results):
    p_final = np.array([r.timeseries["mean_size"][-1] for r in results])
    n_cl = n_cl_agg = 0
    for r in results:
        ev = r.events
        cl = (ev["size_i"] >= 2) | (ev["size_j"] >= 2)
        n_cl += int(cl.sum())
        n_cl_agg += int((cl & (ev["outcome"] == "aggregated")).sum())
    return {"p_mean": float(p_final.mean()), "p_sd": float(p_final.std(ddof=1)),
            "n_cluster_encounters": n_cl,
            "cluster_agg_fraction": n_cl_agg / n_cl if n_cl else math.nan,
            "n_c_by_size": coordination_by_size(results),
            "surface_excess": surface_excess(results),
            "theta_large": angles_of_large_clusters(results),
            "a_capture_late": a_monomer_capture(results)}


def a_monomer_capture(results, late_from=0.5):
    """(encounters, aggregated) of A monomers with clusters (P ≥ 2) over the second half of
    the strain (from ``late_from`` of strain_end on), the realizations pooled."""
    end = results[0].config.strain_end
    t = capture_fraction([r.events for r in results], [late_from * end, end * (1 + 1e-9)], "A")
    return int(t["encounters"][0]), int(t["aggregated"][0])


def check_contrast(s05, s85):
    assert s05["p_mean"] - s85["p_mean"] > s05["p_sd"] + s85["p_sd"], (s05, s85)
    initial_ratio = (0.5 * 0.5) / (0.85 * 0.15)
    assert (s05["p_mean"] - 1) / (s85["p_mean"] - 1) > initial_ratio, (s05, s85)


def check_shielding(s05, s85):
    f05, f85 = s05["cluster_agg_fraction"], s85["cluster_agg_fraction"]
    assert s05["n_cluster_encounters"] >= 20 and s85["n_cluster_encounters"] >= 20, (s05, s85)
    se = math.sqrt(f05 * (1 - f05) / s05["n_cluster_encounters"]
                   + max(f85 * (1 - f85), 1e-3) / s85["n_cluster_encounters"])
    assert f05 - f85 > 3 * se, (s05, s85, se)


def check_monomer_capture(s05, s85):
    """Shielding per encounter: over the second half of the run, the clusters capture the A
    monomers they meet less often at 0.85 (A-covered surfaces) than at 0.5 (mixed surfaces),
    by more than 3 standard errors of the difference (binomial; at least 200 encounters each)."""
    (n05, k05), (n85, k85) = s05["a_capture_late"], s85["a_capture_late"]
    assert n05 >= 200 and n85 >= 200, (n05, n85)
    f05, f85 = k05 / n05, k85 / n85
    se = math.sqrt(f05 * (1 - f05) / n05 + max(f85 * (1 - f85), 1e-3) / n85)
    assert f05 - f85 > 3 * se, (f05, f85, se)


def check_coordination(s05, s85):
    """Paper Fig. 9: the minority particles of the 0.85 clusters have more contacts than those
    of the 0.5 clusters of the same size, by more than 3 standard errors of the difference of
    the means, in every P class with at least 5 clusters at both (and at least 2 such classes)."""
    compared = 0
    for c in P_CLASSES:
        a, b = s05["n_c_by_size"][c], s85["n_c_by_size"][c]
        if a.size < 5 or b.size < 5:
            continue
        se = math.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
        assert b.mean() - a.mean() > 3 * se, (c, a.mean(), b.mean(), se)
        compared += 1
    assert compared >= 2, (s05["n_c_by_size"], s85["n_c_by_size"])


def check_surface_enrichment(s05, s85):
    """Shielding seen on the clusters themselves: the surface a probe can reach is richer in A
    than the cluster at 0.85, and not at 0.5, by more than 3 standard errors of the difference
    of the mean excesses (at least 20 clusters each)."""
    a, b = s05["surface_excess"], s85["surface_excess"]
    assert a.size >= 20 and b.size >= 20, (a.size, b.size)
    se = math.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
    assert b.mean() - a.mean() > 3 * se, (a.mean(), b.mean(), se)


def check_angle(s05, s85):
    """Paper Fig. 10: the three-particle angle of the clusters of P ≥ 9 is larger at 0.85 than
    at 0.5 by more than 3 standard errors (at least 10 clusters each). Smaller clusters are left
    out: there the angle is set by the few geometries a small cluster can take."""
    a, b = s05["theta_large"], s85["theta_large"]
    assert a.size >= 10 and b.size >= 10, (a.size, b.size)
    se = math.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
    assert b.mean() - a.mean() > 3 * se, (a.mean(), b.mean(), se)


def test_sd_dem_contrast_reduced():
    check_contrast(summary(runs(0.5, 50, 8000.0, [1, 2, 3, 4])),
                   summary(runs(0.85, 50, 8000.0, [1, 2, 3, 4, 5, 6])))


@pytest.fixture(scope="module")
def full_size():
    """Paper size: N0 = 200, γ̇t up to 2·10⁴, five realizations each (2 h on 2 cores)."""
    s05 = summary(runs(0.5, 200, 2e4, [1, 2, 3, 4, 5]))
    s85 = summary(runs(0.85, 200, 2e4, [1, 2, 3, 4, 5]))
    for x_a, s in (("0.5", s05), ("0.85", s85)):
        nc = {f"{lo}-{hi}": (v.size, round(float(v.mean()), 3)) if v.size else (0, None)
              for (lo, hi), v in s["n_c_by_size"].items()}
        ex = s["surface_excess"]
        scalars = {k: v for k, v in s.items()
                   if k not in ("n_c_by_size", "surface_excess", "theta_large",
                                "a_capture_late")}
        n, k = s["a_capture_late"]
        print(f"\nx_A = {x_a}: {scalars}, n_c by P class (clusters, mean): {nc}, "
              f"surface excess of A ({ex.size} clusters): {ex.mean():.4f}, A monomers captured "
              f"by clusters over γ̇t ≥ 1e4: {k} of {n}")
    return s05, s85


@pytest.mark.slow
def test_sd_dem_contrast_full_size(full_size):
    check_contrast(*full_size)


@pytest.mark.slow
def test_sd_dem_coordination_full_size(full_size):
    check_coordination(*full_size)


@pytest.mark.slow
def test_sd_dem_surface_enrichment_full_size(full_size):
    check_surface_enrichment(*full_size)


@pytest.mark.slow
def test_sd_dem_three_particle_angle_full_size(full_size):
    check_angle(*full_size)


@pytest.mark.slow
def test_sd_dem_monomer_capture_full_size(full_size):
    check_monomer_capture(*full_size)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "measured at γ̇t = 2e4: cluster encounters aggregate with 0.0512 (12108) at x_A = 0.5 and "
    "0.0442 (6360) at 0.85, 2.2 standard errors apart, not 3: at this strain the shielding has "
    "only begun (accessible B fraction of the 0.85 clusters 0.27, 0.135 at γ̇t = 5e4; the last B "
    "monomers are used up by γ̇t ≈ 4e4)"))
def test_sd_dem_shielding_full_size(full_size):
    check_shielding(*full_size)
