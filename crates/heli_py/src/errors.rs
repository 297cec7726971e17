//! Core errors as the package's Python exceptions (all under `heli.errors.HeliError`).

use pyo3::PyErr;

pyo3::import_exception!(heli.errors, ConfigError);
pyo3::import_exception!(heli.errors, HeliError);
pyo3::import_exception!(heli.errors, DivergedError);

pub fn config_error(e: heli_core::ConfigError) -> PyErr {
    ConfigError::new_err((e.field, e.value, e.message))
}

pub fn heli_error(message: String) -> PyErr {
    HeliError::new_err(message)
}

pub fn diverged_error(message: String) -> PyErr {
    DivergedError::new_err(message)
}
