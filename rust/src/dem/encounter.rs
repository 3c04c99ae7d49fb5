//! One encounter of two clusters on Stokesian dynamics with the colloidal forces (SPEC §4), and
//! the two-sphere efficiency-map nodes (SPEC §5).
//!
//! Inputs are in internal units: positions in radii a, strain γ̇t. Physical parameters are SI
//! ([`ColloidParams`], viscosity in Pa s, shear rate in 1/s, surface potentials in V); forces are
//! converted to solver units by F/(μ a² γ̇) and stiffnesses by (dF/dh)/(μ a γ̇).

use rayon::prelude::*;

use super::forces::ColloidForces;
use super::integrator::{
    self, Budget, DemOptions, Mobility, Outcome, PairBlock, RunEnd, RunStart, RunState, Vec3,
};
use crate::colloid::ColloidParams;
use crate::error::{HeteroaggError, Result};
use crate::hydro::solver::{HydroOptions, PairStiffness, Resistance};
use crate::interrupt::Interrupt;
use crate::mc::codec::{fnv1a64, Reader, Writer};

/// SD mobility (SPEC §2) at γ̇ = 1 (time unit 1/γ̇), faer sequential or parallel as configured.
pub struct SdMobility {
    pub opts: HydroOptions,
}

impl Mobility for SdMobility {
    type Assembled = Resistance;
    fn assemble(&self, positions: &[Vec3]) -> std::result::Result<Resistance, String> {
        Resistance::assemble(positions, &self.opts).map_err(|e| e.to_string())
    }
    fn solve(
        &self,
        r: &Resistance,
        forces: &[Vec3],
        stiffness: &[PairBlock],
    ) -> std::result::Result<Vec<Vec3>, String> {
        let k: Vec<PairStiffness> = stiffness
            .iter()
            .map(|b| PairStiffness {
                p: b.p,
                q: b.q,
                k: b.k,
            })
            .collect();
        let torques = vec![[0.0; 3]; forces.len()];
        r.solve(forces, &torques, 1.0, &k)
            .map(|v| v.u)
            .map_err(|e| e.to_string())
    }
}

/// The SD-DEM encounter model: physical parameters (SI), surface potential per type, options.
pub struct SdDem {
    pub colloid: ColloidParams,
    /// Pa s.
    pub viscosity: f64,
    /// 1/s.
    pub shear_rate: f64,
    /// Surface potential (V) of each particle type (type = index).
    pub psi: Vec<f64>,
    /// Lubrication cutoff δ (m), SPEC §2.
    pub lubrication_cutoff: f64,
    /// Relative force cut of SPEC §3.4.
    pub force_cut: f64,
    pub dem: DemOptions,
    mobility: SdMobility,
    forces: ColloidForces,
}

/// Input of one encounter: two clusters in radii (already placed), particle types.
#[derive(Clone, Debug)]
pub struct EncounterInput<'a> {
    pub positions_i: &'a [Vec3],
    pub positions_j: &'a [Vec3],
    pub types_i: &'a [usize],
    pub types_j: &'a [usize],
}

/// Result of one encounter (SPEC §4); lengths in radii, strains γ̇t.
#[derive(Clone, Debug)]
pub struct EncounterOutput {
    pub outcome: Outcome,
    pub steps: u64,
    pub rejected: u64,
    pub strain: f64,
    pub contact_strain: Option<f64>,
    /// Smallest gap between the clusters during the run (radii).
    pub min_gap: f64,
    pub min_dt: f64,
    pub max_dt: f64,
    pub wall_s: f64,
    pub positions_i: Vec<Vec3>,
    pub positions_j: Vec<Vec3>,
}

/// End of [`SdDem::encounter_resumable`].
#[derive(Clone, Debug)]
pub enum Resumable {
    Done(EncounterOutput),
    /// Encoded [`integrator::RunState`] with a fingerprint of the input (format
    /// `heteroagg.dem.suspended`, version [`SUSPENDED_VERSION`]).
    Suspended(Vec<u8>),
}

/// Format version of a suspended encounter state.
pub const SUSPENDED_VERSION: u32 = 1;

/// FNV-1a of the start positions (bits) and types: ties a suspended state to its encounter.
fn input_fingerprint(x: &[Vec3], types: &[usize]) -> u64 {
    let mut bytes = Vec::with_capacity(x.len() * 32);
    for (p, &t) in x.iter().zip(types) {
        for c in p {
            bytes.extend_from_slice(&c.to_bits().to_le_bytes());
        }
        bytes.extend_from_slice(&(t as u64).to_le_bytes());
    }
    fnv1a64(&bytes)
}

fn encode_suspended(fingerprint: u64, s: &RunState) -> Vec<u8> {
    let mut w = Writer::default();
    w.str("kind", "heteroagg.dem.suspended");
    w.u64("input_fingerprint", fingerprint);
    let flat: Vec<f64> = s.positions.iter().flatten().copied().collect();
    w.vf64("positions", &flat);
    w.f64("strain", s.strain);
    w.f64("dt", s.dt);
    w.vu64(
        "counters",
        &[
            s.steps,
            s.attempts,
            s.rejected,
            s.rejected_closure,
            s.rejected_error,
        ],
    );
    w.u64("in_contact", s.contact_strain.is_some() as u64);
    w.f64("contact_strain", s.contact_strain.unwrap_or(0.0));
    w.f64("min_dt", s.min_dt);
    w.f64("max_dt", s.max_dt);
    w.f64("min_gap", s.min_gap);
    w.f64("wall_s", s.wall_s);
    w.finish(SUSPENDED_VERSION)
}

fn decode_suspended(bytes: &[u8], fingerprint: u64, n: usize) -> Result<RunState> {
    let bad = |m: &str| HeteroaggError::invalid("resume", format!("suspended encounter: {m}"));
    let mut r = Reader::open(bytes, SUSPENDED_VERSION..=SUSPENDED_VERSION)?;
    if r.str("kind")? != "heteroagg.dem.suspended" {
        return Err(bad("not a suspended encounter state"));
    }
    if r.u64("input_fingerprint")? != fingerprint {
        return Err(bad("the state belongs to a different encounter input"));
    }
    let flat = r.vf64("positions")?;
    if flat.len() != 3 * n {
        return Err(bad("particle count differs from the input"));
    }
    let positions = flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let strain = r.f64("strain")?;
    let dt = r.f64("dt")?;
    let c = r.vu64("counters")?;
    if c.len() != 5 {
        return Err(bad("counters"));
    }
    let in_contact = r.u64("in_contact")? != 0;
    let tc = r.f64("contact_strain")?;
    let state = RunState {
        positions,
        strain,
        dt,
        steps: c[0],
        attempts: c[1],
        rejected: c[2],
        rejected_closure: c[3],
        rejected_error: c[4],
        contact_strain: in_contact.then_some(tc),
        min_dt: r.f64("min_dt")?,
        max_dt: r.f64("max_dt")?,
        min_gap: r.f64("min_gap")?,
        wall_s: r.f64("wall_s")?,
    };
    r.end()?;
    Ok(state)
}

fn finite_pos(p: &[Vec3]) -> bool {
    p.iter().all(|v| v.iter().all(|c| c.is_finite()))
}

fn com(p: &[Vec3]) -> Vec3 {
    let n = p.len() as f64;
    let mut c = [0.0; 3];
    for v in p {
        for k in 0..3 {
            c[k] += v[k] / n;
        }
    }
    c
}

fn gap(a: Vec3, b: Vec3) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt() - 2.0
}

/// Outer radius (radii) of a cluster: max |x_p − x_cm| + 1 (SPEC §4).
pub fn outer_radius(p: &[Vec3]) -> f64 {
    let c = com(p);
    p.iter().map(|v| gap(*v, c) + 3.0).fold(0.0, f64::max)
}

/// SPEC §4 set-up (without the random rotations, applied by the caller): cluster i with its
/// centre of mass at the origin, cluster j at (x, y, −sign(y)(5R_i + R_j)) (sign(0) = +).
pub fn place_for_encounter(pi: &[Vec3], pj: &[Vec3], x: f64, y: f64) -> (Vec<Vec3>, Vec<Vec3>) {
    let (ri, rj) = (outer_radius(pi), outer_radius(pj));
    let z = -(if y < 0.0 { -1.0 } else { 1.0 }) * (5.0 * ri + rj);
    let (ci, cj) = (com(pi), com(pj));
    let shift = |p: &[Vec3], c: Vec3, o: Vec3| -> Vec<Vec3> {
        p.iter()
            .map(|v| [v[0] - c[0] + o[0], v[1] - c[1] + o[1], v[2] - c[2] + o[2]])
            .collect()
    };
    (shift(pi, ci, [0.0; 3]), shift(pj, cj, [x, y, z]))
}

impl SdDem {
    /// Build and validate the model. `psi`: V per type; `lubrication_cutoff`: δ (m).
    pub fn new(
        colloid: ColloidParams,
        viscosity: f64,
        shear_rate: f64,
        psi: Vec<f64>,
        lubrication_cutoff: f64,
        force_cut: f64,
        dem: DemOptions,
    ) -> Result<Self> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(HeteroaggError::invalid(
                    name,
                    format!("must be finite and > 0, got {v}"),
                ))
            }
        };
        pos("radius", colloid.radius)?;
        pos("viscosity", viscosity)?;
        pos("shear_rate", shear_rate)?;
        pos("lubrication_cutoff", lubrication_cutoff)?;
        if !(force_cut > 0.0 && force_cut < 1.0) {
            return Err(HeteroaggError::invalid(
                "force_cut",
                format!("must lie in (0, 1), got {force_cut}"),
            ));
        }
        if psi.is_empty() || psi.iter().any(|p| !p.is_finite()) {
            return Err(HeteroaggError::invalid(
                "psi",
                format!("need one finite surface potential per type, got {psi:?}"),
            ));
        }
        dem.validate()
            .map_err(|(f, m)| HeteroaggError::invalid(f, m))?;
        #[allow(clippy::needless_update)]
        let hydro = HydroOptions {
            lubrication_cutoff: lubrication_cutoff / colloid.radius,
            parallel: false,
            ..Default::default()
        };
        let forces = ColloidForces::new(colloid, viscosity, shear_rate, &psi, force_cut);
        Ok(Self {
            colloid,
            viscosity,
            shear_rate,
            psi,
            lubrication_cutoff,
            force_cut,
            dem,
            mobility: SdMobility { opts: hydro },
            forces,
        })
    }

    /// Run one encounter of two already placed clusters. The run ends as *missed* when cluster j
    /// has reached the mirror image of its start, i.e. its centre of mass relative to that of i
    /// has travelled from z₀ to −z₀ (SPEC §4: z₀ = −sign(y)(5R_i + R_j); SPEC §5: z₀ = −10).
    pub fn encounter(&self, inp: &EncounterInput) -> Result<EncounterOutput> {
        self.encounter_interruptible(inp, &self.dem.interrupt)
    }

    /// [`Self::encounter`] polling `interrupt` before every step: a requested stop ends the
    /// run with `HeteroaggError::Interrupted`.
    pub fn encounter_interruptible(
        &self,
        inp: &EncounterInput,
        interrupt: &Interrupt,
    ) -> Result<EncounterOutput> {
        match self.encounter_resumable(inp, interrupt, None, &Budget::default())? {
            Resumable::Done(out) => Ok(out),
            Resumable::Suspended(_) => Err(HeteroaggError::Interrupted),
        }
    }

    /// [`Self::encounter`] that can be suspended and continued: a requested `interrupt` or a
    /// used-up `budget` ends the call with [`Resumable::Suspended`], an opaque checksummed
    /// state; calling again with the same input and `resume = Some(state)` continues the run
    /// and gives bit for bit the uninterrupted result. A state that does not belong to this
    /// input is an error.
    pub fn encounter_resumable(
        &self,
        inp: &EncounterInput,
        interrupt: &Interrupt,
        resume: Option<&[u8]>,
        budget: &Budget,
    ) -> Result<Resumable> {
        let (pi, pj) = (inp.positions_i, inp.positions_j);
        let off = {
            let (ci, cj) = (com(pi), com(pj));
            [cj[0] - ci[0], cj[1] - ci[1], cj[2] - ci[2]]
        };
        let ctx = format!(
            "encounter (n_i = {}, n_j = {}, offset = ({:.6}, {:.6}, {:.6}) a, psi = {:?} V)",
            pi.len(),
            pj.len(),
            off[0],
            off[1],
            off[2],
            self.psi
        );
        let bad =
            |field: &str, msg: String| HeteroaggError::invalid(field, format!("{msg} in {ctx}"));
        if pi.is_empty() || pj.is_empty() {
            return Err(bad(
                "positions",
                "both clusters need at least one particle".into(),
            ));
        }
        if !finite_pos(pi) {
            return Err(bad("positions_i", "non-finite coordinate".into()));
        }
        if !finite_pos(pj) {
            return Err(bad("positions_j", "non-finite coordinate".into()));
        }
        if inp.types_i.len() != pi.len() || inp.types_j.len() != pj.len() {
            return Err(bad("types", "one type per particle required".into()));
        }
        let nt = self.psi.len();
        if inp.types_i.iter().chain(inp.types_j).any(|&t| t >= nt) {
            return Err(bad(
                "types",
                format!("types must be < {nt} (one psi per type)"),
            ));
        }
        let od = &DemOptions {
            interrupt: interrupt.clone(),
            ..self.dem.clone()
        };
        for a in pi {
            for b in pj {
                let h = gap(*a, *b);
                if h <= od.contact_gap {
                    return Err(bad(
                        "positions",
                        format!("overlapping start: inter-cluster gap {h:.4e} a <= contact gap"),
                    ));
                }
            }
        }
        for (name, p) in [("positions_i", pi), ("positions_j", pj)] {
            for (k, a) in p.iter().enumerate() {
                for b in &p[k + 1..] {
                    let h = gap(*a, *b);
                    if h < -od.overlap_tolerance {
                        return Err(bad(
                            name,
                            format!("overlap {:.4e} a beyond the tolerance", -h),
                        ));
                    }
                }
            }
        }
        if off[2] == 0.0 {
            return Err(bad(
                "positions_j",
                "cluster j must start up- or downstream (z offset != 0)".into(),
            ));
        }
        let mut x: Vec<Vec3> = pi.to_vec();
        x.extend_from_slice(pj);
        let types: Vec<usize> = inp.types_i.iter().chain(inp.types_j).copied().collect();
        let dir = -off[2].signum();
        let fingerprint = input_fingerprint(&x, &types);
        let start = match resume {
            None => RunStart::Fresh(x),
            Some(bytes) => RunStart::Resume(decode_suspended(bytes, fingerprint, x.len())?),
        };
        let end = integrator::run_resumable(
            &self.mobility,
            &self.forces,
            start,
            &types,
            pi.len(),
            off[2].abs(),
            dir,
            od,
            budget,
        )
        .map_err(|m| {
            if interrupt.is_requested() {
                HeteroaggError::Interrupted
            } else {
                HeteroaggError::numerical(ctx, m)
            }
        })?;
        let r = match end {
            RunEnd::Finished(r) => r,
            RunEnd::Suspended(state) => {
                return Ok(Resumable::Suspended(encode_suspended(fingerprint, &state)))
            }
        };
        let mut pos = r.positions;
        let pos_j = pos.split_off(pi.len());
        Ok(Resumable::Done(EncounterOutput {
            outcome: r.outcome,
            steps: r.steps,
            rejected: r.rejected,
            strain: r.strain,
            contact_strain: r.contact_strain,
            min_gap: r.min_gap,
            min_dt: r.min_dt,
            max_dt: r.max_dt,
            wall_s: r.wall_s,
            positions_i: pos,
            positions_j: pos_j,
        }))
    }

    /// Two-sphere map nodes (SPEC §5): α (type 0) at the origin, β (type 1) at (x, y, z0) for
    /// each node, evaluated in parallel on a rayon pool of `threads` threads (results in node
    /// order, independent of the thread count).
    pub fn two_sphere_nodes(
        &self,
        nodes: &[(f64, f64)],
        z0: f64,
        threads: usize,
    ) -> Result<Vec<EncounterOutput>> {
        if self.psi.len() < 2 {
            return Err(HeteroaggError::invalid(
                "psi",
                "two types (alpha, beta) required for a two-sphere map",
            ));
        }
        if threads == 0 {
            return Err(HeteroaggError::invalid("threads", "must be >= 1"));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| HeteroaggError::numerical("thread pool", e.to_string()))?;
        // One node per task: encounter costs differ by 10× (grazing starts run to the strain
        // limit), so work is stolen node by node rather than in large index ranges.
        pool.install(|| {
            nodes
                .par_iter()
                .with_max_len(1)
                .map(|&(x, y)| {
                    let pi = [[0.0, 0.0, 0.0]];
                    let pj = [[x, y, z0]];
                    self.encounter(&EncounterInput {
                        positions_i: &pi,
                        positions_j: &pj,
                        types_i: &[0],
                        types_j: &[1],
                    })
                })
                .collect()
        })
    }
}

/// Cell centres of the SPEC §5 grid: `grid` × `grid` cells covering (0, side)², row-major in y.
pub fn grid_nodes(grid: usize, side: f64) -> Vec<(f64, f64)> {
    let d = side / grid as f64;
    let mut v = Vec::with_capacity(grid * grid);
    for iy in 0..grid {
        for ix in 0..grid {
            v.push(((ix as f64 + 0.5) * d, (iy as f64 + 0.5) * d));
        }
    }
    v
}

/// Aggregation efficiency of a grid (paper eq 10): η = Σ_aggregated y_k ΔA / ((2a)³/3), radii.
pub fn grid_efficiency(nodes: &[(f64, f64)], outcomes: &[Outcome], cell_area: f64) -> f64 {
    let s: f64 = nodes
        .iter()
        .zip(outcomes)
        .filter(|(_, o)| **o == Outcome::Aggregated)
        .map(|((_, y), _)| y * cell_area)
        .sum();
    s / (8.0 / 3.0)
}

impl SdDem {
    /// The model the Monte Carlo needs (`mc::make_model("sd-dem", opts)`): physical parameters
    /// by their `PhysicalParams` names (SI; Table 1 defaults for missing ones), types A = 0
    /// (psi_a) and B = 1 (psi_b), restructuring and strain limit from the options, default
    /// step control otherwise.
    pub fn from_model_options(opts: &crate::mc::ModelOptions) -> Result<Self> {
        let d = ColloidParams::default();
        let g = |k: &str, v: f64| opts.physical(k).unwrap_or(v);
        let colloid = ColloidParams {
            radius: g("radius", d.radius),
            hamaker: g("hamaker", d.hamaker),
            z0: g("z0", d.z0),
            retardation_wavelength: g("retardation_wavelength", d.retardation_wavelength),
            kappa: g("kappa", d.kappa),
            relative_permittivity: g("relative_permittivity", d.relative_permittivity),
            youngs_modulus: g("youngs_modulus", d.youngs_modulus),
            poisson_ratio: g("poisson_ratio", d.poisson_ratio),
        };
        let a = colloid.radius;
        let delta = g("lubrication_cutoff", 0.1e-9);
        let dem = DemOptions {
            tol: g("encounter_tolerance", DemOptions::default().tol),
            restructure_strain: opts.restructure_strain,
            max_strain: opts.max_encounter_strain,
            closure_guard: 1e-9 / a,
            overlap_tolerance: 5e-9 / a,
            gap_floor: delta / a,
            // Same seed, same result on any machine: no wall-clock limit inside an encounter
            // (an 80 + 1 sphere encounter takes minutes); `max_steps` bounds it.
            max_wall_s: f64::INFINITY,
            ..DemOptions::default()
        };
        SdDem::new(
            colloid,
            g("viscosity", 1e-3),
            g("shear_rate", 10.0),
            vec![g("psi_a", 0.04), g("psi_b", -0.04)],
            delta,
            1e-9,
            dem,
        )
    }
}

/// The SD-DEM as the Monte Carlo encounter model (SPEC §4, §6): the engine has placed and
/// rotated both aggregates; outcome and final coordinates come from [`SdDem::encounter`].
impl crate::mc::EncounterModel for SdDem {
    fn name(&self) -> &str {
        "sd-dem"
    }

    fn encounter(&self, input: &crate::mc::EncounterInput) -> Result<crate::mc::EncounterOutput> {
        let plain = crate::mc::EncounterInput {
            deadline: None,
            resume: None,
            ..input.clone()
        };
        match crate::mc::EncounterModel::encounter_resumable(self, &plain)? {
            crate::mc::EncounterEnd::Done(out) => Ok(out),
            crate::mc::EncounterEnd::Suspended(_) => Err(HeteroaggError::Interrupted),
        }
    }

    fn encounter_resumable(
        &self,
        input: &crate::mc::EncounterInput,
    ) -> Result<crate::mc::EncounterEnd> {
        let ti: Vec<usize> = input.types_i.iter().map(|&t| t as usize).collect();
        let tj: Vec<usize> = input.types_j.iter().map(|&t| t as usize).collect();
        let budget = Budget {
            deadline: input.deadline,
            attempts: None,
        };
        let end = SdDem::encounter_resumable(
            self,
            &EncounterInput {
                positions_i: input.positions_i,
                positions_j: input.positions_j,
                types_i: &ti,
                types_j: &tj,
            },
            input.interrupt,
            input.resume,
            &budget,
        )
        .map_err(|e| match e {
            HeteroaggError::Numerical { context, message } => HeteroaggError::numerical(
                format!(
                    "{context} [MC encounter {} of seed {}, offset ({:.6}, {:.6})]",
                    input.encounter_index, input.seed, input.offset[0], input.offset[1]
                ),
                message,
            ),
            other => other,
        })?;
        let out = match end {
            Resumable::Done(out) => out,
            Resumable::Suspended(state) => return Ok(crate::mc::EncounterEnd::Suspended(state)),
        };
        let outcome = match out.outcome {
            Outcome::Aggregated => crate::mc::Outcome::Aggregated,
            Outcome::Missed => crate::mc::Outcome::Missed,
            Outcome::Timeout => crate::mc::Outcome::Timeout,
        };
        let mut positions = out.positions_i;
        positions.extend(out.positions_j);
        Ok(crate::mc::EncounterEnd::Done(crate::mc::EncounterOutput {
            outcome,
            positions,
            steps: out.steps,
            strain: out.strain,
            wall_seconds: out.wall_s,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::EncounterModel;

    fn model(psi: Vec<f64>) -> SdDem {
        SdDem::new(
            ColloidParams::default(),
            1e-3,
            10.0,
            psi,
            0.1e-9,
            1e-9,
            DemOptions::default(),
        )
        .unwrap()
    }

    #[test]
    fn grid_and_eq10() {
        let nodes = grid_nodes(4, 2.4);
        assert_eq!(nodes.len(), 16);
        assert!((nodes[0].0 - 0.3).abs() < 1e-15 && (nodes[5].1 - 0.9).abs() < 1e-15);
        // Every node captured: η = Σ y ΔA / (8/3) = (2.4 · 2.4²/2) / (8/3).
        let all = vec![Outcome::Aggregated; 16];
        let eta = grid_efficiency(&nodes, &all, 0.36);
        assert!((eta - 2.4 * 2.4 * 2.4 / 2.0 / (8.0 / 3.0)).abs() < 1e-12);
    }

    #[test]
    fn placement_follows_spec() {
        let pi = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]];
        let pj = [[5.0, 5.0, 5.0]];
        assert!((outer_radius(&pi) - 2.0).abs() < 1e-15);
        let (a, b) = place_for_encounter(&pi, &pj, 0.5, -0.7);
        assert_eq!(a[0], [1.0, 0.0, 0.0]);
        // z = −sign(y)(5 R_i + R_j) = +(10 + 1).
        assert_eq!(b[0], [0.5, -0.7, 11.0]);
    }

    #[test]
    fn unlike_pair_captured_on_sd_and_as_mc_model() {
        let m = model(vec![0.04, -0.04]);
        let pi = [[0.0; 3]];
        let pj = [[0.3, 0.6, -10.0]];
        let out = m
            .encounter(&EncounterInput {
                positions_i: &pi,
                positions_j: &pj,
                types_i: &[0],
                types_j: &[1],
            })
            .unwrap();
        assert_eq!(out.outcome, Outcome::Aggregated);
        let d = gap(out.positions_i[0], out.positions_j[0]);
        assert!(d < -8e-4 && d > -1.3e-3, "{d}");
        // The same encounter through the Monte Carlo trait.
        let mc = EncounterModel::encounter(
            &m,
            &crate::mc::EncounterInput {
                positions_i: &pi,
                types_i: &[0],
                positions_j: &pj,
                types_j: &[1],
                offset: [0.3, 0.6],
                encounter_index: 0,
                seed: 0,
                interrupt: &Interrupt::new(),
                deadline: None,
                resume: None,
            },
        )
        .unwrap();
        assert_eq!(mc.outcome, crate::mc::Outcome::Aggregated);
        assert_eq!(mc.positions.len(), 2);
        assert_eq!(mc.steps, out.steps);
    }

    /// An A monomer at the origin and a B monomer upstream at offset (0.3, 0.6) a: captured.
    fn unlike_pair() -> EncounterInput<'static> {
        const PI: [Vec3; 1] = [[0.0; 3]];
        const PJ: [Vec3; 1] = [[0.3, 0.6, -10.0]];
        EncounterInput {
            positions_i: &PI,
            positions_j: &PJ,
            types_i: &[0],
            types_j: &[1],
        }
    }

    /// A requested token stops the run before its next step with `Interrupted` (not a
    /// numerical error); a cleared token lets the same encounter run as before.
    #[test]
    fn requested_interrupt_stops_an_encounter() {
        let m = model(vec![0.04, -0.04]);
        let inp = unlike_pair();
        let stop = Interrupt::new();
        stop.request();
        let e = m.encounter_interruptible(&inp, &stop).unwrap_err();
        assert_eq!(e, HeteroaggError::Interrupted);
        stop.clear();
        let a = m.encounter_interruptible(&inp, &stop).unwrap();
        let b = m.encounter(&inp).unwrap();
        assert_eq!(a.outcome, Outcome::Aggregated);
        assert_eq!(
            (a.steps, a.positions_j.clone()),
            (b.steps, b.positions_j.clone())
        );
    }

    /// SD-DEM encounter cut into calls of 25 attempts, each state passed back as encoded
    /// bytes: same outcome, steps and final bits as in one call. A state given to another
    /// input is refused.
    #[test]
    fn suspended_encounter_resumes_bit_for_bit() {
        let m = model(vec![0.04, -0.04]);
        let inp = unlike_pair();
        let whole = m.encounter(&inp).unwrap();
        let budget = Budget {
            attempts: Some(25),
            ..Default::default()
        };
        let stop = Interrupt::new();
        let mut state: Option<Vec<u8>> = None;
        let mut calls = 0;
        let cut = loop {
            calls += 1;
            match m
                .encounter_resumable(&inp, &stop, state.as_deref(), &budget)
                .unwrap()
            {
                Resumable::Done(out) => break out,
                Resumable::Suspended(s) => state = Some(s),
            }
        };
        assert!(calls >= 3, "{calls} calls for {} steps", whole.steps);
        assert_eq!(cut.outcome, whole.outcome);
        assert_eq!((cut.steps, cut.rejected), (whole.steps, whole.rejected));
        assert_eq!(cut.strain.to_bits(), whole.strain.to_bits());
        assert_eq!(cut.positions_i, whole.positions_i);
        assert_eq!(cut.positions_j, whole.positions_j);

        let Resumable::Suspended(s) = m.encounter_resumable(&inp, &stop, None, &budget).unwrap()
        else {
            panic!("not suspended");
        };
        let other_j = [[0.3, 0.61, -10.0]];
        let other = EncounterInput {
            positions_j: &other_j,
            ..inp
        };
        let err = m
            .encounter_resumable(&other, &stop, Some(&s), &budget)
            .unwrap_err();
        assert!(
            err.to_string().contains("different encounter input"),
            "{err}"
        );
        let mut flipped = s.clone();
        let k = flipped.len() / 2;
        flipped[k] ^= 1;
        assert!(m
            .encounter_resumable(&inp, &stop, Some(&flipped), &budget)
            .is_err());
    }

    #[test]
    fn from_model_options_reads_physical_names() {
        let mut o = crate::mc::ModelOptions::default();
        o.physical.push(("psi_a".into(), 0.03));
        o.physical.retain(|(k, _)| k != "shear_rate");
        o.physical.push(("shear_rate".into(), 50.0));
        o.restructure_strain = 4.0;
        let m = SdDem::from_model_options(&o).unwrap();
        assert_eq!(m.psi, vec![0.03, -0.04]);
        assert_eq!(m.shear_rate, 50.0);
        assert_eq!(m.dem.restructure_strain, 4.0);
        assert!((m.dem.gap_floor - 2e-4).abs() < 1e-15);
        assert_eq!(m.dem.tol, DemOptions::default().tol);
        o.physical.push(("encounter_tolerance".into(), 4e-4));
        assert_eq!(SdDem::from_model_options(&o).unwrap().dem.tol, 4e-4);
        // No machine-dependent wall-clock limit inside a Monte Carlo encounter.
        assert_eq!(m.dem.max_wall_s, f64::INFINITY);
        assert!(m.dem.validate().is_ok());
        assert_eq!(crate::mc::EncounterModel::name(&m), "sd-dem");
    }

    #[test]
    fn bad_input_names_the_encounter() {
        let m = model(vec![0.04, -0.04]);
        let e = m
            .encounter(&EncounterInput {
                positions_i: &[[0.0; 3]],
                positions_j: &[[0.0, 1.0, -1.0]],
                types_i: &[0],
                types_j: &[1],
            })
            .unwrap_err();
        let s = e.to_string();
        assert!(
            s.contains("overlapping start") && s.contains("encounter (n_i = 1"),
            "{s}"
        );
        let e = m
            .encounter(&EncounterInput {
                positions_i: &[[0.0; 3]],
                positions_j: &[[f64::NAN, 1.0, -10.0]],
                types_i: &[0],
                types_j: &[1],
            })
            .unwrap_err();
        assert!(matches!(e, HeteroaggError::InvalidInput { .. }));
        assert!(m.two_sphere_nodes(&[(0.5, 0.5)], -10.0, 0).is_err());
    }
}
