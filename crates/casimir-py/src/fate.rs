//! `casimir.fate` and `casimir.sweep`: the fates of many starts of any
//! system ([`casimir_core::unified::fates`]) and the rigid body's basin
//! fractions along one parameter ([`casimir_core::sweep::Sweep`]), sharded
//! as the CLI's `--shard I/N`.

use casimir_core::studies::formula_sweep::{AnySweep, FormulaSweep, Text};
use casimir_core::sweep::{self as core_sweep, Sweep};
use casimir_core::unified::System as Core;
use casimir_core::unified::fates::{FateTable, Starts, fates_sliced};
use casimir_core::{Method, Setting};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::system::{System, criticals_list};
use crate::{bad, threads};

/// Where every start ends: `starts` (rows × dim; NaN for a grid cell off
/// the level), `labels` (`+3`/`-1` an axis end of the rigid body, `eq<k>`
/// the k-th of `criticals`, `cycle`, `none` unsettled by `t_max`, `off`),
/// `codes` (each label's index in `legend`), `t_settle` (NaN unsettled),
/// `fractions` (each label's share; they add up to 1), `grid`.
#[pyclass(frozen, module = "casimir")]
pub struct Fates {
    /// The starts, one row each.
    #[pyo3(get)]
    starts: Py<PyArray2<f64>>,
    /// Each start's fate, as its label.
    #[pyo3(get)]
    labels: Vec<String>,
    /// The distinct labels, sorted.
    #[pyo3(get)]
    legend: Vec<String>,
    /// Each start's index in `legend`.
    #[pyo3(get)]
    codes: Py<PyArray1<i32>>,
    /// When each settled (NaN where it did not).
    #[pyo3(get)]
    t_settle: Py<PyArray1<f64>>,
    /// The critical points `eq<k>` names (dicts as `System.criticals`).
    #[pyo3(get)]
    criticals: Py<PyAny>,
    /// Each label's share of the starts.
    #[pyo3(get)]
    fractions: Py<PyDict>,
    /// `(rows, cols)` for grid starts, else `None`.
    #[pyo3(get)]
    grid: Option<(usize, usize)>,
    /// Starts left out because they could not be brought onto the level.
    #[pyo3(get)]
    missed: usize,
    /// Theorem 3.4's certified neighbourhoods: dicts with `fate`,
    /// `casimir_bound`, `lyapunov_bound`, `share` (of the level), `through`,
    /// `inside` (a bool array over the starts) and `ending_elsewhere` (how
    /// many starts inside end at another fate: 0 where the theorem holds).
    #[pyo3(get)]
    certified: Py<PyAny>,
}

impl Fates {
    fn of(py: Python<'_>, table: FateTable) -> PyResult<Self> {
        let fractions = PyDict::new(py);
        let mut legend = Vec::new();
        for (label, share) in table.fractions() {
            fractions.set_item(&label, share)?;
            legend.push(label);
        }
        let codes: Vec<i32> = table
            .labels
            .iter()
            .map(|l| legend.iter().position(|g| g == l).map_or(-1, |i| i as i32))
            .collect();
        let certified = table
            .certified
            .iter()
            .map(|c| {
                let d = PyDict::new(py);
                d.set_item("fate", &c.label)?;
                d.set_item("casimir_bound", c.casimir_bound)?;
                d.set_item("lyapunov_bound", c.lyapunov_bound)?;
                d.set_item("share", c.share)?;
                d.set_item("through", c.through.as_deref())?;
                d.set_item("inside", c.inside.clone().into_pyarray(py))?;
                d.set_item("ending_elsewhere", c.ending_elsewhere(&table))?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        let n = table.names.len();
        let rows = table.len();
        let starts = Array2::from_shape_vec((rows, n), table.starts)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        Ok(Self {
            starts: starts.into_pyarray(py).unbind(),
            codes: codes.into_pyarray(py).unbind(),
            t_settle: table.t_settle.into_pyarray(py).unbind(),
            criticals: criticals_list(py, &table.criticals)?
                .into_pyobject(py)?
                .into_any()
                .unbind(),
            fractions: fractions.unbind(),
            labels: table.labels,
            legend,
            grid: table.grid,
            missed: table.missed,
            certified: certified.into_pyobject(py)?.into_any().unbind(),
        })
    }
}

#[pymethods]
impl Fates {
    fn __len__(&self) -> usize {
        self.labels.len()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let shares: Vec<String> = self
            .fractions
            .bind(py)
            .iter()
            .map(|(k, v)| format!("{k} {:.3}", v.extract::<f64>().unwrap_or(f64::NAN)))
            .collect();
        format!(
            "<casimir.Fates: {} starts: {}>",
            self.labels.len(),
            shares.join(", ")
        )
    }
}

fn starts_of(n: Option<usize>, grid: Option<(usize, usize)>, default: usize) -> PyResult<Starts> {
    match (n, grid) {
        (Some(_), Some(_)) => Err(bad("grid", "give n or grid, not both")),
        (_, Some((rows, cols))) => Ok(Starts::Grid(rows, cols)),
        (n, None) => Ok(Starts::Count(n.unwrap_or(default))),
    }
}

fn cpu_only(device: &str) -> PyResult<()> {
    match device {
        "cpu" => Ok(()),
        "gpu" => Err(bad(
            "device",
            "the Python package computes on the CPU (f64 DP5(4)); the GPU path is the CLI's: casimir fate --device gpu",
        )),
        other => Err(bad("device", format!("{other:?}: give \"cpu\" or \"gpu\""))),
    }
}

/// The fates of many starts on the level of `x0` (default: the system's
/// start), each followed to `t_max` at most.
///
/// `n` starts (default 20000 for the rigid body, a Fibonacci lattice on
/// its ellipsoid; 200 around `x0` for the other kinds, within
/// `radius·|x0|`), or `grid=(rows, cols)` cells of the level's chart (the
/// rigid body's (θ, φ) grid; a typed level seen from the origin; on ℝⁿ a
/// slice of the level through `x0` along the variables `slice=(a, b)`
/// (default the first two), of half-width `half_width·|x0|`). As
/// `casimir fate`; returns a `Fates`. The GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (system, x0 = None, n = None, grid = None, radius = 0.3, t_max = 3000.0, device = "cpu", threads = None, slice = None, half_width = 1.0))]
#[allow(
    clippy::too_many_arguments,
    reason = "Python keyword arguments, one per CLI flag"
)]
pub fn fate(
    py: Python<'_>,
    system: &System,
    x0: Option<Vec<f64>>,
    n: Option<usize>,
    grid: Option<(usize, usize)>,
    radius: f64,
    t_max: f64,
    device: &str,
    threads: Option<usize>,
    slice: Option<(String, String)>,
    half_width: f64,
) -> PyResult<Fates> {
    cpu_only(device)?;
    let x0 = system.start_or(x0)?;
    let default = if matches!(system.core, Core::RigidBody(_)) {
        20_000
    } else {
        200
    };
    let starts = starts_of(n, grid, default)?;
    if !(radius > 0.0 && radius.is_finite()) {
        return Err(bad("radius", format!("{radius} must be a positive number")));
    }
    let threads = self::threads(threads)?;
    let names = system.core.names();
    let axes = match &slice {
        None => (0, 1),
        Some((a, b)) => {
            let index = |v: &String| {
                names.iter().position(|n| n == v).ok_or_else(|| {
                    bad(
                        "slice",
                        format!("{v:?} is not a variable ({})", names.join(", ")),
                    )
                })
            };
            (index(a)?, index(b)?)
        }
    };
    // On R^n a grid lies on a slice of the level: its half-width is the
    // reach (`half_width`·|x0|), as `casimir fate --grid --half-width`.
    let reach = match (&system.core, starts) {
        (Core::Poisson(..), Starts::Grid(..)) => {
            if !(half_width > 0.0 && half_width.is_finite()) {
                return Err(bad(
                    "half_width",
                    format!("{half_width} must be a positive number"),
                ));
            }
            half_width
        }
        _ => radius,
    };
    let core = &system.core;
    let table = py
        .detach(|| fates_sliced(core, &x0, starts, reach, axes, t_max, threads))
        .map_err(|e| match e.split_once(": ") {
            Some((arg, rest)) => bad(arg, rest),
            None => bad("system", e),
        })?;
    Fates::of(py, table)
}

/// The sweep of `param` (`"m0=0.1:0.9:17"`, `"I2=…"`, `"k=…"` for the
/// rigid body; a formula parameter or `gain` otherwise), as `casimir sweep`
/// builds it.
#[allow(
    clippy::too_many_arguments,
    reason = "the sweep's arguments, passed on"
)]
fn sweep_of(
    system: &System,
    param: &str,
    x0: Option<Vec<f64>>,
    n: Option<usize>,
    grid: Option<(usize, usize)>,
    radius: f64,
    t_max: f64,
) -> PyResult<AnySweep> {
    let x0 = system.start_or(x0)?;
    if !(t_max > 0.0 && t_max.is_finite()) {
        return Err(bad("t_max", format!("{t_max} must be a positive number")));
    }
    let (text, gain) = match &system.core {
        Core::RigidBody(body) => {
            let (parameter, range) = core_sweep::parse_param(param).map_err(|e| bad("param", e))?;
            let starts = match starts_of(n, grid, 2000)? {
                Starts::Grid(r, c) => core_sweep::Starts::Grid(r, c),
                Starts::Count(n) => core_sweep::Starts::Lattice(n),
            };
            return Ok(AnySweep::RigidBody(Sweep {
                base: Setting {
                    inertia: body.inertia(),
                    case: body.case(),
                    gain: body.gain(),
                    x0: [x0[0], x0[1], x0[2]],
                    method: Method::default(),
                },
                parameter,
                range,
                starts,
                t_max,
            }));
        }
        Core::Typed(_, spec) => (Text::Typed(spec.clone()), system.core.gain()),
        Core::Poisson(_, spec) => (Text::Poisson(spec.clone()), system.core.gain()),
    };
    let (parameter, range) = core_sweep::parse_named(param).map_err(|e| bad("param", e))?;
    let sweep = FormulaSweep {
        text,
        gain,
        x0,
        parameter,
        range,
        starts: starts_of(n, grid, 200)?,
        radius,
        axes: (0, 1),
        t_max,
    };
    sweep.check().map_err(|e| bad("param", e))?;
    Ok(AnySweep::Formula(sweep))
}

/// How many values the sweep of `param` has (for mapping its shards).
#[pyfunction]
pub fn sweep_values(param: &str) -> PyResult<usize> {
    let (_, range) = core_sweep::parse_param(param).map_err(|e| bad("param", e))?;
    Ok(range.count)
}

/// Basin fractions across one parameter: for each value of `param`
/// (`"m0=0.1:0.9:17"`: from, to, count) the fates of `n` starts or a `grid`
/// on the level of `x0`. The rigid body sweeps `m0`, `I1`, `I2`, `I3` and
/// `k` (its lattice or (θ, φ) grid); a typed system or one on ℝⁿ sweeps a
/// formula parameter (the rotor's `k`) or `gain`, its starts within
/// `radius·|x0|` of `x0` (or a grid on its chart), and its attractors are
/// matched from value to value by distance and named `A1`, `A2`, … (a new
/// one gets a new name; one that vanishes is absent after).
///
/// Returns a list of dicts, one per value and fate: `index`, the
/// parameter's name and value, `fate`, `count`, `fraction`, `certified`
/// (the share inside Theorem 3.4's certified neighbourhood),
/// `median_t_settle`, `error`, and `key` (the sweep's key: shards of one
/// sweep share it). `shard=(i, n)` computes only values `i, i+n, …`, as
/// `casimir sweep --shard I/N`; the shards' rows together are the whole
/// sweep's.
#[pyfunction]
#[pyo3(signature = (system, param, x0 = None, n = None, grid = None, t_max = 3000.0, shard = None, device = "cpu", threads = None, radius = 0.3))]
#[allow(
    clippy::too_many_arguments,
    reason = "Python keyword arguments, one per CLI flag"
)]
pub fn sweep<'py>(
    py: Python<'py>,
    system: &System,
    param: &str,
    x0: Option<Vec<f64>>,
    n: Option<usize>,
    grid: Option<(usize, usize)>,
    t_max: f64,
    shard: Option<(usize, usize)>,
    device: &str,
    threads: Option<usize>,
    radius: f64,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    cpu_only(device)?;
    let sweep = sweep_of(system, param, x0, n, grid, radius, t_max)?;
    let indices = sweep.indices(shard).map_err(|e| bad("shard", e))?;
    let threads = self::threads(threads)?;
    let rows = py.detach(|| sweep.rows(&indices, threads));
    let key = sweep.key();
    let name = sweep.name();
    let name = name.as_str();
    rows.iter()
        .map(|r| {
            let d = PyDict::new(py);
            d.set_item("key", &key)?;
            d.set_item("index", r.index)?;
            d.set_item(name, r.value)?;
            d.set_item("fate", &r.fate)?;
            d.set_item("count", r.count)?;
            d.set_item("fraction", r.fraction)?;
            d.set_item("certified", r.certified)?;
            d.set_item("median_t_settle", r.median_t_settle)?;
            d.set_item("error", r.error.as_deref())?;
            Ok(d)
        })
        .collect()
}
