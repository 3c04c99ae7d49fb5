//! Monte Carlo population engine (SPEC §6, §7): rejection-free event loop over binary
//! encounters with pluggable encounter models, observables, checkpoints and parallel
//! realizations.

pub mod aggregate;
pub mod codec;
pub mod engine;
pub mod model;
pub mod sampling;

#[cfg(test)]
mod tests;

pub use aggregate::{Aggregate, TYPE_A, TYPE_B};
pub use engine::{
    checkpoint_config, run_realizations, snapshot_seed, Engine, McConfig, McTables, Status,
    StopReason, CHECKPOINT_VERSION, NO_ID,
};
pub use model::{
    make_model, Ballistic, EncounterEnd, EncounterInput, EncounterModel, EncounterOutput,
    ModelOptions, Outcome,
};
