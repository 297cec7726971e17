//! `Simulator` and `open_loop` for Python.

use heli_core::simulator::divergence::{Divergence, DivergenceReason};
use heli_core::simulator::metric_table::{MetricValue, METRIC_TABLE};
use heli_core::simulator::metrics::Metrics;
use heli_core::simulator::{Record, Sample, Simulator as CoreSimulator};
use heli_core::{Scenario, Vec4};
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard, TryLockError};

use crate::errors::{config_error, heli_error};
use crate::interrupt::SignalCheck;
use crate::nodes::{build_error, by_nodes, with_nodes};

by_nodes!(AnySim, CoreSimulator);

macro_rules! with_sim {
    ($any:expr, $s:ident => $body:expr) => {
        with_nodes!($any, AnySim, $s => $body)
    };
}

impl AnySim {
    /// Run to t_end; the trajectory only if `keep`. Returns rows written, or
    /// None if `cancel` was set (checked every few thousand steps).
    pub(crate) fn run(&mut self, keep: bool, cancel: &AtomicBool) -> Option<(Metrics, Option<(Buffers, usize)>)> {
        let stop = || cancel.load(Ordering::Relaxed);
        with_sim!(self, s => {
            if keep {
                let mut b = Buffers::new(s.records_remaining());
                let n = s.rollout_checked(&mut b.record(), stop).ok()?;
                Some((s.metrics(), Some((b, n))))
            } else {
                s.run_to_end_checked(stop).ok()?;
                Some((s.metrics(), None))
            }
        })
    }
}

/// Owned buffers for one rollout, handed to numpy without copying.
pub(crate) struct Buffers {
    t: Vec<f64>,
    x: Vec<f64>,
    x_hat: Vec<f64>,
    x_d: Vec<f64>,
    u: Vec<f64>,
    u_applied: Vec<f64>,
    y_f: Vec<f64>,
    lambda_hat: Vec<f64>,
    zeta_hat: Vec<f64>,
}

impl Buffers {
    pub(crate) fn new(n: usize) -> Self {
        let z = |k: usize| vec![0.0; k * n];
        Self {
            t: z(1),
            x: z(4),
            x_hat: z(4),
            x_d: z(2),
            u: z(2),
            u_applied: z(2),
            y_f: z(2),
            lambda_hat: z(1),
            zeta_hat: z(1),
        }
    }

    pub(crate) fn record(&mut self) -> Record<'_> {
        Record {
            t: &mut self.t,
            x: &mut self.x,
            x_hat: &mut self.x_hat,
            x_d: &mut self.x_d,
            u: &mut self.u,
            u_applied: &mut self.u_applied,
            y_f: &mut self.y_f,
            lambda_hat: &mut self.lambda_hat,
            zeta_hat: &mut self.zeta_hat,
        }
    }

    /// Keep the first `n` rows and hand every buffer to numpy.
    pub(crate) fn into_dict<'py>(self, py: Python<'py>, n: usize) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let columns = [
            ("t", self.t, 1),
            ("x", self.x, 4),
            ("x_hat", self.x_hat, 4),
            ("x_d", self.x_d, 2),
            ("u", self.u, 2),
            ("u_applied", self.u_applied, 2),
            ("y_f", self.y_f, 2),
            ("lambda_hat", self.lambda_hat, 1),
            ("zeta_hat", self.zeta_hat, 1),
        ];
        for (name, mut v, width) in columns {
            v.truncate(n * width);
            let a = v.into_pyarray(py);
            if width == 1 {
                d.set_item(name, a)?;
            } else {
                d.set_item(name, a.reshape([n, width])?)?;
            }
        }
        Ok(d)
    }
}

fn sample_dict<'py>(py: Python<'py>, s: &Sample) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", s.t)?;
    for (name, v) in [("x", s.x.as_slice()), ("x_hat", s.x_hat.as_slice())] {
        d.set_item(name, v.to_vec().into_pyarray(py))?;
    }
    for (name, v) in [("x_d", &s.x_d), ("u", &s.u), ("u_applied", &s.u_applied), ("y_f", &s.y_f)] {
        d.set_item(name, v.as_slice().to_vec().into_pyarray(py))?;
    }
    d.set_item("lambda_hat", s.lambda_hat)?;
    d.set_item("zeta_hat", s.zeta_hat)?;
    Ok(d)
}

/// NaN (no samples) becomes None.
fn opt(v: f64) -> Option<f64> {
    (!v.is_nan()).then_some(v)
}

/// The run's metrics as a dict, in the order of the core's metric table
/// (`heli_core::simulator::metric_table::METRIC_TABLE`): lists per component,
/// a number for a single one, None where there is none (NaN in the core, or
/// an outcome that is not finite).
pub(crate) fn metrics_dict<'py>(py: Python<'py>, m: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for e in METRIC_TABLE {
        match (e.value)(m) {
            MetricValue::Numbers(v) if e.components.is_empty() => d.set_item(e.name, opt(v[0]))?,
            MetricValue::Numbers(v) => d.set_item(e.name, v.iter().map(|&x| opt(x)).collect::<Vec<_>>())?,
            MetricValue::Flag(b) => d.set_item(e.name, b)?,
            MetricValue::Text(s) => d.set_item(e.name, s)?,
            MetricValue::Outcome(v) => d.set_item(e.name, Some(v).filter(|v| v.is_finite()))?,
        }
    }
    Ok(d)
}

/// The core's metric table: per metric its name, component labels, units,
/// long name and kind (`heli_core::simulator::metric_table::MetricInfo`).
#[pyfunction]
pub fn metric_table<'py>(py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    METRIC_TABLE
        .iter()
        .map(|e| {
            let d = PyDict::new(py);
            d.set_item("name", e.name)?;
            d.set_item("components", e.components.to_vec())?;
            d.set_item("units", e.units.to_vec())?;
            d.set_item("long_name", e.long_name)?;
            d.set_item("kind", e.kind)?;
            Ok(d)
        })
        .collect()
}

/// A closed-loop simulation built from a validated JSON scenario. One run,
/// stepped by one thread at a time: a second thread that calls it while the
/// first is inside is refused with a clear error (it never waits on, or
/// corrupts, the run).
#[pyclass(module = "heli._core", frozen)]
pub struct Simulator {
    inner: Mutex<AnySim>,
}

impl Simulator {
    /// The run, or the error a second thread gets.
    fn run(&self) -> PyResult<MutexGuard<'_, AnySim>> {
        match self.inner.try_lock() {
            Ok(guard) => Ok(guard),
            Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(TryLockError::WouldBlock) => Err(heli_error(
                "this Simulator is in use by another thread: a Simulator steps one run; make one per thread \
                 (heli.simulator(scenario))"
                    .into(),
            )),
        }
    }
}

#[pymethods]
impl Simulator {
    #[new]
    fn new(json: &str) -> PyResult<Self> {
        let sc = Scenario::from_json(json).map_err(config_error)?;
        let inner = AnySim::new(&sc).map_err(|e| build_error(e, sc.rbf.nodes))?;
        Ok(Self { inner: Mutex::new(inner) })
    }

    /// The current time (s).
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(with_sim!(&*self.run()?, s => s.time()))
    }

    #[getter]
    fn diverged(&self) -> PyResult<bool> {
        Ok(with_sim!(&*self.run()?, s => s.diverged()))
    }

    /// Records a rollout from now to t_end gives: the instants of the record
    /// grid (every record_dt from t = 0) not yet handed out.
    #[getter]
    fn records_remaining(&self) -> PyResult<usize> {
        Ok(with_sim!(&*self.run()?, s => s.records_remaining()))
    }

    /// The sample at the current instant, then advance one step (dt, or one
    /// sample period in sampled mode; never past t_end). None once the run
    /// has diverged; after the sample at t_end, heli.HeliError.
    fn step<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let mut guard = self.run()?;
        let sample = with_sim!(&mut *guard, s => s.next_sample().map_err(|_| heli_error(format!(
            "Simulator.step: the run has reached t_end = {} s and its last sample was handed out; \
             make a new simulator to run again", s.time()))))?;
        sample.map(|s| sample_dict(py, &s)).transpose()
    }

    /// Record `n` samples on the record grid (default: every one left to
    /// t_end), with the interpreter lock released; never more than remain
    /// (`records_remaining`), never past t_end. Fewer rows come back if the
    /// run diverges; Ctrl-C raises KeyboardInterrupt within a few thousand steps.
    #[pyo3(signature = (n=None))]
    fn rollout<'py>(&self, py: Python<'py>, n: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
        let mut guard = self.run()?;
        let remaining = with_sim!(&*guard, s => s.records_remaining());
        let n = match n {
            None => remaining,
            Some(v) => record_count(v)?.min(remaining),
        };
        let mut buffers = Buffers::new(n);
        let inner = &mut *guard;
        let mut check = SignalCheck::default();
        let written = py.detach(|| with_sim!(inner, s => s.rollout_checked(&mut buffers.record(), || check.stop())));
        // Ctrl-C: the handler's KeyboardInterrupt, the rows so far dropped
        let written = check.result(written)?.map_err(|_| heli_error("the rollout was cancelled".into()))?;
        buffers.into_dict(py, written)
    }

    /// The run's metrics so far (see heli.Result.metrics).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        metrics_dict(py, &with_sim!(&*self.run()?, s => s.metrics()))
    }
}

/// A rollout's record count: a Python int >= 0 (a bool or float is a
/// TypeError; a negative or astronomically large one a ConfigError).
fn record_count(v: &Bound<'_, PyAny>) -> PyResult<usize> {
    if v.is_instance_of::<pyo3::types::PyBool>() || !v.is_instance_of::<pyo3::types::PyInt>() {
        let kind = v.get_type().name()?;
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "Simulator.rollout(n): n must be an int (a count of records), got {kind}"
        )));
    }
    match v.extract::<i128>() {
        Ok(n) if n >= 0 => Ok(usize::try_from(n).unwrap_or(usize::MAX)),
        _ => Err(config_error(heli_core::ConfigError::new("n", v, "must be a count of records >= 0"))),
    }
}

/// The metrics of recorded samples (a hardware log), by the same accumulator
/// the simulator uses: `t` (n,), `x`, `x_hat` (n, 4), `x_d`, `u`, `u_applied`
/// (n, 2), `lambda_hat` (n,); `tf`, `lam` (the scalar target) and the time of
/// divergence, if any.
#[pyfunction]
#[pyo3(signature = (t, x, x_hat, x_d, u, u_applied, lambda_hat, tf, lam, t_diverged=None))]
pub fn metrics_of<'py>(
    py: Python<'py>,
    t: numpy::PyReadonlyArray1<'py, f64>,
    x: PyReadonlyArray2<'py, f64>,
    x_hat: PyReadonlyArray2<'py, f64>,
    x_d: PyReadonlyArray2<'py, f64>,
    u: PyReadonlyArray2<'py, f64>,
    u_applied: PyReadonlyArray2<'py, f64>,
    lambda_hat: numpy::PyReadonlyArray1<'py, f64>,
    tf: f64,
    lam: f64,
    t_diverged: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let (t, lambda_hat) = (t.as_array(), lambda_hat.as_array());
    let (x, x_hat, x_d, u, u_applied) =
        (x.as_array(), x_hat.as_array(), x_d.as_array(), u.as_array(), u_applied.as_array());
    let n = t.len();
    let shapes = [(x.shape(), 4), (x_hat.shape(), 4), (x_d.shape(), 2), (u.shape(), 2), (u_applied.shape(), 2)];
    if lambda_hat.len() != n || shapes.iter().any(|(s, w)| s[0] != n || s[1] != *w) {
        return Err(heli_error(format!(
            "metrics_of: arrays must have {n} rows of 4 (x, x_hat) or 2 (x_d, u, u_applied)"
        )));
    }
    let mut acc = heli_core::simulator::metrics::MetricsAccumulator::new(tf, lam);
    let v2 = |a: &numpy::ndarray::ArrayView2<f64>, i: usize| heli_core::Vec2::new(a[[i, 0]], a[[i, 1]]);
    let v4 = |a: &numpy::ndarray::ArrayView2<f64>, i: usize| Vec4::new(a[[i, 0]], a[[i, 1]], a[[i, 2]], a[[i, 3]]);
    for i in 0..n {
        // every row of a trajectory is an instant of its record grid
        let (x_i, x_hat_i, x_d_i) = (v4(&x, i), v4(&x_hat, i), v2(&x_d, i));
        acc.add_states(t[i], true, &x_i, &x_hat_i, &x_d_i, lambda_hat[i], &v2(&u, i), &v2(&u_applied, i));
    }
    if let Some(td) = t_diverged {
        // A log records why the loop stopped in its end record, not here.
        let why = Divergence { reason: DivergenceReason::NonFinite, value: f64::NAN, bound: f64::NAN };
        acc.mark_diverged(td, why);
    }
    metrics_dict(py, &acc.finish())
}
