//! Stokesian dynamics, FTS, unbounded fluid (SPEC §2; `reference/fts_assembly.md`).
//!
//! * `two_sphere` — exact two-sphere resistance scalars (twin-multipole series, uniform form).
//! * `far_field` — the far-field grand mobility M∞ (DBB87) and its two-body inverse R2B,∞.
//! * `lubrication` — the pair correction R2B,exact − R2B,∞.
//! * `solver` — assembly of R and the 6N SPD solve for U, Ω (and stresslets).
//!
//! Units inside this module: lengths in radii a, viscosity μ = 1.

pub mod far_field;
pub mod lubrication;
pub mod solver;
pub mod two_sphere;
