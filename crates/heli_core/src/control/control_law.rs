//! The pieces of the control laws (48), (53), (55)-(57), (65)-(67): the
//! `[controller]` section and its options.

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::integrate::kernels;
use crate::linalg::{Mat2, Vec2};
use crate::validate::{each, finite, non_negative, positive, Check};

/// Which controller closes the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// (43)-(57).
    Proposed,
    /// The adaptive dead-zone compensation controller (65)-(67).
    Comparison,
    /// (43)-(57) with h_hat frozen at h0: the fault is not estimated.
    NoFaultCompensation,
    /// LQR state feedback with integral action on y_f (`[baseline]`, `docs/baselines.md`).
    Lqr,
    /// A PID per axis with a derivative filter, anti-windup and a decoupler
    /// (`[baseline]`, `docs/baselines.md`).
    Pid,
    /// No feedback: the voltages of `[excitation]`, an identification
    /// experiment (`docs/identification.md`).
    Excitation,
    /// The lag-aware backstepping controller: three steps (body position,
    /// body rate, rotor thrust) on an extended-state observer
    /// (`[ftc]`, `docs/ftc-machine.md`).
    Ftc,
    /// The fault-tolerant LQ servo with integral action on the plant, rotor
    /// and amplifier model and a Kalman filter (`[ftlqr]`, `docs/ftc-machine.md`).
    Ftlqr,
}

impl ControllerKind {
    /// One of the baselines of `[baseline]`, which use no observer network,
    /// fault estimate or backstepping.
    pub fn is_baseline(self) -> bool {
        matches!(self, Self::Lqr | Self::Pid)
    }

    /// One of the paper's observer-based controllers, (43)-(57) or (65)-(67).
    pub fn is_paper_scheme(self) -> bool {
        !matches!(self, Self::Lqr | Self::Pid | Self::Excitation | Self::Ftc | Self::Ftlqr)
    }

    /// One of the lag-aware controllers (`crate::control::ftc`): sampled
    /// designs that read the rotor speeds and the model's rotor constants.
    pub fn is_lag_aware(self) -> bool {
        matches!(self, Self::Ftc | Self::Ftlqr)
    }
}

/// Sign of `c2 z2` in gamma (53), (66) (docs/errata.md, erratum 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum C2Sign {
    /// `+ c2 z2`, what (54) and (60) need.
    Lyapunov,
    /// `- c2 z2`, as printed.
    Printed,
}

/// How the alpha1' in gamma (53), (66) is obtained (docs/errata.md, "alpha1'").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Alpha1Dot {
    /// Differentiate (48) analytically; the algebraic loop through O(u) is
    /// solved by fixed-point passes.
    Analytic,
    /// A first-order command filter of alpha1.
    Filter,
}

/// The x1 in `z1 = x1 - x_d` (43).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Z1Source {
    /// z1 = h_hat y_f - x_d: (43) less its unknown term.
    HhatYf,
    /// z1 = x1 - x_d from the true state.
    Truth,
}

/// How the analytic alpha1' differentiates z1 (`docs/errata.md`, "alpha1'").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Z1Dot {
    /// The derivative of the z1 that is computed: for `z1 = "hhat_yf"`,
    /// `(h_hat y_f)' - x_d' = h_hat' y_f + h_hat y_f' - x_d'`, with y_f' from
    /// `controller.yf_dot`.
    Consistent,
    /// (45) as printed: `z1' = x2 - x_d'`, x2 = x_hat2 + e5 (the derivative of
    /// the true z1 = x1 - x_d only).
    Printed,
}

/// Where y_f' comes from in the consistent alpha1' (`z1_dot = "consistent"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum YfRate {
    /// The true rate of the faulty measurement, `lam(t) x2`, as the paper's
    /// derivation assumes (an oracle signal).
    Truth,
    /// The observer's estimate of `(h_hat y_f)'`: `x_hat1' = x_hat2 + P1 nu` (22).
    Observer,
    /// `h_hat' y_f` (known) plus x_hat2 for `h_hat y_f'`: the observer's
    /// velocity estimate without its output injection.
    XHat2,
}

/// The input X of the controller network (51).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NetworkInput {
    /// X = [x1, x2, x_hat1, x_hat2] with the true x, as (51) prints it.
    Truth,
    /// X = [h_hat y_f, x_hat2, x_hat1, x_hat2].
    Estimate,
}

/// e5 of (45)-(48).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocityError {
    /// e5 = x2 - x_hat2 from the true state.
    Truth,
    /// Dropped (taken as 0).
    Zero,
}

/// The controllers (43)-(57) and (65)-(67).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    /// Which controller closes the loop.
    pub kind: ControllerKind,
    /// c1 per channel (1/s): the gain of z1 in `alpha1 = -c1 z1 - e5 + x_d'` (48).
    pub c1: [f64; 2],
    /// c2 per channel (1/s): the gain of z2 in gamma (53), (66).
    pub c2: [f64; 2],
    /// lambda3: adaptation gain of zeta_hat, (56).
    pub lambda3: f64,
    /// sigma3: leakage of zeta_hat, (56).
    pub sigma3: f64,
    /// lambda4: adaptation gain of W3, (57).
    pub lambda4: f64,
    /// sigma4: leakage of W3, (57).
    pub sigma4: f64,
    /// epsilon: the constant under the square root of the control (55), (65),
    /// which keeps it smooth at z2 = 0.
    pub epsilon: f64,
    /// Initial zeta_hat, (56).
    pub zeta0: f64,
    /// d1 (rad/s): width of the smooth sign `tanh(z2 / d1)` of (66)-(67) (comparison).
    pub d1: f64,
    /// lambda5: adaptation gain of Omega_f, (67) (comparison).
    pub lambda5: f64,
    /// sigma5: leakage of Omega_f, (67) (comparison).
    pub sigma5: f64,
    /// Initial Omega_f, (67) (comparison).
    pub omega0: f64,
    /// Sign of `c2 z2` in (53), (66).
    pub c2_sign: C2Sign,
    /// How alpha1' in (53), (66) is obtained.
    pub alpha1_dot: Alpha1Dot,
    /// Fixed-point passes of the analytic alpha1' (its algebraic loop through O(u)), 1..=50.
    pub alpha1_iterations: u32,
    /// Time constant (s) of the command filter of alpha1 (`alpha1_dot = "filter"`).
    pub filter_tau: f64,
    /// The x1 in z1 (43).
    pub z1: Z1Source,
    /// e5 in (45)-(48).
    pub e5: VelocityError,
    /// The input X of the controller network (51).
    pub network_input: NetworkInput,
    /// alpha1' from the derivative of the computed z1, or (45) as printed.
    pub z1_dot: Z1Dot,
    /// y_f' in the consistent alpha1'.
    pub yf_dot: YfRate,
}

impl Default for ControllerConfig {
    /// Section IV.B.
    fn default() -> Self {
        Self {
            kind: ControllerKind::Proposed,
            c1: [40.0; 2],
            c2: [50.0; 2],
            lambda3: 0.0018,
            sigma3: 0.001,
            lambda4: 1.5,
            sigma4: 0.01,
            epsilon: 0.25,
            zeta0: 1.0,
            d1: 0.25,
            lambda5: 1.5,
            sigma5: 0.01,
            omega0: 0.0,
            c2_sign: C2Sign::Lyapunov,
            alpha1_dot: Alpha1Dot::Analytic,
            alpha1_iterations: 3,
            filter_tau: 0.005,
            z1: Z1Source::HhatYf,
            e5: VelocityError::Truth,
            network_input: NetworkInput::Truth,
            z1_dot: Z1Dot::Consistent,
            yf_dot: YfRate::Truth,
        }
    }
}

impl ControllerConfig {
    /// The section's rules.
    pub fn validate(&self) -> Check {
        each("controller.c1", &self.c1, positive)?;
        each("controller.c2", &self.c2, positive)?;
        positive("controller.lambda3", self.lambda3)?;
        non_negative("controller.sigma3", self.sigma3)?;
        positive("controller.lambda4", self.lambda4)?;
        non_negative("controller.sigma4", self.sigma4)?;
        positive("controller.epsilon", self.epsilon)?;
        finite("controller.zeta0", self.zeta0)?;
        positive("controller.d1", self.d1)?;
        positive("controller.lambda5", self.lambda5)?;
        non_negative("controller.sigma5", self.sigma5)?;
        finite("controller.omega0", self.omega0)?;
        if !(1..=50).contains(&self.alpha1_iterations) {
            return Err(ConfigError::new("controller.alpha1_iterations", self.alpha1_iterations, "must be in 1..=50"));
        }
        positive("controller.filter_tau", self.filter_tau)
    }

    /// c1 of (48) as a vector.
    #[inline]
    pub fn c1(&self) -> Vec2 {
        Vec2::new(self.c1[0], self.c1[1])
    }

    /// `s c2`, with s = +1 (Lyapunov-consistent) or -1 (as printed in (53)).
    #[inline]
    pub fn signed_c2(&self) -> Vec2 {
        let s = match self.c2_sign {
            C2Sign::Lyapunov => 1.0,
            C2Sign::Printed => -1.0,
        };
        Vec2::new(s * self.c2[0], s * self.c2[1])
    }

    /// The control (55) (and (65)):
    /// `u = -B^-1 z2 zeta^2 |gamma|^2 / sqrt(zeta^2 |z2|^2 |gamma|^2 + epsilon)`.
    #[inline]
    pub fn control(&self, b_inv: &Mat2, z2: &Vec2, gamma: &Vec2, zeta_hat: f64) -> Vec2 {
        let zeta2 = zeta_hat * zeta_hat;
        let g2 = gamma.norm_squared();
        let gain = zeta2 * g2 / (zeta2 * z2.norm_squared() * g2 + self.epsilon).sqrt();
        -(b_inv * z2) * gain
    }

    /// The zeta law (56): `zeta_hat' = lambda3 (z2.gamma - sigma3 zeta_hat)`.
    #[inline]
    pub fn zeta_hat_dot(&self, z2: &Vec2, gamma: &Vec2, zeta_hat: f64) -> f64 {
        self.lambda3 * (z2.dot(gamma) - self.sigma3 * zeta_hat)
    }

    /// The network's output `W3^T S` (51) and the weight law (57),
    /// `W3' = lambda4 (S z2^T - sigma4 W3)`, in one pass over W3.
    #[inline]
    pub fn output_and_w3_dot<const N: usize>(
        &self,
        s: &SVector<f64, N>,
        z2: &Vec2,
        w3: &SMatrix<f64, N, 2>,
        dw3: &mut SMatrix<f64, N, 2>,
    ) -> Vec2 {
        let s: &[f64; N] = s.as_slice().try_into().expect("N nodes");
        let (gain, leak) = ([self.lambda4; 2], [self.sigma4; 2]);
        let e = [z2[0], z2[1]];
        Vec2::from(kernels::dot_and_leaky_gradient(s, e, gain, leak, w3.as_slice(), dw3.as_mut_slice()))
    }

    /// `tanh(z2 / d1)`, the smooth sign of (66)-(67).
    #[inline]
    pub fn smooth_sign(&self, z2: &Vec2) -> Vec2 {
        z2.map(|v| (v / self.d1).tanh())
    }

    /// The Omega_f law (67): `lambda5 (z2.tanh(z2/d1) - sigma5 Omega_f)`.
    #[inline]
    pub fn omega_f_dot(&self, z2: &Vec2, omega_f: f64) -> f64 {
        self.lambda5 * (z2.dot(&self.smooth_sign(z2)) - self.sigma5 * omega_f)
    }
}
