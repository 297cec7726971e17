//! The rotors between the actuator and the plant: the `[plant.rotor]` section
//! (`docs/twin.md`). Off (the paper's presets), the plant's inputs of (1)-(2)
//! are the actuator output `o = O(sat(u))` of (8) at once. On, each rotor is
//! either a first-order lag of `tau` on o (`model = "lag"`, for sensitivity
//! studies) or a DC motor and propeller (`model = "motor"`, the `aero2_twin`
//! set): the amplifier's voltage follows o with the lag `amp_tau` and limits
//! the armature current to `i_peak`; the armature circuit is quasi-static,
//! `i = (v - km w) / Rm` (its time constant `Lm / Rm` = 0.14 ms is below the
//! amplifier's lag and the integration step, `docs/twin.md`); the rotor speed
//! obeys `(Jm + J_prop) w' = kt i - b w`; the thrust is linear in w and scaled
//! so that at steady state the plant sees o: it receives `w / w_per_volt`,
//! `w_per_volt = kt / (Rm b + kt km)`, and the torque per volt of a held o
//! is the plant's Kpp, Kpy, Kyp, Kyy of (1)-(2).
//!
//! The rotor states `r = [v0, v1, w0, w1]` (V, rad/s; the lag keeps its
//! output in v) are integrated with the plant's; off, their derivative is
//! zero, so they stay at 0 and the plant's states are bit for bit those of
//! a run without them.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::linalg::{Vec2, Vec4};
use crate::validate::{non_negative, positive, Check};

/// What stands for the rotors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RotorModel {
    /// The plant receives o at once, as in (1)-(2).
    Off,
    /// A first-order lag of `tau` on o.
    Lag,
    /// DC motor, amplifier lag and current limit, propeller (module docs).
    Motor,
}

impl RotorModel {
    /// The name as the configuration spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Off => "off",
            Self::Lag => "lag",
            Self::Motor => "motor",
        }
    }
}

/// How the propeller turns speed into thrust, and how the air drags on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Propeller {
    /// Drag `b w`; the plant receives `w / w_per_volt` (thrust linear in w,
    /// scaled so that a held o gives o at steady state).
    Linear,
    /// Drag `c2 w |w|`; the plant receives `thrust_gain w |w|` (thrust
    /// quadratic in w, as a propeller's is; `docs/identification.md`).
    Quadratic,
}

/// The `[plant.rotor]` section: one parameter set for both rotors (the Aero 2's
/// two motors and propellers are alike). Defaults: off; the numbers are the
/// Aero 2 manual's (Rm, kt, km, Lm, Jm, i_peak) and the fit to the measured
/// 8 V step (J_prop, b, amp_tau; `docs/twin.md`, `tools/fit_rotor.py`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RotorConfig {
    /// "off", "lag" or "motor".
    pub model: RotorModel,
    /// Time constant (s) of the lag model: the first-order fit of the
    /// measured step (`docs/twin.md`).
    pub tau: f64,
    /// Armature resistance (ohm), Aero 2 manual.
    #[serde(rename = "Rm")]
    pub rm: f64,
    /// Torque constant (N m/A), Aero 2 manual.
    pub kt: f64,
    /// Back-EMF constant (V s/rad), Aero 2 manual.
    pub km: f64,
    /// Armature inductance (H), Aero 2 manual; only checked: the current is
    /// quasi-static, which needs `Lm / Rm <= amp_tau / 10`.
    #[serde(rename = "Lm")]
    pub lm: f64,
    /// Motor rotor inertia (kg m^2), Aero 2 manual.
    #[serde(rename = "Jm")]
    pub jm: f64,
    /// Propeller inertia (kg m^2), fitted to the measured step.
    #[serde(rename = "J_prop")]
    pub j_prop: f64,
    /// Viscous drag of motor and propeller (N m s/rad), fitted to the step's
    /// final current.
    pub b: f64,
    /// Time constant (s) of the amplifier's voltage response, fitted to the
    /// step's first 40 ms.
    pub amp_tau: f64,
    /// The amplifier's peak current (A), Aero 2 manual: `|i| <= i_peak`.
    pub i_peak: f64,
    /// The propeller's law (motor model): "linear" (drag `b w`, thrust linear
    /// in w) or "quadratic" (drag `c2 w |w|`, thrust `thrust_gain w |w|`).
    pub propeller: Propeller,
    /// Quadratic drag of the propeller (N m s^2/rad^2), `propeller = "quadratic"`:
    /// identified on a real Aero 2 (`docs/identification.md`).
    pub c2: f64,
    /// What (1)-(2) receive per w |w| (V s^2/rad^2), `propeller = "quadratic"`:
    /// the equivalent voltage of the thrust, so that Kpp, Kpy, Kyp, Kyy stay
    /// torques per volt (the default makes the identified rotor's 8 V steady
    /// state 8 V).
    pub thrust_gain: f64,
    /// The amplifier's slew-rate limit (V/s), `|v'| <= slew` (motor model);
    /// 0 = none. A real Aero 2's current ramps at a constant rate for its
    /// first 30 ms (`docs/identification.md`).
    pub slew: f64,
}

impl RotorConfig {
    /// Off, with the Aero 2's numbers in place.
    pub const fn off() -> Self {
        Self {
            model: RotorModel::Off,
            tau: 0.177,
            rm: 8.4,
            kt: 0.042,
            km: 0.042,
            lm: 1.16e-3,
            jm: 4.0e-6,
            j_prop: 3.66e-5,
            b: 3.03e-5,
            amp_tau: 0.0081,
            i_peak: 2.0,
            propeller: Propeller::Linear,
            c2: 1.9245e-7,
            thrust_gain: 3.0446e-4,
            slew: 0.0,
        }
    }

    /// The Aero 2's motors and propellers (the `aero2_twin` set).
    pub const fn aero2_twin() -> Self {
        Self { model: RotorModel::Motor, ..Self::off() }
    }

    /// The rotors identified on a real Aero 2's 8 V step (the
    /// `aero2_identified_twin` set, `docs/identification.md`): an effective
    /// armature resistance (motor and amplifier), the amplifier's slew limit,
    /// a quadratic propeller.
    pub const fn aero2_identified() -> Self {
        Self {
            model: RotorModel::Motor,
            rm: 9.9678,
            j_prop: 3.2922e-5,
            amp_tau: 0.0015,
            propeller: Propeller::Quadratic,
            c2: 1.9247e-7,
            thrust_gain: 3.0446e-4,
            slew: 329.06,
            ..Self::off()
        }
    }

    /// The section's rules; `at` names the plant section (`"plant"`, `"model"`).
    pub fn validate(&self, at: &str) -> Check {
        let f = |name: &str| format!("{at}.rotor.{name}");
        positive(&f("tau"), self.tau)?;
        positive(&f("Rm"), self.rm)?;
        positive(&f("kt"), self.kt)?;
        positive(&f("km"), self.km)?;
        positive(&f("Lm"), self.lm)?;
        positive(&f("Jm"), self.jm)?;
        non_negative(&f("J_prop"), self.j_prop)?;
        non_negative(&f("b"), self.b)?;
        positive(&f("amp_tau"), self.amp_tau)?;
        positive(&f("i_peak"), self.i_peak)?;
        non_negative(&f("c2"), self.c2)?;
        positive(&f("thrust_gain"), self.thrust_gain)?;
        non_negative(&f("slew"), self.slew)?;
        if self.model == RotorModel::Motor && self.lm / self.rm > self.amp_tau / 10.0 {
            return Err(ConfigError::new(
                f("Lm"),
                self.lm,
                &format!(
                    "gives an electrical time constant Lm / Rm = {} s above amp_tau / 10 = {} s: the quasi-static armature current needs it far below",
                    self.lm / self.rm,
                    self.amp_tau / 10.0
                ),
            ));
        }
        Ok(())
    }

    /// Whether the rotors are modelled at all.
    #[inline]
    pub fn is_on(&self) -> bool {
        self.model != RotorModel::Off
    }

    /// The steady-state rotor speed per volt (rad/s/V) without the current
    /// limit: `kt / (Rm b + kt km)`.
    #[inline]
    pub fn speed_per_volt(&self) -> f64 {
        self.kt / (self.rm * self.b + self.kt * self.km)
    }

    /// The armature currents (A) at the rotor state r, limited to `i_peak`
    /// (motor model; zero otherwise).
    #[inline]
    pub fn current(&self, r: &Vec4) -> Vec2 {
        if self.model != RotorModel::Motor {
            return Vec2::zeros();
        }
        let limit = self.i_peak;
        Vec2::from_fn(|j, _| ((r[j] - self.km * r[2 + j]) / self.rm).clamp(-limit, limit))
    }

    /// The rotor speeds (rad/s): the motor model's w; otherwise the speed the
    /// plant's input `o_plant` stands for at steady state.
    #[inline]
    pub fn speed(&self, r: &Vec4, o_plant: &Vec2) -> Vec2 {
        match self.model {
            RotorModel::Motor => Vec2::new(r[2], r[3]),
            _ => o_plant * self.speed_per_volt(),
        }
    }

    /// The plant's input for the rotor state r (what replaces o in (1)-(2)).
    #[inline]
    pub fn output(&self, r: &Vec4, o: &Vec2) -> Vec2 {
        match self.model {
            RotorModel::Off => *o,
            RotorModel::Lag => Vec2::new(r[0], r[1]),
            RotorModel::Motor => match self.propeller {
                Propeller::Linear => Vec2::new(r[2], r[3]) / self.speed_per_volt(),
                Propeller::Quadratic => Vec2::new(r[2] * r[2].abs(), r[3] * r[3].abs()) * self.thrust_gain,
            },
        }
    }

    /// The propeller's drag torque (N m) at speed w.
    #[inline]
    fn drag(&self, w: f64) -> f64 {
        match self.propeller {
            Propeller::Linear => self.b * w,
            Propeller::Quadratic => self.c2 * w * w.abs(),
        }
    }

    /// The amplifier voltage's rate towards o, within the slew limit.
    #[inline]
    fn amplifier(&self, o: f64, v: f64) -> f64 {
        let rate = (o - v) / self.amp_tau;
        if self.slew > 0.0 {
            rate.clamp(-self.slew, self.slew)
        } else {
            rate
        }
    }

    /// The rotor states' derivative under the actuator output o (zero when off).
    #[inline]
    pub fn derivative(&self, r: &Vec4, o: &Vec2) -> Vec4 {
        match self.model {
            RotorModel::Off => Vec4::zeros(),
            RotorModel::Lag => Vec4::new((o[0] - r[0]) / self.tau, (o[1] - r[1]) / self.tau, 0.0, 0.0),
            RotorModel::Motor => {
                let i = self.current(r);
                let j = self.jm + self.j_prop;
                Vec4::new(
                    self.amplifier(o[0], r[0]),
                    self.amplifier(o[1], r[1]),
                    (self.kt * i[0] - self.drag(r[2])) / j,
                    (self.kt * i[1] - self.drag(r[3])) / j,
                )
            }
        }
    }
}

impl Default for RotorConfig {
    fn default() -> Self {
        Self::off()
    }
}
