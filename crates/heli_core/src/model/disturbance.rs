//! The wind of Section V ("an industrial fan ... to generate wind
//! disturbances"): a torque added to (1)-(2) per channel, the `[disturbance]`
//! section, and its seeded generator ([`Wind`]). `docs/wind.md` gives the model,
//! the reasons for the defaults and how the noise grid meets the integrators.
//!
//! The gust is a first-order (Dryden-like) filtered white noise, an
//! Ornstein-Uhlenbeck process g with corner frequency f_c and stationary
//! standard deviation sigma (the amplitude), discretised exactly on its own
//! grid of step Δ (`sample_dt`):
//!
//! `g_{k+1} = a g_k + sqrt(1 - a^2) sigma w_k`, `a = exp(-2 pi f_c Δ)`, w_k ~ N(0, 1),
//!
//! with g_0 drawn from the stationary law N(0, sigma^2). The torque
//! `tau = mean + g_k` is held over `[k Δ, (k + 1) Δ)`: piecewise constant, its
//! jumps on the grid, which the simulator makes step boundaries.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::integrate::ode::Rk4;
use crate::linalg::Vec2;
use crate::model::plant::PlantParams;
use crate::model::plant::PlantState;
use crate::model::signals::NoiseSource;
use crate::validate::whole_ratio;
use crate::validate::{each, finite, non_negative, positive, Check};

/// The largest `bandwidth * sample_dt`: ten grid steps per 1/f_c at least, so
/// that the held samples' spectrum is the first-order one up to f_c and
/// beyond (the hold's sinc^2 is within 1 - (pi 0.1)^2 / 3 = 0.97 at f_c = 1 / (10 Δ)).
pub const MAX_BANDWIDTH_STEP: f64 = 0.1;

/// XORed into the seed before the generator starts, so that a wind and a
/// sensor noise with the same seed draw different numbers.
const WIND_STREAM: u64 = 0x5749_4E44_5F47_5553; // "WIND_GUS"

/// What kind of wind acts on the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DisturbanceKind {
    /// No external torque: (1)-(2) as printed.
    None,
    /// Gusts: `mean` plus the first-order filtered noise of the module docs.
    Gusts,
}

/// The `[disturbance]` section: an external torque added to (1) (pitch) and
/// (2) (yaw), divided by the inertias a12, a22 of (7) as the rotors' torques are.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DisturbanceConfig {
    /// `"none"` (default) or `"gusts"`.
    pub kind: DisturbanceKind,
    /// Stationary standard deviation of the gust torque per channel (N m):
    /// about 13 % (pitch) and 7 % (yaw) of the torque of 24 V on Quanser's
    /// identified Aero 2 (`docs/wind.md`).
    pub amplitude: [f64; 2],
    /// Corner frequency f_c of the first-order gust spectrum (Hz): a fan's
    /// jet, V / (2 pi L) with V about 3 m/s and L about 0.5 m (`docs/wind.md`).
    pub bandwidth: f64,
    /// Steady torque per channel (N m) added to the gusts; it depends on where
    /// the fan stands, which the paper does not say: 0 by default.
    pub mean: [f64; 2],
    /// Seed of the gusts' generator (independent of `sensor.seed`).
    pub seed: u64,
    /// Step Δ of the noise grid (s): the torque is held over each
    /// `[k Δ, (k + 1) Δ)`. A whole multiple of the simulator's step (dt with
    /// RK4, record_dt with dp5, 1 / sample_rate when sampled), and at most
    /// `MAX_BANDWIDTH_STEP / bandwidth`.
    pub sample_dt: f64,
}

impl Default for DisturbanceConfig {
    /// No wind; the gust parameters are those of `docs/wind.md`.
    fn default() -> Self {
        Self {
            kind: DisturbanceKind::None,
            amplitude: [0.01, 0.01],
            bandwidth: 1.0,
            mean: [0.0, 0.0],
            seed: 0,
            sample_dt: 0.01,
        }
    }
}

impl DisturbanceConfig {
    /// The section's own rules (the grid's fit to the run's step is in
    /// [`Self::validate_grid`]).
    pub fn validate(&self) -> Check {
        each("disturbance.amplitude", &self.amplitude, non_negative)?;
        each("disturbance.mean", &self.mean, finite)?;
        positive("disturbance.bandwidth", self.bandwidth)?;
        positive("disturbance.sample_dt", self.sample_dt)?;
        if self.bandwidth * self.sample_dt > MAX_BANDWIDTH_STEP {
            return Err(ConfigError::new(
                "disturbance.sample_dt",
                self.sample_dt,
                &format!(
                    "must be <= {MAX_BANDWIDTH_STEP} / disturbance.bandwidth = {} s (ten grid steps per \
                     1 / bandwidth, so that the grid resolves the gusts)",
                    MAX_BANDWIDTH_STEP / self.bandwidth
                ),
            ));
        }
        Ok(())
    }

    /// Whether a torque acts at all: gusts with a non-zero amplitude or mean.
    /// A zero wind leaves a run bit-identical to one without the section.
    pub fn active(&self) -> bool {
        self.kind == DisturbanceKind::Gusts && (self.amplitude != [0.0; 2] || self.mean != [0.0; 2])
    }

    /// The rule between the grid and the run's step `step` (s): the grid
    /// points must be step boundaries. Returns the steps per grid interval.
    pub fn validate_grid(&self, step: f64) -> Result<u64, ConfigError> {
        whole_ratio(self.sample_dt, step).ok_or_else(|| {
            ConfigError::new(
                "disturbance.sample_dt",
                self.sample_dt,
                &format!(
                    "must be a whole multiple of the simulator's step {step} s (simulation.dt with rk4, \
                 simulation.record_dt with dp5, 1 / sample_rate when sampled): the torque's jumps \
                 must fall on step boundaries"
                ),
            )
        })
    }

    /// The lag-one coefficient `a = exp(-2 pi f_c Δ)` of the discretised gust.
    pub fn lag_one(&self) -> f64 {
        (-std::f64::consts::TAU * self.bandwidth * self.sample_dt).exp()
    }
}

/// The gusts of a [`DisturbanceConfig`], interval by interval: deterministic
/// for a seed, a fixed-size state (no allocation), one normal pair drawn per
/// grid interval whatever executes the run.
#[derive(Debug, Clone, Copy)]
pub struct Wind {
    active: bool,
    mean: Vec2,
    sigma: Vec2,
    a: f64,
    /// sqrt(1 - a^2), the innovation's scale relative to sigma.
    b: f64,
    rng: NoiseSource,
    /// The gust g_k of the current interval.
    gust: Vec2,
    /// k: the current interval is `[k Δ, (k + 1) Δ)`.
    interval: u64,
    sample_dt: f64,
}

impl Wind {
    /// The wind at interval 0, g_0 drawn from the stationary law.
    pub fn new(cfg: &DisturbanceConfig) -> Self {
        let a = cfg.lag_one();
        let mut rng = NoiseSource::new(cfg.seed ^ WIND_STREAM);
        let sigma = Vec2::from(cfg.amplitude);
        let active = cfg.active();
        let gust = if active { rng.normal_pair().component_mul(&sigma) } else { Vec2::zeros() };
        Self {
            active,
            mean: Vec2::from(cfg.mean),
            sigma,
            a,
            b: (1.0 - a * a).sqrt(),
            rng,
            gust,
            interval: 0,
            sample_dt: cfg.sample_dt,
        }
    }

    /// Whether any torque acts (see [`DisturbanceConfig::active`]).
    #[inline]
    pub fn active(&self) -> bool {
        self.active
    }

    /// The torque (N m, pitch and yaw) held over the current interval; zero when inactive.
    #[inline]
    pub fn torque(&self) -> Vec2 {
        if self.active {
            self.mean + self.gust
        } else {
            Vec2::zeros()
        }
    }

    /// The index k of the current interval.
    #[inline]
    pub fn interval(&self) -> u64 {
        self.interval
    }

    /// The end of the current interval, `(k + 1) Δ` (s).
    #[inline]
    pub fn next_change(&self) -> f64 {
        (self.interval + 1) as f64 * self.sample_dt
    }

    /// Move to the next interval: `g_{k+1} = a g_k + sqrt(1 - a^2) sigma w_k`.
    #[inline]
    pub fn next(&mut self) {
        self.interval += 1;
        if self.active {
            let w = self.rng.normal_pair();
            self.gust = self.gust * self.a + (w * self.b).component_mul(&self.sigma);
        }
    }

    /// Hold the actuator output `o` on `plant` from `t0` for `duration` s, in
    /// equal RK4 sub-steps of at most `dt` within each piece between the
    /// wind's grid points (the torque held on each, the grid crossed at its
    /// points): what a plant advanced over arbitrary spans needs (the virtual
    /// Aero 2). Without a wind, the span is stepped whole, as it was before
    /// the wind existed (the same sub-steps, bit for bit).
    #[allow(clippy::too_many_arguments)]
    pub fn hold(
        &mut self,
        plant: &PlantParams,
        x: &mut PlantState,
        rk: &mut Rk4<PlantState>,
        o: &Vec2,
        t0: f64,
        duration: f64,
        dt: f64,
    ) {
        if !self.active {
            substeps(plant, x, rk, o, &Vec2::zeros(), duration, dt);
            return;
        }
        let t1 = t0 + duration;
        let mut t = t0;
        loop {
            // A grid point within rounding of the span's end is reached.
            let change = self.next_change();
            let reaches = change <= t1 + 1e-9 * self.sample_dt;
            let end = if reaches { change.max(t) } else { t1 };
            if end > t {
                substeps(plant, x, rk, o, &self.torque(), end - t, dt);
            }
            if !reaches {
                return;
            }
            self.next();
            t = end;
            if t >= t1 {
                return;
            }
        }
    }
}

/// `span` s of the plant under `o` and the torque `tau`, in equal RK4
/// sub-steps of at most `dt`.
fn substeps(
    plant: &PlantParams,
    x: &mut PlantState,
    rk: &mut Rk4<PlantState>,
    o: &Vec2,
    tau: &Vec2,
    span: f64,
    dt: f64,
) {
    let n = (span / dt).ceil().max(1.0) as usize;
    let h = span / n as f64;
    for _ in 0..n {
        rk.step(|_, y: &PlantState, dy: &mut PlantState| *dy = y.disturbed_derivative(plant, o, tau), 0.0, x, h, false);
    }
}

#[cfg(test)]
mod tests;
