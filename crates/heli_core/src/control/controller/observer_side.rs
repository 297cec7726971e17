//! The observer's side of one evaluation (docs/model.md, "One evaluation of
//! the controller"): the innovation, the errors and the observer network,
//! steps 2-4 (22)-(27); the dead-zone signal, step 8; x_hat' (22)-(23),
//! step 9; and the observer's laws of step 13: h_hat' (33) or the regressor
//! estimator, the weights (34)-(35).

use super::{bottom, top, Controller, Inputs, ObserverTerms};
use crate::control::control_law::ControllerKind;
use crate::control::estimator::FaultLaw;
use crate::control::observer::{DeadZoneSignal, ObserverVelocityError, PositionError};
use crate::control::state::ControllerState;
use crate::linalg::Vec2;

impl<const N: usize> Controller<N> {
    /// The fault estimate h_hat the evaluation uses: the state itself for (33),
    /// projected for the regressor law.
    #[inline]
    pub(super) fn h_used(&self, h_raw: f64) -> f64 {
        match self.estimator.law {
            FaultLaw::Paper => h_raw,
            FaultLaw::Regressor => self.estimator.projected_h(h_raw),
        }
    }

    /// Steps 2-4, (22)-(27): the innovation nu, the errors the laws read, the
    /// observer network (26), and the model's terms at x_hat with the part of
    /// x_hat2' (23) that is free of u (step 9). The observer network's
    /// output and its weight laws (34)-(35) of step 13, which read no u, are
    /// one pass over W (`dc.w_obs`).
    #[inline]
    pub(super) fn observer_terms(
        &mut self,
        c: &ControllerState<N>,
        inp: &Inputs,
        dc: &mut ControllerState<N>,
    ) -> ObserverTerms {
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
        let delta_a_hat = if self.weight_rates {
            obs.output_and_weights_dot(&self.s_obs, &e_vel, &c.w_obs, &mut dc.w_obs)
        } else {
            super::network_output(&self.s_obs, &c.w_obs)
        };
        let model = self.model.terms(&c.x_hat);
        let acc_free = model.a + obs.p2().component_mul(&nu) + delta_a_hat;
        ObserverTerms { h_hat, nu, e_pos, e_vel, delta_a_hat, model, acc_free }
    }

    /// Step 13's h_hat': the derivative of the h_hat state, (33) or the
    /// regressor law; 0 without fault compensation. Neither depends on u, so it
    /// is evaluated first: step 10 reads its rate h_c'.
    #[inline]
    pub(super) fn fault_rate(&self, c: &ControllerState<N>, inp: &Inputs, ot: &ObserverTerms) -> f64 {
        if self.ctrl.kind == ControllerKind::NoFaultCompensation {
            return 0.0;
        }
        match self.estimator.law {
            FaultLaw::Paper => self.obs.h_hat_dot(&ot.e_pos, &ot.e_vel, &inp.y_f, c.h_hat),
            FaultLaw::Regressor => self.estimator.h_rate(&inp.y_f, self.linear, &c.filt_y, &c.filt_phi, c.h_hat),
        }
    }

    /// h_c' of step 10: the rate of the h_hat the evaluation uses (projected
    /// for the regressor law).
    #[inline]
    pub(super) fn h_used_rate(&self, h_raw: f64, h_raw_dot: f64) -> f64 {
        match self.estimator.law {
            FaultLaw::Paper => h_raw_dot,
            FaultLaw::Regressor => self.estimator.projected_h_rate(h_raw, h_raw_dot),
        }
    }

    /// Step 8: the dead-zone output O_obs(u) the observer uses, (22)-(23).
    #[inline]
    pub(super) fn observed_input(&self, u: &Vec2) -> Vec2 {
        match self.obs.dead_zone_signal {
            DeadZoneSignal::Truth => self.trace.apply(&self.actuator, u),
            DeadZoneSignal::Command => *u,
            DeadZoneSignal::Nominal => self.trace.apply(&self.nominal_actuator, u),
        }
    }

    /// Steps 9 and 13, the observer's side, with the final u: x_hat (22)-(23),
    /// h_hat (33) or the regressor's filters (W (34)-(35) came with the
    /// observer's terms). Returns x_hat2'.
    #[inline]
    pub(super) fn observer_rates(
        &self,
        c: &ControllerState<N>,
        inp: &Inputs,
        ot: &ObserverTerms,
        u: &Vec2,
        h_raw_dot: f64,
        dc: &mut ControllerState<N>,
    ) -> Vec2 {
        let obs = &self.obs;
        let b_o = ot.model.b * self.observed_input(u);
        dc.x_hat = obs.x_hat_dot(&c.x_hat, &ot.nu, &ot.acc_free, &b_o);
        dc.h_hat = h_raw_dot;
        if self.ctrl.kind != ControllerKind::NoFaultCompensation && self.estimator.law == FaultLaw::Regressor {
            // The model's physical-unit prediction phi of (M), at x_hat.
            let (d, k) = self.linear;
            let phi = ot.model.a + d.component_mul(&bottom(&c.x_hat)) + k.component_mul(&top(&c.x_hat)) + b_o;
            (dc.filt_y, dc.filt_phi) = self.estimator.filter_rates(&inp.y_f, &phi, &c.filt_y, &c.filt_phi);
        } else {
            dc.filt_y.fill(0.0);
            dc.filt_phi.fill(0.0);
        }
        bottom(&dc.x_hat)
    }
}
