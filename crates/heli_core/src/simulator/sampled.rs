//! The controller as a real-time loop runs it: evaluated once per sample on
//! the measurement, its state advanced by forward Euler over the interval that
//! actually elapsed. The simulator's sampled mode uses this same type.

use crate::control::controller::{ControlOutput, Controller, Inputs};
use crate::control::state::ControllerState;
use crate::error::ConfigError;
use crate::integrate::ode::OdeState;
use crate::linalg::{Vec2, Vec4};
use crate::model::actuator::Actuator;
use crate::model::reference::Reference;
use crate::model::signals::Fault;
use crate::scenario::config::{Scenario, ScenarioRef};
use crate::scenario::simulation::SimulationConfig;
use crate::simulator::divergence::{self, Divergence};

#[derive(Debug, Clone)]
pub struct SampledController<const N: usize> {
    controller: Controller<N>,
    /// The scenario's fault, for the true rate `lam(t) x2` of y_f that the
    /// option `controller.yf_dot = "truth"` reads.
    fault: Fault,
    /// The bounds beyond which a run has diverged, and x_d for the yaw error.
    simulation: SimulationConfig,
    reference: Reference,
    /// The scenario's saturation and dead zone (8), for a loop that injects them.
    actuator: Actuator,
    state: ControllerState<N>,
    /// Derivative at the previous sample, applied over the next interval.
    rate: ControllerState<N>,
    t_prev: Option<f64>,
}

/// Why a sample was refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepError {
    /// Time did not increase: (previous, given).
    TimeNotIncreasing(f64, f64),
    /// A measurement or the truth was NaN or infinite.
    NonFiniteInput,
    /// The command came out NaN or infinite (the controller state diverged).
    NonFiniteOutput,
}

impl<const N: usize> SampledController<N> {
    /// The real-time controller of a scenario for a build of N nodes; a plain
    /// `&Scenario` is validated first, a `&ValidScenario` trusted ([`ScenarioRef`]).
    pub fn new<'a>(sc: impl ScenarioRef<'a>) -> Result<Self, ConfigError> {
        Self::build(sc.checked()?)
    }

    /// [`Self::new`] for a scenario that has passed [`Scenario::validate`].
    pub(crate) fn build(sc: &Scenario) -> Result<Self, ConfigError> {
        let controller = Controller::new(sc.controller_setup())?;
        Ok(Self {
            controller,
            fault: sc.fault,
            simulation: sc.simulation,
            reference: sc.reference,
            actuator: Actuator { saturation: sc.saturation, dead_zone: sc.dead_zone },
            state: ControllerState::zeros(),
            rate: ControllerState::zeros(),
            t_prev: None,
        })
    }

    pub fn needs_truth(&self) -> bool {
        self.controller.needs_truth()
    }

    pub fn state(&self) -> &ControllerState<N> {
        &self.state
    }

    /// lambda_hat as the controller uses it (projected for the regressor law).
    pub fn lambda_hat(&self) -> f64 {
        self.controller.lambda_hat(&self.state)
    }

    /// h_hat as the controller uses it (projected for the regressor law).
    pub fn h_hat(&self) -> f64 {
        self.controller.h_hat(&self.state)
    }

    /// See [`Controller::oracle_signals`].
    pub fn oracle_signals(&self) -> impl Iterator<Item = (&'static str, bool)> + '_ {
        self.controller.oracle_signals()
    }

    /// The first bound of `simulation` (divergence limit, command limit,
    /// physical envelope) that the state `x` (a real-time loop's reading) and
    /// the command `u` at time t break, as in the simulator.
    pub fn divergence(&self, t: f64, x: &Vec4, u: &Vec2) -> Option<Divergence> {
        divergence::check(&self.simulation, x, &self.reference.eval(t).xd, u)
    }

    /// See [`Controller::set_diagnostics`].
    pub fn set_diagnostics(&mut self, on: bool) {
        self.controller.set_diagnostics(on);
    }

    /// The scenario's sensor gain at t, (18): 1 up to Tf, `lam` after.
    pub fn fault_gain(&self, t: f64) -> Vec2 {
        self.fault.gain(t)
    }

    /// x_d at t.
    pub fn reference(&self, t: f64) -> Vec2 {
        self.reference.eval(t).xd
    }

    /// O(sat(u)): the scenario's saturation, then its dead zone (8).
    pub fn actuate(&self, u: &Vec2) -> Vec2 {
        self.actuator.apply(u)
    }

    /// Forget the history: the next step starts from the initial state.
    pub fn reset(&mut self) {
        self.t_prev = None;
    }

    /// One sample: advance the state over `t - t_prev` with the previous rate
    /// (forward Euler), then evaluate the control at `t` on the measurement
    /// `y_f` and, for oracle signals, the true state.
    pub fn step(&mut self, t: f64, y_f: &Vec2, truth: &Vec4) -> Result<ControlOutput, StepError> {
        self.step_with(t, y_f, truth, None)
    }

    /// A sample at which the plant still has the command `u` (crossing a
    /// stall): the state advances as in [`Self::step`], and the next interval's
    /// rate is evaluated under `u`, which is returned.
    pub fn step_held(&mut self, t: f64, y_f: &Vec2, truth: &Vec4, u: &Vec2) -> Result<ControlOutput, StepError> {
        if !u.iter().all(|v| v.is_finite()) {
            return Err(StepError::NonFiniteInput);
        }
        self.step_with(t, y_f, truth, Some(u))
    }

    fn step_with(&mut self, t: f64, y_f: &Vec2, truth: &Vec4, held: Option<&Vec2>) -> Result<ControlOutput, StepError> {
        if !(t.is_finite() && y_f.iter().all(|v| v.is_finite()) && truth.iter().all(|v| v.is_finite())) {
            return Err(StepError::NonFiniteInput);
        }
        match self.t_prev {
            None => self.state = self.controller.initial_state(t, y_f, truth),
            Some(t_prev) if t > t_prev => self.state.add_scaled(t - t_prev, &self.rate),
            Some(t_prev) => return Err(StepError::TimeNotIncreasing(t_prev, t)),
        }
        self.t_prev = Some(t);
        // The true rate of y_f = lam(t) y: the gain the loop applied at t.
        let y_f_rate = self.fault.gain(t).component_mul(&Vec2::new(truth[2], truth[3]));
        let inputs = Inputs { y_f: *y_f, y_f_rate, truth: *truth };
        let out = self.controller.evaluate_with(t, &self.state, &inputs, held, &mut self.rate);
        if out.u.iter().all(|v| v.is_finite()) {
            Ok(out)
        } else {
            Err(StepError::NonFiniteOutput)
        }
    }
}
