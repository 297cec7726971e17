//! `ftc_design_model`: the lag-aware controllers' design model of a
//! scenario's `[model]` (`heli_core::control::ftc::lqi_model`), for
//! `heli.design.ftlqr`, which designs on the core's own linearisation.

use heli_core::control::ftc::backstepping;
use heli_core::control::ftc::config::FtcConfig;
use heli_core::control::ftc::lqi_model;
use heli_core::control::ftc::thrust::ThrustModel;
use heli_core::model::actuator::{DeadZone, Saturation};
use heli_core::scenario::{PlantParams, RotorModel};
use heli_core::ConfigError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::config_error;

fn rows<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
    (0..R).map(|i| (0..C).map(|j| m[(i, j)]).collect()).collect()
}

/// The design model of the JSON `[model]` section (its rotor must be the
/// motor model): `A` (10 x 10) and `B` (10 x 2) of `[x1, x2, f, va, d]`
/// under the amplifier command, the rotors' `pole` and `gain` about level
/// hover, its thrust `f0` and voltage `va0`, `a_m` (the slower pole), the
/// input matrix `b0` = B(0), and the backstepping controller's
/// `[c1, c2, c3, wo]` under the default `[ftc]` rules.
#[pyfunction]
pub fn ftc_design_model<'py>(py: Python<'py>, model_json: &str) -> PyResult<Bound<'py, PyDict>> {
    let model: PlantParams =
        serde_json::from_str(model_json).map_err(|e| config_error(ConfigError::new("model", "", &e.to_string())))?;
    model.validate("model").map_err(config_error)?;
    if model.rotor.model != RotorModel::Motor {
        return Err(config_error(ConfigError::new(
            "model.rotor.model",
            model.rotor.model.name(),
            "must be \"motor\": the design needs the rotors' constants",
        )));
    }
    let dead_zone = DeadZone { enabled: false, ..DeadZone::default() };
    let cfg = FtcConfig::default();
    let thrust = ThrustModel::new(&model, Saturation::default(), dead_zone, cfg.i_max, cfg.dz_smooth);
    let (a, b) = lqi_model::continuous(&model, &thrust);
    let hover = model.terms(&heli_core::Vec4::zeros());
    let d = PyDict::new(py);
    d.set_item("A", rows(&a))?;
    d.set_item("B", rows(&b))?;
    d.set_item("b0", rows(&hover.b))?;
    for (name, v) in [("pole", thrust.pole), ("gain", thrust.gain), ("f0", thrust.f0), ("va0", thrust.va0)] {
        d.set_item(name, vec![v[0], v[1]])?;
    }
    d.set_item("a_m", thrust.a_m())?;
    d.set_item("amp_tau", thrust.amp_tau)?;
    d.set_item("gains", backstepping::gains(&cfg, thrust.a_m()).to_vec())?;
    Ok(d)
}
