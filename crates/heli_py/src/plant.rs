//! `PlantSim`: the true plant and actuator of a scenario, advanced on demand
//! (the virtual Aero 2 advances it in wall-clock time), with the scenario's
//! wind from the core (`heli_core::model::disturbance`, `docs/wind.md`).

use heli_core::integrate::ode::Rk4;
use heli_core::model::actuator::Actuator;
use heli_core::model::disturbance::Wind;
use heli_core::model::plant::PlantState;
use heli_core::scenario::PlantParams;
use heli_core::simulator::open_loop as open_loop_core;
use heli_core::{Scenario, Vec2, Vec4};
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{finite, number, numbers};
use crate::errors::{config_error, diverged_error, heli_error};

#[pyclass(module = "heli._core")]
pub struct PlantSim {
    plant: PlantParams,
    actuator: Actuator,
    dt: f64,
    /// The plant's and the rotors' states ([plant.rotor]; rotors at rest at first).
    p: PlantState,
    rk: Rk4<PlantState>,
    /// The actuator output last held, for the rotor speeds of a plant without rotors.
    o: Vec2,
    /// The wind, and the time since construction (s) on its grid.
    wind: Wind,
    t: f64,
}

#[pymethods]
impl PlantSim {
    /// The plant, saturation and dead zone of a JSON scenario, from
    /// `simulation.x0`; RK4 sub-steps of at most `simulation.dt`.
    #[new]
    fn new(json: &str) -> PyResult<Self> {
        let sc = Scenario::from_json(json).map_err(config_error)?;
        let p = PlantState::at_rest(Vec4::from(sc.simulation.x0));
        Ok(Self {
            plant: sc.plant,
            actuator: Actuator { saturation: sc.saturation, dead_zone: sc.dead_zone },
            dt: sc.simulation.dt,
            p,
            rk: Rk4::new(&p),
            o: Vec2::zeros(),
            wind: Wind::new(&sc.disturbance),
            t: 0.0,
        })
    }

    /// (theta, psi, theta_dot, psi_dot).
    #[getter]
    fn state(&self) -> (f64, f64, f64, f64) {
        let x = &self.p.x;
        (x[0], x[1], x[2], x[3])
    }

    #[setter]
    fn set_state(&mut self, x: &Bound<'_, PyAny>) -> PyResult<()> {
        let x = finite("PlantSim.state", numbers::<4>("PlantSim.state", x)?)?;
        self.p.x = Vec4::from(x);
        Ok(())
    }

    /// Whether `[plant.rotor]` models the rotors (else they follow the command at once).
    #[getter]
    fn rotor_modelled(&self) -> bool {
        self.plant.rotor.is_on()
    }

    /// The rotor speeds (rad/s, pitch-side rotor first): the motor model's, or
    /// the steady-state speed of what the plant receives (`docs/twin.md`).
    #[getter]
    fn rotor_speeds(&self) -> (f64, f64) {
        let r = &self.plant.rotor;
        let w = r.speed(&self.p.r, &r.output(&self.p.r, &self.o));
        (w[0], w[1])
    }

    /// The motor model's armature currents (A), limited to `i_peak`; None
    /// without it.
    #[getter]
    fn currents(&self) -> Option<(f64, f64)> {
        if self.plant.rotor.model != heli_core::model::rotor::RotorModel::Motor {
            return None;
        }
        let i = self.plant.rotor.current(&self.p.r);
        Some((i[0], i[1]))
    }

    /// What reaches the rotors for the command `u`: the dead zone of the saturated u.
    /// A non-finite u is a HeliError.
    fn actuate(&self, u: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let u = finite("PlantSim.actuate: u", numbers::<2>("PlantSim.actuate: u", u)?)?;
        let o = self.actuator.apply(&Vec2::from(u));
        Ok((o[0], o[1]))
    }

    /// The plant's state derivative (1)-(2) at `x` under the rotor voltages
    /// `o` (after the actuator): `[x2, A(x) + B(x) o + Delta A(x)]` (3)-(4).
    fn derivative(&self, x: &Bound<'_, PyAny>, o: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64, f64)> {
        let x = numbers::<4>("PlantSim.derivative: x", x)?;
        let o = numbers::<2>("PlantSim.derivative: o", o)?;
        let d = self.plant.derivative(&Vec4::from(x), &Vec2::from(o));
        Ok((d[0], d[1], d[2], d[3]))
    }

    /// Hold the command `u` (through saturation and dead zone) for `duration`
    /// seconds, in equal RK4 sub-steps no longer than `simulation.dt` (within
    /// each interval of the wind's grid, when there is a wind).
    fn advance(&mut self, u: &Bound<'_, PyAny>, duration: &Bound<'_, PyAny>) -> PyResult<()> {
        let u = numbers::<2>("PlantSim.advance: u", u)?;
        let duration = number("PlantSim.advance: duration", duration)?;
        if !(duration >= 0.0 && duration.is_finite()) || !u[0].is_finite() || !u[1].is_finite() {
            return Err(heli_error(format!(
                "PlantSim.advance needs finite u and duration >= 0, got {u:?}, {duration}"
            )));
        }
        if duration == 0.0 {
            return Ok(());
        }
        let o = self.actuator.apply(&Vec2::from(u));
        self.o = o;
        self.wind.hold(&self.plant, &mut self.p, &mut self.rk, &o, self.t, duration, self.dt);
        self.t += duration;
        Ok(())
    }
}

/// The plant alone under voltages `u` (n, 2) applied directly, RK4 with step
/// `dt`; returns x of shape (n + 1, 4), and with `rotor_outputs` also the
/// rotors' speeds and currents, each (n + 1, 2). `plant_json` is a `[plant]`
/// section. A state that becomes non-finite is `heli.DivergedError`, naming
/// the time.
#[pyfunction]
#[pyo3(signature = (plant_json, x0, u, dt, rotor_outputs=false))]
pub fn open_loop<'py>(
    py: Python<'py>,
    plant_json: &str,
    x0: [f64; 4],
    u: PyReadonlyArray2<'py, f64>,
    dt: f64,
    rotor_outputs: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let plant: PlantParams = serde_json::from_str(plant_json)
        .map_err(|e| config_error(heli_core::ConfigError::with_message("plant", "", format!("plant: {e}"))))?;
    plant.validate("plant").map_err(config_error)?;
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(config_error(heli_core::ConfigError::new("dt", dt, "must be > 0")));
    }
    if let Some(bad) = x0.iter().find(|v| !v.is_finite()) {
        return Err(config_error(heli_core::ConfigError::new("x0", bad, "must be finite")));
    }
    let shape = u.shape();
    if shape[1] != 2 {
        return Err(config_error(heli_core::ConfigError::new(
            "u",
            format!("shape {shape:?}"),
            "must have shape (n, 2)",
        )));
    }
    let u = u.as_slice().map(<[f64]>::to_vec).unwrap_or_else(|_| u.as_array().iter().copied().collect());
    if let Some(bad) = u.iter().find(|v| !v.is_finite()) {
        return Err(config_error(heli_core::ConfigError::new("u", bad, "must be finite")));
    }
    let n = shape[0];
    let mut out = vec![0.0; 4 * (n + 1)];
    let mut rotor = if rotor_outputs { vec![0.0; 4 * (n + 1)] } else { Vec::new() };
    let x0 = Vec4::from(x0);
    let rows =
        py.detach(|| open_loop_core(&plant, &x0, &u, dt, &mut out, rotor_outputs.then_some(rotor.as_mut_slice())));
    if rows < n + 1 {
        return Err(diverged_error(format!(
            "open_loop: the state became non-finite at t = {} s (step {} of {n})",
            (rows - 1) as f64 * dt,
            rows - 1
        )));
    }
    let x = out.into_pyarray(py).reshape([n + 1, 4])?;
    if !rotor_outputs {
        return Ok(x.into_any());
    }
    let speed: Vec<f64> = rotor.chunks(4).flat_map(|r| [r[0], r[1]]).collect();
    let current: Vec<f64> = rotor.chunks(4).flat_map(|r| [r[2], r[3]]).collect();
    let d = PyDict::new(py);
    d.set_item("speed", speed.into_pyarray(py).reshape([n + 1, 2])?)?;
    d.set_item("current", current.into_pyarray(py).reshape([n + 1, 2])?)?;
    Ok((x, d).into_pyobject(py)?.into_any())
}

/// The JSON `[plant]` section of one of the core's named parameter sets
/// (`PlantParams::named`): "paper", "aero2", "aero2_twin", ...
#[pyfunction]
pub fn plant_params(name: &str) -> PyResult<String> {
    PlantParams::named(name).map(|p| serde_json::to_string(&p).expect("a plant always serialises")).ok_or_else(|| {
        config_error(heli_core::ConfigError::new(
            "plant",
            name,
            &format!("must be one of {}", PlantParams::NAMES.join(", ")),
        ))
    })
}
