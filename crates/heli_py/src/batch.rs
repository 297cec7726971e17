//! `run_batch`: many scenarios in one call, spread over the cores by rayon
//! with the interpreter lock released. Each run's outcome (metrics, optional
//! trajectory, or the error that stopped it) is returned in input order.

use heli_core::metrics::Metrics;
use heli_core::Scenario;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::errors::heli_error;
use crate::simulator::{metrics_dict, AnySim, Buffers};

enum Outcome {
    Done(Metrics, Option<(Buffers, usize)>),
    Invalid(String, String),
}

fn run_one(json: &str, keep: bool) -> Outcome {
    let sc = match Scenario::from_json(json) {
        Ok(sc) => sc,
        Err(e) => return Outcome::Invalid(e.field, e.message),
    };
    match AnySim::new(&sc) {
        Ok(mut sim) => {
            let (metrics, trajectory) = sim.run(keep);
            Outcome::Done(metrics, trajectory)
        }
        Err(Some(e)) => Outcome::Invalid(e.field, e.message),
        Err(None) => Outcome::Invalid("rbf.nodes".into(), format!("rbf.nodes = {} is not built", sc.rbf.nodes)),
    }
}

/// Run every JSON scenario to its t_end. `workers` threads (default: all
/// cores); `trajectories` also returns each run's records (at its
/// `simulation.record_dt`). Each entry is a dict with `status` ("ok",
/// "diverged" or "invalid"), `metrics` (or None), `field` and `message` for
/// invalid runs, and `trajectory` (a dict of arrays) when asked.
#[pyfunction]
#[pyo3(signature = (scenarios, trajectories=false, workers=None))]
pub fn run_batch<'py>(
    py: Python<'py>,
    scenarios: Vec<String>,
    trajectories: bool,
    workers: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers.unwrap_or(0))
        .build()
        .map_err(|e| heli_error(format!("cannot start {workers:?} worker threads: {e}")))?;
    let outcomes: Vec<Outcome> =
        py.detach(|| pool.install(|| scenarios.par_iter().map(|json| run_one(json, trajectories)).collect()));
    outcomes
        .into_iter()
        .map(|outcome| {
            let d = PyDict::new(py);
            match outcome {
                Outcome::Done(metrics, trajectory) => {
                    d.set_item("status", if metrics.diverged { "diverged" } else { "ok" })?;
                    d.set_item("metrics", metrics_dict(py, &metrics)?)?;
                    if let Some((buffers, n)) = trajectory {
                        d.set_item("trajectory", buffers.into_dict(py, n)?)?;
                    }
                }
                Outcome::Invalid(field, message) => {
                    d.set_item("status", "invalid")?;
                    d.set_item("metrics", py.None())?;
                    d.set_item("field", field)?;
                    d.set_item("message", message)?;
                }
            }
            Ok(d)
        })
        .collect()
}
