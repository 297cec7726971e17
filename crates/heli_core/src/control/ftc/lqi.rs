//! The fault-tolerant LQ servo (`controller.kind = "ftlqr"`,
//! `docs/ftc-machine.md`, "C2"): a discrete LQ servo with integral action on
//! the plant, rotor and amplifier model ([`super::lqi_model`]), fed by a
//! steady-state Kalman filter on `[h_hat y_f, f]` (the corrected measurement
//! and the measured thrust) with an acceleration-disturbance state, with
//! the fault estimate of [`super::estimator`]. Per sample:
//! 1. measurement update `s_hat = s_hat- + L (m - C s_hat-)` (the angle
//!    innovation zeroed on a quarantined channel);
//! 2. the reference states by model inversion along x_d:
//!    `f_r = B0^-1 (x_d'' + d x_d' + k x_d - a0)`, `va_r` the voltage that
//!    holds f_r with its rate, `v_r = va_r + amp_tau va_r'`;
//! 3. `v = v_r - K (s_hat - s_r) - K_i zeta - B0^-1 d_hat`;
//! 4. `zeta' = x1_hat - x_d - k_aw K_i^-1 (v_limited - v)` (back-calculation);
//!    the time update with the limited command.

use nalgebra::{SMatrix, SVector};

use crate::control::ftc::lqi_config::FtLqrConfig;
use crate::control::ftc::lqi_model::{self, Input, Square, STATES};
use crate::control::ftc::thrust::ThrustModel;
use crate::linalg::{Mat2, Vec2, Vec4};
use crate::model::plant::PlantParams;

type State = SVector<f64, STATES>;

/// The LQ servo, its filter and their state.
#[derive(Debug, Clone)]
pub struct Lqi {
    k: SMatrix<f64, 2, 8>,
    ki: Mat2,
    /// `k_aw K_i^-1`, the anti-windup map.
    antiwindup: Mat2,
    kalman: SMatrix<f64, STATES, 4>,
    phi: Square,
    gamma: Input,
    b0_inv: Mat2,
    d: Vec2,
    k_lin: Vec2,
    a0: Vec2,
    thrust: ThrustModel,
    /// The operating point of the states and of the command.
    s0: State,
    /// The filter's state and the integrals of `x1_hat - x_d`.
    s: State,
    integral: Vec2,
}

impl Lqi {
    pub fn new(cfg: &FtLqrConfig, model: &PlantParams, thrust: &ThrustModel, period: f64) -> Self {
        let (a, b) = lqi_model::continuous(model, thrust);
        let (phi, gamma) = lqi_model::zoh(&a, &b, period);
        let hover = model.terms(&Vec4::zeros());
        let (d, k_lin) = model.linear_part();
        let ki = cfg.ki_matrix();
        let mut s0 = State::zeros();
        s0.fixed_rows_mut::<2>(4).copy_from(&thrust.f0);
        s0.fixed_rows_mut::<2>(6).copy_from(&thrust.va0);
        Self {
            k: SMatrix::from_fn(|i, j| cfg.k[i][j]),
            ki,
            antiwindup: ki.try_inverse().unwrap_or_else(Mat2::zeros) * cfg.antiwindup,
            kalman: SMatrix::from_fn(|i, j| cfg.kalman[i][j]),
            phi,
            gamma,
            b0_inv: hover.b_inv,
            d,
            k_lin,
            a0: hover.a,
            thrust: *thrust,
            s0,
            s: State::zeros(),
            integral: Vec2::zeros(),
        }
    }

    /// The amplifier voltage that holds the thrust f (V) at steady state,
    /// to first order about the operating point.
    fn holding_voltage(&self, f: &Vec2) -> Vec2 {
        let t = &self.thrust;
        t.va0 + (f - t.f0).component_div(&t.gain)
    }

    /// The filter at the first reading, at rest: angles y_c, thrusts f.
    pub fn start(&mut self, y_c: &Vec2, f: &Vec2) {
        self.s = State::zeros();
        self.s.fixed_rows_mut::<2>(0).copy_from(y_c);
        self.s.fixed_rows_mut::<2>(4).copy_from(f);
        let va = self.holding_voltage(f);
        self.s.fixed_rows_mut::<2>(6).copy_from(&va);
        self.integral = Vec2::zeros();
    }

    /// Scale the angle, rate and disturbance estimates of channel i by `s[i]`
    /// (bumpless change of lambda_hat).
    pub fn rescale(&mut self, s: &Vec2) {
        for j in 0..2 {
            for at in [j, 2 + j, 8 + j] {
                self.s[at] *= s[j];
            }
        }
    }

    /// `[x1_hat, x2_hat]`.
    pub fn x_hat(&self) -> Vec4 {
        Vec4::new(self.s[0], self.s[1], self.s[2], self.s[3])
    }

    /// The integrals zeta.
    pub fn integral(&self) -> Vec2 {
        self.integral
    }

    /// The reference states `[x_d, x_d', f_r, va_r]` and the command v_r.
    fn reference(&self, jet: &[Vec2; 5]) -> (SVector<f64, 8>, Vec2) {
        let [xd, xd1, xd2, xd3, xd4] = *jet;
        let (d, k) = (&self.d, &self.k_lin);
        let fr = self.b0_inv * (xd2 + d.component_mul(&xd1) + k.component_mul(&xd) - self.a0);
        let frd = self.b0_inv * (xd3 + d.component_mul(&xd2) + k.component_mul(&xd1));
        let frdd = self.b0_inv * (xd4 + d.component_mul(&xd3) + k.component_mul(&xd2));
        let t = &self.thrust;
        let per_rate = t.pole.component_mul(&t.gain);
        let var = self.holding_voltage(&fr) + frd.component_div(&per_rate);
        let vard = frd.component_div(&t.gain) + frdd.component_div(&per_rate);
        let vr = var + vard * t.amp_tau;
        let xr = SVector::<f64, 8>::from_column_slice(&[xd[0], xd[1], xd1[0], xd1[1], fr[0], fr[1], var[0], var[1]]);
        (xr, vr)
    }

    /// The measurement update on `[y_c, f]` (angle innovation zeroed where
    /// `quarantined`), then the command v before its limits.
    pub fn command(&mut self, jet: &[Vec2; 5], y_c: &Vec2, f: &Vec2, quarantined: [bool; 2]) -> Vec2 {
        let mut innov =
            nalgebra::Vector4::new(y_c[0] - self.s[0], y_c[1] - self.s[1], f[0] - self.s[4], f[1] - self.s[5]);
        for j in 0..2 {
            if quarantined[j] {
                innov[j] = 0.0;
            }
        }
        self.s += self.kalman * innov;
        let (xr, vr) = self.reference(jet);
        let dx = self.s.fixed_rows::<8>(0) - xr;
        let dist = Vec2::new(self.s[8], self.s[9]);
        vr - self.k * dx - self.ki * self.integral - self.b0_inv * dist
    }

    /// The integrals' step with back-calculation on the limited command
    /// `v_lim` (the law asked for v), and the filter's time update under it.
    pub fn advance(&mut self, xd: &Vec2, v: &Vec2, v_lim: &Vec2, period: f64) {
        let e = Vec2::new(self.s[0], self.s[1]) - xd;
        self.integral += (e - self.antiwindup * (v_lim - v)) * period;
        let v0 = Vec2::new(self.s0[6], self.s0[7]);
        self.s = self.s0 + self.phi * (self.s - self.s0) + self.gamma * (v_lim - v0);
    }
}
