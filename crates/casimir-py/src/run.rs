//! `casimir.simulate` and its result, `casimir.Trajectory`: the core's
//! [`casimir_core::unified::simulate`] with the CLI's defaults and sample
//! times, its columns handed to numpy without a copy.

use casimir_core::unified::{Trajectory as Core, simulate as core_simulate};
use casimir_core::{Method, MethodKind};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::system::System;
use crate::{StepError, bad};

/// The most samples one run returns (the CLI's limit).
const MAX_SAMPLES: usize = 10_000_000;

/// A run's samples as numpy arrays: `t` (rows), `x` (rows × dim), `H`, `C`,
/// `K` (rows × kept Casimirs: `C0` for the rigid body, `K` for a typed
/// system, `K1 … Km` on ℝⁿ), and for the rigid body `L` (the Lyapunov
/// function against the predicted limit) and `q` (the attitude, rows × 4).
/// Each array owns the buffer the core filled: nothing was copied.
#[pyclass(frozen, module = "casimir")]
pub struct Trajectory {
    /// The sample times.
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// The states, one row a sample.
    #[pyo3(get)]
    x: Py<PyArray2<f64>>,
    /// `H` at each sample.
    #[pyo3(get, name = "H")]
    h: Py<PyArray1<f64>>,
    /// The dissipated `C` at each sample.
    #[pyo3(get, name = "C")]
    c: Py<PyArray1<f64>>,
    /// The kept Casimirs, one row a sample.
    #[pyo3(get, name = "K")]
    k: Py<PyArray2<f64>>,
    /// The rigid body's `L`, or `None`.
    #[pyo3(get, name = "L")]
    l: Option<Py<PyArray1<f64>>>,
    /// The rigid body's attitude quaternion `(w, x, y, z)`, or `None`.
    #[pyo3(get)]
    q: Option<Py<PyArray2<f64>>>,
    /// The variables' names.
    #[pyo3(get)]
    names: Vec<String>,
    /// The kept Casimirs' names.
    #[pyo3(get)]
    kept_names: Vec<String>,
    /// The integrator's work: `rhs_evals`, `steps`, `rejected`.
    #[pyo3(get)]
    stats: Py<PyDict>,
    /// The integrator's name.
    #[pyo3(get)]
    integrator: String,
    /// The system's kind (the CSV writes `C` before the `K`s on ℝⁿ).
    #[pyo3(get)]
    kind: &'static str,
}

fn matrix<'py>(py: Python<'py>, data: Vec<f64>, cols: usize) -> Py<PyArray2<f64>> {
    let rows = data.len().checked_div(cols).unwrap_or(0);
    let array =
        Array2::from_shape_vec((rows, cols), data).unwrap_or_else(|_| Array2::zeros((0, cols)));
    array.into_pyarray(py).unbind()
}

/// Column `j` of a matrix, as a numpy view.
fn column<'py>(
    py: Python<'py>,
    m: &Bound<'py, PyArray2<f64>>,
    j: usize,
) -> PyResult<Bound<'py, PyAny>> {
    m.get_item((pyo3::types::PySlice::full(py), j))
}

impl Trajectory {
    fn of(py: Python<'_>, run: Core, method: &Method, kind: &'static str) -> PyResult<Self> {
        let stats = PyDict::new(py);
        stats.set_item("rhs_evals", run.work.rhs_evals)?;
        stats.set_item("steps", run.work.steps)?;
        stats.set_item("rejected", run.work.rejected)?;
        let (n, m) = (run.names.len(), run.kept_names.len());
        Ok(Self {
            t: run.t.into_pyarray(py).unbind(),
            x: matrix(py, run.x, n),
            h: run.h.into_pyarray(py).unbind(),
            c: run.c.into_pyarray(py).unbind(),
            k: matrix(py, run.k, m),
            l: run.l.map(|l| l.into_pyarray(py).unbind()),
            q: run.q.map(|q| matrix(py, q, 4)),
            names: run.names,
            kept_names: run.kept_names,
            stats: stats.unbind(),
            integrator: method.name().to_owned(),
            kind,
        })
    }
}

#[pymethods]
impl Trajectory {
    /// The number of samples.
    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len().unwrap_or(0)
    }

    /// The columns of the CLI's CSV in its order, as a dict of arrays.
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("t", self.t.bind(py))?;
        let x = self.x.bind(py);
        for (j, name) in self.names.iter().enumerate() {
            d.set_item(name, column(py, x, j)?)?;
        }
        d.set_item("H", self.h.bind(py))?;
        let poisson = self.kind == "poisson";
        if poisson {
            d.set_item("C", self.c.bind(py))?;
        }
        let k = self.k.bind(py);
        for (j, name) in self.kept_names.iter().enumerate() {
            d.set_item(name, column(py, k, j)?)?;
        }
        if !poisson {
            d.set_item("C", self.c.bind(py))?;
        }
        if let Some(l) = &self.l {
            d.set_item("L", l.bind(py))?;
        }
        if let Some(q) = &self.q {
            let q = q.bind(py);
            for j in 0..4 {
                d.set_item(format!("q{j}"), column(py, q, j)?)?;
            }
        }
        Ok(d)
    }

    /// The samples as a `pandas.DataFrame` (needs pandas), one column each.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyImportError::new_err("to_pandas needs pandas: pip install pandas")
        })?;
        pandas.call_method1("DataFrame", (self.columns(py)?,))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "<casimir.Trajectory: {} samples of ({}) by {}>",
            self.__len__(py),
            self.names.join(", "),
            self.integrator
        )
    }
}

/// The sample times: `samples` as given, `every` time units, `rate` rows a
/// time unit, or every time unit (the CLI's default).
fn sample_times(
    t_end: f64,
    samples: Option<Vec<f64>>,
    every: Option<f64>,
    rate: Option<u32>,
) -> PyResult<Vec<f64>> {
    if !(t_end >= 0.0 && t_end.is_finite()) {
        return Err(bad("t_end", format!("{t_end} must be ≥ 0")));
    }
    let given =
        usize::from(samples.is_some()) + usize::from(every.is_some()) + usize::from(rate.is_some());
    if given > 1 {
        return Err(bad("samples", "give one of samples, every and rate"));
    }
    if let Some(mut list) = samples {
        if let Some(bad_t) = list.iter().find(|&&t| !(0.0..=t_end).contains(&t)) {
            return Err(bad(
                "samples",
                format!("{bad_t} is outside [0, t_end = {t_end}]"),
            ));
        }
        list.sort_by(f64::total_cmp);
        return Ok(list);
    }
    if let Some(rate) = rate {
        if rate == 0 || rate > 1000 {
            return Err(bad(
                "rate",
                format!("{rate} rows per time unit; give 1 to 1000"),
            ));
        }
        let n = (t_end * f64::from(rate)).floor();
        if n >= MAX_SAMPLES as f64 {
            return Err(bad(
                "rate",
                format!("{n} samples is more than the limit of {MAX_SAMPLES}"),
            ));
        }
        let mut times: Vec<f64> = (0..=n as usize)
            .map(|i| i as f64 / f64::from(rate))
            .collect();
        if times.last().is_some_and(|&t| t < t_end) {
            times.push(t_end);
        }
        return Ok(times);
    }
    let step = every.unwrap_or(1.0);
    if !(step > 0.0 && step.is_finite()) {
        return Err(bad("every", format!("{step} must be a positive number")));
    }
    let n = (t_end / step).floor();
    if n >= MAX_SAMPLES as f64 {
        return Err(bad(
            "t_end",
            format!(
                "{} samples is more than the limit of {MAX_SAMPLES}; choose a larger every",
                n + 1.0
            ),
        ));
    }
    Ok((0..=n as usize).map(|i| i as f64 * step).collect())
}

/// Integrates `system` from `x0` (default: its own start) to `t_end`.
///
/// `integrator`: `"dp54"` (default), `"dop853"`, `"rk4"`, `"midpoint"`,
/// `"gauss4"`, `"discrete-gradient"` (`"dg"`) or `"exact"` (the free body);
/// `rtol`/`atol` for the adaptive ones, `dt` for the fixed-step ones;
/// samples at `samples` (a list of times), every `every` time units, `rate`
/// rows a time unit, or else every time unit, as `casimir simulate` takes
/// `--samples`, `--every` and `--rate`; `max_steps` bounds the work.
///
/// Returns a `Trajectory`. A run that stops on a step raises
/// `casimir.StepError` (its `trajectory` holds the samples up to there);
/// a bad argument raises `ValueError` naming it. The GIL is released while
/// the core integrates.
#[pyfunction]
#[pyo3(signature = (system, x0 = None, t_end = 200.0, integrator = "dp54", rtol = 1e-12, atol = 1e-14, dt = 0.01, samples = None, every = None, rate = None, max_steps = 5_000_000))]
#[allow(
    clippy::too_many_arguments,
    reason = "Python keyword arguments, one per CLI flag"
)]
pub fn simulate(
    py: Python<'_>,
    system: &System,
    x0: Option<Vec<f64>>,
    t_end: f64,
    integrator: &str,
    rtol: f64,
    atol: f64,
    dt: f64,
    samples: Option<Vec<f64>>,
    every: Option<f64>,
    rate: Option<u32>,
    max_steps: u64,
) -> PyResult<Trajectory> {
    let x0 = system.start_or(x0)?;
    let method = MethodKind::parse(integrator)
        .map_err(|e| bad("integrator", e))?
        .with(dt, rtol, atol);
    method.validate().map_err(|e| bad(e.key(), e))?;
    let times = sample_times(t_end, samples, every, rate)?;
    let t_last = times.last().copied().unwrap_or(0.0);
    if let Some(needed) = method.steps_needed(t_last)
        && needed + times.len() as f64 > max_steps as f64
    {
        return Err(bad(
            "dt",
            format!(
                "dt = {dt:e} needs {needed:.3e} steps to reach t = {t_last}, over the step budget max_steps = {max_steps}; increase dt or max_steps"
            ),
        ));
    }
    let core = &system.core;
    let run = py
        .detach(|| core_simulate(core, &x0, method, &times, max_steps))
        .map_err(|e| bad(e.key(), e))?;
    let failure = run.failure(&method);
    let result = Trajectory::of(py, run, &method, system.core.kind().name())?;
    match failure {
        None => Ok(result),
        Some(message) => {
            let err = StepError::new_err(message);
            err.value(py).setattr("trajectory", Py::new(py, result)?)?;
            Err(err)
        }
    }
}
