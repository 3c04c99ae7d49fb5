//! Colloidal and contact forces between two equal spheres (SPEC §3), in SI units.
//!
//! h is the surface-to-surface gap (m), F > 0 is repulsive and F = −dV/dh everywhere.
//!
//! * van der Waals, Gregory (1981) simple retardation (SPEC §3.1):
//!   V_vdW = −A_H a f(h) / (12 (h + z0)),  f(h) = 1 / (1 + 14 h/λ).
//! * Double layer at constant potential, HHF (1966) expanded form (SPEC §3.2):
//!   V_edl = 2π ε_r ε_0 a [Ψ_i Ψ_j e^{−κh} − ¼(Ψ_i² + Ψ_j²) e^{−2κh}].
//! * Contact for h < 0 (SPEC §3.3, DMT form): DLVO held at its h = 0 value (force F_0, energy
//!   V_0) plus Hertz repulsion F_H = (4/3) E* √R* (−h)^{3/2}, E* = E/(2(1−ν²)), R* = a/2.
//!   The matching potential is V = V_0 − F_0 h + (8/15) E* √R* (−h)^{5/2}.

use crate::error::{HeteroaggError, Result};

/// Vacuum permittivity ε_0 (F/m), CODATA 2022.
pub const VACUUM_PERMITTIVITY: f64 = 8.854_187_818_8e-12;
/// Boltzmann constant k_B (J/K), exact SI value.
pub const BOLTZMANN: f64 = 1.380_649e-23;

/// SI parameters of the pair interaction (SPEC §1, §3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColloidParams {
    /// Particle radius a (m).
    pub radius: f64,
    /// Hamaker constant A_H (J).
    pub hamaker: f64,
    /// Minimum approach distance of the vdW law z0 (m).
    pub z0: f64,
    /// Retardation wavelength λ (m).
    pub retardation_wavelength: f64,
    /// Reciprocal Debye length κ (1/m).
    pub kappa: f64,
    /// Relative permittivity of the medium ε_r (−).
    pub relative_permittivity: f64,
    /// Young's modulus E of the particles (Pa).
    pub youngs_modulus: f64,
    /// Poisson ratio ν of the particles (−).
    pub poisson_ratio: f64,
}

impl Default for ColloidParams {
    /// Paper, Table 1 (SPEC §1): a = 500 nm, A_H = 0.97e-20 J, z0 = 0.165 nm, λ = 100 nm,
    /// κ = 1e8 1/m, ε_r = 80.1, E = 3.4 GPa, ν = 0.35 (polystyrene).
    fn default() -> Self {
        Self {
            radius: 500e-9,
            hamaker: 0.97e-20,
            z0: 0.165e-9,
            retardation_wavelength: 100e-9,
            kappa: 1e8,
            relative_permittivity: 80.1,
            youngs_modulus: 3.4e9,
            poisson_ratio: 0.35,
        }
    }
}

impl ColloidParams {
    /// Check that every field is finite and physical (A_H ≥ 0, 0 ≤ ν < 0.5, the rest > 0).
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("radius", self.radius),
            ("z0", self.z0),
            ("retardation_wavelength", self.retardation_wavelength),
            ("kappa", self.kappa),
            ("relative_permittivity", self.relative_permittivity),
            ("youngs_modulus", self.youngs_modulus),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(HeteroaggError::invalid(
                    name,
                    format!("must be finite and > 0, got {v}"),
                ));
            }
        }
        if !(self.hamaker.is_finite() && self.hamaker >= 0.0) {
            return Err(HeteroaggError::invalid(
                "hamaker",
                format!("must be finite and >= 0, got {}", self.hamaker),
            ));
        }
        if !(self.poisson_ratio.is_finite() && (0.0..0.5).contains(&self.poisson_ratio)) {
            return Err(HeteroaggError::invalid(
                "poisson_ratio",
                format!("must be in [0, 0.5), got {}", self.poisson_ratio),
            ));
        }
        Ok(())
    }

    /// Contact modulus E* = E / (2 (1 − ν²)) (Pa), equal spheres (SPEC §3.3).
    pub fn effective_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 - self.poisson_ratio * self.poisson_ratio))
    }

    /// Hertz prefactor k_H = (4/3) E* √R*, R* = a/2 (N/m^{3/2}): F_H = k_H (−h)^{3/2}.
    pub fn hertz_prefactor(&self) -> f64 {
        4.0 / 3.0 * self.effective_modulus() * (0.5 * self.radius).sqrt()
    }

    /// Double-layer prefactor 2π ε_r ε_0 a (F = C/V).
    fn edl_prefactor(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.relative_permittivity * VACUUM_PERMITTIVITY * self.radius
    }
}

/// Energy (J), force (N) and dF/dh (N/m) of one interaction at one gap.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Terms {
    v: f64,
    f: f64,
    df: f64,
}

/// Gregory-retarded vdW (SPEC §3.1) for h ≥ 0: V = −C/g, g = (h + z0)(1 + b h), C = A_H a/12,
/// b = 14/λ; F = −C g'/g², dF/dh = −C (g''/g² − 2 g'²/g³).
fn vdw(p: &ColloidParams, h: f64) -> Terms {
    let c = p.hamaker * p.radius / 12.0;
    let b = 14.0 / p.retardation_wavelength;
    let g = (h + p.z0) * (1.0 + b * h);
    let g1 = (1.0 + b * h) + b * (h + p.z0);
    let g2 = 2.0 * b;
    Terms {
        v: -c / g,
        f: -c * g1 / (g * g),
        df: -c * (g2 / (g * g) - 2.0 * g1 * g1 / (g * g * g)),
    }
}

/// HHF constant-potential double layer (SPEC §3.2) for h ≥ 0.
fn edl(p: &ColloidParams, h: f64, psi_i: f64, psi_j: f64) -> Terms {
    let k = p.edl_prefactor();
    let cross = psi_i * psi_j;
    let sq = psi_i * psi_i + psi_j * psi_j;
    let e1 = (-p.kappa * h).exp();
    let e2 = e1 * e1;
    Terms {
        v: k * (cross * e1 - 0.25 * sq * e2),
        f: k * p.kappa * (cross * e1 - 0.5 * sq * e2),
        df: k * p.kappa * p.kappa * (-cross * e1 + sq * e2),
    }
}

/// DLVO sum (h ≥ 0).
fn dlvo(p: &ColloidParams, h: f64, psi_i: f64, psi_j: f64) -> Terms {
    let a = vdw(p, h);
    let b = edl(p, h, psi_i, psi_j);
    Terms {
        v: a.v + b.v,
        f: a.f + b.f,
        df: a.df + b.df,
    }
}

/// Full interaction (SPEC §3) at gap h (m), including the contact branch for h < 0.
fn interaction(p: &ColloidParams, h: f64, psi_i: f64, psi_j: f64) -> Terms {
    if h >= 0.0 || h.is_nan() {
        return dlvo(p, h, psi_i, psi_j);
    }
    let d = -h;
    let k_h = p.hertz_prefactor();
    let c = dlvo(p, 0.0, psi_i, psi_j);
    let sd = d.sqrt();
    Terms {
        // V_0 − F_0 h + (2/5) k_H d^{5/2}, with (2/5) k_H = (8/15) E* √R*.
        v: c.v + c.f * d + 0.4 * k_h * d * d * sd,
        f: c.f + k_h * d * sd,
        df: -1.5 * k_h * sd,
    }
}

/// Normal pair force (N, > 0 repulsive) and its derivative dF/dh (N/m) at gap h (m) for
/// surface potentials psi_i, psi_j (V). DLVO held at h = 0 for h < 0, plus DMT/Hertz repulsion.
pub fn pair_force(p: &ColloidParams, h: f64, psi_i: f64, psi_j: f64) -> (f64, f64) {
    let t = interaction(p, h, psi_i, psi_j);
    (t.f, t.df)
}

/// Pair potential (J), consistent with pair_force (F = −dV/dh, including the contact part).
pub fn pair_potential(p: &ColloidParams, h: f64, psi_i: f64, psi_j: f64) -> f64 {
    interaction(p, h, psi_i, psi_j).v
}

/// Gap (m) beyond which |F| < rel · |F(0)|; forces may be dropped beyond it (SPEC §3.4).
///
/// The reference |F(0)| is the contact force; it vanishes only without vdW (A_H = 0) and with
/// equal potentials, where the peak double-layer force κ ε_r ε_0 a π Ψ²/2 (at κh = ln 2) is used
/// instead. Returns 0 if the interaction vanishes identically, +∞ for rel ≤ 0, NaN for NaN.
/// Method: every term of |F| is bounded by a monotonically decreasing envelope, which brackets
/// the last crossing; the crossing is then located on a grid (spacing ≤ h_max/2000, refined
/// quadratically towards h = 0) and polished by bisection to ~1e-13 relative.
pub fn interaction_range(p: &ColloidParams, psi_i: f64, psi_j: f64, rel: f64) -> f64 {
    if rel.is_nan() || psi_i.is_nan() || psi_j.is_nan() {
        return f64::NAN;
    }
    if rel <= 0.0 {
        return f64::INFINITY;
    }
    let f0 = dlvo(p, 0.0, psi_i, psi_j).f.abs();
    let f_ref = if f0 > 0.0 {
        f0
    } else {
        // A_H = 0 and Ψ_i = Ψ_j: F = K κ Ψ² (e^{−κh} − e^{−2κh}), peak K κ Ψ²/4.
        0.25 * p.edl_prefactor() * p.kappa * psi_i * psi_i
    };
    if f_ref == 0.0 {
        return 0.0;
    }
    let thr = rel * f_ref;
    let k = p.edl_prefactor() * p.kappa;
    let cross = (psi_i * psi_j).abs();
    let sq = psi_i * psi_i + psi_j * psi_j;
    // Monotonically decreasing upper bound of |F(h)| for h ≥ 0 (each term decreases).
    let envelope = |h: f64| {
        let e1 = (-p.kappa * h).exp();
        vdw(p, h).f.abs() + k * (cross * e1 + 0.5 * sq * e1 * e1)
    };
    let mut h_max = 1.0 / p.kappa;
    let mut it = 0;
    while envelope(h_max) >= thr {
        h_max *= 2.0;
        it += 1;
        if it > 2000 || !h_max.is_finite() {
            return f64::INFINITY;
        }
    }
    let abs_f = |h: f64| dlvo(p, h, psi_i, psi_j).f.abs();
    const N: usize = 4000;
    let grid = |k: usize| {
        let t = k as f64 / N as f64;
        h_max * t * t
    };
    // Scan downwards for the last grid point with |F| ≥ thr.
    let mut hi = h_max;
    let mut lo = None;
    for idx in (0..N).rev() {
        let h = grid(idx);
        if abs_f(h) >= thr {
            lo = Some(h);
            break;
        }
        hi = h;
    }
    let Some(mut lo) = lo else {
        return 0.0;
    };
    // Invariant: |F(lo)| ≥ thr > |F(hi)|.
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi || hi - lo <= 1e-13 * hi {
            break;
        }
        if abs_f(mid) >= thr {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;

    const MV40: f64 = 0.040;

    /// Central difference of a scalar function with step d.
    fn central(f: impl Fn(f64) -> f64, h: f64, d: f64) -> f64 {
        (f(h + d) - f(h - d)) / (2.0 * d)
    }

    /// Gaps covering the contact branch, the vdW scale z0, the Debye length and the far tail.
    fn sample_gaps() -> Vec<f64> {
        let mut hs = vec![-2e-9, -5e-10, -1e-10, -1e-12];
        for k in 0..60 {
            // 1e-12 m … 1e-6 m, log-spaced
            hs.push(1e-12 * 10f64.powf(6.0 * k as f64 / 59.0));
        }
        hs
    }

    /// Length scale on which the interaction varies near h: the step of the difference
    /// quotient is 1e-4 of it (truncation ~1e-8, round-off ~1e-12 relative).
    fn local_scale(p: &ColloidParams, h: f64) -> f64 {
        if h < 0.0 {
            -h
        } else {
            (h + p.z0).min(1.0 / p.kappa)
        }
    }

    #[test]
    fn defaults_are_table_1() {
        let p = ColloidParams::default();
        assert_eq!(p.radius, 500e-9);
        assert_eq!(p.kappa * p.radius, 50.0);
        assert_eq!(p.hamaker, 0.97e-20);
        assert!(p.validate().is_ok());
        // E* = 3.4e9 / (2 · 0.8775)
        assert!((p.effective_modulus() - 3.4e9 / 1.755).abs() < 1e-3);
    }

    #[test]
    fn validate_names_the_field() {
        let bad = [
            (
                ColloidParams {
                    radius: -1.0,
                    ..Default::default()
                },
                "radius",
            ),
            (
                ColloidParams {
                    hamaker: f64::NAN,
                    ..Default::default()
                },
                "hamaker",
            ),
            (
                ColloidParams {
                    poisson_ratio: 0.5,
                    ..Default::default()
                },
                "poisson_ratio",
            ),
            (
                ColloidParams {
                    kappa: 0.0,
                    ..Default::default()
                },
                "kappa",
            ),
        ];
        for (p, name) in bad {
            match p.validate() {
                Err(HeteroaggError::InvalidInput { field, .. }) => assert_eq!(field, name),
                other => panic!("expected InvalidInput({name}), got {other:?}"),
            }
        }
    }

    #[test]
    fn derivative_matches_finite_differences() {
        let p = ColloidParams::default();
        for &(pi, pj) in &[(MV40, -MV40), (MV40, MV40), (0.005, 0.005), (0.03, -0.01)] {
            for h in sample_gaps() {
                let (_, df) = pair_force(&p, h, pi, pj);
                let d = 1e-4 * local_scale(&p, h);
                let fd = central(|x| pair_force(&p, x, pi, pj).0, h, d);
                let err = (fd - df).abs() / df.abs();
                assert!(
                    err < 1e-6,
                    "h={h:e} psi=({pi},{pj}): dF/dh={df:e} fd={fd:e}"
                );
            }
        }
    }

    #[test]
    fn force_is_minus_potential_gradient() {
        let p = ColloidParams::default();
        for &(pi, pj) in &[(MV40, -MV40), (MV40, MV40), (0.005, 0.005), (0.03, -0.01)] {
            for h in sample_gaps() {
                let (f, _) = pair_force(&p, h, pi, pj);
                let d = 1e-4 * local_scale(&p, h);
                let fd = -central(|x| pair_potential(&p, x, pi, pj), h, d);
                // Like pairs pass through F = 0 at the barrier; compare against the contact scale.
                let scale = f.abs().max(1e-6 * pair_force(&p, 0.0, pi, pj).0.abs());
                let err = (fd - f).abs() / scale;
                assert!(err < 1e-6, "h={h:e} psi=({pi},{pj}): F={f:e} -dV/dh={fd:e}");
            }
        }
    }

    #[test]
    fn potential_matches_spec_formulas_at_contact() {
        // Independent closed forms at h = 0: V = −A a/(12 z0) + π ε a (2Ψ_iΨ_j − ½(Ψ_i²+Ψ_j²)).
        let p = ColloidParams::default();
        let eps = p.relative_permittivity * VACUUM_PERMITTIVITY;
        let pi = std::f64::consts::PI;
        for &(a, b) in &[(MV40, -MV40), (MV40, MV40), (0.01, 0.02)] {
            let v_ref = -p.hamaker * p.radius / (12.0 * p.z0)
                + 2.0 * pi * eps * p.radius * (a * b - 0.25 * (a * a + b * b));
            let v = pair_potential(&p, 0.0, a, b);
            assert!((v - v_ref).abs() < 1e-12 * v_ref.abs());
        }
    }

    #[test]
    fn signs_like_and_unlike() {
        let p = ColloidParams::default();
        // Unlike: attractive (F < 0, V < 0) at every gap h ≥ 0.
        for k in 0..200 {
            let h = 1e-12 + 1e-9 * k as f64;
            assert!(pair_force(&p, h, MV40, -MV40).0 < 0.0);
            assert!(pair_potential(&p, h, MV40, -MV40) < 0.0);
        }
        // Like 40 mV: repulsive double layer beyond a few nm, with an energy barrier > 0.
        for k in 1..100 {
            let h = 1e-9 * k as f64 + 2e-9;
            assert!(pair_force(&p, h, MV40, MV40).0 > 0.0, "h={h:e}");
        }
        let barrier = (0..2000)
            .map(|k| pair_potential(&p, 0.05e-9 * k as f64, MV40, MV40))
            .fold(f64::MIN, f64::max);
        assert!(barrier > 0.0);
        // vdW wins at contact for like pairs too (primary minimum).
        assert!(pair_potential(&p, 0.0, MV40, MV40) < 0.0);
        // Deep overlap is always repulsive.
        assert!(pair_force(&p, -5e-9, MV40, -MV40).0 > 0.0);
        // Swapping i and j changes nothing.
        assert_eq!(
            pair_force(&p, 3e-9, 0.01, -0.03),
            pair_force(&p, 3e-9, -0.03, 0.01)
        );
    }

    #[test]
    fn continuous_at_contact() {
        let p = ColloidParams::default();
        for &(a, b) in &[(MV40, -MV40), (MV40, MV40)] {
            let (f0, _) = pair_force(&p, 0.0, a, b);
            let v0 = pair_potential(&p, 0.0, a, b);
            let eps = 1e-15;
            let (fm, dfm) = pair_force(&p, -eps, a, b);
            let (fp, dfp) = pair_force(&p, eps, a, b);
            // The jumps vanish like the one-sided Taylor terms: no step at h = 0.
            let k_h = p.hertz_prefactor();
            let round = 1e-14 * f0.abs();
            assert!((fp - f0).abs() <= 1.01 * dfp.abs() * eps + round);
            assert!((fm - f0).abs() <= 1.01 * k_h * eps.powf(1.5) + round);
            let vm = pair_potential(&p, -eps, a, b);
            let vp = pair_potential(&p, eps, a, b);
            let vround = 1e-14 * v0.abs();
            assert!((vm - v0).abs() <= 1.01 * f0.abs() * eps + vround);
            assert!((vp - v0).abs() <= 1.01 * f0.abs() * eps + vround);
            // Slope: Hertz slope → 0 from below; DLVO slope from above.
            // (the stiffness is discontinuous at h = 0, by design of the DMT contact)
            assert!((dfm + 1.5 * k_h * eps.sqrt()).abs() < 1e-12 * dfm.abs());
            assert!(dfp.abs() > 1e3 * dfm.abs());
        }
    }

    #[test]
    fn bonded_pair_equilibrium_overlap() {
        let p = ColloidParams::default();
        // Bisection for F(h) = 0 on h < 0 (F(−10 nm) > 0 > F(0)).
        let (mut lo, mut hi) = (-10e-9, 0.0);
        assert!(pair_force(&p, lo, MV40, -MV40).0 > 0.0);
        assert!(pair_force(&p, hi, MV40, -MV40).0 < 0.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if pair_force(&p, mid, MV40, -MV40).0 > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let overlap = -0.5 * (lo + hi);
        // Independent closed form: δ = (|F_0| / k_H)^{2/3}, with
        // F_0 = −A a (1 + 14 z0/λ)/(12 z0²) − 4π ε_r ε_0 a κ Ψ² and k_H = (4/3) E* √(a/2).
        let eps = p.relative_permittivity * VACUUM_PERMITTIVITY;
        let f0 = -p.hamaker * p.radius * (1.0 + 14.0 * p.z0 / p.retardation_wavelength)
            / (12.0 * p.z0 * p.z0)
            - 4.0 * std::f64::consts::PI * eps * p.radius * p.kappa * MV40 * MV40;
        let e_star = p.youngs_modulus / (2.0 * (1.0 - p.poisson_ratio.powi(2)));
        let k_h = 4.0 / 3.0 * e_star * (p.radius / 2.0).sqrt();
        let expect = (f0.abs() / k_h).powf(2.0 / 3.0);
        assert!((overlap - expect).abs() < 1e-12 * expect);
        // SPEC §3.3: about 0.5 nm; adhesion about 1.5e-8 N.
        assert!(overlap > 0.4e-9 && overlap < 0.6e-9, "overlap {overlap:e}");
        assert!(f0.abs() > 1.4e-8 && f0.abs() < 1.7e-8);
        // It is a stable equilibrium: dF/dh < 0 there (restoring).
        assert!(pair_force(&p, -overlap, MV40, -MV40).1 < 0.0);
    }

    #[test]
    fn interaction_range_brackets_the_threshold() {
        let p = ColloidParams::default();
        for &(a, b) in &[(MV40, -MV40), (MV40, MV40), (0.005, 0.005), (0.0, 0.0)] {
            for &rel in &[1e-3, 1e-6, 1e-8] {
                let r = interaction_range(&p, a, b, rel);
                let thr = rel * pair_force(&p, 0.0, a, b).0.abs();
                assert!(r > 0.0 && r.is_finite());
                assert!((pair_force(&p, r, a, b).0.abs() - thr).abs() < 1e-9 * thr);
                // Nothing beyond r exceeds the threshold (dense scan out to 20 r).
                for k in 1..20000 {
                    let h = r * (1.0 + 19.0 * k as f64 / 20000.0);
                    assert!(pair_force(&p, h, a, b).0.abs() < thr, "rel={rel} h={h:e}");
                }
                // Just inside r it is still above.
                assert!(pair_force(&p, r * (1.0 - 1e-9), a, b).0.abs() >= thr);
            }
        }
    }

    #[test]
    fn interaction_range_pure_double_layer_closed_form() {
        // A_H = 0, Ψ_j = −Ψ_i: |F|/|F_0| = (y + y²)/2, y = e^{−κh}, so y = (√(1+8 rel) − 1)/2.
        let p = ColloidParams {
            hamaker: 0.0,
            ..Default::default()
        };
        for &rel in &[1e-2f64, 1e-5, 1e-8] {
            let y: f64 = ((1.0 + 8.0 * rel).sqrt() - 1.0) / 2.0;
            let expect = -y.ln() / p.kappa;
            let r = interaction_range(&p, 0.02, -0.02, rel);
            assert!((r - expect).abs() < 1e-9 * expect, "{r:e} vs {expect:e}");
        }
        // Equal potentials, no vdW: reference is the peak K κ Ψ²/4; |F| = Kκψ²(y − y²).
        let rel: f64 = 1e-4;
        let y: f64 = (1.0 - (1.0 - rel).sqrt()) / 2.0; // y − y² = rel/4, small root
        let expect = -y.ln() / p.kappa;
        let r = interaction_range(&p, 0.02, 0.02, rel);
        assert!((r - expect).abs() < 1e-9 * expect);
        // No interaction at all.
        assert_eq!(interaction_range(&p, 0.0, 0.0, 1e-6), 0.0);
        assert_eq!(interaction_range(&p, 0.02, 0.02, 0.0), f64::INFINITY);
        assert!(interaction_range(&p, 0.02, 0.02, f64::NAN).is_nan());
    }
}
