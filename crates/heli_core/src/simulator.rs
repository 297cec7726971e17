//! The simulated closed loop: plant, actuator, fault and controller, stepped
//! in continuous mode (one RK4 over everything) or sampled mode (the
//! real-time controller with zero-order hold, plant by RK4 sub-steps).
//! Its rooms, from the ground up:
//! - `closed_loop.rs`: the world the controller acts on, the joint state, its
//!   derivative and the engines' step counters ([`StepStats`]);
//! - [`divergence`]: when a run has diverged; [`metrics`]: what a run
//!   measures, and [`metric_table`] what each metric is called, its
//!   components and units; `record.rs`: what it reports ([`Sample`], [`Record`]);
//! - the engines: `continuous.rs` (RK4 with its events), `adaptive.rs`
//!   (Dormand–Prince 5(4)) and [`sampled`] (the real-time controller, also
//!   run alone by a hardware loop); `engine.rs` picks one;
//! - `stopping.rs`: how a run stops short ([`Cancelled`], [`Ended`],
//!   [`CHECK_EVERY`]);
//! - `run.rs`: the run itself, [`Simulator`]; `rollout.rs`: a run carried to
//!   its end or into a record;
//! - `open_loop.rs`: the plant alone under given voltages ([`open_loop()`]).

mod adaptive;
mod closed_loop;
mod continuous;
pub mod divergence;
mod engine;
pub mod metric_table;
pub mod metrics;
mod open_loop;
mod record;
mod rollout;
mod run;
pub mod sampled;
mod stopping;

pub use closed_loop::StepStats;
pub use open_loop::open_loop;
pub use record::{Record, Sample};
pub use run::Simulator;
pub use stopping::{Cancelled, Ended, CHECK_EVERY};
