//! Thin PyO3 binding layer: converts arrays, releases the GIL around long calls, maps errors.
//! No physics lives here.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::hydro::solver::{self, HydroOptions, Resistance};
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
        let mut cols = vec![Vec::with_capacity(sv.len()); 22];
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

fn to_vec3(name: &str, a: &PyReadonlyArray2<'_, f64>, n: Option<usize>) -> PyResult<Vec<[f64; 3]>> {
    let v = a.as_array();
    if v.ncols() != 3 || n.is_some_and(|n| v.nrows() != n) {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape ({}, 3), got {:?}",
            n.map_or("N".to_string(), |n| n.to_string()),
            v.shape()
        )));
    }
    Ok(v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

type HydroOut<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Option<Bound<'py, PyArray2<f64>>>,
);

/// Stokesian-dynamics velocities in internal units (a = 1, μ = 1): positions (N, 3) in radii,
/// forces (N, 3) in μa²γ̇-type units, torques (N, 3), shear rate of u∞ = γ̇ y e_z. Returns
/// (U (N,3), Ω (N,3), S (N,9) or None).
#[pyfunction]
#[pyo3(name = "hydro_velocities")]
#[pyo3(signature = (positions, forces, torques, shear_rate, lubrication_cutoff, stresslets=false, parallel=true))]
#[allow(clippy::too_many_arguments)]
fn py_hydro_velocities<'py>(
    py: Python<'py>,
    positions: PyReadonlyArray2<'py, f64>,
    forces: PyReadonlyArray2<'py, f64>,
    torques: PyReadonlyArray2<'py, f64>,
    shear_rate: f64,
    lubrication_cutoff: f64,
    stresslets: bool,
    parallel: bool,
) -> PyResult<HydroOut<'py>> {
    let x = to_vec3("positions", &positions, None)?;
    let n = x.len();
    let f = to_vec3("forces", &forces, Some(n))?;
    let t = to_vec3("torques", &torques, Some(n))?;
    let opts = HydroOptions {
        lubrication_cutoff,
        parallel,
    };
    let (v, s) = py
        .detach(|| -> crate::error::Result<_> {
            let res = Resistance::assemble(&x, &opts)?;
            if stresslets {
                let (v, s) = res.solve_with_stresslets(&f, &t, shear_rate, &[])?;
                Ok((v, Some(s)))
            } else {
                Ok((res.solve(&f, &t, shear_rate, &[])?, None))
            }
        })
        .map_err(to_py_err)?;
    let arr = |rows: &[[f64; 3]]| {
        Array2::from_shape_vec((rows.len(), 3), rows.iter().flatten().copied().collect())
            .expect("shape")
            .into_pyarray(py)
    };
    let s = s.map(|s| {
        Array2::from_shape_vec((n, 9), s.iter().flatten().flatten().copied().collect())
            .expect("shape")
            .into_pyarray(py)
    });
    Ok((arr(&v.u), arr(&v.omega), s))
}

/// Median-free single timing (seconds) of the bare dense algebra of one velocities call for N
/// spheres (`hydro::solver::time_dense_algebra`).
#[pyfunction]
#[pyo3(name = "hydro_time_dense_algebra")]
#[pyo3(signature = (n, parallel=true))]
fn py_hydro_time_dense_algebra(py: Python<'_>, n: usize, parallel: bool) -> PyResult<f64> {
    if n == 0 {
        return Err(PyValueError::new_err("n: must be >= 1"));
    }
    Ok(py.detach(|| solver::time_dense_algebra(n, parallel)))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("HeteroaggError", m.py().get_type::<PyHeteroaggError>())?;
    m.add_function(wrap_pyfunction!(py_pair_scalars, m)?)?;
    m.add_function(wrap_pyfunction!(py_hydro_velocities, m)?)?;
    m.add_function(wrap_pyfunction!(py_hydro_time_dense_algebra, m)?)?;
    Ok(())
}
