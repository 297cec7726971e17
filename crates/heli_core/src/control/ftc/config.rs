//! The `[ftc]` section (the lag-aware controllers' limits and the
//! backstepping controller's design rules) and its `[ftc.estimator]`, the
//! fault estimator both lag-aware controllers share (`docs/ftc-machine.md`).

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::validate::{non_negative, positive, Check};

/// The golden ratio: the rotor step's margin `c3 (1 - 1/rho - 1/rho^2)` is
/// positive only for a time-scale ratio rho above it (`docs/ftc-machine.md`).
pub const GOLDEN_RATIO: f64 = 1.618_033_988_749_895;

/// What the estimator does when y_f steps (a sensor fault that happens at once).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JumpMode {
    /// Where the signal is large enough, the step's ratio `y / prediction` is
    /// the new gain at once; elsewhere "exact".
    Ratio,
    /// The filter's free response to the old signal is removed exactly and
    /// the least squares restarts.
    Exact,
    /// No handling: the filters see the step.
    None,
}

/// The shared fault estimator of the lag-aware controllers: a filtered
/// regression on the measured thrust, the input gain calibrated while the
/// sensor is healthy, per-channel lambda_hat (h_hat = 1 / lambda_hat), the
/// step of y_f at the fault handled (`docs/ftc-machine.md`, "The fault estimator").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultEstimatorConfig {
    /// Corner (rad/s) of the regression's filter `F(s) = wf^3 / (s + wf)^3`.
    pub wf: f64,
    /// Memory (s) of the least squares' forgetting, `beta = exp(-T / t_mem)`.
    pub t_mem: f64,
    /// Lower end of lambda_hat's projection interval.
    pub lam_min: f64,
    /// Upper end of lambda_hat's projection interval (lambda_hat starts at 1).
    pub lam_max: f64,
    /// One lambda_hat per channel (h_hat = 1/lambda_hat per channel); false:
    /// the paper's single h for both channels.
    pub per_channel: bool,
    /// Calibrate the model's input gain on the healthy data of `[t_cal0, t_cal1]`.
    pub calibrate: bool,
    /// Start (s) of the calibration window (the sensor is assumed healthy in it).
    pub t_cal0: f64,
    /// End (s) of the calibration window; lambda_hat adapts only after it.
    pub t_cal1: f64,
    /// Ridge of the calibration's least squares, relative to its mean
    /// diagonal, towards the model's values.
    pub ridge: f64,
    /// What a step of y_f does to the estimate.
    pub jump: JumpMode,
    /// A step (rad) of y_f beyond its one-sample prediction that counts as a
    /// sensor step (5 rad/s over a 2 ms sample: beyond any motion of the body).
    pub jump_threshold: f64,
    /// The smallest predicted |y| (rad) whose step ratio is used (`jump = "ratio"`).
    pub jump_min_signal: f64,
    /// The weight (s of typical data) of the step's ratio in the least squares.
    pub jump_prior: f64,
    /// The weight (s of 0.01 rad^2/s^4 data) of the estimate at a restart.
    pub r0_time: f64,
    /// How long (s) the filter's free response of the old signal is removed.
    pub xi_time: f64,
    /// lambda_hat adapts from this time (s) on.
    pub start: f64,
    /// After a step whose ratio was not used, the channel's position is not
    /// injected into the observer until the estimate has settled.
    pub quarantine: bool,
    /// Information (s of typical data) that ends a quarantine.
    pub accept_info: f64,
    /// The longest quarantine (s).
    pub quarantine_max: f64,
    /// A change detector for faults without a step: a fast estimate beside
    /// the slow one restarts it on a lasting gap.
    pub detect: bool,
    /// Memory (s) of the detector's fast estimate.
    pub t_mem_fast: f64,
    /// The relative gap between the fast and the slow estimate that counts.
    pub detect_dev: f64,
    /// How long (s) the gap must last.
    pub detect_time: f64,
    /// Recent information (s of typical data) the detector needs to judge.
    pub detect_info: f64,
}

impl Default for FaultEstimatorConfig {
    /// The prototype's settings (`docs/ftc-machine.md`).
    fn default() -> Self {
        Self {
            wf: 6.0,
            t_mem: 2.0,
            lam_min: 0.2,
            lam_max: 1.0,
            per_channel: true,
            calibrate: true,
            t_cal0: 0.3,
            t_cal1: 8.0,
            ridge: 1e-3,
            jump: JumpMode::Ratio,
            jump_threshold: 0.01,
            jump_min_signal: 0.02,
            jump_prior: 0.5,
            r0_time: 0.1,
            xi_time: 2.0,
            start: 1.0,
            quarantine: true,
            accept_info: 0.3,
            quarantine_max: 1.5,
            detect: true,
            t_mem_fast: 0.25,
            detect_dev: 0.08,
            detect_time: 0.4,
            detect_info: 0.15,
        }
    }
}

impl FaultEstimatorConfig {
    /// The section's rules; `step` is the sample period (s) its filters run at.
    pub fn validate(&self, step: f64) -> Check {
        let f = |name: &str| format!("ftc.estimator.{name}");
        positive(&f("wf"), self.wf)?;
        if self.wf * step >= 1.0 {
            return Err(ConfigError::new(
                f("wf"),
                self.wf,
                &format!("must be < 1 / sample period = {} rad/s (forward Euler of F(s) keeps its poles)", 1.0 / step),
            ));
        }
        for (name, v) in [("t_mem", self.t_mem), ("t_mem_fast", self.t_mem_fast), ("ridge", self.ridge)] {
            positive(&f(name), v)?;
        }
        positive(&f("lam_min"), self.lam_min)?;
        if !(self.lam_max > self.lam_min && self.lam_max.is_finite()) {
            return Err(ConfigError::new(f("lam_max"), self.lam_max, &format!("must be > lam_min = {}", self.lam_min)));
        }
        non_negative(&f("t_cal0"), self.t_cal0)?;
        if !(self.t_cal1 > self.t_cal0 && self.t_cal1.is_finite()) {
            return Err(ConfigError::new(f("t_cal1"), self.t_cal1, &format!("must be > t_cal0 = {}", self.t_cal0)));
        }
        for (name, v) in [
            ("jump_threshold", self.jump_threshold),
            ("jump_min_signal", self.jump_min_signal),
            ("jump_prior", self.jump_prior),
            ("r0_time", self.r0_time),
            ("accept_info", self.accept_info),
            ("quarantine_max", self.quarantine_max),
            ("detect_dev", self.detect_dev),
            ("detect_info", self.detect_info),
        ] {
            positive(&f(name), v)?;
        }
        for (name, v) in [("xi_time", self.xi_time), ("start", self.start), ("detect_time", self.detect_time)] {
            non_negative(&f(name), v)?;
        }
        Ok(())
    }
}

/// The lag-aware controllers' shared settings and the backstepping
/// controller's (`controller.kind = "ftc"`) design rules: its gains follow
/// from the model's rotor pole a_m (`docs/ftc-machine.md`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FtcConfig {
    /// The rotor step's gain `c3 = k3 a_m`; below 2, so that a rotor without
    /// lag (the tachometer reads the last command) keeps a stable step.
    pub k3: f64,
    /// The time-scale ratio of the steps, `c2 = c3 / rho`, `c1 = c2 / rho`;
    /// above the golden ratio, so that the rotor step's margin is positive.
    pub rho: f64,
    /// The extended-state observer's poles `(s + wo)^3`, `wo = wo_factor c3`.
    pub wo_factor: f64,
    /// The armature current (A) the command keeps to at the measured speed,
    /// below the amplifier's peak.
    pub i_max: f64,
    /// Half-width (V) of the smoothing of the dead-zone inverse around 0.
    pub dz_smooth: f64,
    /// Rescale the observers' states when lambda_hat changes (bumpless: the
    /// observers are kept in measured coordinates).
    pub bumpless: bool,
    /// The shared fault estimator.
    pub estimator: FaultEstimatorConfig,
}

impl Default for FtcConfig {
    /// The prototype's rules (`docs/ftc-machine.md`, "Gains from the model").
    fn default() -> Self {
        Self {
            k3: 1.7,
            rho: 2.0,
            wo_factor: 2.0,
            i_max: 1.8,
            dz_smooth: 0.05,
            bumpless: true,
            estimator: FaultEstimatorConfig::default(),
        }
    }
}

impl FtcConfig {
    /// The section's rules; `step` is the sample period (s) the controllers run at.
    pub fn validate(&self, step: f64) -> Check {
        if !(self.k3 > 0.0 && self.k3 < 2.0) {
            return Err(ConfigError::new(
                "ftc.k3",
                self.k3,
                "must be in (0, 2): the rotor step of a rotor without lag",
            ));
        }
        if !(self.rho > GOLDEN_RATIO && self.rho.is_finite()) {
            return Err(ConfigError::new(
                "ftc.rho",
                self.rho,
                &format!("must be > {GOLDEN_RATIO} (the golden ratio: the rotor step's margin)"),
            ));
        }
        positive("ftc.wo_factor", self.wo_factor)?;
        positive("ftc.i_max", self.i_max)?;
        positive("ftc.dz_smooth", self.dz_smooth)?;
        self.estimator.validate(step)
    }
}
