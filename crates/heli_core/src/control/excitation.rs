//! The experiments a user runs on the machine to identify it
//! (`controller.kind = "excitation"`, the `[excitation]` section,
//! `docs/identification.md`): a voltage signal of time alone, open loop,
//! under the real-time loop's usual safety (envelope, watchdog, safe stop).
//! Each rotor gets `offset + amplitude * s(t)` from `start` on, 0 V before:
//! - `"step"`: s = 1;
//! - `"chirp"`: s = sin(2 pi phi(t)), the frequency swept linearly from `f0`
//!   to `f1` over `sweep` seconds, 0 after;
//! - `"prbs"`: s = +-1, a pseudo-random binary sequence switching every
//!   `hold` seconds, seeded (band-limited by `hold`: most of its power lies
//!   below 1 / (2 hold) Hz);
//! - `"none"`: 0 V throughout, a free decay from `simulation.x0`.
//!
//! The signal is a function of t only (no state), so every RK4 stage and
//! every engine evaluates the same input.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::linalg::Vec2;
use crate::validate::{finite, non_negative, positive, Check};

/// The Aero 2 amplifier's limit (V): no excitation asks for more.
pub const AMPLIFIER_LIMIT: f64 = 24.0;

/// The shape of the excitation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Signal {
    /// A voltage step at `start`.
    Step,
    /// A linear chirp from `f0` to `f1` over `sweep` s.
    Chirp,
    /// A pseudo-random binary sequence held `hold` s at a time.
    Prbs,
    /// 0 V: a free decay.
    None,
}

/// The `[excitation]` section (`controller.kind = "excitation"`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExcitationConfig {
    /// "step", "chirp", "prbs" or "none".
    pub signal: Signal,
    /// Amplitude (V, per rotor) of the signal; `|offset| + |amplitude|` is at
    /// most the amplifier's 24 V.
    pub amplitude: [f64; 2],
    /// Offset (V, per rotor) the signal rides on from `start`.
    pub offset: [f64; 2],
    /// When the signal starts (s); 0 V before.
    pub start: f64,
    /// The chirp's first frequency (Hz).
    pub f0: f64,
    /// The chirp's last frequency (Hz), >= f0.
    pub f1: f64,
    /// The chirp's duration (s).
    pub sweep: f64,
    /// How long the PRBS holds each level (s).
    pub hold: f64,
    /// The PRBS's seed.
    pub seed: u64,
}

impl Default for ExcitationConfig {
    fn default() -> Self {
        Self {
            signal: Signal::Step,
            amplitude: [8.0, 0.0],
            offset: [0.0, 0.0],
            start: 0.0,
            f0: 0.05,
            f1: 1.0,
            sweep: 60.0,
            hold: 0.5,
            seed: 0,
        }
    }
}

/// splitmix64: a well-mixed 64-bit hash, so that the PRBS level of an
/// interval is a function of (seed, interval) alone.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl ExcitationConfig {
    /// s(tau) at tau = t - start >= 0, per rotor (module docs).
    #[inline]
    fn shape(&self, tau: f64, rotor: u64) -> f64 {
        match self.signal {
            Signal::Step => 1.0,
            Signal::None => 0.0,
            Signal::Chirp if tau <= self.sweep => {
                let phase = self.f0 * tau + 0.5 * (self.f1 - self.f0) * tau * tau / self.sweep;
                (2.0 * std::f64::consts::PI * phase).sin()
            }
            Signal::Chirp => 0.0,
            Signal::Prbs => {
                let k = (tau / self.hold).floor() as u64;
                if mix(self.seed ^ mix(k.wrapping_mul(2).wrapping_add(rotor))) & 1 == 1 {
                    1.0
                } else {
                    -1.0
                }
            }
        }
    }

    /// The command (V, per rotor) at time t.
    #[inline]
    pub fn command(&self, t: f64) -> Vec2 {
        let tau = t - self.start;
        if tau < 0.0 || self.signal == Signal::None {
            return Vec2::zeros();
        }
        Vec2::from_fn(|j, _| self.offset[j] + self.amplitude[j] * self.shape(tau, j as u64))
    }

    /// The section's rules.
    pub fn validate(&self) -> Check {
        for j in 0..2 {
            finite(&format!("excitation.amplitude[{j}]"), self.amplitude[j])?;
            finite(&format!("excitation.offset[{j}]"), self.offset[j])?;
            let peak = self.offset[j].abs() + self.amplitude[j].abs();
            if peak > AMPLIFIER_LIMIT {
                return Err(ConfigError::new(
                    "excitation.amplitude",
                    format!("{:?}", self.amplitude),
                    &format!(
                        "with excitation.offset {:?} must keep |offset| + |amplitude| <= {AMPLIFIER_LIMIT} V (the amplifier's limit) on rotor {j}",
                        self.offset
                    ),
                ));
            }
        }
        non_negative("excitation.start", self.start)?;
        non_negative("excitation.f0", self.f0)?;
        if !(self.f1 >= self.f0 && self.f1.is_finite()) {
            return Err(ConfigError::new("excitation.f1", self.f1, &format!("must be >= excitation.f0 = {}", self.f0)));
        }
        positive("excitation.sweep", self.sweep)?;
        positive("excitation.hold", self.hold)
    }
}
