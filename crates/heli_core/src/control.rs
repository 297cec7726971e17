//! The controller: its networks, its observer and laws, each with its
//! configuration section, and the evaluation that puts them together.
//! - [`rbf`]: the Gaussian RBF networks (16), `[rbf]`;
//! - [`observer`]: the adaptive observer (22)-(24) and its laws (33)-(35),
//!   `[observer]`;
//! - [`control_law`]: the pieces of (48), (53)-(57), (65)-(67), `[controller]`;
//! - [`estimator`]: the measured-signal fault estimator, `[estimator]`;
//! - [`baseline_design`]: the LQR and PID baselines' section `[baseline]` and
//!   what is designed from it (gain, anti-windup, feed-forward, decoupler);
//! - [`excitation`]: the identification experiments' open-loop voltages,
//!   `[excitation]` (`controller.kind = "excitation"`);
//! - [`ftc`]: the lag-aware fault-tolerant controllers (`controller.kind =
//!   "ftc"`, `"ftlqr"`), sampled designs with their own per-sample state,
//!   `[ftc]`, `[ftlqr]`;
//! - [`state`]: the controller's integrated states; [`network_terms`]: the
//!   networks' terms of one evaluation, for the diagnostics;
//! - [`controller`]: one evaluation, step by step (`docs/model.md`).

pub mod baseline_design;
pub mod control_law;
pub mod controller;
pub mod estimator;
pub mod excitation;
pub mod ftc;
pub mod network_terms;
pub mod observer;
pub mod rbf;
pub mod state;
