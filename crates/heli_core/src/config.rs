//! The scenario: every parameter and option of a run, as plain data.
//!
//! The fields mirror `docs/scenario.md` and the Python dataclasses of
//! `heli.config` key for key; the names are the paper's (`P11`, `Kpp`, `Tf`).
//! Legality is decided in one place, [`Scenario::validate`] (`validate.rs`).

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// Node counts for which the Python bindings instantiate the fixed-size core:
/// 256 (the paper's simulations) and 55 (its experiments).
pub const SUPPORTED_NODES: [usize; 2] = [55, 256];

/// Parameters of the 2-DOF helicopter, (1)-(2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantParams {
    pub m: f64,
    #[serde(rename = "G")]
    pub g: f64,
    pub l: f64,
    #[serde(rename = "Jp")]
    pub jp: f64,
    #[serde(rename = "Jy")]
    pub jy: f64,
    #[serde(rename = "Kpp")]
    pub kpp: f64,
    #[serde(rename = "Kpy")]
    pub kpy: f64,
    #[serde(rename = "Kyp")]
    pub kyp: f64,
    #[serde(rename = "Kyy")]
    pub kyy: f64,
    #[serde(rename = "Dpp")]
    pub dpp: f64,
    #[serde(rename = "Dyy")]
    pub dyy: f64,
    /// Pitch stiffness (N m/rad), absent from (1); Quanser's Aero 2 model has it.
    #[serde(rename = "Ksp")]
    pub ksp: f64,
    /// Include the gravity term `-m G l cos(theta)` of (1) as printed.
    pub gravity: bool,
    /// Amplitude of the model uncertainty Delta A of (4) (see `plant.rs`).
    pub uncertainty: f64,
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
        }
    }
}

impl Default for PlantParams {
    fn default() -> Self {
        Self::paper()
    }
}

/// The asymmetric dead zone (8), per channel (pitch, yaw).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DeadZone {
    pub enabled: bool,
    pub br: [f64; 2],
    pub bl: [f64; 2],
    pub hr: [f64; 2],
    pub hl: [f64; 2],
}

impl Default for DeadZone {
    /// Section IV: br = 1.5, bl = 1.45, hr = 0.5, hl = -0.4 on both channels.
    fn default() -> Self {
        Self { enabled: true, br: [1.5; 2], bl: [1.45; 2], hr: [0.5; 2], hl: [-0.4; 2] }
    }
}

/// The amplifier's voltage limit, per channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Saturation {
    pub enabled: bool,
    pub limit: [f64; 2],
}

impl Default for Saturation {
    /// Off, as in the paper's simulations; the Aero 2's range is +-24 V.
    fn default() -> Self {
        Self { enabled: false, limit: [24.0; 2] }
    }
}

/// The sensor gain fault (18): `y_f = lam x1` for `t > Tf`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Fault {
    pub lam: [f64; 2],
    #[serde(rename = "Tf")]
    pub tf: f64,
}

impl Default for Fault {
    fn default() -> Self {
        Self { lam: [0.6; 2], tf: 10.0 }
    }
}

/// How the centres of an RBF network are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    Grid,
    Diagonal,
    Explicit,
}

/// One RBF network (16): centres and width.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkConfig {
    pub layout: Layout,
    pub half_range: Vec<f64>,
    pub width: f64,
    /// Only for `layout = "explicit"`: one row of `inputs` numbers per node.
    #[serde(default)]
    pub centres: Vec<Vec<f64>>,
}

impl NetworkConfig {
    fn grid(half_range: Vec<f64>, width: f64) -> Self {
        Self { layout: Layout::Grid, half_range, width, centres: Vec::new() }
    }
}

/// How the Gaussians' exponentials are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExpKind {
    /// The vectorised polynomial of `fastexp.rs` (a few ulp from `f64::exp`).
    Fast,
    /// The standard library's `f64::exp`.
    Libm,
}

/// The two networks: the observer's (26), on x_hat, and the controller's (51), on X.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RbfConfig {
    pub nodes: usize,
    pub exp: ExpKind,
    pub observer: NetworkConfig,
    pub controller: NetworkConfig,
}

impl Default for RbfConfig {
    /// The paper states neither centres nor widths. These are chosen from the
    /// envelope the inputs visit in the presets (x_d = 0.28 / 0.33 sin t:
    /// angles within about 0.35 rad, rates within about 0.4 rad/s), so that
    /// max_i S_i stays of order 0.1 to 1 along a run: the observer's 4^4 grid
    /// on +-0.4 rad / +-0.5 rad/s with width 0.4, the controller's 2^8 grid on
    /// +-0.2 rad / +-0.25 rad/s with width 0.7 (`docs/networks.md` gives the
    /// activations measured in the presets).
    fn default() -> Self {
        let obs = vec![0.4, 0.4, 0.5, 0.5];
        let half = [0.2, 0.2, 0.25, 0.25];
        let ctrl = [half, half].concat();
        Self {
            nodes: 256,
            exp: ExpKind::Fast,
            observer: NetworkConfig::grid(obs, 0.4),
            controller: NetworkConfig::grid(ctrl, 0.7),
        }
    }
}

/// Which reading of the bracket of (33) (docs/errata.md, erratum 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HLaw {
    /// r1 multiplies all four terms, as (36) requires.
    Corrected,
    /// r1 multiplies only the first two terms, as printed.
    Printed,
}

/// Where a signal that no sensor gives comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PositionError {
    /// e1, e2 = x1 - x_hat1 from the true state (the paper's simulation).
    Truth,
    /// The output-injection error h_hat y_f - x_hat1.
    Innovation,
}

/// e5 of (45)-(48).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocityError {
    /// e5 = x2 - x_hat2 from the true state.
    Truth,
    /// Dropped (taken as 0).
    Zero,
}

/// e3, e4 of (33)-(35).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObserverVelocityError {
    /// e3, e4 = x2 - x_hat2 from the true state.
    Truth,
    /// Dropped (taken as 0).
    Zero,
    /// The output-injection error `h_hat y_f - x_hat1` in place of e3, e4
    /// (`docs/measured-signals.md` §1).
    Innovation,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeadZoneSignal {
    /// The dead zone's true output O(u), as (22)-(23) print it.
    Truth,
    /// The command u itself (the dead zone ignored).
    Command,
    /// The nominal dead zone (8) with the parameters of `[model_dead_zone]`,
    /// applied after the known saturation: `O_nom(sat(u))`.
    Nominal,
}

/// The adaptive observer (22)-(24) and its laws (33)-(35).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObserverConfig {
    #[serde(rename = "P11")]
    pub p11: f64,
    #[serde(rename = "P12")]
    pub p12: f64,
    #[serde(rename = "P21")]
    pub p21: f64,
    #[serde(rename = "P22")]
    pub p22: f64,
    #[serde(rename = "Lambda1")]
    pub big_lambda1: f64,
    #[serde(rename = "Lambda2")]
    pub big_lambda2: f64,
    pub lambda1: f64,
    pub lambda2: f64,
    pub r1: f64,
    pub r2: f64,
    pub h0: f64,
    pub x_hat0: [f64; 4],
    pub h_law: HLaw,
    pub e_pos: PositionError,
    pub e_vel: ObserverVelocityError,
    pub dead_zone_signal: DeadZoneSignal,
}

impl Default for ObserverConfig {
    /// Section IV.A.
    fn default() -> Self {
        Self {
            p11: 500.0,
            p12: 500.0,
            p21: 1.0,
            p22: 1.0,
            big_lambda1: 15.0,
            big_lambda2: 15.0,
            lambda1: 0.1,
            lambda2: 0.1,
            r1: 0.8,
            r2: 0.01,
            h0: 1.0,
            x_hat0: [0.0; 4],
            h_law: HLaw::Corrected,
            e_pos: PositionError::Truth,
            e_vel: ObserverVelocityError::Truth,
            dead_zone_signal: DeadZoneSignal::Truth,
        }
    }
}

/// Which controller closes the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// (43)-(57).
    Proposed,
    /// The adaptive dead-zone compensation controller (65)-(67).
    Comparison,
    /// (43)-(57) with h_hat frozen at h0: the fault is not estimated.
    NoFaultCompensation,
}

/// Sign of `c2 z2` in gamma (53), (66) (docs/errata.md, erratum 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum C2Sign {
    /// `+ c2 z2`, what (54) and (60) need.
    Lyapunov,
    /// `- c2 z2`, as printed.
    Printed,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Alpha1Dot {
    /// Differentiate (48) analytically; the algebraic loop through O(u) is
    /// solved by fixed-point passes.
    Analytic,
    /// A first-order command filter of alpha1.
    Filter,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Z1Source {
    /// z1 = h_hat y_f - x_d: (43) less its unknown term.
    HhatYf,
    /// z1 = x1 - x_d from the true state.
    Truth,
}

/// How the analytic alpha1' differentiates z1 (`docs/errata.md`, "alpha1'").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Z1Dot {
    /// The derivative of the z1 that is computed: for `z1 = "hhat_yf"`,
    /// `(h_hat y_f)' - x_d' = h_hat' y_f + h_hat y_f' - x_d'`, with y_f' from
    /// `controller.yf_dot`.
    Consistent,
    /// (45) as printed: `z1' = x2 - x_d'`, x2 = x_hat2 + e5 (the derivative of
    /// the true z1 = x1 - x_d only).
    Printed,
}

/// Where y_f' comes from in the consistent alpha1' (`z1_dot = "consistent"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum YfRate {
    /// The true rate of the faulty measurement, `lam(t) x2`, as the paper's
    /// derivation assumes (an oracle signal).
    Truth,
    /// The observer's estimate of `(h_hat y_f)'`: `x_hat1' = x_hat2 + P1 nu` (22).
    Observer,
    /// `h_hat' y_f` (known) plus x_hat2 for `h_hat y_f'`: the observer's
    /// velocity estimate without its output injection.
    XHat2,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NetworkInput {
    /// X = [x1, x2, x_hat1, x_hat2] with the true x, as (51) prints it.
    Truth,
    /// X = [h_hat y_f, x_hat2, x_hat1, x_hat2].
    Estimate,
}

/// The controllers (43)-(57) and (65)-(67).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    pub kind: ControllerKind,
    pub c1: [f64; 2],
    pub c2: [f64; 2],
    pub lambda3: f64,
    pub sigma3: f64,
    pub lambda4: f64,
    pub sigma4: f64,
    pub epsilon: f64,
    pub zeta0: f64,
    pub d1: f64,
    pub lambda5: f64,
    pub sigma5: f64,
    pub omega0: f64,
    pub c2_sign: C2Sign,
    pub alpha1_dot: Alpha1Dot,
    pub alpha1_iterations: u32,
    pub filter_tau: f64,
    pub z1: Z1Source,
    pub e5: VelocityError,
    pub network_input: NetworkInput,
    /// alpha1' from the derivative of the computed z1, or (45) as printed.
    pub z1_dot: Z1Dot,
    /// y_f' in the consistent alpha1'.
    pub yf_dot: YfRate,
}

impl Default for ControllerConfig {
    /// Section IV.B.
    fn default() -> Self {
        Self {
            kind: ControllerKind::Proposed,
            c1: [40.0; 2],
            c2: [50.0; 2],
            lambda3: 0.0018,
            sigma3: 0.001,
            lambda4: 1.5,
            sigma4: 0.01,
            epsilon: 0.25,
            zeta0: 1.0,
            d1: 0.25,
            lambda5: 1.5,
            sigma5: 0.01,
            omega0: 0.0,
            c2_sign: C2Sign::Lyapunov,
            alpha1_dot: Alpha1Dot::Analytic,
            alpha1_iterations: 3,
            filter_tau: 0.005,
            z1: Z1Source::HhatYf,
            e5: VelocityError::Truth,
            network_input: NetworkInput::Truth,
            z1_dot: Z1Dot::Consistent,
            yf_dot: YfRate::Truth,
        }
    }
}

/// Where the fault estimate h_hat comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultLaw {
    /// The paper's law (33) (with `observer.h_law`, `r1`, `r2`).
    Paper,
    /// The filtered-regressor gradient estimator with projection of
    /// `docs/measured-signals.md` §3: needs only y_f and the command.
    Regressor,
}

/// The fault estimator: the paper's (33), or the measured-signal regressor law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorConfig {
    pub law: FaultLaw,
    /// Corner of the filter `F(s) = omega_f^2 / (s + omega_f)^2` (rad/s).
    pub omega_f: f64,
    /// Adaptation gain of the normalised gradient.
    pub gamma: f64,
    /// Normalisation `1 + kappa |psi|^2`.
    pub kappa: f64,
    /// Projection interval [lam_min, lam_max] for lambda_hat.
    pub lam_min: f64,
    pub lam_max: f64,
    /// Largest |lambda_hat'| (1/s); 0 = no limit. The fault is a step in y_f,
    /// which the filter turns into a transient of size `omega_f^2 |dy|`; the
    /// unlimited law follows it at hundreds of 1/s (`docs/measured-signals.md` §5).
    pub rate_limit: f64,
    /// Time constant (s) that returns an integrated h_hat which stepped past
    /// the projection bounds to them (anti-windup of a discrete step).
    pub antiwindup_tau: f64,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            law: FaultLaw::Paper,
            omega_f: 10.0,
            gamma: 100.0,
            kappa: 1.0,
            lam_min: 0.2,
            lam_max: 1.0,
            rate_limit: 5.0,
            antiwindup_tau: 0.01,
        }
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
    /// Seed of the noise generator.
    pub seed: u64,
}

impl Default for SensorConfig {
    /// Ideal sensors, as in the paper's simulations.
    fn default() -> Self {
        Self { noise: [0.0; 2], resolution: [0.0; 2], seed: 0 }
    }
}

/// `x_d = offset + amplitude sin(omega t + phase)`, per channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Reference {
    pub amplitude: [f64; 2],
    pub omega: [f64; 2],
    pub phase: [f64; 2],
    pub offset: [f64; 2],
}

impl Default for Reference {
    /// Section IV: x_d = [0.28 sin t, 0.33 sin t].
    fn default() -> Self {
        Self { amplitude: [0.28, 0.33], omega: [1.0; 2], phase: [0.0; 2], offset: [0.0; 2] }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// RK4 over the whole closed-loop state, as the paper's continuous-time design.
    Continuous,
    /// Controller once per sample period, zero-order hold, plant by RK4 sub-steps.
    Sampled,
}

/// The physical envelope of the Aero 2: a run that leaves it has diverged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Envelope {
    pub enabled: bool,
    /// Largest |theta| (rad): the Aero 2's pitch travel is about +-0.86 rad
    /// (measured stop to stop on a real unit, `docs/realtime.md`).
    pub pitch: f64,
    /// Largest |psi - psi_d| (rad).
    pub yaw_error: f64,
    /// Largest |theta'|, |psi'| (rad/s).
    pub rate: f64,
}

impl Default for Envelope {
    fn default() -> Self {
        Self { enabled: true, pitch: 0.86, yaw_error: std::f64::consts::PI, rate: 20.0 }
    }
}

/// The continuous mode's integrator (`docs/model.md`, "Integration events").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Classical RK4 on the fixed step `dt`.
    Rk4,
    /// Dormand–Prince 5(4) with error control at `rtol`, `atol` (dt is its
    /// first step); records from its dense output.
    Dp5,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    pub t_end: f64,
    pub dt: f64,
    pub mode: Mode,
    pub sample_rate: f64,
    pub record_dt: f64,
    pub x0: [f64; 4],
    /// Largest |x_i| and |controller state| before a run counts as diverged
    /// (a numerical bound; the physical one is `envelope`).
    pub divergence_limit: f64,
    /// Largest |u| (V) of the command before saturation.
    pub command_limit: f64,
    pub envelope: Envelope,
    /// Largest number of RK4 steps of dt a run may take (t_end / dt): a
    /// budget, so that a mistyped t_end or dt is an error, not hours of work.
    pub max_steps: u64,
    /// Continuous mode with RK4: end integration steps where the command
    /// crosses a corner of the saturation or of the dead zone (8), so that
    /// the integrator keeps its order (`docs/model.md`, "Integration
    /// events"). `false` integrates across the corners. (With dp5 the error
    /// control shortens the steps at a corner instead.)
    pub corner_events: bool,
    /// The continuous mode's integrator; the sampled mode's plant sub-steps
    /// are always RK4 on dt.
    pub integrator: Integrator,
    /// `integrator = "dp5"`: relative and absolute tolerance of every state
    /// component's local error (the largest scaled error must be <= 1).
    pub rtol: f64,
    pub atol: f64,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self {
            t_end: 30.0,
            dt: 1e-4,
            mode: Mode::Continuous,
            sample_rate: 1000.0,
            record_dt: 1e-3,
            x0: [0.0; 4],
            divergence_limit: 1e3,
            command_limit: 1e6,
            envelope: Envelope::default(),
            max_steps: 100_000_000,
            corner_events: true,
            integrator: Integrator::Rk4,
            rtol: 1e-6,
            atol: 1e-9,
        }
    }
}

/// Everything a run needs.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub plant: PlantParams,
    /// The parameters the observer and controller use for A(x_hat), B(x_hat).
    pub model: PlantParams,
    pub dead_zone: DeadZone,
    /// The dead zone the observer assumes with `dead_zone_signal = "nominal"`.
    pub model_dead_zone: DeadZone,
    pub saturation: Saturation,
    pub fault: Fault,
    pub rbf: RbfConfig,
    pub observer: ObserverConfig,
    pub controller: ControllerConfig,
    pub estimator: EstimatorConfig,
    pub sensor: SensorConfig,
    pub reference: Reference,
    pub simulation: SimulationConfig,
}

impl Scenario {
    /// Decode a scenario from JSON and validate it; a type error names its field path.
    pub fn from_json(text: &str) -> Result<Self, ConfigError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let scenario: Self = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            ConfigError::with_message(path.clone(), "", format!("{path}: {}", e.inner()))
        })?;
        scenario.validate()?;
        Ok(scenario)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a scenario always serialises")
    }
}
