//! Aggregates of equal primary spheres (SPEC §6): particle coordinates relative to the centre of
//! mass in units of the primary radius a, type codes (0 = A, majority; 1 = B, minority).

use crate::error::{HeteroaggError, Result};

/// Type code of the majority (cationic) primary particles.
pub const TYPE_A: u8 = 0;
/// Type code of the minority (anionic) primary particles.
pub const TYPE_B: u8 = 1;

/// One aggregate: a rigid set of touching primary spheres with a stable identifier.
///
/// Coordinates are in units of a and relative to the centre of mass (equal masses, so the centre
/// of mass is the mean position).
#[derive(Clone, Debug, PartialEq)]
pub struct Aggregate {
    /// Stable identifier (never reused within a realization).
    pub id: u64,
    /// Particle centres relative to the centre of mass, in radii.
    pub positions: Vec<[f64; 3]>,
    /// Type code of each particle (`TYPE_A` or `TYPE_B`).
    pub types: Vec<u8>,
}

impl Aggregate {
    /// A single primary particle of type `kind` at the origin.
    pub fn monomer(id: u64, kind: u8) -> Self {
        Self {
            id,
            positions: vec![[0.0; 3]],
            types: vec![kind],
        }
    }

    /// Build an aggregate from arbitrary positions (radii); they are shifted to the centre of mass.
    pub fn new(id: u64, positions: Vec<[f64; 3]>, types: Vec<u8>) -> Result<Self> {
        if positions.is_empty() {
            return Err(HeteroaggError::invalid(
                "positions",
                "an aggregate needs at least one particle",
            ));
        }
        if positions.len() != types.len() {
            return Err(HeteroaggError::invalid(
                "types",
                format!("{} types for {} positions", types.len(), positions.len()),
            ));
        }
        if positions.iter().flatten().any(|v| !v.is_finite()) {
            return Err(HeteroaggError::invalid(
                "positions",
                "non-finite coordinate",
            ));
        }
        if let Some(t) = types.iter().find(|&&t| t > TYPE_B) {
            return Err(HeteroaggError::invalid(
                "types",
                format!("unknown type code {t}"),
            ));
        }
        let mut a = Self {
            id,
            positions,
            types,
        };
        a.recentre();
        Ok(a)
    }

    /// Number of primary particles P.
    pub fn size(&self) -> usize {
        self.positions.len()
    }

    /// Number of A (majority) particles.
    pub fn n_a(&self) -> usize {
        self.types.iter().filter(|&&t| t == TYPE_A).count()
    }

    /// Number of B (minority) particles.
    pub fn n_b(&self) -> usize {
        self.types.iter().filter(|&&t| t == TYPE_B).count()
    }

    /// Centre of mass (mean of the particle centres), radii.
    pub fn centre_of_mass(&self) -> [f64; 3] {
        centroid(&self.positions)
    }

    /// Shift the coordinates so that the centre of mass is at the origin.
    pub fn recentre(&mut self) {
        let c = centroid(&self.positions);
        for p in &mut self.positions {
            for k in 0..3 {
                p[k] -= c[k];
            }
        }
    }

    /// Outer radius R = max_p |x_p − x_cm| + a (SPEC §4), in radii.
    pub fn outer_radius(&self) -> f64 {
        outer_radius(&self.positions)
    }

    /// Ballistic radius R = a P^{1/3} (SPEC §6, validation mode), in radii.
    pub fn ballistic_radius(&self) -> f64 {
        (self.size() as f64).cbrt()
    }

    /// Radius of gyration of the solid body, in radii:
    /// R_g² = (1/P) Σ_p |x_p − x_cm|² + (3/5) a² (each primary contributes its own moment).
    pub fn radius_of_gyration(&self) -> f64 {
        let c = centroid(&self.positions);
        let s: f64 = self.positions.iter().map(|p| dist2(p, &c)).sum();
        (s / self.size() as f64 + 0.6).sqrt()
    }
}

/// Mean of a set of points.
pub fn centroid(points: &[[f64; 3]]) -> [f64; 3] {
    let mut c = [0.0; 3];
    for p in points {
        for k in 0..3 {
            c[k] += p[k];
        }
    }
    let n = points.len().max(1) as f64;
    [c[0] / n, c[1] / n, c[2] / n]
}

/// Outer radius max_p |x_p − x_cm| + 1 of a set of unit spheres, in radii.
pub fn outer_radius(points: &[[f64; 3]]) -> f64 {
    let c = centroid(points);
    points
        .iter()
        .map(|p| dist2(p, &c))
        .fold(0.0, f64::max)
        .sqrt()
        + 1.0
}

/// Squared distance between two points.
#[inline]
pub fn dist2(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radii_of_a_dimer() {
        let a = Aggregate::new(
            3,
            vec![[5.0, 0.0, 0.0], [7.0, 0.0, 0.0]],
            vec![TYPE_A, TYPE_B],
        )
        .unwrap();
        assert_eq!(a.centre_of_mass(), [0.0, 0.0, 0.0]);
        assert!((a.outer_radius() - 2.0).abs() < 1e-15);
        assert!((a.radius_of_gyration() - (1.0f64 + 0.6).sqrt()).abs() < 1e-15);
        assert!((a.ballistic_radius() - 2f64.cbrt()).abs() < 1e-15);
        assert_eq!((a.n_a(), a.n_b(), a.size()), (1, 1, 2));
    }

    #[test]
    fn bad_aggregates_are_rejected() {
        assert!(Aggregate::new(0, vec![], vec![]).is_err());
        assert!(Aggregate::new(0, vec![[0.0; 3]], vec![2]).is_err());
        assert!(Aggregate::new(0, vec![[f64::NAN, 0.0, 0.0]], vec![0]).is_err());
        assert!(Aggregate::new(0, vec![[0.0; 3]], vec![0, 1]).is_err());
    }
}
