//! Thin PyO3 binding layer: converts arrays, releases the GIL around long calls, maps errors.
//! No physics lives here.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::mpsc;
use std::time::Duration;

use crate::colloid::{self, ColloidParams};
use crate::hydro::solver::{self, HydroOptions, Resistance};
use crate::hydro::two_sphere::{self, PairScalars};
use crate::interrupt::Interrupt;
use crate::HeteroaggError;

mod dem;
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
        HeteroaggError::Interrupted => PyKeyboardInterrupt::new_err("interrupted"),
    }
}

/// Poll interval for pending Python signals during a long call.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Run `work` with the GIL released and Ctrl-C honoured while it runs: the work runs on a
/// scoped worker thread while this thread checks for pending signals every 50 ms. When a signal
/// handler raises (KeyboardInterrupt), `interrupt` is requested, the worker stops within one
/// DEM step or encounter, the token is cleared and the Python exception is returned.
pub(crate) fn detach_interruptible<T, F>(
    py: Python<'_>,
    interrupt: &Interrupt,
    work: F,
) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    std::thread::scope(|scope| {
        let (tx, mut rx) = mpsc::channel::<()>();
        let worker = std::thread::Builder::new()
            .name("heteroagg-worker".into())
            .stack_size(16 << 20)
            .spawn_scoped(scope, move || {
                let out = work();
                let _ = tx.send(());
                out
            })
            .map_err(|e| PyHeteroaggError::new_err(format!("cannot start a worker thread: {e}")))?;
        loop {
            let rx = &mut rx;
            let waited = py.detach(move || rx.recv_timeout(SIGNAL_POLL));
            if !matches!(waited, Err(mpsc::RecvTimeoutError::Timeout)) {
                break;
            }
            if let Err(e) = py.check_signals() {
                interrupt.request();
                let _ = worker.join();
                interrupt.clear();
                return Err(e);
            }
        }
        match worker.join() {
            Ok(out) => Ok(out),
            Err(panic) => std::panic::resume_unwind(panic),
        }
    })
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
                Ok((res.into_solve(&f, &t, shear_rate)?, None))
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
/// spheres (`hydro::solver::time_dense_algebra`). `threads` forces that many threads (1:
/// sequential) whatever N; None applies the solver's rule for `parallel`.
#[pyfunction]
#[pyo3(name = "hydro_time_dense_algebra")]
#[pyo3(signature = (n, parallel=true, threads=None))]
fn py_hydro_time_dense_algebra(
    py: Python<'_>,
    n: usize,
    parallel: bool,
    threads: Option<usize>,
) -> PyResult<f64> {
    if n == 0 {
        return Err(PyValueError::new_err("n: must be >= 1"));
    }
    match threads {
        None => Ok(py.detach(|| solver::time_dense_algebra(n, parallel))),
        Some(0) => Err(PyValueError::new_err("threads: must be >= 1")),
        Some(1) => Ok(py.detach(|| solver::time_dense_algebra_with(n, faer::Par::Seq))),
        Some(t) => Ok(py.detach(|| solver::time_dense_algebra_with(n, faer::Par::rayon(t)))),
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("HeteroaggError", m.py().get_type::<PyHeteroaggError>())?;
    m.add_function(wrap_pyfunction!(colloid_pair_force, m)?)?;
    m.add_function(wrap_pyfunction!(colloid_pair_potential, m)?)?;
    m.add_function(wrap_pyfunction!(colloid_interaction_range, m)?)?;
    m.add_function(wrap_pyfunction!(py_pair_scalars, m)?)?;
    m.add_function(wrap_pyfunction!(py_hydro_velocities, m)?)?;
    m.add_function(wrap_pyfunction!(py_hydro_time_dense_algebra, m)?)?;
    dem::register(m)?;
    mc_bindings::register(m)?;
    analysis_py::register(m)?;
    Ok(())
}

/// Bindings of `crate::analysis` (SPEC §7). Lengths in the unit of the positions.
mod analysis_py {
    use numpy::{
        IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
    };
    use pyo3::exceptions::PyValueError;
    use pyo3::prelude::*;
    use pyo3::types::PyDict;

    use super::{detach_interruptible, to_py_err};
    use crate::analysis::{self, AnalysisOptions, SurfaceMethod};
    use crate::interrupt::Interrupt;

    fn points(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 3]>> {
        let v = a.as_array();
        if v.ncols() != 3 {
            return Err(PyValueError::new_err(format!(
                "{name}: expected shape (N, 3), got (N, {})",
                v.ncols()
            )));
        }
        Ok(v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
    }

    fn codes(name: &str, a: &PyReadonlyArray1<'_, i64>) -> PyResult<Vec<u8>> {
        a.as_array()
            .iter()
            .enumerate()
            .map(|(i, &t)| match t {
                0 | 1 => Ok(t as u8),
                _ => Err(PyValueError::new_err(format!(
                    "{name}: entry {i} is {t}, expected 0 (A) or 1 (B)"
                ))),
            })
            .collect()
    }

    fn code(name: &str, t: i64) -> PyResult<u8> {
        match t {
            0 | 1 => Ok(t as u8),
            _ => Err(PyValueError::new_err(format!(
                "{name}: must be 0 (A) or 1 (B), got {t}"
            ))),
        }
    }

    #[pyfunction]
    #[pyo3(signature = (positions, types, radius, contact_gap=0.0))]
    fn analysis_coordination_numbers<'py>(
        py: Python<'py>,
        positions: PyReadonlyArray2<'py, f64>,
        types: PyReadonlyArray1<'py, i64>,
        radius: f64,
        contact_gap: f64,
    ) -> PyResult<Bound<'py, PyArray1<u32>>> {
        let (p, t) = (points("positions", &positions)?, codes("types", &types)?);
        let nc = py
            .detach(|| analysis::coordination_numbers(&p, &t, radius, contact_gap))
            .map_err(to_py_err)?;
        Ok(PyArray1::from_vec(py, nc))
    }

    #[pyfunction]
    #[pyo3(signature = (positions, types, radius, center=1, ends=0, contact_gap=0.0))]
    fn analysis_three_particle_angles<'py>(
        py: Python<'py>,
        positions: PyReadonlyArray2<'py, f64>,
        types: PyReadonlyArray1<'py, i64>,
        radius: f64,
        center: i64,
        ends: i64,
        contact_gap: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (p, t) = (points("positions", &positions)?, codes("types", &types)?);
        let (c, e) = (code("center", center)?, code("ends", ends)?);
        let th = py
            .detach(|| analysis::three_particle_angles(&p, &t, radius, c, e, contact_gap))
            .map_err(to_py_err)?;
        Ok(PyArray1::from_vec(py, th))
    }

    /// Per-view dart counts: (hits_a, hits_b, darts, half_side) arrays, one entry per view.
    #[pyfunction]
    #[pyo3(signature = (positions, types, radius, method="paper", orientations=100,
                        darts=100_000, seed=0, rotations=None))]
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn analysis_surface_counts<'py>(
        py: Python<'py>,
        positions: PyReadonlyArray2<'py, f64>,
        types: PyReadonlyArray1<'py, i64>,
        radius: f64,
        method: &str,
        orientations: usize,
        darts: u64,
        seed: u64,
        rotations: Option<PyReadonlyArray3<'py, f64>>,
    ) -> PyResult<(
        Bound<'py, PyArray1<u64>>,
        Bound<'py, PyArray1<u64>>,
        Bound<'py, PyArray1<u64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let (p, t) = (points("positions", &positions)?, codes("types", &types)?);
        let m = SurfaceMethod::parse(method).map_err(to_py_err)?;
        let rots: Option<Vec<[[f64; 3]; 3]>> = match rotations {
            None => None,
            Some(r) => {
                let v = r.as_array();
                if v.shape()[1] != 3 || v.shape()[2] != 3 {
                    return Err(PyValueError::new_err("rotations: expected shape (K, 3, 3)"));
                }
                Some(
                    v.outer_iter()
                        .map(|q| {
                            let mut out = [[0.0; 3]; 3];
                            for a in 0..3 {
                                for b in 0..3 {
                                    out[a][b] = q[[a, b]];
                                }
                            }
                            out
                        })
                        .collect(),
                )
            }
        };
        let counts = py
            .detach(|| match &rots {
                None => analysis::surface_counts(&p, &t, radius, m, orientations, darts, seed),
                Some(r) => {
                    analysis::surface_counts_for_rotations(&p, &t, radius, m, r, darts, seed)
                }
            })
            .map_err(to_py_err)?;
        Ok((
            PyArray1::from_vec(py, counts.iter().map(|c| c.hits_a).collect()),
            PyArray1::from_vec(py, counts.iter().map(|c| c.hits_b).collect()),
            PyArray1::from_vec(py, counts.iter().map(|c| c.darts).collect()),
            PyArray1::from_vec(py, counts.iter().map(|c| c.half_side).collect()),
        ))
    }

    /// The random view matrices of `surface_counts` for this seed, shape (count, 3, 3).
    #[pyfunction]
    fn analysis_random_rotations<'py>(
        py: Python<'py>,
        count: usize,
        seed: u64,
    ) -> Bound<'py, numpy::PyArray3<f64>> {
        let rots = analysis::random_rotations(count, seed);
        let flat: Vec<f64> = rots.iter().flatten().flatten().copied().collect();
        numpy::ndarray::Array3::from_shape_vec((count, 3, 3), flat)
            .expect("count x 3 x 3 elements")
            .into_pyarray(py)
    }

    #[pyfunction]
    #[pyo3(signature = (positions, types, radius, method="paper", orientations=100,
                        darts=100_000, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn analysis_surface_composition<'py>(
        py: Python<'py>,
        positions: PyReadonlyArray2<'py, f64>,
        types: PyReadonlyArray1<'py, i64>,
        radius: f64,
        method: &str,
        orientations: usize,
        darts: u64,
        seed: u64,
    ) -> PyResult<f64> {
        let (p, t) = (points("positions", &positions)?, codes("types", &types)?);
        let m = SurfaceMethod::parse(method).map_err(to_py_err)?;
        py.detach(|| analysis::surface_composition(&p, &t, radius, m, orientations, darts, seed))
            .map_err(to_py_err)
    }

    #[pyfunction]
    fn analysis_outer_radius(positions: PyReadonlyArray2<'_, f64>, radius: f64) -> PyResult<f64> {
        analysis::outer_radius(&points("positions", &positions)?, radius).map_err(to_py_err)
    }

    #[pyfunction]
    #[pyo3(signature = (positions, radius, include_sphere_inertia=false))]
    fn analysis_radius_of_gyration(
        positions: PyReadonlyArray2<'_, f64>,
        radius: f64,
        include_sphere_inertia: bool,
    ) -> PyResult<f64> {
        analysis::radius_of_gyration(
            &points("positions", &positions)?,
            radius,
            include_sphere_inertia,
        )
        .map_err(to_py_err)
    }

    /// Gyration tensor (3×3), principal radii of gyration (ascending) and shape anisotropy κ²
    /// of one cluster, one validation and one tensor for all three.
    #[pyfunction]
    #[pyo3(signature = (positions, radius, include_sphere_inertia=false))]
    #[allow(clippy::type_complexity)]
    fn analysis_gyration<'py>(
        py: Python<'py>,
        positions: PyReadonlyArray2<'py, f64>,
        radius: f64,
        include_sphere_inertia: bool,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>, f64)> {
        let p = points("positions", &positions)?;
        let s = analysis::gyration_tensor(&p, radius, include_sphere_inertia).map_err(to_py_err)?;
        let r = analysis::principal_radii(&p, radius, include_sphere_inertia).map_err(to_py_err)?;
        let k =
            analysis::shape_anisotropy(&p, radius, include_sphere_inertia).map_err(to_py_err)?;
        let rows: Vec<Vec<f64>> = s.iter().map(|r| r.to_vec()).collect();
        let tensor =
            PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok((tensor, PyArray1::from_vec(py, r.to_vec()), k))
    }

    /// Batch analysis of clusters stored back to back: cluster c is rows
    /// offsets[c]..offsets[c+1] of `positions`/`types`. Returns a dict of column arrays.
    #[pyfunction]
    #[pyo3(signature = (positions, types, offsets, radius, contact_gap=0.0, paper=true,
                        accessible=false, orientations=100, darts=100_000, seed=0,
                        include_sphere_inertia=false))]
    #[allow(clippy::too_many_arguments)]
    fn analysis_analyse_clusters<'py>(
        py: Python<'py>,
        positions: PyReadonlyArray2<'py, f64>,
        types: PyReadonlyArray1<'py, i64>,
        offsets: PyReadonlyArray1<'py, i64>,
        radius: f64,
        contact_gap: f64,
        paper: bool,
        accessible: bool,
        orientations: usize,
        darts: u64,
        seed: u64,
        include_sphere_inertia: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (p, t) = (points("positions", &positions)?, codes("types", &types)?);
        if p.len() != t.len() {
            return Err(PyValueError::new_err(
                "types: length does not match positions",
            ));
        }
        let off: Vec<i64> = offsets.as_array().to_vec();
        if off.is_empty()
            || off[0] != 0
            || *off.last().unwrap() != p.len() as i64
            || off.windows(2).any(|w| w[1] < w[0])
        {
            return Err(PyValueError::new_err(
                "offsets: must start at 0, be non-decreasing and end at len(positions)",
            ));
        }
        let clusters: Vec<(&[[f64; 3]], &[u8])> = off
            .windows(2)
            .map(|w| {
                let (a, b) = (w[0] as usize, w[1] as usize);
                (&p[a..b], &t[a..b])
            })
            .collect();
        let opts = AnalysisOptions {
            contact_gap,
            paper,
            accessible,
            orientations,
            darts,
            seed,
            include_sphere_inertia,
            interrupt: Interrupt::new(),
        };
        let res = detach_interruptible(py, &opts.interrupt, || {
            analysis::analyse_clusters(&clusters, radius, &opts)
        })?
        .map_err(to_py_err)?;
        let d = PyDict::new(py);
        let col_u = |f: fn(&analysis::ClusterStructure) -> usize| -> Vec<u64> {
            res.iter().map(|r| f(r) as u64).collect()
        };
        let col_f =
            |f: fn(&analysis::ClusterStructure) -> f64| -> Vec<f64> { res.iter().map(f).collect() };
        d.set_item("P", PyArray1::from_vec(py, col_u(|r| r.p)))?;
        d.set_item("n_A", PyArray1::from_vec(py, col_u(|r| r.n_a)))?;
        d.set_item("n_B", PyArray1::from_vec(py, col_u(|r| r.n_b)))?;
        d.set_item("R_outer", PyArray1::from_vec(py, col_f(|r| r.r_outer)))?;
        d.set_item("R_g", PyArray1::from_vec(py, col_f(|r| r.r_g)))?;
        d.set_item("R_g1", PyArray1::from_vec(py, col_f(|r| r.r_principal[0])))?;
        d.set_item("R_g2", PyArray1::from_vec(py, col_f(|r| r.r_principal[1])))?;
        d.set_item("R_g3", PyArray1::from_vec(py, col_f(|r| r.r_principal[2])))?;
        d.set_item(
            "anisotropy",
            PyArray1::from_vec(py, col_f(|r| r.anisotropy)),
        )?;
        d.set_item(
            "n_c_minority_mean",
            PyArray1::from_vec(py, col_f(|r| r.n_c_minority_mean)),
        )?;
        d.set_item(
            "theta_mean",
            PyArray1::from_vec(py, col_f(|r| r.theta_mean)),
        )?;
        d.set_item("theta_std", PyArray1::from_vec(py, col_f(|r| r.theta_std)))?;
        d.set_item("n_theta", PyArray1::from_vec(py, col_u(|r| r.n_theta)))?;
        d.set_item("phi_a", PyArray1::from_vec(py, col_f(|r| r.phi_a)))?;
        d.set_item(
            "phi_a_accessible",
            PyArray1::from_vec(py, col_f(|r| r.phi_a_accessible)),
        )?;
        Ok(d)
    }

    pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add_function(wrap_pyfunction!(analysis_coordination_numbers, m)?)?;
        m.add_function(wrap_pyfunction!(analysis_three_particle_angles, m)?)?;
        m.add_function(wrap_pyfunction!(analysis_surface_counts, m)?)?;
        m.add_function(wrap_pyfunction!(analysis_random_rotations, m)?)?;
        m.add_function(wrap_pyfunction!(analysis_surface_composition, m)?)?;
        m.add_function(wrap_pyfunction!(analysis_outer_radius, m)?)?;
        m.add_function(wrap_pyfunction!(analysis_radius_of_gyration, m)?)?;
        m.add_function(wrap_pyfunction!(analysis_gyration, m)?)?;
        m.add_function(wrap_pyfunction!(analysis_analyse_clusters, m)?)?;
        Ok(())
    }
}
