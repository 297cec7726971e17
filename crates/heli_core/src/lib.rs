//! `heli_core`: the neuro-adaptive fault-tolerant control of a 2-DOF
//! helicopter with a sensor gain fault and an unknown dead zone, in
//! fixed-size, allocation-free Rust. No Python here: the bindings live in
//! `heli_py`.
//!
//! The modules, from the ground up: each names only modules listed before
//! it, and each configuration section is declared, defaulted and validated
//! beside the laws it parameterises.
//! - [`error`]: the one error type, a configuration that is not legal;
//!   [`linalg`]: the fixed-size vectors and matrices; [`validate`]: the rule
//!   helpers every section's rules are written with.
//! - [`integrate`]: the numerics that know nothing of the helicopter:
//!   [`integrate::ode`] (RK4), [`integrate::dp5`] (Dormand–Prince 5(4)),
//!   [`integrate::events`] (where a step must end) and [`integrate::kernels`]
//!   (the hot loops per instruction set, with their vectorised exponential).
//! - [`model`]: what the controller acts on: [`model::plant`] (1)-(7),
//!   [`model::rotor`], [`model::actuator`] (8), [`model::signals`] (the fault
//!   (18) and the sensors), [`model::reference`], [`model::disturbance`] (the
//!   wind).
//! - [`control`]: the controller: [`control::rbf`] (16), [`control::observer`]
//!   (22)-(24), (33)-(35), [`control::control_law`] (48), (53)-(57),
//!   (65)-(67), [`control::estimator`], [`control::baseline_design`] (the LQR
//!   and PID baselines), [`control::state`] and [`control::controller`] (one
//!   evaluation, step by step).
//! - [`scenario`]: every section assembled into a [`Scenario`]
//!   ([`scenario::config`]), the `[simulation]` section
//!   ([`scenario::simulation`]) and the measured-signal form
//!   ([`scenario::measured_form`]).
//! - [`simulator`]: the closed-loop run ([`Simulator`]), its engines, the
//!   real-time controller ([`simulator::sampled`]), its metrics
//!   ([`simulator::metrics`]), when it has diverged ([`simulator::divergence`]),
//!   what it records, and the plant alone ([`simulator::open_loop()`]).

pub mod error;
pub mod linalg;
pub mod validate;

pub mod integrate;

pub mod model;

pub mod control;

pub mod scenario;

pub mod simulator;

pub use control::rbf::SUPPORTED_NODES;
pub use error::ConfigError;
pub use linalg::{Mat2, Vec2, Vec4};
pub use scenario::{Scenario, ValidScenario};
pub use simulator::{Record, Sample, Simulator};
