//! Errors of the simulation core: bad configuration and numerical blow-ups.

use thiserror::Error;

/// A configuration value that cannot be used.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ConfigError {
    /// A numeric field outside its documented range.
    #[error("field `{field}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        /// Dotted field path, e.g. `controller.mu_c`.
        field: String,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: String,
    },
    /// A field that is not valid for another reason (unknown arm, bad event).
    #[error("field `{field}`: {message}")]
    Invalid {
        /// Dotted field path.
        field: String,
        /// What is wrong and what is allowed.
        message: String,
    },
}

/// The simulation produced a non-finite value, or a physically implausible one (a joint far
/// beyond its range, a body faster than any muscle could drive it).
#[derive(Debug, Error, Clone, PartialEq)]
#[error("numerical blow-up: `{variable}` = {value:.4}{why} at t = {time_s:.4} s (step {step})")]
pub struct BlowUp {
    /// Name of the first non-finite (or implausible) variable.
    pub variable: String,
    /// Its value.
    pub value: f64,
    /// For an implausible value, the bound it broke (" beyond …"); empty for NaN/inf.
    pub why: String,
    /// Simulated time of the step that produced it (s).
    pub time_s: f64,
    /// Step index.
    pub step: u64,
}
