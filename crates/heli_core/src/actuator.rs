//! What stands between the command u and the plant: the amplifier's
//! saturation, then the motor's asymmetric dead zone (8).

use crate::config::{DeadZone, Saturation};
use crate::Vec2;

impl DeadZone {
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
