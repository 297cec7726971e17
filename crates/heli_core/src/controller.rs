//! One evaluation of the observer-based controller: from (t, y_f, truth) and
//! its state to the command u and the state's derivative. The steps follow
//! `docs/model.md` ("One evaluation of the controller").

use nalgebra::{SVector, Vector4};

use crate::actuator::Actuator;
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
}

/// What an evaluation produces besides the derivative.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlOutput {
    /// The command u of (55) / (65), before saturation and dead zone.
    pub u: Vec2,
    pub z1: Vec2,
    pub z2: Vec2,
    pub alpha1: Vec2,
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
        })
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
        c.alpha1_f = self.virtual_control(&self.reference.eval(t0), &c, y_f, truth).2;
        c
    }

    /// z1 (43), z2 (44) and alpha1 (48), and e5 as the controller uses it.
    #[inline]
    fn virtual_control(
        &self,
        xd: &RefSample,
        c: &ControllerState<N>,
        y_f: &Vec2,
        truth: &Vec4,
    ) -> (Vec2, Vec2, Vec2, Vec2) {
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
        (z1, z2, alpha1, e5)
    }

    /// The dead-zone output the observer uses, (22)-(23).
    #[inline]
    fn observed_input(&self, u: &Vec2) -> Vec2 {
        match self.obs.dead_zone_signal {
            DeadZoneSignal::Truth => self.actuator.apply(u),
            DeadZoneSignal::Command => *u,
            DeadZoneSignal::Nominal => self.nominal_actuator.apply(u),
        }
    }

    /// Evaluate at time t with measurement `y_f` and, for oracle signals, the
    /// true state `truth`; writes the state derivative into `dc`.
    #[inline]
    pub fn evaluate(
        &mut self,
        t: f64,
        c: &ControllerState<N>,
        y_f: &Vec2,
        truth: &Vec4,
        dc: &mut ControllerState<N>,
    ) -> ControlOutput {
        self.evaluate_with(t, c, y_f, truth, None, dc)
    }

    /// [`Self::evaluate`], or, with `held = Some(u)`, the state derivative
    /// under a command u that is already applied (a real-time loop crossing a
    /// stall, when the plant kept the last command): the laws see u instead of
    /// a new control, and u is returned.
    pub fn evaluate_with(
        &mut self,
        t: f64,
        c: &ControllerState<N>,
        y_f: &Vec2,
        truth: &Vec4,
        held: Option<&Vec2>,
        dc: &mut ControllerState<N>,
    ) -> ControlOutput {
        let (obs, ctrl, model) = (&self.obs, &self.ctrl, &self.model);
        let xd = self.reference.eval(t);
        let (x_hat1, x_hat2) = (top(&c.x_hat), bottom(&c.x_hat));
        let h_hat = self.h_used(c.h_hat);
        let nu = y_f * h_hat - x_hat1;
        let e_pos = match obs.e_pos {
            PositionError::Truth => top(truth) - x_hat1,
            PositionError::Innovation => nu,
        };
        let e_vel = match obs.e_vel {
            ObserverVelocityError::Truth => bottom(truth) - x_hat2,
            ObserverVelocityError::Zero => Vec2::zeros(),
            ObserverVelocityError::Innovation => nu,
        };

        // Observer network (26): Delta A_hat = W^T S(x_hat).
        self.net_obs.eval(&c.x_hat, &mut self.s_obs);
        let delta_a_hat = Vec2::new(c.w_obs.column(0).dot(&self.s_obs), c.w_obs.column(1).dot(&self.s_obs));

        let (z1, z2, alpha1, e5) = self.virtual_control(&xd, c, y_f, truth);
        let PlantTerms { a: a_hat, b: b_hat, b_inv: b_hat_inv } = model.terms(&c.x_hat);
        let injection = obs.p2().component_mul(&nu);
        // The part of x_hat2' (23) that does not depend on u.
        let acc_free = a_hat + injection + delta_a_hat;

        // gamma without its alpha1' term: (53) or (66).
        let mut gamma_base = a_hat + injection + ctrl.signed_c2().component_mul(&z2) + z1;
        match ctrl.kind {
            ControllerKind::Comparison => {
                gamma_base += delta_a_hat + ctrl.smooth_sign(&z2) * c.omega_f;
            }
            ControllerKind::Proposed | ControllerKind::NoFaultCompensation => {
                let x_net = match ctrl.network_input {
                    NetworkInput::Truth => SVector::<f64, 8>::from_column_slice(&[
                        truth[0], truth[1], truth[2], truth[3], c.x_hat[0], c.x_hat[1], c.x_hat[2], c.x_hat[3],
                    ]),
                    NetworkInput::Estimate => {
                        let x1 = y_f * h_hat;
                        SVector::<f64, 8>::from_column_slice(&[
                            x1[0], x1[1], x_hat2[0], x_hat2[1], c.x_hat[0], c.x_hat[1], c.x_hat[2], c.x_hat[3],
                        ])
                    }
                };
                self.net_ctrl.eval(&x_net, &mut self.s_ctrl);
                gamma_base += Vec2::new(c.w3.column(0).dot(&self.s_ctrl), c.w3.column(1).dot(&self.s_ctrl));
            }
        }

        // alpha1' and the control, (53)-(55).
        let (u, gamma) = match ctrl.alpha1_dot {
            Alpha1Dot::Filter => {
                let alpha1_dot = (alpha1 - c.alpha1_f) / ctrl.filter_tau;
                let gamma = gamma_base - alpha1_dot;
                (held.copied().unwrap_or_else(|| ctrl.control(&b_hat_inv, &z2, &gamma, c.zeta_hat)), gamma)
            }
            Alpha1Dot::Analytic => {
                // alpha1' = -c1 (x2 - xd') - e5' + xd'' with x2 = x_hat2 + e5 (45).
                let alpha1_dot_free = -ctrl.c1().component_mul(&(x_hat2 + e5 - xd.xd_dot)) + xd.xd_ddot;
                // The model's acceleration at the true state, A(x) + B(x) O, split
                // so that only the O-dependent part is redone in the loop.
                let (a_true, b_true) = match ctrl.e5 {
                    VelocityError::Truth => {
                        let terms = model.terms(truth);
                        (terms.a, terms.b)
                    }
                    VelocityError::Zero => (Vec2::zeros(), Mat2::zeros()),
                };
                let mut u = held.copied().unwrap_or_else(Vec2::zeros);
                let mut gamma = gamma_base;
                let passes = if held.is_some() { 1 } else { ctrl.alpha1_iterations };
                for _ in 0..passes {
                    let e5_dot = match ctrl.e5 {
                        VelocityError::Truth => {
                            let o = self.observed_input(&u);
                            (a_true + b_true * o) - (acc_free + b_hat * o)
                        }
                        VelocityError::Zero => Vec2::zeros(),
                    };
                    gamma = gamma_base - (alpha1_dot_free - e5_dot);
                    if held.is_none() {
                        u = ctrl.control(&b_hat_inv, &z2, &gamma, c.zeta_hat);
                    }
                }
                (u, gamma)
            }
        };

        // Derivatives of the states, with the final u.
        let b_o = b_hat * self.observed_input(&u);
        dc.x_hat = obs.x_hat_dot(&c.x_hat, &nu, &acc_free, &b_o);
        let estimated = ctrl.kind != ControllerKind::NoFaultCompensation;
        if estimated && self.estimator.law == FaultLaw::Regressor {
            // The model's physical-unit prediction phi of (M), at x_hat.
            let (d, k) = self.linear;
            let phi = a_hat + d.component_mul(&x_hat2) + k.component_mul(&x_hat1) + b_o;
            let r = self.estimator.rates(y_f, &phi, self.linear, &c.filt_y, &c.filt_phi, c.h_hat);
            (dc.h_hat, dc.filt_y, dc.filt_phi) = (r.h_hat, r.filt_y, r.filt_phi);
        } else {
            // (33), or h_hat held at h0; the regressor's filters unused.
            dc.h_hat = if estimated { obs.h_hat_dot(&e_pos, &e_vel, y_f, c.h_hat) } else { 0.0 };
            dc.filt_y.fill(0.0);
            dc.filt_phi.fill(0.0);
        }
        obs.weights_dot(&self.s_obs, &e_vel, &c.w_obs, &mut dc.w_obs);
        dc.zeta_hat = ctrl.zeta_hat_dot(&z2, &gamma, c.zeta_hat);
        match ctrl.kind {
            ControllerKind::Comparison => {
                dc.w3.fill(0.0);
                dc.omega_f = ctrl.omega_f_dot(&z2, c.omega_f);
            }
            _ => {
                ctrl.w3_dot(&self.s_ctrl, &z2, &c.w3, &mut dc.w3);
                dc.omega_f = 0.0;
            }
        }
        dc.alpha1_f = match ctrl.alpha1_dot {
            Alpha1Dot::Filter => (alpha1 - c.alpha1_f) / ctrl.filter_tau,
            Alpha1Dot::Analytic => Vec2::zeros(),
        };
        ControlOutput { u, z1, z2, alpha1 }
    }
}
