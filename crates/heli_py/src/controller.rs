//! `Controller`: the observer and controller for a real-time loop, one
//! `step(t, y_measured, truth=None, hold=None, rotor_speeds=None) -> (u1, u2)`
//! per sample.

use heli_core::simulator::sampled::{SampledController, StepError};
use heli_core::{Scenario, Vec2, Vec4};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{config_error, diverged_error, heli_error};
use crate::nodes::{build_error, by_nodes, with_nodes};

by_nodes!(AnyCtl, SampledController);

macro_rules! with_ctl {
    ($any:expr, $c:ident => $body:expr) => {
        with_nodes!($any, AnyCtl, $c => $body)
    };
}

/// The controller of a scenario, advanced by forward Euler over the time
/// that elapsed between calls.
#[pyclass(module = "heli._core")]
pub struct Controller {
    inner: AnyCtl,
    needs_truth: bool,
    oracle_signals: Vec<&'static str>,
}

#[pymethods]
impl Controller {
    #[new]
    fn new(json: &str) -> PyResult<Self> {
        let sc = Scenario::from_json(json).map_err(config_error)?;
        let inner = AnyCtl::new(&sc).map_err(|e| build_error(e, sc.rbf.nodes))?;
        let needs_truth = with_ctl!(&inner, c => c.needs_truth());
        let oracle_signals = with_ctl!(&inner, c => c.oracle_signals().map(|(name, _)| name).collect());
        Ok(Self { inner, needs_truth, oracle_signals })
    }

    /// True when the configuration asks for oracle signals, so that `step`
    /// needs `truth = (theta, psi, theta_dot, psi_dot)`.
    #[getter]
    fn needs_truth(&self) -> bool {
        self.needs_truth
    }

    /// The options that select a signal no sensor gives (empty: measured form).
    #[getter]
    fn oracle_signals(&self) -> Vec<&'static str> {
        self.oracle_signals.clone()
    }

    /// One sample: `t` in s (increasing), `y_measured` the (possibly faulty)
    /// pitch and yaw in rad; returns the command (u1, u2) in V.
    ///
    /// `hold = (u1, u2)`: the plant still has this command (a loop crossing a
    /// stall in period-sized steps); the controller advances under it and
    /// returns it unchanged.
    ///
    /// `rotor_speeds = (w1, w2)`: the tachometers (rad/s), which the
    /// lag-aware controllers (`controller.kind = "ftc"`, `"ftlqr"`) read; a
    /// NaN (or None) makes them estimate the speed from the model.
    #[pyo3(signature = (t, y_measured, truth=None, hold=None, rotor_speeds=None))]
    fn step(
        &mut self,
        t: f64,
        y_measured: (f64, f64),
        truth: Option<[f64; 4]>,
        hold: Option<(f64, f64)>,
        rotor_speeds: Option<(f64, f64)>,
    ) -> PyResult<(f64, f64)> {
        let truth = match (self.needs_truth, truth) {
            (true, Some(x)) => Vec4::from(x),
            (false, None) => Vec4::zeros(),
            (true, None) => {
                return Err(heli_error(
                    "this configuration uses oracle signals (some observer/controller source is \"truth\"): \
                     step() needs truth=(theta, psi, theta_dot, psi_dot)"
                        .into(),
                ))
            }
            (false, Some(_)) => {
                return Err(heli_error("this configuration uses no oracle signal: pass no truth to step()".into()))
            }
        };
        let y = Vec2::new(y_measured.0, y_measured.1);
        let w = rotor_speeds.map_or(Vec2::repeat(f64::NAN), |(a, b)| Vec2::new(a, b));
        let held = hold.map(|(u1, u2)| Vec2::new(u1, u2));
        let result = with_ctl!(&mut self.inner, c => c.step_sensed(t, &y, &truth, &w, held.as_ref()));
        match result {
            Ok(out) => Ok((out.u[0], out.u[1])),
            Err(StepError::TimeNotIncreasing(prev, now)) => {
                Err(heli_error(format!("t must increase: got t = {now} after t = {prev}")))
            }
            Err(StepError::NonFiniteInput) => Err(heli_error(format!(
                "non-finite input to step(): t = {t}, y_measured = {y_measured:?}, hold = {hold:?}, \
                 rotor_speeds = {rotor_speeds:?}"
            ))),
            Err(StepError::NonFiniteOutput) => Err(diverged_error(format!("the controller diverged at t = {t}"))),
        }
    }

    /// The bound of the scenario's `[simulation]` (divergence limit, command
    /// limit, physical envelope) that the reading `(theta, psi, theta_dot,
    /// psi_dot)` and the command `u` at time t break, as
    /// `(field, value, bound)`; None inside every bound. The real-time loop
    /// stops on it.
    fn divergence(&self, t: f64, reading: [f64; 4], u: (f64, f64)) -> Option<(&'static str, f64, f64)> {
        let (x, u) = (Vec4::from(reading), Vec2::new(u.0, u.1));
        with_ctl!(&self.inner, c => c.divergence(t, &x, &u)).map(|d| (d.reason.field(), d.value, d.bound))
    }

    /// The scenario's sensor gain at t (18): (1, 1) up to Tf, `fault.lam` after.
    fn fault_gain(&self, t: f64) -> (f64, f64) {
        let g = with_ctl!(&self.inner, c => c.fault_gain(t));
        (g[0], g[1])
    }

    /// The desired trajectory x_d at t (rad).
    fn reference(&self, t: f64) -> (f64, f64) {
        let xd = with_ctl!(&self.inner, c => c.reference(t));
        (xd[0], xd[1])
    }

    /// O(sat(u)) with the scenario's saturation and dead zone (8), V.
    fn actuate(&self, u: (f64, f64)) -> (f64, f64) {
        let v = with_ctl!(&self.inner, c => c.actuate(&Vec2::new(u.0, u.1)));
        (v[0], v[1])
    }

    /// Start again from the initial state at the next step.
    fn reset(&mut self) {
        with_ctl!(&mut self.inner, c => c.reset())
    }

    /// The observer and adaptive estimates now, and the baselines' integral
    /// and rate-filter states (docs/baselines.md).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        with_ctl!(&self.inner, c => {
            let s = c.state();
            d.set_item("x_hat", s.x_hat.as_slice().to_vec())?;
            d.set_item("h_hat", c.h_hat())?;
            d.set_item("lambda_hat", c.lambda_hat())?;
            let per_channel = c.lambda_hat_channels();
            d.set_item("lambda_hat_channels", vec![per_channel[0], per_channel[1]])?;
            d.set_item("zeta_hat", s.zeta_hat)?;
            d.set_item("omega_f", s.omega_f)?;
            d.set_item("integral", s.integral.as_slice().to_vec())?;
            d.set_item("rate_filter", s.rate_filter.as_slice().to_vec())?;
        });
        Ok(d)
    }
}
