//! `casimir.System`: a system of any kind, built from the same words as the
//! CLI's flags (`inertia`, `case`, `m0`, `gain`; `hamiltonian`, `casimir`,
//! `phi`, `params`; `vars`, `poisson`, `keep`; `algebra`, `preset`).

use casimir_core::poisson::{Algebra, PoissonSpec, parse_rows};
use casimir_core::systems::custom::SystemSpec;
use casimir_core::unified::{Critical, System as Core};
use casimir_core::{Case, checks::Check};
use numpy::{IntoPyArray, PyArray1};
use pyo3::BoundObject;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::bad;

/// A dissipated Hamilton–Poisson system `ẋ = Π∇H + k·G∇C`: the rigid body,
/// a system on ℝ³ typed as formulas, or a Poisson system on ℝⁿ with kept
/// Casimirs. Build one with `System.rigid_body`, `System.typed`,
/// `System.poisson`, `System.algebra` or `System.preset`.
#[pyclass(frozen, module = "casimir")]
pub struct System {
    pub(crate) core: Core,
    /// The start it comes with (a preset's; the paper's for the rigid body).
    pub(crate) start: Option<Vec<f64>>,
    label: String,
    /// The constructor and its arguments, for pickling (Dask ships systems
    /// to its workers).
    recipe: Recipe,
}

/// A constructor's name and its keyword arguments.
type Recipe = (&'static str, Py<PyDict>);

/// The keyword arguments a constructor was called with.
fn recipe<'py>(
    py: Python<'py>,
    name: &'static str,
    items: &[(&str, Bound<'py, PyAny>)],
) -> PyResult<Recipe> {
    let d = PyDict::new(py);
    for (k, v) in items {
        d.set_item(k, v)?;
    }
    Ok((name, d.unbind()))
}

fn any<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> PyResult<Bound<'py, PyAny>> {
    v.into_pyobject(py)
        .map(BoundObject::into_any)
        .map(BoundObject::into_bound)
        .map_err(Into::into)
}

fn params(given: Option<Vec<(String, f64)>>) -> Vec<(String, f64)> {
    given.unwrap_or_default()
}

impl System {
    /// `x` as a start of this system, or its own start where `x` is `None`.
    pub(crate) fn start_or(&self, x: Option<Vec<f64>>) -> PyResult<Vec<f64>> {
        let x = match x.or_else(|| self.start.clone()) {
            Some(x) => x,
            None => {
                return Err(bad(
                    "x0",
                    format!(
                        "this system has no start of its own; give x0 ({} numbers: {})",
                        self.core.dim(),
                        self.core.names().join(", ")
                    ),
                ));
            }
        };
        self.core.point(&x).map_err(|e| bad("x0", e))
    }

    fn point(&self, x: Vec<f64>) -> PyResult<Vec<f64>> {
        self.core.point(&x).map_err(|e| bad("x", e))
    }
}

fn critical_dict<'py>(py: Python<'py>, c: &Critical) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("x", c.x.clone().into_pyarray(py))?;
    d.set_item("C", c.casimir)?;
    d.set_item("stability", &c.stability)?;
    d.set_item("eigenvalues", c.eigenvalues.clone().into_pyarray(py))?;
    Ok(d)
}

pub(crate) fn criticals_list<'py>(
    py: Python<'py>,
    list: &[Critical],
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    list.iter().map(|c| critical_dict(py, c)).collect()
}

fn check_dict<'py>(py: Python<'py>, c: &Check) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("claim", &c.claim)?;
    d.set_item("status", c.status.to_string())?;
    d.set_item("measured", &c.figure)?;
    d.set_item("passed", c.status != casimir_core::checks::Status::Fail)?;
    Ok(d)
}

#[pymethods]
impl System {
    /// The free rigid body `H = ½Σxᵢ²/Iᵢ` with the paper's Casimir case.
    ///
    /// `inertia`: the moments `(I₁, I₂, I₃)`, positive (default the paper's
    /// `(4, 1.5, 1)`); `case`: `"free"`, `"I"` (C = C₀, to the minor axis),
    /// `"II"` (C = −C₀, to the major axis), `"I-C1"` or `"III"` (the quartic
    /// Casimirs, which need `m0`); `gain`: the dissipation gain `k`.
    #[staticmethod]
    #[pyo3(signature = (inertia = (4.0, 1.5, 1.0), case = "I", m0 = None, gain = 1.0))]
    fn rigid_body(
        py: Python<'_>,
        inertia: (f64, f64, f64),
        case: &str,
        m0: Option<f64>,
        gain: f64,
    ) -> PyResult<Self> {
        let inertia = [inertia.0, inertia.1, inertia.2];
        casimir_core::rigid_body::check_positive_inertia(&inertia)
            .map_err(|e| bad("inertia", e))?;
        let kind = casimir_core::CaseKind::parse(case).map_err(|e| bad("case", e))?;
        let case: Case = match (kind.needs_m0(), m0) {
            (true, None) => {
                return Err(bad("m0", format!("case {} needs m0 (M₀ > 0)", kind.name())));
            }
            (true, Some(m0)) => Case::parse(kind.name(), m0).map_err(|e| bad("m0", e))?,
            (false, _) => kind.with_m0(0.0),
        };
        let core = Core::rigid_body(inertia, case, gain).map_err(|e| bad(e.key(), e))?;
        let start = core.default_start();
        Ok(Self {
            core,
            start,
            label: format!("rigid body, case {}", case.name()),
            recipe: recipe(
                py,
                "rigid_body",
                &[
                    ("inertia", any(py, (inertia[0], inertia[1], inertia[2]))?),
                    ("case", any(py, case.name())?),
                    ("m0", any(py, m0)?),
                    ("gain", any(py, gain)?),
                ],
            )?,
        })
    }

    /// A system on ℝ³ typed as formulas in `x, y, z`: `ẋ = ∇K × ∇H + k·G∇C`
    /// with `C = φ(K)`.
    ///
    /// `hamiltonian`: `H`; `casimir`: `K`, the Casimir of `Π = [∇K]×`;
    /// `phi`: `φ(c)` (default `"c"`, `C = K`); `params`: the formulas'
    /// named parameters; `gain`: `k`.
    #[staticmethod]
    #[pyo3(signature = (hamiltonian, casimir, phi = "c", params = None, gain = 1.0))]
    fn typed(
        py: Python<'_>,
        hamiltonian: &str,
        casimir: &str,
        phi: &str,
        params: Option<Vec<(String, f64)>>,
        gain: f64,
    ) -> PyResult<Self> {
        let spec = SystemSpec {
            hamiltonian: hamiltonian.to_owned(),
            casimir: casimir.to_owned(),
            phi: phi.to_owned(),
            parameters: self::params(params.clone()),
        };
        let core = Core::typed(spec, gain).map_err(|e| bad("hamiltonian/casimir/phi", e))?;
        let recipe = recipe(
            py,
            "typed",
            &[
                ("hamiltonian", any(py, hamiltonian)?),
                ("casimir", any(py, casimir)?),
                ("phi", any(py, phi)?),
                ("params", any(py, params)?),
                ("gain", any(py, gain)?),
            ],
        )?;
        Ok(Self {
            start: core.default_start(),
            core,
            label: format!("typed system H = {hamiltonian}"),
            recipe,
        })
    }

    /// A Poisson system on ℝⁿ (n ≤ 9): `vars` its variables' names,
    /// `poisson` the matrix `Π(x)` as `"row; row; …"` of comma-separated
    /// formulas, `hamiltonian` `H`, `casimir` the dissipated `C`, `keep` the
    /// Casimirs the dissipation keeps, `params` named parameters.
    #[staticmethod]
    #[pyo3(signature = (vars, poisson, hamiltonian, casimir, keep = Vec::new(), params = None, gain = 1.0))]
    #[allow(
        clippy::too_many_arguments,
        reason = "Python keyword arguments, one per CLI flag"
    )]
    fn poisson(
        py: Python<'_>,
        vars: Vec<String>,
        poisson: &str,
        hamiltonian: &str,
        casimir: &str,
        keep: Vec<String>,
        params: Option<Vec<(String, f64)>>,
        gain: f64,
    ) -> PyResult<Self> {
        let recipe = recipe(
            py,
            "poisson",
            &[
                ("vars", any(py, vars.clone())?),
                ("poisson", any(py, poisson)?),
                ("hamiltonian", any(py, hamiltonian)?),
                ("casimir", any(py, casimir)?),
                ("keep", any(py, keep.clone())?),
                ("params", any(py, params.clone())?),
                ("gain", any(py, gain)?),
            ],
        )?;
        let spec = PoissonSpec {
            variables: vars,
            rows: parse_rows(poisson),
            hamiltonian: hamiltonian.to_owned(),
            casimir: casimir.to_owned(),
            keep,
            parameters: self::params(params),
        };
        let core = Core::poisson(spec, gain).map_err(|e| bad("poisson", e))?;
        Ok(Self {
            start: None,
            core,
            label: format!("system on R^n, H = {hamiltonian}"),
            recipe,
        })
    }

    /// A Lie–Poisson system on a named algebra (`"so3"`, `"se3"`, `"so4"`…,
    /// with its own variables).
    #[staticmethod]
    #[pyo3(signature = (name, hamiltonian, casimir, keep = Vec::new(), params = None, gain = 1.0))]
    fn algebra(
        py: Python<'_>,
        name: &str,
        hamiltonian: &str,
        casimir: &str,
        keep: Vec<String>,
        params: Option<Vec<(String, f64)>>,
        gain: f64,
    ) -> PyResult<Self> {
        let algebra = Algebra::named(name).ok_or_else(|| {
            bad(
                "algebra",
                format!("no algebra {name:?}; the algebras are so3, se3, so4"),
            )
        })?;
        let recipe = recipe(
            py,
            "algebra",
            &[
                ("name", any(py, name)?),
                ("hamiltonian", any(py, hamiltonian)?),
                ("casimir", any(py, casimir)?),
                ("keep", any(py, keep.clone())?),
                ("params", any(py, params.clone())?),
                ("gain", any(py, gain)?),
            ],
        )?;
        let keep: Vec<&str> = keep.iter().map(String::as_str).collect();
        let spec =
            PoissonSpec::with_algebra(algebra, hamiltonian, casimir, &keep, &self::params(params));
        let core = Core::poisson(spec, gain).map_err(|e| bad("algebra", e))?;
        Ok(Self {
            start: None,
            core,
            label: format!("{} system, H = {hamiltonian}", algebra.name()),
            recipe,
        })
    }

    /// A system casimir ships, with its start: the typed presets
    /// (`"rigid-body"`, `"maxwell-bloch"`, …) and those on ℝⁿ
    /// (`"heavy-top"`, `"so4"`, …).
    #[staticmethod]
    #[pyo3(signature = (name, gain = 1.0))]
    fn preset(py: Python<'_>, name: &str, gain: f64) -> PyResult<Self> {
        let (core, start) = Core::preset(name, gain).map_err(|e| bad("preset", e))?;
        Ok(Self {
            core,
            start: Some(start),
            label: format!("preset {name}"),
            recipe: recipe(
                py,
                "preset",
                &[("name", any(py, name)?), ("gain", any(py, gain)?)],
            )?,
        })
    }

    /// `"rigid-body"`, `"typed"` or `"poisson"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.core.kind().name()
    }

    /// The number of variables.
    #[getter]
    fn dim(&self) -> usize {
        self.core.dim()
    }

    /// The variables' names.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.core.names()
    }

    /// The kept Casimirs' names (`C0`, `K`, or `K1 … Km`).
    #[getter]
    fn kept_names(&self) -> Vec<String> {
        self.core.kept_names()
    }

    /// The start the system comes with, or `None`.
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.start.clone().map(|x| x.into_pyarray(py))
    }

    /// The field `ẋ = Π∇H + k·G∇C` at `x`.
    fn field<'py>(&self, py: Python<'py>, x: Vec<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.core.field(&self.point(x)?).into_pyarray(py))
    }

    /// `H(x)`.
    fn energy(&self, x: Vec<f64>) -> PyResult<f64> {
        Ok(self.core.energy(&self.point(x)?))
    }

    /// The dissipated Casimir `C(x)`.
    fn casimir(&self, x: Vec<f64>) -> PyResult<f64> {
        Ok(self.core.casimir(&self.point(x)?))
    }

    /// The kept Casimirs at `x`, in the order of `kept_names`.
    fn kept<'py>(&self, py: Python<'py>, x: Vec<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.core.kept(&self.point(x)?).into_pyarray(py))
    }

    /// The critical points of `C` on the level of `x0` (default: the
    /// system's start) with Theorem 3.4's verdicts: dicts with `x`, `C`,
    /// `stability` and `eigenvalues` (empty where the verdict is exact, as
    /// for the rigid body's six axis ends).
    #[pyo3(signature = (x0 = None))]
    fn criticals<'py>(
        &self,
        py: Python<'py>,
        x0: Option<Vec<f64>>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let x0 = self.start_or(x0)?;
        let core = &self.core;
        let list = py.detach(|| core.criticals(&x0));
        criticals_list(py, &list)
    }

    /// The paper's §2 claims measured on this system at the critical points
    /// of the level of `x0`: dicts with `claim`, `status` (`PASS`, `FAIL`,
    /// `ERRATUM`), `measured` and `passed`, as `casimir check` prints them.
    #[pyo3(signature = (x0 = None))]
    fn check<'py>(
        &self,
        py: Python<'py>,
        x0: Option<Vec<f64>>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let x0 = self.start_or(x0)?;
        let core = &self.core;
        let checks = py.detach(|| core.checks(&x0));
        checks.iter().map(|c| check_dict(py, c)).collect()
    }

    /// Builds the system `constructor(**kwargs)` (what unpickling calls).
    #[staticmethod]
    fn _rebuild(
        py: Python<'_>,
        constructor: &str,
        kwargs: &Bound<'_, PyDict>,
    ) -> PyResult<Py<Self>> {
        let class = py.get_type::<Self>();
        class
            .getattr(constructor)?
            .call((), Some(kwargs))?
            .extract::<Py<Self>>()
            .map_err(Into::into)
    }

    /// Pickles as its constructor and arguments.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Recipe)> {
        let rebuild = py.get_type::<Self>().getattr("_rebuild")?;
        Ok((rebuild, (self.recipe.0, self.recipe.1.clone_ref(py))))
    }

    fn __repr__(&self) -> String {
        format!(
            "<casimir.System {}: {} in ({})>",
            self.core.kind().name(),
            self.label,
            self.core.names().join(", ")
        )
    }
}
