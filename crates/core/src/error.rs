//! The one error type of the core crate: a parameter outside its domain.

use thiserror::Error;

/// A constructor was given a parameter outside its physical domain.
///
/// Core validates eagerly (in constructors) so that the per-step code never
/// has to check, and so that the campaign layer can report the offending key.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{name} = {value}: {reason}")]
pub struct InvalidParameter {
    /// Parameter name as it appears in campaign files (e.g. `l1_m`).
    pub name: &'static str,
    /// The rejected value.
    pub value: f64,
    /// What the value must satisfy.
    pub reason: &'static str,
}

impl InvalidParameter {
    /// Checks `value > 0` and finite.
    pub fn require_positive(name: &'static str, value: f64) -> Result<f64, Self> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(Self { name, value, reason: "must be a finite number > 0" })
        }
    }

    /// Checks `value >= 0` and finite.
    pub fn require_non_negative(name: &'static str, value: f64) -> Result<f64, Self> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            Err(Self { name, value, reason: "must be a finite number >= 0" })
        }
    }

    /// Checks that `value` is finite.
    pub fn require_finite(name: &'static str, value: f64) -> Result<f64, Self> {
        if value.is_finite() { Ok(value) } else { Err(Self { name, value, reason: "must be finite" }) }
    }
}
