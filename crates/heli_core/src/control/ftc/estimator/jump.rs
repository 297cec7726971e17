//! A step of y_f at a sensor fault (`docs/ftc-machine.md`, "The sensor step
//! at the fault"): the regression's filter turns it into a transient that
//! violates `z = lam psi` for about 3 / wf. With `jump = "ratio"` the step's
//! ratio is the new gain where the predicted signal is large enough (the
//! angle is continuous across the step), the y filter's states are scaled
//! by it (F is linear: they become the scaled signal's) and it enters the
//! least squares as a prior; elsewhere, and with `jump = "exact"`, the filter
//! keeps the old signal's state, whose free response is removed from then
//! on, the least squares restarts and the channel is quarantined.

use super::FaultEstimator;
use crate::control::ftc::config::JumpMode;
use crate::linalg::Vec2;

impl FaultEstimator {
    /// The step at t: `jumped[i]` where |y - pred| passed the threshold.
    pub(super) fn on_jump(&mut self, t: f64, y: &Vec2, pred: &Vec2, mut jumped: [bool; 2]) {
        let (cfg, period) = (self.cfg, self.period);
        for i in 0..2 {
            self.st.jumps[i] += u32::from(jumped[i]);
        }
        if !cfg.per_channel {
            jumped = [jumped[0] || jumped[1]; 2];
        }
        let mut prior = Vec2::repeat(cfg.r0_time / period * 0.01);
        self.st.psi2_ref = self.st.psi2_avg.map(|v| v.max(1e-4));
        let mut exact = jumped;
        if cfg.jump == JumpMode::Ratio {
            let (rho, usable) = self.step_ratio(y, pred);
            for i in 0..2 {
                if jumped[i] && usable[i] {
                    let st = &mut self.st;
                    st.qy[i].iter_mut().for_each(|q| *q *= rho[i]);
                    st.ratio_event[i] = true;
                    st.lam[i] = (st.lam[i] * rho[i]).clamp(cfg.lam_min, cfg.lam_max);
                    prior[i] = cfg.jump_prior / period * st.psi2_avg[i];
                    exact[i] = false;
                }
            }
        }
        let st = &mut self.st;
        for i in 0..2 {
            if exact[i] {
                st.qxi[i] = st.qy[i];
                st.xi_on[i] = true;
                st.xi_until[i] = t + cfg.xi_time;
                st.lam_old[i] = st.lam[i];
                if cfg.quarantine {
                    st.quarantine[i] = true;
                    st.q_until[i] = t + cfg.quarantine_max;
                }
            }
            if jumped[i] {
                let p = prior[i].max(1e-6);
                (st.fast_info[i], st.fast_cross[i]) = (p, st.lam[i] * p);
                (st.info_sum[i], st.cross[i]) = (p, st.lam[i] * p);
                st.info[i] = 0.0;
            }
        }
    }

    /// The step's ratio `y / pred` per channel (one least-squares ratio over
    /// both for the single h), and where it is usable: a predicted signal of
    /// at least `jump_min_signal`.
    fn step_ratio(&self, y: &Vec2, pred: &Vec2) -> (Vec2, [bool; 2]) {
        let min = self.cfg.jump_min_signal;
        if self.cfg.per_channel {
            let rho = Vec2::from_fn(|i, _| y[i] / if pred[i].abs() > 0.0 { pred[i] } else { 1.0 });
            (rho, [0, 1].map(|i| pred[i].abs() >= min))
        } else {
            let norm = pred.norm();
            let rho = y.dot(pred) / (norm * norm).max(1e-12);
            (Vec2::repeat(rho), [norm >= min; 2])
        }
    }
}
