//! `Controller`: the observer and controller for a real-time loop, one
//! `step(t, y_measured, truth=None, hold=None, rotor_speeds=None) -> (u1, u2)`
//! per sample.

use heli_core::simulator::sampled::{SampledController, StepError};
use heli_core::{Scenario, Vec2, Vec4};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{finite, finite_time, maybe_numbers, number, numbers};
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
    ///
    /// Every vector is a tuple, list or 1-D array of numbers (bools are a
    /// TypeError); a non-finite `t`, `y_measured` or `hold` is a HeliError.
    fn step(
        &mut self,
        t: &Bound<'_, PyAny>,
        y_measured: &Bound<'_, PyAny>,
        truth: Option<&Bound<'_, PyAny>>,
        hold: Option<&Bound<'_, PyAny>>,
        rotor_speeds: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<(f64, f64)> {
        let t = number("Controller.step: t", t)?;
        let y_measured: [f64; 2] = numbers("Controller.step: y_measured", y_measured)?;
        let truth: Option<[f64; 4]> = maybe_numbers("Controller.step: truth", truth)?;
        let hold: Option<[f64; 2]> = maybe_numbers("Controller.step: hold", hold)?;
        let rotor_speeds: Option<[f64; 2]> = maybe_numbers("Controller.step: rotor_speeds", rotor_speeds)?;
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
        let y = Vec2::from(y_measured);
        let w = rotor_speeds.map_or(Vec2::repeat(f64::NAN), Vec2::from);
        let held = hold.map(Vec2::from);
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
    /// A non-finite `t` is a HeliError; a non-finite reading breaks the
    /// divergence limit.
    fn divergence(
        &self,
        t: &Bound<'_, PyAny>,
        reading: &Bound<'_, PyAny>,
        u: &Bound<'_, PyAny>,
    ) -> PyResult<Option<(&'static str, f64, f64)>> {
        let t = finite_time("Controller.divergence", t)?;
        let x = Vec4::from(numbers::<4>("Controller.divergence: reading", reading)?);
        let u = Vec2::from(numbers::<2>("Controller.divergence: u", u)?);
        Ok(with_ctl!(&self.inner, c => c.divergence(t, &x, &u)).map(|d| (d.reason.field(), d.value, d.bound)))
    }

    /// The scenario's sensor gain at t (18): (1, 1) up to Tf, `fault.lam` after.
    fn fault_gain(&self, t: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let t = finite_time("Controller.fault_gain", t)?;
        let g = with_ctl!(&self.inner, c => c.fault_gain(t));
        Ok((g[0], g[1]))
    }

    /// The desired trajectory x_d at t (rad); a non-finite t is a HeliError.
    fn reference(&self, t: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let t = finite_time("Controller.reference", t)?;
        let xd = with_ctl!(&self.inner, c => c.reference(t));
        Ok((xd[0], xd[1]))
    }

    /// O(sat(u)) with the scenario's saturation and dead zone (8), V; a
    /// non-finite command is a HeliError (never 0 V or a clamp).
    fn actuate(&self, u: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let u = finite("Controller.actuate: u", numbers::<2>("Controller.actuate: u", u)?)?;
        let v = with_ctl!(&self.inner, c => c.actuate(&Vec2::from(u)));
        Ok((v[0], v[1]))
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
