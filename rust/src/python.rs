//! Thin PyO3 binding layer: converts arrays, releases the GIL around long calls, maps errors.
//! No physics lives here.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::HeteroaggError;

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::types::PyDict;

use crate::colloid::{self, ColloidParams};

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

// ---------------------------------------------------------------------------------------------
// colloid (SPEC §3)

/// Build `ColloidParams` from a dict with exactly its SI fields; missing/unknown keys and
/// unphysical values raise `ValueError` naming the field.
fn colloid_params(d: &Bound<'_, PyDict>) -> PyResult<ColloidParams> {
    const FIELDS: [&str; 8] = [
        "radius",
        "hamaker",
        "z0",
        "retardation_wavelength",
        "kappa",
        "relative_permittivity",
        "youngs_modulus",
        "poisson_ratio",
    ];
    for key in d.keys() {
        let k: String = key.extract()?;
        if !FIELDS.contains(&k.as_str()) {
            return Err(PyValueError::new_err(format!(
                "params: unknown field {k:?}"
            )));
        }
    }
    let get = |name: &str| -> PyResult<f64> {
        match d.get_item(name)? {
            Some(v) => v
                .extract::<f64>()
                .map_err(|_| PyValueError::new_err(format!("{name}: must be a real number"))),
            None => Err(PyValueError::new_err(format!(
                "params: missing field {name:?}"
            ))),
        }
    };
    let p = ColloidParams {
        radius: get("radius")?,
        hamaker: get("hamaker")?,
        z0: get("z0")?,
        retardation_wavelength: get("retardation_wavelength")?,
        kappa: get("kappa")?,
        relative_permittivity: get("relative_permittivity")?,
        youngs_modulus: get("youngs_modulus")?,
        poisson_ratio: get("poisson_ratio")?,
    };
    p.validate().map_err(to_py_err)?;
    Ok(p)
}

fn same_length(h: usize, i: usize, j: usize) -> PyResult<()> {
    if h != i || h != j {
        return Err(PyValueError::new_err(format!(
            "h, psi_i, psi_j: lengths differ ({h}, {i}, {j})"
        )));
    }
    Ok(())
}

type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Pair force (N, > 0 repulsive) and dF/dh (N/m) at gaps h (m), potentials psi_i, psi_j (V);
/// 1-D arrays of equal length. Returns (force, dforce_dh).
#[pyfunction]
fn colloid_pair_force<'py>(
    py: Python<'py>,
    h: PyReadonlyArray1<'py, f64>,
    psi_i: PyReadonlyArray1<'py, f64>,
    psi_j: PyReadonlyArray1<'py, f64>,
    params: &Bound<'py, PyDict>,
) -> PyResult<ArrayPair<'py>> {
    let p = colloid_params(params)?;
    let (h, a, b) = (h.as_array(), psi_i.as_array(), psi_j.as_array());
    same_length(h.len(), a.len(), b.len())?;
    let (f, df): (Vec<f64>, Vec<f64>) = py.detach(|| {
        h.iter()
            .zip(a.iter().zip(b.iter()))
            .map(|(&h, (&a, &b))| colloid::pair_force(&p, h, a, b))
            .unzip()
    });
    Ok((f.into_pyarray(py), df.into_pyarray(py)))
}

/// Pair potential (J) at gaps h (m), potentials psi_i, psi_j (V); 1-D arrays of equal length.
#[pyfunction]
fn colloid_pair_potential<'py>(
    py: Python<'py>,
    h: PyReadonlyArray1<'py, f64>,
    psi_i: PyReadonlyArray1<'py, f64>,
    psi_j: PyReadonlyArray1<'py, f64>,
    params: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p = colloid_params(params)?;
    let (h, a, b) = (h.as_array(), psi_i.as_array(), psi_j.as_array());
    same_length(h.len(), a.len(), b.len())?;
    let v: Vec<f64> = py.detach(|| {
        h.iter()
            .zip(a.iter().zip(b.iter()))
            .map(|(&h, (&a, &b))| colloid::pair_potential(&p, h, a, b))
            .collect()
    });
    Ok(v.into_pyarray(py))
}

/// Gap (m) beyond which |F| < rel·|F(0)| (SPEC §3.4).
#[pyfunction]
fn colloid_interaction_range(
    psi_i: f64,
    psi_j: f64,
    rel: f64,
    params: &Bound<'_, PyDict>,
) -> PyResult<f64> {
    let p = colloid_params(params)?;
    for (name, v) in [("psi_i", psi_i), ("psi_j", psi_j)] {
        if !v.is_finite() {
            return Err(PyValueError::new_err(format!(
                "{name}: must be finite, got {v}"
            )));
        }
    }
    if !(rel.is_finite() && rel > 0.0 && rel < 1.0) {
        return Err(PyValueError::new_err(format!(
            "rel: must be in (0, 1), got {rel}"
        )));
    }
    Ok(colloid::interaction_range(&p, psi_i, psi_j, rel))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("HeteroaggError", m.py().get_type::<PyHeteroaggError>())?;
    m.add_function(wrap_pyfunction!(colloid_pair_force, m)?)?;
    m.add_function(wrap_pyfunction!(colloid_pair_potential, m)?)?;
    m.add_function(wrap_pyfunction!(colloid_interaction_range, m)?)?;
    mc_bindings::register(m)?;
    Ok(())
}
