//! The assembled configuration: every section of a run as plain data.
//!
//! The fields mirror `docs/scenario.md` and the Python dataclasses of
//! `heli.config` key for key; the names are the paper's (`P11`, `Kpp`, `Tf`).
//! Each section is declared beside the laws it parameterises, with its
//! default and its rules (`PlantParams` in `model/plant.rs`, `ObserverConfig`
//! in `control/observer.rs`, ...). This module holds the whole [`Scenario`],
//! its JSON form, and the rules that span sections ([`Scenario::validate`]).
//! [`Scenario::from_json`] is the validating entry point; what it returns, a
//! [`ValidScenario`], is what the core's constructors build from without
//! checking again ([`ScenarioRef`]).

use serde::{Deserialize, Serialize};

use crate::control::baseline_design::BaselineConfig;
use crate::control::control_law::{ControllerConfig, ControllerKind};
use crate::control::controller::ControllerSetup;
use crate::control::estimator::{EstimatorConfig, FaultLaw};
use crate::control::excitation::ExcitationConfig;
use crate::control::ftc::config::FtcConfig;
use crate::control::ftc::lag_aware::LagAwareSetup;
use crate::control::ftc::lqi_config::FtLqrConfig;
use crate::control::observer::ObserverConfig;
use crate::control::rbf::RbfConfig;
use crate::error::ConfigError;
use crate::model::actuator::{DeadZone, Saturation};
use crate::model::disturbance::DisturbanceConfig;
use crate::model::plant::PlantParams;
use crate::model::reference::Reference;
use crate::model::rotor::RotorModel;
use crate::model::signals::{Fault, SensorConfig};
use crate::scenario::simulation::{Mode, SimulationConfig};
use crate::validate::Check;

/// Everything a run needs.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Names the output files: empty or a safe file name (`docs/scenario.md`).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The true plant, (1)-(7).
    pub plant: PlantParams,
    /// The parameters the observer and controller use for A(x_hat), B(x_hat).
    pub model: PlantParams,
    /// The plant's dead zone (8).
    pub dead_zone: DeadZone,
    /// The dead zone the observer assumes with `dead_zone_signal = "nominal"`.
    pub model_dead_zone: DeadZone,
    /// The amplifier's voltage limit, applied before the dead zone.
    pub saturation: Saturation,
    /// The sensor gain fault (18).
    pub fault: Fault,
    /// The observer's (26) and the controller's (51) RBF networks (16).
    pub rbf: RbfConfig,
    /// The observer (22)-(24) and its laws (33)-(35).
    pub observer: ObserverConfig,
    /// The controller, (43)-(57) or (65)-(67).
    pub controller: ControllerConfig,
    /// Where h_hat comes from: (33) or the regressor estimator.
    pub estimator: EstimatorConfig,
    /// The baselines' options and gains (`controller.kind = "lqr"`, `"pid"`).
    pub baseline: BaselineConfig,
    /// The identification experiment's voltages (`controller.kind = "excitation"`).
    pub excitation: ExcitationConfig,
    /// The lag-aware controllers' limits and fault estimator, and the
    /// backstepping controller's rules (`controller.kind = "ftc"`, `"ftlqr"`).
    pub ftc: FtcConfig,
    /// The fault-tolerant LQ servo's design (`controller.kind = "ftlqr"`).
    pub ftlqr: FtLqrConfig,
    /// The position sensors' rounding and noise.
    pub sensor: SensorConfig,
    /// The wind: a torque added to (1)-(2) (`docs/wind.md`).
    pub disturbance: DisturbanceConfig,
    /// The reference x_d.
    pub reference: Reference,
    /// The run's time grid and divergence bounds.
    pub simulation: SimulationConfig,
}

impl Scenario {
    /// Decode a scenario from JSON and validate it; a type error names its field path.
    pub fn from_json(text: &str) -> Result<ValidScenario, ConfigError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let scenario: Self = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            ConfigError::with_message(path.clone(), "", format!("{path}: {}", e.inner()))
        })?;
        scenario.validated()
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a scenario always serialises")
    }

    /// This scenario, if it passes [`Self::validate`], as a [`ValidScenario`].
    pub fn validated(self) -> Result<ValidScenario, ConfigError> {
        self.validate()?;
        Ok(ValidScenario(self))
    }

    /// Check every rule, section by section, then those that span sections;
    /// the first failure is returned with its field path.
    pub fn validate(&self) -> Check {
        self.plant.validate("plant")?;
        self.model.validate("model")?;
        self.validate_model_rotor()?;
        if self.model.stops.enabled {
            return Err(ConfigError::new(
                "model.stops.enabled",
                true,
                "must be false: the stops are the plant's ([plant.stops]); the controller's model is smooth",
            ));
        }
        if self.model.yaw_lock {
            return Err(ConfigError::new(
                "model.yaw_lock",
                true,
                "must be false: a locked yaw is the plant's configuration ([plant] yaw_lock)",
            ));
        }
        self.dead_zone.validate("dead_zone")?;
        self.model_dead_zone.validate("model_dead_zone")?;
        self.saturation.validate()?;
        self.fault.validate()?;
        self.rbf.validate()?;
        self.observer.validate()?;
        self.controller.validate()?;
        self.estimator.validate()?;
        self.baseline.validate()?;
        self.excitation.validate()?;
        self.ftc.validate(self.simulation.step())?;
        self.ftlqr.validate()?;
        self.validate_lag_aware()?;
        self.baseline.validate_for(self.controller.kind, &self.model, self.simulation.step())?;
        self.sensor.validate()?;
        self.disturbance.validate()?;
        self.validate_regressor()?;
        self.reference.validate()?;
        self.simulation.validate()?;
        self.validate_wind_grid()
    }

    /// The sections a controller is built from; the scenario has passed
    /// [`Self::validate`] (the core's constructors take it through [`ScenarioRef`]).
    pub(crate) fn controller_setup(&self) -> ControllerSetup<'_> {
        debug_assert!(self.validate().is_ok(), "a controller is built from a validated scenario");
        ControllerSetup {
            model: &self.model,
            saturation: self.saturation,
            dead_zone: self.dead_zone,
            model_dead_zone: self.model_dead_zone,
            rbf: &self.rbf,
            observer: &self.observer,
            estimator: &self.estimator,
            controller: &self.controller,
            reference: &self.reference,
            baseline: &self.baseline,
            excitation: &self.excitation,
        }
    }

    /// The sections a lag-aware controller is built from (validated).
    pub(crate) fn lag_aware_setup(&self) -> LagAwareSetup<'_> {
        LagAwareSetup {
            kind: self.controller.kind,
            model: &self.model,
            saturation: self.saturation,
            model_dead_zone: self.model_dead_zone,
            reference: &self.reference,
            ftc: &self.ftc,
            ftlqr: &self.ftlqr,
            period: self.simulation.step(),
        }
    }

    /// `[model.rotor]`: off for the controllers whose model has no rotor
    /// states; the motor model for the lag-aware ones, whose designs need the
    /// rotors' constants (`docs/ftc-machine.md`).
    fn validate_model_rotor(&self) -> Check {
        let model = self.model.rotor.model;
        if self.controller.kind.is_lag_aware() {
            if model != RotorModel::Motor {
                return Err(ConfigError::new(
                    "model.rotor.model",
                    model.name(),
                    &format!(
                        "must be \"motor\" for controller.kind = {}: the design needs the rotors' constants",
                        kind_name(self)
                    ),
                ));
            }
            return Ok(());
        }
        if model != RotorModel::Off {
            return Err(ConfigError::new(
                "model.rotor.model",
                model.name(),
                "must be \"off\": the controller's model has no rotor states (the rotors are the plant's, [plant.rotor]; \
                 the lag-aware controller.kind = \"ftc\", \"ftlqr\" model them)",
            ));
        }
        Ok(())
    }

    /// The lag-aware controllers are sampled designs: the sampled mode, and
    /// the LQ servo at the rate its gains were designed for.
    fn validate_lag_aware(&self) -> Check {
        let kind = self.controller.kind;
        if !kind.is_lag_aware() {
            return Ok(());
        }
        let sim = &self.simulation;
        if sim.mode != Mode::Sampled {
            return Err(ConfigError::new(
                "simulation.mode",
                "\"continuous\"",
                &format!(
                    "must be \"sampled\" for controller.kind = {}: a sampled design (its states step once per sample)",
                    kind_name(self)
                ),
            ));
        }
        let designed = self.ftlqr.sample_rate;
        if kind == ControllerKind::Ftlqr && (sim.sample_rate - designed).abs() > 1e-9 * designed {
            return Err(ConfigError::new(
                "ftlqr.sample_rate",
                designed,
                &format!(
                    "must be simulation.sample_rate = {} Hz: the gains are designed for their rate (heli.design.ftlqr)",
                    sim.sample_rate
                ),
            ));
        }
        Ok(())
    }

    /// The wind's grid points fall on the simulator's steps (`docs/wind.md`).
    fn validate_wind_grid(&self) -> Check {
        if self.disturbance.active() {
            self.disturbance.validate_grid(self.simulation.step())?;
        }
        Ok(())
    }

    /// The regressor law's rules that involve other sections: 1/h0 within its
    /// projection interval, and its filters resolved by the run's step.
    fn validate_regressor(&self) -> Check {
        let e = &self.estimator;
        if e.law != FaultLaw::Regressor {
            return Ok(());
        }
        // 1/h0 within the interval, to rounding (h0 = 1/lam_max is legal).
        let lam0 = 1.0 / self.observer.h0;
        let slack = 1e-12;
        if !(e.lam_min * (1.0 - slack)..=e.lam_max * (1.0 + slack)).contains(&lam0) {
            return Err(ConfigError::new(
                "observer.h0",
                self.observer.h0,
                &format!(
                    "must give 1/h0 within [estimator.lam_min, estimator.lam_max] = [{}, {}] with estimator.law = \"regressor\"",
                    e.lam_min, e.lam_max
                ),
            ));
        }
        // The filters and the anti-windup term are integrated with the run's
        // step (RK4 at dt, or forward Euler over the sample period).
        let step = self.simulation.step();
        if e.omega_f * step >= 1.0 {
            return Err(ConfigError::new(
                "estimator.omega_f",
                e.omega_f,
                &format!(
                    "must be < 1 / step = {} rad/s (step {step} s: dt, or 1/sample_rate when sampled)",
                    1.0 / step
                ),
            ));
        }
        if e.antiwindup_tau < step {
            return Err(ConfigError::new(
                "estimator.antiwindup_tau",
                e.antiwindup_tau,
                &format!("must be >= the step {step} s (dt, or 1/sample_rate when sampled)"),
            ));
        }
        Ok(())
    }
}

/// The controller kind as the configuration spells it, quoted.
fn kind_name(sc: &Scenario) -> String {
    serde_json::to_string(&sc.controller.kind).unwrap_or_default()
}

/// A scenario that has passed [`Scenario::validate`]. Only
/// [`Scenario::from_json`] and [`Scenario::validated`] make one; it reads as
/// a [`Scenario`] (`Deref`) but lends no `&mut`, so it stays valid.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidScenario(Scenario);

impl std::ops::Deref for ValidScenario {
    type Target = Scenario;

    fn deref(&self) -> &Scenario {
        &self.0
    }
}

impl ValidScenario {
    /// The scenario itself, to change (and validate again).
    pub fn into_inner(self) -> Scenario {
        self.0
    }

    /// The sections a controller is built from:
    /// `Controller::<N>::new(sc.controller_setup())`.
    pub fn controller_setup(&self) -> ControllerSetup<'_> {
        self.0.controller_setup()
    }
}

/// A scenario as the core's constructors take it (`Simulator::new`,
/// `SampledController::new`): a `&ValidScenario` is trusted
/// as it is, a plain `&Scenario` (built or changed in Rust) is validated
/// first. Either way a scenario is validated once, and no constructor builds
/// from an invalid one. Sealed: these two are the only kinds.
pub trait ScenarioRef<'a>: sealed::Sealed {
    /// The scenario, valid, or the first rule it breaks.
    fn checked(self) -> Result<&'a Scenario, ConfigError>;
}

impl<'a> ScenarioRef<'a> for &'a Scenario {
    fn checked(self) -> Result<&'a Scenario, ConfigError> {
        self.validate()?;
        Ok(self)
    }
}

impl<'a> ScenarioRef<'a> for &'a ValidScenario {
    fn checked(self) -> Result<&'a Scenario, ConfigError> {
        Ok(&self.0)
    }
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for &super::Scenario {}
    impl Sealed for &super::ValidScenario {}
}
