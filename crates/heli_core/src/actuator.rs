//! What stands between the command u and the plant: the amplifier's
//! saturation, then the motor's asymmetric dead zone (8); the `[saturation]`,
//! `[dead_zone]` and `[model_dead_zone]` sections.

use serde::{Deserialize, Serialize};

use crate::validate::{each, non_negative, non_positive, positive, Check};
use crate::Vec2;

/// The asymmetric dead zone (8), per channel (pitch, yaw):
/// `O(u) = br (u - hr)` for `u >= hr`, `0` for `hl < u < hr`, `bl (u - hl)` for `u <= hl`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DeadZone {
    /// Apply (8); when false, O is the identity.
    pub enabled: bool,
    /// Slope right of the dead band (V/V), (8).
    pub br: [f64; 2],
    /// Slope left of the dead band (V/V), (8).
    pub bl: [f64; 2],
    /// Right break point (V), where the dead band ends, (8).
    pub hr: [f64; 2],
    /// Left break point (V, <= 0), where the dead band begins, (8).
    pub hl: [f64; 2],
}

impl Default for DeadZone {
    /// Section IV: br = 1.5, bl = 1.45, hr = 0.5, hl = -0.4 on both channels.
    fn default() -> Self {
        Self { enabled: true, br: [1.5; 2], bl: [1.45; 2], hr: [0.5; 2], hl: [-0.4; 2] }
    }
}

/// The amplifier's voltage limit, per channel (Section V: [-24 V, 24 V]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Saturation {
    /// Clamp the command; when false, it passes unchanged.
    pub enabled: bool,
    /// Largest |u| per channel (V): `u_sat = clamp(u, -limit, limit)`.
    pub limit: [f64; 2],
}

impl Default for Saturation {
    /// Off, as in the paper's simulations; the Aero 2's range is +-24 V.
    fn default() -> Self {
        Self { enabled: false, limit: [24.0; 2] }
    }
}

impl DeadZone {
    /// The section's rules; `at` names it in errors (`"dead_zone"` or `"model_dead_zone"`).
    pub fn validate(&self, at: &str) -> Check {
        each(&format!("{at}.br"), &self.br, positive)?;
        each(&format!("{at}.bl"), &self.bl, positive)?;
        each(&format!("{at}.hr"), &self.hr, non_negative)?;
        each(&format!("{at}.hl"), &self.hl, non_positive)
    }

    /// O(u) of (8), per channel; the identity when disabled.
    #[inline]
    pub fn apply(&self, u: &Vec2) -> Vec2 {
        if !self.enabled {
            return *u;
        }
        Vec2::from_fn(|j, _| {
            let v = u[j];
            if v >= self.hr[j] {
                self.br[j] * (v - self.hr[j])
            } else if v <= self.hl[j] {
                self.bl[j] * (v - self.hl[j])
            } else {
                0.0
            }
        })
    }
}

impl Saturation {
    /// The section's rules.
    pub fn validate(&self) -> Check {
        each("saturation.limit", &self.limit, positive)
    }

    /// `clamp(u, -limit, limit)` per channel; the identity when disabled.
    #[inline]
    pub fn apply(&self, u: &Vec2) -> Vec2 {
        if !self.enabled {
            return *u;
        }
        Vec2::from_fn(|j, _| u[j].clamp(-self.limit[j], self.limit[j]))
    }
}

/// Saturation followed by the dead zone: `u_applied = O(sat(u))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    pub saturation: Saturation,
    pub dead_zone: DeadZone,
}

impl Actuator {
    #[inline]
    pub fn apply(&self, u: &Vec2) -> Vec2 {
        self.dead_zone.apply(&self.saturation.apply(u))
    }
}
