//! Run metrics, accumulated sample by sample so that a batch of runs needs no
//! stored trajectories: tracking and observer errors before and after the
//! fault, the settling of lambda_hat, peak voltages, divergence. What each
//! is called, its components and units: `metric_table.rs`.

use crate::control::controller::NetworkTerms;
use crate::linalg::{Vec2, Vec4};
use crate::simulator::divergence::Divergence;

/// Band around lambda within which lambda_hat counts as settled (2 %).
pub const SETTLE_BAND: f64 = 0.02;

/// The metrics of one run. Entries that have no samples (e.g. after the fault
/// when Tf >= t_end) are NaN here and `None` in Python.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// RMS of x1 - x_d per channel, for t <= Tf and t > Tf, over the
    /// instants of the record_dt grid (as are the maxima and the observer's).
    pub tracking_rms_pre: [f64; 2],
    pub tracking_rms_post: [f64; 2],
    pub tracking_max_pre: [f64; 2],
    pub tracking_max_post: [f64; 2],
    /// RMS of x - x_hat per component, for t <= Tf and t > Tf.
    pub observer_rms_pre: [f64; 4],
    pub observer_rms_post: [f64; 4],
    /// Time after Tf from which lambda_hat stays within 2 % of lambda; NaN if
    /// it is outside the band at the end of the run. The last entry into the
    /// band is located by linear interpolation between the samples on either
    /// side of it, so it converges with the step (to O(h^2)) rather than
    /// sitting on the sample grid.
    pub lambda_settle_time: f64,
    /// Final lambda_hat.
    pub lambda_hat_final: f64,
    /// Peak |u| of the command and of the applied input, per channel.
    pub peak_u: [f64; 2],
    pub peak_u_applied: [f64; 2],
    /// The networks' activity (`docs/networks.md`), per channel: the RMS of
    /// the controller network's effect on the command (u less u with W3^T S
    /// taken out of gamma) over the RMS of u, and the RMS of the observer
    /// network's W^T S over the RMS of x_hat2'. NaN where there is no such
    /// network, or no evaluation was recorded (a log).
    pub controller_network_share: [f64; 2],
    pub observer_network_share: [f64; 2],
    /// Peak and mean over the run (the record_dt grid) of max_i S_i, per network.
    pub controller_activation_peak: f64,
    pub controller_activation_mean: f64,
    pub observer_activation_peak: f64,
    pub observer_activation_mean: f64,
    pub diverged: bool,
    /// Time of divergence (NaN if none).
    pub t_diverged: f64,
    /// The bound a diverged run broke, its value and the bound.
    pub divergence: Option<Divergence>,
    /// Last time simulated.
    pub t_last: f64,
}

/// Running sums behind the networks' metrics.
#[derive(Debug, Clone, Copy, Default)]
struct NetworkSums {
    n: u64,
    sq_u_effect: [f64; 2],
    sq_u: [f64; 2],
    sq_obs_term: [f64; 2],
    sq_obs_rate: [f64; 2],
    peak: [f64; 2],
    sum: [f64; 2],
}

impl NetworkSums {
    fn add(&mut self, u: &Vec2, net: &NetworkTerms) {
        self.n += 1;
        for j in 0..2 {
            let effect = u[j] - net.u_without_controller_net[j];
            self.sq_u_effect[j] += effect * effect;
            self.sq_u[j] += u[j] * u[j];
            self.sq_obs_term[j] += net.observer_term[j] * net.observer_term[j];
            self.sq_obs_rate[j] += net.observer_rate[j] * net.observer_rate[j];
        }
        for (k, s) in [net.controller_peak, net.observer_peak].into_iter().enumerate() {
            self.peak[k] = self.peak[k].max(s);
            self.sum[k] += s;
        }
    }

    /// (controller share, observer share, [peak, mean] per network).
    fn finish(&self) -> ([f64; 2], [f64; 2], [[f64; 2]; 2]) {
        let ratio = |a: f64, b: f64| if self.n == 0 || b == 0.0 { f64::NAN } else { (a / b).sqrt() };
        let ctrl = std::array::from_fn(|j| ratio(self.sq_u_effect[j], self.sq_u[j]));
        let obs = std::array::from_fn(|j| ratio(self.sq_obs_term[j], self.sq_obs_rate[j]));
        let stats = std::array::from_fn(|k| {
            if self.n == 0 || self.sum[k].is_nan() {
                [f64::NAN; 2]
            } else {
                [self.peak[k], self.sum[k] / self.n as f64]
            }
        });
        (ctrl, obs, stats)
    }
}

/// Raise the peaks `[|u|, |u_applied|]` per channel to this evaluation's.
#[inline]
pub fn raise_peaks(peaks: &mut [Vec2; 2], u: &Vec2, u_applied: &Vec2) {
    for j in 0..2 {
        peaks[0][j] = peaks[0][j].max(u[j].abs());
        peaks[1][j] = peaks[1][j].max(u_applied[j].abs());
    }
}

/// Running sums behind [`Metrics`].
#[derive(Debug, Clone, Copy)]
pub struct MetricsAccumulator {
    tf: f64,
    lambda: f64,
    n: [u64; 2],
    sq_track: [[f64; 2]; 2],
    max_track: [[f64; 2]; 2],
    sq_obs: [[f64; 4]; 2],
    /// The last entry into the band after Tf (interpolated).
    last_entry: Option<f64>,
    /// The previous post-fault sample: its time and its distance outside
    /// the band, `|lambda_hat - lambda| - band lambda` (> 0 outside).
    previous: Option<(f64, f64)>,
    outside_at_end: bool,
    any_post: bool,
    lambda_hat: f64,
    peak_u: [f64; 2],
    peak_u_applied: [f64; 2],
    networks: NetworkSums,
    diverged_at: Option<(f64, Divergence)>,
    t_last: f64,
}

impl MetricsAccumulator {
    pub fn new(tf: f64, lambda: f64) -> Self {
        Self {
            tf,
            lambda,
            n: [0; 2],
            sq_track: [[0.0; 2]; 2],
            max_track: [[0.0; 2]; 2],
            sq_obs: [[0.0; 4]; 2],
            last_entry: None,
            previous: None,
            outside_at_end: false,
            any_post: false,
            lambda_hat: f64::NAN,
            peak_u: [0.0; 2],
            peak_u_applied: [0.0; 2],
            networks: NetworkSums::default(),
            diverged_at: None,
            t_last: 0.0,
        }
    }

    /// One instant from the states it is made of: the tracking error
    /// `x1 - x_d` and the observer error `x - x_hat`, then [`Self::add`].
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn add_states(
        &mut self,
        t: f64,
        record: bool,
        x: &Vec4,
        x_hat: &Vec4,
        x_d: &Vec2,
        lambda_hat: f64,
        u: &Vec2,
        u_applied: &Vec2,
    ) {
        let track = Vec2::new(x[0], x[1]) - x_d;
        self.add(t, record, &track, &(x - x_hat), lambda_hat, u, u_applied);
    }

    /// One instant: its errors, lambda_hat and voltages.
    ///
    /// `record`: t is an instant of the `record_dt` grid. The RMS and maxima
    /// of the tracking and observer errors are taken over those instants only,
    /// the same at every step size, so that they converge with the
    /// integrator's order; the peaks of u (set by the narrow spike at Tf) and
    /// the settling of lambda_hat see every step.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &mut self,
        t: f64,
        record: bool,
        track_err: &Vec2,
        obs_err: &Vec4,
        lambda_hat: f64,
        u: &Vec2,
        u_applied: &Vec2,
    ) {
        let phase = usize::from(t > self.tf);
        for j in 0..2 {
            self.peak_u[j] = self.peak_u[j].max(u[j].abs());
            self.peak_u_applied[j] = self.peak_u_applied[j].max(u_applied[j].abs());
        }
        if record {
            self.n[phase] += 1;
            for j in 0..2 {
                self.sq_track[phase][j] += track_err[j] * track_err[j];
                self.max_track[phase][j] = self.max_track[phase][j].max(track_err[j].abs());
            }
            for k in 0..4 {
                self.sq_obs[phase][k] += obs_err[k] * obs_err[k];
            }
        }
        if phase == 1 {
            self.any_post = true;
            let distance = (lambda_hat - self.lambda).abs() - SETTLE_BAND * self.lambda;
            let outside = !(distance <= 0.0); // a NaN lambda_hat is outside
            if let Some((t0, d0)) = self.previous.filter(|&(_, d0)| d0 > 0.0 && !outside) {
                // Entered the band between t0 and t: where the distance's chord is 0.
                let frac = if d0.is_finite() { d0 / (d0 - distance) } else { 1.0 };
                self.last_entry = Some(t0 + (t - t0) * frac);
            }
            self.previous = Some((t, if distance.is_nan() { f64::INFINITY } else { distance }));
            self.outside_at_end = outside;
        }
        self.lambda_hat = lambda_hat;
        self.t_last = t;
    }

    /// Peaks of |u| and |u_applied| seen by the integrator between samples
    /// (a step's first stage: the faulty one at Tf, the adaptive steps).
    #[inline]
    pub fn add_peaks(&mut self, peaks: &[Vec2; 2]) {
        for j in 0..2 {
            self.peak_u[j] = self.peak_u[j].max(peaks[0][j]);
            self.peak_u_applied[j] = self.peak_u_applied[j].max(peaks[1][j]);
        }
    }

    /// The networks' terms at an instant of the record_dt grid (see
    /// [`Metrics::controller_network_share`]).
    #[inline]
    pub fn add_networks(&mut self, u: &Vec2, net: &NetworkTerms) {
        self.networks.add(u, net);
    }

    pub fn mark_diverged(&mut self, t: f64, why: Divergence) {
        self.diverged_at.get_or_insert((t, why));
        self.t_last = t;
    }

    pub fn diverged(&self) -> bool {
        self.diverged_at.is_some()
    }

    pub fn finish(&self) -> Metrics {
        let rms = |sq: f64, n: u64| if n == 0 { f64::NAN } else { (sq / n as f64).sqrt() };
        let max = |m: f64, n: u64| if n == 0 { f64::NAN } else { m };
        let (ctrl_share, obs_share, [ctrl_stats, obs_stats]) = self.networks.finish();
        let settle = if !self.any_post || self.outside_at_end {
            f64::NAN
        } else {
            self.last_entry.map_or(0.0, |t| t - self.tf).max(0.0)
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
            controller_network_share: ctrl_share,
            observer_network_share: obs_share,
            controller_activation_peak: ctrl_stats[0],
            controller_activation_mean: ctrl_stats[1],
            observer_activation_peak: obs_stats[0],
            observer_activation_mean: obs_stats[1],
            diverged: self.diverged_at.is_some(),
            t_diverged: self.diverged_at.map_or(f64::NAN, |(t, _)| t),
            divergence: self.diverged_at.map(|(_, why)| why),
            t_last: self.t_last,
        }
    }
}

#[cfg(test)]
mod tests;
