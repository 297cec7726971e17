//! What the sensors give: the sensor gain fault (18), the sensors' rounding
//! and noise, and the seeded noise generator; the `[fault]` and `[sensor]`
//! sections.

use serde::{Deserialize, Serialize};

use crate::linalg::{Vec2, Vec4};
use crate::validate::{each, non_negative, positive, Check};

/// The sensor gain fault (18): `y_f = lam x1` for `t > Tf`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Fault {
    /// The sensors' gain per channel once faulty (1 = healthy), (18).
    pub lam: [f64; 2],
    /// Onset Tf (s): the fault is on for `t > Tf`, (18).
    #[serde(rename = "Tf")]
    pub tf: f64,
}

impl Default for Fault {
    /// Section IV: lam = 0.6 on both channels from Tf = 10 s.
    fn default() -> Self {
        Self { lam: [0.6; 2], tf: 10.0 }
    }
}

/// What the position sensors add to the measurement: `y_f = gain (Q(x1) + n)`
/// with Q a rounding to `resolution` and n white Gaussian noise, drawn once
/// per integration step (continuous mode) or per sample (sampled mode).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// Standard deviation of n per channel (rad); 0 = none.
    pub noise: [f64; 2],
    /// Quantisation step per channel (rad); 0 = none.
    pub resolution: [f64; 2],
    /// Seed of the noise generator ([`NoiseSource`]).
    pub seed: u64,
}

impl Default for SensorConfig {
    /// Ideal sensors, as in the paper's simulations.
    fn default() -> Self {
        Self { noise: [0.0; 2], resolution: [0.0; 2], seed: 0 }
    }
}

impl Fault {
    /// The section's rules.
    pub fn validate(&self) -> Check {
        each("fault.lam", &self.lam, positive)?;
        non_negative("fault.Tf", self.tf)
    }

    /// Whether the fault is on at time t: `t > Tf` (18).
    #[inline]
    pub fn active(&self, t: f64) -> bool {
        t > self.tf
    }

    /// The sensor gain with the fault on or off: `lam`, or 1 (healthy).
    #[inline]
    pub fn gain_in(&self, faulty: bool) -> Vec2 {
        if faulty {
            Vec2::new(self.lam[0], self.lam[1])
        } else {
            Vec2::new(1.0, 1.0)
        }
    }

    /// The sensor gain at time t: 1 (healthy) up to Tf, `lam` after.
    #[inline]
    pub fn gain(&self, t: f64) -> Vec2 {
        self.gain_in(self.active(t))
    }

    /// The faulty measurement `y_f = lam x1` of (18), (21), read by an
    /// imperfect sensor: `lam (Q(x1) + n)`.
    #[inline]
    pub fn measure(&self, t: f64, x: &Vec4, sensor: &SensorConfig, noise: &Vec2) -> Vec2 {
        self.gain(t).component_mul(&sensor.read(x, noise))
    }

    /// The scalar lambda that h_hat estimates: the mean of the channels' gains.
    pub fn lambda_target(&self) -> f64 {
        0.5 * (self.lam[0] + self.lam[1])
    }
}

/// A seeded source of the sensors' white Gaussian noise: SplitMix64 (Steele,
/// Lea and Flood 2014) for uniforms, Box-Muller for normals. Small, exact to
/// reproduce from the seed on every platform, and free of dependencies.
#[derive(Debug, Clone, Copy)]
pub struct NoiseSource {
    state: u64,
}

impl NoiseSource {
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    #[inline]
    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in (0, 1].
    #[inline]
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Two independent standard normal numbers.
    #[inline]
    pub fn normal_pair(&mut self) -> Vec2 {
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * self.uniform()).sin_cos();
        Vec2::new(r * c, r * s)
    }

    /// One draw of the sensors' noise, `sigma` per channel (none drawn when 0).
    #[inline]
    pub fn draw(&mut self, cfg: &SensorConfig) -> Vec2 {
        if cfg.noise == [0.0; 2] {
            return Vec2::zeros();
        }
        self.normal_pair().component_mul(&Vec2::from(cfg.noise))
    }
}

impl SensorConfig {
    /// The section's rules.
    pub fn validate(&self) -> Check {
        each("sensor.noise", &self.noise, non_negative)?;
        each("sensor.resolution", &self.resolution, non_negative)
    }

    /// What the encoders read: x1 rounded to `resolution` (where > 0), plus `noise`.
    #[inline]
    pub fn read(&self, x: &Vec4, noise: &Vec2) -> Vec2 {
        Vec2::from_fn(|j, _| {
            let q = self.resolution[j];
            let v = if q > 0.0 { (x[j] / q).round() * q } else { x[j] };
            v + noise[j]
        })
    }
}
