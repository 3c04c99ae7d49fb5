//! Bindings of the encounter DEM and the efficiency-map nodes (`heteroagg.encounter`,
//! `heteroagg.efficiency`). Arguments arrive already converted to internal units by the Python
//! layer (positions in radii, DEM lengths in radii); physical parameters are SI.

use std::collections::HashMap;

use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::{detach_interruptible, to_py_err};
use crate::colloid::ColloidParams;
use crate::dem::encounter::{EncounterInput, EncounterOutput, SdDem};
use crate::dem::{DemOptions, Integrator};
use crate::HeteroaggError;

fn get(d: &HashMap<String, f64>, key: &str) -> PyResult<f64> {
    d.get(key).copied().ok_or_else(|| {
        to_py_err(HeteroaggError::invalid(
            key,
            "missing from the parameter dictionary",
        ))
    })
}

fn build_model(
    params: &HashMap<String, f64>,
    options: &HashMap<String, f64>,
    integrator: &str,
    psi: Vec<f64>,
) -> PyResult<SdDem> {
    let colloid = ColloidParams {
        radius: get(params, "radius")?,
        hamaker: get(params, "hamaker")?,
        z0: get(params, "z0")?,
        retardation_wavelength: get(params, "retardation_wavelength")?,
        kappa: get(params, "kappa")?,
        relative_permittivity: get(params, "relative_permittivity")?,
        youngs_modulus: get(params, "youngs_modulus")?,
        poisson_ratio: get(params, "poisson_ratio")?,
    };
    let integrator = match integrator {
        "implicit" => Integrator::Implicit,
        "explicit" => Integrator::Explicit,
        other => {
            return Err(to_py_err(HeteroaggError::invalid(
                "integrator",
                format!("must be 'implicit' or 'explicit', got {other:?}"),
            )))
        }
    };
    let max_steps = get(options, "max_steps")?;
    if !(max_steps.is_finite() && max_steps >= 1.0) {
        return Err(to_py_err(HeteroaggError::invalid(
            "max_steps",
            "must be >= 1",
        )));
    }
    let dem = DemOptions {
        integrator,
        tol: get(options, "tol")?,
        rtol: get(options, "rtol")?,
        gap_floor: get(options, "gap_floor")?,
        extrapolate: get(options, "extrapolate")? != 0.0,
        max_step: get(options, "max_step")?,
        initial_step: get(options, "initial_step")?,
        min_step: get(options, "min_step")?,
        closure_fraction: get(options, "closure_fraction")?,
        closure_guard: get(options, "closure_guard")?,
        overlap_tolerance: get(options, "overlap_tolerance")?,
        contact_gap: get(options, "contact_gap")?,
        restructure_strain: get(options, "restructure_strain")?,
        max_strain: get(options, "max_strain")?,
        max_steps: max_steps as u64,
        max_wall_s: get(options, "max_wall_s")?,
        interrupt: Default::default(),
    };
    SdDem::new(
        colloid,
        get(params, "viscosity")?,
        get(params, "shear_rate")?,
        psi,
        get(params, "lubrication_cutoff")?,
        get(options, "force_cut")?,
        dem,
    )
    .map_err(to_py_err)
}

fn to_vec3(a: &PyReadonlyArray2<f64>, name: &str) -> PyResult<Vec<[f64; 3]>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(to_py_err(HeteroaggError::invalid(
            name,
            "must have shape (n, 3)",
        )));
    }
    Ok(v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

fn output_dict<'py>(py: Python<'py>, o: EncounterOutput) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("outcome", o.outcome.as_str())?;
    d.set_item("steps", o.steps)?;
    d.set_item("rejected", o.rejected)?;
    d.set_item("strain", o.strain)?;
    d.set_item("contact_strain", o.contact_strain)?;
    d.set_item("min_gap", o.min_gap)?;
    d.set_item("min_dt", o.min_dt)?;
    d.set_item("max_dt", o.max_dt)?;
    d.set_item("wall_s", o.wall_s)?;
    let flat = |p: &[[f64; 3]]| -> Vec<f64> { p.iter().flatten().copied().collect() };
    let ni = o.positions_i.len();
    let nj = o.positions_j.len();
    let pi = numpy::ndarray::Array2::from_shape_vec((ni, 3), flat(&o.positions_i))
        .expect("shape")
        .into_pyarray(py);
    let pj = numpy::ndarray::Array2::from_shape_vec((nj, 3), flat(&o.positions_j))
        .expect("shape")
        .into_pyarray(py);
    d.set_item("positions_i", pi)?;
    d.set_item("positions_j", pj)?;
    Ok(d)
}

/// One encounter (SPEC §4). Positions in radii; psi in V per type; returns a dict.
#[pyfunction]
#[pyo3(signature = (params, options, integrator, psi, positions_i, positions_j, types_i, types_j))]
#[allow(clippy::too_many_arguments)]
fn dem_encounter<'py>(
    py: Python<'py>,
    params: HashMap<String, f64>,
    options: HashMap<String, f64>,
    integrator: &str,
    psi: Vec<f64>,
    positions_i: PyReadonlyArray2<'py, f64>,
    positions_j: PyReadonlyArray2<'py, f64>,
    types_i: Vec<usize>,
    types_j: Vec<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let model = build_model(&params, &options, integrator, psi)?;
    let pi = to_vec3(&positions_i, "positions_i")?;
    let pj = to_vec3(&positions_j, "positions_j")?;
    let out = detach_interruptible(py, &model.dem.interrupt, || {
        model.encounter(&EncounterInput {
            positions_i: &pi,
            positions_j: &pj,
            types_i: &types_i,
            types_j: &types_j,
        })
    })?
    .map_err(to_py_err)?;
    output_dict(py, out)
}

/// Two-sphere map nodes (SPEC §5): α (psi_alpha) at the origin, β (psi_beta) at (x, y, z0),
/// radii, in parallel on `threads` threads. Returns a dict of per-node lists.
#[pyfunction]
#[pyo3(signature = (params, options, integrator, psi_alpha, psi_beta, xs, ys, z0, threads))]
#[allow(clippy::too_many_arguments)]
fn dem_two_sphere_nodes<'py>(
    py: Python<'py>,
    params: HashMap<String, f64>,
    options: HashMap<String, f64>,
    integrator: &str,
    psi_alpha: f64,
    psi_beta: f64,
    xs: Vec<f64>,
    ys: Vec<f64>,
    z0: f64,
    threads: usize,
) -> PyResult<Bound<'py, PyDict>> {
    if xs.len() != ys.len() {
        return Err(to_py_err(HeteroaggError::invalid(
            "xs",
            "xs and ys must have equal length",
        )));
    }
    let model = build_model(&params, &options, integrator, vec![psi_alpha, psi_beta])?;
    let nodes: Vec<(f64, f64)> = xs.iter().copied().zip(ys.iter().copied()).collect();
    let outs = detach_interruptible(py, &model.dem.interrupt, || {
        model.two_sphere_nodes(&nodes, z0, threads)
    })?
    .map_err(to_py_err)?;
    let d = PyDict::new(py);
    d.set_item(
        "outcome",
        outs.iter().map(|o| o.outcome.as_str()).collect::<Vec<_>>(),
    )?;
    d.set_item("steps", outs.iter().map(|o| o.steps).collect::<Vec<_>>())?;
    d.set_item(
        "rejected",
        outs.iter().map(|o| o.rejected).collect::<Vec<_>>(),
    )?;
    d.set_item("strain", outs.iter().map(|o| o.strain).collect::<Vec<_>>())?;
    d.set_item(
        "contact_strain",
        outs.iter().map(|o| o.contact_strain).collect::<Vec<_>>(),
    )?;
    d.set_item("wall_s", outs.iter().map(|o| o.wall_s).collect::<Vec<_>>())?;
    let fin = |f: fn(&EncounterOutput) -> f64| outs.iter().map(f).collect::<Vec<_>>();
    d.set_item("min_gap", fin(|o| o.min_gap))?;
    d.set_item("min_dt", fin(|o| o.min_dt))?;
    d.set_item("max_dt", fin(|o| o.max_dt))?;
    d.set_item(
        "final_gap",
        fin(|o| {
            let (a, b) = (o.positions_i[0], o.positions_j[0]);
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt() - 2.0
        }),
    )?;
    Ok(d)
}

/// Register the DEM functions in `_core`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(dem_encounter, m)?)?;
    m.add_function(wrap_pyfunction!(dem_two_sphere_nodes, m)?)?;
    Ok(())
}
