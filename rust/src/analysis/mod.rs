//! Cluster structure analysis (SPEC §7): coordination numbers, three-particle angles, surface
//! composition by the dart method, outer radius, radius of gyration and the shape of the gyration
//! tensor, and a batch over many clusters.
//!
//! Conventions shared by every function here:
//! - `positions` are particle centres in any length unit; `radius` (the common primary-particle
//!   radius a) is in the same unit, so every length result is in that unit as well.
//! - `types` are integer codes, [`TYPE_A`] = 0 (majority) and [`TYPE_B`] = 1 (minority).
//! - Two particles are in contact when their surface gap h = |r_ij| − 2a ≤ `contact_gap`
//!   (SPEC §4; the simulation's definition is `contact_gap = 0`).
//!
//! Functions on one cluster are sequential, except the dart method, which runs its orientations
//! in parallel with per-orientation random streams (results do not depend on the thread count).
//! [`analyse_clusters`] runs clusters in parallel.

mod batch;
mod contacts;
mod shape;
mod surface;

pub use batch::{analyse_clusters, AnalysisOptions, ClusterStructure};
pub use contacts::{
    contact_list, coordination_numbers, minority_coordination, three_particle_angles, ContactList,
};
pub use shape::{
    centre_of_mass, gyration_tensor, outer_radius, principal_radii, radius_of_gyration,
    shape_anisotropy,
};
pub use surface::{
    random_rotation, random_rotations, surface_composition, surface_counts,
    surface_counts_for_rotations, SurfaceMethod, ViewCounts,
};

use crate::error::{HeteroaggError, Result};

/// Type code of the majority species A.
pub const TYPE_A: u8 = 0;
/// Type code of the minority species B.
pub const TYPE_B: u8 = 1;

/// Check a cluster description: finite positions, types in {0, 1} with one per particle, a > 0.
pub(crate) fn validate_cluster(positions: &[[f64; 3]], types: &[u8], radius: f64) -> Result<()> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(HeteroaggError::invalid(
            "radius",
            format!("must be finite and > 0, got {radius}"),
        ));
    }
    if positions.len() != types.len() {
        return Err(HeteroaggError::invalid(
            "types",
            format!(
                "length {} does not match the {} positions",
                types.len(),
                positions.len()
            ),
        ));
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
    if let Some(i) = types.iter().position(|&t| t > TYPE_B) {
        return Err(HeteroaggError::invalid(
            "types",
            format!("entry {i} is {}, expected 0 (A) or 1 (B)", types[i]),
        ));
    }
    Ok(())
}

/// Check `contact_gap`: finite and > −2a (otherwise no pair could ever be in contact).
pub(crate) fn validate_contact_gap(contact_gap: f64, radius: f64) -> Result<()> {
    if !contact_gap.is_finite() || contact_gap <= -2.0 * radius {
        return Err(HeteroaggError::invalid(
            "contact_gap",
            format!("must be finite and > -2*radius, got {contact_gap}"),
        ));
    }
    Ok(())
}

#[inline]
pub(crate) fn dist2(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let dx = a[0] - b[0];
    let dy = a[1] - b[1];
    let dz = a[2] - b[2];
    dx * dx + dy * dy + dz * dz
}
