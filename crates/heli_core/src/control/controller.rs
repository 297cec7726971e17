//! One evaluation of the observer-based controller: from (t, y_f, truth) and
//! its state to the command u and the state's derivative, following the
//! numbered steps of `docs/model.md` ("One evaluation of the controller").
//! [`Controller::evaluate_with`] runs them in order; the steps live in
//! - `observer_side.rs`: the observer and the fault estimate, steps 2-4
//!   (22)-(27), 8-9 (22)-(23) and the laws of step 13 (33)-(35);
//! - `backstepping.rs`: z1, alpha1, z2 (43)-(48) (steps 5-6), gamma (51),
//!   (53)/(66) (steps 7, 11), alpha1' and the control (55)/(65) (steps 10-12)
//!   and the controller's laws (56)-(57), (67) of step 13;
//! - `diagnostics.rs`: the networks' terms for `docs/networks.md`;
//! - `baseline_law.rs`: the whole evaluation of the baselines `lqr` and `pid`
//!   (`docs/baselines.md`).
//!
//! A controller is built from the sections it reads, as a validated scenario
//! hands them over ([`ControllerSetup`]).

mod backstepping;
mod baseline_law;
mod diagnostics;
mod observer_side;

use nalgebra::{SMatrix, SVector, Vector4};

pub use crate::control::network_terms::NetworkTerms;

use crate::control::baseline_design::{BaselineConfig, Gain, RateSource};
use crate::control::control_law::{
    Alpha1Dot, ControllerConfig, ControllerKind, NetworkInput, VelocityError, YfRate, Z1Dot, Z1Source,
};
use crate::control::estimator::{EstimatorConfig, FaultLaw};
use crate::control::excitation::ExcitationConfig;
use crate::control::observer::{DeadZoneSignal, ObserverConfig, ObserverVelocityError, PositionError};
use crate::control::rbf::{Rbf, RbfConfig};
use crate::control::state::ControllerState;
use crate::error::ConfigError;
use crate::linalg::{Mat2, Vec2, Vec4};
use crate::model::actuator::{Actuator, DeadZone, Saturation, Trace};
use crate::model::plant::{PlantParams, PlantTerms};
use crate::model::reference::{RefSample, Reference};

/// The observer, the controller of `controller.kind` and their networks.
#[derive(Debug, Clone)]
pub struct Controller<const N: usize> {
    model: PlantParams,
    actuator: Actuator,
    /// Saturation and `[model_dead_zone]`: O_nom(sat(u)) for `dead_zone_signal = "nominal"`.
    nominal_actuator: Actuator,
    /// The model's degree-1 terms (d, k), for the regressor estimator.
    linear: (Vec2, Vec2),
    obs: ObserverConfig,
    estimator: EstimatorConfig,
    ctrl: ControllerConfig,
    reference: Reference,
    /// The baselines' options, their gain K and anti-windup map `k_b K_I^-1`.
    baseline: BaselineConfig,
    /// The identification experiment's voltages (`controller.kind = "excitation"`).
    excitation: ExcitationConfig,
    gain: Gain,
    antiwindup: Mat2,
    net_obs: Rbf<N, 4>,
    net_ctrl: Rbf<N, 8>,
    /// S(x_hat) of (26) and S(X) of (51): scratch, overwritten each evaluation.
    s_obs: SVector<f64, N>,
    s_ctrl: SVector<f64, N>,
    /// Compute [`NetworkTerms`] (a maximum over each network's nodes and one
    /// more control (55)): only for the samples the metrics see, not in every
    /// RK4 stage.
    diagnostics: bool,
    /// Compute the weights' rates (34)-(35), (57) into the derivative: off
    /// only for an evaluation whose derivative nobody reads.
    weight_rates: bool,
    /// The pieces of the actuator calls (the dead zone (8) and saturation) of
    /// the last evaluation, held over an integration step by the simulator.
    trace: Trace,
    /// The last reference sample and its instant: an RK4 step's two middle
    /// stages share theirs, and its last is the next step's first.
    last_reference: (f64, RefSample),
}

/// The sections of one validated scenario that a controller reads, lent by
/// the scenario (`controller_setup`) and never put together by hand, so that
/// a controller is built only from sections that passed their rules
/// together (the networks' centres, the baselines' gains).
#[derive(Debug, Clone, Copy)]
pub struct ControllerSetup<'a> {
    pub(crate) model: &'a PlantParams,
    pub(crate) saturation: Saturation,
    pub(crate) dead_zone: DeadZone,
    pub(crate) model_dead_zone: DeadZone,
    pub(crate) rbf: &'a RbfConfig,
    pub(crate) observer: &'a ObserverConfig,
    pub(crate) estimator: &'a EstimatorConfig,
    pub(crate) controller: &'a ControllerConfig,
    pub(crate) reference: &'a Reference,
    pub(crate) baseline: &'a BaselineConfig,
    pub(crate) excitation: &'a ExcitationConfig,
}

/// What the controller is given at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    /// The (faulty) measurement y_f of (21).
    pub y_f: Vec2,
    /// Its true rate `lam(t) x2`, for `controller.yf_dot = "truth"` (oracle).
    pub y_f_rate: Vec2,
    /// The true state, for the options that read it (oracle signals).
    pub truth: Vec4,
    /// The rotor speeds (rad/s) the tachometers give ([`crate::model::rotor::RotorConfig::speed`]),
    /// read by the lag-aware controllers; NaN where a loop has none.
    pub rotor_speed: Vec2,
}

/// What an evaluation produces besides the derivative.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlOutput {
    /// The command u of (55) / (65), before saturation and dead zone.
    pub u: Vec2,
    pub z1: Vec2,
    pub z2: Vec2,
    pub alpha1: Vec2,
    /// alpha1' as gamma uses it (the command filter's rate for `alpha1_dot = "filter"`).
    pub alpha1_dot: Vec2,
    pub gamma: Vec2,
    pub networks: NetworkTerms,
}

/// The options that select a signal no sensor gives ("oracle" signals),
/// each with whether it reads the true state (the dead zone's true output
/// needs only u, but its parameters are unknown to the paper's designer).
/// Options the run does not use are left out. A scenario is in measured form
/// when this is empty (`docs/measured-signals.md` §1). The baselines read
/// none, but for the observer's dead-zone signal with `baseline.rate = "observer"`.
pub fn oracle_signals(
    o: &ObserverConfig,
    c: &ControllerConfig,
    e: &EstimatorConfig,
    b: &BaselineConfig,
) -> impl Iterator<Item = (&'static str, bool)> {
    let ours = c.kind.is_paper_scheme();
    let observer = ours || (c.kind.is_baseline() && b.rate == RateSource::Observer);
    let paper_law = ours && e.law == FaultLaw::Paper && c.kind != ControllerKind::NoFaultCompensation;
    let reads_yf_rate = ours
        && c.alpha1_dot == Alpha1Dot::Analytic
        && c.z1_dot == Z1Dot::Consistent
        && c.z1 == Z1Source::HhatYf
        && c.yf_dot == YfRate::Truth;
    [
        ("observer.e_pos", paper_law && o.e_pos == PositionError::Truth, true),
        ("observer.e_vel", ours && o.e_vel == ObserverVelocityError::Truth, true),
        ("observer.dead_zone_signal", observer && o.dead_zone_signal == DeadZoneSignal::Truth, false),
        ("controller.z1", ours && c.z1 == Z1Source::Truth, true),
        ("controller.e5", ours && c.e5 == VelocityError::Truth, true),
        (
            "controller.network_input",
            ours && c.network_input == NetworkInput::Truth && c.kind != ControllerKind::Comparison,
            true,
        ),
        ("controller.yf_dot", reads_yf_rate, true),
    ]
    .into_iter()
    .filter(|&(_, used, _)| used)
    .map(|(name, _, truth_state)| (name, truth_state))
}

#[inline]
fn top(v: &Vec4) -> Vec2 {
    Vec2::new(v[0], v[1])
}

#[inline]
fn bottom(v: &Vec4) -> Vec2 {
    Vec2::new(v[2], v[3])
}

/// The observer's terms of one evaluation, (22)-(27); none depends on u.
#[derive(Debug, Clone, Copy)]
struct ObserverTerms {
    h_hat: f64,
    /// The output injection error `nu = h_hat y_f - x_hat1`.
    nu: Vec2,
    /// e1, e2 and e3, e4 as (33)-(35) read them.
    e_pos: Vec2,
    e_vel: Vec2,
    /// W^T S(x_hat) of (26).
    delta_a_hat: Vec2,
    model: PlantTerms,
    /// `A(x_hat) + P2 nu + W^T S(x_hat)`: the part of x_hat2' (23) free of u.
    acc_free: Vec2,
}

/// z1 (43), z2 (44), alpha1 (48), e5 as the controller uses it, and the
/// controller's position x1_c (z1 = x1_c - x_d).
#[derive(Debug, Clone, Copy)]
struct VirtualControl {
    z1: Vec2,
    z2: Vec2,
    alpha1: Vec2,
    e5: Vec2,
}

impl<const N: usize> Controller<N> {
    /// The controller of a validated scenario's sections for a build of N
    /// nodes (`rbf.nodes` must be N).
    pub fn new(setup: ControllerSetup<'_>) -> Result<Self, ConfigError> {
        let ControllerSetup { model, saturation, dead_zone, model_dead_zone, rbf, .. } = setup;
        if rbf.nodes != N {
            return Err(ConfigError::new("rbf.nodes", rbf.nodes, &format!("must be {N} for this build")));
        }
        let (kind, baseline) = (setup.controller.kind, setup.baseline);
        let gain = baseline.gain(kind, model);
        // Valid for rbf.nodes = N nodes on 4 and 8 inputs, as checked.
        Ok(Self {
            model: *model,
            actuator: Actuator { saturation, dead_zone },
            nominal_actuator: Actuator { saturation, dead_zone: model_dead_zone },
            linear: model.linear_part(),
            obs: *setup.observer,
            estimator: *setup.estimator,
            ctrl: *setup.controller,
            reference: *setup.reference,
            baseline: *baseline,
            excitation: *setup.excitation,
            gain,
            antiwindup: baseline.antiwindup_map(&gain),
            net_obs: Rbf::from_valid_config(&rbf.observer, rbf.exp),
            net_ctrl: Rbf::from_valid_config(&rbf.controller, rbf.exp),
            s_obs: SVector::zeros(),
            s_ctrl: SVector::zeros(),
            diagnostics: false,
            weight_rates: true,
            trace: Trace::default(),
            last_reference: (f64::NAN, RefSample::default()),
        })
    }

    /// Whether the next evaluations fill [`ControlOutput::networks`] (NaN
    /// otherwise).
    pub fn set_diagnostics(&mut self, on: bool) {
        self.diagnostics = on;
    }

    /// Whether the next evaluations write the weights' rates (34)-(35), (57)
    /// into the derivative (on by default). Off, the derivative's weight
    /// parts are left as they were: for evaluations whose derivative nobody
    /// reads (the adaptive pair's samples), which then form W^T S alone.
    pub fn set_weight_rates(&mut self, on: bool) {
        self.weight_rates = on;
    }

    /// What reaches the plant, O(sat(u)) with the true dead zone, through the
    /// same [`Trace`] as the observer's calls.
    #[inline]
    pub fn plant_input(&self, u: &Vec2) -> Vec2 {
        self.trace.apply(&self.actuator, u)
    }

    /// The actuator calls' pieces (`docs/model.md`, "Integration events").
    pub fn trace(&self) -> &Trace {
        &self.trace
    }

    /// True when some signal comes from the true state.
    pub fn needs_truth(&self) -> bool {
        self.oracle_signals().any(|(_, truth_state)| truth_state)
    }

    /// See [`oracle_signals`].
    pub fn oracle_signals(&self) -> impl Iterator<Item = (&'static str, bool)> {
        oracle_signals(&self.obs, &self.ctrl, &self.estimator, &self.baseline)
    }

    /// x_d and its derivatives at t (1), evaluated once per instant.
    #[inline]
    fn reference_at(&mut self, t: f64) -> RefSample {
        if self.last_reference.0 != t {
            self.last_reference = (t, self.reference.eval(t));
        }
        self.last_reference.1
    }

    /// lambda_hat = 1 / h_hat as the controller uses it.
    pub fn lambda_hat(&self, c: &ControllerState<N>) -> f64 {
        1.0 / self.h_hat(c)
    }

    /// h_hat as the controller uses it (projected for the regressor law).
    pub fn h_hat(&self, c: &ControllerState<N>) -> f64 {
        self.h_used(c.h_hat)
    }

    /// The initial state; `alpha1_f` starts at alpha1(t0) so the command
    /// filter begins at rest.
    pub fn initial_state(&self, t0: f64, y_f: &Vec2, truth: &Vec4) -> ControllerState<N> {
        let mut c = ControllerState::zeros();
        c.x_hat = Vector4::from(self.obs.x_hat0);
        c.h_hat = self.obs.h0;
        c.zeta_hat = self.ctrl.zeta0;
        c.omega_f = self.ctrl.omega0;
        (c.filt_y, c.filt_phi) = self.estimator.initial_filters(y_f, &self.linear.1, self.obs.h0);
        c.alpha1_f = self.virtual_control(&self.reference.eval(t0), &c, y_f, truth).alpha1;
        self.baseline_initial(y_f, &mut c);
        c
    }

    /// Evaluate at time t; writes the state derivative into `dc`.
    #[inline]
    pub fn evaluate(
        &mut self,
        t: f64,
        c: &ControllerState<N>,
        inp: &Inputs,
        dc: &mut ControllerState<N>,
    ) -> ControlOutput {
        self.evaluate_with(t, c, inp, None, dc)
    }

    /// [`Self::evaluate`], or, with `held = Some(u)`, the state derivative
    /// under a command u that is already applied (a real-time loop crossing a
    /// stall, when the plant kept the last command): the laws see u instead of
    /// a new control, and u is returned.
    pub fn evaluate_with(
        &mut self,
        t: f64,
        c: &ControllerState<N>,
        inp: &Inputs,
        held: Option<&Vec2>,
        dc: &mut ControllerState<N>,
    ) -> ControlOutput {
        if self.ctrl.kind.is_baseline() {
            return self.evaluate_baseline(t, c, inp, held, dc);
        }
        if self.ctrl.kind == ControllerKind::Excitation {
            return self.evaluate_excitation(t, held, dc);
        }
        if self.ctrl.kind.is_lag_aware() {
            // Sampled designs, stepped by `crate::control::ftc::lag_aware`
            // (the simulator's sampled mode refuses no sample of them; the
            // continuous modes refuse the kinds): here they hold u.
            return self.evaluate_held(t, held, dc);
        }
        // The numbered steps of docs/model.md, "One evaluation of the controller".
        let xd = self.reference_at(t); // 1
        let ot = self.observer_terms(c, inp, dc); // 2-4, with 13's W'
        let h_raw_dot = self.fault_rate(c, inp, &ot); // 13's h_hat', which 10 reads
        let vc = self.virtual_control(&xd, c, &inp.y_f, &inp.truth); // 5-6
        let (gamma_base, net) = self.gamma_base(c, inp, &ot, &vc, dc); // 7, 11, with 13's W3'
        let rate_free = self.alpha1_rate_free(&xd, c, inp, &ot, &vc, h_raw_dot); // 10
        let (u, alpha1_dot, gamma) = self.control_with_alpha1(c, inp, &ot, &vc, gamma_base, rate_free, held); // 8, 10-12
        let observer_rate = self.observer_rates(c, inp, &ot, &u, h_raw_dot, dc); // 9, 13
        self.controller_rates(c, &vc, &gamma, dc); // 13
        let networks = if self.diagnostics {
            self.network_terms(c, &ot, &vc, observer_rate, &gamma, &net)
        } else {
            NetworkTerms::unmeasured()
        };
        ControlOutput { u, z1: vc.z1, z2: vc.z2, alpha1: vc.alpha1, alpha1_dot, gamma, networks }
    }
}

/// `W^T S` alone ((26), (51)): the bits of the pass that forms the rates
/// with it, for an evaluation without them (`set_weight_rates(false)`).
#[inline]
fn network_output<const N: usize>(s: &SVector<f64, N>, w: &SMatrix<f64, N, 2>) -> Vec2 {
    let s: &[f64; N] = s.as_slice().try_into().expect("N nodes");
    Vec2::from(crate::integrate::kernels::dot_columns(s, w.as_slice()))
}
