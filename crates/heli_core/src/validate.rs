//! The rule helpers every section's `validate` is written with. Each reports
//! the field's dotted path and its value; the rules themselves sit beside
//! their sections (`PlantParams::validate` in `model/plant.rs`, ...), and the
//! cross-section ones in `Scenario::validate`.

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

/// `a / b` is an integer (to a relative 1e-9), returned rounded: the test
/// that one interval falls on whole steps of another.
pub(crate) fn whole_ratio(a: f64, b: f64) -> Option<u64> {
    let r = a / b;
    let n = r.round();
    ((r - n).abs() <= 1e-9 * r.max(1.0) && n >= 1.0).then_some(n as u64)
}

/// Apply `rule` to each element, naming it `field[i]`.
pub(crate) fn each(field: &str, values: &[f64], rule: fn(&str, f64) -> Check) -> Check {
    values.iter().enumerate().try_for_each(|(i, &v)| rule(&format!("{field}[{i}]"), v))
}
