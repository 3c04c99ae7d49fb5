//! Adaptive first-order integrator of the DEM, dx/dt = U(x) (SPEC §4).
//!
//! Units: lengths in radii a, time in 1/γ̇ (strain), forces in μ a² γ̇ (solver units, isolated
//! sphere U = F/(6π)). The mobility and the pair forces enter through the traits [`Mobility`] and
//! [`PairForce`], so the step logic is independent of the hydrodynamic model.
//!
//! Default: linearly implicit (Rosenbrock–Euler / W-method) step with the hydrodynamics frozen at
//! the start of the step and the colloidal/contact forces linearised, F(x + Δx) ≈ F(x) + J Δx,
//! Δx = Δt (u∞(xₙ) + V):
//!
//!   (R_FU + K) V = F(xₙ) − K u∞,rel + R_FE E∞,   K = −Δt J  (pair blocks),
//!
//! with the stiffening normal part of the pair Jacobian only, K = Δt max(−F'(h), 0) e eᵀ (the
//! softening and rotation parts of J are left explicit, which keeps R_FU + K SPD — a W-method
//! with an approximate Jacobian stays first order). The explicit option is forward Euler (the paper's).
//! Step control: (a) no pair closes more than `closure_fraction` of (max(h, 0) + closure_guard)
//! in a step (no tunnelling through the barrier or into overlap); (b) Δt ≤ `max_step`;
//! (c) local error by step doubling (one step of Δt against two of Δt/2, hydrodynamics
//! re-assembled at the midpoint): ‖x_Δt − x_Δt/2,Δt/2‖∞ ≤ `tol` and, for every pair not in
//! contact, the gap error ≤ `rtol`·(max(h,0) + `gap_floor`); the result is the locally
//! extrapolated 2 x_Δt/2,Δt/2 − x_Δt (second order), unless `extrapolate` is off.

use crate::interrupt::Interrupt;
use std::time::Instant;

/// Length (strain) of the final relaxation step of implicit runs.
pub const POLISH_STEP: f64 = 1e-4;

/// A 3-vector.
pub type Vec3 = [f64; 3];

/// 3×3 translational stiffness block of a pair (p, q): adds `k` to the (p,p) and (q,q) and `−k`
/// to the (p,q) and (q,p) translational blocks of R_FU (same convention as the hydro solver).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairBlock {
    pub p: usize,
    pub q: usize,
    pub k: [[f64; 3]; 3],
}

/// Hydrodynamic mobility problem at frozen configuration, simple shear u∞ = y e_z (γ̇ = 1).
pub trait Mobility: Sync {
    /// Whatever must be computed once per configuration (e.g. the grand resistance matrix).
    type Assembled;
    fn assemble(&self, positions: &[Vec3]) -> Result<Self::Assembled, String>;
    /// Absolute velocities U with (R_FU + K)(U − u∞(x)) = F + R_FE E∞ (zero torques), x the
    /// assembled configuration.
    fn solve(
        &self,
        assembled: &Self::Assembled,
        forces: &[Vec3],
        stiffness: &[PairBlock],
    ) -> Result<Vec<Vec3>, String>;
}

/// Central pair force in internal units.
pub trait PairForce: Sync {
    /// Normal force (> 0 repulsive) and dF/dh at surface gap h (radii) for particle types ti, tj.
    fn force(&self, h: f64, ti: usize, tj: usize) -> (f64, f64);
    /// Gap (radii) beyond which the force is dropped.
    fn range(&self, ti: usize, tj: usize) -> f64;
}

/// Time integrator of the DEM.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Linearly implicit Euler in the colloidal forces (default).
    Implicit,
    /// Explicit Euler with the same step control (the paper's method, stability-bound).
    Explicit,
}

/// Step control and end conditions of one encounter (internal units: radii, strain).
#[derive(Clone, Debug, PartialEq)]
pub struct DemOptions {
    pub integrator: Integrator,
    /// Local error tolerance per step (radii), step doubling.
    pub tol: f64,
    /// Relative tolerance on the gap of every pair not in contact: the gap error of a step must
    /// stay below rtol · (max(h, 0) + gap_floor).
    pub rtol: f64,
    /// Gap floor of the relative criterion (radii), e.g. the lubrication cutoff δ/a.
    pub gap_floor: f64,
    /// Use the locally extrapolated (second-order) result 2 x_{h/2,h/2} − x_h.
    pub extrapolate: bool,
    /// Largest step (strain γ̇Δt).
    pub max_step: f64,
    /// First step (strain).
    pub initial_step: f64,
    /// Step floor (strain): a step below it is a numerical failure.
    pub min_step: f64,
    /// Largest fraction of (max(h,0) + closure_guard) a pair may close in one step.
    pub closure_fraction: f64,
    /// Guard length of the closure rule (radii), lets a closing pair reach contact.
    pub closure_guard: f64,
    /// Largest admissible overlap −h (radii) before the run is declared failed.
    pub overlap_tolerance: f64,
    /// Contact when the gap h ≤ contact_gap (radii) (SPEC §3).
    pub contact_gap: f64,
    /// Strain integrated after the first contact (SPEC §4, default 10).
    pub restructure_strain: f64,
    /// Strain limit of an encounter without contact: timeout (SPEC §4, default 500).
    pub max_strain: f64,
    /// Hard limit on attempted steps (never hangs).
    pub max_steps: u64,
    /// Wall-clock limit per encounter (s); `f64::INFINITY` for none. A finite limit makes the
    /// outcome depend on the machine's speed, so the Monte Carlo uses none (its guard is the
    /// deterministic `max_steps`).
    pub max_wall_s: f64,
    /// Stop token, polled before every attempted step.
    pub interrupt: Interrupt,
}

impl Default for DemOptions {
    fn default() -> Self {
        Self {
            integrator: Integrator::Implicit,
            tol: 1e-4,
            rtol: 0.02,
            gap_floor: 2e-4, // δ = 0.1 nm at a = 500 nm
            extrapolate: true,
            max_step: 0.1,
            initial_step: 1e-3,
            min_step: 1e-13,
            closure_fraction: 0.2,
            closure_guard: 2e-3,     // 1 nm at a = 500 nm
            overlap_tolerance: 1e-2, // 5 nm at a = 500 nm
            contact_gap: 0.0,
            restructure_strain: 10.0,
            max_strain: 500.0,
            max_steps: 5_000_000,
            max_wall_s: 120.0,
            interrupt: Interrupt::new(),
        }
    }
}

impl DemOptions {
    /// Check the options; `Err((field, message))`.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let pos = |name: &'static str, v: f64| -> Result<(), (&'static str, String)> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((name, format!("must be finite and > 0, got {v}")))
            }
        };
        pos("tol", self.tol)?;
        pos("rtol", self.rtol)?;
        pos("gap_floor", self.gap_floor)?;
        pos("max_step", self.max_step)?;
        pos("initial_step", self.initial_step)?;
        pos("min_step", self.min_step)?;
        pos("closure_guard", self.closure_guard)?;
        pos("overlap_tolerance", self.overlap_tolerance)?;
        pos("max_strain", self.max_strain)?;
        if self.max_wall_s.is_nan() || self.max_wall_s <= 0.0 {
            return Err((
                "max_wall_s",
                format!(
                    "must be > 0 (infinity for no limit), got {}",
                    self.max_wall_s
                ),
            ));
        }
        if !(self.closure_fraction > 0.0 && self.closure_fraction < 1.0) {
            return Err((
                "closure_fraction",
                format!("must lie in (0, 1), got {}", self.closure_fraction),
            ));
        }
        if !(self.restructure_strain.is_finite() && self.restructure_strain >= 0.0) {
            return Err((
                "restructure_strain",
                format!("must be finite and >= 0, got {}", self.restructure_strain),
            ));
        }
        if !self.contact_gap.is_finite() || self.contact_gap <= -self.overlap_tolerance {
            return Err((
                "contact_gap",
                format!(
                    "must be finite and > -overlap_tolerance, got {}",
                    self.contact_gap
                ),
            ));
        }
        if self.max_steps == 0 {
            return Err(("max_steps", "must be >= 1".into()));
        }
        Ok(())
    }
}

/// How an encounter ended (SPEC §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Aggregated,
    Missed,
    Timeout,
}

impl Outcome {
    pub fn as_str(&self) -> &'static str {
        match self {
            Outcome::Aggregated => "aggregated",
            Outcome::Missed => "missed",
            Outcome::Timeout => "timeout",
        }
    }
}

/// Result of [`run`].
#[derive(Clone, Debug)]
pub struct RunResult {
    pub outcome: Outcome,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected step attempts.
    pub rejected: u64,
    /// Rejections by cause: closure rule, error estimate, other (solver, NaN, overlap).
    pub rejected_closure: u64,
    pub rejected_error: u64,
    /// Strain γ̇t at the end.
    pub strain: f64,
    /// Strain of the first contact between the two clusters.
    pub contact_strain: Option<f64>,
    /// Smallest gap between the clusters over the run (radii).
    pub min_gap: f64,
    /// Smallest and largest accepted step (strain).
    pub min_dt: f64,
    pub max_dt: f64,
    pub wall_s: f64,
    /// Final positions (radii), cluster i first.
    pub positions: Vec<Vec3>,
}

#[inline]
fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
fn norm(a: Vec3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Pair forces on every particle and (if `dt` is given) the stiffness blocks K = −Δt J₊ with the
/// matching shear correction −K u∞,rel added to the forces (u∞ = y e_z).
fn forces_and_stiffness<F: PairForce>(
    model: &F,
    x: &[Vec3],
    types: &[usize],
    dt: Option<f64>,
) -> (Vec<Vec3>, Vec<PairBlock>) {
    let n = x.len();
    let mut f = vec![[0.0; 3]; n];
    let mut blocks = Vec::new();
    for p in 0..n {
        for q in (p + 1)..n {
            let d = sub(x[p], x[q]);
            let r = norm(d);
            let h = r - 2.0;
            if h >= model.range(types[p], types[q]) || r == 0.0 {
                continue;
            }
            let (fh, dfdh) = model.force(h, types[p], types[q]);
            let e = [d[0] / r, d[1] / r, d[2] / r];
            for c in 0..3 {
                f[p][c] += fh * e[c];
                f[q][c] -= fh * e[c];
            }
            if let Some(dt) = dt {
                // ∂F_p/∂x_p = F'(h) e eᵀ + (F/r)(I − e eᵀ). Only the stiffening part of the
                // normal term is kept: the rotation term (F/r)(I − e eᵀ) is not stiff (a central
                // force has no tangential component, and the normal block absorbs a residual
                // bond force each step), and a bond's residual force must not damp its rotation.
                let kn = (-dt * dfdh).max(0.0);
                if kn == 0.0 {
                    continue;
                }
                let mut k = [[0.0; 3]; 3];
                for (a, row) in k.iter_mut().enumerate() {
                    for (b, kab) in row.iter_mut().enumerate() {
                        *kab = kn * e[a] * e[b];
                    }
                }
                // Advection of the pair by u∞ during the step: force −K (u∞_p − u∞_q) on p.
                let du = x[p][1] - x[q][1]; // u∞_p − u∞_q = Δy e_z
                for a in 0..3 {
                    let c = k[a][2] * du;
                    f[p][a] -= c;
                    f[q][a] += c;
                }
                blocks.push(PairBlock { p, q, k });
            }
        }
    }
    (f, blocks)
}

/// One Euler step of size dt from x with the hydrodynamics assembled at x.
fn euler_step<M: Mobility, F: PairForce>(
    mob: &M,
    asm: &M::Assembled,
    model: &F,
    x: &[Vec3],
    types: &[usize],
    dt: f64,
    integrator: Integrator,
) -> Result<Vec<Vec3>, String> {
    let implicit = integrator == Integrator::Implicit;
    let (f, blocks) = forces_and_stiffness(model, x, types, implicit.then_some(dt));
    let u = mob.solve(asm, &f, &blocks)?;
    let mut out = Vec::with_capacity(x.len());
    for (xp, up) in x.iter().zip(u.iter()) {
        let y = [xp[0] + dt * up[0], xp[1] + dt * up[1], xp[2] + dt * up[2]];
        if !(y[0].is_finite() && y[1].is_finite() && y[2].is_finite()) {
            return Err("non-finite position after a step".into());
        }
        out.push(y);
    }
    Ok(out)
}

/// Largest ratio closure / allowed closure over all pairs for the move x0 → x1 (≤ 1 is fine).
fn closure_ratio(x0: &[Vec3], x1: &[Vec3], frac: f64, guard: f64) -> f64 {
    let n = x0.len();
    let mut worst: f64 = 0.0;
    for p in 0..n {
        for q in (p + 1)..n {
            let h0 = norm(sub(x0[p], x0[q])) - 2.0;
            let h1 = norm(sub(x1[p], x1[q])) - 2.0;
            let closure = h0 - h1;
            if closure > 0.0 {
                worst = worst.max(closure / (frac * (h0.max(0.0) + guard)));
            }
        }
    }
    worst
}

/// Normalised local error (accept if ≤ 1) of the step x → x_h against x → x_{h/2,h/2}:
/// max of ‖x_h − x_{h/2,h/2}‖∞ / tol and, for every pair not in contact, the error of its gap
/// |e·(δ_p − δ_q)| / (rtol (max(h, 0) + gap_floor)) — near contact the gap itself must be
/// resolved, an absolute tolerance alone would let the lubrication layer be skipped.
fn error_norm(x0: &[Vec3], full: &[Vec3], half: &[Vec3], opts: &DemOptions) -> f64 {
    let n = x0.len();
    let d: Vec<Vec3> = full.iter().zip(half).map(|(a, b)| sub(*a, *b)).collect();
    let mut err: f64 = 0.0;
    for dp in &d {
        for c in dp {
            err = err.max(c.abs() / opts.tol);
        }
    }
    for p in 0..n {
        for q in (p + 1)..n {
            let r = sub(half[p], half[q]);
            let rn = norm(r);
            let h = (rn - 2.0).min(norm(sub(x0[p], x0[q])) - 2.0);
            if h <= opts.contact_gap {
                continue;
            }
            let scale = opts.rtol * (h.max(0.0) + opts.gap_floor);
            if scale >= opts.tol {
                continue; // the absolute tolerance is the tighter one
            }
            let e = sub(d[p], d[q]);
            let eh = (e[0] * r[0] + e[1] * r[1] + e[2] * r[2]) / rn;
            err = err.max(eh.abs() / scale);
        }
    }
    err
}

/// Smallest gap over all pairs with particles from different clusters (first `n_i` are cluster i)
/// and smallest gap over all pairs.
fn min_gaps(x: &[Vec3], n_i: usize) -> (f64, f64) {
    let mut inter = f64::INFINITY;
    let mut all = f64::INFINITY;
    for p in 0..x.len() {
        for q in (p + 1)..x.len() {
            let h = norm(sub(x[p], x[q])) - 2.0;
            all = all.min(h);
            if p < n_i && q >= n_i {
                inter = inter.min(h);
            }
        }
    }
    (inter, all)
}

fn com_z(x: &[Vec3]) -> f64 {
    x.iter().map(|p| p[2]).sum::<f64>() / x.len() as f64
}

/// The complete state of a run between two attempted steps: continuing from it with
/// [`run_resumable`] gives bit for bit the result of the uninterrupted run (the assembled
/// hydrodynamics are a pure function of `positions` and are rebuilt).
#[derive(Clone, Debug, PartialEq)]
pub struct RunState {
    /// Positions (radii), cluster i first.
    pub positions: Vec<Vec3>,
    /// Strain integrated so far.
    pub strain: f64,
    /// Next trial step (strain).
    pub dt: f64,
    pub steps: u64,
    pub attempts: u64,
    pub rejected: u64,
    pub rejected_closure: u64,
    pub rejected_error: u64,
    pub contact_strain: Option<f64>,
    pub min_dt: f64,
    pub max_dt: f64,
    pub min_gap: f64,
    /// Wall time spent before the suspension (s, informative).
    pub wall_s: f64,
}

/// How far one call of [`run_resumable`] may go before it suspends the run. Either limit is
/// honoured only after at least one attempted step of the call, so every call makes progress.
#[derive(Clone, Copy, Debug, Default)]
pub struct Budget {
    /// Suspend once this instant has passed (a session's wall-clock limit).
    pub deadline: Option<Instant>,
    /// Suspend after this many attempted steps of the call.
    pub attempts: Option<u64>,
}

/// End of one call of [`run_resumable`].
#[derive(Clone, Debug)]
pub enum RunEnd {
    Finished(RunResult),
    /// Stopped between two attempts (budget used up, or the interrupt token was requested);
    /// continue with `run_resumable(.., RunStart::Resume(state), ..)`.
    Suspended(RunState),
}

/// Where a run starts: fresh positions (cluster i first), or a suspended state.
#[derive(Clone, Debug)]
pub enum RunStart {
    Fresh(Vec<Vec3>),
    Resume(RunState),
}

#[allow(clippy::too_many_arguments)]
/// Integrate one encounter. `positions`: cluster i (first `n_i`) then cluster j, radii.
/// Missed when `direction`·(z_cm,j − z_cm,i) ≥ `z_end` without contact (SPEC §4). Errors are
/// plain messages; the caller adds the encounter's identity. A requested interrupt is an error
/// here; [`run_resumable`] suspends instead.
pub fn run<M: Mobility, F: PairForce>(
    mob: &M,
    model: &F,
    positions: Vec<Vec3>,
    types: &[usize],
    n_i: usize,
    z_end: f64,
    direction: f64,
    opts: &DemOptions,
) -> Result<RunResult, String> {
    let start = RunStart::Fresh(positions);
    let budget = Budget::default();
    match run_resumable(
        mob, model, start, types, n_i, z_end, direction, opts, &budget,
    )? {
        RunEnd::Finished(r) => Ok(r),
        RunEnd::Suspended(s) => Err(format!(
            "interrupted at strain {:.6} after {} steps",
            s.strain, s.steps
        )),
    }
}

#[allow(clippy::too_many_arguments)]
/// [`run`] that can stop between two attempted steps and continue later: it suspends when the
/// interrupt token is requested or the `budget` is used up, and returns the state. Resuming
/// from it reproduces the uninterrupted run exactly (same steps, same bits).
pub fn run_resumable<M: Mobility, F: PairForce>(
    mob: &M,
    model: &F,
    start_from: RunStart,
    types: &[usize],
    n_i: usize,
    z_end: f64,
    direction: f64,
    opts: &DemOptions,
    budget: &Budget,
) -> Result<RunEnd, String> {
    let start = Instant::now();
    let fresh = matches!(start_from, RunStart::Fresh(_));
    let st = match start_from {
        RunStart::Fresh(positions) => RunState {
            positions,
            strain: 0.0,
            dt: opts.initial_step.min(opts.max_step),
            steps: 0,
            attempts: 0,
            rejected: 0,
            rejected_closure: 0,
            rejected_error: 0,
            contact_strain: None,
            min_dt: f64::INFINITY,
            max_dt: 0.0,
            min_gap: f64::INFINITY,
            wall_s: 0.0,
        },
        RunStart::Resume(s) => s,
    };
    let n = st.positions.len();
    if n_i == 0 || n_i >= n || types.len() != n {
        return Err("need two non-empty clusters and one type per particle".into());
    }
    if !(st.dt > 0.0
        && st.strain.is_finite()
        && st.positions.iter().flatten().all(|v| v.is_finite()))
    {
        return Err("corrupt suspended state (non-finite positions, strain or step)".into());
    }
    let wall_before = st.wall_s;
    let mut x = st.positions;
    let mut t = st.strain;
    let mut dt = st.dt;
    let mut steps = st.steps;
    let mut attempts = st.attempts;
    let mut rejected = st.rejected;
    let (mut rej_c, mut rej_e) = (st.rejected_closure, st.rejected_error);
    let mut contact_strain = st.contact_strain;
    let (mut min_dt, mut max_dt) = (st.min_dt, st.max_dt);
    let mut asm = if fresh { Some(mob.assemble(&x)?) } else { None };
    let mut last_err;
    let mut min_gap = st.min_gap;
    let attempts_at_call = attempts;
    // Implicit runs end with one short step: it relaxes the residual bond stretch that a long
    // step leaves (a rotating bond is stretched by ~ r (ωΔt)²/8 after two half steps), so the
    // returned structures sit at the force balance. Strain targets account for it.
    let polish = match opts.integrator {
        Integrator::Implicit => POLISH_STEP.min(0.5 * opts.max_step),
        Integrator::Explicit => 0.0,
    };

    let outcome = loop {
        // End conditions at the current state.
        let (inter, _) = min_gaps(&x, n_i);
        min_gap = min_gap.min(inter);
        if contact_strain.is_none() && inter <= opts.contact_gap {
            contact_strain = Some(t);
        }
        let t_end = match contact_strain {
            Some(tc) => {
                let te = tc + (opts.restructure_strain - polish).max(0.0);
                if t >= te - 1e-12 {
                    break Outcome::Aggregated;
                }
                te
            }
            None => {
                let rel = direction * (com_z(&x[n_i..]) - com_z(&x[..n_i]));
                if rel >= z_end {
                    break Outcome::Missed;
                }
                let te = opts.max_strain - polish;
                if t >= te - 1e-12 {
                    break Outcome::Timeout;
                }
                te
            }
        };
        let used = attempts - attempts_at_call;
        let out_of_budget = used > 0
            && (budget.attempts.is_some_and(|b| used >= b)
                || budget.deadline.is_some_and(|d| Instant::now() >= d));
        if opts.interrupt.is_requested() || out_of_budget {
            return Ok(RunEnd::Suspended(RunState {
                positions: x,
                strain: t,
                dt,
                steps,
                attempts,
                rejected,
                rejected_closure: rej_c,
                rejected_error: rej_e,
                contact_strain,
                min_dt,
                max_dt,
                min_gap,
                wall_s: wall_before + start.elapsed().as_secs_f64(),
            }));
        }
        let elapsed = start.elapsed().as_secs_f64();
        if elapsed > opts.max_wall_s {
            return Err(format!(
                "wall-clock limit {} s exceeded at strain {t:.6} after {steps} steps",
                opts.max_wall_s
            ));
        }
        if attempts >= opts.max_steps {
            return Err(format!(
                "step limit {} exceeded at strain {t:.6} (step {dt:.3e})",
                opts.max_steps
            ));
        }
        attempts += 1;
        dt = dt.min(opts.max_step);
        let h = dt.min(t_end - t);
        let a0 = match asm.take() {
            Some(a) => a,
            None => mob.assemble(&x)?,
        };
        // Attempt: two half steps and one full step.
        let trial = (|| -> Result<(Vec<Vec3>, f64, Option<f64>, f64), String> {
            let half1 = euler_step(mob, &a0, model, &x, types, 0.5 * h, opts.integrator)?;
            let c1 = closure_ratio(&x, &half1, opts.closure_fraction, opts.closure_guard);
            if c1 > 1.0 {
                return Ok((half1, f64::INFINITY, Some(c1), c1));
            }
            let full = euler_step(mob, &a0, model, &x, types, h, opts.integrator)?;
            let a_mid = mob.assemble(&half1)?;
            let half2 = euler_step(mob, &a_mid, model, &half1, types, 0.5 * h, opts.integrator)?;
            let err = error_norm(&x, &full, &half2, opts);
            // Local extrapolation: 2·x_{h/2,h/2} − x_h is second order (the linearly implicit
            // Euler map has an error expansion in powers of Δt for any fixed W).
            let xn: Vec<Vec3> = if opts.extrapolate {
                half2
                    .iter()
                    .zip(full.iter())
                    .map(|(a, b)| [2.0 * a[0] - b[0], 2.0 * a[1] - b[1], 2.0 * a[2] - b[2]])
                    .collect()
            } else {
                half2
            };
            let c2 = closure_ratio(&x, &xn, opts.closure_fraction, opts.closure_guard);
            if c2 > 1.0 {
                return Ok((xn, f64::INFINITY, Some(c2), c2));
            }
            Ok((xn, err, None, c1.max(c2)))
        })();
        let factor = match trial {
            Err(e) => {
                last_err = e;
                0.25
            }
            Ok((xn, err, closure, cmax)) => {
                if let Some(c) = closure {
                    last_err = format!("closure rule violated by a factor {c:.3}");
                    rej_c += 1;
                    (0.5 / c).clamp(0.05, 0.5)
                } else if err > 1.0 {
                    last_err = format!("error estimate {err:.3e} × tolerance");
                    rej_e += 1;
                    (0.9 / err.sqrt()).clamp(0.1, 0.5)
                } else {
                    let (_, all) = min_gaps(&xn, n_i);
                    if all < -opts.overlap_tolerance {
                        last_err = format!(
                            "overlap {:.3e} a beyond tolerance {:.3e} a",
                            -all, opts.overlap_tolerance
                        );
                        0.25
                    } else {
                        // Accept.
                        x = xn;
                        t += h;
                        steps += 1;
                        min_dt = min_dt.min(h);
                        max_dt = max_dt.max(h);
                        let mut grow = if err > 0.0 {
                            (0.9 / err.sqrt()).clamp(0.2, 2.0)
                        } else {
                            2.0
                        };
                        // Closure of a half step scales ~linearly with the step: do not grow
                        // into a certain closure rejection.
                        if cmax > 0.0 {
                            grow = grow.min((0.8 / cmax).max(0.2));
                        }
                        // A step shortened to hit t_end does not shrink the next one.
                        dt = dt.max(h) * grow;
                        continue;
                    }
                }
            }
        };
        rejected += 1;
        asm = Some(a0);
        dt = h * factor;
        if dt < opts.min_step {
            return Err(format!(
                "step collapsed below {:.1e} at strain {t:.6} (min gap {:.4e} a): {last_err}",
                opts.min_step, inter
            ));
        }
    };
    if polish > 0.0 {
        let a0 = match asm.take() {
            Some(a) => a,
            None => mob.assemble(&x)?,
        };
        let xn = euler_step(mob, &a0, model, &x, types, polish, opts.integrator)
            .map_err(|e| format!("final step at strain {t:.6}: {e}"))?;
        let (inter, all) = min_gaps(&xn, n_i);
        if all < -opts.overlap_tolerance {
            return Err(format!(
                "final step at strain {t:.6}: overlap {:.3e} a beyond tolerance",
                -all
            ));
        }
        min_gap = min_gap.min(inter);
        x = xn;
        t += polish;
        steps += 1;
    }
    Ok(RunEnd::Finished(RunResult {
        outcome,
        steps,
        rejected,
        rejected_closure: rej_c,
        rejected_error: rej_e,
        strain: t,
        contact_strain,
        min_gap,
        min_dt: if steps > 0 { min_dt } else { 0.0 },
        max_dt,
        wall_s: wall_before + start.elapsed().as_secs_f64(),
        positions: x,
    }))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Free-draining stand-in mobility for tests only: (6π I + K) V = F, U = u∞ + V.
    pub(crate) struct FreeDraining;

    impl Mobility for FreeDraining {
        type Assembled = Vec<Vec3>;
        fn assemble(&self, positions: &[Vec3]) -> Result<Vec<Vec3>, String> {
            Ok(positions.to_vec())
        }
        fn solve(&self, x: &Vec<Vec3>, f: &[Vec3], k: &[PairBlock]) -> Result<Vec<Vec3>, String> {
            let n = 3 * x.len();
            let mut a = vec![vec![0.0; n]; n];
            let mut b = vec![0.0; n];
            for i in 0..n {
                a[i][i] = 6.0 * std::f64::consts::PI;
                b[i] = f[i / 3][i % 3];
            }
            for blk in k {
                for r in 0..3 {
                    for c in 0..3 {
                        a[3 * blk.p + r][3 * blk.p + c] += blk.k[r][c];
                        a[3 * blk.q + r][3 * blk.q + c] += blk.k[r][c];
                        a[3 * blk.p + r][3 * blk.q + c] -= blk.k[r][c];
                        a[3 * blk.q + r][3 * blk.p + c] -= blk.k[r][c];
                    }
                }
            }
            // Gaussian elimination with partial pivoting.
            for col in 0..n {
                let piv = (col..n)
                    .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
                    .unwrap();
                a.swap(col, piv);
                b.swap(col, piv);
                let pivot_row = a[col].clone();
                for row in (col + 1)..n {
                    let m = a[row][col] / pivot_row[col];
                    for (x, p) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                        *x -= m * p;
                    }
                    b[row] -= m * b[col];
                }
            }
            let mut v = vec![0.0; n];
            for row in (0..n).rev() {
                let s: f64 = ((row + 1)..n).map(|c| a[row][c] * v[c]).sum();
                v[row] = (b[row] - s) / a[row][row];
            }
            Ok((0..x.len())
                .map(|p| [v[3 * p], v[3 * p + 1], v[3 * p + 2] + x[p][1]])
                .collect())
        }
    }

    /// Adhesive test force: −A/(h + z)² outside contact, plus c(−h)^{3/2} in overlap with the
    /// attraction held at its h = 0 value (the shape of SPEC §3 with stiff made-up constants).
    pub(crate) struct Sticky {
        pub a: f64,
        pub z: f64,
        pub c: f64,
    }

    impl PairForce for Sticky {
        fn force(&self, h: f64, _: usize, _: usize) -> (f64, f64) {
            if h >= 0.0 {
                let s = h + self.z;
                (-self.a / (s * s), 2.0 * self.a / (s * s * s))
            } else {
                let d = -h;
                (
                    -self.a / (self.z * self.z) + self.c * d.powf(1.5),
                    -1.5 * self.c * d.sqrt(),
                )
            }
        }
        fn range(&self, _: usize, _: usize) -> f64 {
            0.5
        }
    }

    struct NoForce;
    impl PairForce for NoForce {
        fn force(&self, _: f64, _: usize, _: usize) -> (f64, f64) {
            (0.0, 0.0)
        }
        fn range(&self, _: usize, _: usize) -> f64 {
            0.0
        }
    }

    fn stiff() -> Sticky {
        // Contact attraction 1e6, overlap stiffness ~1e10 (internal units): bond relaxation
        // time ~1e-9 strain, far below any step the integrator should take.
        Sticky {
            a: 1e6 * 3e-4 * 3e-4,
            z: 3e-4,
            c: 1e6 / (1e-3f64).powf(1.5),
        }
    }

    #[test]
    fn free_pair_is_advected_and_missed() {
        let opts = DemOptions::default();
        let y = 2.5;
        let r = run(
            &FreeDraining,
            &NoForce,
            vec![[0.0; 3], [0.3, y, -10.0]],
            &[0, 0],
            1,
            10.0,
            1.0,
            &opts,
        )
        .unwrap();
        assert_eq!(r.outcome, Outcome::Missed);
        // z_rel = −10 + y t reaches 10 at t = 8; the end is detected within one max step.
        assert!(r.strain >= 8.0 - 1e-9 && r.strain <= 8.0 + opts.max_step + 1e-9);
        assert!((r.positions[1][0] - 0.3).abs() < 1e-12);
        assert!(r.contact_strain.is_none());
    }

    #[test]
    fn no_relative_motion_times_out() {
        let opts = DemOptions {
            max_strain: 3.0,
            ..Default::default()
        };
        let r = run(
            &FreeDraining,
            &NoForce,
            vec![[0.0; 3], [3.0, 0.0, 0.0]],
            &[0, 0],
            1,
            6.0,
            1.0,
            &opts,
        )
        .unwrap();
        assert_eq!(r.outcome, Outcome::Timeout);
        assert!((r.strain - 3.0).abs() < 1e-9);
    }

    #[test]
    fn stiff_capture_reaches_equilibrium_overlap_with_few_steps() {
        let f = stiff();
        let opts = DemOptions::default();
        // Head-on along the flow: x offset 0, y small, the pair touches.
        let r = run(
            &FreeDraining,
            &f,
            vec![[0.0; 3], [0.0, 0.5, -10.0]],
            &[0, 0],
            1,
            10.0,
            1.0,
            &opts,
        )
        .unwrap();
        assert_eq!(r.outcome, Outcome::Aggregated);
        let tc = r.contact_strain.unwrap();
        assert!((r.strain - tc - opts.restructure_strain).abs() < 1e-9);
        // Equilibrium overlap: c d^{3/2} = A/z² → d = 1e-3.
        let h = norm(sub(r.positions[0], r.positions[1])) - 2.0;
        let dev = h + 1e-3;
        assert!(dev.abs() < 1e-4, "overlap {h}");
        // Free-draining doublet in shear rotates freely; the steps are set by accuracy
        // (rotation at ~γ̇/2 with tol 1e-4), not by the ~1e-9 bond relaxation time.
        // (The snap into contact itself is fast without lubrication and takes short steps.)
        assert!(r.steps < 5000, "steps {}", r.steps);
    }

    #[test]
    fn suspended_runs_resume_bit_for_bit() {
        // Capture with contact and rejected steps, cut into calls of 7 attempts each, against
        // the uninterrupted run: every state field must carry over exactly.
        let f = stiff();
        let opts = DemOptions::default();
        let x0 = vec![[0.0; 3], [0.0, 0.5, -10.0]];
        let whole = run(&FreeDraining, &f, x0.clone(), &[0, 0], 1, 10.0, 1.0, &opts).unwrap();
        let budget = Budget {
            attempts: Some(7),
            ..Default::default()
        };
        let mut start = RunStart::Fresh(x0);
        let mut calls = 0;
        let cut = loop {
            calls += 1;
            match run_resumable(
                &FreeDraining,
                &f,
                start,
                &[0, 0],
                1,
                10.0,
                1.0,
                &opts,
                &budget,
            )
            .unwrap()
            {
                RunEnd::Finished(r) => break r,
                RunEnd::Suspended(s) => {
                    assert_eq!(s.attempts % 7, 0);
                    start = RunStart::Resume(s);
                }
            }
        };
        assert!(calls > 3, "only {calls} calls");
        assert!(whole.rejected > 0, "the case should include rejected steps");
        assert_eq!(cut.outcome, whole.outcome);
        assert_eq!(cut.positions, whole.positions);
        assert_eq!(cut.strain.to_bits(), whole.strain.to_bits());
        assert_eq!(cut.contact_strain, whole.contact_strain);
        assert_eq!(
            (
                cut.steps,
                cut.rejected,
                cut.rejected_closure,
                cut.rejected_error
            ),
            (
                whole.steps,
                whole.rejected,
                whole.rejected_closure,
                whole.rejected_error
            )
        );
        assert_eq!(cut.min_gap.to_bits(), whole.min_gap.to_bits());
        assert_eq!((cut.min_dt, cut.max_dt), (whole.min_dt, whole.max_dt));
        // A requested interrupt suspends at once, before any attempt.
        let stop = DemOptions::default();
        stop.interrupt.request();
        let x1 = vec![[0.0; 3], [0.0, 0.5, -10.0]];
        match run_resumable(
            &FreeDraining,
            &f,
            RunStart::Fresh(x1),
            &[0, 0],
            1,
            10.0,
            1.0,
            &stop,
            &Budget::default(),
        )
        .unwrap()
        {
            RunEnd::Suspended(s) => assert_eq!(s.attempts, 0),
            RunEnd::Finished(_) => panic!("interrupt ignored"),
        }
    }

    #[test]
    fn explicit_needs_stability_bound_steps() {
        // Softer bond so the explicit run stays affordable: overlap 1e-3, stiffness 1.5e5.
        let f = Sticky {
            a: 1e2 * 1e-2 * 1e-2,
            z: 1e-2,
            c: 1e2 / (1e-3f64).powf(1.5),
        };
        let mut opts = DemOptions {
            restructure_strain: 1.0,
            closure_guard: 2e-2,
            overlap_tolerance: 5e-2,
            ..Default::default()
        };
        let x0 = vec![[0.0; 3], [0.0, 0.5, -10.0]];
        let imp = run(&FreeDraining, &f, x0.clone(), &[0, 0], 1, 10.0, 1.0, &opts).unwrap();
        opts.integrator = Integrator::Explicit;
        let exp = run(&FreeDraining, &f, x0, &[0, 0], 1, 10.0, 1.0, &opts).unwrap();
        assert_eq!(imp.outcome, Outcome::Aggregated);
        assert_eq!(exp.outcome, Outcome::Aggregated);
        let hi = norm(sub(imp.positions[0], imp.positions[1])) - 2.0;
        let he = norm(sub(exp.positions[0], exp.positions[1])) - 2.0;
        assert!((hi - he).abs() < 2e-4, "{hi} {he}");
        assert!(exp.steps > 10 * imp.steps, "{} vs {}", exp.steps, imp.steps);
    }

    #[test]
    fn closure_rule_prevents_tunnelling() {
        // A thin, high repulsive wall at h in (0.01, 0.02) that a single large step would jump.
        struct Wall;
        impl PairForce for Wall {
            fn force(&self, h: f64, _: usize, _: usize) -> (f64, f64) {
                // Gaussian barrier of height 1e4 centred at 0.015, width 0.002.
                let w = 0.002;
                let g = (-(h - 0.015).powi(2) / (2.0 * w * w)).exp();
                (1e4 * g, -1e4 * g * (h - 0.015) / (w * w))
            }
            fn range(&self, _: usize, _: usize) -> f64 {
                0.1
            }
        }
        // Strong compression: head-on starting close with a large y so the flow drives them.
        let opts = DemOptions {
            max_strain: 20.0,
            ..Default::default()
        };
        let r = run(
            &FreeDraining,
            &Wall,
            vec![[0.0; 3], [0.0, 1.0, -3.0]],
            &[0, 0],
            1,
            3.0,
            1.0,
            &opts,
        )
        .unwrap();
        assert_ne!(r.outcome, Outcome::Aggregated);
    }

    #[test]
    fn step_collapse_is_an_error_not_a_hang() {
        struct Nan;
        impl PairForce for Nan {
            fn force(&self, _: f64, _: usize, _: usize) -> (f64, f64) {
                (f64::NAN, 0.0)
            }
            fn range(&self, _: usize, _: usize) -> f64 {
                1.0
            }
        }
        let e = run(
            &FreeDraining,
            &Nan,
            vec![[0.0; 3], [0.0, 0.5, -2.5]],
            &[0, 0],
            1,
            3.0,
            1.0,
            &DemOptions::default(),
        )
        .unwrap_err();
        assert!(e.contains("collapsed"), "{e}");
    }
}
