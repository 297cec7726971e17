//! `heli._core`: thin PyO3 bindings of `heli_core`. Scenarios arrive as JSON
//! (made by `heli.config`), are validated by the core, and run with the
//! interpreter lock released; results leave as numpy arrays that own the
//! Rust buffers.

mod batch;
mod controller;
mod errors;
mod nodes;
mod plant;
mod simulator;

use pyo3::prelude::*;

#[pymodule]
mod _core {
    use super::*;

    #[pymodule_export]
    use crate::batch::run_batch;
    #[pymodule_export]
    use crate::controller::Controller;
    #[pymodule_export]
    use crate::plant::PlantSim;
    #[pymodule_export]
    use crate::simulator::{metrics_of, open_loop, Simulator};

    /// Raise `heli.errors.ConfigError` unless the JSON scenario is legal.
    #[pyfunction]
    fn validate_scenario(json: &str) -> PyResult<()> {
        heli_core::Scenario::from_json(json).map(|_| ()).map_err(errors::config_error)
    }

    /// The options of a JSON scenario that select a signal no sensor gives,
    /// as (field path, reads the true state); empty in measured form.
    #[pyfunction]
    fn oracle_signals(json: &str) -> PyResult<Vec<(&'static str, bool)>> {
        let sc = heli_core::Scenario::from_json(json).map_err(errors::config_error)?;
        Ok(heli_core::controller::oracle_signals(&sc.observer, &sc.controller, &sc.estimator).collect())
    }

    /// Node counts this build supports.
    #[pymodule_export]
    const SUPPORTED_NODES: [usize; 2] = heli_core::config::SUPPORTED_NODES;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
