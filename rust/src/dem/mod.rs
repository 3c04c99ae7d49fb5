//! Discrete element method for one encounter (SPEC §4) and the two-particle aggregation
//! efficiency maps built on it (SPEC §5).
//!
//! * `integrator` — the adaptive linearly implicit / explicit Euler step with its step control,
//!   generic over the mobility and the pair force.
//! * `forces` — the SPEC §3 pair force (`colloid`) in internal units.
//! * `encounter` — the SD-DEM encounter model, set-up helpers and the map nodes.

pub mod encounter;
pub mod forces;
pub mod integrator;

pub use integrator::{DemOptions, Integrator, Outcome, RunResult};
