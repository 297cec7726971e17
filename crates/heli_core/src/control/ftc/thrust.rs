//! The controller's model of its rotors, from `scenario.model` and its
//! `[model.rotor]` (`docs/ftc-machine.md`, "The rotor in the design"): the
//! thrust a tachometer's speed stands for, the thrust's pole and gain about
//! level hover, the amplifier voltage that gives a thrust rate at the
//! measured speed, the current and voltage limits at that speed, the
//! nominal dead-zone inverse of (8), and the speed estimate a run without
//! tachometers uses. The thrust is in volts: what (1)-(2) receive
//! ([`RotorConfig::output`]).

use crate::linalg::{Vec2, Vec4};
use crate::model::actuator::{Actuator, DeadZone, Saturation};
use crate::model::plant::PlantParams;
use crate::model::rotor::{Propeller, RotorConfig};

/// Below the thrust (V) of this speed, the quadratic propeller's slope
/// df/dw is held at its value there (at w = 0 it is 0: no thrust rate can be
/// asked through the speed).
const SLOPE_FLOOR_THRUST: f64 = 1.0;

/// The rotors as the lag-aware controllers model them.
#[derive(Debug, Clone, Copy)]
pub struct ThrustModel {
    rotor: RotorConfig,
    /// The operating point, level hover: the thrust `f0 = -B(0)^-1 A(0)` (V).
    pub f0: Vec2,
    /// The amplifier voltage that holds f0 (V).
    pub va0: Vec2,
    /// The thrust's pole (1/s) about f0 below the current limit:
    /// `f' = pole (gain va - f)` to first order.
    pub pole: Vec2,
    /// Its static gain df/dva about f0 (1 for a linear propeller).
    pub gain: Vec2,
    /// The amplifier's lag (s).
    pub amp_tau: f64,
    actuator: Actuator,
    i_max: f64,
    dz_smooth: f64,
    /// The actuator's range O(-limit), O(+limit) of (8), nominal.
    o_range: (Vec2, Vec2),
    /// The rotor state the speed estimate integrates ([`Self::advance_estimate`]).
    estimate: Vec4,
}

impl ThrustModel {
    /// The model of `model.rotor` (the motor model, as validated),
    /// with the saturation, the nominal dead zone, the current limit
    /// `i_max` (A) and the dead-zone inverse's smoothing `dz_smooth` (V).
    pub fn new(model: &PlantParams, saturation: Saturation, dead_zone: DeadZone, i_max: f64, dz_smooth: f64) -> Self {
        let rotor = model.rotor;
        let hover = model.terms(&Vec4::zeros());
        let f0 = -(hover.b_inv * hover.a);
        let limit = Vec2::from_fn(|j, _| if saturation.enabled { saturation.limit[j] } else { f64::INFINITY });
        let o_range = (dead_zone.apply(&-limit), dead_zone.apply(&limit));
        let mut m = Self {
            rotor,
            f0,
            va0: f0,
            pole: Vec2::zeros(),
            gain: Vec2::repeat(1.0),
            amp_tau: rotor.amp_tau,
            actuator: Actuator { saturation, dead_zone },
            i_max,
            dz_smooth,
            o_range,
            estimate: Vec4::zeros(),
        };
        for j in 0..2 {
            let w0 = m.speed_of(f0[j]);
            m.pole[j] = m.pole_at(w0);
            if !m.linear() {
                m.va0[j] = rotor.km * w0 + rotor.rm * m.drag(w0) / rotor.kt;
                m.gain[j] = m.slope(w0) * rotor.kt / (rotor.rm * (rotor.jm + rotor.j_prop) * m.pole[j]);
            }
        }
        m
    }

    /// The linear propeller: a constant pole and gain 1.
    fn linear(&self) -> bool {
        self.rotor.propeller == Propeller::Linear
    }

    /// The thrust (V) of a rotor speed (rad/s): what (1)-(2) receive.
    #[inline]
    pub fn thrust(&self, w: &Vec2) -> Vec2 {
        if self.linear() {
            w / self.rotor.speed_per_volt()
        } else {
            w.map(|v| self.rotor.thrust_gain * v * v.abs())
        }
    }

    /// The speed (rad/s) of a thrust (V).
    fn speed_of(&self, f: f64) -> f64 {
        if self.linear() {
            f * self.rotor.speed_per_volt()
        } else {
            f.signum() * (f.abs() / self.rotor.thrust_gain).sqrt()
        }
    }

    /// df/dw at w (floored for the quadratic propeller, [`SLOPE_FLOOR_THRUST`]).
    fn slope(&self, w: f64) -> f64 {
        if self.linear() {
            1.0 / self.rotor.speed_per_volt()
        } else {
            let floor = self.speed_of(SLOPE_FLOOR_THRUST);
            2.0 * self.rotor.thrust_gain * w.abs().max(floor)
        }
    }

    /// The propeller's drag torque (N m) at w.
    fn drag(&self, w: f64) -> f64 {
        match self.rotor.propeller {
            Propeller::Linear => self.rotor.b * w,
            Propeller::Quadratic => self.rotor.c2 * w * w.abs(),
        }
    }

    /// The speed's pole (1/s) at w: `(kt km / Rm + drag'(w)) / J`.
    fn pole_at(&self, w: f64) -> f64 {
        let r = &self.rotor;
        let drag_slope = match r.propeller {
            Propeller::Linear => r.b,
            Propeller::Quadratic => 2.0 * r.c2 * w.abs(),
        };
        (r.kt * r.km / r.rm + drag_slope) / (r.jm + r.j_prop)
    }

    /// The slower of the two rotors' poles: the design's a_m.
    pub fn a_m(&self) -> f64 {
        self.pole.min()
    }

    /// The amplifier voltage (V) that gives the thrust rate `rate` (V/s) at
    /// the measured speed w and thrust f: `f + rate / a_m` for a linear
    /// propeller (the amplifier's lag neglected), the motor's inverse
    /// `km w + Rm (J rate / f'(w) + drag(w)) / kt` for a quadratic one.
    #[inline]
    pub fn voltage_for_rate(&self, w: &Vec2, f: &Vec2, rate: &Vec2) -> Vec2 {
        if self.linear() {
            return f + rate.component_div(&self.pole);
        }
        let r = &self.rotor;
        let j = r.jm + r.j_prop;
        Vec2::from_fn(|i, _| r.km * w[i] + r.rm * (j * rate[i] / self.slope(w[i]) + self.drag(w[i])) / r.kt)
    }

    /// The amplifier command v limited to the actuator's range and to the
    /// armature current `|v - km w| <= Rm i_max` at the measured speed w.
    #[inline]
    pub fn limit(&self, v: &Vec2, w: &Vec2) -> Vec2 {
        let (o_min, o_max) = self.o_range;
        Vec2::from_fn(|j, _| {
            let emf = self.rotor.km * w[j];
            let lo = o_min[j].max(emf - self.rotor.rm * self.i_max);
            let hi = o_max[j].min(emf + self.rotor.rm * self.i_max);
            v[j].clamp(lo, hi)
        })
    }

    /// The command u whose nominal O(u) of (8) is v: `v / br + hr` right of
    /// the dead band, `v / bl + hl` left, blended by `tanh(v / dz_smooth)`
    /// across it; then the saturation.
    #[inline]
    pub fn command(&self, v: &Vec2) -> Vec2 {
        let dz = &self.actuator.dead_zone;
        let u = if dz.enabled {
            Vec2::from_fn(|j, _| {
                let weight = 0.5 * (1.0 + (v[j] / self.dz_smooth).tanh());
                weight * (v[j] / dz.br[j] + dz.hr[j]) + (1.0 - weight) * (v[j] / dz.bl[j] + dz.hl[j])
            })
        } else {
            *v
        };
        self.actuator.saturation.apply(&u)
    }

    /// The nominal O(sat(u)): what a held command u gives the amplifier.
    pub fn applied(&self, u: &Vec2) -> Vec2 {
        self.actuator.apply(u)
    }

    /// The estimated rotor speeds (rad/s), for a loop without tachometers.
    pub fn estimated_speed(&self) -> Vec2 {
        self.rotor.speed(&self.estimate, &self.rotor.output(&self.estimate, &Vec2::zeros()))
    }

    /// Advance the speed estimate over `period` (s) under the amplifier
    /// command v (forward Euler in steps of a quarter of the amplifier's lag).
    pub fn advance_estimate(&mut self, v: &Vec2, period: f64) {
        let n = (period / (0.25 * self.rotor.amp_tau)).ceil().max(1.0);
        let h = period / n;
        for _ in 0..n as usize {
            self.estimate += self.rotor.derivative(&self.estimate, v) * h;
        }
    }

    /// The speed estimate back at rest.
    pub fn reset_estimate(&mut self) {
        self.estimate = Vec4::zeros();
    }
}
