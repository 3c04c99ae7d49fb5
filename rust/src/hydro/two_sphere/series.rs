//! Twin-multipole recurrences for two equal spheres (λ = 1) and the coefficients of the uniformly
//! valid form (`reference/two_sphere_series.md` §1, §1e, §3; Jeffrey & Onishi 1984, Jeffrey 1992,
//! with Townsend's corrections, arXiv:1802.08226).
//!
//! [`s_coefficients`] runs the recurrences to level K and returns the λ = 1 sums S_k of the 11
//! families; [`d_coefficients`] turns them into the regular parts d_m of the 22 scalars
//! (F = σ[g1 B1 + g2 B2 + g3 B3 + Σ d_m x^m], x = 2/s). The committed table
//! `two_sphere/coeffs.rs` is produced from these functions by `gen_two_sphere_coeffs`.

use rayon::prelude::*;

/// The 11 coefficient families, in lane order of the tables.
pub const FAMILY_NAMES: [&str; 11] = [
    "XA", "YA", "YB", "XC", "YC", "XG", "YG", "YH", "XM", "YM", "ZM",
];

/// One scalar function: its family (lane), parity of the powers of 1/s, sign σ and the
/// sign-stripped near-contact coefficients (g1, g2, g3) of G = F/σ ≈ g1/ξ + g2 ln(1/ξ) + A + g3 ξ ln(1/ξ)
/// (reference §2 sign table, §3 coefficient table).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalarDef {
    pub name: &'static str,
    pub family: usize,
    pub odd: bool,
    pub sigma: f64,
    pub g: [f64; 3],
}

const fn def(name: &'static str, family: usize, odd: bool, sigma: f64, g: [f64; 3]) -> ScalarDef {
    ScalarDef {
        name,
        family,
        odd,
        sigma,
        g,
    }
}

/// The 22 scalars in the order of `PairScalars::NAMES`.
pub const SCALARS: [ScalarDef; 22] = [
    def("X11A", 0, false, 1.0, [1.0 / 4.0, 9.0 / 40.0, 3.0 / 112.0]),
    def("X12A", 0, true, -1.0, [1.0 / 4.0, 9.0 / 40.0, 3.0 / 112.0]),
    def("Y11A", 1, false, 1.0, [0.0, 1.0 / 6.0, 0.0]),
    def("Y12A", 1, true, -1.0, [0.0, 1.0 / 6.0, 0.0]),
    def("Y11B", 2, true, 1.0, [0.0, -1.0 / 4.0, -1.0 / 8.0]),
    def("Y12B", 2, false, -1.0, [0.0, -1.0 / 4.0, -1.0 / 8.0]),
    def("X11C", 3, false, 1.0, [0.0, 0.0, -1.0 / 8.0]),
    def("X12C", 3, true, -1.0, [0.0, 0.0, -1.0 / 8.0]),
    def("Y11C", 4, false, 1.0, [0.0, 1.0 / 5.0, 47.0 / 250.0]),
    def("Y12C", 4, true, 1.0, [0.0, 1.0 / 20.0, 31.0 / 500.0]),
    def(
        "X11G",
        5,
        true,
        1.0,
        [3.0 / 8.0, 27.0 / 80.0, 117.0 / 560.0],
    ),
    def(
        "X12G",
        5,
        false,
        -1.0,
        [3.0 / 8.0, 27.0 / 80.0, 117.0 / 560.0],
    ),
    def("Y11G", 6, true, 1.0, [0.0, 1.0 / 8.0, 1.0 / 16.0]),
    def("Y12G", 6, false, -1.0, [0.0, 1.0 / 8.0, 1.0 / 16.0]),
    def("Y11H", 7, false, 1.0, [0.0, 1.0 / 40.0, 137.0 / 2000.0]),
    def("Y12H", 7, true, 1.0, [0.0, 1.0 / 10.0, 113.0 / 2000.0]),
    def(
        "X11M",
        8,
        false,
        1.0,
        [3.0 / 20.0, 27.0 / 200.0, 353.0 / 2800.0],
    ),
    def(
        "X12M",
        8,
        true,
        1.0,
        [3.0 / 20.0, 27.0 / 200.0, 493.0 / 2800.0],
    ),
    def("Y11M", 9, false, 1.0, [0.0, 3.0 / 25.0, 57.0 / 2500.0]),
    def("Y12M", 9, true, 1.0, [0.0, 3.0 / 100.0, 333.0 / 2500.0]),
    def("Z11M", 10, false, 1.0, [0.0, 0.0, -3.0 / 40.0]),
    def("Z12M", 10, true, -1.0, [0.0, 0.0, -3.0 / 40.0]),
];

/// Recurrence family (reference §1a–1d).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Family {
    /// Axisymmetric μ = 0 (§1a), P = V = δ_{n,n0} at level 0.
    Xa { n0: usize },
    /// Transverse μ = 1 (§1b): type a (P = δ_{n1}), c (Q = δ_{n1}) or m (P = δ_{n2}).
    Ya { p_init: usize, q_init: usize },
    /// μ = 2 (§1c), n, m ≥ 2, P = δ_{n2}.
    Zm,
    /// Toroidal μ = 0 (§1d), Q only, Q = δ_{n1}.
    Xc,
}

/// Storage of one array X_{npq} (levels k = p + q ≤ K, n ≤ K − k + 2), arranged in blocks of
/// fixed (q, t = n + p) that are contiguous in n: every m-sum of the recurrences reads a
/// contiguous run X_{m, t−m, q} (m = n_min ..= t). Blocks exist for q + t ≤ K + 2.
struct Tri {
    n_min: usize,
    /// Row stride of `offsets` (t index).
    stride: usize,
    /// Start of block (q, t) at `offsets[q * stride + t]`, entry n at `+ (n − n_min)`.
    offsets: Vec<usize>,
    data: Vec<f64>,
}

impl Tri {
    fn new(k_max: usize, n_min: usize) -> Self {
        let stride = k_max + 3;
        let mut offsets = vec![usize::MAX; (k_max + 1) * stride];
        let mut off = 0;
        for q in 0..=k_max {
            for t in n_min..=(k_max + 2 - q) {
                offsets[q * stride + t] = off;
                off += t + 1 - n_min;
            }
        }
        Self {
            n_min,
            stride,
            offsets,
            data: vec![0.0; off],
        }
    }

    /// The contiguous run X_{m, t−m, q} for m = n_min ..= t.
    #[inline(always)]
    fn block(&self, q: usize, t: usize) -> &[f64] {
        let o = self.offsets[q * self.stride + t];
        &self.data[o..o + t + 1 - self.n_min]
    }

    /// Position of X_{n,p,q}: block (q, n + p), entry n.
    #[inline(always)]
    fn index(&self, n: usize, p: usize, q: usize) -> usize {
        self.offsets[q * self.stride + n + p] + (n - self.n_min)
    }

    fn get(&self, n: usize, p: usize, q: usize) -> f64 {
        self.data[self.index(n, p, q)]
    }
}

/// Σ_j c[j] x[j] over the common length, in a fixed order (four partial sums).
#[inline(always)]
fn dot(c: &[f64], x: &[f64]) -> f64 {
    let n = c.len().min(x.len());
    let (c, x) = (&c[..n], &x[..n]);
    let mut acc = [0.0f64; 4];
    let mut cc = c.chunks_exact(4);
    let mut xc = x.chunks_exact(4);
    for (a, b) in (&mut cc).zip(&mut xc) {
        for j in 0..4 {
            acc[j] += a[j] * b[j];
        }
    }
    let mut tail = 0.0;
    for (a, b) in cc.remainder().iter().zip(xc.remainder()) {
        tail += a * b;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Binomial coefficients C(a, b) for a ≤ a_max, as f64 (Pascal's triangle).
struct Binom {
    rows: Vec<Vec<f64>>,
}

impl Binom {
    fn new(a_max: usize) -> Self {
        let mut rows: Vec<Vec<f64>> = Vec::with_capacity(a_max + 1);
        for a in 0..=a_max {
            let mut row = vec![1.0; a + 1];
            for b in 1..a {
                row[b] = rows[a - 1][b - 1] + rows[a - 1][b];
            }
            rows.push(row);
        }
        Self { rows }
    }
    fn c(&self, a: usize, b: usize) -> f64 {
        if b > a {
            0.0
        } else {
            self.rows[a][b]
        }
    }
}

/// Precomputed products C(n+m, n+μ)·coefficient(n, m) for the recurrences of one family.
struct Coef {
    /// Row stride (m index).
    w: usize,
    /// α-term (multiplies P_{m,q−m,p−n+1}).
    a: Vec<f64>,
    /// β-term (multiplies P_{m,q−m,p−n−1}).
    b: Vec<f64>,
    /// γ-term (multiplies V_{m,q−m−2,p−n+1}).
    g: Vec<f64>,
    /// δ-term (multiplies Q_{m,q−m−1,p−n+1}).
    d: Vec<f64>,
    /// V-recurrence term (multiplies P_{m,q−m,p−n−1}).
    v: Vec<f64>,
    /// Q-recurrence, Q_{m,q−m−1,p−n} term.
    qq: Vec<f64>,
    /// Q-recurrence, P_{m,q−m,p−n} term.
    qp: Vec<f64>,
}

impl Coef {
    fn new(fam: Family, k_max: usize, binom: &Binom) -> Self {
        let nn = k_max + 3;
        let w = k_max + 1;
        let mut c = Self {
            w,
            a: vec![0.0; nn * w],
            b: vec![0.0; nn * w],
            g: vec![0.0; nn * w],
            d: vec![0.0; nn * w],
            v: vec![0.0; nn * w],
            qq: vec![0.0; nn * w],
            qp: vec![0.0; nn * w],
        };
        for n in 1..nn {
            for m in 1..w {
                let (nf, mf) = (n as f64, m as f64);
                let i = n * w + m;
                let beta = nf * (2.0 * nf - 1.0) / (2.0 * (nf + 1.0));
                let gamma = nf * (4.0 * nf * nf - 1.0) / (2.0 * (nf + 1.0) * (2.0 * mf + 1.0));
                let vcoef = 2.0 * nf / ((nf + 1.0) * (2.0 * nf + 3.0));
                match fam {
                    Family::Xa { .. } => {
                        let bc = binom.c(n + m, n);
                        let alpha = nf * (2.0 * nf + 1.0) * (2.0 * nf * mf - nf - mf + 2.0)
                            / (2.0 * (nf + 1.0) * (2.0 * mf - 1.0) * (nf + mf));
                        c.a[i] = bc * alpha;
                        c.b[i] = -bc * beta;
                        c.g[i] = -bc * gamma;
                        c.v[i] = -bc * vcoef;
                    }
                    Family::Ya { .. } => {
                        let bc = binom.c(n + m, n + 1);
                        let alpha = (2.0 * nf + 1.0) / (2.0 * (nf + 1.0))
                            * (3.0 * (nf + mf) - (nf * mf + 1.0) * (2.0 * nf * mf - mf - nf + 2.0))
                            / (mf * (nf + mf) * (2.0 * mf - 1.0));
                        let delta = 2.0 * (4.0 * nf * nf - 1.0) / (3.0 * (nf + 1.0));
                        c.a[i] = bc * alpha;
                        c.b[i] = bc * beta;
                        c.g[i] = bc * gamma;
                        c.d[i] = -bc * delta;
                        c.v[i] = bc * vcoef;
                        c.qq[i] = bc * mf / (nf + 1.0);
                        c.qp[i] = -bc * 3.0 / (2.0 * nf * mf * (nf + 1.0));
                    }
                    Family::Zm => {
                        if n < 2 || m < 2 {
                            continue;
                        }
                        let bc = binom.c(n + m, n + 2);
                        let alpha = (2.0 * nf + 1.0) / (nf + 1.0)
                            * (nf * mf * (nf + mf - 2.0 * nf * mf - 2.0)
                                - 4.0 * (2.0 * nf * mf - 4.0 * mf - 4.0 * nf + 2.0))
                            / (2.0 * mf * (nf + mf) * (2.0 * mf - 1.0));
                        let delta = 2.0 * (4.0 * nf * nf - 1.0) / (nf + 1.0);
                        c.a[i] = bc * alpha;
                        c.b[i] = bc * beta;
                        c.g[i] = bc * gamma;
                        c.d[i] = -bc * delta;
                        c.v[i] = bc * vcoef;
                        c.qq[i] = bc * mf / (nf + 1.0);
                        c.qp[i] = -bc * 2.0 / (nf * mf * (nf + 1.0));
                    }
                    Family::Xc => {
                        let bc = binom.c(n + m, n);
                        c.qq[i] = bc * mf / (nf + 1.0);
                    }
                }
            }
        }
        c
    }
}

/// Run one family's recurrences to level `k_max`; returns (P, V, Q) arrays.
fn run_family(fam: Family, k_max: usize, binom: &Binom) -> (Tri, Tri, Tri) {
    let n_min = if fam == Family::Zm { 2 } else { 1 };
    let has_pv = fam != Family::Xc;
    let has_q = !matches!(fam, Family::Xa { .. });
    let coef = Coef::new(fam, k_max, binom);
    let mut tp = Tri::new(k_max, n_min);
    let mut tv = Tri::new(k_max, n_min);
    let mut tq = Tri::new(k_max, n_min);
    // Level 0 (p = q = 0): initial conditions.
    let (p0, q0) = match fam {
        Family::Xa { n0 } => (Some(n0), None),
        Family::Ya { p_init, q_init } => (
            (p_init > 0).then_some(p_init),
            (q_init > 0).then_some(q_init),
        ),
        Family::Zm => (Some(2), None),
        Family::Xc => (None, Some(1)),
    };
    if let Some(n) = p0 {
        let i = tp.index(n, 0, 0);
        tp.data[i] = 1.0;
        tv.data[i] = 1.0;
    }
    if let Some(n) = q0 {
        let i = tq.index(n, 0, 0);
        tq.data[i] = 1.0;
    }
    let w = coef.w;
    for k in 1..=k_max {
        let n_hi = k_max + 2 - k;
        // Entries of level k depend only on lower levels: compute them in parallel over n, then
        // store. Each m-sum is a dot product of a coefficient row with a contiguous block.
        let rows: Vec<Vec<[f64; 3]>> = (n_min..=n_hi)
            .into_par_iter()
            .map(|n| {
                let mut row = Vec::new();
                // Every term needs p ≥ n − 1 (P) or p ≥ n (Q): smaller p stay zero.
                for p in (n - 1)..=k {
                    let q = k - p;
                    if q < n_min {
                        // Empty m-sums (m ≥ n_min > q).
                        row.push([0.0; 3]);
                        continue;
                    }
                    // Coefficient rows over m = n_min ..= q.
                    let lo = n * w + n_min;
                    let hi = n * w + q + 1;
                    let (mut sp, mut sv, mut sq) = (0.0, 0.0, 0.0);
                    if has_pv {
                        let p1 = p + 1 - n;
                        sp += dot(&coef.a[lo..hi], tp.block(p1, q));
                        if q >= n_min + 2 {
                            sp += dot(&coef.g[lo..hi], tv.block(p1, q - 2));
                        }
                        if has_q && q > n_min {
                            sp += dot(&coef.d[lo..hi], tq.block(p1, q - 1));
                        }
                        if p > n {
                            let blk = tp.block(p - n - 1, q);
                            sp += dot(&coef.b[lo..hi], blk);
                            sv = dot(&coef.v[lo..hi], blk);
                        }
                    }
                    if has_q && p >= n {
                        if q > n_min {
                            sq += dot(&coef.qq[lo..hi], tq.block(p - n, q - 1));
                        }
                        if has_pv {
                            sq += dot(&coef.qp[lo..hi], tp.block(p - n, q));
                        }
                    }
                    row.push([sp, sp + sv, sq]);
                }
                row
            })
            .collect();
        for (ni, row) in rows.into_iter().enumerate() {
            let n = ni + n_min;
            for (j, [vp, vv, vq]) in row.into_iter().enumerate() {
                let p = n - 1 + j;
                let i = tp.index(n, p, k - p);
                tp.data[i] = vp;
                tv.data[i] = vv;
                tq.data[i] = vq;
            }
        }
    }
    (tp, tv, tq)
}

/// Level sums Σ_{p+q=k} X_{n,p,q}, k = 0..=K.
fn level_sums(t: &Tri, k_max: usize, n: usize) -> Vec<f64> {
    (0..=k_max)
        .map(|k| (0..=k).map(|p| t.get(n, p, k - p)).sum())
        .collect()
}

/// λ = 1 far-field sums S_k (reference §1e), k = 0..=K, for the 11 families in lane order
/// (`FAMILY_NAMES`): F = σ Σ_{k ≡ parity} S_k s^{−k}. Cost ≈ 7 K⁴/24 multiply-adds, memory
/// ≈ K³/2 doubles per family.
pub fn s_coefficients(k_max: usize) -> [Vec<f64>; 11] {
    let binom = Binom::new(2 * k_max + 4);
    let scale = |v: Vec<f64>, c: f64| v.into_iter().map(|x| c * x).collect::<Vec<f64>>();
    let (p, _, _) = run_family(Family::Xa { n0: 1 }, k_max, &binom);
    let xa = level_sums(&p, k_max, 1);
    let xg = scale(level_sums(&p, k_max, 2), 0.75);
    drop(p);
    let (p, _, _) = run_family(Family::Xa { n0: 2 }, k_max, &binom);
    let xm = level_sums(&p, k_max, 2);
    drop(p);
    let (p, _, q) = run_family(
        Family::Ya {
            p_init: 1,
            q_init: 0,
        },
        k_max,
        &binom,
    );
    let ya = level_sums(&p, k_max, 1);
    let yg = scale(level_sums(&p, k_max, 2), 0.75);
    let yb = scale(level_sums(&q, k_max, 1), 2.0);
    drop((p, q));
    let (p, _, q) = run_family(
        Family::Ya {
            p_init: 0,
            q_init: 1,
        },
        k_max,
        &binom,
    );
    let yc = level_sums(&q, k_max, 1);
    let yh = scale(level_sums(&p, k_max, 2), -0.375);
    drop((p, q));
    let (p, _, _) = run_family(
        Family::Ya {
            p_init: 2,
            q_init: 0,
        },
        k_max,
        &binom,
    );
    let ym = level_sums(&p, k_max, 2);
    drop(p);
    let (p, _, _) = run_family(Family::Zm, k_max, &binom);
    let zm = level_sums(&p, k_max, 2);
    drop(p);
    let (_, _, q) = run_family(Family::Xc, k_max, &binom);
    let xc = level_sums(&q, k_max, 1);
    [xa, ya, yb, xc, yc, xg, yg, yh, xm, ym, zm]
}

/// Power-series coefficients (b1_m, b2_m, b3_m) of the closed-form singular bases (reference §3).
pub fn basis_coefficients(m: usize, odd: bool) -> [f64; 3] {
    let mf = m as f64;
    if odd {
        debug_assert!(m % 2 == 1);
        let b3 = if m == 1 {
            2.0
        } else {
            -4.0 / (mf * (mf - 2.0))
        };
        [1.0, 2.0 / mf, b3]
    } else {
        debug_assert!(m % 2 == 0);
        let b2 = if m == 0 { 0.0 } else { 2.0 / mf };
        let b3 = match m {
            0 => 0.0,
            2 => 1.0,
            _ => -4.0 / (mf * (mf - 2.0)),
        };
        [1.0, b2, b3]
    }
}

/// Regular-part coefficients d_m = c_m − g1 b1_m − g2 b2_m − g3 b3_m with c_m = 2^{−m} S_m
/// (reference §3), returned per lane: `(even, odd)` where `even[i][f]` is d_{2i} of the even
/// scalar of family f and `odd[i][f]` is d_{2i+1} of its odd scalar (m ≤ K).
pub type LaneTable = Vec<[f64; 11]>;

/// See [`LaneTable`]; `s` from [`s_coefficients`] (length K + 1).
pub fn d_coefficients(s: &[Vec<f64>; 11]) -> (LaneTable, LaneTable) {
    let k_max = s[0].len() - 1;
    let mut even = vec![[0.0; 11]; k_max / 2 + 1];
    let mut odd = vec![[0.0; 11]; k_max.div_ceil(2)];
    for def in SCALARS.iter() {
        let f = def.family;
        for m in (usize::from(def.odd)..=k_max).step_by(2) {
            let c = s[f][m] * 0.5f64.powi(m as i32);
            let b = basis_coefficients(m, def.odd);
            let d = c - def.g[0] * b[0] - def.g[1] * b[1] - def.g[2] * b[2];
            if def.odd {
                odd[m / 2][f] = d;
            } else {
                even[m / 2][f] = d;
            }
        }
    }
    (even, odd)
}
