//! Random variates of the Monte Carlo event loop (SPEC §6): the flux-weighted offset in the
//! encounter cross section and uniform random rotations.

/// Offset (x, y) of the upstream aggregate in the disk of radius `rho` = ζ(R_i + R_j), with
/// density ∝ |y| (the shear flux through the cross section, u∞ = γ̇ y e_z).
///
/// Exact inverse-transform sampler from three uniforms in [0, 1):
/// r = ρ u1^{1/3} (density ∝ r²), cos θ = 1 − 2 u2 (density ∝ sin θ on (0, π)),
/// x = r cos θ, y = ± r sin θ with the sign from u3.
pub fn sample_offset(rho: f64, u1: f64, u2: f64, u3: f64) -> [f64; 2] {
    let r = rho * u1.cbrt();
    let c = 1.0 - 2.0 * u2;
    let s = (1.0 - c * c).max(0.0).sqrt();
    let sign = if u3 < 0.5 { 1.0 } else { -1.0 };
    [r * c, sign * r * s]
}

/// Unit quaternion (w, x, y, z) uniform on S³ (so the rotation is uniform on SO(3)) from three
/// uniforms in [0, 1) (Shoemake's subgroup algorithm).
pub fn uniform_quaternion(u1: f64, u2: f64, u3: f64) -> [f64; 4] {
    let tau = std::f64::consts::TAU;
    let a = (1.0 - u1).sqrt();
    let b = u1.sqrt();
    [
        b * (tau * u3).cos(),
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
    ]
}

pub use crate::geometry::rotation_matrix;

/// m · v.
#[inline]
pub fn apply(m: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Moments of the offset density ∝ |y| on the disk of radius ρ:
    /// E[r³] = ρ³/2, E[r] = 3ρ/4, E[|y|] = 3πρ/16, E[x²] = ρ²/5, E[y²] = 2ρ²/5, E[x] = E[y] = 0.
    #[test]
    fn offset_sampler_moments() {
        let rho = 2.7;
        let n = 400_000;
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (mut r3, mut r1, mut ay, mut x2, mut y2, mut sx, mut sy) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let [x, y] = sample_offset(rho, rng.random(), rng.random(), rng.random());
            let r = (x * x + y * y).sqrt();
            assert!(r <= rho);
            r3 += r * r * r;
            r1 += r;
            ay += y.abs();
            x2 += x * x;
            y2 += y * y;
            sx += x;
            sy += y;
        }
        let nf = n as f64;
        // Standard errors: each estimator has sd ≲ ρ^k / sqrt(n) ≈ 1.6e-3 ρ^k; tolerance 5 sd.
        let tol = 5.0 / nf.sqrt();
        assert!((r3 / nf / rho.powi(3) - 0.5).abs() < tol * 0.3);
        assert!((r1 / nf / rho - 0.75).abs() < tol * 0.2);
        assert!((ay / nf / rho - 3.0 * std::f64::consts::PI / 16.0).abs() < tol * 0.3);
        assert!((x2 / nf / (rho * rho) - 0.2).abs() < tol * 0.3);
        assert!((y2 / nf / (rho * rho) - 0.4).abs() < tol * 0.3);
        assert!((sx / nf / rho).abs() < tol * 0.5);
        assert!((sy / nf / rho).abs() < tol * 0.7);
    }

    /// Histogram of y against the analytic marginal p(y) ∝ |y| sqrt(ρ² − y²), whose CDF on
    /// |y| is F(u) = 1 − (1 − u²)^{3/2} (u = |y|/ρ); chi-square over 20 equiprobable bins.
    #[test]
    fn offset_sampler_marginal_of_y() {
        let n = 200_000usize;
        let bins = 20usize;
        let mut counts = vec![0usize; bins];
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..n {
            let [_, y] = sample_offset(1.0, rng.random(), rng.random(), rng.random());
            let f = 1.0 - (1.0 - y * y).max(0.0).powf(1.5);
            counts[((f * bins as f64) as usize).min(bins - 1)] += 1;
        }
        let e = n as f64 / bins as f64;
        let chi2: f64 = counts.iter().map(|&c| (c as f64 - e).powi(2) / e).sum();
        // 19 degrees of freedom: P(chi2 > 43.8) = 0.001.
        assert!(chi2 < 43.8, "chi2 = {chi2}");
    }

    /// Uniform rotations: R e_z is uniform on the sphere (mean 0, second moments I/3), the
    /// rotation matrices are orthonormal, and E[R] = 0 (Haar measure).
    #[test]
    fn rotations_are_uniform() {
        let n = 200_000;
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut mean = [0.0; 3];
        let mut second = [[0.0; 3]; 3];
        let mut mean_r = [[0.0; 3]; 3];
        for _ in 0..n {
            let q = uniform_quaternion(rng.random(), rng.random(), rng.random());
            let m = rotation_matrix(q);
            // orthonormality
            for a in 0..3 {
                for b in 0..3 {
                    let d: f64 = (0..3).map(|k| m[k][a] * m[k][b]).sum();
                    assert!((d - if a == b { 1.0 } else { 0.0 }).abs() < 1e-12);
                    mean_r[a][b] += m[a][b];
                }
            }
            let v = apply(&m, &[0.0, 0.0, 1.0]);
            for a in 0..3 {
                mean[a] += v[a];
                for b in 0..3 {
                    second[a][b] += v[a] * v[b];
                }
            }
        }
        let nf = n as f64;
        // sd of a component mean: sqrt(1/3)/sqrt(n) ≈ 1.3e-3; of a second moment ≲ 0.3/sqrt(n).
        for a in 0..3 {
            assert!((mean[a] / nf).abs() < 6e-3);
            for b in 0..3 {
                let expect = if a == b { 1.0 / 3.0 } else { 0.0 };
                assert!((second[a][b] / nf - expect).abs() < 4e-3);
                assert!((mean_r[a][b] / nf).abs() < 6e-3);
            }
        }
    }
}
