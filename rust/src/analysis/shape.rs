//! Size and shape measures of a cluster of equal spheres (SPEC §7): outer radius, radius of
//! gyration, gyration tensor, principal radii of gyration and relative shape anisotropy.

use nalgebra::{Matrix3, SymmetricEigen};

use super::dist2;
use crate::error::{HeteroaggError, Result};

fn validate(positions: &[[f64; 3]], radius: f64) -> Result<()> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(HeteroaggError::invalid(
            "radius",
            format!("must be finite and > 0, got {radius}"),
        ));
    }
    if positions.is_empty() {
        return Err(HeteroaggError::invalid("positions", "cluster is empty"));
    }
    if let Some(i) = positions
        .iter()
        .position(|p| !p.iter().all(|c| c.is_finite()))
    {
        return Err(HeteroaggError::invalid(
            "positions",
            format!("row {i} is not finite"),
        ));
    }
    Ok(())
}

/// Centre of mass of equal spheres: the mean of the centres.
pub fn centre_of_mass(positions: &[[f64; 3]]) -> [f64; 3] {
    let n = positions.len().max(1) as f64;
    let mut c = [0.0; 3];
    for p in positions {
        for d in 0..3 {
            c[d] += p[d];
        }
    }
    c.map(|v| v / n)
}

/// Outer radius R_outer = max_p |x_p − x_cm| + a (same unit as the positions).
pub fn outer_radius(positions: &[[f64; 3]], radius: f64) -> Result<f64> {
    validate(positions, radius)?;
    Ok(outer_radius_unchecked(positions, radius))
}

pub(crate) fn outer_radius_unchecked(positions: &[[f64; 3]], radius: f64) -> f64 {
    let c = centre_of_mass(positions);
    positions
        .iter()
        .map(|p| dist2(p, &c))
        .fold(0.0f64, f64::max)
        .sqrt()
        + radius
}

/// Radius of gyration R_g = sqrt(mean_p |x_p − x_cm|²) of the particle centres.
/// With `include_sphere_inertia` each sphere's own contribution (3/5)a² is added under the
/// square root (R_g of solid spheres, so a lone sphere has R_g = sqrt(3/5) a instead of 0).
pub fn radius_of_gyration(
    positions: &[[f64; 3]],
    radius: f64,
    include_sphere_inertia: bool,
) -> Result<f64> {
    validate(positions, radius)?;
    Ok(radius_of_gyration_unchecked(
        positions,
        radius,
        include_sphere_inertia,
    ))
}

pub(crate) fn radius_of_gyration_unchecked(
    positions: &[[f64; 3]],
    radius: f64,
    include_sphere_inertia: bool,
) -> f64 {
    let c = centre_of_mass(positions);
    let mean2 = positions.iter().map(|p| dist2(p, &c)).sum::<f64>() / positions.len() as f64;
    let own = if include_sphere_inertia {
        0.6 * radius * radius
    } else {
        0.0
    };
    (mean2 + own).sqrt()
}

/// Gyration tensor S_kl = mean_p (x_p − x_cm)_k (x_p − x_cm)_l of the particle centres (unit of
/// the positions, squared); tr S = R_g². With `include_sphere_inertia` each solid sphere's own
/// second moment (1/5)a² δ_kl is added, so that tr S matches the R_g of
/// [`radius_of_gyration`] with the same flag.
pub fn gyration_tensor(
    positions: &[[f64; 3]],
    radius: f64,
    include_sphere_inertia: bool,
) -> Result<[[f64; 3]; 3]> {
    validate(positions, radius)?;
    Ok(gyration_tensor_unchecked(
        positions,
        radius,
        include_sphere_inertia,
    ))
}

pub(crate) fn gyration_tensor_unchecked(
    positions: &[[f64; 3]],
    radius: f64,
    include_sphere_inertia: bool,
) -> [[f64; 3]; 3] {
    let c = centre_of_mass(positions);
    let n = positions.len() as f64;
    let mut s = [[0.0; 3]; 3];
    for p in positions {
        let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        for k in 0..3 {
            for l in 0..3 {
                s[k][l] += d[k] * d[l] / n;
            }
        }
    }
    if include_sphere_inertia {
        for (k, row) in s.iter_mut().enumerate() {
            row[k] += 0.2 * radius * radius;
        }
    }
    s
}

/// Principal moments λ1 ≤ λ2 ≤ λ3 of a gyration tensor (its eigenvalues; round-off negatives
/// clipped to 0).
fn principal_moments(s: &[[f64; 3]; 3]) -> [f64; 3] {
    let eig = SymmetricEigen::new(Matrix3::from_fn(|k, l| s[k][l])).eigenvalues;
    let mut lam = [eig[0].max(0.0), eig[1].max(0.0), eig[2].max(0.0)];
    lam.sort_by(f64::total_cmp);
    lam
}

/// Principal radii of gyration R_1 ≤ R_2 ≤ R_3 = sqrt(λ_k), λ_k the eigenvalues of the
/// [`gyration_tensor`]; R_1² + R_2² + R_3² = R_g². A straight chain of N centres spaced d has
/// (0, 0, d sqrt((N² − 1)/12)).
pub fn principal_radii(
    positions: &[[f64; 3]],
    radius: f64,
    include_sphere_inertia: bool,
) -> Result<[f64; 3]> {
    validate(positions, radius)?;
    Ok(principal_radii_unchecked(
        positions,
        radius,
        include_sphere_inertia,
    ))
}

pub(crate) fn principal_radii_unchecked(
    positions: &[[f64; 3]],
    radius: f64,
    include_sphere_inertia: bool,
) -> [f64; 3] {
    let s = gyration_tensor_unchecked(positions, radius, include_sphere_inertia);
    principal_moments(&s).map(f64::sqrt)
}

/// Relative shape anisotropy κ² = 1 − 3(λ1λ2 + λ2λ3 + λ3λ1)/(λ1 + λ2 + λ3)² of the gyration
/// tensor (Theodorou & Suter, Macromolecules 18, 1206 (1985)): 0 when the three principal
/// moments are equal (regular octahedron, cube, isotropic cloud), 1/4 for a regular planar
/// polygon, 1 for a straight chain of centres. NaN for a single sphere without sphere inertia
/// (S = 0).
pub fn shape_anisotropy(
    positions: &[[f64; 3]],
    radius: f64,
    include_sphere_inertia: bool,
) -> Result<f64> {
    validate(positions, radius)?;
    Ok(shape_anisotropy_unchecked(
        positions,
        radius,
        include_sphere_inertia,
    ))
}

pub(crate) fn shape_anisotropy_unchecked(
    positions: &[[f64; 3]],
    radius: f64,
    include_sphere_inertia: bool,
) -> f64 {
    let s = gyration_tensor_unchecked(positions, radius, include_sphere_inertia);
    let [l1, l2, l3] = principal_moments(&s);
    let tr = l1 + l2 + l3;
    if tr <= 0.0 {
        return f64::NAN;
    }
    (1.0 - 3.0 * (l1 * l2 + l2 * l3 + l3 * l1) / (tr * tr)).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dimer_and_lone_sphere() {
        let p = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        assert!((outer_radius(&p, 1.0).unwrap() - 2.0).abs() < 1e-15);
        assert!((radius_of_gyration(&p, 1.0, false).unwrap() - 1.0).abs() < 1e-15);
        assert!((radius_of_gyration(&p, 1.0, true).unwrap() - 1.6f64.sqrt()).abs() < 1e-15);
        let one = [[3.0, -1.0, 2.0]];
        assert_eq!(outer_radius(&one, 0.5).unwrap(), 0.5);
        assert_eq!(radius_of_gyration(&one, 0.5, false).unwrap(), 0.0);
        assert!(outer_radius(&[], 1.0).is_err());
    }

    /// Straight chain of N centres spaced 2a: moments (0, 0, (N² − 1)/3 a²), κ² = 1.
    #[test]
    fn straight_chain() {
        for n in [2usize, 3, 7] {
            let p: Vec<[f64; 3]> = (0..n).map(|i| [0.0, 2.0 * i as f64, 0.0]).collect();
            let r = principal_radii(&p, 1.0, false).unwrap();
            let want = (((n * n - 1) as f64) / 3.0).sqrt();
            assert!(r[0].abs() < 1e-7 && r[1].abs() < 1e-7, "{r:?}");
            assert!((r[2] - want).abs() < 1e-13 * want, "{r:?} vs {want}");
            assert!((shape_anisotropy(&p, 1.0, false).unwrap() - 1.0).abs() < 1e-13);
        }
    }

    /// Regular octahedron (κ² = 0, λ = 1/3 each) and equilateral triangle (κ² = 1/4), also
    /// after an arbitrary rotation; tr S = R_g² with and without the sphere term.
    #[test]
    fn octahedron_triangle_and_rotation() {
        let oct = [
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let h = 3.0f64.sqrt() / 2.0;
        let tri = [[1.0, 0.0, 0.0], [-0.5, h, 0.0], [-0.5, -h, 0.0]];
        // Rotation about the axis (1, 2, 3)/|.| by 0.7 rad (Rodrigues).
        let rot = |p: &[f64; 3]| -> [f64; 3] {
            let n = 14.0f64.sqrt();
            let u = [1.0 / n, 2.0 / n, 3.0 / n];
            let (c, s) = (0.7f64.cos(), 0.7f64.sin());
            let ud = u[0] * p[0] + u[1] * p[1] + u[2] * p[2];
            let x = [
                u[1] * p[2] - u[2] * p[1],
                u[2] * p[0] - u[0] * p[2],
                u[0] * p[1] - u[1] * p[0],
            ];
            [0, 1, 2].map(|k| p[k] * c + x[k] * s + u[k] * ud * (1.0 - c))
        };
        for (pts, kappa) in [(&oct[..], 0.0), (&tri[..], 0.25)] {
            let moved: Vec<[f64; 3]> = pts.iter().map(rot).collect();
            for q in [pts, &moved[..]] {
                assert!((shape_anisotropy(q, 0.5, false).unwrap() - kappa).abs() < 1e-13);
                for inertia in [false, true] {
                    let r = principal_radii(q, 0.5, inertia).unwrap();
                    let rg = radius_of_gyration(q, 0.5, inertia).unwrap();
                    let tr = r.iter().map(|v| v * v).sum::<f64>();
                    assert!((tr - rg * rg).abs() < 1e-13, "{tr} vs {}", rg * rg);
                }
            }
        }
        let r = principal_radii(&oct, 0.5, false).unwrap();
        assert!(r.iter().all(|v| (v - (1.0f64 / 3.0).sqrt()).abs() < 1e-13));
        // The sphere term makes the chain less anisotropic, a lone sphere isotropic.
        let one = [[1.0, 2.0, 3.0]];
        assert!(shape_anisotropy(&one, 1.0, false).unwrap().is_nan());
        assert!(shape_anisotropy(&one, 1.0, true).unwrap().abs() < 1e-15);
        assert!(principal_radii(&[], 1.0, false).is_err());
        assert!(shape_anisotropy(&oct, 0.0, false).is_err());
    }
}
