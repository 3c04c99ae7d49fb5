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

/// Triangular storage of one array X_{npq}: level k = p + q holds n = n_min ..= K − k + 2
/// and p = 0 ..= k.
struct Tri {
    n_min: usize,
    offsets: Vec<usize>,
    data: Vec<f64>,
}

impl Tri {
    fn new(k_max: usize, n_min: usize) -> Self {
        let mut offsets = Vec::with_capacity(k_max + 2);
        let mut off = 0;
        for k in 0..=k_max {
            offsets.push(off);
            off += Self::n_count(k_max, n_min, k) * (k + 1);
        }
        offsets.push(off);
        Self {
            n_min,
            offsets,
            data: vec![0.0; off],
        }
    }

    fn n_count(k_max: usize, n_min: usize, k: usize) -> usize {
        (k_max + 3).saturating_sub(k + n_min)
    }
}

/// Read X_{n,p,q} from the lower levels (`data` holds levels < current). Zero outside the range.
#[inline(always)]
fn get(data: &[f64], offsets: &[usize], n_min: usize, n: usize, p: usize, q: usize) -> f64 {
    let k = p + q;
    let i = offsets[k] + (n - n_min) * (k + 1) + p;
    debug_assert!(i < offsets[k + 1]);
    data[i]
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
    let m_min = n_min;
    let has_pv = fam != Family::Xc;
    let has_q = !matches!(fam, Family::Xa { .. });
    let coef = Coef::new(fam, k_max, binom);
    let mut tp = Tri::new(k_max, n_min);
    let mut tv = Tri::new(k_max, n_min);
    let mut tq = Tri::new(k_max, n_min);
    // Level 0 (p = q = 0): initial conditions; entry index of n is (n − n_min).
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
        tp.data[n - n_min] = 1.0;
        tv.data[n - n_min] = 1.0;
    }
    if let Some(n) = q0 {
        tq.data[n - n_min] = 1.0;
    }
    let offsets = tp.offsets.clone();
    let w = coef.w;
    for k in 1..=k_max {
        let (lo, hi) = (offsets[k], offsets[k + 1]);
        let (p_low, p_rest) = tp.data.split_at_mut(lo);
        let (v_low, v_rest) = tv.data.split_at_mut(lo);
        let (q_low, q_rest) = tq.data.split_at_mut(lo);
        let (p_low, v_low, q_low) = (&*p_low, &*v_low, &*q_low);
        let p_cur = &mut p_rest[..hi - lo];
        let v_cur = &mut v_rest[..hi - lo];
        let q_cur = &mut q_rest[..hi - lo];
        let get_p = |n, p, q| get(p_low, &offsets, n_min, n, p, q);
        let get_v = |n, p, q| get(v_low, &offsets, n_min, n, p, q);
        let get_q = |n, p, q| get(q_low, &offsets, n_min, n, p, q);
        p_cur
            .par_chunks_mut(k + 1)
            .zip(v_cur.par_chunks_mut(k + 1))
            .zip(q_cur.par_chunks_mut(k + 1))
            .enumerate()
            .for_each(|(ni, ((prow, vrow), qrow))| {
                let n = ni + n_min;
                // Every term needs p ≥ n − 1 (P) or p ≥ n (Q): rows with smaller p stay zero.
                for p in (n - 1)..=k {
                    let q = k - p;
                    let mut sp = 0.0;
                    let mut sv = 0.0;
                    let mut sq = 0.0;
                    for m in m_min..=q {
                        let i = n * w + m;
                        if has_pv {
                            // p − n + 1 ≥ 0 holds here.
                            let p1 = p + 1 - n;
                            sp += coef.a[i] * get_p(m, q - m, p1);
                            if q >= m + 2 {
                                sp += coef.g[i] * get_v(m, q - m - 2, p1);
                            }
                            if has_q && q > m {
                                sp += coef.d[i] * get_q(m, q - m - 1, p1);
                            }
                            if p > n {
                                let pm = get_p(m, q - m, p - n - 1);
                                sp += coef.b[i] * pm;
                                sv += coef.v[i] * pm;
                            }
                        }
                        if has_q && p >= n {
                            if q > m {
                                sq += coef.qq[i] * get_q(m, q - m - 1, p - n);
                            }
                            if has_pv {
                                sq += coef.qp[i] * get_p(m, q - m, p - n);
                            }
                        }
                    }
                    prow[p] = sp;
                    vrow[p] = sp + sv;
                    qrow[p] = sq;
                }
            });
    }
    (tp, tv, tq)
}

/// Level sums Σ_{p+q=k} X_{n,p,q}, k = 0..=K.
fn level_sums(t: &Tri, k_max: usize, n: usize) -> Vec<f64> {
    (0..=k_max)
        .map(|k| {
            (0..=k)
                .map(|p| get(&t.data, &t.offsets, t.n_min, n, p, k - p))
                .sum()
        })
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
