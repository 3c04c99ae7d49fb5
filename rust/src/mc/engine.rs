//! The rejection-free Monte Carlo event loop (SPEC §6, paper eqs 1–4) and its observables (§7).
//!
//! Internal units: length a (primary radius), strain γ̇t as the clock (the frequencies of eq 1
//! divided by γ̇). Each encounter k draws its random numbers from its own ChaCha8 stream
//! (seed, stream k), so a realization is a pure function of (seed, configuration): resuming
//! from a checkpoint, or running realizations on any number of threads, gives identical results.

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::aggregate::{outer_radius, Aggregate, TYPE_A, TYPE_B};
use super::codec::{Reader, Writer};
use super::model::{EncounterEnd, EncounterInput, EncounterModel, Outcome};
use super::sampling::{apply, rotation_matrix, sample_offset, uniform_quaternion};
use crate::analysis::{analyse_clusters, AnalysisOptions};
use crate::clock::CpuTimer;
use crate::error::{HeteroaggError, Result};
use crate::interrupt::Interrupt;
use crate::mc_table;

/// Seed of the dart streams of snapshot `snapshot` of the realization `seed`:
/// splitmix64(splitmix64(seed) ⊕ snapshot·0x9E3779B97F4A7C15). Results stay a pure function of
/// (seed, configuration), so resumed runs reproduce the uninterrupted ones.
pub fn snapshot_seed(seed: u64, snapshot: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ snapshot.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// The splitmix64 finaliser (Steele, Lea & Flood 2014).
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Checkpoint format version written by this build.
/// Version 2: structure observables in the clusters table and the analysis settings in the
/// configuration. Version 3: the CPU time of every encounter (`Events::cpu_time`). Version 4:
/// an optional suspended next encounter (`pending_*` items at the end).
pub const CHECKPOINT_VERSION: u32 = 4;

/// Oldest checkpoint format version this build reads (columns added since read as NaN).
pub const OLDEST_CHECKPOINT_VERSION: u32 = 2;

/// Sentinel for "no product aggregate" in the events table.
pub const NO_ID: u64 = u64::MAX;

/// Configuration of one realization (SI where dimensional).
#[derive(Clone, Debug, PartialEq)]
pub struct McConfig {
    /// Fraction of A (majority) primaries, 0..=1; n_A = round(x_a N0).
    pub x_a: f64,
    /// Initial number of primary particles N0 (≥ 2).
    pub n_particles: u64,
    /// Solid volume fraction φ, sets ΔV = N0 (4/3)πa³/φ.
    pub volume_fraction: f64,
    /// Cross-section factor ζ (eq 1).
    pub zeta: f64,
    /// Shear rate γ̇, 1/s (converts strain to time).
    pub shear_rate: f64,
    /// Primary radius a, m (converts ΔV to m³).
    pub radius: f64,
    /// Seed of the realization.
    pub seed: u64,
    /// Stop when the next encounter would happen beyond this strain γ̇t.
    pub strain_end: f64,
    /// Stop after this many encounters (aggregated or not).
    pub max_encounters: Option<u64>,
    /// Wall-clock limit of one session (seconds); not part of the run identity.
    pub wall_time_limit: Option<f64>,
    /// Sample the time series every this many encounters.
    pub sample_every: u64,
    /// Snapshot clusters with P ≥ 2 every this many encounters.
    pub snapshot_every: u64,
    /// Encounter model name ("ballistic" or "sd-dem").
    pub model: String,
    /// Restructuring strain after contact (SPEC §4).
    pub restructure_strain: f64,
    /// Strain limit of one encounter (SPEC §4).
    pub max_encounter_strain: f64,
    /// Further model parameters, serialised by the caller (part of the run identity).
    pub model_params: String,
    /// Contact definition of the snapshot analysis: gap h = |r| − 2a ≤ contact_gap, in units of
    /// a (SPEC §7; the ballistic model places touching pairs at 2a up to rounding, so it needs
    /// a tiny positive tolerance, the SD-DEM bonds overlap and 0 suffices).
    pub contact_gap: f64,
    /// Random views per cluster of the dart method (paper: 100).
    pub surface_orientations: u64,
    /// Darts per view of the dart method (paper: 10⁵).
    pub surface_darts: u64,
    /// Free-form metadata of the caller (stored in checkpoints, not part of the run identity).
    pub meta: String,
}

impl Default for McConfig {
    fn default() -> Self {
        Self {
            x_a: 0.5,
            n_particles: 200,
            volume_fraction: 1e-4,
            zeta: 1.2,
            shear_rate: 10.0,
            radius: 500e-9,
            seed: 0,
            strain_end: 2e4,
            max_encounters: None,
            wall_time_limit: None,
            sample_every: 10,
            snapshot_every: 100,
            model: "sd-dem".into(),
            restructure_strain: 10.0,
            max_encounter_strain: 500.0,
            model_params: String::new(),
            contact_gap: 0.0,
            surface_orientations: 100,
            surface_darts: 100_000,
            meta: String::new(),
        }
    }
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(HeteroaggError::invalid(
            field,
            format!("must be finite and > 0, got {v}"),
        ))
    }
}

impl McConfig {
    /// Check every field; the error names the field.
    pub fn validate(&self) -> Result<()> {
        if !(0.0..=1.0).contains(&self.x_a) {
            return Err(HeteroaggError::invalid(
                "x_a",
                format!("must be in [0, 1], got {}", self.x_a),
            ));
        }
        if self.n_particles < 2 {
            return Err(HeteroaggError::invalid("n_particles", "must be at least 2"));
        }
        positive("volume_fraction", self.volume_fraction)?;
        if self.volume_fraction >= 1.0 {
            return Err(HeteroaggError::invalid("volume_fraction", "must be < 1"));
        }
        positive("zeta", self.zeta)?;
        positive("shear_rate", self.shear_rate)?;
        positive("radius", self.radius)?;
        positive("strain_end", self.strain_end)?;
        if !self.restructure_strain.is_finite() || self.restructure_strain < 0.0 {
            return Err(HeteroaggError::invalid(
                "restructure_strain",
                format!("must be finite and ≥ 0, got {}", self.restructure_strain),
            ));
        }
        positive("max_encounter_strain", self.max_encounter_strain)?;
        if let Some(w) = self.wall_time_limit {
            positive("wall_time_limit", w)?;
        }
        if self.sample_every == 0 {
            return Err(HeteroaggError::invalid("sample_every", "must be ≥ 1"));
        }
        if self.snapshot_every == 0 {
            return Err(HeteroaggError::invalid("snapshot_every", "must be ≥ 1"));
        }
        if !self.contact_gap.is_finite() || self.contact_gap <= -2.0 {
            return Err(HeteroaggError::invalid(
                "contact_gap",
                format!("must be finite and > -2a, got {}", self.contact_gap),
            ));
        }
        if self.surface_orientations == 0 || self.surface_orientations > u32::MAX as u64 {
            return Err(HeteroaggError::invalid(
                "surface_orientations",
                format!("must be in 1..=2^32-1, got {}", self.surface_orientations),
            ));
        }
        if self.surface_darts == 0 {
            return Err(HeteroaggError::invalid("surface_darts", "must be ≥ 1"));
        }
        if self.model.is_empty() {
            return Err(HeteroaggError::invalid(
                "encounter_model",
                "empty model name",
            ));
        }
        Ok(())
    }

    /// Canonical text of everything that determines the result (floats as exact bit patterns);
    /// a checkpoint resumes only under the same identity.
    pub fn identity(&self) -> String {
        format!(
            "x_a={:016x};n_particles={};volume_fraction={:016x};zeta={:016x};shear_rate={:016x};\
             radius={:016x};seed={};strain_end={:016x};max_encounters={:?};sample_every={};\
             snapshot_every={};model={};restructure_strain={:016x};max_encounter_strain={:016x};\
             model_params={};contact_gap={:016x};surface_orientations={};surface_darts={}",
            self.x_a.to_bits(),
            self.n_particles,
            self.volume_fraction.to_bits(),
            self.zeta.to_bits(),
            self.shear_rate.to_bits(),
            self.radius.to_bits(),
            self.seed,
            self.strain_end.to_bits(),
            self.max_encounters,
            self.sample_every,
            self.snapshot_every,
            self.model,
            self.restructure_strain.to_bits(),
            self.max_encounter_strain.to_bits(),
            self.model_params,
            self.contact_gap.to_bits(),
            self.surface_orientations,
            self.surface_darts
        )
    }

    /// Human-readable list of the identity fields that differ from `other`.
    pub fn differences(&self, other: &Self) -> Vec<&'static str> {
        let mut d = Vec::new();
        macro_rules! cmp {
            ($($f:ident),*) => { $( if self.$f != other.$f { d.push(stringify!($f)); } )* };
        }
        cmp!(
            x_a,
            n_particles,
            volume_fraction,
            zeta,
            shear_rate,
            radius,
            seed,
            strain_end,
            max_encounters,
            sample_every,
            snapshot_every,
            model,
            restructure_strain,
            max_encounter_strain,
            model_params,
            contact_gap,
            surface_orientations,
            surface_darts
        );
        d
    }

    fn write(&self, w: &mut Writer) {
        w.f64("x_a", self.x_a);
        w.u64("n_particles", self.n_particles);
        w.f64("volume_fraction", self.volume_fraction);
        w.f64("zeta", self.zeta);
        w.f64("shear_rate", self.shear_rate);
        w.f64("radius", self.radius);
        w.u64("seed", self.seed);
        w.f64("strain_end", self.strain_end);
        w.u64("max_encounters", self.max_encounters.unwrap_or(u64::MAX));
        w.f64("wall_time_limit", self.wall_time_limit.unwrap_or(f64::NAN));
        w.u64("sample_every", self.sample_every);
        w.u64("snapshot_every", self.snapshot_every);
        w.str("model", &self.model);
        w.f64("restructure_strain", self.restructure_strain);
        w.f64("max_encounter_strain", self.max_encounter_strain);
        w.str("model_params", &self.model_params);
        w.f64("contact_gap", self.contact_gap);
        w.u64("surface_orientations", self.surface_orientations);
        w.u64("surface_darts", self.surface_darts);
        w.str("meta", &self.meta);
    }

    fn read(r: &mut Reader) -> Result<Self> {
        let c = Self {
            x_a: r.f64("x_a")?,
            n_particles: r.u64("n_particles")?,
            volume_fraction: r.f64("volume_fraction")?,
            zeta: r.f64("zeta")?,
            shear_rate: r.f64("shear_rate")?,
            radius: r.f64("radius")?,
            seed: r.u64("seed")?,
            strain_end: r.f64("strain_end")?,
            max_encounters: Some(r.u64("max_encounters")?).filter(|&m| m != u64::MAX),
            wall_time_limit: Some(r.f64("wall_time_limit")?).filter(|w| !w.is_nan()),
            sample_every: r.u64("sample_every")?,
            snapshot_every: r.u64("snapshot_every")?,
            model: r.str("model")?,
            restructure_strain: r.f64("restructure_strain")?,
            max_encounter_strain: r.f64("max_encounter_strain")?,
            model_params: r.str("model_params")?,
            contact_gap: r.f64("contact_gap")?,
            surface_orientations: r.u64("surface_orientations")?,
            surface_darts: r.u64("surface_darts")?,
            meta: r.str("meta")?,
        };
        Ok(c)
    }
}

mc_table!(
    /// Time series sampled every `sample_every` encounters (SPEC §7); concentrations are
    /// normalised: monomer_a by n_A0/ΔV0, monomer_b by n_B0/ΔV0, small and large by N0/ΔV0.
    Timeseries {
        encounter: u64,
        /// γ̇t
        strain: f64,
        /// t, s
        time: f64,
        aggregation_events: u64,
        n_aggregates: u64,
        /// ΔV, m³
        volume: f64,
        /// number-average ⟨P⟩
        mean_size: f64,
        monomer_a: f64,
        monomer_b: f64,
        /// 2 ≤ P < 10
        small: f64,
        /// P ≥ 10
        large: f64,
    }
);

mc_table!(
    /// One row per encounter. Offsets in radii; `outcome` 0 aggregated, 1 missed, 2 timeout;
    /// `id_product` is the id of the merged aggregate (NO_ID if none).
    Events {
        encounter: u64,
        time: f64,
        strain: f64,
        id_i: u64,
        id_j: u64,
        size_i: u64,
        size_j: u64,
        n_a_i: u64,
        n_b_i: u64,
        n_a_j: u64,
        n_b_j: u64,
        offset_x: f64,
        offset_y: f64,
        outcome: u8,
        id_product: u64,
        steps: u64,
        encounter_strain: f64,
        /// seconds; informative only (not reproducible)
        wall_time: f64,
        /// CPU seconds of the thread that ran the encounter ([`crate::clock`]): its wall time
        /// less any pause or sharing of the core; informative only. NaN in checkpoints of
        /// format version 2, which did not record it.
        cpu_time: f64 = f64::NAN,
    }
);

mc_table!(
    /// Cluster snapshots (P ≥ 2) every `snapshot_every` encounters, rows in increasing id;
    /// radii in units of a. Structure observables (SPEC §7, [`crate::analysis`]) with contact
    /// h ≤ `contact_gap`; NaN where undefined (no B, no ABA triple).
    Clusters {
        snapshot: u64,
        encounter: u64,
        id: u64,
        size: u64,
        n_a: u64,
        n_b: u64,
        r_outer: f64,
        r_g: f64,
        /// Mean number of contacts per B particle.
        n_c_minority: f64,
        /// Mean and population standard deviation of θ_ABA = 2 arcsin(d_AA/4a), degrees.
        theta_mean: f64,
        theta_std: f64,
        /// Number of ABA triples.
        n_theta: u64,
        /// φ_A, paper's dart method.
        phi_a: f64,
        /// φ_A, probe-accessible surface only.
        phi_a_accessible: f64,
    }
);

mc_table!(
    /// Particle coordinates of the snapshot clusters, relative to each cluster's centre of
    /// mass, in units of a; `kind` 0 = A, 1 = B.
    Particles {
        snapshot: u64,
        id: u64,
        index: u64,
        kind: u8,
        x: f64,
        y: f64,
        z: f64,
    }
);

/// All output tables of a realization.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct McTables {
    pub timeseries: Timeseries,
    pub events: Events,
    pub clusters: Clusters,
    pub particles: Particles,
}

impl McTables {
    /// Row counts of the four tables.
    fn lengths(&self) -> [usize; 4] {
        [
            self.timeseries.len(),
            self.events.len(),
            self.clusters.len(),
            self.particles.len(),
        ]
    }

    /// Drop the rows appended since [`Self::lengths`] returned `n`.
    fn truncate(&mut self, n: [usize; 4]) {
        self.timeseries.truncate(n[0]);
        self.events.truncate(n[1]);
        self.clusters.truncate(n[2]);
        self.particles.truncate(n[3]);
    }

    /// Bitwise equality (NaN equals NaN) ignoring the (non-reproducible) wall-time and CPU-time
    /// columns of the events.
    pub fn same_result(&self, other: &Self) -> bool {
        let bytes = |t: &Self| {
            let mut t = t.clone();
            t.events.wall_time.clear();
            t.events.cpu_time.clear();
            let mut w = Writer::default();
            t.timeseries.write(&mut w);
            t.events.write(&mut w);
            t.clusters.write(&mut w);
            t.particles.write(&mut w);
            w.finish(CHECKPOINT_VERSION)
        };
        bytes(self) == bytes(other)
    }
}

/// Why a realization ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The next encounter would fall beyond `strain_end`.
    StrainEnd = 1,
    /// `max_encounters` encounters done.
    MaxEncounters = 2,
}

/// State after [`Engine::advance`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Chunk done (event budget or chunk wall time used up); call `advance` again.
    Paused,
    /// The session wall-clock limit (`wall_time_limit`) was reached; resumable.
    WallTimeLimit,
    /// The realization is complete.
    Done(StopReason),
}

/// The Monte Carlo engine of one realization.
#[derive(Clone)]
pub struct Engine {
    config: McConfig,
    model: Arc<dyn EncounterModel>,
    population: Vec<Aggregate>,
    /// Collision radii (model-defined), parallel to `population`.
    radii: Vec<f64>,
    strain: f64,
    encounters: u64,
    aggregation_events: u64,
    doublings: u64,
    /// ΔV in units of a³.
    volume: f64,
    volume0: f64,
    n_a0: u64,
    n_b0: u64,
    next_id: u64,
    snapshots: u64,
    done: Option<StopReason>,
    tables: McTables,
    session_start: Instant,
    /// Stop token polled between and inside encounters (not part of the state).
    interrupt: Interrupt,
    /// The next encounter, suspended part way by the wall-clock limit or an interrupt.
    pub(crate) pending: Option<Pending>,
}

/// A suspended encounter: the model's state after part of encounter `encounter`, kept in the
/// checkpoint so that a resumed run continues it instead of starting it again. It does not
/// change the realization (the state is still the one after the last completed encounter);
/// it only saves the work done.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Pending {
    pub(crate) encounter: u64,
    /// The model's encoded state ([`EncounterEnd::Suspended`]).
    pub(crate) state: Vec<u8>,
    /// CPU seconds spent on the encounter so far (informative, like `cpu_time`).
    pub(crate) cpu_seconds: f64,
}

impl Engine {
    /// Fresh realization: N0 monomers, round(x_a N0) of type A, ΔV = N0 (4/3)πa³/φ (SPEC §6).
    pub fn new(config: McConfig, model: Arc<dyn EncounterModel>) -> Result<Self> {
        config.validate()?;
        check_model(&config, model.as_ref())?;
        let n0 = config.n_particles;
        let n_a0 = (config.x_a * n0 as f64).round() as u64;
        let n_b0 = n0 - n_a0;
        let population: Vec<Aggregate> = (0..n0)
            .map(|k| Aggregate::monomer(k, if k < n_a0 { TYPE_A } else { TYPE_B }))
            .collect();
        let volume = n0 as f64 * (4.0 / 3.0) * std::f64::consts::PI / config.volume_fraction;
        let mut e = Self {
            radii: Vec::new(),
            population,
            strain: 0.0,
            encounters: 0,
            aggregation_events: 0,
            doublings: 0,
            volume,
            volume0: volume,
            n_a0,
            n_b0,
            next_id: n0,
            snapshots: 0,
            done: None,
            tables: McTables::default(),
            session_start: Instant::now(),
            interrupt: Interrupt::new(),
            pending: None,
            config,
            model,
        };
        e.radii = e
            .population
            .iter()
            .map(|a| e.model.collision_radius(&a.positions))
            .collect();
        e.sample();
        Ok(e)
    }

    pub fn config(&self) -> &McConfig {
        &self.config
    }
    pub fn population(&self) -> &[Aggregate] {
        &self.population
    }
    pub fn tables(&self) -> &McTables {
        &self.tables
    }
    pub fn into_tables(self) -> McTables {
        self.tables
    }
    /// Current strain γ̇t.
    pub fn strain(&self) -> f64 {
        self.strain
    }
    /// Encounters done.
    pub fn encounters(&self) -> u64 {
        self.encounters
    }
    /// Aggregation events done.
    pub fn aggregation_events(&self) -> u64 {
        self.aggregation_events
    }
    /// Number of volume doublings so far.
    pub fn doublings(&self) -> u64 {
        self.doublings
    }
    /// ΔV in units of a³.
    pub fn volume(&self) -> f64 {
        self.volume
    }
    /// Number-average size ⟨P⟩ of the current population.
    pub fn mean_size(&self) -> f64 {
        let p: usize = self.population.iter().map(|a| a.size()).sum();
        p as f64 / self.population.len() as f64
    }
    /// `Some(reason)` once the realization is complete.
    pub fn done(&self) -> Option<StopReason> {
        self.done
    }

    /// Restart the session wall clock (used by `wall_time_limit`).
    pub fn reset_session_clock(&mut self) {
        self.session_start = Instant::now();
    }

    /// Run up to `max_events` encounters, or until `max_wall_seconds` of wall time have passed
    /// in this call, the session wall-clock limit, or the end of the realization.
    /// On error the state is left as it was before the failing encounter.
    pub fn advance(&mut self, max_events: u64, max_wall_seconds: Option<f64>) -> Result<Status> {
        let t0 = Instant::now();
        let mut n = 0;
        loop {
            if let Some(r) = self.done {
                return Ok(Status::Done(r));
            }
            self.interrupt.check()?;
            if let Some(m) = self.config.max_encounters {
                if self.encounters >= m {
                    self.finish(StopReason::MaxEncounters);
                    continue;
                }
            }
            if let Some(w) = self.config.wall_time_limit {
                if self.session_start.elapsed().as_secs_f64() >= w {
                    return Ok(Status::WallTimeLimit);
                }
            }
            if n >= max_events || max_wall_seconds.is_some_and(|w| t0.elapsed().as_secs_f64() >= w)
            {
                return Ok(Status::Paused);
            }
            if !self.step()? {
                return Ok(Status::WallTimeLimit);
            }
            n += 1;
        }
    }

    /// CPU seconds already spent on the suspended next encounter (0 if none is suspended).
    pub fn pending_cpu_seconds(&self) -> f64 {
        self.pending.as_ref().map_or(0.0, |p| p.cpu_seconds)
    }

    /// The engine's stop token: [`Interrupt::request`] from another thread makes a running
    /// [`Self::advance`] return `Err(Interrupted)` within one DEM step. The state is that after
    /// the last completed encounter; a model that can suspend (SD-DEM) leaves the encounter in
    /// progress as a pending part, saved with the checkpoint and continued by the next
    /// `advance`. Clear the token before advancing again.
    pub fn interrupt(&self) -> Interrupt {
        self.interrupt.clone()
    }

    /// Poll `interrupt` instead of the engine's own token.
    pub fn set_interrupt(&mut self, interrupt: Interrupt) {
        self.interrupt = interrupt;
    }

    /// Run the realization to its end (ignoring chunking).
    pub fn run_to_end(&mut self) -> Result<Status> {
        self.advance(u64::MAX, None)
    }

    /// Total pair frequency divided by γ̇: f_tot/γ̇ = Σ_{i<j} (4/3)ζ³(R_i + R_j)³/ΔV (eqs 1–2),
    /// and the per-aggregate partial sums w_i = Σ_{j≠i} (R_i + R_j)³, from the power sums
    /// S_k = Σ R^k: w_i = (N − 8)R_i³ + 3R_i²S_1 + 3R_iS_2 + S_3, O(N).
    pub(crate) fn partial_sums(&self) -> (Vec<f64>, f64) {
        let n = self.radii.len() as f64;
        let (mut s1, mut s2, mut s3) = (0.0, 0.0, 0.0);
        for &r in &self.radii {
            s1 += r;
            s2 += r * r;
            s3 += r * r * r;
        }
        let w: Vec<f64> = self
            .radii
            .iter()
            .map(|&r| ((n - 8.0) * r * r * r + 3.0 * r * r * s1 + 3.0 * r * s2 + s3).max(0.0))
            .collect();
        let total: f64 = w.iter().sum();
        (w, total)
    }

    /// f_tot/γ̇ (eq 2) of the current population.
    pub fn total_frequency(&self) -> f64 {
        let (_, total) = self.partial_sums();
        (4.0 / 3.0) * self.config.zeta.powi(3) * 0.5 * total / self.volume
    }

    /// Pick an ordered pair (i, j), i ≠ j, with P({i, j}) = f_ij/f_tot (eq 4): i with
    /// probability w_i/Σw, then j with probability (R_i + R_j)³/w_i. Two O(N) passes.
    pub(crate) fn select_pair(&self, w: &[f64], total: f64, u_i: f64, u_j: f64) -> (usize, usize) {
        let n = w.len();
        let target = u_i * total;
        let mut acc = 0.0;
        let mut i = n - 1;
        for (k, &wk) in w.iter().enumerate() {
            acc += wk;
            if target < acc {
                i = k;
                break;
            }
        }
        let ri = self.radii[i];
        let f = |k: usize| (ri + self.radii[k]).powi(3);
        let wi: f64 = (0..n).filter(|&k| k != i).map(f).sum();
        let target = u_j * wi;
        let mut acc = 0.0;
        let mut j = if i == n - 1 { n - 2 } else { n - 1 };
        for k in (0..n).filter(|&k| k != i) {
            acc += f(k);
            if target < acc {
                j = k;
                break;
            }
        }
        (i, j)
    }

    /// One encounter: quiescence interval (eq 3), pair (eq 4), offset, rotations, placement,
    /// the encounter model, merge or keep, volume doubling, observables. `Ok(false)`: the
    /// encounter was suspended at the session's wall-clock limit (kept as pending).
    fn step(&mut self) -> Result<bool> {
        let n = self.population.len();
        if n < 2 {
            return Err(HeteroaggError::numerical(
                "monte carlo",
                "fewer than two aggregates",
            ));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.config.seed);
        rng.set_stream(self.encounters);
        let u_t: f64 = rng.random();
        let u_i: f64 = rng.random();
        let u_j: f64 = rng.random();
        let (o1, o2, o3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
        let qi = uniform_quaternion(rng.random(), rng.random(), rng.random());
        let qj = uniform_quaternion(rng.random(), rng.random(), rng.random());

        let (w, total) = self.partial_sums();
        let f_tot = (4.0 / 3.0) * self.config.zeta.powi(3) * 0.5 * total / self.volume;
        if !(f_tot > 0.0 && f_tot.is_finite()) {
            return Err(HeteroaggError::numerical(
                "monte carlo",
                format!("total frequency {f_tot}"),
            ));
        }
        let d_strain = -(1.0 - u_t).ln() / f_tot;
        let strain = self.strain + d_strain;
        if strain > self.config.strain_end {
            self.finish(StopReason::StrainEnd);
            return Ok(true);
        }
        let (i, j) = self.select_pair(&w, total, u_i, u_j);
        let rho = self.config.zeta * (self.radii[i] + self.radii[j]);
        let offset = sample_offset(rho, o1, o2, o3);

        let mi = rotation_matrix(qi);
        let mj = rotation_matrix(qj);
        let ai = &self.population[i];
        let aj = &self.population[j];
        let pos_i: Vec<[f64; 3]> = ai.positions.iter().map(|p| apply(&mi, p)).collect();
        let rot_j: Vec<[f64; 3]> = aj.positions.iter().map(|p| apply(&mj, p)).collect();
        // Placement uses the outer radii (SPEC §4), so the start never overlaps even when the
        // model's collision radius is smaller (ballistic R = a P^{1/3}).
        let (ro_i, ro_j) = (outer_radius(&pos_i), outer_radius(&rot_j));
        let sign_y = if offset[1] >= 0.0 { 1.0 } else { -1.0 };
        let z0 = -sign_y * (5.0 * ro_i + ro_j);
        let pos_j: Vec<[f64; 3]> = rot_j
            .iter()
            .map(|p| [p[0] + offset[0], p[1] + offset[1], p[2] + z0])
            .collect();
        let input = EncounterInput {
            positions_i: &pos_i,
            types_i: &ai.types,
            positions_j: &pos_j,
            types_j: &aj.types,
            offset,
            encounter_index: self.encounters,
            seed: self.config.seed,
            interrupt: &self.interrupt,
            // A limit too far away to represent is no limit.
            deadline: self.config.wall_time_limit.and_then(|w| {
                Duration::try_from_secs_f64(w)
                    .ok()
                    .and_then(|d| self.session_start.checked_add(d))
            }),
            resume: self.pending.as_ref().map(|p| p.state.as_slice()),
        };
        let cpu = CpuTimer::start();
        let end = self.model.encounter_resumable(&input)?;
        let cpu_seconds = cpu.elapsed() + self.pending_cpu_seconds();
        let out = match end {
            EncounterEnd::Done(out) => out,
            EncounterEnd::Suspended(state) => {
                self.pending = Some(Pending {
                    encounter: self.encounters,
                    state,
                    cpu_seconds,
                });
                self.interrupt.check()?;
                return Ok(false);
            }
        };
        let (pi, pj) = (pos_i.len(), pos_j.len());
        if out.positions.len() != pi + pj {
            return Err(HeteroaggError::numerical(
                self.model.name().to_string(),
                format!(
                    "encounter returned {} positions for {} particles",
                    out.positions.len(),
                    pi + pj
                ),
            ));
        }
        if out.positions.iter().flatten().any(|v| !v.is_finite()) {
            return Err(HeteroaggError::numerical(
                self.model.name().to_string(),
                "non-finite positions",
            ));
        }

        // Build the new aggregates before committing anything (errors leave the state intact).
        let change = match out.outcome {
            Outcome::Aggregated => {
                let mut types = ai.types.clone();
                types.extend_from_slice(&aj.types);
                (Aggregate::new(self.next_id, out.positions, types)?, None)
            }
            Outcome::Missed | Outcome::Timeout => (
                Aggregate::new(ai.id, out.positions[..pi].to_vec(), ai.types.clone())?,
                Some(Aggregate::new(
                    aj.id,
                    out.positions[pi..].to_vec(),
                    aj.types.clone(),
                )?),
            ),
        };

        // A snapshot analysis can take long enough to be interrupted; the state before the
        // commit is kept to roll the whole encounter back in that case (the tables by their
        // lengths, the rest by a copy: O(N) like the snapshot itself).
        let snapshot_due = (self.encounters + 1) % self.config.snapshot_every == 0;
        let before = if snapshot_due {
            let tables = std::mem::take(&mut self.tables);
            let state = self.clone();
            self.tables = tables;
            Some((state, self.tables.lengths()))
        } else {
            None
        };

        // Commit.
        let ev = &mut self.tables.events;
        ev.encounter.push(self.encounters);
        ev.strain.push(strain);
        ev.time.push(strain / self.config.shear_rate);
        ev.id_i.push(ai.id);
        ev.id_j.push(aj.id);
        ev.size_i.push(pi as u64);
        ev.size_j.push(pj as u64);
        ev.n_a_i.push(ai.n_a() as u64);
        ev.n_b_i.push(ai.n_b() as u64);
        ev.n_a_j.push(aj.n_a() as u64);
        ev.n_b_j.push(aj.n_b() as u64);
        ev.offset_x.push(offset[0]);
        ev.offset_y.push(offset[1]);
        ev.outcome.push(out.outcome.code());
        ev.steps.push(out.steps);
        ev.encounter_strain.push(out.strain);
        ev.wall_time.push(out.wall_seconds);
        ev.cpu_time.push(cpu_seconds);
        match change {
            (merged, None) => {
                ev.id_product.push(merged.id);
                self.next_id += 1;
                self.radii[i] = self.model.collision_radius(&merged.positions);
                self.population[i] = merged;
                self.population.swap_remove(j);
                self.radii.swap_remove(j);
                self.aggregation_events += 1;
            }
            (new_i, Some(new_j)) => {
                ev.id_product.push(NO_ID);
                self.radii[i] = self.model.collision_radius(&new_i.positions);
                self.radii[j] = self.model.collision_radius(&new_j.positions);
                self.population[i] = new_i;
                self.population[j] = new_j;
            }
        }
        self.strain = strain;
        self.encounters += 1;
        self.pending = None;

        // Volume doubling below 3/4 N0 (SPEC §6): clone every aggregate, double ΔV.
        if (self.population.len() as f64) < 0.75 * self.config.n_particles as f64 {
            let clones: Vec<Aggregate> = self
                .population
                .iter()
                .enumerate()
                .map(|(k, a)| Aggregate {
                    id: self.next_id + k as u64,
                    positions: a.positions.clone(),
                    types: a.types.clone(),
                })
                .collect();
            self.next_id += clones.len() as u64;
            self.radii.extend_from_within(..);
            self.population.extend(clones);
            self.volume *= 2.0;
            self.doublings += 1;
        }
        if self.encounters % self.config.sample_every == 0 {
            self.sample();
        }
        if self.encounters % self.config.snapshot_every == 0 {
            if let Err(e) = self.snapshot() {
                if let (HeteroaggError::Interrupted, Some((state, lengths))) = (&e, before) {
                    let mut tables = std::mem::take(&mut self.tables);
                    tables.truncate(lengths);
                    *self = state;
                    self.tables = tables;
                }
                return Err(e);
            }
        }
        Ok(true)
    }

    /// End the realization: the time series always ends with the final state (a last row is
    /// added unless the final encounter fell on the sampling interval).
    fn finish(&mut self, reason: StopReason) {
        self.done = Some(reason);
        if self.tables.timeseries.encounter.last() != Some(&self.encounters) {
            self.sample();
        }
    }

    /// Append one row of the time series (SPEC §7).
    fn sample(&mut self) {
        let (mut ma, mut mb, mut small, mut large, mut total) = (0u64, 0u64, 0u64, 0u64, 0u64);
        for a in &self.population {
            let p = a.size() as u64;
            total += p;
            match p {
                1 if a.types[0] == TYPE_A => ma += 1,
                1 => mb += 1,
                2..=9 => small += 1,
                _ => large += 1,
            }
        }
        let vr = self.volume0 / self.volume; // concentration ratio per count
        let norm = |count: u64, initial: u64| count as f64 * vr / initial as f64;
        let ts = &mut self.tables.timeseries;
        ts.encounter.push(self.encounters);
        ts.strain.push(self.strain);
        ts.time.push(self.strain / self.config.shear_rate);
        ts.aggregation_events.push(self.aggregation_events);
        ts.n_aggregates.push(self.population.len() as u64);
        ts.volume.push(self.volume * self.config.radius.powi(3));
        ts.mean_size
            .push(total as f64 / self.population.len() as f64);
        ts.monomer_a.push(norm(ma, self.n_a0));
        ts.monomer_b.push(norm(mb, self.n_b0));
        ts.small.push(norm(small, self.config.n_particles));
        ts.large.push(norm(large, self.config.n_particles));
    }

    /// Record all clusters with P ≥ 2 (SPEC §7), in increasing id, with their structure
    /// (analysed in parallel over clusters; the dart streams derive from
    /// [`snapshot_seed`]`(seed, snapshot)`, cluster c of the snapshot uses streams (c << 32) | k).
    fn snapshot(&mut self) -> Result<()> {
        let s = self.snapshots;
        let mut order: Vec<usize> = (0..self.population.len())
            .filter(|&k| self.population[k].size() >= 2)
            .collect();
        order.sort_unstable_by_key(|&k| self.population[k].id);
        let input: Vec<(&[[f64; 3]], &[u8])> = order
            .iter()
            .map(|&k| {
                let a = &self.population[k];
                (a.positions.as_slice(), a.types.as_slice())
            })
            .collect();
        let opts = AnalysisOptions {
            contact_gap: self.config.contact_gap,
            paper: true,
            accessible: true,
            orientations: self.config.surface_orientations as usize,
            darts: self.config.surface_darts,
            seed: snapshot_seed(self.config.seed, s),
            include_sphere_inertia: false,
            interrupt: self.interrupt.clone(),
        };
        let structure = analyse_clusters(&input, 1.0, &opts)?;
        for (&k, st) in order.iter().zip(&structure) {
            let a = &self.population[k];
            let c = &mut self.tables.clusters;
            c.snapshot.push(s);
            c.encounter.push(self.encounters);
            c.id.push(a.id);
            c.size.push(a.size() as u64);
            c.n_a.push(a.n_a() as u64);
            c.n_b.push(a.n_b() as u64);
            c.r_outer.push(a.outer_radius());
            c.r_g.push(a.radius_of_gyration());
            c.n_c_minority.push(st.n_c_minority_mean);
            c.theta_mean.push(st.theta_mean);
            c.theta_std.push(st.theta_std);
            c.n_theta.push(st.n_theta as u64);
            c.phi_a.push(st.phi_a);
            c.phi_a_accessible.push(st.phi_a_accessible);
            let p = &mut self.tables.particles;
            for (k, (x, &t)) in a.positions.iter().zip(&a.types).enumerate() {
                p.snapshot.push(s);
                p.id.push(a.id);
                p.index.push(k as u64);
                p.kind.push(t);
                p.x.push(x[0]);
                p.y.push(x[1]);
                p.z.push(x[2]);
            }
        }
        self.snapshots += 1;
        Ok(())
    }

    /// Serialise the whole state (configuration, population, clock, counters, tables).
    pub fn checkpoint_bytes(&self) -> Vec<u8> {
        let mut w = Writer::default();
        w.str("kind", "heteroagg.mc.engine");
        self.config.write(&mut w);
        w.str("identity", &self.config.identity());
        w.f64("strain", self.strain);
        w.u64("encounters", self.encounters);
        w.u64("aggregation_events", self.aggregation_events);
        w.u64("doublings", self.doublings);
        w.f64("volume", self.volume);
        w.f64("volume0", self.volume0);
        w.u64("n_a0", self.n_a0);
        w.u64("n_b0", self.n_b0);
        w.u64("next_id", self.next_id);
        w.u64("snapshots", self.snapshots);
        w.u64("done", self.done.map_or(0, |r| r as u64));
        w.u64("n_aggregates", self.population.len() as u64);
        for a in &self.population {
            w.u64("id", a.id);
            let flat: Vec<f64> = a.positions.iter().flatten().copied().collect();
            w.vf64("positions", &flat);
            w.vu8("types", &a.types);
        }
        self.tables.timeseries.write(&mut w);
        self.tables.events.write(&mut w);
        self.tables.clusters.write(&mut w);
        self.tables.particles.write(&mut w);
        if let Some(p) = &self.pending {
            w.u64("pending_encounter", p.encounter);
            w.f64("pending_cpu_time", p.cpu_seconds);
            w.vu8("pending_state", &p.state);
        }
        w.finish(CHECKPOINT_VERSION)
    }

    /// Write a checkpoint atomically (temporary file in the same directory, fsync, rename).
    pub fn save_checkpoint(&self, path: &Path) -> Result<()> {
        write_atomic(path, &self.checkpoint_bytes())
    }

    /// Restore from checkpoint bytes. With `expected`, the stored configuration must have the
    /// same identity (else an error lists the differing fields); `model` must match its name.
    pub fn from_checkpoint_bytes(
        bytes: &[u8],
        expected: Option<&McConfig>,
        model: Arc<dyn EncounterModel>,
    ) -> Result<Self> {
        let mut r = Reader::open(bytes, OLDEST_CHECKPOINT_VERSION..=CHECKPOINT_VERSION)?;
        if r.str("kind")? != "heteroagg.mc.engine" {
            return Err(HeteroaggError::invalid(
                "checkpoint",
                "not a Monte Carlo engine checkpoint",
            ));
        }
        let mut config = McConfig::read(&mut r)?;
        let identity = r.str("identity")?;
        if identity != config.identity() {
            return Err(HeteroaggError::invalid(
                "checkpoint",
                "corrupt checkpoint: identity mismatch",
            ));
        }
        if let Some(exp) = expected {
            if exp.identity() != config.identity() {
                return Err(HeteroaggError::invalid(
                    "checkpoint",
                    format!(
                        "checkpoint was written for a different configuration (differs in: {})",
                        config.differences(exp).join(", ")
                    ),
                ));
            }
            config.wall_time_limit = exp.wall_time_limit;
            config.meta = exp.meta.clone();
        }
        config.validate()?;
        check_model(&config, model.as_ref())?;
        let strain = r.f64("strain")?;
        let encounters = r.u64("encounters")?;
        let aggregation_events = r.u64("aggregation_events")?;
        let doublings = r.u64("doublings")?;
        let volume = r.f64("volume")?;
        let volume0 = r.f64("volume0")?;
        let n_a0 = r.u64("n_a0")?;
        let n_b0 = r.u64("n_b0")?;
        let next_id = r.u64("next_id")?;
        let snapshots = r.u64("snapshots")?;
        let done = match r.u64("done")? {
            0 => None,
            1 => Some(StopReason::StrainEnd),
            2 => Some(StopReason::MaxEncounters),
            c => {
                return Err(HeteroaggError::invalid(
                    "checkpoint",
                    format!("corrupt checkpoint: stop code {c}"),
                ))
            }
        };
        let n = r.u64("n_aggregates")?;
        if n > bytes.len() as u64 {
            return Err(HeteroaggError::invalid(
                "checkpoint",
                "corrupt checkpoint: aggregate count",
            ));
        }
        let mut population = Vec::with_capacity(n as usize);
        for _ in 0..n {
            let id = r.u64("id")?;
            let flat = r.vf64("positions")?;
            let types = r.vu8("types")?;
            if flat.len() % 3 != 0 {
                return Err(HeteroaggError::invalid(
                    "checkpoint",
                    "corrupt checkpoint: positions",
                ));
            }
            let positions: Vec<[f64; 3]> =
                flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
            // Stored coordinates are already centred; keep their bits exactly.
            let a = Aggregate {
                id,
                positions,
                types,
            };
            if a.positions.is_empty() || a.positions.len() != a.types.len() {
                return Err(HeteroaggError::invalid(
                    "checkpoint",
                    "corrupt checkpoint: aggregate",
                ));
            }
            population.push(a);
        }
        let tables = McTables {
            timeseries: super::engine::Timeseries::read(&mut r)?,
            events: Events::read(&mut r)?,
            clusters: Clusters::read(&mut r)?,
            particles: Particles::read(&mut r)?,
        };
        let pending = if r.next_is("pending_encounter") {
            let p = Pending {
                encounter: r.u64("pending_encounter")?,
                cpu_seconds: r.f64("pending_cpu_time")?,
                state: r.vu8("pending_state")?,
            };
            if p.encounter != encounters || done.is_some() {
                return Err(HeteroaggError::invalid(
                    "checkpoint",
                    "corrupt checkpoint: suspended encounter is not the next one",
                ));
            }
            Some(p)
        } else {
            None
        };
        r.end()?;
        let radii = population
            .iter()
            .map(|a| model.collision_radius(&a.positions))
            .collect();
        Ok(Self {
            config,
            model,
            population,
            radii,
            strain,
            encounters,
            aggregation_events,
            doublings,
            volume,
            volume0,
            n_a0,
            n_b0,
            next_id,
            snapshots,
            done,
            tables,
            session_start: Instant::now(),
            interrupt: Interrupt::new(),
            pending,
        })
    }

    /// Restore from a checkpoint file (see [`Engine::from_checkpoint_bytes`]).
    pub fn load_checkpoint(
        path: &Path,
        expected: Option<&McConfig>,
        model: Arc<dyn EncounterModel>,
    ) -> Result<Self> {
        let bytes = read_file(path)?;
        Self::from_checkpoint_bytes(&bytes, expected, model)
    }
}

/// Read the configuration stored in a checkpoint file (checksum verified).
pub fn checkpoint_config(path: &Path) -> Result<McConfig> {
    let bytes = read_file(path)?;
    let mut r = Reader::open(&bytes, OLDEST_CHECKPOINT_VERSION..=CHECKPOINT_VERSION)?;
    if r.str("kind")? != "heteroagg.mc.engine" {
        return Err(HeteroaggError::invalid(
            "checkpoint",
            "not a Monte Carlo engine checkpoint",
        ));
    }
    McConfig::read(&mut r)
}

fn read_file(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| {
        HeteroaggError::invalid("checkpoint", format!("cannot read {}: {e}", path.display()))
    })
}

/// Write `bytes` to `path` atomically: temporary file next to it, fsync, rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let err = |e: std::io::Error| {
        HeteroaggError::invalid(
            "checkpoint",
            format!("cannot write {}: {e}", path.display()),
        )
    };
    let name = path
        .file_name()
        .ok_or_else(|| HeteroaggError::invalid("checkpoint", "path has no file name"))?;
    let tmp = path.with_file_name(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    {
        let mut f = std::fs::File::create(&tmp).map_err(err)?;
        f.write_all(bytes).map_err(err)?;
        f.sync_all().map_err(err)?;
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e)
    })
}

fn check_model(config: &McConfig, model: &dyn EncounterModel) -> Result<()> {
    if model.name() != config.model {
        return Err(HeteroaggError::invalid(
            "encounter_model",
            format!(
                "configuration names {:?} but the model is {:?}",
                config.model,
                model.name()
            ),
        ));
    }
    Ok(())
}

/// Run one realization per seed, in parallel on a rayon pool of `threads` threads (all cores if
/// None); each realization is sequential, so the results do not depend on the thread count.
/// Returns the tables and the final status of each realization, in the order of `seeds`.
/// Every realization polls `interrupt`; a requested stop ends the call with `Err(Interrupted)`.
pub fn run_realizations(
    config: &McConfig,
    seeds: &[u64],
    threads: Option<usize>,
    model: Arc<dyn EncounterModel>,
    interrupt: &Interrupt,
) -> Result<Vec<(McTables, Status)>> {
    config.validate()?;
    if threads == Some(0) {
        return Err(HeteroaggError::invalid("threads", "must be ≥ 1"));
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        builder = builder.num_threads(t);
    }
    let pool = builder
        .build()
        .map_err(|e| HeteroaggError::numerical("thread pool", e.to_string()))?;
    pool.install(|| {
        seeds
            .par_iter()
            .map(|&seed| {
                let cfg = McConfig {
                    seed,
                    ..config.clone()
                };
                let mut e = Engine::new(cfg, model.clone())?;
                e.set_interrupt(interrupt.clone());
                let status = e.run_to_end()?;
                Ok((e.into_tables(), status))
            })
            .collect()
    })
}
