//! The backstepping side of one evaluation (docs/model.md, "One evaluation
//! of the controller"): z1 (43), alpha1 (48), z2 (44), steps 5-6; the
//! controller network (51) and gamma (53)/(66), steps 7 and 11; alpha1' and
//! the control (55)/(65), steps 10-12; and the controller's laws of step 13,
//! (56)-(57), (67).

use nalgebra::SVector;

use super::{bottom, top, Controller, Inputs, ObserverTerms, VirtualControl};
use crate::control::control_law::{Alpha1Dot, ControllerKind, NetworkInput, VelocityError, YfRate, Z1Dot, Z1Source};
use crate::control::state::ControllerState;
use crate::linalg::{Mat2, Vec2, Vec4};
use crate::model::reference::RefSample;

impl<const N: usize> Controller<N> {
    /// Steps 5-6: z1 (43), e5 as the controller uses it, alpha1 (48) and z2 (44).
    #[inline]
    pub(super) fn virtual_control(
        &self,
        xd: &RefSample,
        c: &ControllerState<N>,
        y_f: &Vec2,
        truth: &Vec4,
    ) -> VirtualControl {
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

    /// Steps 7 and 11: gamma of (53) or (66) without its alpha1' term, and the
    /// controller network's W3^T S(X) (51) inside it (NaN for (66)).
    #[inline]
    pub(super) fn gamma_base(
        &mut self,
        c: &ControllerState<N>,
        inp: &Inputs,
        ot: &ObserverTerms,
        vc: &VirtualControl,
        dc: &mut ControllerState<N>,
    ) -> (Vec2, Vec2) {
        let ctrl = &self.ctrl;
        let base = ot.model.a + self.obs.p2().component_mul(&ot.nu) + ctrl.signed_c2().component_mul(&vc.z2) + vc.z1;
        match ctrl.kind {
            ControllerKind::Comparison => {
                let net = Vec2::repeat(f64::NAN);
                (base + ot.delta_a_hat + ctrl.smooth_sign(&vc.z2) * c.omega_f, net)
            }
            _ => {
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
                let net = if self.weight_rates {
                    ctrl.output_and_w3_dot(&self.s_ctrl, &vc.z2, &c.w3, &mut dc.w3)
                } else {
                    super::network_output(&self.s_ctrl, &c.w3)
                };
                (base + net, net)
            }
        }
    }

    /// Step 10, its part free of u: of the analytic alpha1',
    /// `-c1 (x1_c' - x_d') + x_d''`. With `z1_dot = "consistent"` x1_c' is the
    /// derivative of the computed x1_c: for `z1 = "hhat_yf"`
    /// `h_hat' y_f + h_hat y_f'` (y_f' = lam x2, `yf_dot = "truth"`) or the
    /// observer's `x_hat1' = x_hat2 + P1 nu` (`"observer"`); for `z1 = "truth"`
    /// x2. With `"printed"`, (45): `x_hat2 + e5`.
    #[inline]
    pub(super) fn alpha1_rate_free(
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

    /// Steps 10-12: alpha1', gamma and the control (55) / (65). The analytic
    /// alpha1' holds e5' = x2' - x_hat2', which depends on O(u), which depends
    /// on gamma: the loop is solved by `alpha1_iterations` fixed-point passes
    /// (one with a held u). Returns (u, alpha1', gamma).
    #[inline]
    pub(super) fn control_with_alpha1(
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

    /// Step 13, the controller's side: zeta (56), W3 (57) or Omega_f (67),
    /// and the command filter of alpha1, with the gamma the final u came from.
    #[inline]
    pub(super) fn controller_rates(
        &self,
        c: &ControllerState<N>,
        vc: &VirtualControl,
        gamma: &Vec2,
        dc: &mut ControllerState<N>,
    ) {
        let ctrl = &self.ctrl;
        dc.zeta_hat = ctrl.zeta_hat_dot(&vc.z2, gamma, c.zeta_hat);
        match ctrl.kind {
            ControllerKind::Comparison => {
                dc.w3.fill(0.0);
                dc.omega_f = ctrl.omega_f_dot(&vc.z2, c.omega_f);
            }
            // W3' (57) came with W3^T S, in `gamma_base`.
            _ => dc.omega_f = 0.0,
        }
        dc.alpha1_f = match ctrl.alpha1_dot {
            Alpha1Dot::Filter => (vc.alpha1 - c.alpha1_f) / ctrl.filter_tau,
            Alpha1Dot::Analytic => Vec2::zeros(),
        };
    }
}
