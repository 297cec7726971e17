//! The scenario: every parameter and option of a run, assembled from the
//! sections declared beside their laws (re-exported here, so that a user
//! finds them in one place), with the rules that span sections.
//! - [`config`]: the whole [`Scenario`], its JSON form, [`ValidScenario`] and
//!   [`ScenarioRef`];
//! - [`simulation`]: the `[simulation]` section (time grid, mode, integrator,
//!   bounds, `[simulation.envelope]`);
//! - [`measured_form`]: the scenario with only measured signals;
//! - [`inactive`]: the settings a scenario's modes leave inactive.

pub mod config;
pub mod inactive;
pub mod measured_form;
pub mod simulation;

pub use config::{Scenario, ScenarioRef, ValidScenario};

pub use crate::control::baseline_design::{BaselineConfig, FeedForward, RateSource};
pub use crate::control::control_law::{
    Alpha1Dot, C2Sign, ControllerConfig, ControllerKind, NetworkInput, VelocityError, YfRate, Z1Dot, Z1Source,
};
pub use crate::control::estimator::{EstimatorConfig, FaultLaw};
pub use crate::control::excitation::{ExcitationConfig, Signal};
pub use crate::control::observer::{DeadZoneSignal, HLaw, ObserverConfig, ObserverVelocityError, PositionError};
pub use crate::control::rbf::{ExpKind, Layout, NetworkConfig, RbfConfig};
pub use crate::model::actuator::{DeadZone, Saturation};
pub use crate::model::disturbance::{DisturbanceConfig, DisturbanceKind};
pub use crate::model::pivot::{PivotConfig, StopsConfig};
pub use crate::model::plant::PlantParams;
pub use crate::model::reference::Reference;
pub use crate::model::rotor::{Propeller, RotorConfig, RotorModel};
pub use crate::model::signals::{Fault, SensorConfig};
pub use simulation::{Envelope, Integrator, Mode, SimulationConfig};
