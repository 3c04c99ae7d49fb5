//! Thin PyO3 binding layer: converts arrays, releases the GIL around long calls, maps errors.
//! No physics lives here.

use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::hydro::two_sphere::{self, PairScalars};
use crate::HeteroaggError;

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

/// The 22 two-sphere resistance scalars at s = r/a (float or 1-D float64 array, all > 2):
/// dict name -> float or array.
#[pyfunction]
#[pyo3(name = "pair_scalars")]
fn py_pair_scalars<'py>(py: Python<'py>, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    if let Ok(v) = s.extract::<f64>() {
        let p = two_sphere::try_pair_scalars(v).map_err(to_py_err)?;
        for (name, val) in PairScalars::NAMES.iter().zip(p.to_array()) {
            out.set_item(*name, val)?;
        }
        return Ok(out);
    }
    let arr: PyReadonlyArray1<'py, f64> = s
        .extract()
        .map_err(|_| PyValueError::new_err("s: expected a float or a 1-D float64 array"))?;
    let sv: Vec<f64> = arr.as_array().to_vec();
    for &v in &sv {
        two_sphere::check_separation(v).map_err(to_py_err)?;
    }
    let cols = py.detach(|| {
        let mut cols: Vec<Vec<f64>> = (0..22).map(|_| Vec::with_capacity(sv.len())).collect();
        for &v in &sv {
            for (c, val) in cols.iter_mut().zip(two_sphere::pair_scalars(v).to_array()) {
                c.push(val);
            }
        }
        cols
    });
    for (name, col) in PairScalars::NAMES.iter().zip(cols) {
        out.set_item(*name, col.into_pyarray(py))?;
    }
    Ok(out)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("HeteroaggError", m.py().get_type::<PyHeteroaggError>())?;
    m.add_function(wrap_pyfunction!(py_pair_scalars, m)?)?;
    Ok(())
}
