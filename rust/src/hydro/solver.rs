//! FTS Stokesian dynamics: assembly of the grand resistance and the mobility solve
//! (SPEC §2; `reference/fts_assembly.md` §4).
//!
//! R = (M∞)⁻¹ + Σ_pairs (R2B,exact − R2B,∞). The full 11N inverse is never formed:
//!
//! * M∞ = [[M_uu, M_us], [M_su, M_ss]] (rows U,Ω | E; cols F,T | S). With M_ss = L₁₁L₁₁ᵀ
//!   (Cholesky, 5N) and X = L₁₁⁻¹ M_su, the Schur complement Sc = M_uu − XᵀX (rank update) gives
//!   (M∞⁻¹)_FU = Sc⁻¹ and (M∞⁻¹)_FE = −Sc⁻¹ M_us M_ss⁻¹ = −Sc⁻¹ Xᵀ L₁₁⁻¹.
//! * Sc⁻¹ is formed once per configuration (Cholesky of Sc and the inverse from its factor,
//!   6N) and every pair correction up to the taper end is added to it block by block, giving
//!   the far-field-plus-lubrication R_FU = Sc⁻¹ + L_FU exactly (no truncation, no iteration).
//! * Each solve factors (R_FU + K) (Cholesky; LU with partial pivoting if a strongly attractive
//!   stiffness K makes it indefinite) and solves (R_FU + K) V = (F,T) + R_FE ε, where
//!   R_FE ε = L_FE ε − Sc⁻¹ Xᵀ L₁₁⁻¹ ε and Sc⁻¹ y = R_FU y − L_FU y (sparse).
//! * Stresslets (§4.3): with w = Sc⁻¹(V + M_us M_ss⁻¹ ε) = (F,T) + L_FE ε − (L_FU + K) V,
//!   S^H = R_SE ε − R_SU V = L₁₁⁻ᵀ(L₁₁⁻¹ ε + X w) + L_SE ε − L_SU V.
//!
//! Internal units: a = 1, μ = 1 (API_CONTRACTS.md). Shear u∞ = γ̇ y e_z, ω∞ = (γ̇/2) e_x,
//! v(E∞) = (0, 0, 0, γ̇/√2, 0) per sphere (§4.4).

#![allow(clippy::needless_range_loop)] // index-heavy small dense kernels

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt;
use faer::linalg::lu::partial_pivoting as plu;
use faer::linalg::matmul::triangular::BlockStructure;
use faer::linalg::triangular_solve as trsv;
use faer::reborrow::{IntoConst, ReborrowMut};
use faer::{Accum, Mat, MatMut, MatRef, Par};

use super::far_field::{cross3, pair_mobility, sym_to_v5, v5_to_sym, SELF_A, SELF_C, SELF_M};
use super::lubrication::{
    correction_scalars, pair_fe_strain, pair_resistance, pair_resistance_fu, TAPER_END,
};
use super::two_sphere::PairScalars;
use crate::error::{HeteroaggError, Result};

/// Options of the hydrodynamic solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydroOptions {
    /// Lubrication cutoff δ/a: pair scalars are evaluated at gap max(h, δ) (SPEC §2).
    pub lubrication_cutoff: f64,
    /// Use faer's rayon parallelism (all threads) inside the dense algebra; sequential if false.
    pub parallel: bool,
}

impl Default for HydroOptions {
    fn default() -> Self {
        Self {
            lubrication_cutoff: 2e-4,
            parallel: true,
        }
    }
}

/// 3×3 translational stiffness block of a pair (p, q): adds k to R_FU[p,p] and R_FU[q,q] and −k to
/// R_FU[p,q] and R_FU[q,p] (translational rows/cols only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairStiffness {
    pub p: usize,
    pub q: usize,
    pub k: [[f64; 3]; 3],
}

/// Absolute translational and angular velocities of every sphere.
#[derive(Debug, Clone, PartialEq)]
pub struct Velocities {
    pub u: Vec<[f64; 3]>,
    pub omega: Vec<[f64; 3]>,
}

/// Smallest system size (6N) for which single-vector products and solves use threads.
const VECTOR_PAR_MIN: usize = 1800;

/// A pair that carries a lubrication correction: spheres p < q, unit vector d from p to q and
/// the tapered difference scalars (the 12×12 (F,T) ← (U,Ω) block is formed where it is used).
#[derive(Debug, Clone, Copy)]
struct LubPair {
    p: usize,
    q: usize,
    d: [f64; 3],
    sc: PairScalars,
}

/// Column-major dense matrix whose storage is taken from, and on drop returned to, a small
/// per-thread pool, so that repeated assemblies (one per DEM step) reuse already-mapped memory.
struct PooledMat {
    data: Vec<f64>,
    nrows: usize,
    ncols: usize,
}

/// Largest total number of f64 kept in one thread's pool (64 MiB).
const POOL_MAX_ELEMS: usize = 8 << 20;

thread_local! {
    static POOL: std::cell::RefCell<Vec<Vec<f64>>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl PooledMat {
    /// nrows × ncols with unspecified (finite, stale) contents: for buffers that are
    /// overwritten before they are read.
    fn scratch(nrows: usize, ncols: usize) -> Self {
        let len = nrows * ncols;
        let reused = POOL.with(|pool| {
            let mut pool = pool.borrow_mut();
            let best = (0..pool.len())
                .filter(|&i| pool[i].capacity() >= len)
                .min_by_key(|&i| pool[i].capacity());
            best.map(|i| pool.swap_remove(i))
        });
        let data = match reused {
            Some(mut v) => {
                v.resize(len, 0.0);
                v.truncate(len);
                v
            }
            None => vec![0.0; len],
        };
        Self { data, nrows, ncols }
    }

    fn as_ref(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.data, self.nrows, self.ncols)
    }

    fn as_mut(&mut self) -> MatMut<'_, f64> {
        MatMut::from_column_major_slice_mut(&mut self.data, self.nrows, self.ncols)
    }
}

impl Drop for PooledMat {
    fn drop(&mut self) {
        let v = std::mem::take(&mut self.data);
        if v.capacity() == 0 || v.capacity() > POOL_MAX_ELEMS {
            return;
        }
        let _ = POOL.try_with(|pool| {
            let mut pool = pool.borrow_mut();
            pool.push(v);
            // evict the smallest buffers beyond the budget
            pool.sort_by_key(|b| std::cmp::Reverse(b.capacity()));
            let mut total = 0;
            pool.retain(|b| {
                total += b.capacity();
                total <= POOL_MAX_ELEMS
            });
        });
    }
}

/// Grand resistance of one configuration (only the parts the solve needs).
pub struct Resistance {
    n: usize,
    par: Par,
    positions: Vec<[f64; 3]>,
    /// Cholesky factor L₁₁ of M_ss (5N, lower).
    l11: PooledMat,
    /// X = L₁₁⁻¹ M_su (5N×6N); M_us M_ss⁻¹ = Xᵀ L₁₁⁻¹.
    x: PooledMat,
    /// R_FU = Sc⁻¹ + L_FU, Sc = M_uu − XᵀX (6N, symmetric: only the lower triangle is kept,
    /// the strict upper part is stale; stiffness not included).
    r_fu: PooledMat,
    /// (M∞⁻¹)_FE applied to the five uniform strain components (6N×5).
    rfe_inf: Mat<f64>,
    lub: Vec<LubPair>,
}

/// Smallest number of spheres for which `HydroOptions::parallel` uses threads (faer's in the
/// dense algebra, rayon in the M∞ fill and the pair set-up): below it the threading overhead
/// eats the gain (measured on 2 cores: N = 100 takes 16–18 ms with threads against 16–17 ms
/// sequential; N = 200 takes 84–93 ms with threads against 116–121 ms sequential).
pub const PARALLEL_MIN_SPHERES: usize = 150;

/// Dense-algebra parallelism for a system of `n` spheres.
fn dense_par(parallel: bool, n: usize) -> Par {
    if parallel && n >= PARALLEL_MIN_SPHERES {
        Par::rayon(0)
    } else {
        Par::Seq
    }
}

fn check_vectors(name: &str, v: &[[f64; 3]], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(HeteroaggError::invalid(
            name,
            format!("expected {n} vectors, got {}", v.len()),
        ));
    }
    if v.iter().flatten().any(|x| !x.is_finite()) {
        return Err(HeteroaggError::invalid(name, "contains NaN or infinity"));
    }
    Ok(())
}

/// M_su (5N×6N, column-major) shared by the threads of the parallel fill: every entry is written
/// by exactly one task and none is read during the fill.
#[derive(Clone, Copy)]
struct SharedCols {
    ptr: *mut f64,
    nrows: usize,
}
unsafe impl Send for SharedCols {}
unsafe impl Sync for SharedCols {}

/// Fill column sphere β of M_uu and M_ss (lower: rows α ≥ β) and, through `msu`, the blocks of
/// M_su at (rows α, cols β) and (rows β, cols α) for every α > β, from one evaluation of the
/// §1.3 blocks per pair (r = x_α − x_β; G̃(−r) = −G̃(r), H̃(−r) = H̃(r)).
///
/// # Safety
/// `msu` must point to a live 5N×6N column-major matrix that no one else reads or writes while
/// the tasks for distinct β run (the entries written by distinct β are disjoint).
unsafe fn fill_column_sphere(
    positions: &[[f64; 3]],
    beta: usize,
    mut muu: MatMut<'_, f64>,
    msu: SharedCols,
    mut mss: MatMut<'_, f64>,
) {
    let n = positions.len();
    let at = |row: usize, col: usize| msu.ptr.add(col * msu.nrows + row);
    // Self blocks: diagonal A, C, M and no strain–force coupling.
    for j in 0..6 {
        for i in 0..6 {
            muu[(6 * beta + i, j)] = match (i == j, i < 3) {
                (true, true) => SELF_A,
                (true, false) => SELF_C,
                _ => 0.0,
            };
        }
        for b in 0..5 {
            *at(5 * beta + b, 6 * beta + j) = 0.0;
        }
    }
    for c in 0..5 {
        for b in 0..5 {
            mss[(5 * beta + b, c)] = if b == c { SELF_M } else { 0.0 };
        }
    }
    for alpha in beta + 1..n {
        let r = std::array::from_fn(|k| positions[alpha][k] - positions[beta][k]);
        let pm = pair_mobility(r);
        // E_α ← F_β = −G̃ᵀ, E_α ← T_β = +H̃ᵀ (§1.4, T4); E_β ← F_α = +G̃ᵀ, E_β ← T_α = +H̃ᵀ
        for i in 0..3 {
            for b in 0..5 {
                *at(5 * alpha + b, 6 * beta + i) = -pm.gt[i][b];
                *at(5 * alpha + b, 6 * beta + 3 + i) = pm.ht[i][b];
                *at(5 * beta + b, 6 * alpha + i) = pm.gt[i][b];
                *at(5 * beta + b, 6 * alpha + 3 + i) = pm.ht[i][b];
            }
        }
        for j in 0..3 {
            for i in 0..3 {
                muu[(6 * alpha + i, j)] = pm.a[i][j];
                muu[(6 * alpha + i, 3 + j)] = pm.bt[i][j];
                muu[(6 * alpha + 3 + i, j)] = pm.bt[i][j];
                muu[(6 * alpha + 3 + i, 3 + j)] = pm.c[i][j];
            }
        }
        for c in 0..5 {
            for b in 0..5 {
                mss[(5 * alpha + b, c)] = pm.m[b][c];
            }
        }
    }
}

fn assemble_mobility(
    positions: &[[f64; 3]],
    parallel: bool,
    mut muu: MatMut<'_, f64>,
    msu: MatMut<'_, f64>,
    mut mss: MatMut<'_, f64>,
) {
    let n = positions.len();
    assert!(msu.row_stride() == 1 && msu.col_stride() == msu.nrows() as isize);
    let shared = SharedCols {
        ptr: msu.as_ptr_mut(),
        nrows: msu.nrows(),
    };
    if parallel {
        use rayon::prelude::*;
        muu.par_col_chunks_mut(6)
            .zip(mss.par_col_chunks_mut(5))
            .enumerate()
            .for_each(|(beta, (a, c))| {
                // SAFETY: msu is borrowed mutably for the whole fill; task β writes only the
                // entries (rows α, cols β) and (rows β, cols α) with α > β, disjoint across β.
                unsafe { fill_column_sphere(positions, beta, a, shared, c) }
            });
    } else {
        for beta in 0..n {
            let a = muu.rb_mut().subcols_mut(6 * beta, 6);
            let c = mss.rb_mut().subcols_mut(5 * beta, 5);
            // SAFETY: as above, one task at a time.
            unsafe { fill_column_sphere(positions, beta, a, shared, c) }
        }
    }
}

/// Global index in the 6N (F,T) / 5N (S) vectors of pair-ordering index `k` of pair (p, q).
#[inline]
fn pair_to_global(p: usize, q: usize, k: usize) -> (bool, usize) {
    // returns (is_force_slot, index)
    if k < 12 {
        let sph = if k < 6 { p } else { q };
        (true, 6 * sph + k % 6)
    } else {
        let sph = if k < 17 { p } else { q };
        (false, 5 * sph + (k - 12) % 5)
    }
}

/// Copy the strict lower triangle onto the upper one, in 32×32 tiles (cache-friendly reads).
fn mirror_lower(mut a: MatMut<'_, f64>) {
    const TILE: usize = 32;
    let n = a.nrows();
    for j0 in (0..n).step_by(TILE) {
        for i0 in (0..=j0).step_by(TILE) {
            for j in j0..(j0 + TILE).min(n) {
                for i in i0..(i0 + TILE).min(j) {
                    a[(i, j)] = a[(j, i)];
                }
            }
        }
    }
}

/// y += L_pair · v for one pair (12×12 (F,T) ← (U,Ω) block).
#[cfg(test)]
#[inline]
fn lub_pair_apply(lp: &LubPair, v: &[f64], y: &mut [f64]) {
    let (op, oq) = (6 * lp.p, 6 * lp.q);
    let xv: [f64; 12] = std::array::from_fn(|k| if k < 6 { v[op + k] } else { v[oq + k - 6] });
    for (i, row) in pair_resistance_fu(&lp.sc, lp.d).iter().enumerate() {
        let acc = row.iter().zip(xv.iter()).map(|(a, b)| a * b).sum::<f64>();
        y[if i < 6 { op + i } else { oq + i - 6 }] += acc;
    }
}

/// Cholesky factor of the lower triangle of `a`, in place (`what` names the matrix in errors).
fn cholesky(a: MatMut<'_, f64>, par: Par, what: &str) -> Result<()> {
    let n = a.nrows();
    let mut mem = MemBuffer::new(llt::factor::cholesky_in_place_scratch::<f64>(
        n,
        par,
        Default::default(),
    ));
    llt::factor::cholesky_in_place(
        a,
        Default::default(),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map(|_| ())
    .map_err(|e| HeteroaggError::numerical("far-field mobility", format!("{what}: {e}")))
}

/// Solve A x = b in place from the Cholesky factor of A (lower triangle of `factor`).
fn cholesky_solve(factor: MatRef<'_, f64>, rhs: MatMut<'_, f64>, par: Par) {
    llt::solve::solve_in_place_with_conj(
        factor,
        faer::Conj::No,
        rhs,
        par,
        MemStack::new(&mut MemBuffer::new(StackReq::EMPTY)),
    );
}

/// Lower triangle of Sc − XᵀX (the Schur complement rank update), in place.
fn schur_update(sc: MatMut<'_, f64>, x: MatRef<'_, f64>, par: Par) {
    faer::linalg::matmul::triangular::matmul(
        sc,
        BlockStructure::TriangularLower,
        Accum::Add,
        x.transpose(),
        BlockStructure::Rectangular,
        x,
        BlockStructure::Rectangular,
        -1.0,
        par,
    );
}

/// Lower triangle of A⁻¹ = C⁻ᵀC⁻¹ from the Cholesky factor C stored in the lower triangle of
/// `c`, written back into `c`.
fn inverse_from_factor(mut c: MatMut<'_, f64>, par: Par) {
    let n = c.nrows();
    let mut c_inv = PooledMat::scratch(n, n);
    faer::linalg::triangular_inverse::invert_lower_triangular(c_inv.as_mut(), c.as_ref(), par);
    faer::linalg::matmul::triangular::matmul(
        c.rb_mut(),
        BlockStructure::TriangularLower,
        Accum::Replace,
        c_inv.as_ref().transpose(),
        BlockStructure::TriangularUpper,
        c_inv.as_ref(),
        BlockStructure::TriangularLower,
        1.0,
        par,
    );
}

impl Resistance {
    /// Assemble R at `positions` (radii). Errors on NaN/inf or grossly overlapping spheres
    /// (s < 1).
    pub fn assemble(positions: &[[f64; 3]], opts: &HydroOptions) -> Result<Self> {
        let n = positions.len();
        if n == 0 {
            return Err(HeteroaggError::invalid("positions", "no spheres"));
        }
        check_vectors("positions", positions, n)?;
        if !(opts.lubrication_cutoff.is_finite() && opts.lubrication_cutoff > 0.0) {
            return Err(HeteroaggError::invalid(
                "lubrication_cutoff",
                "must be finite and > 0",
            ));
        }
        let par = dense_par(opts.parallel, n);
        let threaded = !matches!(par, Par::Seq);
        let mut cand = Vec::new();
        for p in 0..n {
            for q in p + 1..n {
                let dx: [f64; 3] = std::array::from_fn(|k| positions[q][k] - positions[p][k]);
                let s = (dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]).sqrt();
                if s < 1.0 {
                    return Err(HeteroaggError::invalid(
                        "positions",
                        format!("spheres {p} and {q} overlap by more than a radius (r = {s} a)"),
                    ));
                }
                if s < TAPER_END {
                    cand.push((p, q, s, [dx[0] / s, dx[1] / s, dx[2] / s]));
                }
            }
        }
        let cutoff = opts.lubrication_cutoff;
        let make = |&(p, q, s, d): &(usize, usize, f64, [f64; 3])| {
            correction_scalars(s, cutoff).map(|sc| LubPair { p, q, d, sc })
        };
        let lub: Vec<LubPair> = if threaded {
            use rayon::prelude::*;
            cand.par_iter().filter_map(make).collect()
        } else {
            let mut v = Vec::with_capacity(cand.len());
            v.extend(cand.iter().filter_map(make));
            v
        };

        let (n5, n6) = (5 * n, 6 * n);
        // The fill writes every entry that is read later (lower triangles of M_uu and M_ss, all
        // of M_su), so stale pooled contents are harmless.
        let mut sc = PooledMat::scratch(n6, n6);
        let mut x = PooledMat::scratch(n5, n6);
        let mut l11 = PooledMat::scratch(n5, n5);
        assemble_mobility(positions, threaded, sc.as_mut(), x.as_mut(), l11.as_mut());
        cholesky(l11.as_mut(), par, "Cholesky of M_ss")?;
        trsv::solve_lower_triangular_in_place(l11.as_ref(), x.as_mut(), par);
        schur_update(sc.as_mut(), x.as_ref(), par);
        // Sc = C Cᵀ (lower, in place); Sc⁻¹ = C⁻ᵀ C⁻¹ (lower) later into the same buffer.
        cholesky(sc.as_mut(), par, "Schur complement")?;
        // (M∞⁻¹)_FE for each uniform strain component: −Sc⁻¹ Xᵀ L₁₁⁻¹ E_k (6N×5), where
        // E_k has e_k in every sphere's 5 strain slots; Sc⁻¹ through the factor C.
        let mut t = Mat::<f64>::from_fn(n5, 5, |i, k| if i % 5 == k { 1.0 } else { 0.0 });
        trsv::solve_lower_triangular_in_place(l11.as_ref(), t.as_mut(), par);
        let mut rfe_inf = Mat::<f64>::zeros(n6, 5);
        faer::linalg::matmul::matmul(
            rfe_inf.as_mut(),
            Accum::Replace,
            x.as_ref().transpose(),
            t.as_ref(),
            -1.0,
            par,
        );
        trsv::solve_lower_triangular_in_place(sc.as_ref(), rfe_inf.as_mut(), par);
        trsv::solve_upper_triangular_in_place(sc.as_ref().transpose(), rfe_inf.as_mut(), par);
        inverse_from_factor(sc.as_mut(), par);
        // Lower triangle of R_FU = Sc⁻¹ + L_FU (blocks of the pair corrections at row sphere ≥
        // column sphere; the diagonal blocks are symmetric).
        let mut r_fu = sc;
        for lp in &lub {
            let fu = pair_resistance_fu(&lp.sc, lp.d);
            let sph = [lp.p, lp.q];
            for (bj, &cs) in sph.iter().enumerate() {
                for j in 0..6 {
                    let col = &mut r_fu.data[(6 * cs + j) * n6..(6 * cs + j + 1) * n6];
                    for (bi, &rs) in sph.iter().enumerate().skip(bj) {
                        let seg = &mut col[6 * rs..6 * rs + 6];
                        for i in 0..6 {
                            seg[i] += fu[6 * bi + i][6 * bj + j];
                        }
                    }
                }
            }
        }
        Ok(Self {
            n,
            par,
            positions: positions.to_vec(),
            l11,
            x,
            r_fu,
            rfe_inf,
            lub,
        })
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false (a Resistance has at least one sphere).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Number of pairs carrying a lubrication correction.
    pub fn n_lubricated_pairs(&self) -> usize {
        self.lub.len()
    }

    /// R_FU = (M∞⁻¹)_FU + L_FU as a dense 6N×6N matrix (layout [F₁,T₁,…] × [U₁,Ω₁,…]).
    pub fn r_fu_dense(&self) -> Mat<f64> {
        let mut r = self.r_fu.as_ref().to_owned();
        mirror_lower(r.as_mut());
        r
    }

    fn check_stiffness(&self, stiffness: &[PairStiffness]) -> Result<()> {
        for st in stiffness {
            if st.p >= self.n || st.q >= self.n || st.p == st.q {
                return Err(HeteroaggError::invalid(
                    "stiffness",
                    format!("invalid pair ({}, {}) for {} spheres", st.p, st.q, self.n),
                ));
            }
            if st.k.iter().flatten().any(|x| !x.is_finite()) {
                return Err(HeteroaggError::invalid(
                    "stiffness",
                    "contains NaN or infinity",
                ));
            }
        }
        Ok(())
    }

    /// y += L_FU·v over all corrected pairs.
    #[cfg(test)]
    fn lub_apply(&self, v: &[f64], y: &mut [f64]) {
        for lp in &self.lub {
            lub_pair_apply(lp, v, y);
        }
    }

    /// L₁₁⁻¹ ε for a uniform strain 5-vector (5N).
    fn l11_inv_eps(&self, eps5: &[f64; 5]) -> Mat<f64> {
        let mut t = Mat::<f64>::from_fn(5 * self.n, 1, |i, _| eps5[i % 5]);
        trsv::solve_lower_triangular_in_place(self.l11.as_ref(), t.as_mut(), self.par);
        t
    }

    /// R_FU + K (6N) in a pooled buffer: the full matrix, or only its lower triangle (the
    /// strict upper part then holds stale values).
    fn with_stiffness(&self, stiffness: &[PairStiffness], lower_only: bool) -> PooledMat {
        let n6 = 6 * self.n;
        let mut a = PooledMat::scratch(n6, n6);
        for j in 0..n6 {
            a.data[j * n6 + j..(j + 1) * n6]
                .copy_from_slice(&self.r_fu.data[j * n6 + j..(j + 1) * n6]);
        }
        if !lower_only {
            mirror_lower(a.as_mut());
        }
        let mut m = a.as_mut();
        for st in stiffness {
            for (rs, cs, sign) in [
                (st.p, st.p, 1.0),
                (st.q, st.q, 1.0),
                (st.p, st.q, -1.0),
                (st.q, st.p, -1.0),
            ] {
                for i in 0..3 {
                    for j in 0..3 {
                        m[(6 * rs + i, 6 * cs + j)] += sign * st.k[i][j];
                    }
                }
            }
        }
        a
    }

    /// Solve (R_FU + K) V = (F, T) + R_FE ε for V = (U − u∞(x), Ω − ω∞) (6N).
    /// `owned`: the buffer of `r_fu` itself, factored in place (no stiffness; one-shot solves).
    fn solve_v(
        &self,
        forces: &[[f64; 3]],
        torques: &[[f64; 3]],
        flow: &LinearFlow,
        eps5: &[f64; 5],
        stiffness: &[PairStiffness],
        owned: Option<PooledMat>,
    ) -> Result<Vec<f64>> {
        let n = self.n;
        check_vectors("forces", forces, n)?;
        check_vectors("torques", torques, n)?;
        self.check_stiffness(stiffness)?;
        let n6 = 6 * n;
        let par = self.par;
        let vec_par = if n6 >= VECTOR_PAR_MIN { par } else { Par::Seq };
        // b = (F, T) + L_FE ε + (M∞⁻¹)_FE ε
        let mut b = Mat::<f64>::zeros(n6, 1);
        for al in 0..n {
            for k in 0..3 {
                b[(6 * al + k, 0)] = forces[al][k];
                b[(6 * al + 3 + k, 0)] = torques[al][k];
            }
        }
        if eps5.iter().any(|&e| e != 0.0) {
            for lp in &self.lub {
                let fe = pair_fe_strain(&lp.sc, lp.d, &flow.strain);
                for (k, v) in fe.iter().enumerate() {
                    b[(pair_to_global(lp.p, lp.q, k).1, 0)] += v;
                }
            }
            for (k, &e) in eps5.iter().enumerate() {
                if e != 0.0 {
                    for i in 0..n6 {
                        b[(i, 0)] += e * self.rfe_inf[(i, k)];
                    }
                }
            }
        }
        // Cholesky reads the lower triangle only: symmetric K (to rounding) or LU.
        let symmetric = stiffness.iter().all(|st| {
            let scale = st.k.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            (0..3).all(|i| (0..i).all(|j| (st.k[i][j] - st.k[j][i]).abs() <= 1e-13 * scale))
        });
        let one_shot = owned.is_some();
        let mut abuf = match owned {
            Some(buf) if stiffness.is_empty() => buf,
            _ => self.with_stiffness(stiffness, true),
        };
        let mut v = b.clone();
        let chol_ok = symmetric && cholesky(abuf.as_mut(), par, "R_FU + K").is_ok();
        if chol_ok {
            cholesky_solve(abuf.as_ref(), v.as_mut(), vec_par);
        } else if one_shot {
            return Err(HeteroaggError::numerical(
                "hydrodynamic solve",
                "resistance R_FU is not positive definite",
            ));
        } else {
            // Indefinite R_FU + K (a steep attractive stiffness) or asymmetric K: LU with
            // partial pivoting.
            drop(abuf);
            let mut gbuf = self.with_stiffness(stiffness, false);
            let mut g = gbuf.as_mut();
            let mut perm = vec![0usize; n6];
            let mut perm_inv = vec![0usize; n6];
            let mut mem = MemBuffer::new(
                plu::factor::lu_in_place_scratch::<usize, f64>(n6, n6, par, Default::default())
                    .or(plu::solve::solve_in_place_scratch::<usize, f64>(n6, 1, par)),
            );
            let stack = MemStack::new(&mut mem);
            let (_, p) = plu::factor::lu_in_place(
                g.rb_mut(),
                &mut perm,
                &mut perm_inv,
                par,
                stack,
                Default::default(),
            );
            let g = g.into_const();
            plu::solve::solve_in_place_with_conj(
                g,
                g,
                p,
                faer::Conj::No,
                v.as_mut(),
                vec_par,
                stack,
            );
        }
        let out: Vec<f64> = (0..n6).map(|i| v[(i, 0)]).collect();
        if out.iter().any(|x| !x.is_finite()) {
            return Err(HeteroaggError::numerical(
                "hydrodynamic solve",
                "non-finite velocities (singular resistance + stiffness)",
            ));
        }
        Ok(out)
    }

    fn to_velocities(&self, v: &[f64], flow: &LinearFlow) -> Velocities {
        let n = self.n;
        let mut u = Vec::with_capacity(n);
        let mut omega = Vec::with_capacity(n);
        for al in 0..n {
            let ui = flow.velocity(&self.positions[al]);
            u.push(std::array::from_fn(|k| v[6 * al + k] + ui[k]));
            omega.push(std::array::from_fn(|k| v[6 * al + 3 + k] + flow.omega[k]));
        }
        Velocities { u, omega }
    }

    /// Solve (R_FU + K) V = (F, T) + R_FE ε∞ for V = (U − u∞(x), Ω − ω∞), simple shear
    /// u∞ = γ̇ y e_z (SPEC §1), K from `stiffness` (may be empty). Returns absolute U and Ω.
    pub fn solve(
        &self,
        forces: &[[f64; 3]],
        torques: &[[f64; 3]],
        shear_rate: f64,
        stiffness: &[PairStiffness],
    ) -> Result<Velocities> {
        let flow = LinearFlow::simple_shear(shear_rate)?;
        self.solve_linear_flow(forces, torques, &flow, stiffness)
    }

    /// `solve` without stiffness for a configuration needed once: factors R_FU in place
    /// instead of a copy.
    pub fn into_solve(
        mut self,
        forces: &[[f64; 3]],
        torques: &[[f64; 3]],
        shear_rate: f64,
    ) -> Result<Velocities> {
        let flow = LinearFlow::simple_shear(shear_rate)?;
        let buf = std::mem::replace(
            &mut self.r_fu,
            PooledMat {
                data: Vec::new(),
                nrows: 0,
                ncols: 0,
            },
        );
        let v = self.solve_v(forces, torques, &flow, &flow.strain5()?, &[], Some(buf))?;
        Ok(self.to_velocities(&v, &flow))
    }

    /// As `solve`, for a general linear background flow u∞ = ω∞ × x + E∞·x.
    pub fn solve_linear_flow(
        &self,
        forces: &[[f64; 3]],
        torques: &[[f64; 3]],
        flow: &LinearFlow,
        stiffness: &[PairStiffness],
    ) -> Result<Velocities> {
        let v = self.solve_v(forces, torques, flow, &flow.strain5()?, stiffness, None)?;
        Ok(self.to_velocities(&v, flow))
    }

    /// As `solve`, plus the Batchelor stresslets S^H (3×3 symmetric traceless, units μa³γ̇) of
    /// every sphere, S^H = R_SE ε∞ − R_SU V (`fts_assembly.md` §4.3); isolated sphere:
    /// S^H = (20/3)π E∞.
    pub fn solve_with_stresslets(
        &self,
        forces: &[[f64; 3]],
        torques: &[[f64; 3]],
        shear_rate: f64,
        stiffness: &[PairStiffness],
    ) -> Result<(Velocities, Vec<[[f64; 3]; 3]>)> {
        let flow = LinearFlow::simple_shear(shear_rate)?;
        self.solve_linear_flow_with_stresslets(forces, torques, &flow, stiffness)
    }

    /// `solve_linear_flow` plus stresslets.
    pub fn solve_linear_flow_with_stresslets(
        &self,
        forces: &[[f64; 3]],
        torques: &[[f64; 3]],
        flow: &LinearFlow,
        stiffness: &[PairStiffness],
    ) -> Result<(Velocities, Vec<[[f64; 3]; 3]>)> {
        let eps5 = flow.strain5()?;
        let v = self.solve_v(forces, torques, flow, &eps5, stiffness, None)?;
        let n = self.n;
        let (n5, n6) = (5 * n, 6 * n);
        // w = (F,T) + L_FE ε − (L_FU + K) V ; s_lub = L_SE ε − L_SU V
        let mut w = Mat::<f64>::zeros(n6, 1);
        for al in 0..n {
            for k in 0..3 {
                w[(6 * al + k, 0)] = forces[al][k];
                w[(6 * al + 3 + k, 0)] = torques[al][k];
            }
        }
        let mut s_lub = vec![0.0; n5];
        for lp in &self.lub {
            let r = pair_resistance(&lp.sc, lp.d);
            let mut xv = [0.0; 22];
            for (k, xk) in xv.iter_mut().enumerate() {
                let (is_f, g) = pair_to_global(lp.p, lp.q, k);
                *xk = if is_f { -v[g] } else { eps5[(k - 12) % 5] };
            }
            for (i, row) in r.iter().enumerate() {
                let acc: f64 = row.iter().zip(xv.iter()).map(|(a, b)| a * b).sum();
                let (is_f, g) = pair_to_global(lp.p, lp.q, i);
                if is_f {
                    w[(g, 0)] += acc;
                } else {
                    s_lub[g] += acc;
                }
            }
        }
        for st in stiffness {
            for i in 0..3 {
                for j in 0..3 {
                    let dv = v[6 * st.p + j] - v[6 * st.q + j];
                    w[(6 * st.p + i, 0)] -= st.k[i][j] * dv;
                    w[(6 * st.q + i, 0)] += st.k[i][j] * dv;
                }
            }
        }
        // S = L₁₁⁻ᵀ (L₁₁⁻¹ ε + X w) + s_lub
        let mut u = self.l11_inv_eps(&eps5);
        faer::linalg::matmul::matmul(
            u.as_mut(),
            Accum::Add,
            self.x.as_ref(),
            w.as_ref(),
            1.0,
            self.par,
        );
        trsv::solve_upper_triangular_in_place(self.l11.as_ref().transpose(), u.as_mut(), self.par);
        let stress = (0..n)
            .map(|al| {
                let s5: [f64; 5] = std::array::from_fn(|b| u[(5 * al + b, 0)] + s_lub[5 * al + b]);
                v5_to_sym(&s5)
            })
            .collect();
        Ok((self.to_velocities(&v, flow), stress))
    }
}

/// Linear background flow u∞(x) = ω∞ × x + E∞·x (E∞ symmetric traceless, ω∞ = ½∇×u∞).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearFlow {
    pub omega: [f64; 3],
    pub strain: [[f64; 3]; 3],
}

impl LinearFlow {
    /// Simple shear u∞ = γ̇ y e_z: E_yz = E_zy = γ̇/2, ω∞ = (γ̇/2) e_x (SPEC §1).
    pub fn simple_shear(shear_rate: f64) -> Result<Self> {
        if !shear_rate.is_finite() {
            return Err(HeteroaggError::invalid("shear_rate", "must be finite"));
        }
        let g = 0.5 * shear_rate;
        Ok(Self {
            omega: [g, 0.0, 0.0],
            strain: [[0.0, 0.0, 0.0], [0.0, 0.0, g], [0.0, g, 0.0]],
        })
    }

    /// u∞(x).
    pub fn velocity(&self, x: &[f64; 3]) -> [f64; 3] {
        let w = cross3(&self.omega, x);
        std::array::from_fn(|i| w[i] + (0..3).map(|j| self.strain[i][j] * x[j]).sum::<f64>())
    }

    /// 5-vector of E∞ (checks symmetry and tracelessness to 1e-12 of its size).
    fn strain5(&self) -> Result<[f64; 5]> {
        let e = &self.strain;
        let scale = e.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        if e.iter()
            .flatten()
            .chain(self.omega.iter())
            .any(|v| !v.is_finite())
        {
            return Err(HeteroaggError::invalid("flow", "contains NaN or infinity"));
        }
        let asym =
            (e[0][1] - e[1][0]).abs() + (e[0][2] - e[2][0]).abs() + (e[1][2] - e[2][1]).abs();
        let tr = (e[0][0] + e[1][1] + e[2][2]).abs();
        if asym > 1e-12 * scale || tr > 1e-12 * scale {
            return Err(HeteroaggError::invalid(
                "flow",
                "strain must be symmetric and traceless",
            ));
        }
        Ok(sym_to_v5(e))
    }
}

/// Convenience: assemble + solve (no stiffness).
pub fn velocities(
    positions: &[[f64; 3]],
    forces: &[[f64; 3]],
    torques: &[[f64; 3]],
    shear_rate: f64,
    opts: &HydroOptions,
) -> Result<Velocities> {
    Resistance::assemble(positions, opts)?.into_solve(forces, torques, shear_rate)
}

/// Time (seconds) of the bare dense algebra of one `velocities` call for N spheres in this
/// formulation, on matrices of the same sizes: the Cholesky factorization of the 5N strain block
/// M_ss, the triangular solve X = L⁻¹ M_su (5N×6N), the symmetric rank update Sc = M_uu − XᵀX
/// (6N), the inverse Sc⁻¹ (Cholesky, triangular inverse, C⁻ᵀC⁻¹; 6N), and the Cholesky
/// factorization and solve of the 6N system R_FU V = b. Everything else in a call (filling M∞,
/// the lubrication pairs, adding them to Sc⁻¹, the right-hand side) is overhead on top of this
/// floor. Uses the same parallelism rule as the solver.
pub fn time_dense_algebra(n: usize, parallel: bool) -> f64 {
    time_dense_algebra_with(n, dense_par(parallel, n))
}

/// [`time_dense_algebra`] with the parallelism `par` forced, whatever the size: measures what
/// threads inside one solve would gain below [`PARALLEL_MIN_SPHERES`].
pub fn time_dense_algebra_with(n: usize, par: Par) -> f64 {
    let (n5, n6) = (5 * n, 6 * n);
    let spd = |i: usize, j: usize| {
        if i == j {
            2.0
        } else {
            0.5 / (1.0 + (i as f64 - j as f64).abs())
        }
    };
    let mut l11 = Mat::<f64>::from_fn(n5, n5, spd);
    let mut x = Mat::<f64>::from_fn(n5, n6, |i, j| 0.01 / (1.0 + (i + j) as f64));
    let mut sc = Mat::<f64>::from_fn(n6, n6, spd);
    let mut rhs = Mat::<f64>::ones(n6, 1);
    let start = std::time::Instant::now();
    cholesky(l11.as_mut(), par, "M_ss").expect("SPD test matrix");
    trsv::solve_lower_triangular_in_place(l11.as_ref(), x.as_mut(), par);
    schur_update(sc.as_mut(), x.as_ref(), par);
    cholesky(sc.as_mut(), par, "Sc").expect("SPD test matrix");
    inverse_from_factor(sc.as_mut(), par);
    cholesky(sc.as_mut(), par, "R_FU").expect("SPD test matrix");
    cholesky_solve(sc.as_ref(), rhs.as_mut(), par);
    let el = start.elapsed().as_secs_f64();
    std::hint::black_box((&rhs, &sc));
    el
}

#[cfg(test)]
mod tests {
    use super::super::far_field::{grand_mobility, spd_inverse};
    use super::super::lubrication::{exact_scalars, TAPER_END, TAPER_START};
    use super::*;
    use faer::linalg::solvers::DenseSolveCore;
    use std::f64::consts::PI;

    fn seq() -> HydroOptions {
        HydroOptions {
            parallel: false,
            ..Default::default()
        }
    }

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*state >> 11) as f64) / ((1u64 << 53) as f64)
    }

    fn unit(v: [f64; 3]) -> [f64; 3] {
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / n, v[1] / n, v[2] / n]
    }

    fn rotation(st: &mut u64) -> [[f64; 3]; 3] {
        let q: [f64; 4] = std::array::from_fn(|_| lcg(st) - 0.5);
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        crate::geometry::rotation_matrix([q[0] / n, q[1] / n, q[2] / n, q[3] / n])
    }

    fn mv(q: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
        std::array::from_fn(|i| (0..3).map(|j| q[i][j] * v[j]).sum())
    }

    fn qtq(q: &[[f64; 3]; 3], s: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let mut v = 0.0;
                for k in 0..3 {
                    for l in 0..3 {
                        v += q[i][k] * s[k][l] * q[j][l];
                    }
                }
                v
            })
        })
    }

    /// Random cluster: each new sphere touches (gap 1e-3..0.3) a random earlier one.
    fn cluster(n: usize, seed: u64) -> Vec<[f64; 3]> {
        let mut st = seed;
        let mut pos: Vec<[f64; 3]> = vec![[0.0; 3]];
        while pos.len() < n {
            let base = pos[(lcg(&mut st) * pos.len() as f64) as usize];
            let dir = unit([lcg(&mut st) - 0.5, lcg(&mut st) - 0.5, lcg(&mut st) - 0.5]);
            let gap = if lcg(&mut st) < 0.5 {
                1e-3
            } else {
                0.3 * lcg(&mut st) + 1e-3
            };
            let c: [f64; 3] = std::array::from_fn(|k| base[k] + (2.0 + gap) * dir[k]);
            if pos
                .iter()
                .all(|p| (0..3).map(|k| (p[k] - c[k]).powi(2)).sum::<f64>() >= 4.0 + 4e-3)
            {
                pos.push(c);
            }
        }
        pos
    }

    fn random_vectors(n: usize, st: &mut u64) -> Vec<[f64; 3]> {
        (0..n)
            .map(|_| [lcg(st) - 0.5, lcg(st) - 0.5, lcg(st) - 0.5])
            .collect()
    }

    /// Independent two-sphere solution from the exact 22×22 R2B,exact (no M∞ involved):
    /// R_FU V = F + R_FE ε, S^H = R_SE ε − R_SU V. Returns (V, S5).
    fn exact_pair(
        s: f64,
        d: [f64; 3],
        ft: [f64; 12],
        eps5: [f64; 5],
        cutoff: f64,
    ) -> ([f64; 12], [f64; 10]) {
        let s_eff = 2.0 + (s - 2.0).max(cutoff);
        let r = pair_resistance(&exact_scalars(s_eff), d);
        let mut rfu = [[0.0; 12]; 12];
        for i in 0..12 {
            for j in 0..12 {
                rfu[i][j] = r[i][j];
            }
        }
        let inv = spd_inverse(&rfu).unwrap();
        let rhs: [f64; 12] = std::array::from_fn(|i| {
            ft[i] + (12..22).map(|j| r[i][j] * eps5[(j - 12) % 5]).sum::<f64>()
        });
        let v: [f64; 12] = std::array::from_fn(|i| (0..12).map(|j| inv[i][j] * rhs[j]).sum());
        let s5: [f64; 10] = std::array::from_fn(|b| {
            (12..22)
                .map(|j| r[12 + b][j] * eps5[(j - 12) % 5])
                .sum::<f64>()
                - (0..12).map(|j| r[12 + b][j] * v[j]).sum::<f64>()
        });
        (v, s5)
    }

    /// full[(11N layout)] += the 22×22 pair matrix r of spheres p < q (F,T rows first, then S).
    fn add_pair_dense(full: &mut Mat<f64>, n: usize, p: usize, q: usize, r: &[[f64; 22]; 22]) {
        let g = |k: usize| match pair_to_global(p, q, k) {
            (true, i) => i,
            (false, i) => 6 * n + i,
        };
        for i in 0..22 {
            for j in 0..22 {
                full[(g(i), g(j))] += r[i][j];
            }
        }
    }

    fn shear5(g: f64) -> [f64; 5] {
        sym_to_v5(&[[0.0, 0.0, 0.0], [0.0, 0.0, g / 2.0], [0.0, g / 2.0, 0.0]])
    }

    /// R_FE ε from an independent dense construction: full inverse of the 11N M∞ plus the
    /// scattered 22×22 pair corrections.
    fn dense_rfe_eps(x: &[[f64; 3]], eps5: &[f64; 5]) -> Vec<f64> {
        let n = x.len();
        let m = grand_mobility(x);
        let dim = 11 * n;
        let fm = Mat::<f64>::from_fn(dim, dim, |i, j| m[i][j]);
        let mut full = fm.llt(faer::Side::Lower).unwrap().inverse();
        for p in 0..n {
            for q in p + 1..n {
                let dx: [f64; 3] = std::array::from_fn(|k| x[q][k] - x[p][k]);
                let s = dx.iter().map(|v| v * v).sum::<f64>().sqrt();
                if let Some(sc) = super::super::lubrication::correction_scalars(s, 2e-4) {
                    add_pair_dense(&mut full, n, p, q, &pair_resistance(&sc, unit(dx)));
                }
            }
        }
        (0..6 * n)
            .map(|i| (0..5 * n).map(|j| full[(i, 6 * n + j)] * eps5[j % 5]).sum())
            .collect()
    }

    #[test]
    fn isolated_sphere_limits() {
        let x = [[0.3, -1.2, 2.5]];
        let res = Resistance::assemble(&x, &seq()).unwrap();
        let f = [[1.0, -2.0, 0.5]];
        let t = [[0.2, 0.4, -1.0]];
        let v = res.solve(&f, &t, 0.0, &[]).unwrap();
        for k in 0..3 {
            assert!((v.u[0][k] - f[0][k] / (6.0 * PI)).abs() < 1e-15);
            assert!((v.omega[0][k] - t[0][k] / (8.0 * PI)).abs() < 1e-15);
        }
        let g = 2.0;
        let (v, s) = res
            .solve_with_stresslets(&[[0.0; 3]], &[[0.0; 3]], g, &[])
            .unwrap();
        assert!(
            (v.u[0][2] - g * x[0][1]).abs() < 1e-15
                && v.u[0][0].abs() < 1e-15
                && v.u[0][1].abs() < 1e-15
        );
        assert!((v.omega[0][0] - g / 2.0).abs() < 1e-15 && v.omega[0][1].abs() < 1e-15);
        let want = 20.0 / 3.0 * PI * g / 2.0;
        for i in 0..3 {
            for j in 0..3 {
                let w = if (i, j) == (1, 2) || (i, j) == (2, 1) {
                    want
                } else {
                    0.0
                };
                assert!(
                    (s[0][i][j] - w).abs() < 1e-13,
                    "S[{i}][{j}] = {}",
                    s[0][i][j]
                );
            }
        }
        // Far pair: self term and the Oseen cross term c0(1/r + 1/r) along the line of centres.
        let res = Resistance::assemble(&[[0.0; 3], [1e4, 0.0, 0.0]], &seq()).unwrap();
        let v = res
            .solve(&[[1.0, 0.0, 0.0], [0.0; 3]], &[[0.0; 3]; 2], 0.0, &[])
            .unwrap();
        assert!((v.u[0][0] - 1.0 / (6.0 * PI)).abs() < 1e-9);
        assert!((v.u[1][0] - 2.0 / (8.0 * PI * 1e4)).abs() < 1e-10);
    }

    #[test]
    fn two_spheres_equal_exact_two_sphere_result() {
        let mut st = 11u64;
        for s in [2.0005, 2.001, 2.01, 2.1, 2.5, 3.0, 5.0, TAPER_START] {
            let d = unit([1.0, 2.0, -0.5]);
            let x = [
                [0.2, -0.1, 0.4],
                [0.2 + s * d[0], -0.1 + s * d[1], 0.4 + s * d[2]],
            ];
            let opts = seq();
            let res = Resistance::assemble(&x, &opts).unwrap();
            let rfu_s = res.r_fu_dense();
            // R_FU equals the exact 12×12 block.
            let r = pair_resistance(
                &exact_scalars(2.0 + (s - 2.0).max(opts.lubrication_cutoff)),
                d,
            );
            let scale = r.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..12 {
                for j in 0..12 {
                    assert!(
                        (rfu_s[(i, j)] - r[i][j]).abs() < 1e-11 * scale,
                        "s={s} R_FU[{i},{j}]"
                    );
                }
            }
            let f = random_vectors(2, &mut st);
            let t = random_vectors(2, &mut st);
            let g = 0.7;
            let (v, sh) = res.solve_with_stresslets(&f, &t, g, &[]).unwrap();
            let ft: [f64; 12] = std::array::from_fn(|i| {
                if i % 6 < 3 {
                    f[i / 6][i % 6]
                } else {
                    t[i / 6][i % 6 - 3]
                }
            });
            let (ve, se) = exact_pair(s, d, ft, shear5(g), opts.lubrication_cutoff);
            let flow = LinearFlow::simple_shear(g).unwrap();
            for a in 0..2 {
                let uinf = flow.velocity(&x[a]);
                for k in 0..3 {
                    assert!(
                        (v.u[a][k] - uinf[k] - ve[6 * a + k]).abs() < 1e-10,
                        "s={s} U"
                    );
                    assert!(
                        (v.omega[a][k] - flow.omega[k] - ve[6 * a + 3 + k]).abs() < 1e-10,
                        "s={s} Ω"
                    );
                }
                let s5 = sym_to_v5(&sh[a]);
                let smax = se.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                for b in 0..5 {
                    assert!((s5[b] - se[5 * a + b]).abs() < 1e-10 * smax, "s={s} S");
                }
            }
        }
    }

    #[test]
    fn golden_two_sphere_shear_and_forced() {
        // fts_assembly.md §6.7 (made with the csv scalars at the node s = 2.5, five significant
        // digits → compare at 1e-4 relative to the largest component of each quantity).
        let e = unit([1.0, 1.0, 1.0]);
        let x = [[0.0; 3], [2.5 * e[0], 2.5 * e[1], 2.5 * e[2]]];
        let res = Resistance::assemble(&x, &seq()).unwrap();
        let (v, s) = res
            .solve_with_stresslets(&[[0.0; 3]; 2], &[[0.0; 3]; 2], 1.0, &[])
            .unwrap();
        let chk = |got: &[f64], want: &[f64], what: &str| {
            let sc = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).abs() <= 1e-4 * sc,
                    "{what}: got {got:?} want {want:?}"
                );
            }
        };
        chk(&v.u[0], &[0.07004009, 0.09042619, 0.09042619], "U1");
        chk(&v.u[1], &[-0.07004009, -0.09042619, 1.35294949], "U2");
        chk(&v.omega[0], &[0.5, -0.02418692, 0.02418692], "Ω1");
        chk(&v.omega[1], &[0.5, -0.02418692, 0.02418692], "Ω2");
        for a in 0..2 {
            let sa = &s[a];
            chk(
                &[sa[0][0], sa[1][1], sa[2][2], sa[0][1], sa[0][2], sa[1][2]],
                &[
                    0.19706787,
                    -0.09853394,
                    -0.09853394,
                    1.20345012,
                    1.20345012,
                    11.33761911,
                ],
                "S",
            );
        }
        let v = res
            .solve(&[[1.0, 0.0, 0.0], [0.0; 3]], &[[0.0; 3]; 2], 0.0, &[])
            .unwrap();
        chk(
            &v.u[0],
            &[0.05148099, -0.00124712, -0.00124712],
            "U1 forced",
        );
        chk(&v.u[1], &[0.02170974, 0.00407075, 0.00407075], "U2 forced");
        chk(&v.omega[0], &[0.0, -0.00021229, 0.00021229], "Ω1 forced");
        chk(&v.omega[1], &[0.0, -0.00368579, 0.00368579], "Ω2 forced");
    }

    #[test]
    fn resistance_matches_explicit_assembly_and_is_spd() {
        // Independent construction: invert the full 11N M∞, add the scattered 22×22 pair
        // corrections, take the FU block; compare with the Schur-complement R_FU.
        let x = cluster(5, 3);
        let opts = seq();
        let res = Resistance::assemble(&x, &opts).unwrap();
        let n = x.len();
        let m = grand_mobility(&x);
        let dim = 11 * n;
        let fm = Mat::<f64>::from_fn(dim, dim, |i, j| m[i][j]);
        let inv = fm.llt(faer::Side::Lower).unwrap().inverse();
        let mut rfu = Mat::<f64>::from_fn(6 * n, 6 * n, |i, j| inv[(i, j)]);
        for p in 0..n {
            for q in p + 1..n {
                let dx: [f64; 3] = std::array::from_fn(|k| x[q][k] - x[p][k]);
                let s = dx.iter().map(|v| v * v).sum::<f64>().sqrt();
                let sc = super::super::lubrication::difference_scalars_with(
                    s,
                    opts.lubrication_cutoff,
                    &exact_scalars,
                );
                let w = super::super::lubrication::taper(s);
                let sc = PairScalars::from_array(sc.to_array().map(|v| v * w));
                let r = pair_resistance(&sc, unit(dx));
                for i in 0..12 {
                    for j in 0..12 {
                        let gi = 6 * if i < 6 { p } else { q } + i % 6;
                        let gj = 6 * if j < 6 { p } else { q } + j % 6;
                        rfu[(gi, gj)] += r[i][j];
                    }
                }
            }
        }
        let rfu_s = res.r_fu_dense();
        let scale = (0..6 * n).fold(0.0f64, |mx, i| mx.max(rfu[(i, i)].abs()));
        let mut asym = 0.0f64;
        for i in 0..6 * n {
            for j in 0..6 * n {
                assert!(
                    (rfu_s[(i, j)] - rfu[(i, j)]).abs() < 1e-9 * scale,
                    "R_FU[{i},{j}]"
                );
                asym = asym.max((rfu_s[(i, j)] - rfu_s[(j, i)]).abs());
            }
        }
        assert!(asym < 1e-12 * scale, "asymmetry {asym}");
        let ev = rfu_s.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        assert!(ev.iter().all(|&l| l > 0.0), "R_FU not positive definite");
        // Full 11N grand resistance of the same cluster is SPD too.
        let mut full = inv.clone();
        for p in 0..n {
            for q in p + 1..n {
                let dx: [f64; 3] = std::array::from_fn(|k| x[q][k] - x[p][k]);
                let s = dx.iter().map(|v| v * v).sum::<f64>().sqrt();
                let sc = super::super::lubrication::correction_scalars(s, opts.lubrication_cutoff)
                    .unwrap();
                add_pair_dense(&mut full, n, p, q, &pair_resistance(&sc, unit(dx)));
            }
        }
        let ev = full.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        assert!(
            ev.iter().all(|&l| l > 0.0),
            "grand resistance not positive definite"
        );
    }

    #[test]
    fn rotation_and_permutation_invariance() {
        let mut st = 5u64;
        let x = cluster(6, 17);
        let f = random_vectors(6, &mut st);
        let t = random_vectors(6, &mut st);
        // A general linear flow: rotate it together with the particles.
        let flow = LinearFlow {
            omega: [0.3, -0.2, 0.5],
            strain: [[0.4, 0.1, -0.3], [0.1, -0.1, 0.2], [-0.3, 0.2, -0.3]],
        };
        let res = Resistance::assemble(&x, &seq()).unwrap();
        let (v, s) = res
            .solve_linear_flow_with_stresslets(&f, &t, &flow, &[])
            .unwrap();
        let q = rotation(&mut st);
        let shift = [3.0, -1.0, 2.0];
        let xr: Vec<[f64; 3]> = x
            .iter()
            .map(|p| {
                let r = mv(&q, p);
                std::array::from_fn(|k| r[k] + shift[k])
            })
            .collect();
        let fr: Vec<[f64; 3]> = f.iter().map(|p| mv(&q, p)).collect();
        let tr: Vec<[f64; 3]> = t.iter().map(|p| mv(&q, p)).collect();
        // Rotated flow about the shifted origin: u'(x') = Q u(Qᵀ(x' − shift)); as a linear flow
        // about the origin this adds a uniform velocity −Q u(Qᵀ shift), handled by comparing
        // disturbance velocities U − u∞(x).
        let flow_r = LinearFlow {
            omega: mv(&q, &flow.omega),
            strain: qtq(&q, &flow.strain),
        };
        let res_r = Resistance::assemble(&xr, &seq()).unwrap();
        let (vr, sr) = res_r
            .solve_linear_flow_with_stresslets(&fr, &tr, &flow_r, &[])
            .unwrap();
        for a in 0..6 {
            let u0 = flow.velocity(&x[a]);
            let du: [f64; 3] = std::array::from_fn(|k| v.u[a][k] - u0[k]);
            let u0r = flow_r.velocity(&xr[a]);
            let want = mv(&q, &du);
            let wr = mv(&q, &v.omega[a]);
            let srot = qtq(&q, &s[a]);
            for k in 0..3 {
                assert!((vr.u[a][k] - u0r[k] - want[k]).abs() < 1e-11, "U rotation");
                assert!((vr.omega[a][k] - wr[k]).abs() < 1e-11, "Ω rotation");
                for l in 0..3 {
                    assert!((sr[a][k][l] - srot[k][l]).abs() < 1e-10, "S rotation");
                }
            }
        }
        // Permutation.
        let perm = [3usize, 0, 5, 1, 4, 2];
        let xp: Vec<[f64; 3]> = perm.iter().map(|&i| x[i]).collect();
        let fp: Vec<[f64; 3]> = perm.iter().map(|&i| f[i]).collect();
        let tp: Vec<[f64; 3]> = perm.iter().map(|&i| t[i]).collect();
        let resp = Resistance::assemble(&xp, &seq()).unwrap();
        let (vp, sp) = resp
            .solve_linear_flow_with_stresslets(&fp, &tp, &flow, &[])
            .unwrap();
        for (a, &i) in perm.iter().enumerate() {
            for k in 0..3 {
                assert!((vp.u[a][k] - v.u[i][k]).abs() < 1e-12);
                assert!((vp.omega[a][k] - v.omega[i][k]).abs() < 1e-12);
                for l in 0..3 {
                    assert!((sp[a][k][l] - s[i][k][l]).abs() < 1e-11);
                }
            }
        }
        // Simple shear is invariant under a rotation by π about the vorticity axis x.
        let g = 1.3;
        let vs = res.solve(&f, &t, g, &[]).unwrap();
        let qx = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
        let xq: Vec<[f64; 3]> = x.iter().map(|p| mv(&qx, p)).collect();
        let fq: Vec<[f64; 3]> = f.iter().map(|p| mv(&qx, p)).collect();
        let tq: Vec<[f64; 3]> = t.iter().map(|p| mv(&qx, p)).collect();
        let vq = velocities(&xq, &fq, &tq, g, &seq()).unwrap();
        for a in 0..6 {
            let (uw, ww) = (mv(&qx, &vs.u[a]), mv(&qx, &vs.omega[a]));
            for k in 0..3 {
                assert!(
                    (vq.u[a][k] - uw[k]).abs() < 1e-11 && (vq.omega[a][k] - ww[k]).abs() < 1e-11
                );
            }
        }
        // Parallel and sequential agree.
        let vpar = velocities(&x, &f, &t, g, &HydroOptions::default()).unwrap();
        for a in 0..6 {
            for k in 0..3 {
                assert!((vpar.u[a][k] - vs.u[a][k]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn stiffness_enters_resistance() {
        let mut st = 9u64;
        let x = cluster(4, 23);
        let res = Resistance::assemble(&x, &seq()).unwrap();
        let f = random_vectors(4, &mut st);
        let t = random_vectors(4, &mut st);
        for kscale in [50.0, -50.0] {
            // -50 makes R_FU + K indefinite (LU path); the asymmetric one also takes LU.
            let d = unit([x[1][0] - x[0][0], x[1][1] - x[0][1], x[1][2] - x[0][2]]);
            let k: [[f64; 3]; 3] = std::array::from_fn(|i| {
                std::array::from_fn(|j| kscale * d[i] * d[j] + if i == j { 0.3 } else { 0.0 })
            });
            let mut kas = k;
            kas[0][1] += 0.1;
            for kk in [k, kas] {
                let stiff = [PairStiffness { p: 0, q: 1, k: kk }];
                let v = res.solve(&f, &t, 0.5, &stiff).unwrap();
                // Residual check: (R_FU + K) V − (F,T) − R_FE ε = 0.
                let vv: Vec<f64> = (0..24)
                    .map(|i| {
                        let (a, k) = (i / 6, i % 6);
                        let fl = LinearFlow::simple_shear(0.5).unwrap();
                        if k < 3 {
                            v.u[a][k] - fl.velocity(&x[a])[k]
                        } else {
                            v.omega[a][k - 3] - fl.omega[k - 3]
                        }
                    })
                    .collect();
                let mut a = res.r_fu_dense();
                for i in 0..3 {
                    for j in 0..3 {
                        a[(i, j)] += kk[i][j];
                        a[(6 + i, 6 + j)] += kk[i][j];
                        a[(i, 6 + j)] -= kk[i][j];
                        a[(6 + i, j)] -= kk[i][j];
                    }
                }
                let rfe = dense_rfe_eps(&x, &shear5(0.5));
                for i in 0..24 {
                    let lhs: f64 = (0..24).map(|j| a[(i, j)] * vv[j]).sum();
                    let rhs = if i % 6 < 3 {
                        f[i / 6][i % 6]
                    } else {
                        t[i / 6][i % 6 - 3]
                    } + rfe[i];
                    assert!(
                        (lhs - rhs).abs() < 1e-9 * (1.0 + rhs.abs()),
                        "residual {i}: {lhs} vs {rhs}"
                    );
                }
            }
        }
        assert!(res
            .solve(
                &f,
                &t,
                0.0,
                &[PairStiffness {
                    p: 0,
                    q: 9,
                    k: [[0.0; 3]; 3]
                }]
            )
            .is_err());
    }

    #[test]
    fn batchelor_green_functions_vs_reference() {
        // relative_motion_equal.csv (5 significant digits): recipes of fts_assembly.md §5.
        let rows = [
            (2.025, 0.04345, 0.51138, 0.91204, 0.21784),
            (2.05, 0.07867, 0.53034, 0.84184, 0.19008),
            (2.1, 0.13489, 0.55639, 0.73244, 0.15555),
            (2.2, 0.21619, 0.59262, 0.58198, 0.11437),
            (2.5, 0.36070, 0.66141, 0.34765, 0.05650),
            (3.0, 0.49052, 0.72967, 0.18666, 0.02228),
            (4.0, 0.62630, 0.80440, 0.07629, 0.00525),
        ];
        for (s, g, h, a, b) in rows {
            let (ga, ha, aa, ba) = relative_motion(s);
            // Printed to 5 decimals: one unit in the last place (half for the rounding, half for
            // the reference's interpolated scalars).
            let tol = |_: f64| 1e-5;
            assert!((ga - g).abs() <= tol(g), "G({s}) = {ga} vs {g}");
            assert!((ha - h).abs() <= tol(h), "H({s}) = {ha} vs {h}");
            assert!((aa - a).abs() <= tol(a), "A({s}) = {aa} vs {a}");
            assert!((ba - b).abs() <= tol(b), "B({s}) = {ba} vs {b}");
        }
    }

    /// Batchelor–Green G, H, A, B at separation s from the solver (§5 recipes).
    fn relative_motion(s: f64) -> (f64, f64, f64, f64) {
        let x = [[0.0; 3], [s, 0.0, 0.0]];
        let res = Resistance::assemble(&x, &seq()).unwrap();
        let z = [[0.0; 3]; 2];
        let fx = res
            .solve_linear_flow(
                &[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
                &z,
                &LinearFlow {
                    omega: [0.0; 3],
                    strain: [[0.0; 3]; 3],
                },
                &[],
            )
            .unwrap();
        let fy = res
            .solve_linear_flow(
                &[[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]],
                &z,
                &LinearFlow {
                    omega: [0.0; 3],
                    strain: [[0.0; 3]; 3],
                },
                &[],
            )
            .unwrap();
        let g = 3.0 * PI * (fx.u[1][0] - fx.u[0][0]);
        let h = 3.0 * PI * (fy.u[1][1] - fy.u[0][1]);
        let ext = LinearFlow {
            omega: [0.0; 3],
            strain: [[1.0, 0.0, 0.0], [0.0, -0.5, 0.0], [0.0, 0.0, -0.5]],
        };
        let va = res.solve_linear_flow(&z, &z, &ext, &[]).unwrap();
        let a = 1.0 - (va.u[1][0] - va.u[0][0]) / s;
        let sh = LinearFlow {
            omega: [0.0, 0.0, 0.5],
            strain: [[0.0, 0.5, 0.0], [0.5, 0.0, 0.0], [0.0, 0.0, 0.0]],
        };
        let vb = res.solve_linear_flow(&z, &z, &sh, &[]).unwrap();
        let wxr = cross3(&sh.omega, &[s, 0.0, 0.0]);
        let b = 1.0 - 2.0 * (vb.u[1][1] - vb.u[0][1] - wxr[1]) / s;
        (g, h, a, b)
    }

    #[test]
    fn batchelor_green_far_field_series() {
        // Far-field series (near_field_equal.md): A ≈ 5/s³ − 8/s⁵ + 25/s⁶ …, B ≈ (16/s⁵ + …)/3,
        // G ≈ 1 − 3/(2s) + 1/s³ − 15/(4s⁴), H ≈ 1 − 3/(4s) − 1/(2s³). The truncation error of the
        // printed series is O(s⁻¹²) for A, B and O(s⁻⁵) for G, H.
        for s in [10.0, 15.0, 25.0] {
            let (g, h, a, b) = relative_motion(s);
            let aser = 5.0 / s.powi(3) - 8.0 / s.powi(5) + 25.0 / s.powi(6) - 35.0 / s.powi(8)
                + 125.0 / s.powi(9)
                - 102.0 / s.powi(10)
                + 12.5 / s.powi(11)
                + 430.0 / s.powi(12);
            let bser = (16.0 / s.powi(5) + 10.0 / s.powi(8)
                - 36.0 / s.powi(10)
                - 25.0 / s.powi(11)
                - 36.0 / s.powi(12))
                / 3.0;
            let gser = 1.0 - 1.5 / s + 1.0 / s.powi(3) - 3.75 / s.powi(4);
            let hser = 1.0 - 0.75 / s - 0.5 / s.powi(3);
            // RPY far field + pair correction: the pair correction vanishes beyond TAPER_END,
            // so A, B carry the M∞-level error there (O(s⁻⁷) relative terms: bound 30/s⁷).
            assert!(
                (a - aser).abs() < 30.0 / s.powi(7) + 1e-4 * aser,
                "A({s}) = {a} vs {aser}"
            );
            assert!(
                (b - bser).abs() < 30.0 / s.powi(7),
                "B({s}) = {b} vs {bser}"
            );
            assert!(
                (g - gser).abs() < 20.0 / s.powi(5),
                "G({s}) = {g} vs {gser}"
            );
            assert!(
                (h - hser).abs() < 20.0 / s.powi(5),
                "H({s}) = {h} vs {hser}"
            );
        }
    }

    #[test]
    fn taper_error_below_1e4_and_continuous() {
        // Error of the cut: two spheres with the tapered correction vs the exact two-sphere
        // result, for forces, torques and shear of unit size (velocities in units of the
        // isolated-sphere response 1/(6π), 1/(8π), γ̇a).
        let d = unit([0.3, -0.5, 0.8]);
        let cases: [([f64; 12], f64, f64); 5] = [
            (
                [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                0.0,
                1.0 / (6.0 * PI),
            ),
            (
                [0.0, 1.0, -0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                0.0,
                1.0 / (6.0 * PI),
            ),
            (
                [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                0.0,
                1.0 / (8.0 * PI),
            ),
            (
                [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0],
                0.0,
                1.0 / (8.0 * PI),
            ),
            ([0.0; 12], 1.0, 1.0),
        ];
        let mut worst = 0.0f64;
        let mut s = TAPER_START;
        while s <= 12.0 {
            let x = [[0.0; 3], [s * d[0], s * d[1], s * d[2]]];
            let res = Resistance::assemble(&x, &seq()).unwrap();
            for (ft, g, scale) in cases {
                let f = [[ft[0], ft[1], ft[2]], [ft[6], ft[7], ft[8]]];
                let t = [[ft[3], ft[4], ft[5]], [ft[9], ft[10], ft[11]]];
                let v = res.solve(&f, &t, g, &[]).unwrap();
                let (ve, _) = exact_pair(s, d, ft, shear5(g), 2e-4);
                let fl = LinearFlow::simple_shear(g).unwrap();
                for a in 0..2 {
                    let u0 = fl.velocity(&x[a]);
                    for k in 0..3 {
                        worst = worst.max((v.u[a][k] - u0[k] - ve[6 * a + k]).abs() / scale);
                        worst = worst
                            .max((v.omega[a][k] - fl.omega[k] - ve[6 * a + 3 + k]).abs() / scale);
                    }
                }
            }
            s += 0.25;
        }
        eprintln!("largest error caused by the lubrication cut: {worst:.3e}");
        assert!(worst <= 1e-4, "error of the lubrication cut {worst}");
        // Continuity: U(s) sampled with step 1e-4 across the taper; the largest step must be of
        // the size of the smooth slope × step (no jumps at TAPER_START or TAPER_END).
        let f = [[1.0, 0.3, 0.0], [0.0; 3]];
        let uat = |s: f64| {
            let x = [[0.0; 3], [s * d[0], s * d[1], s * d[2]]];
            let v = velocities(&x, &f, &[[0.0; 3]; 2], 1.0, &seq()).unwrap();
            [v.u[0][0], v.u[1][0], v.u[1][2], v.omega[0][1]]
        };
        let h = 1e-4;
        for s0 in [TAPER_START, TAPER_END] {
            let (a, b, c) = (uat(s0 - h), uat(s0), uat(s0 + h));
            for k in 0..4 {
                let (d1, d2) = (b[k] - a[k], c[k] - b[k]);
                // First differences agree to O(h²·U''): no kink or jump.
                assert!(
                    (d1 - d2).abs() < 1e-8,
                    "discontinuity at s={s0}: {d1} vs {d2}"
                );
            }
        }
    }

    #[test]
    fn threaded_path_equals_sequential_above_the_threshold() {
        // N ≥ PARALLEL_MIN_SPHERES takes the threaded M∞ fill (one evaluation per pair, shared
        // M_su writes) and faer's parallel algebra; the result must equal the sequential one to
        // rounding (different summation orders: 1e-9 relative).
        let n = PARALLEL_MIN_SPHERES + 10;
        let x = cluster(n, 5);
        let mut st = 3u64;
        let f = random_vectors(n, &mut st);
        let t = random_vectors(n, &mut st);
        let par = Resistance::assemble(&x, &HydroOptions::default()).unwrap();
        let sq = Resistance::assemble(&x, &seq()).unwrap();
        let (a, b) = (par.r_fu_dense(), sq.r_fu_dense());
        let scale = (0..6 * n).map(|i| b[(i, i)].abs()).fold(0.0, f64::max);
        for j in 0..6 * n {
            for i in 0..6 * n {
                assert!(
                    (a[(i, j)] - b[(i, j)]).abs() < 1e-9 * scale,
                    "R_FU[{i},{j}]"
                );
            }
        }
        let (vp, vs) = (
            par.solve(&f, &t, 0.7, &[]).unwrap(),
            sq.solve(&f, &t, 0.7, &[]).unwrap(),
        );
        // The one-shot path (R_FU factored in place) is the same arithmetic as `solve`.
        assert_eq!(velocities(&x, &f, &t, 0.7, &seq()).unwrap(), vs);
        let vmax = vs.u.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for al in 0..n {
            for k in 0..3 {
                assert!((vp.u[al][k] - vs.u[al][k]).abs() < 1e-9 * vmax);
                assert!((vp.omega[al][k] - vs.omega[al][k]).abs() < 1e-9 * vmax);
            }
        }
    }
}

#[cfg(test)]
mod profile {
    use super::*;
    #[test]
    fn mirror_lower_copies_every_strict_lower_entry() {
        for n in [1, 31, 32, 33, 70] {
            let mut a = Mat::<f64>::from_fn(n, n, |i, j| {
                if i >= j {
                    (i * 1000 + j) as f64
                } else {
                    f64::NAN
                }
            });
            mirror_lower(a.as_mut());
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(a[(i, j)], (i.max(j) * 1000 + i.min(j)) as f64);
                }
            }
        }
    }

    #[test]
    #[ignore]
    fn profile_parts() {
        let n = 200;
        let m = 6usize;
        let mut pos = Vec::new();
        'o: for i in 0..m {
            for j in 0..m {
                for k in 0..m {
                    if pos.len() == n {
                        break 'o;
                    }
                    pos.push([
                        2.05 * i as f64 + 0.01 * (j % 3) as f64,
                        2.05 * j as f64,
                        2.05 * k as f64 + 0.02 * (i % 2) as f64,
                    ]);
                }
            }
        }
        let opts = HydroOptions::default();
        let f = vec![[0.1, 0.2, 0.3]; n];
        let t = vec![[0.0; 3]; n];
        let _ = velocities(&pos, &f, &t, 1.0, &opts).unwrap();
        for _ in 0..3 {
            let t0 = std::time::Instant::now();
            let res = Resistance::assemble(&pos, &opts).unwrap();
            let t1 = t0.elapsed().as_secs_f64();
            let flow = LinearFlow::simple_shear(1.0).unwrap();
            let t3 = std::time::Instant::now();
            let _ = res.solve_linear_flow(&f, &t, &flow, &[]).unwrap();
            let ts = t3.elapsed().as_secs_f64();
            let mut y = vec![0.0; 6 * n];
            let v = vec![1.0; 6 * n];
            let t4 = std::time::Instant::now();
            res.lub_apply(&v, &mut y);
            let tl = t4.elapsed().as_secs_f64();
            eprintln!(
                "assemble {t1:.4} solve {ts:.4} lub-apply {tl:.5} pairs {} bare {:.4}",
                res.lub.len(),
                time_dense_algebra(n, true)
            );
        }
    }
}
