//! `heli_core`: the neuro-adaptive fault-tolerant control of a 2-DOF
//! helicopter with a sensor gain fault and an unknown dead zone, in
//! fixed-size, allocation-free Rust. No Python here: the bindings live in
//! `heli_py`.
//!
//! Modules, each named for what it holds; each configuration section is
//! declared, defaulted and validated beside the laws it parameterises:
//! - [`config`]: the whole scenario, its JSON form and the cross-section rules
//!   (it re-exports every section); [`validate`]: the rule helpers.
//! - [`plant`] (1)-(7) and `[plant]`/`[model]`; [`actuator`] saturation and dead zone (8);
//!   [`signals`] the fault (18), the sensor and the reference; [`disturbance`] the wind
//!   torque added to (1)-(2) (`[disturbance]`); [`rotor`] the rotors between
//!   the actuator and the plant (`[plant.rotor]`, `docs/twin.md`).
//! - [`rbf`] (16) and `[rbf]`, [`fastexp`] its vectorised exponential, [`kernels`] the hot
//!   loops per instruction set; [`observer`] (22)-(24),
//!   (33)-(35); [`control_law`] (48), (53)-(57), (65)-(67); [`estimator`] the measured-signal
//!   fault estimator; [`baseline`] the LQR and PID baselines (`[baseline]`); [`controller`]
//!   one evaluation, step by step; [`measured_form`] the scenario with only measured signals.
//! - [`state`], [`ode`] (RK4), [`timing`] the run's time grid (`[simulation]`),
//!   [`sampled`] (the real-time controller), [`simulator`] (continuous and sampled
//!   closed loop; its engines in `simulator/engine.rs`, its checked runs in
//!   `simulator/rollout.rs`), [`open_loop`] (the plant alone under given
//!   voltages), [`record`] (what a run records), [`metrics`], [`envelope`]
//!   (when a run has diverged).

pub mod actuator;
pub mod adaptive;
pub mod baseline;
pub mod config;
pub mod continuous;
pub mod control_law;
pub mod controller;
pub mod disturbance;
pub mod dp5;
pub mod envelope;
pub mod error;
pub mod estimator;
pub mod events;
pub mod fastexp;
pub mod kernels;
pub mod measured_form;
pub mod metrics;
pub mod observer;
pub mod ode;
pub mod open_loop;
pub mod plant;
pub mod rbf;
pub mod record;
pub mod rotor;
pub mod sampled;
pub mod signals;
pub mod simulator;
pub mod state;
pub mod timing;
pub mod validate;

pub use config::{Scenario, ValidScenario};
pub use error::ConfigError;
pub use simulator::{Record, Sample, Simulator};

pub type Vec2 = nalgebra::Vector2<f64>;
pub type Vec4 = nalgebra::Vector4<f64>;
pub type Mat2 = nalgebra::Matrix2<f64>;
