//! The reference x_d the helicopter tracks, and its derivatives: the
//! `[reference]` section.

use serde::{Deserialize, Serialize};

use crate::linalg::Vec2;
use crate::validate::{each, finite, non_negative, Check};

/// `x_d = offset + amplitude sin(omega t + phase)`, per channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Reference {
    /// Amplitude of the sine (rad).
    pub amplitude: [f64; 2],
    /// Angular frequency (rad/s).
    pub omega: [f64; 2],
    /// Phase at t = 0 (rad).
    pub phase: [f64; 2],
    /// Constant added (rad); a set-point is `amplitude = 0`.
    pub offset: [f64; 2],
}

impl Default for Reference {
    /// Section IV: x_d = [0.28 sin t, 0.33 sin t].
    fn default() -> Self {
        Self { amplitude: [0.28, 0.33], omega: [1.0; 2], phase: [0.0; 2], offset: [0.0; 2] }
    }
}

/// x_d and its first two derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RefSample {
    pub xd: Vec2,
    pub xd_dot: Vec2,
    pub xd_ddot: Vec2,
}

impl Reference {
    /// The section's rules.
    pub fn validate(&self) -> Check {
        for (name, v) in [("amplitude", self.amplitude), ("phase", self.phase), ("offset", self.offset)] {
            each(&format!("reference.{name}"), &v, finite)?;
        }
        each("reference.omega", &self.omega, non_negative)
    }

    /// `x_d = offset + amplitude sin(omega t + phase)` and its derivatives.
    #[inline]
    pub fn eval(&self, t: f64) -> RefSample {
        let mut r = RefSample::default();
        for j in 0..2 {
            let w = self.omega[j];
            let (s, c) = (w * t + self.phase[j]).sin_cos();
            let a = self.amplitude[j];
            r.xd[j] = self.offset[j] + a * s;
            r.xd_dot[j] = a * w * c;
            r.xd_ddot[j] = -a * w * w * s;
        }
        r
    }

    /// x_d and its first four derivatives at t (the lag-aware controllers
    /// differentiate through the rotor: `docs/ftc-machine.md`).
    #[inline]
    pub fn jet(&self, t: f64) -> [Vec2; 5] {
        let mut jet = [Vec2::zeros(); 5];
        for j in 0..2 {
            let (w, a) = (self.omega[j], self.amplitude[j]);
            let (s, c) = (w * t + self.phase[j]).sin_cos();
            jet[0][j] = self.offset[j] + a * s;
            jet[1][j] = a * w * c;
            jet[2][j] = -a * w * w * s;
            jet[3][j] = -a * w * w * w * c;
            jet[4][j] = a * w * w * w * w * s;
        }
        jet
    }
}
