//! One of the two lag-aware controllers as a sampled loop runs it
//! (`docs/ftc-machine.md`): per sample, the rotor speeds (the tachometers,
//! or the model's estimate where a loop has none), the measured thrust,
//! the fault estimate and h_hat y_f, the bumpless rescaling of the
//! observers, the law of `controller.kind`, its limits (current and
//! voltage at the measured speed), the nominal dead-zone inverse and the
//! saturation; then the law's states step once. A discrete design: its
//! state advances one sample period per call, whatever the time stamps.

use crate::control::control_law::ControllerKind;
use crate::control::controller::{ControlOutput, NetworkTerms};
use crate::control::ftc::backstepping::Backstepping;
use crate::control::ftc::config::FtcConfig;
use crate::control::ftc::estimator::FaultEstimator;
use crate::control::ftc::lqi::Lqi;
use crate::control::ftc::lqi_config::FtLqrConfig;
use crate::control::ftc::thrust::ThrustModel;
use crate::linalg::{Vec2, Vec4};
use crate::model::actuator::{DeadZone, Saturation};
use crate::model::plant::PlantParams;
use crate::model::reference::Reference;

/// The sections a lag-aware controller is built from, lent by a validated
/// scenario.
#[derive(Debug, Clone, Copy)]
pub struct LagAwareSetup<'a> {
    pub kind: ControllerKind,
    pub model: &'a PlantParams,
    pub saturation: Saturation,
    pub model_dead_zone: DeadZone,
    pub reference: &'a Reference,
    pub ftc: &'a FtcConfig,
    pub ftlqr: &'a FtLqrConfig,
    /// The sample period (s): `1 / simulation.sample_rate`.
    pub period: f64,
}

/// The law of the kind (boxed: allocated once, at the build).
#[derive(Debug, Clone)]
enum Law {
    Backstepping(Box<Backstepping>),
    Lqi(Box<Lqi>),
}

/// A lag-aware controller and its state (module docs).
#[derive(Debug, Clone)]
pub struct LagAware {
    period: f64,
    bumpless: bool,
    reference: Reference,
    thrust: ThrustModel,
    estimator: FaultEstimator,
    law: Law,
    started: bool,
    lam_prev: Vec2,
    x_hat: Vec4,
    speed: Vec2,
}

impl LagAware {
    pub fn new(s: LagAwareSetup<'_>) -> Self {
        let thrust = ThrustModel::new(s.model, s.saturation, s.model_dead_zone, s.ftc.i_max, s.ftc.dz_smooth);
        let law = match s.kind {
            ControllerKind::Ftlqr => Law::Lqi(Box::new(Lqi::new(s.ftlqr, s.model, &thrust, s.period))),
            _ => Law::Backstepping(Box::new(Backstepping::new(s.ftc, s.model, &thrust))),
        };
        Self {
            period: s.period,
            bumpless: s.ftc.bumpless,
            reference: *s.reference,
            estimator: FaultEstimator::new(&s.ftc.estimator, s.model, s.period),
            thrust,
            law,
            started: false,
            lam_prev: Vec2::repeat(1.0),
            x_hat: Vec4::zeros(),
            speed: Vec2::zeros(),
        }
    }

    /// Back to the state before the first sample.
    pub fn reset(&mut self) {
        self.started = false;
        self.estimator.reset();
        self.thrust.reset_estimate();
        self.lam_prev = Vec2::repeat(1.0);
    }

    /// lambda_hat per channel.
    pub fn lambda(&self) -> Vec2 {
        self.estimator.lambda()
    }

    /// The observer's (or filter's) `[x1_hat, x2_hat]` at the last sample.
    pub fn x_hat(&self) -> Vec4 {
        self.x_hat
    }

    /// The LQ servo's integrals (zero for the backstepping controller).
    pub fn integral(&self) -> Vec2 {
        match &self.law {
            Law::Lqi(l) => l.integral(),
            Law::Backstepping(_) => Vec2::zeros(),
        }
    }

    /// The rotor speeds (rad/s) the last sample used.
    pub fn speed(&self) -> Vec2 {
        self.speed
    }

    /// The fault estimator (for its calibration and events).
    pub fn estimator(&self) -> &FaultEstimator {
        &self.estimator
    }

    /// One sample at t: y_f, the tachometers' speeds (rad/s; NaN where there
    /// are none: the model's estimate then) and, with `held`, the command the
    /// plant kept (the law's states then advance under it, and it is returned).
    pub fn step(&mut self, t: f64, y_f: &Vec2, rotor_speed: &Vec2, held: Option<&Vec2>) -> ControlOutput {
        if !self.started {
            self.x_hat = Vec4::new(y_f[0], y_f[1], 0.0, 0.0);
        }
        let estimate = self.thrust.estimated_speed();
        self.speed = Vec2::from_fn(|j, _| if rotor_speed[j].is_finite() { rotor_speed[j] } else { estimate[j] });
        let (w, f) = (self.speed, self.thrust.thrust(&self.speed));
        let lam = self.estimator.step(t, y_f, &f, &self.x_hat);
        let y_c = y_f.component_mul(&lam.map(|l| 1.0 / l)); // h_hat y_f, (21)
        self.start_or_rescale(&y_c, &f, &lam);
        let quarantined = [0, 1].map(|i| self.estimator.quarantined(i));
        let jet = self.reference.jet(t);
        let (v, steps) = match &mut self.law {
            Law::Backstepping(b) => {
                self.x_hat = b.x_hat();
                let nu = Vec2::from_fn(|i, _| if quarantined[i] { 0.0 } else { y_c[i] - b.x_hat()[i] });
                b.command(&jet, &w, &f, &nu, &self.thrust)
            }
            Law::Lqi(l) => {
                let v = l.command(&jet, &y_c, &f, quarantined);
                self.x_hat = l.x_hat();
                let z1 = Vec2::new(self.x_hat[0], self.x_hat[1]) - jet[0];
                let z2 = Vec2::new(self.x_hat[2], self.x_hat[3]) - jet[1];
                let nan = Vec2::repeat(f64::NAN);
                (v, super::backstepping::Steps { z1, z2, alpha1: jet[1], alpha1_dot: jet[2], gamma: nan })
            }
        };
        let (u, v_lim) = match held {
            Some(u) => (*u, self.thrust.applied(u)),
            None => {
                let v_lim = self.thrust.limit(&v, &w);
                (self.thrust.command(&v_lim), v_lim)
            }
        };
        match &mut self.law {
            Law::Backstepping(b) => b.advance(self.period),
            Law::Lqi(l) => l.advance(&jet[0], &v, &v_lim, self.period),
        }
        self.thrust.advance_estimate(&self.thrust.applied(&u), self.period);
        let networks = NetworkTerms::unmeasured();
        ControlOutput {
            u,
            z1: steps.z1,
            z2: steps.z2,
            alpha1: steps.alpha1,
            alpha1_dot: steps.alpha1_dot,
            gamma: steps.gamma,
            networks,
        }
    }

    /// The law's states at the first sample, else their bumpless rescaling
    /// by `lambda_prev / lambda` where the estimator allows it.
    fn start_or_rescale(&mut self, y_c: &Vec2, f: &Vec2, lam: &Vec2) {
        if !self.started {
            self.started = true;
            self.lam_prev = Vec2::repeat(1.0);
            match &mut self.law {
                Law::Backstepping(b) => b.start(y_c),
                Law::Lqi(l) => l.start(y_c, f),
            }
        }
        if self.bumpless {
            let s = Vec2::from_fn(|i, _| if self.estimator.rescales(i) { self.lam_prev[i] / lam[i] } else { 1.0 });
            match &mut self.law {
                Law::Backstepping(b) => b.rescale(&s),
                Law::Lqi(l) => l.rescale(&s),
            }
            self.lam_prev = *lam;
        }
    }
}
