//! Cooperative interruption of long engine work (Ctrl-C).
//!
//! A caller that wants to be able to stop a long computation hands the engine an [`Interrupt`]
//! token and calls [`Interrupt::request`] from another thread. The loops that can run for
//! seconds or more poll the token: every attempted DEM step and every Monte Carlo encounter.
//! They stop with [`HeteroaggError::Interrupted`] and leave their state as it was before the
//! unit of work in progress (the encounter being simulated is not half-applied), so a
//! checkpoint written afterwards resumes to exactly the uninterrupted result. The SD-DEM
//! encounter is suspended rather than dropped: the Monte Carlo engine keeps its integrator
//! state as a pending part of the checkpoint and continues it on resume.

use crate::error::{HeteroaggError, Result};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Shared stop flag. Clones share the flag. Equality ignores it: a token is not part of the
/// value of the options it travels with.
#[derive(Clone, Debug, Default)]
pub struct Interrupt(Arc<AtomicBool>);

impl Interrupt {
    /// A fresh token, not requested.
    pub fn new() -> Self {
        Self::default()
    }

    /// Ask every loop polling this token (or a clone) to stop.
    pub fn request(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Withdraw the request (the token can be reused for the next call).
    pub fn clear(&self) {
        self.0.store(false, Ordering::Relaxed);
    }

    pub fn is_requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// `Err(Interrupted)` once a stop was requested.
    pub fn check(&self) -> Result<()> {
        if self.is_requested() {
            Err(HeteroaggError::Interrupted)
        } else {
            Ok(())
        }
    }
}

impl PartialEq for Interrupt {
    fn eq(&self, _other: &Self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_share_the_flag_and_clear_resets_it() {
        let a = Interrupt::new();
        let b = a.clone();
        assert!(a.check().is_ok());
        b.request();
        assert!(a.is_requested());
        assert_eq!(a.check(), Err(HeteroaggError::Interrupted));
        a.clear();
        assert!(b.check().is_ok());
        assert!(Interrupt::new().check().is_ok());
    }
}
