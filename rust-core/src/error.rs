//! Errors of the simulation core. Every fallible entry point returns one of these; nothing in the
//! core panics on user input.

use std::fmt;

/// A parameter, option or input that the core refuses. The message names the field and value.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamError {
    /// A value outside its allowed range (or not finite).
    OutOfRange { key: &'static str, value: f64, allowed: String },
    /// A key that no parameter has; `valid` lists those that exist.
    UnknownKey { key: String, valid: String },
    /// A preset name that does not exist.
    UnknownPreset { name: String, valid: String },
    /// A malformed input (steering table, array shape, ...).
    Invalid { what: String },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::OutOfRange { key, value, allowed } => {
                write!(f, "{key} = {value} is invalid: it must be {allowed}")
            }
            ParamError::UnknownKey { key, valid } => {
                write!(f, "unknown parameter {key:?}; valid keys: {valid}")
            }
            ParamError::UnknownPreset { name, valid } => {
                write!(f, "unknown preset {name:?}; valid presets: {valid}")
            }
            ParamError::Invalid { what } => write!(f, "{what}"),
        }
    }
}

impl std::error::Error for ParamError {}
