//! Thin PyO3 binding layer: converts arrays, releases the GIL around long calls, maps errors.
//! No physics lives here.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::HeteroaggError;

mod mc_bindings;

mod exceptions {
    use pyo3::create_exception;
    use pyo3::exceptions::PyException;
    create_exception!(
        heteroagg,
        HeteroaggError,
        PyException,
        "Numerical failure inside the engine (NaN, step-size collapse, overlap blow-up)."
    );
}
use exceptions::HeteroaggError as PyHeteroaggError;

/// Map an engine error to a Python exception (`ValueError` for bad input).
#[allow(dead_code)]
pub(crate) fn to_py_err(e: HeteroaggError) -> PyErr {
    match e {
        HeteroaggError::InvalidInput { .. } => PyValueError::new_err(e.to_string()),
        HeteroaggError::Numerical { .. } => PyHeteroaggError::new_err(e.to_string()),
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("HeteroaggError", m.py().get_type::<PyHeteroaggError>())?;
    mc_bindings::register(m)?;
    Ok(())
}
