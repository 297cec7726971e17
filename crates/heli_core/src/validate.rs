//! The rule helpers every section's `validate` is written with. Each reports
//! the field's dotted path and its value; the rules themselves sit beside
//! their sections (`PlantParams::validate` in `plant.rs`, ...), and the
//! cross-section ones in [`Scenario::validate`](crate::config::Scenario::validate).

use crate::error::ConfigError;

/// What a rule returns: `Ok`, or the first field that breaks it.
pub(crate) type Check = Result<(), ConfigError>;

pub(crate) fn finite(field: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, v, "must be finite"))
    }
}

pub(crate) fn positive(field: &str, v: f64) -> Check {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, v, "must be > 0"))
    }
}

pub(crate) fn non_negative(field: &str, v: f64) -> Check {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, v, "must be >= 0"))
    }
}

pub(crate) fn non_positive(field: &str, v: f64) -> Check {
    if v <= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, v, "must be <= 0"))
    }
}

/// Apply `rule` to each element, naming it `field[i]`.
pub(crate) fn each(field: &str, values: &[f64], rule: fn(&str, f64) -> Check) -> Check {
    values.iter().enumerate().try_for_each(|(i, &v)| rule(&format!("{field}[{i}]"), v))
}
