//! The colloidal and contact pair force of SPEC §3 in the DEM's internal units.
//!
//! Gap h in radii, force in μ a² γ̇ (the solver's unit at γ̇ = 1), dF/dh in μ a γ̇.

use super::integrator::PairForce;
use crate::colloid::{self, ColloidParams};

/// The colloidal/contact pair force of SPEC §3 (`colloid::pair_force`) in solver units.
pub struct ColloidForces {
    params: ColloidParams,
    psi: Vec<f64>,
    /// μ a² γ̇ (N): force unit.
    force_unit: f64,
    /// Cut gaps (radii) per type pair, row-major.
    ranges: Vec<f64>,
}

impl ColloidForces {
    /// `psi`: surface potential (V) per particle type; `force_cut`: forces are dropped where
    /// |F| < force_cut · |F(0)| (SPEC §3.4).
    pub fn new(
        params: ColloidParams,
        viscosity: f64,
        shear_rate: f64,
        psi: &[f64],
        force_cut: f64,
    ) -> Self {
        let a = params.radius;
        let nt = psi.len();
        let mut ranges = vec![0.0; nt * nt];
        for i in 0..nt {
            for j in 0..nt {
                ranges[i * nt + j] =
                    colloid::interaction_range(&params, psi[i], psi[j], force_cut) / a;
            }
        }
        Self {
            force_unit: viscosity * a * a * shear_rate,
            params,
            psi: psi.to_vec(),
            ranges,
        }
    }
}

impl PairForce for ColloidForces {
    fn force(&self, h: f64, ti: usize, tj: usize) -> (f64, f64) {
        let a = self.params.radius;
        let (f, dfdh) = colloid::pair_force(&self.params, h * a, self.psi[ti], self.psi[tj]);
        (f / self.force_unit, dfdh * a / self.force_unit)
    }
    fn range(&self, ti: usize, tj: usize) -> f64 {
        self.ranges[ti * self.psi.len() + tj]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::integrator::tests::FreeDraining;
    use crate::dem::integrator::{run, DemOptions, Integrator, Outcome};

    fn unlike() -> ColloidForces {
        ColloidForces::new(ColloidParams::default(), 1e-3, 10.0, &[0.04, -0.04], 1e-9)
    }

    #[test]
    fn units_and_range() {
        let f = unlike();
        let p = ColloidParams::default();
        let h = 0.01; // radii
        let (fi, di) = f.force(h, 0, 1);
        let (fs, ds) = colloid::pair_force(&p, h * p.radius, 0.04, -0.04);
        let unit = 1e-3 * p.radius * p.radius * 10.0;
        assert!((fi - fs / unit).abs() <= 1e-12 * fi.abs());
        assert!((di - ds * p.radius / unit).abs() <= 1e-12 * di.abs());
        // Finite-difference check of the internal derivative.
        let e = 1e-7;
        let fd = (f.force(h + e, 0, 1).0 - f.force(h - e, 0, 1).0) / (2.0 * e);
        assert!((fd - di).abs() < 1e-5 * di.abs(), "{fd} {di}");
        assert!(f.range(0, 1) > 0.0 && f.range(0, 1) == f.range(1, 0));
    }

    /// With the real bond stiffness (~1e10 in internal units, relaxation ~1e-10 strain), the
    /// implicit run of a captured unlike pair (free-draining stand-in mobility) ends at the
    /// equilibrium overlap F(h) = 0 and its steps are set by accuracy, not by the bond.
    #[test]
    fn bonded_pair_sits_at_equilibrium_overlap() {
        let f = unlike();
        // Equilibrium overlap by bisection on the force law.
        let (mut lo, mut hi) = (-2e-2, 0.0);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if f.force(m, 0, 1).0 > 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        let h_eq = 0.5 * (lo + hi);
        // SPEC §3: about 0.5 nm = 1e-3 a.
        assert!(h_eq < -5e-4 && h_eq > -2e-3, "{h_eq}");
        let opts = DemOptions::default();
        let r = run(
            &FreeDraining,
            &f,
            vec![[0.0; 3], [0.2, 0.6, -10.0]],
            &[0, 1],
            1,
            10.0,
            1.0,
            &opts,
        )
        .unwrap();
        assert_eq!(r.outcome, Outcome::Aggregated);
        let d = (0..3)
            .map(|c| (r.positions[0][c] - r.positions[1][c]).powi(2))
            .sum::<f64>()
            .sqrt();
        // The final short step relaxes the rotation stretch of the last long step.
        assert!(
            (d - 2.0 - h_eq).abs() < 1e-4 * h_eq.abs(),
            "{} vs {h_eq}",
            d - 2.0
        );
        assert!(r.steps < 3000, "steps {} rejected {}", r.steps, r.rejected);
        // Explicit Euler cannot do this within a modest step budget.
        let e = run(
            &FreeDraining,
            &f,
            vec![[0.0; 3], [0.2, 0.6, -10.0]],
            &[0, 1],
            1,
            10.0,
            1.0,
            &DemOptions {
                integrator: Integrator::Explicit,
                max_steps: 20 * r.steps,
                ..DemOptions::default()
            },
        );
        assert!(e.is_err());
    }
}
