//! Bindings of the Monte Carlo engine (SPEC §6): `McEngine`, `mc_run_realizations`,
//! `mc_checkpoint_config`. Configuration crosses as a dict of plain values.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::PyArray1;
use pyo3::conversion::FromPyObjectOwned;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::{detach_interruptible, to_py_err};
use crate::interrupt::Interrupt;
use crate::mc::codec::ColumnRef;
use crate::mc::{self, Engine, McConfig, McTables, ModelOptions, Status, StopReason};
use crate::HeteroaggError;

fn get<'py, T: FromPyObjectOwned<'py>>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<T> {
    match d.get_item(key)? {
        Some(v) => v.extract::<T>().map_err(|e| {
            let e: PyErr = e.into();
            to_py_err(HeteroaggError::invalid(key, format!("bad value: {e}")))
        }),
        None => Err(to_py_err(HeteroaggError::invalid(
            key,
            "missing from the configuration",
        ))),
    }
}

fn config_from_dict(d: &Bound<'_, PyDict>) -> PyResult<McConfig> {
    Ok(McConfig {
        x_a: get(d, "x_a")?,
        n_particles: get(d, "n_particles")?,
        volume_fraction: get(d, "volume_fraction")?,
        zeta: get(d, "zeta")?,
        shear_rate: get(d, "shear_rate")?,
        radius: get(d, "radius")?,
        seed: get(d, "seed")?,
        strain_end: get(d, "strain_end")?,
        max_encounters: get(d, "max_encounters")?,
        wall_time_limit: get(d, "wall_time_limit")?,
        sample_every: get(d, "sample_every")?,
        snapshot_every: get(d, "snapshot_every")?,
        model: get(d, "encounter_model")?,
        restructure_strain: get(d, "restructure_strain")?,
        max_encounter_strain: get(d, "max_encounter_strain")?,
        model_params: get(d, "model_params")?,
        contact_gap: get(d, "contact_gap")?,
        surface_orientations: get(d, "surface_orientations")?,
        surface_darts: get(d, "surface_darts")?,
        meta: get(d, "meta")?,
    })
}

fn config_to_dict<'py>(py: Python<'py>, c: &McConfig) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("x_a", c.x_a)?;
    d.set_item("n_particles", c.n_particles)?;
    d.set_item("volume_fraction", c.volume_fraction)?;
    d.set_item("zeta", c.zeta)?;
    d.set_item("shear_rate", c.shear_rate)?;
    d.set_item("radius", c.radius)?;
    d.set_item("seed", c.seed)?;
    d.set_item("strain_end", c.strain_end)?;
    d.set_item("max_encounters", c.max_encounters)?;
    d.set_item("wall_time_limit", c.wall_time_limit)?;
    d.set_item("sample_every", c.sample_every)?;
    d.set_item("snapshot_every", c.snapshot_every)?;
    d.set_item("encounter_model", &c.model)?;
    d.set_item("restructure_strain", c.restructure_strain)?;
    d.set_item("max_encounter_strain", c.max_encounter_strain)?;
    d.set_item("model_params", &c.model_params)?;
    d.set_item("contact_gap", c.contact_gap)?;
    d.set_item("surface_orientations", c.surface_orientations)?;
    d.set_item("surface_darts", c.surface_darts)?;
    d.set_item("meta", &c.meta)?;
    Ok(d)
}

/// Build the encounter model; `physical` holds the numeric fields of the physical parameters
/// (SI), radius and shear rate at least.
fn model_for(c: &McConfig, physical: Vec<(String, f64)>) -> PyResult<Arc<dyn mc::EncounterModel>> {
    let mut physical = physical;
    for (k, v) in [("radius", c.radius), ("shear_rate", c.shear_rate)] {
        if !physical.iter().any(|(n, _)| n == k) {
            physical.push((k.to_string(), v));
        }
    }
    let opts = ModelOptions {
        restructure_strain: c.restructure_strain,
        max_encounter_strain: c.max_encounter_strain,
        physical,
    };
    mc::make_model(&c.model, &opts).map_err(to_py_err)
}

/// Numeric entries of the optional "physical" dict of the configuration.
fn physical_from_dict(d: &Bound<'_, PyDict>) -> PyResult<Vec<(String, f64)>> {
    let mut out = Vec::new();
    if let Some(p) = d.get_item("physical")? {
        let p = p.cast_into::<PyDict>().map_err(|_| {
            to_py_err(HeteroaggError::invalid(
                "physical",
                "expected a dict of floats",
            ))
        })?;
        for (k, v) in p.iter() {
            if let (Ok(k), Ok(v)) = (k.extract::<String>(), v.extract::<f64>()) {
                out.push((k, v));
            }
        }
    }
    Ok(out)
}

fn columns_to_dict<'py>(
    py: Python<'py>,
    cols: Vec<(&'static str, ColumnRef<'_>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, col) in cols {
        match col {
            ColumnRef::U64(v) => d.set_item(name, PyArray1::from_slice(py, v))?,
            ColumnRef::F64(v) => d.set_item(name, PyArray1::from_slice(py, v))?,
            ColumnRef::U8(v) => d.set_item(name, PyArray1::from_slice(py, v))?,
        }
    }
    Ok(d)
}

fn tables_to_dict<'py>(py: Python<'py>, t: &McTables) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("timeseries", columns_to_dict(py, t.timeseries.columns())?)?;
    d.set_item("events", columns_to_dict(py, t.events.columns())?)?;
    d.set_item("clusters", columns_to_dict(py, t.clusters.columns())?)?;
    d.set_item("particles", columns_to_dict(py, t.particles.columns())?)?;
    Ok(d)
}

fn status_str(s: Status) -> &'static str {
    match s {
        Status::Paused => "paused",
        Status::WallTimeLimit => "wall_time_limit",
        Status::Done(StopReason::StrainEnd) => "strain_end",
        Status::Done(StopReason::MaxEncounters) => "max_encounters",
    }
}

/// One Monte Carlo realization, advanced in chunks (internal API of heteroagg.simulation).
#[pyclass(name = "McEngine", module = "heteroagg._core")]
struct PyMcEngine {
    inner: Engine,
}

#[pymethods]
impl PyMcEngine {
    #[new]
    fn new(config: &Bound<'_, PyDict>) -> PyResult<Self> {
        let c = config_from_dict(config)?;
        let model = model_for(&c, physical_from_dict(config)?)?;
        Ok(Self {
            inner: Engine::new(c, model).map_err(to_py_err)?,
        })
    }

    /// Restore from a checkpoint; with `config`, it must match the stored configuration.
    #[staticmethod]
    #[pyo3(signature = (path, config=None))]
    fn load(path: PathBuf, config: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let expected = config.map(config_from_dict).transpose()?;
        let stored = match &expected {
            Some(c) => c.clone(),
            None => mc::checkpoint_config(&path).map_err(to_py_err)?,
        };
        let physical = config
            .map(physical_from_dict)
            .transpose()?
            .unwrap_or_default();
        let model = model_for(&stored, physical)?;
        let inner = Engine::load_checkpoint(&path, expected.as_ref(), model).map_err(to_py_err)?;
        Ok(Self { inner })
    }

    /// Run up to `max_events` encounters or `max_wall_seconds`; returns "paused",
    /// "wall_time_limit", "strain_end" or "max_encounters". The GIL is released.
    #[pyo3(signature = (max_events, max_wall_seconds=None))]
    fn advance(
        &mut self,
        py: Python<'_>,
        max_events: u64,
        max_wall_seconds: Option<f64>,
    ) -> PyResult<&'static str> {
        let interrupt = self.inner.interrupt();
        let engine = &mut self.inner;
        let s = detach_interruptible(py, &interrupt, || {
            engine.advance(max_events, max_wall_seconds)
        })?
        .map_err(to_py_err)?;
        Ok(status_str(s))
    }

    /// Write the whole state atomically to `path`.
    fn save_checkpoint(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let engine = &self.inner;
        py.detach(|| engine.save_checkpoint(&path))
            .map_err(to_py_err)
    }

    /// Restart the session wall clock (for `wall_time_limit`).
    fn reset_session_clock(&mut self) {
        self.inner.reset_session_clock();
    }

    /// Progress counters: encounters, strain, mean_size, n_aggregates, largest (primaries in
    /// the largest aggregate), aggregation_events, doublings, done (None or the stop reason),
    /// pending_cpu_time (CPU seconds already spent on a suspended next encounter, else 0).
    fn progress<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = &self.inner;
        let d = PyDict::new(py);
        d.set_item("encounters", e.encounters())?;
        d.set_item("strain", e.strain())?;
        d.set_item("mean_size", e.mean_size())?;
        d.set_item("n_aggregates", e.population().len())?;
        d.set_item(
            "largest",
            e.population().iter().map(|a| a.size()).max().unwrap_or(0),
        )?;
        d.set_item("aggregation_events", e.aggregation_events())?;
        d.set_item("doublings", e.doublings())?;
        d.set_item("done", e.done().map(|r| status_str(Status::Done(r))))?;
        d.set_item("pending_cpu_time", e.pending_cpu_seconds())?;
        Ok(d)
    }

    /// Output tables: {"timeseries": {col: ndarray}, "events": ..., "clusters": ..., "particles": ...}.
    fn tables<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        tables_to_dict(py, self.inner.tables())
    }

    /// The time-series table alone, {col: ndarray} (what the plateau test of each sample
    /// reads, without copying the other tables).
    fn timeseries<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        columns_to_dict(py, self.inner.tables().timeseries.columns())
    }

    /// The configuration as a dict.
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        config_to_dict(py, self.inner.config())
    }
}

/// Read the configuration stored in a checkpoint file (checksum verified).
#[pyfunction]
fn mc_checkpoint_config<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let c = mc::checkpoint_config(&path).map_err(to_py_err)?;
    config_to_dict(py, &c)
}

/// Run one realization per seed on a rayon pool of `threads` threads (GIL released); returns a
/// list of table dicts in the order of `seeds`.
#[pyfunction]
#[pyo3(signature = (config, seeds, threads=None))]
fn mc_run_realizations<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyDict>,
    seeds: Vec<u64>,
    threads: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let c = config_from_dict(config)?;
    let model = model_for(&c, physical_from_dict(config)?)?;
    let interrupt = Interrupt::new();
    let results = detach_interruptible(py, &interrupt, || {
        mc::run_realizations(&c, &seeds, threads, model, &interrupt)
    })?
    .map_err(to_py_err)?;
    results
        .iter()
        .map(|(t, s)| {
            let d = tables_to_dict(py, t)?;
            d.set_item("stop_reason", status_str(*s))?;
            Ok(d)
        })
        .collect()
}

/// Seed of the dart streams of one snapshot of a realization (see `mc::snapshot_seed`).
#[pyfunction]
fn mc_snapshot_seed(seed: u64, snapshot: u64) -> u64 {
    mc::snapshot_seed(seed, snapshot)
}

pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMcEngine>()?;
    m.add_function(wrap_pyfunction!(mc_snapshot_seed, m)?)?;
    m.add_function(wrap_pyfunction!(mc_checkpoint_config, m)?)?;
    m.add_function(wrap_pyfunction!(mc_run_realizations, m)?)?;
    Ok(())
}
