//! The one error type of the core: a configuration that is not legal.

use std::fmt::Display;

/// A configuration error that names the offending field (a dotted path such as
/// `observer.P11`) and its value, e.g. `observer.P11 must be > 0, got -5`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ConfigError {
    pub field: String,
    pub value: String,
    pub message: String,
}

impl ConfigError {
    /// `field` `rule`, got `value`: the standard form of every range error.
    pub fn new(field: impl Into<String>, value: impl Display, rule: &str) -> Self {
        let field = field.into();
        let value = value.to_string();
        let message = format!("{field} {rule}, got {value}");
        Self { field, value, message }
    }

    /// An error whose message is given whole (type errors from the JSON decoder).
    pub fn with_message(field: impl Into<String>, value: impl Display, message: String) -> Self {
        Self { field: field.into(), value: value.to_string(), message }
    }
}
