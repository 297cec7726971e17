//! The numeric arguments of the real-time classes (`Controller`,
//! `PlantSim`): a number is a Python int or float or a numpy scalar of a real
//! dtype, never a bool; a vector is a tuple, a list or any 1-D array
//! (numpy of any real dtype and stride, or anything `numpy.asarray` takes
//! through `__array__`) of the right length. Anything else is a TypeError
//! saying what was expected.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyTuple};

use crate::errors::heli_error;

/// `v` as a number, or None when it is not a real number heli takes.
fn real(v: &Bound<'_, PyAny>) -> Option<f64> {
    if v.is_instance_of::<PyBool>() {
        return None;
    }
    if v.is_instance_of::<PyFloat>() || v.is_instance_of::<PyInt>() {
        return v.extract::<f64>().ok();
    }
    // a numpy scalar (or 0-d array) of a real kind: not numpy.bool_, complex, str
    let kind: String = v.getattr("dtype").and_then(|d| d.getattr("kind")).and_then(|k| k.extract()).ok()?;
    let ndim: usize = v.getattr("ndim").and_then(|n| n.extract()).ok()?;
    if ndim != 0 || !matches!(kind.as_str(), "f" | "i" | "u") {
        return None;
    }
    v.call_method0("__float__").and_then(|f| f.extract::<f64>()).ok()
}

/// What `v` is, for a message: its type, and its length or shape when it has one.
fn describe(v: &Bound<'_, PyAny>) -> String {
    let kind = v.get_type().name().map_or_else(|_| "?".to_owned(), |n| n.to_string());
    match v.getattr("shape").and_then(|s| s.extract::<Vec<usize>>()) {
        Ok(shape) if !shape.is_empty() => return format!("{kind} of shape {shape:?}"),
        Ok(_) => return format!("numpy.{kind}"),
        Err(_) => {}
    }
    match v.len() {
        Ok(n) if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() => format!("{kind} of length {n}"),
        _ => kind,
    }
}

/// A number argument `what` (a TypeError unless a real number; not a bool).
pub fn number(what: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    real(v).ok_or_else(|| PyTypeError::new_err(format!("{what} must be a number (int or float), got {}", describe(v))))
}

/// A vector argument `what` of `N` numbers (see the module docs).
pub fn numbers<const N: usize>(what: &str, v: &Bound<'_, PyAny>) -> PyResult<[f64; N]> {
    let expected = |got: String| {
        PyTypeError::new_err(format!(
            "{what} must be {N} numbers (a tuple, list or 1-D array of shape ({N},)), got {got}"
        ))
    };
    let items = if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        v.clone()
    } else if v.hasattr("__array__")? || v.hasattr("__array_interface__")? {
        let array = v.py().import("numpy")?.call_method1("asarray", (v,))?;
        if array.getattr("ndim")?.extract::<usize>()? != 1 {
            return Err(expected(describe(v)));
        }
        array
    } else {
        return Err(expected(describe(v)));
    };
    if items.len()? != N {
        return Err(expected(describe(v)));
    }
    let mut out = [0.0; N];
    for (i, o) in out.iter_mut().enumerate() {
        let item = items.get_item(i)?;
        *o = real(&item).ok_or_else(|| expected(format!("{} at [{i}]", describe(&item))))?;
    }
    Ok(out)
}

/// An optional vector argument: None stays None.
pub fn maybe_numbers<const N: usize>(what: &str, v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<[f64; N]>> {
    match v {
        Some(v) if !v.is_none() => numbers(what, v).map(Some),
        _ => Ok(None),
    }
}

/// A time argument of `what`: a finite number of seconds.
pub fn finite_time(what: &str, t: &Bound<'_, PyAny>) -> PyResult<f64> {
    let [t] = finite(&format!("{what}: t"), [number(&format!("{what}: t"), t)?])?;
    Ok(t)
}

/// `v` when every value is finite, else a HeliError naming `what`.
pub fn finite<const N: usize>(what: &str, v: [f64; N]) -> PyResult<[f64; N]> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        let shown = if N == 1 { format!("{}", v[0]) } else { format!("{v:?}") };
        Err(heli_error(format!("{what} must be finite, got {shown}")))
    }
}
