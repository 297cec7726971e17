//! What a legal scenario is: the single source of truth, [`Scenario::validate`].
//! Each rule reports the field's dotted path and its value.

use crate::config::*;
use crate::error::ConfigError;

type Check = Result<(), ConfigError>;

fn finite(field: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, v, "must be finite"))
    }
}

fn positive(field: &str, v: f64) -> Check {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, v, "must be > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Check {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, v, "must be >= 0"))
    }
}

fn non_positive(field: &str, v: f64) -> Check {
    if v <= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, v, "must be <= 0"))
    }
}

/// Apply `rule` to each element, naming it `field[i]`.
fn each(field: &str, values: &[f64], rule: fn(&str, f64) -> Check) -> Check {
    values.iter().enumerate().try_for_each(|(i, &v)| rule(&format!("{field}[{i}]"), v))
}

/// `a / b` is an integer (to a relative 1e-9), returned rounded.
fn whole_ratio(a: f64, b: f64) -> Option<u64> {
    let r = a / b;
    let n = r.round();
    ((r - n).abs() <= 1e-9 * r.max(1.0) && n >= 1.0).then_some(n as u64)
}

/// Largest number of records a run may produce (memory guard: ~3 GB of samples).
pub const MAX_RECORDS: u64 = 20_000_000;

impl PlantParams {
    pub fn validate(&self, at: &str) -> Check {
        let f = |name: &str| format!("{at}.{name}");
        positive(&f("m"), self.m)?;
        non_negative(&f("G"), self.g)?;
        non_negative(&f("l"), self.l)?;
        positive(&f("Jp"), self.jp)?;
        positive(&f("Jy"), self.jy)?;
        for (name, v) in [("Kpp", self.kpp), ("Kpy", self.kpy), ("Kyp", self.kyp), ("Kyy", self.kyy)] {
            finite(&f(name), v)?;
        }
        non_negative(&f("Dpp"), self.dpp)?;
        non_negative(&f("Dyy"), self.dyy)?;
        non_negative(&f("Ksp"), self.ksp)?;
        non_negative(&f("uncertainty"), self.uncertainty)?;
        // B(x) of (6) is invertible for every theta iff the thrust matrix is.
        let det = self.kpp * self.kyy - self.kpy * self.kyp;
        if det == 0.0 {
            return Err(ConfigError::new(
                format!("{at}.Kpp"),
                self.kpp,
                "with Kyy, Kpy, Kyp must give an invertible B(x) (Kpp*Kyy - Kpy*Kyp != 0)",
            ));
        }
        Ok(())
    }
}

impl DeadZone {
    pub fn validate(&self, at: &str) -> Check {
        each(&format!("{at}.br"), &self.br, positive)?;
        each(&format!("{at}.bl"), &self.bl, positive)?;
        each(&format!("{at}.hr"), &self.hr, non_negative)?;
        each(&format!("{at}.hl"), &self.hl, non_positive)
    }
}

impl EstimatorConfig {
    pub fn validate(&self) -> Check {
        positive("estimator.omega_f", self.omega_f)?;
        positive("estimator.gamma", self.gamma)?;
        non_negative("estimator.kappa", self.kappa)?;
        positive("estimator.lam_min", self.lam_min)?;
        positive("estimator.lam_max", self.lam_max)?;
        if self.lam_min >= self.lam_max {
            return Err(ConfigError::new(
                "estimator.lam_min",
                self.lam_min,
                &format!("must be < estimator.lam_max = {}", self.lam_max),
            ));
        }
        non_negative("estimator.rate_limit", self.rate_limit)?;
        positive("estimator.antiwindup_tau", self.antiwindup_tau)
    }
}

impl SensorConfig {
    pub fn validate(&self) -> Check {
        each("sensor.noise", &self.noise, non_negative)?;
        each("sensor.resolution", &self.resolution, non_negative)
    }
}

impl NetworkConfig {
    pub fn validate(&self, at: &str, nodes: usize, inputs: usize) -> Check {
        positive(&format!("{at}.width"), self.width)?;
        if self.half_range.len() != inputs {
            return Err(ConfigError::new(
                format!("{at}.half_range"),
                format!("{:?}", self.half_range),
                &format!("must have {inputs} entries (one per input)"),
            ));
        }
        each(&format!("{at}.half_range"), &self.half_range, positive)?;
        match self.layout {
            Layout::Grid => {
                let levels = (nodes as f64).powf(1.0 / inputs as f64).round() as usize;
                if levels.pow(inputs as u32) != nodes {
                    return Err(ConfigError::new(
                        format!("{at}.layout"),
                        "\"grid\"",
                        &format!(
                            "needs rbf.nodes to be a perfect {inputs}th power (rbf.nodes = {nodes}); use \"diagonal\" or \"explicit\""
                        ),
                    ));
                }
            }
            Layout::Diagonal => {}
            Layout::Explicit => {
                if self.centres.len() != nodes || self.centres.iter().any(|row| row.len() != inputs) {
                    let shape = format!("{} rows", self.centres.len());
                    return Err(ConfigError::new(
                        format!("{at}.centres"),
                        shape,
                        &format!("must be {nodes} rows of {inputs} numbers for layout \"explicit\""),
                    ));
                }
                for (i, row) in self.centres.iter().enumerate() {
                    each(&format!("{at}.centres[{i}]"), row, finite)?;
                }
            }
        }
        Ok(())
    }
}

impl ObserverConfig {
    pub fn validate(&self) -> Check {
        for (name, v) in [("P11", self.p11), ("P12", self.p12), ("P21", self.p21), ("P22", self.p22)] {
            positive(&format!("observer.{name}"), v)?;
        }
        positive("observer.Lambda1", self.big_lambda1)?;
        positive("observer.Lambda2", self.big_lambda2)?;
        non_negative("observer.lambda1", self.lambda1)?;
        non_negative("observer.lambda2", self.lambda2)?;
        positive("observer.r1", self.r1)?;
        non_negative("observer.r2", self.r2)?;
        positive("observer.h0", self.h0)?;
        each("observer.x_hat0", &self.x_hat0, finite)
    }
}

impl ControllerConfig {
    pub fn validate(&self) -> Check {
        each("controller.c1", &self.c1, positive)?;
        each("controller.c2", &self.c2, positive)?;
        positive("controller.lambda3", self.lambda3)?;
        non_negative("controller.sigma3", self.sigma3)?;
        positive("controller.lambda4", self.lambda4)?;
        non_negative("controller.sigma4", self.sigma4)?;
        positive("controller.epsilon", self.epsilon)?;
        finite("controller.zeta0", self.zeta0)?;
        positive("controller.d1", self.d1)?;
        positive("controller.lambda5", self.lambda5)?;
        non_negative("controller.sigma5", self.sigma5)?;
        finite("controller.omega0", self.omega0)?;
        if !(1..=50).contains(&self.alpha1_iterations) {
            return Err(ConfigError::new("controller.alpha1_iterations", self.alpha1_iterations, "must be in 1..=50"));
        }
        positive("controller.filter_tau", self.filter_tau)
    }
}

impl SimulationConfig {
    /// The step the recorder counts in: dt, or the sample period when sampled.
    /// With the adaptive integrator, the record interval: a step of the
    /// simulator (`advance`) then ends on each record.
    pub fn step(&self) -> f64 {
        match (self.mode, self.integrator) {
            (Mode::Continuous, Integrator::Rk4) => self.dt,
            (Mode::Continuous, Integrator::Dp5) => self.record_dt,
            (Mode::Sampled, _) => 1.0 / self.sample_rate,
        }
    }

    pub fn validate(&self) -> Check {
        positive("simulation.t_end", self.t_end)?;
        positive("simulation.dt", self.dt)?;
        positive("simulation.sample_rate", self.sample_rate)?;
        positive("simulation.record_dt", self.record_dt)?;
        positive("simulation.divergence_limit", self.divergence_limit)?;
        positive("simulation.command_limit", self.command_limit)?;
        if self.envelope.enabled {
            positive("simulation.envelope.pitch", self.envelope.pitch)?;
            positive("simulation.envelope.yaw_error", self.envelope.yaw_error)?;
            positive("simulation.envelope.rate", self.envelope.rate)?;
        }
        each("simulation.x0", &self.x0, finite)?;
        positive("simulation.rtol", self.rtol)?;
        positive("simulation.atol", self.atol)?;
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

impl Scenario {
    /// Check every rule; the first failure is returned with its field path.
    pub fn validate(&self) -> Check {
        self.plant.validate("plant")?;
        self.model.validate("model")?;
        self.dead_zone.validate("dead_zone")?;
        self.model_dead_zone.validate("model_dead_zone")?;
        each("saturation.limit", &self.saturation.limit, positive)?;
        each("fault.lam", &self.fault.lam, positive)?;
        non_negative("fault.Tf", self.fault.tf)?;
        if !SUPPORTED_NODES.contains(&self.rbf.nodes) {
            return Err(ConfigError::new("rbf.nodes", self.rbf.nodes, &format!("must be one of {SUPPORTED_NODES:?}")));
        }
        self.rbf.observer.validate("rbf.observer", self.rbf.nodes, 4)?;
        self.rbf.controller.validate("rbf.controller", self.rbf.nodes, 8)?;
        self.observer.validate()?;
        self.controller.validate()?;
        self.estimator.validate()?;
        self.sensor.validate()?;
        let e = &self.estimator;
        // 1/h0 within the interval, to rounding (h0 = 1/lam_max is legal).
        let lam0 = 1.0 / self.observer.h0;
        let slack = 1e-12;
        if e.law == FaultLaw::Regressor && !(e.lam_min * (1.0 - slack)..=e.lam_max * (1.0 + slack)).contains(&lam0) {
            return Err(ConfigError::new(
                "observer.h0",
                self.observer.h0,
                &format!(
                    "must give 1/h0 within [estimator.lam_min, estimator.lam_max] = [{}, {}] with estimator.law = \"regressor\"",
                    e.lam_min, e.lam_max
                ),
            ));
        }
        if e.law == FaultLaw::Regressor {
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
        }
        let r = &self.reference;
        for (name, v) in [("amplitude", r.amplitude), ("phase", r.phase), ("offset", r.offset)] {
            each(&format!("reference.{name}"), &v, finite)?;
        }
        each("reference.omega", &r.omega, non_negative)?;
        self.simulation.validate()
    }
}
