//! One evaluation of a baseline (`controller.kind = "lqr"` or `"pid"`,
//! `docs/baselines.md`): the rate r of y_f, the error state
//! `xi = [y_f - x_d, r - x_d', I]`, the command `u = u_ff - K xi`, and the
//! derivatives of the integral, the rate filter and, with
//! `baseline.rate = "observer"`, the observer (22)-(23) with h = 1 and W = 0.
//! Every other state of [`ControllerState`] is held (derivative 0).

use nalgebra::SVector;

use super::{bottom, top, ControlOutput, Controller, Inputs};
use crate::control::baseline_design::RateSource;
use crate::control::network_terms::NetworkTerms;
use crate::control::state::ControllerState;
use crate::linalg::{Vec2, Vec4};

impl<const N: usize> Controller<N> {
    /// The baselines' rate of y_f: the dirty derivative `(y_f - s) / tau`,
    /// or the observer's x_hat2.
    #[inline]
    fn baseline_rate(&self, c: &ControllerState<N>, y_f: &Vec2) -> Vec2 {
        match self.baseline.rate {
            RateSource::DirtyDerivative => (y_f - c.rate_filter) / self.baseline.rate_tau,
            RateSource::Observer => bottom(&c.x_hat),
        }
    }

    /// The initial rate-filter state: y_f, so that the rate starts at 0.
    pub(super) fn baseline_initial(&self, y_f: &Vec2, c: &mut ControllerState<N>) {
        c.rate_filter = *y_f;
    }

    /// The baseline's evaluation at t; with `held = Some(u)`, the derivative
    /// under the command u already applied (as [`Self::evaluate_with`]).
    pub(super) fn evaluate_baseline(
        &mut self,
        t: f64,
        c: &ControllerState<N>,
        inp: &Inputs,
        held: Option<&Vec2>,
        dc: &mut ControllerState<N>,
    ) -> ControlOutput {
        let xd = self.reference.eval(t);
        let rate = self.baseline_rate(c, &inp.y_f);
        let e = inp.y_f - xd.xd;
        let e_dot = rate - xd.xd_dot;
        let xi = SVector::<f64, 6>::from_column_slice(&[e[0], e[1], e_dot[0], e_dot[1], c.integral[0], c.integral[1]]);
        let u = held.copied().unwrap_or_else(|| self.baseline.feedforward(&self.model, &xd) - self.gain * xi);
        hold_all(dc);
        // Back-calculation on the known saturation: I' = e + k_b K_I^-1 (u - sat(u)).
        dc.integral = e + self.antiwindup * (u - self.actuator.saturation.apply(&u));
        match self.baseline.rate {
            RateSource::DirtyDerivative => dc.rate_filter = rate,
            RateSource::Observer => {
                // (22)-(23) with h_hat = 1, no network: nu = y_f - x_hat1.
                let nu = inp.y_f - top(&c.x_hat);
                let model = self.model.terms(&c.x_hat);
                let acc_free = model.a + self.obs.p2().component_mul(&nu);
                let b_o = model.b * self.observed_input(&u);
                dc.x_hat = self.obs.x_hat_dot(&c.x_hat, &nu, &acc_free, &b_o);
            }
        }
        let nan2 = Vec2::repeat(f64::NAN);
        ControlOutput {
            u,
            z1: e,
            z2: e_dot,
            alpha1: xd.xd_dot,
            alpha1_dot: xd.xd_ddot,
            gamma: nan2,
            networks: NetworkTerms::unmeasured(),
        }
    }
}

impl<const N: usize> Controller<N> {
    /// The excitation's evaluation at t (`[excitation]`): its voltages, or
    /// `held`; every state held.
    pub(super) fn evaluate_excitation(
        &mut self,
        t: f64,
        held: Option<&Vec2>,
        dc: &mut ControllerState<N>,
    ) -> ControlOutput {
        let u = held.copied().unwrap_or_else(|| self.excitation.command(t));
        self.output_holding(t, u, dc)
    }

    /// A lag-aware kind's evaluation here: `held`, or 0 V; every state held
    /// (their laws are sampled, `crate::control::ftc`).
    pub(super) fn evaluate_held(&mut self, t: f64, held: Option<&Vec2>, dc: &mut ControllerState<N>) -> ControlOutput {
        self.output_holding(t, held.copied().unwrap_or_else(Vec2::zeros), dc)
    }

    /// The output of a command u that reads no state, every state held.
    fn output_holding(&self, t: f64, u: Vec2, dc: &mut ControllerState<N>) -> ControlOutput {
        hold_all(dc);
        let xd = self.reference.eval(t);
        let nan2 = Vec2::repeat(f64::NAN);
        ControlOutput {
            u,
            z1: nan2,
            z2: nan2,
            alpha1: xd.xd_dot,
            alpha1_dot: xd.xd_ddot,
            gamma: nan2,
            networks: NetworkTerms::unmeasured(),
        }
    }
}

/// Every state's derivative set to 0 (the baselines then set their own).
fn hold_all<const N: usize>(dc: &mut ControllerState<N>) {
    dc.x_hat = Vec4::zeros();
    dc.h_hat = 0.0;
    dc.w_obs.fill(0.0);
    dc.zeta_hat = 0.0;
    dc.w3.fill(0.0);
    dc.alpha1_f = Vec2::zeros();
    dc.omega_f = 0.0;
    dc.filt_y = Vec4::zeros();
    dc.filt_phi = Vec4::zeros();
    dc.integral = Vec2::zeros();
    dc.rate_filter = Vec2::zeros();
}
