//! The controller as a real-time loop runs it: evaluated once per sample on
//! the measurement, its state advanced by forward Euler over the interval that
//! actually elapsed; or, for the lag-aware kinds (`controller.kind = "ftc"`,
//! `"ftlqr"`), a sampled design stepped once per sample
//! ([`crate::control::ftc::lag_aware`]). The simulator's sampled mode uses
//! this same type.

use crate::control::controller::{ControlOutput, Controller, Inputs};
use crate::control::ftc::lag_aware::LagAware;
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
    /// The lag-aware controller of those kinds (then `controller` is unused,
    /// and `state` mirrors its estimates).
    lag_aware: Option<LagAware>,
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
            lag_aware: sc.controller.kind.is_lag_aware().then(|| LagAware::new(sc.lag_aware_setup())),
        })
    }

    pub fn needs_truth(&self) -> bool {
        self.controller.needs_truth()
    }

    pub fn state(&self) -> &ControllerState<N> {
        &self.state
    }

    /// lambda_hat as the controller uses it (projected for the regressor
    /// law; the mean of the channels' for a lag-aware controller).
    pub fn lambda_hat(&self) -> f64 {
        match &self.lag_aware {
            Some(l) => 0.5 * (l.lambda()[0] + l.lambda()[1]),
            None => self.controller.lambda_hat(&self.state),
        }
    }

    /// lambda_hat per channel (both the same but for a lag-aware controller's
    /// per-channel estimate).
    pub fn lambda_hat_channels(&self) -> Vec2 {
        self.lag_aware.as_ref().map_or_else(|| Vec2::repeat(self.lambda_hat()), LagAware::lambda)
    }

    /// h_hat as the controller uses it (projected for the regressor law).
    pub fn h_hat(&self) -> f64 {
        match &self.lag_aware {
            Some(_) => 1.0 / self.lambda_hat(),
            None => self.controller.h_hat(&self.state),
        }
    }

    /// The lag-aware controller, for those kinds.
    pub fn lag_aware(&self) -> Option<&LagAware> {
        self.lag_aware.as_ref()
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
        self.step_sensed(t, y_f, truth, &Vec2::repeat(f64::NAN), None)
    }

    /// A sample at which the plant still has the command `u` (crossing a
    /// stall): the state advances as in [`Self::step`], and the next interval's
    /// rate is evaluated under `u`, which is returned.
    pub fn step_held(&mut self, t: f64, y_f: &Vec2, truth: &Vec4, u: &Vec2) -> Result<ControlOutput, StepError> {
        self.step_sensed(t, y_f, truth, &Vec2::repeat(f64::NAN), Some(u))
    }

    /// [`Self::step`] (or, with `held`, [`Self::step_held`]) with the rotor
    /// speeds (rad/s) of the tachometers, which the lag-aware controllers
    /// read (NaN where there are none: they estimate them from the model).
    pub fn step_sensed(
        &mut self,
        t: f64,
        y_f: &Vec2,
        truth: &Vec4,
        rotor_speed: &Vec2,
        held: Option<&Vec2>,
    ) -> Result<ControlOutput, StepError> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if held.is_some_and(|u| !finite(u.as_slice())) || rotor_speed.iter().any(|v| v.is_infinite()) {
            return Err(StepError::NonFiniteInput);
        }
        if !(t.is_finite() && finite(y_f.as_slice()) && finite(truth.as_slice())) {
            return Err(StepError::NonFiniteInput);
        }
        let interval = match self.t_prev {
            None => None,
            Some(t_prev) if t > t_prev => Some(t - t_prev),
            Some(t_prev) => return Err(StepError::TimeNotIncreasing(t_prev, t)),
        };
        self.t_prev = Some(t);
        let out = match &mut self.lag_aware {
            Some(l) => {
                if interval.is_none() {
                    l.reset();
                }
                let out = l.step(t, y_f, rotor_speed, held);
                (self.state.x_hat, self.state.integral) = (l.x_hat(), l.integral());
                self.state.h_hat = 2.0 / (l.lambda()[0] + l.lambda()[1]);
                out
            }
            None => self.evaluate_continuous_design(t, interval, y_f, truth, rotor_speed, held),
        };
        if out.u.iter().all(|v| v.is_finite()) {
            Ok(out)
        } else {
            Err(StepError::NonFiniteOutput)
        }
    }

    /// The observer-based controllers and the baselines: the state advanced
    /// over the interval since the last sample by forward Euler (started at
    /// the first), then evaluated.
    fn evaluate_continuous_design(
        &mut self,
        t: f64,
        interval: Option<f64>,
        y_f: &Vec2,
        truth: &Vec4,
        rotor_speed: &Vec2,
        held: Option<&Vec2>,
    ) -> ControlOutput {
        match interval {
            None => self.state = self.controller.initial_state(t, y_f, truth),
            Some(h) => self.state.add_scaled(h, &self.rate),
        }
        // The true rate of y_f = lam(t) y: the gain the loop applied at t.
        let y_f_rate = self.fault.gain(t).component_mul(&Vec2::new(truth[2], truth[3]));
        let inputs = Inputs { y_f: *y_f, y_f_rate, truth: *truth, rotor_speed: *rotor_speed };
        self.controller.evaluate_with(t, &self.state, &inputs, held, &mut self.rate)
    }
}
