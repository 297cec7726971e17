//! `heli._core`: thin PyO3 bindings of `heli_core`. Scenarios arrive as JSON
//! (made by `heli.config`), are validated by the core, and run with the
//! interpreter lock released; results leave as numpy arrays that own the
//! Rust buffers.

mod args;
mod batch;
mod controller;
mod design;
mod errors;
mod interrupt;
mod nodes;
mod plant;
mod simulator;

use pyo3::prelude::*;
use pyo3::PyTypeInfo;

#[pymodule]
mod _core {
    use super::*;

    #[pymodule_export]
    use crate::batch::run_batch;
    #[pymodule_export]
    use crate::controller::Controller;
    #[pymodule_export]
    use crate::design::ftc_design_model;
    #[pymodule_export]
    use crate::interrupt::cancel_batches;
    #[pymodule_export]
    use crate::plant::{open_loop, plant_params, PlantSim};
    #[pymodule_export]
    use crate::simulator::{metric_table, metrics_of, Simulator};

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
        Ok(heli_core::control::controller::oracle_signals(&sc.observer, &sc.controller, &sc.estimator, &sc.baseline)
            .collect())
    }

    /// The JSON scenario in measured-signal form (`Scenario::measured_form`).
    #[pyfunction]
    #[pyo3(signature = (json, omega_o=None))]
    fn measured_form(json: &str, omega_o: Option<f64>) -> PyResult<String> {
        let sc = heli_core::Scenario::from_json(json).map_err(errors::config_error)?;
        Ok(sc.measured_form(omega_o).map_err(errors::config_error)?.to_json())
    }

    /// The core's default scenario as JSON: the only source of the defaults,
    /// which heli.config's dataclasses are tested against field by field.
    /// The keys a JSON scenario sets away from their defaults that its own
    /// modes make inactive: [(key, the setting that ignores it)].
    #[pyfunction]
    fn inactive_settings(json: &str) -> PyResult<Vec<(&'static str, String)>> {
        let sc = heli_core::Scenario::from_json(json).map_err(errors::config_error)?;
        Ok(sc.inactive_settings())
    }

    /// Every key the core's rule can find inactive (heli_core::scenario::inactive::RULES).
    #[pyfunction]
    fn inactive_keys() -> Vec<&'static str> {
        heli_core::scenario::inactive::RULES.iter().flat_map(|r| r.keys.iter().copied()).collect()
    }

    #[pyfunction]
    fn default_scenario() -> String {
        heli_core::Scenario::default().to_json()
    }

    /// The measured form's default observer bandwidth, rad/s.
    #[pymodule_export]
    const MEASURED_OMEGA_O: f64 = heli_core::scenario::measured_form::OMEGA_O;

    /// How this build runs here: its version, the CPU architecture it was
    /// built for and the instruction set its hot loops selected at run time
    /// ("avx512", "avx2" or "baseline"; `heli_core::integrate::kernels`).
    #[pyfunction]
    fn build_info() -> std::collections::BTreeMap<&'static str, &'static str> {
        [
            ("version", env!("CARGO_PKG_VERSION")),
            ("arch", std::env::consts::ARCH),
            ("kernels", heli_core::integrate::kernels::selected_path()),
        ]
        .into_iter()
        .collect()
    }

    /// The band around lambda within which lambda_hat counts as settled
    /// (`lambda_settle_time`): 2 %.
    #[pymodule_export]
    const SETTLE_BAND: f64 = heli_core::simulator::metrics::SETTLE_BAND;

    /// The scalar lambda that h_hat estimates for a `[fault]` section given
    /// as JSON: the mean of the channels' gains (`Fault::lambda_target`).
    #[pyfunction]
    fn lambda_target(fault_json: &str) -> PyResult<f64> {
        let fault: heli_core::scenario::Fault = serde_json::from_str(fault_json)
            .map_err(|e| errors::config_error(heli_core::ConfigError::new("fault", fault_json, &e.to_string())))?;
        Ok(fault.lambda_target())
    }

    /// Node counts this build supports.
    #[pymodule_export]
    const SUPPORTED_NODES: [usize; 2] = heli_core::SUPPORTED_NODES;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        // The numpy crate reaches numpy's C API the first time an array is
        // made, and panics if that import fails; PyO3 fetches an imported
        // exception class the first time one is raised, and panics (aborts,
        // while an error is being dropped) if that fails. A Ctrl-C pending at
        // such an instant (the second of two, during `heli run`'s summary)
        // made the first fail, so both are reached here, at import, where an
        // interrupt is a plain KeyboardInterrupt of the import.
        // The classes only when the package is being imported: a tool that
        // loads the core alone (tools/scenario_keys.py) would import the
        // package, and with it this module again, from inside this init.
        let py = m.py();
        numpy::PyArray1::<f64>::zeros(py, 0, false);
        if py.import("sys")?.getattr("modules")?.contains("heli")? {
            errors::ConfigError::type_object(py);
            errors::HeliError::type_object(py);
            errors::DivergedError::type_object(py);
        }
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
