//! The adaptive observer (22)-(24) and its update laws (33)-(35): the
//! `[observer]` section and its options.

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use crate::integrate::kernels;
use crate::linalg::{Vec2, Vec4};
use crate::validate::{each, finite, non_negative, positive, Check};

/// Which reading of the bracket of (33) (docs/errata.md, erratum 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HLaw {
    /// r1 multiplies all four terms, as (36) requires.
    Corrected,
    /// r1 multiplies only the first two terms, as printed.
    Printed,
}

/// e1, e2 of (27) as (33) reads them: a signal that no sensor gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PositionError {
    /// e1, e2 = x1 - x_hat1 from the true state (the paper's simulation).
    Truth,
    /// The output-injection error h_hat y_f - x_hat1.
    Innovation,
}

/// e3, e4 of (33)-(35).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObserverVelocityError {
    /// e3, e4 = x2 - x_hat2 from the true state.
    Truth,
    /// Dropped (taken as 0).
    Zero,
    /// The output-injection error `h_hat y_f - x_hat1` in place of e3, e4
    /// (`docs/measured-signals.md` §1).
    Innovation,
}

/// The dead-zone output O(u) that the observer (22)-(23) is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeadZoneSignal {
    /// The dead zone's true output O(u), as (22)-(23) print it.
    Truth,
    /// The command u itself (the dead zone ignored).
    Command,
    /// The nominal dead zone (8) with the parameters of `[model_dead_zone]`,
    /// applied after the known saturation: `O_nom(sat(u))`.
    Nominal,
}

/// The adaptive observer (22)-(24) and its laws (33)-(35).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObserverConfig {
    /// P11 (1/s): pitch entry of P1 = diag[P11, P12], the gain of the injection
    /// `P1 nu` in x_hat1' (22); it weights e1 in (33).
    #[serde(rename = "P11")]
    pub p11: f64,
    /// P12 (1/s): yaw entry of P1 (22); it weights e2 in (33).
    #[serde(rename = "P12")]
    pub p12: f64,
    /// P21 (1/s^2): pitch entry of P2 = diag[P21, P22], the gain of `P2 nu` in
    /// x_hat2' (23); it weights e3 in (33).
    #[serde(rename = "P21")]
    pub p21: f64,
    /// P22 (1/s^2): yaw entry of P2 (23); it weights e4 in (33).
    #[serde(rename = "P22")]
    pub p22: f64,
    /// Lambda1: adaptation gain of the pitch weights W_1, (34) (the paper's
    /// `Lambda1 = 15 I`, a scalar here).
    #[serde(rename = "Lambda1")]
    pub big_lambda1: f64,
    /// Lambda2: adaptation gain of the yaw weights W_2, (35).
    #[serde(rename = "Lambda2")]
    pub big_lambda2: f64,
    /// lambda1: leakage (sigma-modification) of W_1, (34).
    pub lambda1: f64,
    /// lambda2: leakage of W_2, (35).
    pub lambda2: f64,
    /// r1: adaptation gain of the fault law (33).
    pub r1: f64,
    /// r2 (1/s): leakage `-r2 h_hat` of (33).
    pub r2: f64,
    /// Initial h_hat, the estimate of h = 1/lambda (1 = healthy), (33).
    pub h0: f64,
    /// Initial x_hat of (22)-(23): [theta (rad), psi (rad), theta' (rad/s), psi' (rad/s)].
    pub x_hat0: [f64; 4],
    /// Reading of the bracket of (33).
    pub h_law: HLaw,
    /// e1, e2 in (33).
    pub e_pos: PositionError,
    /// e3, e4 in (33)-(35).
    pub e_vel: ObserverVelocityError,
    /// O(u) in (22)-(23).
    pub dead_zone_signal: DeadZoneSignal,
}

impl Default for ObserverConfig {
    /// Section IV.A.
    fn default() -> Self {
        Self {
            p11: 500.0,
            p12: 500.0,
            p21: 1.0,
            p22: 1.0,
            big_lambda1: 15.0,
            big_lambda2: 15.0,
            lambda1: 0.1,
            lambda2: 0.1,
            r1: 0.8,
            r2: 0.01,
            h0: 1.0,
            x_hat0: [0.0; 4],
            h_law: HLaw::Corrected,
            e_pos: PositionError::Truth,
            e_vel: ObserverVelocityError::Truth,
            dead_zone_signal: DeadZoneSignal::Truth,
        }
    }
}

impl ObserverConfig {
    /// The section's rules.
    pub fn validate(&self) -> Check {
        for (name, v) in [("P11", self.p11), ("P12", self.p12), ("P21", self.p21), ("P22", self.p22)] {
            positive(&format!("observer.{name}"), v)?;
        }
        positive("observer.Lambda1", self.big_lambda1)?;
        positive("observer.Lambda2", self.big_lambda2)?;
        non_negative("observer.lambda1", self.lambda1)?;
        non_negative("observer.lambda2", self.lambda2)?;
        positive("observer.r1", self.r1)?;
        non_negative("observer.r2", self.r2)?;
        positive("observer.h0", self.h0)?;
        each("observer.x_hat0", &self.x_hat0, finite)
    }

    /// P1 = diag[P11, P12] of (22).
    #[inline]
    pub fn p1(&self) -> Vec2 {
        Vec2::new(self.p11, self.p12)
    }

    /// P2 = diag[P21, P22] of (23).
    #[inline]
    pub fn p2(&self) -> Vec2 {
        Vec2::new(self.p21, self.p22)
    }

    /// The observer (22)-(23): `x_hat1' = x_hat2 + P1 nu`,
    /// `x_hat2' = acc_free + B(x_hat) O(u)`, where `nu = h_hat y_f - x_hat1` and
    /// `acc_free = A(x_hat) + P2 nu + W^T S(x_hat)` is the part that does not
    /// depend on u.
    #[inline]
    pub fn x_hat_dot(&self, x_hat: &Vec4, nu: &Vec2, acc_free: &Vec2, b_o: &Vec2) -> Vec4 {
        let p1 = self.p1();
        let acc = acc_free + b_o;
        Vec4::new(x_hat[2] + p1[0] * nu[0], x_hat[3] + p1[1] * nu[1], acc[0], acc[1])
    }

    /// The fault law (33); `e_pos = [e1, e2]`, `e_vel = [e3, e4]`.
    #[inline]
    pub fn h_hat_dot(&self, e_pos: &Vec2, e_vel: &Vec2, y_f: &Vec2, h_hat: f64) -> f64 {
        let position = self.p11 * e_pos[0] * y_f[0] + self.p12 * e_pos[1] * y_f[1];
        let velocity = self.p21 * e_vel[0] * y_f[0] + self.p22 * e_vel[1] * y_f[1];
        match self.h_law {
            HLaw::Corrected => self.r1 * (position + velocity) - self.r2 * h_hat,
            HLaw::Printed => self.r1 * position + velocity - self.r2 * h_hat,
        }
    }

    /// The network's output `W^T S` (26) and the weight laws (34)-(35),
    /// `W_j' = Lambda_j (S e_{2+j} - lambda_j W_j)`, in one pass over W.
    #[inline]
    pub fn output_and_weights_dot<const N: usize>(
        &self,
        s: &SVector<f64, N>,
        e_vel: &Vec2,
        w: &SMatrix<f64, N, 2>,
        dw: &mut SMatrix<f64, N, 2>,
    ) -> Vec2 {
        let s: &[f64; N] = s.as_slice().try_into().expect("N nodes");
        let (gain, leak) = ([self.big_lambda1, self.big_lambda2], [self.lambda1, self.lambda2]);
        let e = [e_vel[0], e_vel[1]];
        Vec2::from(kernels::dot_and_leaky_gradient(s, e, gain, leak, w.as_slice(), dw.as_mut_slice()))
    }
}
