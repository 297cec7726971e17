//! What a real Aero 2 shows about its pitch pivot beyond (1): the
//! `[plant.pivot]` torques (gravity about a centre of mass below the pivot,
//! a constant bias torque, quadratic damping) and the `[plant.stops]`, the
//! hard limits of the pitch travel (`docs/identification.md`). Each is off by
//! default: zero torques and no stops, so that a run of the paper's presets
//! does the same arithmetic as before they existed.
//!
//! Identified on a real machine (`docs/identification.md`): the body swings
//! like a pendulum about level (`KG sin(theta - theta0)`, the centre of mass
//! below the pivot), a constant torque `bias` holds it on its lower stop at
//! 0 V, and its damping grows with amplitude (`Dq theta' |theta'|`). The
//! record rules out static friction at the pivot: the fit drives it to zero,
//! and the rotor lag with the bias explains the late lift-off, so heli has
//! no stiction term.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::validate::{finite, non_negative, positive, Check};

/// The `[plant.pivot]` section: pitch torques (N m) added to (1). All zero by
/// default (none).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PivotConfig {
    /// Gravity about the pivot (N m), `-KG sin(theta - theta0)` in (1): `m g d`
    /// for a centre of mass a distance d below the pivot; 0 = none.
    #[serde(rename = "KG")]
    pub kg: f64,
    /// The pitch angle (rad) at which the centre of mass hangs straight below
    /// the pivot (0: level; another value is an unbalanced body).
    pub theta0: f64,
    /// A constant pitch torque (N m), `-bias` in (1): positive pulls the body
    /// down (towards negative theta); 0 = none.
    pub bias: f64,
    /// Quadratic damping (N m s^2/rad^2), `-Dq theta' |theta'|` in (1), beside
    /// the viscous Dpp; 0 = none.
    #[serde(rename = "Dq")]
    pub dq: f64,
}

impl PivotConfig {
    /// None of the torques.
    pub const fn none() -> Self {
        Self { kg: 0.0, theta0: 0.0, bias: 0.0, dq: 0.0 }
    }

    /// Whether any torque is set (off: the plant's arithmetic is untouched).
    #[inline]
    pub fn is_on(&self) -> bool {
        self.kg != 0.0 || self.bias != 0.0 || self.dq != 0.0
    }

    /// The pitch torque (N m) at theta, theta'.
    #[inline]
    pub fn torque(&self, theta: f64, theta_dot: f64) -> f64 {
        -self.kg * (theta - self.theta0).sin() - self.bias - self.dq * theta_dot * theta_dot.abs()
    }

    /// Its degree-1 part at theta = 0: `-KG cos(theta0) theta` (the stiffness
    /// it adds, N m/rad).
    #[inline]
    pub fn stiffness(&self) -> f64 {
        self.kg * self.theta0.cos()
    }

    /// The section's rules; `at` names the plant section.
    pub fn validate(&self, at: &str) -> Check {
        let f = |name: &str| format!("{at}.pivot.{name}");
        non_negative(&f("KG"), self.kg)?;
        finite(&f("theta0"), self.theta0)?;
        finite(&f("bias"), self.bias)?;
        non_negative(&f("Dq"), self.dq)
    }
}

impl Default for PivotConfig {
    fn default() -> Self {
        Self::none()
    }
}

/// The `[plant.stops]` section: the pitch travel's hard limits. Contact is a
/// one-sided spring-damper that pushes and never pulls, critically damped by
/// default (it does not bounce: an inelastic stop in effect), so a body at
/// rest on a stop leaves it freely once the torques lift it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StopsConfig {
    /// Whether the stops act (off by default: the paper's plant travels freely).
    pub enabled: bool,
    /// The lower stop (rad): the Aero 2's travel between its stops is about
    /// 1.72 rad, ±0.86 about level.
    pub lower: f64,
    /// The upper stop (rad).
    pub upper: f64,
    /// Contact stiffness (N m/rad): at 1000 a body resting on a stop sinks
    /// in by its holding torque / 1000 (about 0.05 mrad on the Aero 2).
    pub stiffness: f64,
    /// Contact damping (N m s/rad): `2 sqrt(stiffness Jp)` damps the contact
    /// critically (9.6 for the Aero 2's Jp).
    pub damping: f64,
}

impl StopsConfig {
    /// Off, with the Aero 2's travel and a critically damped contact in place.
    pub const fn off() -> Self {
        Self { enabled: false, lower: -0.86, upper: 0.86, stiffness: 1000.0, damping: 9.6 }
    }

    /// The contact torque (N m) at theta, theta' (zero between the stops).
    #[inline]
    pub fn torque(&self, theta: f64, theta_dot: f64) -> f64 {
        if !self.enabled {
            0.0
        } else if theta < self.lower {
            (self.stiffness * (self.lower - theta) - self.damping * theta_dot).max(0.0)
        } else if theta > self.upper {
            (self.stiffness * (self.upper - theta) - self.damping * theta_dot).min(0.0)
        } else {
            0.0
        }
    }

    /// Whether theta is past a stop (in contact).
    #[inline]
    pub fn in_contact(&self, theta: f64) -> bool {
        self.enabled && (theta < self.lower || theta > self.upper)
    }

    /// The section's rules; `at` names the plant section.
    pub fn validate(&self, at: &str) -> Check {
        let f = |name: &str| format!("{at}.stops.{name}");
        finite(&f("lower"), self.lower)?;
        finite(&f("upper"), self.upper)?;
        if self.lower >= self.upper {
            return Err(ConfigError::new(
                f("lower"),
                self.lower,
                &format!("must be below stops.upper = {}", self.upper),
            ));
        }
        positive(&f("stiffness"), self.stiffness)?;
        non_negative(&f("damping"), self.damping)
    }
}

impl Default for StopsConfig {
    fn default() -> Self {
        Self::off()
    }
}
