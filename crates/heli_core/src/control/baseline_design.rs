//! The baselines a user of the machine would pick instead of (43)-(57): LQR
//! state feedback with integral action and a decoupled PID
//! (`docs/baselines.md`): the `[baseline]` section and its laws.
//!
//! Both are one law on the error state
//! `xi = [y_f - x_d, r - x_d', I]`, with r the rate of y_f ([`RateSource`])
//! and `I' = y_f - x_d` (plus back-calculation):
//! `u = u_ff - K xi`. For `lqr`, K is [`BaselineConfig::lqr_k`]; for `pid`,
//! `K = D [diag(kp) | diag(kd) | diag(ki)]` with the decoupler D. They read
//! only y_f and the command, so after the fault they track x_d / lambda: they
//! trust the sensor (no fault compensation) and have no dead-zone inverse.

use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};

use crate::control::control_law::ControllerKind;
use crate::error::ConfigError;
use crate::linalg::{Mat2, Vec2, Vec4};
use crate::model::plant::PlantParams;
use crate::model::reference::RefSample;
use crate::validate::{each, finite, non_negative, positive, Check};

/// The gain matrix of the baselines: 2 inputs by the 6 error states.
pub type Gain = SMatrix<f64, 2, 6>;

/// Where the baselines' rates r come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RateSource {
    /// A dirty derivative of y_f: `r = (y_f - s) / rate_tau`, `s' = r`, i.e.
    /// `r = s / (rate_tau s + 1) y_f`.
    DirtyDerivative,
    /// x_hat2 of the observer (22)-(23) with h fixed at 1 and no network
    /// (W = 0): `x_hat1' = x_hat2 + P1 nu`, `x_hat2' = A(x_hat) + P2 nu +
    /// B(x_hat) O(u)`, `nu = y_f - x_hat1`.
    Observer,
}

/// The feed-forward u_ff of the baselines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeedForward {
    /// The model inverted along the reference (1)-(2):
    /// `u_ff = B(x_r)^-1 (x_d'' - A(x_r))`, `x_r = [x_d, x_d']`.
    Model,
    /// The hover voltages only, `u_ff = -B(0)^-1 A(0)` (gravity).
    Hover,
    /// None: `u_ff = 0`.
    None,
}

/// The baseline controllers' options and gains (`controller.kind = "lqr"`
/// or `"pid"`; unused by the other kinds). The default gains are the
/// designs of `heli.baselines` for the Section IV scenario (`docs/baselines.md`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BaselineConfig {
    /// Where the rates come from.
    pub rate: RateSource,
    /// Time constant (s) of the dirty derivative (the PID's derivative filter).
    pub rate_tau: f64,
    /// The feed-forward u_ff.
    pub feedforward: FeedForward,
    /// LQR gain K, one row per input (pitch, yaw rotor voltage), columns
    /// `[theta, psi]` (V/rad), `[theta', psi']` (V s/rad), `[I_theta, I_psi]`
    /// (V/(rad s)) of the error state xi.
    pub lqr_k: [[f64; 6]; 2],
    /// PID proportional gains per axis (V/rad).
    pub kp: [f64; 2],
    /// PID integral gains per axis (V/(rad s)).
    pub ki: [f64; 2],
    /// PID derivative gains per axis (V s/rad).
    pub kd: [f64; 2],
    /// The PID's decoupler from the model's input matrix at level hover:
    /// `D = B(0)^-1 diag(B(0))` (each axis's PID drives that axis only, to
    /// first order); off, D = I (pitch PID on the pitch rotor, yaw on yaw).
    pub decoupler: bool,
    /// Back-calculation rate k_b (1/s) of the anti-windup on the known
    /// saturation: `I' = e + k_b K_I^-1 (u - sat(u))`, K_I the integral block
    /// of K; 0 = off. Without `[saturation]` it does nothing.
    pub antiwindup: f64,
}

impl Default for BaselineConfig {
    /// The designs for the Section IV scenario (`heli.baselines.design_lqr`,
    /// `design_pid` with their defaults, to 6 significant digits;
    /// tests/test_baselines.py re-designs them). Section V's model is the
    /// same parameter set, so they are its designs too.
    fn default() -> Self {
        Self {
            rate: RateSource::DirtyDerivative,
            rate_tau: 0.01,
            feedforward: FeedForward::Model,
            lqr_k: [
                [2130.98, -2582.19, 187.929, -209.97, 9549.61, -12079.6],
                [3072.48, 1672.65, 258.093, 129.008, 14236.7, 8102.7],
            ],
            kp: [6329.11, 3246.37],
            ki: [21097.0, 10821.2],
            kd: [626.456, 314.637],
            decoupler: true,
            antiwindup: 10.0,
        }
    }
}

impl BaselineConfig {
    /// The section's rules.
    pub fn validate(&self) -> Check {
        positive("baseline.rate_tau", self.rate_tau)?;
        for (i, row) in self.lqr_k.iter().enumerate() {
            each(&format!("baseline.lqr_k[{i}]"), row, finite)?;
        }
        each("baseline.kp", &self.kp, non_negative)?;
        each("baseline.ki", &self.ki, non_negative)?;
        each("baseline.kd", &self.kd, non_negative)?;
        non_negative("baseline.antiwindup", self.antiwindup)
    }

    /// The rules for a run of a baseline (`kind`), with the model and the
    /// run's step: the rate filter resolved by the step (forward Euler over a
    /// sample period in sampled mode), and, with anti-windup, an invertible
    /// integral block K_I of the gain.
    pub fn validate_for(&self, kind: ControllerKind, model: &PlantParams, step: f64) -> Check {
        if !kind.is_baseline() {
            return Ok(());
        }
        if self.rate == RateSource::DirtyDerivative && self.rate_tau < step {
            return Err(ConfigError::new(
                "baseline.rate_tau",
                self.rate_tau,
                &format!("must be >= the step {step} s (dt, or 1/sample_rate when sampled)"),
            ));
        }
        if self.antiwindup == 0.0 {
            return Ok(());
        }
        if integral_block(&self.gain(kind, model)).try_inverse().is_none() {
            let (field, value) = match kind {
                ControllerKind::Pid => ("baseline.ki", format!("{:?}", self.ki)),
                _ => ("baseline.lqr_k", format!("{:?}", self.lqr_k)),
            };
            return Err(ConfigError::new(
                field,
                value,
                "must give an invertible integral gain block with baseline.antiwindup > 0 (set antiwindup = 0 or \
                 nonzero integral gains)",
            ));
        }
        Ok(())
    }

    /// The gain K of `u = u_ff - K xi`: `lqr_k`, or the PID's
    /// `D [diag(kp) | diag(kd) | diag(ki)]`.
    pub fn gain(&self, kind: ControllerKind, model: &PlantParams) -> Gain {
        match kind {
            ControllerKind::Pid => {
                let d = if self.decoupler { decoupler(model) } else { Mat2::identity() };
                let mut k = Gain::zeros();
                for (block, g) in [self.kp, self.kd, self.ki].iter().enumerate() {
                    let diag = Mat2::from_diagonal(&Vec2::from(*g));
                    k.fixed_view_mut::<2, 2>(0, 2 * block).copy_from(&(d * diag));
                }
                k
            }
            _ => Gain::from_fn(|i, j| self.lqr_k[i][j]),
        }
    }

    /// The anti-windup map `k_b K_I^-1` (rad/(V s)); zero when off. `validate_for`
    /// guarantees the inverse when k_b > 0.
    pub fn antiwindup_map(&self, k: &Gain) -> Mat2 {
        if self.antiwindup == 0.0 {
            return Mat2::zeros();
        }
        integral_block(k).try_inverse().map_or(Mat2::zeros(), |inv| inv * self.antiwindup)
    }

    /// u_ff at the reference sample `xd`, from the model (1)-(2).
    pub fn feedforward(&self, model: &PlantParams, xd: &RefSample) -> Vec2 {
        match self.feedforward {
            FeedForward::Model => {
                let x_r = Vec4::new(xd.xd[0], xd.xd[1], xd.xd_dot[0], xd.xd_dot[1]);
                let t = model.terms(&x_r);
                t.b_inv * (xd.xd_ddot - t.a)
            }
            FeedForward::Hover => {
                let t = model.terms(&Vec4::zeros());
                -(t.b_inv * t.a)
            }
            FeedForward::None => Vec2::zeros(),
        }
    }
}

/// The integral columns K_I of a gain (V/(rad s)).
fn integral_block(k: &Gain) -> Mat2 {
    k.fixed_view::<2, 2>(0, 4).into_owned()
}

/// The decoupler `D = B(0)^-1 diag(B(0))` of the model (6) at level hover:
/// `B(0) D = diag(B(0))`.
pub fn decoupler(model: &PlantParams) -> Mat2 {
    let t = model.terms(&Vec4::zeros());
    t.b_inv * Mat2::from_diagonal(&t.b.diagonal())
}
