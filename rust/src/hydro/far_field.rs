//! Far-field FTS grand mobility M∞ (Durlofsky, Brady & Bossis 1987; SPEC §2;
//! `reference/fts_assembly.md` §1–2) and its two-body inverse R2B,∞.
//!
//! Units: a = 1, μ = 1. Symmetric traceless tensors are stored as 5-vectors in the orthonormal
//! basis Y⁽¹⁾…Y⁽⁵⁾ of `fts_assembly.md` §2.1, the same map for S (force slot) and E (velocity slot),
//! so M∞ is symmetric. Pair blocks are evaluated at max(r, 2a) (`MIN_SEPARATION`), which keeps M∞
//! SPD for touching or slightly overlapping spheres; the same clamp is used for R2B,∞.

#![allow(clippy::needless_range_loop)] // index-heavy small dense kernels

use std::f64::consts::PI;

use super::two_sphere::PairScalars;

/// Pair blocks of M∞ are evaluated at r_eff = max(r, MIN_SEPARATION) (radii).
pub const MIN_SEPARATION: f64 = 2.0;

const C0: f64 = 1.0 / (8.0 * PI);
const SQRT2: f64 = std::f64::consts::SQRT_2;

/// Self-mobility scalars: U = F/(6π), Ω = T/(8π), E = S/((20/3)π) (a = μ = 1).
pub const SELF_A: f64 = 1.0 / (6.0 * PI);
pub const SELF_C: f64 = 1.0 / (8.0 * PI);
pub const SELF_M: f64 = 3.0 / (20.0 * PI);

/// 5-vector of a symmetric traceless 3×3 tensor, v_b = Y⁽ᵇ⁾ : S (§2.1).
pub fn sym_to_v5(s: &[[f64; 3]; 3]) -> [f64; 5] {
    [
        (s[0][0] - s[1][1]) / SQRT2,
        SQRT2 * s[0][1],
        SQRT2 * s[0][2],
        SQRT2 * s[1][2],
        (1.5f64).sqrt() * s[2][2],
    ]
}

/// Symmetric traceless tensor S = Σ_b v_b Y⁽ᵇ⁾ (§2.1).
pub fn v5_to_sym(v: &[f64; 5]) -> [[f64; 3]; 3] {
    let s6 = 6f64.sqrt();
    let xx = v[0] / SQRT2 - v[4] / s6;
    let yy = -v[0] / SQRT2 - v[4] / s6;
    let zz = 2.0 * v[4] / s6;
    let xy = v[1] / SQRT2;
    let xz = v[2] / SQRT2;
    let yz = v[3] / SQRT2;
    [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
}

/// The vectors w_b = Y⁽ᵇ⁾·e and scalars q_b = e·Y⁽ᵇ⁾·e for a unit vector e. Every projected
/// block of this module is a combination of these (Π⁰_bc = (3/2) q_b q_c,
/// Π¹_bc = 2 w_b·w_c − 2 q_b q_c).
pub(crate) fn basis_contractions(e: &[f64; 3]) -> ([[f64; 3]; 5], [f64; 5]) {
    let [x, y, z] = *e;
    let s6 = 6f64.sqrt();
    let w = [
        [x / SQRT2, -y / SQRT2, 0.0],
        [y / SQRT2, x / SQRT2, 0.0],
        [z / SQRT2, 0.0, x / SQRT2],
        [0.0, z / SQRT2, y / SQRT2],
        [-x / s6, -y / s6, 2.0 * z / s6],
    ];
    let q = std::array::from_fn(|b| w[b][0] * x + w[b][1] * y + w[b][2] * z);
    (w, q)
}

#[inline]
pub(crate) fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub(crate) fn cross3(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// 5×5 combination x Π⁰ + y Π¹ + z Π² on axis e, in the 5-basis, with
/// Π⁰_bc = 3/2 q_b q_c, Π¹_bc = 2 w_b·w_c − 2 q_b q_c, Π² = I − Π⁰ − Π¹; i.e.
/// z δ_bc + (3/2 x − 2y + z/2) q_b q_c + 2(y − z) w_b·w_c (symmetric: 15 entries evaluated).
pub(crate) fn projector_combination(
    w: &[[f64; 3]; 5],
    q: &[f64; 5],
    x: f64,
    y: f64,
    z: f64,
) -> [[f64; 5]; 5] {
    let cq = 1.5 * x - 2.0 * y + 0.5 * z;
    let cw = 2.0 * (y - z);
    let mut m = [[0.0; 5]; 5];
    for b in 0..5 {
        for c in 0..=b {
            let v = cq * q[b] * q[c] + cw * dot3(&w[b], &w[c]);
            m[b][c] = v;
            m[c][b] = v;
        }
        m[b][b] += z;
    }
    m
}

/// Pair blocks of M∞ for row sphere α and column sphere β ≠ α, r = x_α − x_β (§1.3).
/// `b̃ = b` (same expression), and the E-row blocks follow from g = −g̃ᵀ, h = +h̃ᵀ (§1.4, T4).
#[derive(Debug, Clone, Copy)]
pub struct PairMobility {
    /// a (U_α ← F_β)
    pub a: [[f64; 3]; 3],
    /// b̃ (U_α ← T_β); also b (Ω_α ← F_β)
    pub bt: [[f64; 3]; 3],
    /// c (Ω_α ← T_β)
    pub c: [[f64; 3]; 3],
    /// G̃ (U_α ← S_β), 3×5
    pub gt: [[f64; 5]; 3],
    /// H̃ (Ω_α ← S_β), 3×5
    pub ht: [[f64; 5]; 3],
    /// m (E_α ← S_β), 5×5 symmetric
    pub m: [[f64; 5]; 5],
}

/// Evaluate the §1.3 pair blocks at r = x_α − x_β, clamped to |r| ≥ `MIN_SEPARATION`.
/// `r` must be non-zero.
pub fn pair_mobility(r: [f64; 3]) -> PairMobility {
    let rn = dot3(&r, &r).sqrt();
    let e = [r[0] / rn, r[1] / rn, r[2] / rn];
    let rr = rn.max(MIN_SEPARATION);
    let (r2, r3) = (rr * rr, rr * rr * rr);
    let (r4, r5) = (r2 * r2, r2 * r3);
    let mut a = [[0.0; 3]; 3];
    let mut bt = [[0.0; 3]; 3];
    let mut c = [[0.0; 3]; 3];
    let ad = C0 * (1.0 / rr + 2.0 / (3.0 * r3));
    let ae = C0 * (1.0 / rr - 2.0 / r3);
    let cc = C0 / (2.0 * r3);
    let bb = C0 / r2;
    for i in 0..3 {
        for j in 0..3 {
            let d = if i == j { 1.0 } else { 0.0 };
            a[i][j] = ad * d + ae * e[i] * e[j];
            c[i][j] = cc * (3.0 * e[i] * e[j] - d);
        }
    }
    // b̃_ij = c0 ε_ijk e_k / r²
    bt[0][1] = bb * e[2];
    bt[1][0] = -bb * e[2];
    bt[0][2] = -bb * e[1];
    bt[2][0] = bb * e[1];
    bt[1][2] = bb * e[0];
    bt[2][1] = -bb * e[0];

    let (w, q) = basis_contractions(&e);
    let g1 = C0 * (3.0 / r2 - 8.0 / r4);
    let g2 = C0 * 16.0 / (5.0 * r4);
    let h1 = 3.0 * C0 / r3;
    let mut gt = [[0.0; 5]; 3];
    let mut ht = [[0.0; 5]; 3];
    for b in 0..5 {
        let wxe = cross3(&w[b], &e);
        for i in 0..3 {
            gt[i][b] = g1 * q[b] * e[i] + g2 * w[b][i];
            ht[i][b] = h1 * wxe[i];
        }
    }
    let l0 = C0 * (-6.0 / r3 + 72.0 / (5.0 * r5));
    let l1 = C0 * (3.0 / r3 - 48.0 / (5.0 * r5));
    let l2 = C0 * (12.0 / (5.0 * r5));
    let m = projector_combination(&w, &q, l0, l1, l2);
    PairMobility {
        a,
        bt,
        c,
        gt,
        ht,
        m,
    }
}

impl PairMobility {
    /// The 11×11 block [rows U_α, Ω_α, E_α] × [cols F_β, T_β, S_β].
    pub fn block11(&self) -> [[f64; 11]; 11] {
        let mut m = [[0.0; 11]; 11];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] = self.a[i][j];
                m[i][3 + j] = self.bt[i][j];
                m[3 + i][j] = self.bt[i][j];
                m[3 + i][3 + j] = self.c[i][j];
            }
            for b in 0..5 {
                m[i][6 + b] = self.gt[i][b];
                m[3 + i][6 + b] = self.ht[i][b];
                m[6 + b][i] = -self.gt[i][b];
                m[6 + b][3 + i] = self.ht[i][b];
            }
        }
        for b in 0..5 {
            for c in 0..5 {
                m[6 + b][6 + c] = self.m[b][c];
            }
        }
        m
    }
}

/// Dense M∞ (11N×11N) in the layout [U₁,Ω₁,…,U_N,Ω_N | E₁,…,E_N] × [F₁,T₁,… | S₁,…] (§2.4).
/// Row-major `Vec<Vec<f64>>`; meant for tests and small systems (the solver assembles the
/// blocks in place).
pub fn grand_mobility(positions: &[[f64; 3]]) -> Vec<Vec<f64>> {
    let n = positions.len();
    let dim = 11 * n;
    let mut m = vec![vec![0.0; dim]; dim];
    let idx = |alpha: usize, k: usize| {
        if k < 6 {
            6 * alpha + k
        } else {
            6 * n + 5 * alpha + k - 6
        }
    };
    for alpha in 0..n {
        for k in 0..3 {
            m[idx(alpha, k)][idx(alpha, k)] = SELF_A;
            m[idx(alpha, 3 + k)][idx(alpha, 3 + k)] = SELF_C;
        }
        for b in 0..5 {
            m[idx(alpha, 6 + b)][idx(alpha, 6 + b)] = SELF_M;
        }
        for beta in 0..n {
            if beta == alpha {
                continue;
            }
            let r = std::array::from_fn(|k| positions[alpha][k] - positions[beta][k]);
            let blk = pair_mobility(r).block11();
            for (i, row) in blk.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    m[idx(alpha, i)][idx(beta, j)] = *v;
                }
            }
        }
    }
    m
}

/// Index of a pair-vector component in the 22-ordering [U₁,Ω₁,U₂,Ω₂ | E₁,E₂] used by the
/// 22×22 pair matrices of this module and of `lubrication`.
#[inline]
pub fn pair_index(sphere: usize, k: usize) -> usize {
    if k < 6 {
        6 * sphere + k
    } else {
        12 + 5 * sphere + k - 6
    }
}

/// The 22×22 far-field mobility of two spheres, sphere 1 at the origin, sphere 2 at `x2`.
pub fn pair_grand_mobility(x2: [f64; 3]) -> [[f64; 22]; 22] {
    let mut m = [[0.0; 22]; 22];
    for sph in 0..2 {
        for k in 0..3 {
            m[pair_index(sph, k)][pair_index(sph, k)] = SELF_A;
            m[pair_index(sph, 3 + k)][pair_index(sph, 3 + k)] = SELF_C;
        }
        for b in 0..5 {
            m[pair_index(sph, 6 + b)][pair_index(sph, 6 + b)] = SELF_M;
        }
    }
    let b12 = pair_mobility([-x2[0], -x2[1], -x2[2]]).block11();
    for i in 0..11 {
        for j in 0..11 {
            m[pair_index(0, i)][pair_index(1, j)] = b12[i][j];
            m[pair_index(1, j)][pair_index(0, i)] = b12[i][j];
        }
    }
    m
}

/// In-place inverse of a small SPD matrix by Cholesky (returns None if not SPD).
#[cfg(test)]
pub(crate) fn spd_inverse<const D: usize>(a: &[[f64; D]; D]) -> Option<[[f64; D]; D]> {
    let mut l = [[0.0; D]; D];
    for j in 0..D {
        let mut d = a[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        l[j][j] = d;
        for i in j + 1..D {
            let mut v = a[i][j];
            for k in 0..j {
                v -= l[i][k] * l[j][k];
            }
            l[i][j] = v / d;
        }
    }
    // inverse of L (lower), then A⁻¹ = L⁻ᵀ L⁻¹
    let mut li = [[0.0; D]; D];
    for j in 0..D {
        li[j][j] = 1.0 / l[j][j];
        for i in j + 1..D {
            let mut v = 0.0;
            for k in j..i {
                v -= l[i][k] * li[k][j];
            }
            li[i][j] = v / l[i][i];
        }
    }
    let mut inv = [[0.0; D]; D];
    for i in 0..D {
        for j in 0..=i {
            let mut v = 0.0;
            for k in i..D {
                v += li[k][i] * li[k][j];
            }
            inv[i][j] = v;
            inv[j][i] = v;
        }
    }
    Some(inv)
}

/// Read the 22 resistance scalars off a 22×22 pair resistance matrix built with sphere 1 at the
/// origin and sphere 2 on +x (d = e_x), following `fts_assembly.md` §3.5.
pub fn read_pair_scalars(r: &[[f64; 22]; 22]) -> PairScalars {
    let (ka, kb, kc, km) = (6.0 * PI, 4.0 * PI, 8.0 * PI, 20.0 * PI / 3.0);
    let f1 = |k: usize| pair_index(0, k);
    let stress = |q: usize, col: usize| -> [[f64; 3]; 3] {
        let v: [f64; 5] = std::array::from_fn(|b| r[f1(6 + b)][pair_index(q, col)]);
        v5_to_sym(&v)
    };
    let third = 1.0 / 3.0;
    let t0 = sym_to_v5(&[
        [2.0 * third, 0.0, 0.0],
        [0.0, -third, 0.0],
        [0.0, 0.0, -third],
    ]);
    let t0: [f64; 5] = std::array::from_fn(|b| t0[b] / (2.0f64 / 3.0).sqrt());
    let t1 = sym_to_v5(&[[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
    let t1: [f64; 5] = std::array::from_fn(|b| t1[b] / SQRT2);
    let t2 = sym_to_v5(&[[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]);
    let t2: [f64; 5] = std::array::from_fn(|b| t2[b] / SQRT2);
    let quad = |q: usize, t: &[f64; 5]| -> f64 {
        let mut v = 0.0;
        for b in 0..5 {
            for c in 0..5 {
                v += t[b] * r[f1(6 + b)][pair_index(q, 6 + c)] * t[c];
            }
        }
        v / km
    };
    let mut out = [0.0; 22];
    for q in 0..2 {
        out[q] = r[f1(0)][pair_index(q, 0)] / ka; // XA
        out[2 + q] = r[f1(1)][pair_index(q, 1)] / ka; // YA
        out[4 + q] = r[f1(4)][pair_index(q, 2)] / kb; // YB
        out[6 + q] = r[f1(3)][pair_index(q, 3)] / kc; // XC
        out[8 + q] = r[f1(4)][pair_index(q, 4)] / kc; // YC
        let sx = stress(q, 0);
        out[10 + q] = (sx[0][0] * 2.0 / 3.0 - (sx[1][1] + sx[2][2]) / 3.0) * 1.5 / kb; // XG
        out[12 + q] = stress(q, 1)[0][1] / kb; // YG
        out[14 + q] = -stress(q, 4)[0][2] / kc; // YH
        out[16 + q] = quad(q, &t0); // XM
        out[18 + q] = quad(q, &t1); // YM
        out[20 + q] = quad(q, &t2); // ZM
    }
    PairScalars::from_array(out)
}

/// R2B,∞ scalars: the 22 resistance scalars of the inverse of the two-body M∞ at s = r/a
/// (with the same `MIN_SEPARATION` clamp as the global M∞; T9 of `fts_assembly.md`).
///
/// With the line of centres along e_x the 22×22 matrix is block diagonal (the axisymmetric
/// modes do not couple), so it is inverted block by block (`AXIAL_BLOCKS`); this equals the
/// full inverse to rounding (tested) at a fraction of its cost.
pub fn pair_scalars_far(s: f64) -> PairScalars {
    let m = pair_grand_mobility([s, 0.0, 0.0]);
    let r = block_spd_inverse(&m, axial_blocks())
        .expect("two-body M∞ is SPD for s > 0 with the r ≥ 2a clamp");
    read_pair_scalars(&r)
}

/// Index groups of the two-body grand mobility with d = e_x that do not couple to each other:
/// connected components of its nonzero pattern, taken over several separations.
fn axial_blocks() -> &'static [Vec<usize>] {
    static BLOCKS: std::sync::OnceLock<Vec<Vec<usize>>> = std::sync::OnceLock::new();
    BLOCKS.get_or_init(|| {
        let mut parent: Vec<usize> = (0..22).collect();
        fn root(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for s in [2.0, 2.37, 3.1, 4.6, 7.9] {
            let m = pair_grand_mobility([s, 0.0, 0.0]);
            for i in 0..22 {
                for j in 0..22 {
                    if m[i][j] != 0.0 {
                        let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                        parent[a] = b;
                    }
                }
            }
        }
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut label = [usize::MAX; 22];
        for i in 0..22 {
            let r = root(&mut parent, i);
            if label[r] == usize::MAX {
                label[r] = groups.len();
                groups.push(Vec::new());
            }
            groups[label[r]].push(i);
        }
        groups
    })
}

/// Inverse of an SPD matrix whose nonzeros lie inside the diagonal blocks `groups` (a
/// partition of the indices): Cholesky and inverse of each block.
fn block_spd_inverse<const D: usize>(
    a: &[[f64; D]; D],
    groups: &[Vec<usize>],
) -> Option<[[f64; D]; D]> {
    let mut out = [[0.0; D]; D];
    for g in groups {
        let k = g.len();
        // Cholesky L of the block (row-major k×k), then L⁻¹, then L⁻ᵀ L⁻¹.
        let mut l = vec![0.0; k * k];
        for j in 0..k {
            let mut d = a[g[j]][g[j]];
            for t in 0..j {
                d -= l[j * k + t] * l[j * k + t];
            }
            if d <= 0.0 || !d.is_finite() {
                return None;
            }
            let d = d.sqrt();
            l[j * k + j] = d;
            for i in j + 1..k {
                let mut v = a[g[i]][g[j]];
                for t in 0..j {
                    v -= l[i * k + t] * l[j * k + t];
                }
                l[i * k + j] = v / d;
            }
        }
        let mut li = vec![0.0; k * k];
        for j in 0..k {
            li[j * k + j] = 1.0 / l[j * k + j];
            for i in j + 1..k {
                let mut v = 0.0;
                for t in j..i {
                    v -= l[i * k + t] * li[t * k + j];
                }
                li[i * k + j] = v / l[i * k + i];
            }
        }
        for i in 0..k {
            for j in 0..=i {
                let v: f64 = (i..k).map(|t| li[t * k + i] * li[t * k + j]).sum();
                out[g[i]][g[j]] = v;
                out[g[j]][g[i]] = v;
            }
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn block_inverse_equals_full_inverse() {
        // The axial blocks partition all 22 indices, the matrix has no entry between blocks,
        // and the blockwise inverse equals the dense one (rounding: 1e-12 of the largest entry).
        let groups = axial_blocks();
        let mut seen = [false; 22];
        for g in groups {
            for &i in g {
                assert!(!seen[i]);
                seen[i] = true;
            }
        }
        assert!(seen.iter().all(|&v| v) && groups.len() > 1);
        for s in [1.5, 2.0, 2.0001, 2.05, 2.6, 3.3, 5.0, 7.99, 12.0, 40.0] {
            let m = pair_grand_mobility([s, 0.0, 0.0]);
            let full = spd_inverse(&m).unwrap();
            let blk = block_spd_inverse(&m, groups).unwrap();
            let scale = full.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
            for i in 0..22 {
                for j in 0..22 {
                    assert!(
                        (full[i][j] - blk[i][j]).abs() <= 1e-12 * scale,
                        "s = {s}: [{i}][{j}] {} vs {}",
                        full[i][j],
                        blk[i][j]
                    );
                }
            }
        }
    }

    #[test]
    fn golden_pair_blocks_at_r3() {
        // fts_assembly.md §6.7 (8 significant digits printed → 1e-8 absolute).
        let p = pair_mobility([0.0, 0.0, 3.0]);
        let t = 1e-8;
        assert!(close(p.a[0][0], 0.01424535, t) && close(p.a[1][1], 0.01424535, t));
        assert!(close(p.a[2][2], 0.02456095, t) && p.a[0][1].abs() < 1e-15);
        assert!(close(p.bt[0][1], 0.00442097, t) && close(p.bt[1][0], -0.00442097, t));
        assert!(close(p.c[0][0], -0.00073683, t) && close(p.c[2][2], 0.00147366, t));
        assert!(close(p.gt[0][2], 0.0011115, 1e-7) && close(p.gt[1][3], 0.0011115, 1e-7));
        assert!(close(p.gt[2][4], 0.00890394, t));
        assert!(close(p.ht[0][3], 0.0031261, 1e-7) && close(p.ht[1][2], -0.0031261, 1e-7));
        let md = [0.00039298, 0.00039298, 0.00284907, 0.00284907, -0.00648409];
        for b in 0..5 {
            for c in 0..5 {
                let want = if b == c { md[b] } else { 0.0 };
                assert!(close(p.m[b][c], want, t), "m[{b}][{c}] = {}", p.m[b][c]);
            }
        }
        // Every other component of the golden blocks is zero.
        let nz =
            |i: usize, b: usize| (i == 0 && b == 2) || (i == 1 && b == 3) || (i == 2 && b == 4);
        for i in 0..3 {
            for b in 0..5 {
                if !nz(i, b) {
                    assert!(p.gt[i][b].abs() < 1e-15);
                }
            }
        }
    }

    #[test]
    fn closed_form_table_components() {
        // §1.3 table entries for e = e_z at ρ = 2.7.
        let rho: f64 = 2.7;
        let p = pair_mobility([0.0, 0.0, rho]);
        let t = 1e-14;
        assert!(close(
            p.a[0][0],
            (rho * rho / 8.0 + 1.0 / 12.0) / (PI * rho.powi(3)),
            t
        ));
        assert!(close(
            p.a[2][2],
            (rho * rho / 4.0 - 1.0 / 6.0) / (PI * rho.powi(3)),
            t
        ));
        // g̃ on S = e e − δ/3 (5-vector: v5 = √(3/2)·(2/3))
        let s = sym_to_v5(&[
            [-1.0 / 3.0, 0.0, 0.0],
            [0.0, -1.0 / 3.0, 0.0],
            [0.0, 0.0, 2.0 / 3.0],
        ]);
        let uz: f64 = (0..5).map(|b| p.gt[2][b] * s[b]).sum();
        assert!(close(
            uz,
            (5.0 * rho * rho - 8.0) / (20.0 * PI * rho.powi(4)),
            t
        ));
        // m, E_xy for S = e_x e_y + e_y e_x
        let s = sym_to_v5(&[[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
        let ev: [f64; 5] = std::array::from_fn(|b| (0..5).map(|c| p.m[b][c] * s[c]).sum());
        let e = v5_to_sym(&ev);
        assert!(close(e[0][1], 3.0 / (10.0 * PI * rho.powi(5)), t));
        // h via the E rows of the 11-block: E_xz for T = e_y equals −3/(16πρ³)
        let blk = p.block11();
        let ev: [f64; 5] = std::array::from_fn(|b| blk[6 + b][4]);
        assert!(close(
            v5_to_sym(&ev)[0][2],
            -3.0 / (16.0 * PI * rho.powi(3)),
            t
        ));
        // g: E_zz for F = e_z equals (8 − 5ρ²)/(20πρ⁴)
        let ev: [f64; 5] = std::array::from_fn(|b| blk[6 + b][2]);
        assert!(close(
            v5_to_sym(&ev)[2][2],
            (8.0 - 5.0 * rho * rho) / (20.0 * PI * rho.powi(4)),
            t
        ));
    }

    #[test]
    fn basis_round_trip() {
        let v = [0.3, -1.2, 0.7, 2.0, -0.4];
        let s = v5_to_sym(&v);
        assert!((s[0][0] + s[1][1] + s[2][2]).abs() < 1e-15);
        let w = sym_to_v5(&s);
        for b in 0..5 {
            assert!(close(v[b], w[b], 1e-15));
        }
    }

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*state >> 11) as f64) / ((1u64 << 53) as f64)
    }

    #[test]
    fn grand_mobility_symmetric_positive_definite() {
        // Random non-overlapping cluster with some touching pairs.
        let mut st = 7u64;
        let mut pos: Vec<[f64; 3]> = vec![[0.0; 3]];
        while pos.len() < 12 {
            let base = pos[(lcg(&mut st) * pos.len() as f64) as usize];
            let (th, ph) = (lcg(&mut st) * PI, lcg(&mut st) * 2.0 * PI);
            let dist = 2.0 + 1e-3 * lcg(&mut st);
            let c = [
                base[0] + dist * th.sin() * ph.cos(),
                base[1] + dist * th.sin() * ph.sin(),
                base[2] + dist * th.cos(),
            ];
            let ok = pos.iter().all(|p| {
                let d: f64 = (0..3).map(|k| (p[k] - c[k]).powi(2)).sum();
                d.sqrt() >= 2.0
            });
            if ok {
                pos.push(c);
            }
        }
        let m = grand_mobility(&pos);
        let n = m.len();
        let mut fm = faer::Mat::<f64>::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                assert!((m[i][j] - m[j][i]).abs() < 1e-17, "asymmetry at {i},{j}");
                fm[(i, j)] = m[i][j];
            }
        }
        let ev = fm.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        let lmin = ev.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(lmin > 1e-3, "smallest eigenvalue {lmin}");
    }

    #[test]
    fn far_pair_scalars_golden() {
        // fts_assembly.md §6.7 R2B,∞ table (6 significant digits printed).
        let rows: [(f64, [f64; 22]); 3] = [
            (
                2.5,
                [
                    1.59208, -0.921661, 1.15692, -0.394993, -0.116629, 0.288728, 1.00411,
                    -0.0642632, 1.04082, 0.0429665, 0.57382, -0.823815, 0.0382013, -0.065582,
                    0.00171865, 0.0851216, 1.15647, 0.29627, 1.02513, -0.0781476, 1.00042,
                    -0.0204886,
                ],
            ),
            (
                3.0,
                [
                    1.3467,
                    -0.650029,
                    1.09033,
                    -0.296162,
                    -0.0559593,
                    0.184329,
                    1.00137,
                    -0.0370879,
                    1.01592,
                    0.0218884,
                    0.290711,
                    -0.500847,
                    0.0141357,
                    -0.028669,
                    -0.000304633,
                    0.0475123,
                    1.06908,
                    0.171742,
                    1.00942,
                    -0.0599878,
                    1.00007,
                    -0.00823101,
                ],
            ),
            (
                4.0,
                [
                    1.16714,
                    -0.425434,
                    1.04303,
                    -0.204373,
                    -0.0203222,
                    0.0980956,
                    1.00024,
                    -0.0156288,
                    1.00405,
                    0.00847015,
                    0.106559,
                    -0.253269,
                    0.00324872,
                    -0.00844411,
                    -0.000193779,
                    0.0196694,
                    1.01914,
                    0.0736711,
                    1.00195,
                    -0.0312998,
                    1.0,
                    -0.00195313,
                ],
            ),
        ];
        for (s, want) in rows {
            let got = pair_scalars_far(s).to_array();
            for k in 0..22 {
                // 6 significant digits: relative 1e-5, absolute floor 1e-9.
                let tol = 1e-5 * want[k].abs() + 1e-9;
                assert!(
                    close(got[k], want[k], tol),
                    "s={s} {}: got {} want {}",
                    PairScalars::NAMES[k],
                    got[k],
                    want[k]
                );
            }
        }
    }

    #[test]
    fn far_pair_scalars_clamped_and_isolated_limit() {
        // Below 2a the pair blocks are clamped: scalars at s = 1.9 equal those at s = 2.
        let (a, b) = (
            pair_scalars_far(1.9).to_array(),
            pair_scalars_far(2.0).to_array(),
        );
        for k in 0..22 {
            assert!(close(a[k], b[k], 1e-12));
        }
        let f = pair_scalars_far(1e4);
        assert!(close(f.x11a, 1.0, 1e-7) && close(f.z11m, 1.0, 1e-7) && f.x12a.abs() < 2e-4);
    }
}
