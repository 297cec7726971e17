//! One evaluation of the observer-based controller: from (t, y_f, truth) and
//! its state to the command u and the state's derivative. The steps are the
//! numbered steps of `docs/model.md` ("One evaluation of the controller"),
//! one function each: [`Controller::observer_terms`] (22)-(27),
//! [`Controller::fault_rate`] (33), [`Controller::virtual_control`] (43)-(48),
//! [`Controller::gamma_base`] (53)/(66) without alpha1',
//! [`Controller::alpha1_rate_free`] and [`Controller::control_with_alpha1`]
//! (alpha1' and (55)), [`Controller::state_rates`] (33)-(35), (56)-(57), (67).

use nalgebra::{SVector, Vector4};

use crate::actuator::{Actuator, Trace};
use crate::config::*;
use crate::error::ConfigError;
use crate::plant::PlantTerms;
use crate::rbf::Rbf;
use crate::signals::RefSample;
use crate::state::ControllerState;
use crate::{Mat2, Vec2, Vec4};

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
    net_obs: Rbf<N, 4>,
    net_ctrl: Rbf<N, 8>,
    /// S(x_hat) of (26) and S(X) of (51): scratch, overwritten each evaluation.
    s_obs: SVector<f64, N>,
    s_ctrl: SVector<f64, N>,
    /// Compute [`NetworkTerms`] (a maximum over each network's nodes and one
    /// more control (55)): only for the samples the metrics see, not in every
    /// RK4 stage.
    diagnostics: bool,
    /// The pieces of the actuator calls (the dead zone (8) and saturation) of
    /// the last evaluation, held over an integration step by the simulator.
    trace: Trace,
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
}

/// The networks' terms at one evaluation, for the activity diagnostics of
/// `docs/networks.md`. NaN where the controller has no such network, or
/// where they were not asked for ([`Controller::set_diagnostics`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NetworkTerms {
    /// W^T S(x_hat) of (26), and x_hat2' of (23), the quantity it enters.
    pub observer_term: Vec2,
    pub observer_rate: Vec2,
    /// max_i S_i(x_hat).
    pub observer_peak: f64,
    /// The command of (55) with W3^T S(X) taken out of gamma (53).
    pub u_without_controller_net: Vec2,
    /// max_i S_i(X).
    pub controller_peak: f64,
}

impl NetworkTerms {
    /// Not computed for this evaluation.
    pub fn unmeasured() -> Self {
        let nan2 = Vec2::repeat(f64::NAN);
        Self {
            observer_term: nan2,
            observer_rate: nan2,
            observer_peak: f64::NAN,
            u_without_controller_net: nan2,
            controller_peak: f64::NAN,
        }
    }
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
/// when this is empty (`docs/measured-signals.md` §1).
pub fn oracle_signals(
    o: &ObserverConfig,
    c: &ControllerConfig,
    e: &EstimatorConfig,
) -> impl Iterator<Item = (&'static str, bool)> {
    let paper_law = e.law == FaultLaw::Paper && c.kind != ControllerKind::NoFaultCompensation;
    let reads_yf_rate = c.alpha1_dot == Alpha1Dot::Analytic
        && c.z1_dot == Z1Dot::Consistent
        && c.z1 == Z1Source::HhatYf
        && c.yf_dot == YfRate::Truth;
    [
        ("observer.e_pos", paper_law && o.e_pos == PositionError::Truth, true),
        ("observer.e_vel", o.e_vel == ObserverVelocityError::Truth, true),
        ("observer.dead_zone_signal", o.dead_zone_signal == DeadZoneSignal::Truth, false),
        ("controller.z1", c.z1 == Z1Source::Truth, true),
        ("controller.e5", c.e5 == VelocityError::Truth, true),
        (
            "controller.network_input",
            c.network_input == NetworkInput::Truth && c.kind != ControllerKind::Comparison,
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
    pub fn new(sc: &Scenario) -> Result<Self, ConfigError> {
        sc.validate()?;
        if sc.rbf.nodes != N {
            return Err(ConfigError::new("rbf.nodes", sc.rbf.nodes, &format!("must be {N} for this build")));
        }
        Ok(Self {
            model: sc.model,
            actuator: Actuator { saturation: sc.saturation, dead_zone: sc.dead_zone },
            nominal_actuator: Actuator { saturation: sc.saturation, dead_zone: sc.model_dead_zone },
            linear: sc.model.linear_part(),
            obs: sc.observer,
            estimator: sc.estimator,
            ctrl: sc.controller,
            reference: sc.reference,
            net_obs: Rbf::from_config(&sc.rbf.observer, sc.rbf.exp, "rbf.observer")?,
            net_ctrl: Rbf::from_config(&sc.rbf.controller, sc.rbf.exp, "rbf.controller")?,
            s_obs: SVector::zeros(),
            s_ctrl: SVector::zeros(),
            diagnostics: false,
            trace: Trace::default(),
        })
    }

    /// Whether the next evaluations fill [`ControlOutput::networks`] (NaN
    /// otherwise).
    pub fn set_diagnostics(&mut self, on: bool) {
        self.diagnostics = on;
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
        oracle_signals(&self.obs, &self.ctrl, &self.estimator)
    }

    /// The fault estimate h_hat the evaluation uses: the state itself for (33),
    /// projected for the regressor law.
    #[inline]
    fn h_used(&self, h_raw: f64) -> f64 {
        match self.estimator.law {
            FaultLaw::Paper => h_raw,
            FaultLaw::Regressor => self.estimator.projected_h(h_raw),
        }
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
        c
    }

    /// Step 1, (22)-(27): the innovation, the errors the laws read, the
    /// observer network (26) and the model's terms at x_hat.
    #[inline]
    fn observer_terms(&mut self, c: &ControllerState<N>, inp: &Inputs) -> ObserverTerms {
        let obs = &self.obs;
        let (x_hat1, x_hat2) = (top(&c.x_hat), bottom(&c.x_hat));
        let h_hat = self.h_used(c.h_hat);
        let nu = inp.y_f * h_hat - x_hat1;
        let e_pos = match obs.e_pos {
            PositionError::Truth => top(&inp.truth) - x_hat1,
            PositionError::Innovation => nu,
        };
        let e_vel = match obs.e_vel {
            ObserverVelocityError::Truth => bottom(&inp.truth) - x_hat2,
            ObserverVelocityError::Zero => Vec2::zeros(),
            ObserverVelocityError::Innovation => nu,
        };
        self.net_obs.eval(&c.x_hat, &mut self.s_obs);
        let delta_a_hat = Vec2::new(c.w_obs.column(0).dot(&self.s_obs), c.w_obs.column(1).dot(&self.s_obs));
        let model = self.model.terms(&c.x_hat);
        let acc_free = model.a + obs.p2().component_mul(&nu) + delta_a_hat;
        ObserverTerms { h_hat, nu, e_pos, e_vel, delta_a_hat, model, acc_free }
    }

    /// Step 2: the derivative of the h_hat state, (33) or the regressor law
    /// (neither depends on u); 0 without fault compensation.
    #[inline]
    fn fault_rate(&self, c: &ControllerState<N>, inp: &Inputs, ot: &ObserverTerms) -> f64 {
        if self.ctrl.kind == ControllerKind::NoFaultCompensation {
            return 0.0;
        }
        match self.estimator.law {
            FaultLaw::Paper => self.obs.h_hat_dot(&ot.e_pos, &ot.e_vel, &inp.y_f, c.h_hat),
            FaultLaw::Regressor => self.estimator.h_rate(&inp.y_f, self.linear, &c.filt_y, &c.filt_phi, c.h_hat),
        }
    }

    /// The rate of the h_hat the evaluation uses (projected for the regressor law).
    #[inline]
    fn h_used_rate(&self, h_raw: f64, h_raw_dot: f64) -> f64 {
        match self.estimator.law {
            FaultLaw::Paper => h_raw_dot,
            FaultLaw::Regressor => self.estimator.projected_h_rate(h_raw, h_raw_dot),
        }
    }

    /// Step 3: z1 (43), z2 (44) and alpha1 (48), and e5 as the controller uses it.
    #[inline]
    fn virtual_control(&self, xd: &RefSample, c: &ControllerState<N>, y_f: &Vec2, truth: &Vec4) -> VirtualControl {
        let x1_c = match self.ctrl.z1 {
            Z1Source::HhatYf => y_f * self.h_used(c.h_hat),
            Z1Source::Truth => top(truth),
        };
        let z1 = x1_c - xd.xd;
        let e5 = match self.ctrl.e5 {
            VelocityError::Truth => bottom(truth) - bottom(&c.x_hat),
            VelocityError::Zero => Vec2::zeros(),
        };
        let alpha1 = -self.ctrl.c1().component_mul(&z1) - e5 + xd.xd_dot;
        let z2 = bottom(&c.x_hat) - alpha1;
        VirtualControl { z1, z2, alpha1, e5 }
    }

    /// Step 4: gamma of (53) or (66) without its alpha1' term, and the
    /// controller network's W3^T S(X) (51) inside it (NaN for (66)).
    #[inline]
    fn gamma_base(
        &mut self,
        c: &ControllerState<N>,
        inp: &Inputs,
        ot: &ObserverTerms,
        vc: &VirtualControl,
    ) -> (Vec2, Vec2) {
        let ctrl = &self.ctrl;
        let base = ot.model.a + self.obs.p2().component_mul(&ot.nu) + ctrl.signed_c2().component_mul(&vc.z2) + vc.z1;
        match ctrl.kind {
            ControllerKind::Comparison => {
                let net = Vec2::repeat(f64::NAN);
                (base + ot.delta_a_hat + ctrl.smooth_sign(&vc.z2) * c.omega_f, net)
            }
            ControllerKind::Proposed | ControllerKind::NoFaultCompensation => {
                let x = &c.x_hat;
                let x_net = match ctrl.network_input {
                    NetworkInput::Truth => {
                        let t = &inp.truth;
                        SVector::<f64, 8>::from_column_slice(&[t[0], t[1], t[2], t[3], x[0], x[1], x[2], x[3]])
                    }
                    NetworkInput::Estimate => {
                        let x1 = inp.y_f * ot.h_hat;
                        SVector::<f64, 8>::from_column_slice(&[x1[0], x1[1], x[2], x[3], x[0], x[1], x[2], x[3]])
                    }
                };
                self.net_ctrl.eval(&x_net, &mut self.s_ctrl);
                let net = Vec2::new(c.w3.column(0).dot(&self.s_ctrl), c.w3.column(1).dot(&self.s_ctrl));
                (base + net, net)
            }
        }
    }

    /// Step 5a: the part of the analytic alpha1' that does not depend on u,
    /// `-c1 (x1_c' - x_d') + x_d''`. With `z1_dot = "consistent"` x1_c' is the
    /// derivative of the computed x1_c: for `z1 = "hhat_yf"`
    /// `h_hat' y_f + h_hat y_f'` (y_f' = lam x2, `yf_dot = "truth"`) or the
    /// observer's `x_hat1' = x_hat2 + P1 nu` (`"observer"`); for `z1 = "truth"`
    /// x2. With `"printed"`, (45): `x_hat2 + e5`.
    #[inline]
    fn alpha1_rate_free(
        &self,
        xd: &RefSample,
        c: &ControllerState<N>,
        inp: &Inputs,
        ot: &ObserverTerms,
        vc: &VirtualControl,
        h_raw_dot: f64,
    ) -> Vec2 {
        let x_hat2 = bottom(&c.x_hat);
        let x1_c_dot = match (self.ctrl.z1_dot, self.ctrl.z1) {
            (Z1Dot::Printed, _) => x_hat2 + vc.e5,
            (Z1Dot::Consistent, Z1Source::Truth) => bottom(&inp.truth),
            (Z1Dot::Consistent, Z1Source::HhatYf) => match self.ctrl.yf_dot {
                YfRate::Truth => inp.y_f * self.h_used_rate(c.h_hat, h_raw_dot) + inp.y_f_rate * ot.h_hat,
                YfRate::Observer => x_hat2 + self.obs.p1().component_mul(&ot.nu),
                YfRate::XHat2 => inp.y_f * self.h_used_rate(c.h_hat, h_raw_dot) + x_hat2,
            },
        };
        -self.ctrl.c1().component_mul(&(x1_c_dot - xd.xd_dot)) + xd.xd_ddot
    }

    /// Step 5b: alpha1' and the control (55) / (65). The analytic alpha1'
    /// holds e5' = x2' - x_hat2', which depends on O(u), which depends on
    /// gamma: the loop is solved by `alpha1_iterations` fixed-point passes
    /// (one with a held u). Returns (u, alpha1', gamma).
    #[inline]
    fn control_with_alpha1(
        &self,
        c: &ControllerState<N>,
        inp: &Inputs,
        ot: &ObserverTerms,
        vc: &VirtualControl,
        gamma_base: Vec2,
        rate_free: Vec2,
        held: Option<&Vec2>,
    ) -> (Vec2, Vec2, Vec2) {
        let ctrl = &self.ctrl;
        let b_inv = &ot.model.b_inv;
        match ctrl.alpha1_dot {
            Alpha1Dot::Filter => {
                let alpha1_dot = (vc.alpha1 - c.alpha1_f) / ctrl.filter_tau;
                let gamma = gamma_base - alpha1_dot;
                let u = held.copied().unwrap_or_else(|| ctrl.control(b_inv, &vc.z2, &gamma, c.zeta_hat));
                (u, alpha1_dot, gamma)
            }
            Alpha1Dot::Analytic => {
                // The model's acceleration at the true state, A(x) + B(x) O, split
                // so that only the O-dependent part is redone in the loop.
                let (a_true, b_true) = match ctrl.e5 {
                    VelocityError::Truth => {
                        let terms = self.model.terms(&inp.truth);
                        (terms.a, terms.b)
                    }
                    VelocityError::Zero => (Vec2::zeros(), Mat2::zeros()),
                };
                let mut u = held.copied().unwrap_or_else(Vec2::zeros);
                let (mut alpha1_dot, mut gamma) = (rate_free, gamma_base - rate_free);
                let passes = if held.is_some() { 1 } else { ctrl.alpha1_iterations };
                for _ in 0..passes {
                    let e5_dot = match ctrl.e5 {
                        VelocityError::Truth => {
                            let o = self.observed_input(&u);
                            (a_true + b_true * o) - (ot.acc_free + ot.model.b * o)
                        }
                        VelocityError::Zero => Vec2::zeros(),
                    };
                    alpha1_dot = rate_free - e5_dot;
                    gamma = gamma_base - alpha1_dot;
                    if held.is_none() {
                        u = ctrl.control(b_inv, &vc.z2, &gamma, c.zeta_hat);
                    }
                }
                (u, alpha1_dot, gamma)
            }
        }
    }

    /// The dead-zone output the observer uses, (22)-(23).
    #[inline]
    fn observed_input(&self, u: &Vec2) -> Vec2 {
        match self.obs.dead_zone_signal {
            DeadZoneSignal::Truth => self.trace.apply(&self.actuator, u),
            DeadZoneSignal::Command => *u,
            DeadZoneSignal::Nominal => self.trace.apply(&self.nominal_actuator, u),
        }
    }

    /// Step 6: the derivatives of the states with the final u: x_hat (22)-(23),
    /// h_hat (33) or the regressor's filters, W (34)-(35), zeta (56), W3 (57)
    /// or Omega_f (67), the command filter. Returns x_hat2'.
    #[inline]
    fn state_rates(
        &self,
        c: &ControllerState<N>,
        inp: &Inputs,
        ot: &ObserverTerms,
        vc: &VirtualControl,
        u: &Vec2,
        gamma: &Vec2,
        h_raw_dot: f64,
        dc: &mut ControllerState<N>,
    ) -> Vec2 {
        let (obs, ctrl) = (&self.obs, &self.ctrl);
        let b_o = ot.model.b * self.observed_input(u);
        dc.x_hat = obs.x_hat_dot(&c.x_hat, &ot.nu, &ot.acc_free, &b_o);
        dc.h_hat = h_raw_dot;
        if ctrl.kind != ControllerKind::NoFaultCompensation && self.estimator.law == FaultLaw::Regressor {
            // The model's physical-unit prediction phi of (M), at x_hat.
            let (d, k) = self.linear;
            let phi = ot.model.a + d.component_mul(&bottom(&c.x_hat)) + k.component_mul(&top(&c.x_hat)) + b_o;
            (dc.filt_y, dc.filt_phi) = self.estimator.filter_rates(&inp.y_f, &phi, &c.filt_y, &c.filt_phi);
        } else {
            dc.filt_y.fill(0.0);
            dc.filt_phi.fill(0.0);
        }
        obs.weights_dot(&self.s_obs, &ot.e_vel, &c.w_obs, &mut dc.w_obs);
        dc.zeta_hat = ctrl.zeta_hat_dot(&vc.z2, gamma, c.zeta_hat);
        match ctrl.kind {
            ControllerKind::Comparison => {
                dc.w3.fill(0.0);
                dc.omega_f = ctrl.omega_f_dot(&vc.z2, c.omega_f);
            }
            _ => {
                ctrl.w3_dot(&self.s_ctrl, &vc.z2, &c.w3, &mut dc.w3);
                dc.omega_f = 0.0;
            }
        }
        dc.alpha1_f = match ctrl.alpha1_dot {
            Alpha1Dot::Filter => (vc.alpha1 - c.alpha1_f) / ctrl.filter_tau,
            Alpha1Dot::Analytic => Vec2::zeros(),
        };
        bottom(&dc.x_hat)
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
        let xd = self.reference.eval(t);
        let ot = self.observer_terms(c, inp);
        let h_raw_dot = self.fault_rate(c, inp, &ot);
        let vc = self.virtual_control(&xd, c, &inp.y_f, &inp.truth);
        let (gamma_base, net) = self.gamma_base(c, inp, &ot, &vc);
        let rate_free = self.alpha1_rate_free(&xd, c, inp, &ot, &vc, h_raw_dot);
        let (u, alpha1_dot, gamma) = self.control_with_alpha1(c, inp, &ot, &vc, gamma_base, rate_free, held);
        let observer_rate = self.state_rates(c, inp, &ot, &vc, &u, &gamma, h_raw_dot, dc);
        let networks = if self.diagnostics {
            self.network_terms(c, &ot, &vc, observer_rate, &gamma, &net)
        } else {
            NetworkTerms::unmeasured()
        };
        ControlOutput { u, z1: vc.z1, z2: vc.z2, alpha1: vc.alpha1, alpha1_dot, gamma, networks }
    }

    /// The networks' terms of this evaluation (`docs/networks.md`).
    fn network_terms(
        &self,
        c: &ControllerState<N>,
        ot: &ObserverTerms,
        vc: &VirtualControl,
        observer_rate: Vec2,
        gamma: &Vec2,
        net: &Vec2,
    ) -> NetworkTerms {
        let peak = |s: &SVector<f64, N>| s.iter().fold(0.0_f64, |a, &b| a.max(b));
        let has_net = !net[0].is_nan();
        NetworkTerms {
            observer_term: ot.delta_a_hat,
            observer_rate,
            observer_peak: peak(&self.s_obs),
            u_without_controller_net: if has_net {
                self.ctrl.control(&ot.model.b_inv, &vc.z2, &(gamma - net), c.zeta_hat)
            } else {
                Vec2::repeat(f64::NAN)
            },
            controller_peak: if has_net { peak(&self.s_ctrl) } else { f64::NAN },
        }
    }
}
