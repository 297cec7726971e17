//! The metric table: every entry of a run's [`Metrics`] with its name,
//! component labels, units, long name and kind, and how to read it from the
//! metrics. The one table that the bindings, results, sweeps, the report and
//! the real-time summary read (the bindings hand it on as `metric_table()`
//! and build each run's metrics from it).

use crate::simulator::metrics::Metrics;
use MetricValue::{Flag, Numbers, Outcome, Text};

/// A metric's value in one run, of the kind its [`MetricInfo::kind`] names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MetricValue<'a> {
    /// "number": one per component (one for a single number); NaN where
    /// there were no samples (None in Python).
    Numbers(&'a [f64]),
    /// "flag": `diverged`.
    Flag(bool),
    /// "text": the bound a diverged run broke, its configuration field
    /// (None when it did not diverge).
    Text(Option<&'static str>),
    /// "outcome": when and how the run ended, kept for a diverged run; a
    /// value that is not finite stands for none (None in Python).
    Outcome(f64),
}

/// What a metric is and where its value is.
#[derive(Debug, Clone, Copy)]
pub struct MetricInfo {
    pub name: &'static str,
    /// Labels of its components; empty for a single number.
    pub components: &'static [&'static str],
    /// Unit of each component (one for a single number); "1" for a pure number.
    pub units: &'static [&'static str],
    pub long_name: &'static str,
    /// "number": a metric of the trajectory (None once the run diverged);
    /// "outcome": when and how it ended (kept for a diverged run);
    /// "flag", "text": `diverged`, `diverged_reason`.
    pub kind: &'static str,
    /// Its value in a run's metrics.
    pub value: fn(&Metrics) -> MetricValue<'_>,
}

const CHANNELS: [&str; 2] = ["theta", "psi"];
const INPUTS: [&str; 2] = ["u1", "u2"];
const AXES: [&str; 2] = ["pitch", "yaw"];
const OBSERVER_ERRORS: [&str; 4] = ["e1", "e2", "e3", "e4"];
const STATE_UNITS: [&str; 4] = ["rad", "rad", "rad/s", "rad/s"];
const RAD: [&str; 2] = ["rad", "rad"];
const VOLTS: [&str; 2] = ["V", "V"];
const PURE: [&str; 2] = ["1", "1"];

const fn info(
    name: &'static str,
    components: &'static [&'static str],
    units: &'static [&'static str],
    long_name: &'static str,
    kind: &'static str,
    value: fn(&Metrics) -> MetricValue<'_>,
) -> MetricInfo {
    MetricInfo { name, components, units, long_name, kind, value }
}

/// A single number.
fn one(v: &f64) -> MetricValue<'_> {
    MetricValue::Numbers(std::slice::from_ref(v))
}

/// Every entry of a run's metrics, in the order the bindings return them.
#[rustfmt::skip]
pub const METRIC_TABLE: [MetricInfo; 22] = [
    info("tracking_rms_pre", &CHANNELS, &RAD, "RMS of x1 - x_d before Tf", "number", |m| Numbers(&m.tracking_rms_pre)),
    info("tracking_rms_post", &CHANNELS, &RAD, "RMS of x1 - x_d after Tf", "number", |m| Numbers(&m.tracking_rms_post)),
    info("tracking_max_pre", &CHANNELS, &RAD, "largest |x1 - x_d| before Tf", "number",
         |m| Numbers(&m.tracking_max_pre)),
    info("tracking_max_post", &CHANNELS, &RAD, "largest |x1 - x_d| after Tf", "number",
         |m| Numbers(&m.tracking_max_post)),
    info("observer_rms_pre", &OBSERVER_ERRORS, &STATE_UNITS, "RMS of x - x_hat before Tf", "number",
         |m| Numbers(&m.observer_rms_pre)),
    info("observer_rms_post", &OBSERVER_ERRORS, &STATE_UNITS, "RMS of x - x_hat after Tf", "number",
         |m| Numbers(&m.observer_rms_post)),
    info("lambda_settle_time", &[], &["s"], "time after Tf for lambda_hat to settle within 2 %", "number",
         |m| one(&m.lambda_settle_time)),
    info("lambda_hat_final", &[], &["1"], "final lambda_hat", "number", |m| one(&m.lambda_hat_final)),
    info("peak_u", &INPUTS, &VOLTS, "largest |u|, the command", "number", |m| Numbers(&m.peak_u)),
    info("peak_u_applied", &INPUTS, &VOLTS, "largest |O(sat(u))|, the applied voltage", "number",
         |m| Numbers(&m.peak_u_applied)),
    info("controller_network_share", &AXES, &PURE, "share of the controller network in u", "number",
         |m| Numbers(&m.controller_network_share)),
    info("observer_network_share", &AXES, &PURE, "share of the observer network in x_hat2'", "number",
         |m| Numbers(&m.observer_network_share)),
    info("controller_activation_peak", &[], &["1"], "peak of max_i S_i(X)", "number",
         |m| one(&m.controller_activation_peak)),
    info("controller_activation_mean", &[], &["1"], "mean of max_i S_i(X)", "number",
         |m| one(&m.controller_activation_mean)),
    info("observer_activation_peak", &[], &["1"], "peak of max_i S_i(x_hat)", "number",
         |m| one(&m.observer_activation_peak)),
    info("observer_activation_mean", &[], &["1"], "mean of max_i S_i(x_hat)", "number",
         |m| one(&m.observer_activation_mean)),
    info("diverged", &[], &["1"], "whether the run diverged", "flag", |m| Flag(m.diverged)),
    info("t_diverged", &[], &["s"], "time the run diverged", "outcome", |m| Outcome(m.t_diverged)),
    info("diverged_reason", &[], &["1"], "the bound it broke (its configuration field)", "text",
         |m| Text(m.divergence.map(|w| w.reason.field()))),
    info("diverged_value", &[], &["1"], "value that broke the divergence bound", "outcome",
         |m| Outcome(m.divergence.map_or(f64::NAN, |w| w.value))),
    info("diverged_bound", &[], &["1"], "divergence bound it broke", "outcome",
         |m| Outcome(m.divergence.map_or(f64::NAN, |w| w.bound))),
    info("t_last", &[], &["s"], "time of the last sample", "outcome", |m| Outcome(m.t_last)),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulator::metrics::MetricsAccumulator;

    /// Every entry's value is of its kind, a "number" as wide as its
    /// components (one for a single number), with one unit per component;
    /// the names are unique.
    #[test]
    fn the_metric_table_matches_the_metrics() {
        let m = MetricsAccumulator::new(1.0, 0.6).finish();
        for e in METRIC_TABLE {
            assert_eq!(e.units.len(), e.components.len().max(1), "{}", e.name);
            let kind = match (e.value)(&m) {
                Numbers(v) => {
                    assert_eq!(v.len(), e.components.len().max(1), "{}", e.name);
                    "number"
                }
                Flag(_) => "flag",
                Text(_) => "text",
                Outcome(_) => "outcome",
            };
            assert_eq!(kind, e.kind, "{}", e.name);
        }
        let names: std::collections::BTreeSet<_> = METRIC_TABLE.iter().map(|e| e.name).collect();
        assert_eq!(names.len(), METRIC_TABLE.len(), "names are unique");
    }
}
