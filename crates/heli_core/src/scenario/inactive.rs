//! Settings that the chosen mode ignores: a key set away from its default
//! where another key's value makes it do nothing (`plant.rotor.tau` with
//! `plant.rotor.model = "off"`) says less than it seems to. One rule, read
//! from one table ([`RULES`]): for each group of keys, when they are
//! inactive and which setting makes them so. The Python side turns each
//! finding into a `SuspiciousSettingWarning` naming the key and the mode.

use serde_json::Value;

use crate::control::control_law::ControllerKind;
use crate::control::rbf::Layout;
use crate::model::disturbance::DisturbanceKind;
use crate::model::rotor::{Propeller, RotorModel};
use crate::scenario::config::Scenario;
use crate::scenario::simulation::{Integrator, Mode};

/// A group of keys and when the scenario ignores them: `ignored` returns
/// the setting that makes them inactive (as `"key = value"`), or None when
/// they act.
pub struct Rule {
    pub keys: &'static [&'static str],
    pub ignored: fn(&Scenario) -> Option<String>,
}

fn rotor_model(s: &Scenario) -> &'static str {
    s.plant.rotor.model.name()
}

fn kind_name(s: &Scenario) -> String {
    serde_json::to_value(s.controller.kind).map(|v| v.as_str().unwrap_or("").to_string()).unwrap_or_default()
}

const MOTOR_KEYS: &[&str] = &[
    "plant.rotor.Rm",
    "plant.rotor.kt",
    "plant.rotor.km",
    "plant.rotor.Lm",
    "plant.rotor.Jm",
    "plant.rotor.J_prop",
    "plant.rotor.amp_tau",
    "plant.rotor.i_peak",
    "plant.rotor.propeller",
    "plant.rotor.slew",
];

/// Every group of keys a mode can leave inactive.
pub const RULES: &[Rule] = &[
    Rule {
        keys: &["plant.rotor.tau"],
        ignored: |s| {
            (s.plant.rotor.model != RotorModel::Lag).then(|| format!("plant.rotor.model = \"{}\"", rotor_model(s)))
        },
    },
    Rule {
        keys: MOTOR_KEYS,
        ignored: |s| {
            (s.plant.rotor.model != RotorModel::Motor).then(|| format!("plant.rotor.model = \"{}\"", rotor_model(s)))
        },
    },
    Rule {
        keys: &["plant.rotor.b"],
        ignored: |s| match (s.plant.rotor.model, s.plant.rotor.propeller) {
            (RotorModel::Motor, Propeller::Quadratic) => Some("plant.rotor.propeller = \"quadratic\"".into()),
            (RotorModel::Motor, Propeller::Linear) => None,
            _ => Some(format!("plant.rotor.model = \"{}\"", rotor_model(s))),
        },
    },
    Rule {
        keys: &["plant.rotor.c2", "plant.rotor.thrust_gain"],
        ignored: |s| match (s.plant.rotor.model, s.plant.rotor.propeller) {
            (RotorModel::Motor, Propeller::Quadratic) => None,
            (RotorModel::Motor, Propeller::Linear) => Some("plant.rotor.propeller = \"linear\"".into()),
            _ => Some(format!("plant.rotor.model = \"{}\"", rotor_model(s))),
        },
    },
    Rule {
        keys: &["plant.stops.lower", "plant.stops.upper", "plant.stops.stiffness", "plant.stops.damping"],
        ignored: |s| (!s.plant.stops.enabled).then(|| "plant.stops.enabled = false".into()),
    },
    Rule { keys: &["plant.pivot.theta0"], ignored: |s| (s.plant.pivot.kg == 0.0).then(|| "plant.pivot.KG = 0".into()) },
    Rule {
        // The grid path's I L exponentials are libm's whatever `rbf.exp` says
        // (`control/rbf.rs`): the setting reaches only the direct path.
        keys: &["rbf.exp"],
        ignored: |s| {
            (s.rbf.observer.layout == Layout::Grid && s.rbf.controller.layout == Layout::Grid)
                .then(|| "rbf.observer.layout = rbf.controller.layout = \"grid\"".into())
        },
    },
    Rule {
        keys: &["saturation.limit"],
        ignored: |s| (!s.saturation.enabled).then(|| "saturation.enabled = false".into()),
    },
    Rule {
        keys: &["dead_zone.br", "dead_zone.bl", "dead_zone.hr", "dead_zone.hl"],
        ignored: |s| (!s.dead_zone.enabled).then(|| "dead_zone.enabled = false".into()),
    },
    Rule {
        keys: &["simulation.sample_rate"],
        ignored: |s| (s.simulation.mode == Mode::Continuous).then(|| "simulation.mode = \"continuous\"".into()),
    },
    Rule {
        keys: &["simulation.rtol", "simulation.atol"],
        ignored: |s| match (s.simulation.mode, s.simulation.integrator) {
            (Mode::Sampled, _) => Some("simulation.mode = \"sampled\"".into()),
            (_, Integrator::Rk4) => Some("simulation.integrator = \"rk4\"".into()),
            _ => None,
        },
    },
    Rule {
        keys: &["simulation.corner_events"],
        ignored: |s| match (s.simulation.mode, s.simulation.integrator) {
            (Mode::Sampled, _) => Some("simulation.mode = \"sampled\"".into()),
            (_, Integrator::Dp5) => Some("simulation.integrator = \"dp5\"".into()),
            _ => None,
        },
    },
    Rule {
        keys: &[
            "disturbance.amplitude",
            "disturbance.bandwidth",
            "disturbance.mean",
            "disturbance.seed",
            "disturbance.sample_dt",
        ],
        ignored: |s| (s.disturbance.kind == DisturbanceKind::None).then(|| "disturbance.kind = \"none\"".into()),
    },
    Rule { keys: &["sensor.seed"], ignored: |s| (s.sensor.noise == [0.0, 0.0]).then(|| "sensor.noise = 0".into()) },
    Rule {
        keys: &["controller.d1", "controller.lambda5", "controller.sigma5", "controller.omega0"],
        ignored: |s| {
            (s.controller.kind != ControllerKind::Comparison).then(|| format!("controller.kind = \"{}\"", kind_name(s)))
        },
    },
    Rule {
        keys: &["baseline.lqr_k"],
        ignored: |s| {
            (s.controller.kind != ControllerKind::Lqr).then(|| format!("controller.kind = \"{}\"", kind_name(s)))
        },
    },
    Rule {
        keys: &["baseline.kp", "baseline.ki", "baseline.kd", "baseline.decoupler"],
        ignored: |s| {
            (s.controller.kind != ControllerKind::Pid).then(|| format!("controller.kind = \"{}\"", kind_name(s)))
        },
    },
    Rule {
        keys: &["baseline.rate", "baseline.rate_tau", "baseline.feedforward", "baseline.antiwindup"],
        ignored: |s| (!s.controller.kind.is_baseline()).then(|| format!("controller.kind = \"{}\"", kind_name(s))),
    },
    Rule {
        keys: &[
            "excitation.signal",
            "excitation.amplitude",
            "excitation.offset",
            "excitation.start",
            "excitation.f0",
            "excitation.f1",
            "excitation.sweep",
            "excitation.hold",
            "excitation.seed",
        ],
        ignored: |s| {
            (s.controller.kind != ControllerKind::Excitation).then(|| format!("controller.kind = \"{}\"", kind_name(s)))
        },
    },
];

/// The value at a dotted path of a scenario's JSON form.
fn at<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(v, |node, key| node.get(key))
}

impl Scenario {
    /// Every key set away from its default that the scenario's own settings
    /// make inactive: (key, the setting that ignores it), in [`RULES`] order.
    pub fn inactive_settings(&self) -> Vec<(&'static str, String)> {
        let (mine, defaults) = match (serde_json::to_value(self), serde_json::to_value(Scenario::default())) {
            (Ok(a), Ok(b)) => (a, b),
            _ => return Vec::new(),
        };
        let mut out = Vec::new();
        for rule in RULES {
            let Some(why) = (rule.ignored)(self) else { continue };
            for &key in rule.keys {
                if at(&mine, key) != at(&defaults, key) {
                    out.push((key, why.clone()));
                }
            }
        }
        out
    }
}
