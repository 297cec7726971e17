//! The 2-DOF helicopter, (1)-(7), with the corrected shape of A(x) (docs/errata.md, erratum 1):
//! its parameters ([`PlantParams`], the `[plant]` and `[model]` sections), its dynamics, and
//! the state the plant integrates with its rotors ([`PlantState`]).

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::integrate::ode::OdeState;
use crate::linalg::{Mat2, Vec2, Vec4};
use crate::model::pivot::{PivotConfig, StopsConfig};
use crate::model::rotor::RotorConfig;
use crate::validate::{finite, non_negative, positive, Check};

/// Parameters of the 2-DOF helicopter, (1)-(2). Channel 0 is pitch (theta),
/// channel 1 yaw (psi); the inputs are the two rotors' voltages in that order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantParams {
    /// Mass of the body (kg), (1)-(2).
    pub m: f64,
    /// Gravitational acceleration G (m/s^2) of the term `-m G l cos(theta)` of (1).
    #[serde(rename = "G")]
    pub g: f64,
    /// Distance from the pivot to the centre of mass (m), (1)-(2): the `m l^2`
    /// of the inertia terms a12, a22 of (7).
    pub l: f64,
    /// Moment of inertia about the pitch axis (kg m^2), (1): `a12 = Jp + m l^2` (7).
    #[serde(rename = "Jp")]
    pub jp: f64,
    /// Moment of inertia about the yaw axis (kg m^2), (2): `a22 = Jy + m l^2 cos^2(theta)` (7).
    #[serde(rename = "Jy")]
    pub jy: f64,
    /// Pitch torque per volt of the pitch rotor (N m/V), (1); B(x) of (6) holds Kpp / a12.
    #[serde(rename = "Kpp")]
    pub kpp: f64,
    /// Pitch torque per volt of the yaw rotor (N m/V), (1); B(x) of (6) holds Kpy / a12.
    #[serde(rename = "Kpy")]
    pub kpy: f64,
    /// Yaw torque per volt of the pitch rotor (N m/V), (2); B(x) of (6) holds Kyp / a22.
    #[serde(rename = "Kyp")]
    pub kyp: f64,
    /// Yaw torque per volt of the yaw rotor (N m/V), (2); B(x) of (6) holds Kyy / a22.
    #[serde(rename = "Kyy")]
    pub kyy: f64,
    /// Viscous friction about the pitch axis (N m s/rad), the `-Dpp theta'` of (1).
    #[serde(rename = "Dpp")]
    pub dpp: f64,
    /// Viscous friction about the yaw axis (N m s/rad), the `-Dyy psi'` of (2).
    #[serde(rename = "Dyy")]
    pub dyy: f64,
    /// Pitch stiffness (N m/rad), `-Ksp theta` in a11; absent from (1), Quanser's
    /// Aero 2 model has it.
    #[serde(rename = "Ksp")]
    pub ksp: f64,
    /// Include the gravity term `-m G l cos(theta)` of (1) as printed.
    pub gravity: bool,
    /// Amplitude (rad/s^2, per channel) of the model uncertainty Delta A of (4)
    /// (see [`PlantParams::uncertainty_term`]).
    pub uncertainty: f64,
    /// The rotors between the actuator and (1)-(2), `[plant.rotor]` (off: the
    /// inputs of (1)-(2) are O(sat(u)) at once; `docs/twin.md`).
    pub rotor: RotorConfig,
    /// Pitch torques a real pivot shows beyond (1): gravity about a centre of
    /// mass below it, a bias, quadratic damping (`[plant.pivot]`; none by
    /// default; `docs/identification.md`).
    pub pivot: PivotConfig,
    /// The pitch travel's hard limits (`[plant.stops]`; off by default).
    pub stops: StopsConfig,
    /// The 1-DOF configuration: yaw locked, psi and psi' held at their
    /// initial values (false: the 2-DOF helicopter of (1)-(2)).
    pub yaw_lock: bool,
}

impl PlantParams {
    /// Section IV of the paper. m, Jp, Jy, l are Aero 2 values; the thrust and
    /// friction constants are the first-generation Aero's (docs/errata.md).
    pub const fn paper() -> Self {
        Self {
            m: 1.0750,
            g: 9.81,
            l: 0.0025,
            jp: 0.0232,
            jy: 0.0238,
            kpp: 0.0011,
            kpy: 0.0021,
            kyp: -0.0027,
            kyy: 0.0022,
            dpp: 0.0071,
            dyy: 0.0220,
            ksp: 0.0,
            gravity: true,
            uncertainty: 0.0,
            rotor: RotorConfig::off(),
            pivot: PivotConfig::none(),
            stops: StopsConfig::off(),
            yaw_lock: false,
        }
    }

    /// Quanser's identified Aero 2 (`aero2_parameters.m`, `aero2_parameters_id.m`
    /// of Quanser_Academic_Resources): Mb = 1.07 kg, Dm = 2.4 mm, Jp, Jy from CAD,
    /// identified Kpp, Kyy, Kpy, Kyp, Dp, Dy and the pitch stiffness Ksp. Quanser's
    /// model carries gravity in Ksp, so the cos(theta) term of (1) is off.
    pub const fn aero2() -> Self {
        Self {
            m: 1.07,
            g: 9.81,
            l: 0.0024,
            jp: 0.0232,
            jy: 0.0238,
            kpp: 0.00321,
            kpy: 0.00137,
            kyp: -0.00319,
            kyy: 0.00610,
            dpp: 0.00199,
            dyy: 0.00192,
            ksp: 0.00744,
            gravity: false,
            uncertainty: 0.0,
            rotor: RotorConfig::off(),
            pivot: PivotConfig::none(),
            stops: StopsConfig::off(),
            yaw_lock: false,
        }
    }

    /// The virtual Aero 2 that behaves like the machine: [`Self::aero2`] with
    /// its rotors modelled (motor, amplifier, propeller; `docs/twin.md`).
    pub const fn aero2_twin() -> Self {
        Self { rotor: RotorConfig::aero2_twin(), ..Self::aero2() }
    }

    /// A real Aero 2 identified from its own recording (`docs/identification.md`,
    /// `heli identify`): the 8 V pitch run of one machine with its yaw locked.
    /// Identified: the pivot's gravity `KG`, the bias holding the body on its
    /// lower stop, the viscous `Dpp` and quadratic `Dq` damping and the pitch
    /// rotor's thrust (here its 8 V secant, torque per volt); held: the CAD
    /// inertia Jp (the pitch data identify torques over Jp, not Jp) and the
    /// stops at half the measured travel. Not identified, Quanser's
    /// [`Self::aero2`] values: everything of the yaw axis and of the yaw-side
    /// rotor (Jy, Kpy, Kyp, Kyy, Dyy). The yaw is free here (a 2-DOF machine);
    /// the recording's 1-DOF configuration is `yaw_lock = true`. The values are
    /// `heli identify`'s on the shipped recording (`tests/test_identify.py`
    /// checks that it gives them again); the thrust and the bias are
    /// identified only in combination there (their correlation is 0.998: the
    /// lift-off time splits them), the rest within a few per cent.
    pub const fn aero2_identified() -> Self {
        Self {
            l: 0.0027474,
            kpp: 0.0074966,
            dpp: 0.0012501,
            ksp: 0.0,
            pivot: PivotConfig { kg: 0.028839, theta0: 0.0, bias: 0.068169, dq: 0.016531 },
            stops: StopsConfig { enabled: true, lower: -0.8585, upper: 0.8585, ..StopsConfig::off() },
            ..Self::aero2()
        }
    }

    /// [`Self::aero2_identified`] with its identified rotors: the motor model
    /// with the amplifier's slew limit, an effective armature resistance and
    /// a quadratic propeller (`docs/identification.md`).
    pub const fn aero2_identified_twin() -> Self {
        Self { rotor: RotorConfig::aero2_identified(), ..Self::aero2_identified() }
    }

    /// The names of [`Self::named`].
    pub const NAMES: [&'static str; 5] = ["paper", "aero2", "aero2_twin", "aero2_identified", "aero2_identified_twin"];

    /// A named parameter set: the paper's, Quanser's, the twins' ([`Self::NAMES`]).
    pub fn named(name: &str) -> Option<Self> {
        Some(match name {
            "paper" => Self::paper(),
            "aero2" => Self::aero2(),
            "aero2_twin" => Self::aero2_twin(),
            "aero2_identified" => Self::aero2_identified(),
            "aero2_identified_twin" => Self::aero2_identified_twin(),
            _ => return None,
        })
    }

    /// The section's rules; `at` names it in errors (`"plant"` or `"model"`).
    pub fn validate(&self, at: &str) -> Check {
        let f = |name: &str| format!("{at}.{name}");
        positive(&f("m"), self.m)?;
        non_negative(&f("G"), self.g)?;
        non_negative(&f("l"), self.l)?;
        positive(&f("Jp"), self.jp)?;
        positive(&f("Jy"), self.jy)?;
        for (name, v) in [("Kpp", self.kpp), ("Kpy", self.kpy), ("Kyp", self.kyp), ("Kyy", self.kyy)] {
            finite(&f(name), v)?;
        }
        non_negative(&f("Dpp"), self.dpp)?;
        non_negative(&f("Dyy"), self.dyy)?;
        non_negative(&f("Ksp"), self.ksp)?;
        non_negative(&f("uncertainty"), self.uncertainty)?;
        self.rotor.validate(at)?;
        self.pivot.validate(at)?;
        self.stops.validate(at)?;
        // B(x) of (6) is invertible for every theta iff the thrust matrix is.
        let det = self.kpp * self.kyy - self.kpy * self.kyp;
        if det == 0.0 {
            return Err(ConfigError::new(
                format!("{at}.Kpp"),
                self.kpp,
                "with Kyy, Kpy, Kyp must give an invertible B(x) (Kpp*Kyy - Kpy*Kyp != 0)",
            ));
        }
        Ok(())
    }
}

impl Default for PlantParams {
    fn default() -> Self {
        Self::paper()
    }
}

/// A(x), B(x) and B(x)^-1 at one state, from one evaluation of sin/cos(theta).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantTerms {
    pub a: Vec2,
    pub b: Mat2,
    pub b_inv: Mat2,
}

impl PlantParams {
    /// The inertia terms `a12 = Jp + m l^2` and `a22 = Jy + m l^2 cos^2(theta)`
    /// of (7), with c = cos(theta).
    #[inline]
    fn inertia(&self, c: f64) -> (f64, f64) {
        let ml2 = self.m * self.l * self.l;
        (self.jp + ml2, self.jy + ml2 * c * c)
    }

    /// The drift `A(x) = [a11/a12, a21/a22]` of (6)-(7), with s, c = sin, cos(theta).
    #[inline]
    fn drift_sc(&self, x: &Vec4, s: f64, c: f64) -> Vec2 {
        let (theta, theta_dot, psi_dot) = (x[0], x[2], x[3]);
        let ml2 = self.m * self.l * self.l;
        let gravity = if self.gravity { self.m * self.g * self.l * c } else { 0.0 };
        let mut a11 = -gravity - self.ksp * theta - self.dpp * theta_dot - ml2 * psi_dot * psi_dot * s * c;
        if self.pivot.is_on() {
            a11 += self.pivot.torque(theta, theta_dot);
        }
        let a21 = -self.dyy * psi_dot + 2.0 * ml2 * theta_dot * psi_dot * s * c;
        let (a12, a22) = self.inertia(c);
        Vec2::new(a11 / a12, a21 / a22)
    }

    /// B(x) of (6) and its inverse in closed form (`validate` guarantees
    /// Kpp Kyy - Kpy Kyp != 0), with c = cos(theta).
    #[inline]
    fn input_matrices(&self, c: f64) -> (Mat2, Mat2) {
        let (a12, a22) = self.inertia(c);
        let det = self.kpp * self.kyy - self.kpy * self.kyp;
        let b = Mat2::new(self.kpp / a12, self.kpy / a12, self.kyp / a22, self.kyy / a22);
        let b_inv = Mat2::new(self.kyy * a12, -self.kpy * a22, -self.kyp * a12, self.kpp * a22) / det;
        (b, b_inv)
    }

    /// The degree-1 terms of A(x) at theta = 0, `A(x) = -d x2 - k x1 + ...`:
    /// `d = [Dpp / a12, Dyy / a22(0)]`, `k = [Ksp / a12, 0]`. They look the same
    /// at every sensor scale (`docs/measured-signals.md` §2.2).
    pub fn linear_part(&self) -> (Vec2, Vec2) {
        let (a12, a22) = self.inertia(1.0);
        let ksp = if self.pivot.is_on() { self.ksp + self.pivot.stiffness() } else { self.ksp };
        (Vec2::new(self.dpp / a12, self.dyy / a22), Vec2::new(ksp / a12, 0.0))
    }

    /// A(x), B(x), B(x)^-1 at x, (6)-(7).
    #[inline]
    pub fn terms(&self, x: &Vec4) -> PlantTerms {
        let (s, c) = x[0].sin_cos();
        let (b, b_inv) = self.input_matrices(c);
        PlantTerms { a: self.drift_sc(x, s, c), b, b_inv }
    }

    /// The model uncertainty Delta A(x) of (4): the paper never states its own,
    /// so this is a smooth function bounded by `uncertainty` in each channel:
    /// `a [tanh(theta_dot) cos(psi), sin(theta) tanh(psi_dot)]`.
    #[inline]
    pub fn uncertainty_term(&self, x: &Vec4) -> Vec2 {
        if self.uncertainty == 0.0 {
            return Vec2::zeros();
        }
        let a = self.uncertainty;
        Vec2::new(a * x[2].tanh() * x[1].cos(), a * x[0].sin() * x[3].tanh())
    }

    /// The true plant `x' = [x2, A(x) + B(x) o + Delta A(x)]`, (3)-(4), for the
    /// actuator output `o = O(u)`.
    #[inline]
    pub fn derivative(&self, x: &Vec4, o: &Vec2) -> Vec4 {
        self.disturbed_derivative(x, o, &Vec2::zeros())
    }

    /// [`Self::derivative`] with an external torque `tau` (N m, pitch and yaw:
    /// the wind of `docs/wind.md`) added to (1)-(2), so divided by a12, a22 of
    /// (7) as the rotors' torques are. A zero torque adds nothing (not even
    /// +0.0), so a run without wind is bit-identical to one before it existed.
    #[inline]
    pub fn disturbed_derivative(&self, x: &Vec4, o: &Vec2, tau: &Vec2) -> Vec4 {
        let (s, c) = x[0].sin_cos();
        let (b, _) = self.input_matrices(c);
        let mut acc = self.drift_sc(x, s, c) + b * o + self.uncertainty_term(x);
        if *tau != Vec2::zeros() {
            let (a12, a22) = self.inertia(c);
            acc += Vec2::new(tau[0] / a12, tau[1] / a22);
        }
        if self.stops.enabled {
            acc[0] += self.stops.torque(x[0], x[2]) / self.inertia(c).0;
        }
        if self.yaw_lock {
            return Vec4::new(x[2], 0.0, acc[0], 0.0);
        }
        Vec4::new(x[2], x[3], acc[0], acc[1])
    }
}

/// The plant's and the rotors' states: what the sampled mode and the virtual
/// Aero 2 integrate between two commands.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantState {
    /// (theta, psi, theta', psi') of (1)-(2).
    pub x: Vec4,
    /// The rotor states [v0, v1, w0, w1] (`model/rotor.rs`).
    pub r: Vec4,
}

impl PlantState {
    /// At x with the rotors at rest.
    pub fn at_rest(x: Vec4) -> Self {
        Self { x, r: Vec4::zeros() }
    }

    /// The derivative under the actuator output o: (3)-(4) with the plant's
    /// input [`RotorConfig::output`], and the rotors'.
    #[inline]
    pub fn derivative(&self, plant: &PlantParams, o: &Vec2) -> Self {
        self.disturbed_derivative(plant, o, &Vec2::zeros())
    }

    /// [`Self::derivative`] with the external torque `tau` (the wind,
    /// `docs/wind.md`) added to (1)-(2).
    pub fn disturbed_derivative(&self, plant: &PlantParams, o: &Vec2, tau: &Vec2) -> Self {
        let rotor = &plant.rotor;
        Self { x: plant.disturbed_derivative(&self.x, &rotor.output(&self.r, o), tau), r: rotor.derivative(&self.r, o) }
    }
}

impl OdeState for PlantState {
    #[inline]
    fn set_axpy(&mut self, base: &Self, h: f64, k: &Self) {
        self.x = base.x + k.x * h;
        self.r = base.r + k.r * h;
    }
    #[inline]
    fn add_scaled(&mut self, h: f64, k: &Self) {
        self.x += k.x * h;
        self.r += k.r * h;
    }
}
