//! The measured-signal fault estimator (`docs/measured-signals.md` §3): a
//! filtered-regressor normalised gradient law with projection, in place of
//! the paper's (33) when `estimator.law = "regressor"`. It uses only y_f, the
//! command (through the observer's dead-zone signal) and the model.
//!
//! In measured coordinates `y = lam x1` the plant obeys
//! `y'' + d y' + k y = lam phi + eps` (docs/measured-signals.md §2-§3; the
//! exact statement is docs/model.md, "The regressor estimator"), with `d`, `k` the
//! model's degree-1 terms and `phi = A(x) + d x2 + k x1 + B(x) O(u)` what the
//! model predicts in physical units. Filtering both sides by
//! `F(s) = omega_f^2 / (s + omega_f)^2` gives the static regression
//! `z = lam psi`, `z = F[s^2 + d s + k] y`, `psi = F[phi]`, which the law fits.
//! The `[estimator]` section chooses between the two laws.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::linalg::{Vec2, Vec4};
use crate::validate::{non_negative, positive, Check};

/// Where the fault estimate h_hat comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultLaw {
    /// The paper's law (33) (with `observer.h_law`, `r1`, `r2`).
    Paper,
    /// The filtered-regressor gradient estimator with projection of
    /// `docs/measured-signals.md` §3: needs only y_f and the command.
    Regressor,
}

/// The fault estimator: the paper's (33), or the measured-signal regressor law.
/// The other fields are the regressor law's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorConfig {
    /// Where h_hat comes from.
    pub law: FaultLaw,
    /// Corner of the filter `F(s) = omega_f^2 / (s + omega_f)^2` (rad/s).
    pub omega_f: f64,
    /// Adaptation gain of the normalised gradient.
    pub gamma: f64,
    /// Normalisation `1 + kappa |psi|^2`.
    pub kappa: f64,
    /// Lower end of the projection interval [lam_min, lam_max] for lambda_hat.
    pub lam_min: f64,
    /// Upper end of the projection interval (with `law = "regressor"`, 1/h0
    /// must lie in [lam_min, lam_max]).
    pub lam_max: f64,
    /// Largest |lambda_hat'| (1/s); 0 = no limit. The fault is a step in y_f,
    /// which the filter turns into a transient of size `omega_f^2 |dy|`; the
    /// unlimited law follows it at hundreds of 1/s (`docs/measured-signals.md` §5).
    pub rate_limit: f64,
    /// Time constant (s) that returns an integrated h_hat which stepped past
    /// the projection bounds to them (anti-windup of a discrete step).
    pub antiwindup_tau: f64,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            law: FaultLaw::Paper,
            omega_f: 10.0,
            gamma: 100.0,
            kappa: 1.0,
            lam_min: 0.2,
            lam_max: 1.0,
            rate_limit: 5.0,
            antiwindup_tau: 0.01,
        }
    }
}

/// `[F v, s F v]` per channel as the state of `F(s)`; returns its derivative
/// for the input `v` (`s^2 F v` is the derivative's second half).
#[inline]
fn filter_rate(w: f64, f: &Vec4, v: &Vec2) -> Vec4 {
    let acc = |j: usize| w * w * (v[j] - f[j]) - 2.0 * w * f[2 + j];
    Vec4::new(f[2], f[3], acc(0), acc(1))
}

impl EstimatorConfig {
    /// The section's own rules (those that involve the observer's h0 or the
    /// run's step are `Scenario::validate`'s).
    pub fn validate(&self) -> Check {
        positive("estimator.omega_f", self.omega_f)?;
        positive("estimator.gamma", self.gamma)?;
        non_negative("estimator.kappa", self.kappa)?;
        positive("estimator.lam_min", self.lam_min)?;
        positive("estimator.lam_max", self.lam_max)?;
        if self.lam_min >= self.lam_max {
            return Err(ConfigError::new(
                "estimator.lam_min",
                self.lam_min,
                &format!("must be < estimator.lam_max = {}", self.lam_max),
            ));
        }
        non_negative("estimator.rate_limit", self.rate_limit)?;
        positive("estimator.antiwindup_tau", self.antiwindup_tau)
    }

    /// The h_hat the controller uses: the integrated state projected onto
    /// `[1 / lam_max, 1 / lam_min]` (a state that a discrete step carried past
    /// a bound is returned to it by `antiwindup_tau`, see [`Self::h_rate`]).
    #[inline]
    pub fn projected_h(&self, h_raw: f64) -> f64 {
        h_raw.clamp(1.0 / self.lam_max, 1.0 / self.lam_min)
    }

    /// The time derivative of [`Self::projected_h`] for a state moving at
    /// `h_raw_dot`: that rate inside the bounds, or on a bound moving inwards;
    /// 0 beyond a bound or on it moving outwards.
    #[inline]
    pub fn projected_h_rate(&self, h_raw: f64, h_raw_dot: f64) -> f64 {
        let (lo, hi) = (1.0 / self.lam_max, 1.0 / self.lam_min);
        if h_raw < lo || h_raw > hi || (h_raw == lo && h_raw_dot < 0.0) || (h_raw == hi && h_raw_dot > 0.0) {
            0.0
        } else {
            h_raw_dot
        }
    }

    /// The filters' initial state for a first measurement `y0`, the history
    /// before t0 taken as rest at y0: `F y = y0` and `F phi = h0 k y0`, what
    /// the model predicts at rest (`phi = k x1`), so that `eps(0) = 0`.
    pub fn initial_filters(&self, y0: &Vec2, k: &Vec2, h0: f64) -> (Vec4, Vec4) {
        let phi0 = k.component_mul(y0) * h0;
        (Vec4::new(y0[0], y0[1], 0.0, 0.0), Vec4::new(phi0[0], phi0[1], 0.0, 0.0))
    }

    /// The derivative of the h_hat state. One lambda for both channels (the
    /// paper's scalar h): the two regressions are stacked,
    /// `lam_hat' = Proj(sat(gamma sum_i psi_i eps_i / (1 + kappa |psi|^2)))`,
    /// `eps_i = z_i - lam_hat psi_i`, and `h_hat' = -h_hat^2 lam_hat'`; `sat`
    /// bounds the rate by `rate_limit` (where > 0). It reads the filters'
    /// states only, not the prediction phi, so it does not depend on u.
    #[inline]
    pub fn h_rate(&self, y_f: &Vec2, (d, k): (Vec2, Vec2), filt_y: &Vec4, filt_phi: &Vec4, h_raw: f64) -> f64 {
        let dy = filter_rate(self.omega_f, filt_y, y_f);
        let (fy, sfy) = (Vec2::new(filt_y[0], filt_y[1]), Vec2::new(filt_y[2], filt_y[3]));
        let z = Vec2::new(dy[2], dy[3]) + d.component_mul(&sfy) + k.component_mul(&fy);
        let psi = Vec2::new(filt_phi[0], filt_phi[1]);
        let h = self.projected_h(h_raw);
        let lam = 1.0 / h;
        let eps = z - psi * lam;
        let mut g = self.gamma * psi.dot(&eps) / (1.0 + self.kappa * psi.norm_squared());
        if self.rate_limit > 0.0 {
            g = g.clamp(-self.rate_limit, self.rate_limit);
        }
        // Projection, tested on h (clamped to exactly its bounds) so that 1/h
        // rounding cannot miss a bound.
        if (h <= 1.0 / self.lam_max && g > 0.0) || (h >= 1.0 / self.lam_min && g < 0.0) {
            g = 0.0;
        }
        -h * h * g + (h - h_raw) / self.antiwindup_tau
    }

    /// The derivatives of the filters `F y` and `F phi` for the inputs y_f, phi.
    #[inline]
    pub fn filter_rates(&self, y_f: &Vec2, phi: &Vec2, filt_y: &Vec4, filt_phi: &Vec4) -> (Vec4, Vec4) {
        (filter_rate(self.omega_f, filt_y, y_f), filter_rate(self.omega_f, filt_phi, phi))
    }
}
