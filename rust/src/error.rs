//! Error type shared by the engine. The binding layer maps `InvalidInput` to Python's
//! `ValueError` and everything else to `heteroagg.HeteroaggError`.

use std::fmt;

/// Errors raised by the engine.
#[derive(Debug, Clone, PartialEq)]
pub enum HeteroaggError {
    /// Bad input; `field` names the argument or configuration field.
    InvalidInput { field: String, message: String },
    /// Numerical failure (NaN, step-size collapse, overlap blow-up, failed factorization).
    Numerical { context: String, message: String },
    /// Stopped on request (see [`crate::interrupt::Interrupt`]); the state is as before the
    /// unit of work that was in progress.
    Interrupted,
}

impl HeteroaggError {
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::InvalidInput {
            field: field.into(),
            message: message.into(),
        }
    }
    pub fn numerical(context: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Numerical {
            context: context.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for HeteroaggError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidInput { field, message } => write!(f, "{field}: {message}"),
            Self::Numerical { context, message } => write!(f, "{context}: {message}"),
            Self::Interrupted => write!(f, "interrupted"),
        }
    }
}

impl std::error::Error for HeteroaggError {}

pub type Result<T> = std::result::Result<T, HeteroaggError>;
