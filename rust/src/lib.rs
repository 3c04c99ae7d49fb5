//! heteroagg: shear-induced heteroaggregation of oppositely charged colloids.
//!
//! Pure-Rust engine (no Python in here; the PyO3 binding layer is `python.rs`, compiled only with
//! the `python` feature). Internal units: length = particle radius a, viscosity = μ; the hydro
//! solver then works with forces in units of μ a² / time and velocities in a / time.
//!
//! Layout follows the physics: `hydro` (SPEC §2), `colloid` (§3), `dem` (§4), `mc` (§6),
//! `analysis` (§7).

pub mod analysis;
pub mod clock;
pub mod colloid;
pub mod dem;
pub mod error;
pub mod geometry;
pub mod hydro;
pub mod interrupt;
pub mod mc;

#[cfg(feature = "python")]
mod python;

pub use error::HeteroaggError;
