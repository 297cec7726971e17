//! `run_batch`: many scenarios in one call, spread over the cores by rayon
//! with the interpreter lock released. Each run's outcome (metrics, optional
//! trajectory, or the error that stopped it) is returned in input order.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use heli_core::simulator::metrics::Metrics;
use heli_core::Scenario;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::errors::heli_error;
use crate::interrupt::run_interruptibly;
use crate::simulator::{metrics_dict, AnySim, Buffers};

/// The worker pools built so far, by thread count (0: one per core): built
/// once, reused by every later call (calls made at once share its threads).
static POOLS: Mutex<Vec<(usize, Arc<rayon::ThreadPool>)>> = Mutex::new(Vec::new());

fn pool(threads: usize) -> PyResult<Arc<rayon::ThreadPool>> {
    let mut pools = POOLS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, p)) = pools.iter().find(|(n, _)| *n == threads) {
        return Ok(Arc::clone(p));
    }
    let p = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| heli_error(format!("cannot start {threads} worker threads: {e}")))?;
    let p = Arc::new(p);
    pools.push((threads, Arc::clone(&p)));
    Ok(p)
}

enum Outcome {
    Done(Metrics, Option<(Buffers, usize)>),
    Invalid(String, String),
    Cancelled,
}

fn run_one(json: &str, keep: bool, cancel: &AtomicBool) -> Outcome {
    if cancel.load(Ordering::Relaxed) {
        return Outcome::Cancelled;
    }
    let sc = match Scenario::from_json(json) {
        Ok(sc) => sc,
        Err(e) => return Outcome::Invalid(e.field, e.message),
    };
    match AnySim::new(&sc) {
        Ok(mut sim) => match sim.run(keep, cancel) {
            Some((metrics, trajectory)) => Outcome::Done(metrics, trajectory),
            None => Outcome::Cancelled,
        },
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
    // One worker: no pool, so that calls from several Python threads (a
    // thread executor's chunks) run side by side instead of queueing on a
    // shared one-thread pool.
    let pool = if workers == Some(1) { None } else { Some(pool(workers.unwrap_or(0))?) };
    // Ctrl-C: every run stops within a few thousand steps and the handler's
    // KeyboardInterrupt is raised here.
    let outcomes: Vec<Outcome> = py.detach(|| {
        run_interruptibly(|cancel| match &pool {
            // One run per piece of work, so that an idle thread can take any
            // run not yet started: rayon's leaves hold several runs otherwise,
            // and a leaf of long runs (a list sorted longest first) kept one
            // core busy while the other idled (1.5 of 2 cores; BENCHMARKS.md).
            Some(pool) => pool.install(|| {
                scenarios.par_iter().with_max_len(1).map(|json| run_one(json, trajectories, cancel)).collect()
            }),
            None => scenarios.iter().map(|json| run_one(json, trajectories, cancel)).collect(),
        })
    })?;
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
                Outcome::Cancelled => unreachable!("a cancelled batch raised above"),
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
