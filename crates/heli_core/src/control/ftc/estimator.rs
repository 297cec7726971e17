//! The lag-aware controllers' fault estimator, per sample, from measured
//! signals only: y_f, the thrust the tachometers measure and the model
//! (`docs/ftc-machine.md`, "The fault estimator"; docs/measured-signals.md
//! for the regression it extends).
//!
//! In measured coordinates `y = lam x1`, per channel,
//! `y_i'' + d_i y_i' + k_i y_i = lam_i ((B0 f)_i + p_i) + eps_i`, with the
//! measured thrust f: the dead zone, the amplifier and the rotor's lag are
//! not in it; p is the drift at rest A(0) and, with `[model.pivot]`, the
//! pivot's torques beyond their linear part at the controller's estimate of
//! the state. Filtered by `F(s) = wf^3 / (s + wf)^3` (third order: `s^2 F`
//! is strictly proper, so the encoders' rounding does not pass at gain
//! wf^2), `z_i = F[s^2 + d_i s + k_i] y_i`, `psi_i = F[(B0 f)_i + p_i]`.
//! After the calibration ([`Calibration`]), `z~ = lam psi~` is fitted by an
//! exponentially weighted least squares per channel (or summed over both:
//! the paper's single h), projected on `[lam_min, lam_max]`;
//! h_hat = 1 / lambda_hat as in (21).
//!
//! A step of y_f beyond its one-sample prediction is the sensor's, not the
//! body's: its ratio `y / prediction` is the new gain at once (`jump =
//! "ratio"`), or the old signal's filter response is removed exactly and the
//! channel's position is quarantined until the estimate has settled
//! ("exact"). An optional change detector restarts the estimate from a fast
//! one when they part for long (faults without a step).

use nalgebra::Vector4;

use crate::control::ftc::calibration::Calibration;
use crate::control::ftc::config::{FaultEstimatorConfig, JumpMode};
use crate::linalg::{Mat2, Vec2, Vec4};
use crate::model::pivot::PivotConfig;
use crate::model::plant::PlantParams;

/// A third-order filter's state `[F u, s F u, s^2 F u]`.
type Filter = [f64; 3];

/// One forward-Euler step of `F(s) = wf^3 / (s + wf)^3` on the input u.
#[inline]
fn filter_step(q: &mut Filter, wf: f64, period: f64, u: f64) {
    let d3 = wf * wf * wf * (u - q[0]) - 3.0 * wf * wf * q[1] - 3.0 * wf * q[2];
    let old = *q;
    q[0] += period * old[1];
    q[1] += period * old[2];
    q[2] += period * d3;
}

/// The estimate and its filters at one sample.
#[derive(Debug, Clone, Copy)]
struct State {
    started: bool,
    y_prev: Vec2,
    /// Filters of y_f per channel, of the thrusts per rotor, and of the old
    /// signal's free response after an exact step removal.
    qy: [Filter; 2],
    qp: [Filter; 2],
    qxi: [Filter; 2],
    /// The filters of the drift terms p.
    qd: [Filter; 2],
    xi_on: [bool; 2],
    xi_until: Vec2,
    lam_old: Vec2,
    cal: Calibration,
    /// The least squares' information R and cross term r, per channel.
    info_sum: Vec2,
    cross: Vec2,
    lam: Vec2,
    /// Information since the last restart, and the typical psi~^2.
    info: Vec2,
    psi2_avg: Vec2,
    psi2_ref: Vec2,
    quarantine: [bool; 2],
    q_until: Vec2,
    ratio_event: [bool; 2],
    /// The change detector's fast least squares and the gap's duration.
    fast_info: Vec2,
    fast_cross: Vec2,
    gap_time: Vec2,
    jumps: [u32; 2],
    detections: [u32; 2],
}

impl State {
    fn initial() -> Self {
        Self {
            started: false,
            y_prev: Vec2::zeros(),
            qy: [[0.0; 3]; 2],
            qp: [[0.0; 3]; 2],
            qxi: [[0.0; 3]; 2],
            qd: [[0.0; 3]; 2],
            xi_on: [false; 2],
            xi_until: Vec2::zeros(),
            lam_old: Vec2::repeat(1.0),
            cal: Calibration::new(),
            info_sum: Vec2::repeat(1e-3),
            cross: Vec2::repeat(1e-3),
            lam: Vec2::repeat(1.0),
            info: Vec2::zeros(),
            psi2_avg: Vec2::repeat(0.01),
            psi2_ref: Vec2::repeat(0.01),
            quarantine: [false; 2],
            q_until: Vec2::zeros(),
            ratio_event: [false; 2],
            fast_info: Vec2::repeat(1e-3),
            fast_cross: Vec2::repeat(1e-3),
            gap_time: Vec2::zeros(),
            jumps: [0; 2],
            detections: [0; 2],
        }
    }
}

/// The fault estimator of one run (module docs).
#[derive(Debug, Clone, Copy)]
pub struct FaultEstimator {
    cfg: FaultEstimatorConfig,
    period: f64,
    beta: f64,
    beta_fast: f64,
    b0: Mat2,
    b0_inv: Mat2,
    /// The model's degree-1 terms and its drift at rest, A(0).
    d: Vec2,
    k: Vec2,
    a0: Vec2,
    /// The pitch pivot's torques of the model (`[model.pivot]`, none when
    /// off), its linear stiffness and the pitch inertia a12 of (7).
    pivot: Option<(PivotConfig, f64, f64)>,
    st: State,
}

impl FaultEstimator {
    /// The estimator of `model` at the sample period `period` (s).
    pub fn new(cfg: &FaultEstimatorConfig, model: &PlantParams, period: f64) -> Self {
        let hover = model.terms(&Vec4::zeros());
        let (d, k) = model.linear_part();
        Self {
            cfg: *cfg,
            period,
            beta: (-period / cfg.t_mem).exp(),
            beta_fast: (-period / cfg.t_mem_fast).exp(),
            b0: hover.b,
            b0_inv: hover.b_inv,
            d,
            k,
            a0: hover.a,
            pivot: model
                .pivot
                .is_on()
                .then(|| (model.pivot, model.pivot.stiffness(), model.jp + model.m * model.l * model.l)),
            st: State::initial(),
        }
    }

    /// Back to the state before the first sample.
    pub fn reset(&mut self) {
        self.st = State::initial();
    }

    /// lambda_hat per channel.
    pub fn lambda(&self) -> Vec2 {
        self.st.lam
    }

    /// Whether channel i's position is quarantined (not to be injected).
    pub fn quarantined(&self, i: usize) -> bool {
        self.st.quarantine[i]
    }

    /// Whether a change of lambda_hat at this sample should rescale the
    /// observers' states (bumpless): not at a ratio event (the gain changed
    /// with this very reading) and not in quarantine.
    pub fn rescales(&self, i: usize) -> bool {
        !(self.st.ratio_event[i] || self.st.quarantine[i])
    }

    /// Sensor steps seen and change detections, per channel.
    pub fn events(&self) -> ([u32; 2], [u32; 2]) {
        (self.st.jumps, self.st.detections)
    }

    /// The calibrated corrections `[gain f1, gain f2, stiffness, damping]` per channel.
    pub fn calibration(&self) -> [Vector4<f64>; 2] {
        self.st.cal.theta
    }

    /// `F[s^2 + d s + k] y` of a y-filter state, less the calibrated
    /// degree-1 corrections: z~ of channel i.
    #[inline]
    fn z_tilde(&self, q: &Filter, i: usize) -> f64 {
        let th = &self.st.cal.theta[i];
        (q[2] + self.d[i] * q[1] + self.k[i] * q[0]) - th[2] * q[0] - th[3] * q[1]
    }

    /// The calibrated input term psi~ of channel i.
    #[inline]
    fn psi_tilde(&self, i: usize) -> f64 {
        let th = &self.st.cal.theta[i];
        let ff = [self.st.qp[0][0], self.st.qp[1][0]];
        th[0] * self.b0[(i, 0)] * ff[0] + th[1] * self.b0[(i, 1)] * ff[1] + self.st.qd[i][0]
    }

    /// The drift terms p at the state estimate x_hat: A(0), and the pitch
    /// pivot's torques less their linear part and their value at rest.
    #[inline]
    fn drift_terms(&self, x_hat: &Vec4) -> Vec2 {
        let mut p = self.a0;
        if let Some((pivot, stiffness, a12)) = &self.pivot {
            let (theta, rate) = (x_hat[0], x_hat[2]);
            p[0] += (pivot.torque(theta, rate) - pivot.torque(0.0, 0.0) + stiffness * theta) / a12;
        }
        p
    }

    /// One sample at t: y_f, the measured thrust f (V) and the controller's
    /// state estimate x_hat (of the last sample). Returns lambda_hat.
    pub fn step(&mut self, t: f64, y: &Vec2, f: &Vec2, x_hat: &Vec4) -> Vec2 {
        let p = self.drift_terms(x_hat);
        if !self.st.started {
            self.start(y, &p);
        }
        self.st.ratio_event = [false; 2];
        let pred = Vec2::from_fn(|i, _| self.st.y_prev[i] + self.period * self.st.qy[i][1]);
        let jumped = [0, 1].map(|i| (y[i] - pred[i]).abs() > self.cfg.jump_threshold);
        let cfg = self.cfg;
        if cfg.calibrate && t <= cfg.t_cal1 && (jumped[0] || jumped[1]) {
            self.st.cal.aborted = true;
        }
        if cfg.jump != JumpMode::None && (jumped[0] || jumped[1]) {
            self.on_jump(t, y, &pred, jumped);
        }
        self.st.y_prev = *y;
        if cfg.calibrate && cfg.t_cal0 <= t && t <= cfg.t_cal1 {
            self.accumulate();
        } else if cfg.calibrate && t > cfg.t_cal1 && !self.st.cal.done {
            self.st.cal.solve([self.k[0] != 0.0, self.k[1] != 0.0], cfg.ridge);
        }
        let adapt = t >= cfg.start && (!cfg.calibrate || t > cfg.t_cal1);
        self.regress(t, adapt);
        if cfg.detect {
            self.detect_change(adapt);
        }
        self.end_quarantine(t);
        let (wf, h) = (cfg.wf, self.period);
        for i in 0..2 {
            filter_step(&mut self.st.qy[i], wf, h, y[i]);
            filter_step(&mut self.st.qp[i], wf, h, f[i]);
            filter_step(&mut self.st.qxi[i], wf, h, 0.0);
            filter_step(&mut self.st.qd[i], wf, h, p[i]);
        }
        self.st.lam
    }

    /// The filters at rest at the first reading: `B0 f + p = k y`.
    fn start(&mut self, y: &Vec2, p: &Vec2) {
        let st = &mut self.st;
        st.started = true;
        let f_rest = self.b0_inv * (self.k.component_mul(y) - p);
        for i in 0..2 {
            st.qy[i][0] = y[i];
            st.qp[i][0] = f_rest[i];
            st.qd[i][0] = p[i];
        }
        st.y_prev = *y;
    }

    /// The calibration's sums of this sample.
    fn accumulate(&mut self) {
        for i in 0..2 {
            let q = self.st.qy[i];
            let z = q[2] + self.d[i] * q[1] + self.k[i] * q[0] - self.st.qd[i][0];
            let phi = Vector4::new(self.b0[(i, 0)] * self.st.qp[0][0], self.b0[(i, 1)] * self.st.qp[1][0], q[0], q[1]);
            self.st.cal.add(i, &phi, z);
        }
    }

    /// The least squares of this sample (updated when `adapt`).
    fn regress(&mut self, t: f64, adapt: bool) {
        let mut z = Vec2::from_fn(|i, _| self.z_tilde(&self.st.qy[i], i));
        let mut psi = Vec2::from_fn(|i, _| self.psi_tilde(i));
        for i in 0..2 {
            if self.st.xi_on[i] {
                let xi = self.z_tilde(&self.st.qxi[i], i);
                z[i] -= xi;
                psi[i] -= xi / self.st.lam_old[i];
                self.st.xi_on[i] = t < self.st.xi_until[i];
            }
        }
        let (beta, cfg, st) = (self.beta, self.cfg, &mut self.st);
        st.psi2_avg = st.psi2_avg * beta + psi.component_mul(&psi) * (1.0 - beta);
        if !adapt {
            return;
        }
        st.info_sum = st.info_sum * beta + psi.component_mul(&psi);
        st.cross = st.cross * beta + psi.component_mul(&z);
        st.info += psi.component_mul(&psi);
        if cfg.detect {
            st.fast_info = st.fast_info * self.beta_fast + psi.component_mul(&psi);
            st.fast_cross = st.fast_cross * self.beta_fast + psi.component_mul(&z);
        }
        let (info_sum, cross) = (st.info_sum, st.cross);
        self.st.lam = self.ratio(&info_sum, &cross).map(|v| v.clamp(cfg.lam_min, cfg.lam_max));
    }

    /// The least squares' estimate `r / R`, per channel or over both.
    fn ratio(&self, info_sum: &Vec2, cross: &Vec2) -> Vec2 {
        if self.cfg.per_channel {
            Vec2::from_fn(|i, _| cross[i] / info_sum[i].max(1e-12))
        } else {
            Vec2::repeat(cross.sum() / info_sum.sum().max(1e-12))
        }
    }

    /// The change detector: a lasting gap between the fast and the slow
    /// estimate, with enough recent information, restarts the slow one.
    fn detect_change(&mut self, adapt: bool) {
        let cfg = self.cfg;
        let fast = self.ratio(&self.st.fast_info, &self.st.fast_cross).map(|v| v.clamp(cfg.lam_min, cfg.lam_max));
        let st = &mut self.st;
        for i in 0..2 {
            let informed = st.fast_info[i] >= cfg.detect_info / self.period * st.psi2_avg[i];
            let gap = adapt && informed && (fast[i] - st.lam[i]).abs() > cfg.detect_dev * st.lam[i];
            st.gap_time[i] = if gap { st.gap_time[i] + self.period } else { 0.0 };
            if st.gap_time[i] >= cfg.detect_time {
                st.detections[i] += 1;
                st.info_sum[i] = st.fast_info[i];
                st.cross[i] = st.fast_cross[i];
                st.lam[i] = fast[i];
                st.gap_time[i] = 0.0;
            }
        }
    }

    /// A quarantine ends once enough information came in since the step.
    fn end_quarantine(&mut self, t: f64) {
        let st = &mut self.st;
        if !(st.quarantine[0] || st.quarantine[1]) {
            return;
        }
        let mut done =
            [0, 1].map(|i| st.info[i] >= self.cfg.accept_info / self.period * st.psi2_ref[i] || t >= st.q_until[i]);
        if !self.cfg.per_channel {
            done = [done[0] && done[1]; 2];
        }
        for i in 0..2 {
            st.quarantine[i] &= !done[i];
        }
    }
}

mod jump;
