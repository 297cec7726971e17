//! The lag-aware fault-tolerant controllers (`docs/ftc-machine.md`): two
//! sampled designs that put the rotors' dynamics in the design, read the
//! rotor speeds (tachometers) beside y_f, and share a fault estimator that
//! regresses on the measured thrust. Measured signals only.
//! - [`config`] holds `[ftc]` (the limits, the backstepping controller's
//!   rules) and `[ftc.estimator]`, [`lqi_config`] `[ftlqr]` (the LQ servo's
//!   stored design);
//! - [`thrust`]: the controller's model of its rotors;
//! - [`estimator`] and [`calibration`]: the fault estimate h_hat = 1/lambda_hat;
//! - [`backstepping`]: `controller.kind = "ftc"`, three-step backstepping on
//!   an extended-state observer;
//! - [`lqi_model`] and [`lqi`]: `controller.kind = "ftlqr"`, the LQ servo and
//!   its Kalman filter;
//! - [`lag_aware`]: either, one sample at a time, as a sampled loop runs it.

pub mod backstepping;
pub mod calibration;
pub mod config;
pub mod estimator;
pub mod lag_aware;
pub mod lqi;
pub mod lqi_config;
pub mod lqi_model;
pub mod thrust;
