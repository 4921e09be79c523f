//! `casimir._casimir`: the Python extension module over the core's one
//! system type ([`casimir_core::unified::System`]).
//!
//! Every function parses its arguments into the core's types (a bad one is a
//! `ValueError` whose message names the argument and says what the CLI says
//! of its flag), releases the GIL while the core integrates, and hands the
//! results back as numpy arrays that own the Rust buffers (no copy). The
//! pure-Python package around it (`python/casimir`) adds `to_pandas`, the
//! sweep's Dask helpers and the type stubs.

mod fate;
mod run;
mod system;

use pyo3::prelude::*;

pyo3::create_exception!(
    casimir,
    StepError,
    pyo3::exceptions::PyRuntimeError,
    "A run that stopped on a step it could not take: `str(e)` says why and what to change, `e.trajectory` holds the samples up to it."
);

/// A `ValueError` naming the argument.
pub(crate) fn bad(argument: &str, message: impl std::fmt::Display) -> PyErr {
    pyo3::exceptions::PyValueError::new_err(format!("{argument}: {message}"))
}

/// The threads a call uses: all the machine has, unless told.
pub(crate) fn threads(given: Option<usize>) -> PyResult<usize> {
    match given {
        Some(0) => Err(bad("threads", "0 threads; give at least 1")),
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map_or(1, std::num::NonZero::get)),
    }
}

#[pymodule]
fn _casimir(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<system::System>()?;
    m.add_class::<run::Trajectory>()?;
    m.add_class::<fate::Fates>()?;
    m.add_function(wrap_pyfunction!(run::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(fate::fate, m)?)?;
    m.add_function(wrap_pyfunction!(fate::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(fate::sweep_values, m)?)?;
    m.add("StepError", m.py().get_type::<StepError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
