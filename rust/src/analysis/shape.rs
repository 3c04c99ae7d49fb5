//! Size measures of a cluster of equal spheres (SPEC §7): outer radius and radius of gyration.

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
}
