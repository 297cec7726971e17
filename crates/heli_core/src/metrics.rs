//! Run metrics, accumulated sample by sample so that a batch of runs needs no
//! stored trajectories: tracking and observer errors before and after the
//! fault, the settling of lambda_hat, peak voltages, divergence.

use crate::{Vec2, Vec4};

/// Band around lambda within which lambda_hat counts as settled (2 %).
pub const SETTLE_BAND: f64 = 0.02;

/// The metrics of one run. Entries that have no samples (e.g. after the fault
/// when Tf >= t_end) are NaN here and `None` in Python.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// RMS of x1 - x_d per channel, for t <= Tf and t > Tf.
    pub tracking_rms_pre: [f64; 2],
    pub tracking_rms_post: [f64; 2],
    pub tracking_max_pre: [f64; 2],
    pub tracking_max_post: [f64; 2],
    /// RMS of x - x_hat per component, for t <= Tf and t > Tf.
    pub observer_rms_pre: [f64; 4],
    pub observer_rms_post: [f64; 4],
    /// Time after Tf from which lambda_hat stays within 2 % of lambda; NaN if
    /// it is outside the band at the end of the run.
    pub lambda_settle_time: f64,
    /// Final lambda_hat.
    pub lambda_hat_final: f64,
    /// Peak |u| of the command and of the applied input, per channel.
    pub peak_u: [f64; 2],
    pub peak_u_applied: [f64; 2],
    pub diverged: bool,
    /// Time of divergence (NaN if none).
    pub t_diverged: f64,
    /// Last time simulated.
    pub t_last: f64,
}

/// Running sums behind [`Metrics`].
#[derive(Debug, Clone, Copy)]
pub struct MetricsAccumulator {
    tf: f64,
    lambda: f64,
    step: f64,
    n: [u64; 2],
    sq_track: [[f64; 2]; 2],
    max_track: [[f64; 2]; 2],
    sq_obs: [[f64; 4]; 2],
    last_outside: Option<f64>,
    outside_at_end: bool,
    any_post: bool,
    lambda_hat: f64,
    peak_u: [f64; 2],
    peak_u_applied: [f64; 2],
    diverged_at: Option<f64>,
    t_last: f64,
}

impl MetricsAccumulator {
    /// `step` is the time between samples (for the settle time's resolution).
    pub fn new(tf: f64, lambda: f64, step: f64) -> Self {
        Self {
            tf,
            lambda,
            step,
            n: [0; 2],
            sq_track: [[0.0; 2]; 2],
            max_track: [[0.0; 2]; 2],
            sq_obs: [[0.0; 4]; 2],
            last_outside: None,
            outside_at_end: false,
            any_post: false,
            lambda_hat: f64::NAN,
            peak_u: [0.0; 2],
            peak_u_applied: [0.0; 2],
            diverged_at: None,
            t_last: 0.0,
        }
    }

    #[inline]
    pub fn add(&mut self, t: f64, track_err: &Vec2, obs_err: &Vec4, lambda_hat: f64, u: &Vec2, u_applied: &Vec2) {
        let phase = usize::from(t > self.tf);
        self.n[phase] += 1;
        for j in 0..2 {
            self.sq_track[phase][j] += track_err[j] * track_err[j];
            self.max_track[phase][j] = self.max_track[phase][j].max(track_err[j].abs());
            self.peak_u[j] = self.peak_u[j].max(u[j].abs());
            self.peak_u_applied[j] = self.peak_u_applied[j].max(u_applied[j].abs());
        }
        for k in 0..4 {
            self.sq_obs[phase][k] += obs_err[k] * obs_err[k];
        }
        if phase == 1 {
            self.any_post = true;
            let outside = !((lambda_hat - self.lambda).abs() <= SETTLE_BAND * self.lambda);
            if outside {
                self.last_outside = Some(t);
            }
            self.outside_at_end = outside;
        }
        self.lambda_hat = lambda_hat;
        self.t_last = t;
    }

    pub fn mark_diverged(&mut self, t: f64) {
        self.diverged_at.get_or_insert(t);
        self.t_last = t;
    }

    pub fn diverged(&self) -> bool {
        self.diverged_at.is_some()
    }

    pub fn finish(&self) -> Metrics {
        let rms = |sq: f64, n: u64| if n == 0 { f64::NAN } else { (sq / n as f64).sqrt() };
        let max = |m: f64, n: u64| if n == 0 { f64::NAN } else { m };
        let settle = if !self.any_post || self.outside_at_end {
            f64::NAN
        } else {
            self.last_outside.map_or(0.0, |t| t + self.step - self.tf).max(0.0)
        };
        Metrics {
            tracking_rms_pre: std::array::from_fn(|j| rms(self.sq_track[0][j], self.n[0])),
            tracking_rms_post: std::array::from_fn(|j| rms(self.sq_track[1][j], self.n[1])),
            tracking_max_pre: std::array::from_fn(|j| max(self.max_track[0][j], self.n[0])),
            tracking_max_post: std::array::from_fn(|j| max(self.max_track[1][j], self.n[1])),
            observer_rms_pre: std::array::from_fn(|k| rms(self.sq_obs[0][k], self.n[0])),
            observer_rms_post: std::array::from_fn(|k| rms(self.sq_obs[1][k], self.n[1])),
            lambda_settle_time: settle,
            lambda_hat_final: self.lambda_hat,
            peak_u: self.peak_u,
            peak_u_applied: self.peak_u_applied,
            diverged: self.diverged_at.is_some(),
            t_diverged: self.diverged_at.unwrap_or(f64::NAN),
            t_last: self.t_last,
        }
    }
}
