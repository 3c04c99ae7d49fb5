//! Structure of many clusters at once (SPEC §7 "per aggregate"), in parallel over clusters.

use rayon::prelude::*;

use super::contacts::{angles_from_contacts, contact_list_unchecked, minority_mean};
use super::shape::{
    outer_radius_unchecked, principal_radii_unchecked, radius_of_gyration_unchecked,
    shape_anisotropy_unchecked,
};
use super::surface::{counts_unchecked, mean_phi, SurfaceMethod};
use super::{validate_cluster, validate_contact_gap, TYPE_A, TYPE_B};
use crate::error::{HeteroaggError, Result};
use crate::interrupt::Interrupt;

/// Options of [`analyse_clusters`].
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisOptions {
    /// Contact when the gap h = |r| − 2a ≤ contact_gap (unit of the positions). Default 0.
    pub contact_gap: f64,
    /// Compute φ_A with the paper's dart method. Default true.
    pub paper: bool,
    /// Compute φ_A with the probe-accessible method. Default false.
    pub accessible: bool,
    /// Random views per cluster (paper: 100).
    pub orientations: usize,
    /// Darts per view (paper: 10⁵).
    pub darts: u64,
    /// Seed of the dart streams; cluster c, view k uses ChaCha8 stream (c << 32) | k.
    pub seed: u64,
    /// Add each sphere's own (3/5)a² to R_g² (default false: R_g of the centres).
    pub include_sphere_inertia: bool,
    /// Stop token, polled before each cluster and each φ_A method (see [`crate::interrupt`]).
    pub interrupt: Interrupt,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        Self {
            contact_gap: 0.0,
            paper: true,
            accessible: false,
            orientations: 100,
            darts: 100_000,
            seed: 0,
            include_sphere_inertia: false,
            interrupt: Interrupt::new(),
        }
    }
}

/// Structure of one cluster. NaN marks an undefined value (no B particle, no ABA triple, a
/// φ_A method that was not requested, or no dart hit the cluster in any view).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterStructure {
    /// Number of primary particles P.
    pub p: usize,
    pub n_a: usize,
    pub n_b: usize,
    /// max |x_p − x_cm| + a.
    pub r_outer: f64,
    /// Radius of gyration (see [`AnalysisOptions::include_sphere_inertia`]).
    pub r_g: f64,
    /// Principal radii of gyration R_1 ≤ R_2 ≤ R_3 (same sphere-inertia flag as `r_g`).
    pub r_principal: [f64; 3],
    /// Relative shape anisotropy κ² ∈ [0, 1] of the gyration tensor (0 isotropic, 1 a rod).
    pub anisotropy: f64,
    /// Mean number of contacts of the B particles.
    pub n_c_minority_mean: f64,
    /// Mean and population standard deviation (ddof = 0) of θ_ABA in degrees.
    pub theta_mean: f64,
    pub theta_std: f64,
    /// Number of ABA triples.
    pub n_theta: usize,
    /// φ_A, paper's dart method.
    pub phi_a: f64,
    /// φ_A, probe-accessible method.
    pub phi_a_accessible: f64,
}

/// Analyse many clusters `(positions, types)` of spheres of radius `radius`, in parallel over
/// clusters; the result is deterministic and independent of the thread count, and cluster 0 gets
/// the same φ_A as a single-cluster [`super::surface_composition`] call with the same seed.
pub fn analyse_clusters(
    clusters: &[(&[[f64; 3]], &[u8])],
    radius: f64,
    opts: &AnalysisOptions,
) -> Result<Vec<ClusterStructure>> {
    let name = |c: usize, e: HeteroaggError| match e {
        HeteroaggError::InvalidInput { field, message } => {
            HeteroaggError::invalid(field, format!("cluster {c}: {message}"))
        }
        other => other,
    };
    validate_contact_gap(opts.contact_gap, radius)?;
    if opts.orientations == 0 || opts.orientations as u64 > u32::MAX as u64 {
        return Err(HeteroaggError::invalid(
            "orientations",
            "must be in 1..=2^32-1",
        ));
    }
    if opts.darts == 0 {
        return Err(HeteroaggError::invalid("darts", "must be >= 1"));
    }
    if clusters.len() as u64 > u32::MAX as u64 {
        return Err(HeteroaggError::invalid(
            "clusters",
            "at most 2^32-1 clusters",
        ));
    }
    for (c, (pos, ty)) in clusters.iter().enumerate() {
        validate_cluster(pos, ty, radius).map_err(|e| name(c, e))?;
        if pos.is_empty() {
            return Err(HeteroaggError::invalid(
                "positions",
                format!("cluster {c} is empty"),
            ));
        }
    }
    clusters
        .par_iter()
        .enumerate()
        .map(|(c, (pos, ty))| analyse_one(pos, ty, radius, opts, c as u64))
        .collect()
}

fn analyse_one(
    pos: &[[f64; 3]],
    ty: &[u8],
    radius: f64,
    opts: &AnalysisOptions,
    cluster: u64,
) -> Result<ClusterStructure> {
    opts.interrupt.check()?;
    let cl = contact_list_unchecked(pos, radius, opts.contact_gap);
    let theta = angles_from_contacts(&cl, pos, ty, radius, TYPE_B, TYPE_A);
    let (theta_mean, theta_std) = if theta.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        let m = theta.iter().sum::<f64>() / theta.len() as f64;
        let v = theta.iter().map(|t| (t - m) * (t - m)).sum::<f64>() / theta.len() as f64;
        (m, v.sqrt())
    };
    let phi = |on: bool, method| -> Result<f64> {
        if !on {
            return Ok(f64::NAN);
        }
        opts.interrupt.check()?;
        let counts = counts_unchecked(
            pos,
            ty,
            radius,
            method,
            opts.orientations,
            opts.darts,
            opts.seed,
            cluster,
            &opts.interrupt,
        );
        opts.interrupt.check()?;
        // A cluster that no dart hit (possible only with very few darts) gets NaN rather than
        // failing the whole batch.
        Ok(mean_phi(&counts).unwrap_or(f64::NAN))
    };
    let n_b = ty.iter().filter(|&&t| t == TYPE_B).count();
    Ok(ClusterStructure {
        p: pos.len(),
        n_a: pos.len() - n_b,
        n_b,
        r_outer: outer_radius_unchecked(pos, radius),
        r_g: radius_of_gyration_unchecked(pos, radius, opts.include_sphere_inertia),
        r_principal: principal_radii_unchecked(pos, radius, opts.include_sphere_inertia),
        anisotropy: shape_anisotropy_unchecked(pos, radius, opts.include_sphere_inertia),
        n_c_minority_mean: minority_mean(&cl, ty),
        theta_mean,
        theta_std,
        n_theta: theta.len(),
        phi_a: phi(opts.paper, SurfaceMethod::Paper)?,
        phi_a_accessible: phi(opts.accessible, SurfaceMethod::Accessible)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_and_single_call_agree() {
        let chain = [[0.0, 0.0, 0.0], [1.999, 0.0, 0.0], [3.998, 0.0, 0.0]];
        let aba = [0u8, 1, 0];
        let lone = [[5.0, 5.0, 5.0]];
        let b = [1u8];
        let opts = AnalysisOptions {
            darts: 2000,
            orientations: 8,
            accessible: true,
            ..Default::default()
        };
        let out = analyse_clusters(&[(&chain, &aba), (&lone, &b)], 1.0, &opts).unwrap();
        assert_eq!(
            (out[0].p, out[0].n_a, out[0].n_b, out[0].n_theta),
            (3, 2, 1, 1)
        );
        // Eq 13 with d = 3.998a (bonds slightly overlapped): 2 asin(0.9995) ≈ 176.4°.
        let want = 2.0 * (3.998f64 / 4.0).asin().to_degrees();
        assert!((out[0].theta_mean - want).abs() < 1e-9);
        assert_eq!(out[0].theta_std, 0.0);
        assert_eq!(out[0].n_c_minority_mean, 2.0);
        let single =
            super::super::surface_composition(&chain, &aba, 1.0, SurfaceMethod::Paper, 8, 2000, 0)
                .unwrap();
        assert_eq!(single.to_bits(), out[0].phi_a.to_bits());
        assert_eq!(out[1].phi_a, 0.0);
        assert_eq!(out[1].phi_a_accessible, 0.0);
        assert!(out[1].theta_mean.is_nan());
        assert_eq!(out[1].r_outer, 1.0);
    }

    /// A cluster that no dart hits (two spheres 100a apart: projected area ≈ 6e-4 of the dart
    /// square, one dart) gets NaN instead of failing the batch; the other cluster is unaffected.
    #[test]
    fn missed_cluster_is_nan() {
        let far = [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0]];
        let ab = [0u8, 1];
        let lone = [[0.0, 0.0, 0.0]];
        let a = [0u8];
        let opts = AnalysisOptions {
            darts: 1,
            orientations: 1,
            ..Default::default()
        };
        let out = analyse_clusters(&[(&far, &ab), (&lone, &a)], 1.0, &opts).unwrap();
        assert!(out[0].phi_a.is_nan());
        assert_eq!(out[0].p, 2);
        assert!(
            super::super::surface_composition(&far, &ab, 1.0, SurfaceMethod::Paper, 1, 1, 0)
                .is_err()
        );
    }

    /// A requested stop token ends the analysis with `Interrupted` (the skipped views are never
    /// averaged into a result); a fresh token gives the normal result.
    #[test]
    fn requested_interrupt_stops_the_analysis() {
        let ab = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        let types = [0u8, 1];
        let opts = AnalysisOptions {
            orientations: 4,
            darts: 500,
            accessible: true,
            ..Default::default()
        };
        opts.interrupt.request();
        let e = analyse_clusters(&[(&ab, &types)], 1.0, &opts).unwrap_err();
        assert_eq!(e, HeteroaggError::Interrupted);
        opts.interrupt.clear();
        let out = analyse_clusters(&[(&ab, &types)], 1.0, &opts).unwrap();
        assert!(out[0].phi_a > 0.3 && out[0].phi_a < 0.7, "{}", out[0].phi_a);
    }
}
