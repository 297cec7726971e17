//! The `[simulation]` section: the run's time grid (length, integration step,
//! mode, sample rate, record interval), its integrator, initial state and
//! the bounds beyond which it has diverged (with the physical envelope,
//! `[simulation.envelope]`); its rules and the step counts derived from it.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::validate::{each, finite, positive, whole_ratio, Check};

/// Largest number of records a run may produce (memory guard: ~3 GB of samples).
pub const MAX_RECORDS: u64 = 20_000_000;

/// How the closed loop is integrated (docs/model.md, "Integration").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// RK4 over the whole closed-loop state, as the paper's continuous-time design.
    Continuous,
    /// Controller once per sample period, zero-order hold, plant by RK4 sub-steps.
    Sampled,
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

/// The physical envelope of the Aero 2: a run that leaves it has diverged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Envelope {
    /// Check the bounds below; when false, only the numerical ones apply.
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

impl Envelope {
    /// The section's rules (its bounds are checked only when enabled).
    pub fn validate(&self) -> Check {
        if self.enabled {
            positive("simulation.envelope.pitch", self.pitch)?;
            positive("simulation.envelope.yaw_error", self.yaw_error)?;
            positive("simulation.envelope.rate", self.rate)?;
        }
        Ok(())
    }
}

/// The run's time grid and the bounds beyond which it has diverged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    /// Length of the run (s), from t = 0.
    pub t_end: f64,
    /// Integration step (s): of the closed-loop RK4 (continuous mode) or of the
    /// plant's RK4 sub-steps (sampled mode).
    pub dt: f64,
    /// Continuous or sampled closed loop.
    pub mode: Mode,
    /// The controller's sample rate (Hz) in sampled mode; `1 / sample_rate` is
    /// a whole multiple of dt.
    pub sample_rate: f64,
    /// Interval between records (s), a whole multiple of [`Self::step`]; the
    /// metrics' RMS and maxima are taken on this grid.
    pub record_dt: f64,
    /// Initial plant state x(0): [theta (rad), psi (rad), theta' (rad/s), psi' (rad/s)].
    pub x0: [f64; 4],
    /// Largest |x_i| and |controller state| before a run counts as diverged
    /// (a numerical bound; the physical one is `envelope`).
    pub divergence_limit: f64,
    /// Largest |u| (V) of the command before saturation.
    pub command_limit: f64,
    /// The physical envelope of the Aero 2.
    pub envelope: Envelope,
    /// Largest number of RK4 steps of dt a run may take (t_end / dt): a
    /// budget, so that a mistyped t_end or dt is an error, not hours of work.
    pub max_steps: u64,
    /// Continuous mode with RK4: end integration steps where the command
    /// crosses a corner of the saturation or of the dead zone (8), so that
    /// the integrator keeps its order (`docs/model.md`, "Integration
    /// events"). On by default: at dt = 1e-4 it is the more accurate on
    /// five in six metrics of the 80 continuous presets, for about 1 % more
    /// time (`docs/model.md` gives the figures). `false` integrates across
    /// the corners.
    /// (With dp5 the error control shortens the steps at a corner instead.)
    pub corner_events: bool,
    /// The continuous mode's integrator; the sampled mode's plant sub-steps
    /// are always RK4 on dt.
    pub integrator: Integrator,
    /// `integrator = "dp5"`: relative and absolute tolerance (rad, rad/s,
    /// and the adaptive states' units) of every state component's local
    /// error; the largest scaled error of a step must be <= 1.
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

impl SimulationConfig {
    /// The step the recorder counts in: dt, or the sample period when
    /// sampled; with the adaptive integrator, the record interval (a step of
    /// the simulator then ends on each record).
    pub fn step(&self) -> f64 {
        match (self.mode, self.integrator) {
            (Mode::Continuous, Integrator::Rk4) => self.dt,
            (Mode::Continuous, Integrator::Dp5) => self.record_dt,
            (Mode::Sampled, _) => 1.0 / self.sample_rate,
        }
    }

    /// The section's rules: positive times and bounds, the step budget, and a
    /// grid on which the sample period and record_dt fall on whole steps.
    pub fn validate(&self) -> Check {
        positive("simulation.t_end", self.t_end)?;
        positive("simulation.dt", self.dt)?;
        positive("simulation.sample_rate", self.sample_rate)?;
        positive("simulation.record_dt", self.record_dt)?;
        positive("simulation.divergence_limit", self.divergence_limit)?;
        positive("simulation.command_limit", self.command_limit)?;
        self.envelope.validate()?;
        each("simulation.x0", &self.x0, finite)?;
        positive("simulation.rtol", self.rtol)?;
        positive("simulation.atol", self.atol)?;
        self.validate_integrator()?;
        self.validate_grid()
    }

    /// The adaptive integrator's rules: continuous mode only, and a
    /// tolerance above rounding.
    fn validate_integrator(&self) -> Check {
        if self.integrator == Integrator::Dp5 && self.mode == Mode::Sampled {
            return Err(ConfigError::new(
                "simulation.integrator",
                "\"dp5\"",
                "applies to the continuous mode only (the sampled mode's plant sub-steps are RK4 on dt)",
            ));
        }
        if self.integrator == Integrator::Dp5 && self.rtol < 1e-13 {
            return Err(ConfigError::new(
                "simulation.rtol",
                self.rtol,
                "must be >= 1e-13 (below, rounding sets the error)",
            ));
        }
        Ok(())
    }

    /// The grid's rules: the step budget, a sample period and a record_dt on
    /// whole steps, and a bounded number of records.
    fn validate_grid(&self) -> Check {
        // The step budget, in f64 before any count becomes an integer.
        let steps = self.t_end / self.dt;
        if !(steps <= self.max_steps as f64) {
            return Err(ConfigError::new(
                "simulation.t_end",
                self.t_end,
                &format!(
                    "needs {steps:.4e} steps of simulation.dt = {} s; simulation.max_steps = {} allows at most that many",
                    self.dt, self.max_steps
                ),
            ));
        }
        if self.mode == Mode::Sampled && whole_ratio(1.0 / self.sample_rate, self.dt).is_none() {
            return Err(ConfigError::new(
                "simulation.sample_rate",
                self.sample_rate,
                &format!("must give a period that is a whole multiple of simulation.dt = {}", self.dt),
            ));
        }
        if whole_ratio(self.record_dt, self.step()).is_none() {
            return Err(ConfigError::new(
                "simulation.record_dt",
                self.record_dt,
                &format!("must be a whole multiple of the step {} (dt, or 1/sample_rate when sampled)", self.step()),
            ));
        }
        if self.record_dt > self.t_end {
            return Err(ConfigError::new("simulation.record_dt", self.record_dt, "must be <= simulation.t_end"));
        }
        let records = (self.t_end / self.record_dt + 1e-9).floor() + 1.0;
        if records > MAX_RECORDS as f64 {
            return Err(ConfigError::new(
                "simulation.record_dt",
                self.record_dt,
                &format!("gives {records:.0} records over t_end; at most {MAX_RECORDS} are allowed"),
            ));
        }
        Ok(())
    }

    /// Integration (or control) steps between two records.
    pub fn steps_per_record(&self) -> u64 {
        whole_ratio(self.record_dt, self.step()).unwrap_or(1)
    }

    /// RK4 sub-steps per sample period in sampled mode.
    pub fn substeps(&self) -> u64 {
        whole_ratio(1.0 / self.sample_rate, self.dt).unwrap_or(1)
    }

    /// Records every record_dt over `span` seconds, both ends included.
    pub fn records_over(&self, span: f64) -> usize {
        (span.max(0.0) / self.record_dt + 1e-9).floor() as usize + 1
    }
}
