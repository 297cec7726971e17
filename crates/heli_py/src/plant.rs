//! `PlantSim`: the true plant and actuator of a scenario, advanced on demand
//! (the virtual Aero 2 advances it in wall-clock time), with the scenario's
//! wind from the core (`heli_core::model::disturbance`, `docs/wind.md`).

use heli_core::integrate::ode::Rk4;
use heli_core::model::actuator::Actuator;
use heli_core::model::disturbance::Wind;
use heli_core::model::plant::PlantState;
use heli_core::scenario::PlantParams;
use heli_core::{Scenario, Vec2, Vec4};
use pyo3::prelude::*;

use crate::errors::{config_error, heli_error};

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
    fn set_state(&mut self, x: [f64; 4]) -> PyResult<()> {
        if x.iter().any(|v| !v.is_finite()) {
            return Err(heli_error(format!("PlantSim.state must be finite, got {x:?}")));
        }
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
    fn actuate(&self, u: (f64, f64)) -> (f64, f64) {
        let o = self.actuator.apply(&Vec2::new(u.0, u.1));
        (o[0], o[1])
    }

    /// The plant's state derivative (1)-(2) at `x` under the rotor voltages
    /// `o` (after the actuator): `[x2, A(x) + B(x) o + Delta A(x)]` (3)-(4).
    fn derivative(&self, x: [f64; 4], o: (f64, f64)) -> (f64, f64, f64, f64) {
        let d = self.plant.derivative(&Vec4::from(x), &Vec2::new(o.0, o.1));
        (d[0], d[1], d[2], d[3])
    }

    /// Hold the command `u` (through saturation and dead zone) for `duration`
    /// seconds, in equal RK4 sub-steps no longer than `simulation.dt` (within
    /// each interval of the wind's grid, when there is a wind).
    fn advance(&mut self, u: (f64, f64), duration: f64) -> PyResult<()> {
        if !(duration >= 0.0 && duration.is_finite()) || !u.0.is_finite() || !u.1.is_finite() {
            return Err(heli_error(format!(
                "PlantSim.advance needs finite u and duration >= 0, got {u:?}, {duration}"
            )));
        }
        if duration == 0.0 {
            return Ok(());
        }
        let o = self.actuator.apply(&Vec2::new(u.0, u.1));
        self.o = o;
        self.wind.hold(&self.plant, &mut self.p, &mut self.rk, &o, self.t, duration, self.dt);
        self.t += duration;
        Ok(())
    }
}
