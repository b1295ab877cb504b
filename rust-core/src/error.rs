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
                write!(f, "{key} = {} is invalid: it must be {allowed}", fmt_value(*value))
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

/// A value as people read it: plain decimals (`-5`, `0.5`, `28730`) in the usual range,
/// scientific notation (`1e-200`, `1e300`) outside it, where plain decimals run to hundreds of
/// digits.
pub fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-6..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_print_short() {
        assert_eq!(fmt_value(-5.0), "-5");
        assert_eq!(fmt_value(0.5), "0.5");
        assert_eq!(fmt_value(28730.0), "28730");
        assert_eq!(fmt_value(1e-200), "1e-200");
        assert_eq!(fmt_value(-1e300), "-1e300");
        assert_eq!(fmt_value(f64::NAN), "NaN");
        assert_eq!(fmt_value(f64::INFINITY), "inf");
        assert_eq!(fmt_value(0.0), "0");
    }
}
