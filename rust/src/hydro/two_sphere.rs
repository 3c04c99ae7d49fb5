//! Exact two-sphere resistance scalars for equal spheres (SPEC §2, `reference/two_sphere_series.md`).
//!
//! Scaling as in the reference tables: A by 6πμa, B and G by 4πμa², C and H by 8πμa³,
//! M by (20/3)πμa³. `s = r/a`.
//!
//! Every scalar is evaluated from the uniformly valid form (reference §3), with ξ = s − 2 and
//! x = 2/s:
//!
//!   F(s) = σ [ g1 B1(x) + g2 B2(x) + g3 B3(x) + Σ_{m ≡ parity, m ≤ 400} d_m x^m ],
//!
//! where B1..B3 sum the near-contact singularities (1/ξ, ln(1/ξ), ξ ln(1/ξ)) in closed form and the
//! d_m (committed table [`coeffs`], generated from the recurrences in [`series`]) decay like m⁻³.
//! Accuracy (reference §4): ≤ 5e-9 for s ≥ 2.05, ≤ 3e-6 at s = 2.01, ≤ 2e-5 absolute down to
//! ξ = 1e-4. The sum is truncated where the rest of the table contributes < 1e-12 (absolute, in
//! each sign-stripped scalar), so the result is smooth in s to that level.

pub mod coeffs;
pub mod series;

use std::sync::OnceLock;

use crate::error::{HeteroaggError, Result};
use coeffs::{D_EVEN, D_ODD};
use series::SCALARS;

/// The 22 dimensionless resistance scalars of a pair of equal spheres at s = r/a.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairScalars {
    pub x11a: f64,
    pub x12a: f64,
    pub y11a: f64,
    pub y12a: f64,
    pub y11b: f64,
    pub y12b: f64,
    pub x11c: f64,
    pub x12c: f64,
    pub y11c: f64,
    pub y12c: f64,
    pub x11g: f64,
    pub x12g: f64,
    pub y11g: f64,
    pub y12g: f64,
    pub y11h: f64,
    pub y12h: f64,
    pub x11m: f64,
    pub x12m: f64,
    pub y11m: f64,
    pub y12m: f64,
    pub z11m: f64,
    pub z12m: f64,
}

impl PairScalars {
    /// Names in the order of `to_array`, as in the reference csv headers.
    pub const NAMES: [&'static str; 22] = [
        "X11A", "X12A", "Y11A", "Y12A", "Y11B", "Y12B", "X11C", "X12C", "Y11C", "Y12C", "X11G",
        "X12G", "Y11G", "Y12G", "Y11H", "Y12H", "X11M", "X12M", "Y11M", "Y12M", "Z11M", "Z12M",
    ];

    pub fn to_array(&self) -> [f64; 22] {
        [
            self.x11a, self.x12a, self.y11a, self.y12a, self.y11b, self.y12b, self.x11c, self.x12c,
            self.y11c, self.y12c, self.x11g, self.x12g, self.y11g, self.y12g, self.y11h, self.y12h,
            self.x11m, self.x12m, self.y11m, self.y12m, self.z11m, self.z12m,
        ]
    }

    pub fn from_array(v: [f64; 22]) -> Self {
        Self {
            x11a: v[0],
            x12a: v[1],
            y11a: v[2],
            y12a: v[3],
            y11b: v[4],
            y12b: v[5],
            x11c: v[6],
            x12c: v[7],
            y11c: v[8],
            y12c: v[9],
            x11g: v[10],
            x12g: v[11],
            y11g: v[12],
            y12g: v[13],
            y11h: v[14],
            y12h: v[15],
            x11m: v[16],
            x12m: v[17],
            y11m: v[18],
            y12m: v[19],
            z11m: v[20],
            z12m: v[21],
        }
    }

    /// Component-wise difference `self − other` (used for R2B,exact − R2B,∞).
    pub fn sub(&self, other: &Self) -> Self {
        let (a, b) = (self.to_array(), other.to_array());
        Self::from_array(std::array::from_fn(|i| a[i] - b[i]))
    }
}

/// Absolute bound on the dropped tail of the regular sums (per sign-stripped scalar).
pub const TAIL_TOLERANCE: f64 = 1e-12;

/// Truncation steps: the sums use the first `TRUNC_STEP·j` rows of `D_EVEN`/`D_ODD`.
const TRUNC_STEP: usize = 4;

/// `y_max[j]`: the largest y = x² for which the rows beyond `TRUNC_STEP·(j+1)` contribute less
/// than `TAIL_TOLERANCE` to every scalar (bound Σ_{m>M} max_f |d_m| x^m).
fn truncation_table() -> &'static [f64] {
    static TABLE: OnceLock<Vec<f64>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let dmax = |row: &[f64; 11]| row.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let de: Vec<f64> = D_EVEN.iter().map(dmax).collect();
        let dodd: Vec<f64> = D_ODD.iter().map(dmax).collect();
        let rows = D_EVEN.len().max(D_ODD.len());
        let tail = |n: usize, y: f64| -> f64 {
            let x = y.sqrt();
            let mut t = 0.0;
            for (i, d) in de.iter().enumerate().skip(n) {
                t += d * y.powi(i as i32);
            }
            for (i, d) in dodd.iter().enumerate().skip(n) {
                t += d * x * y.powi(i as i32);
            }
            t
        };
        let mut out = Vec::new();
        let mut n = TRUNC_STEP;
        while n < rows {
            // Bisection for the y at which the tail bound reaches the tolerance (tail ↑ in y).
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if tail(n, mid) < TAIL_TOLERANCE {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            out.push(lo);
            n += TRUNC_STEP;
        }
        out
    })
}

/// Row i: lanes 0..11 = d_(2i) of the even scalars, lanes 11..22 = d_(2i+1) of the odd ones
/// (zero beyond the table), lanes 22, 23 = 0 (padding to whole SIMD vectors).
fn lane_table() -> &'static [[f64; 24]] {
    static TABLE: OnceLock<Vec<[f64; 24]>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let rows = D_EVEN.len().max(D_ODD.len());
        (0..rows)
            .map(|i| {
                let mut r = [0.0; 24];
                if let Some(e) = D_EVEN.get(i) {
                    r[..11].copy_from_slice(e);
                }
                if let Some(o) = D_ODD.get(i) {
                    r[11..22].copy_from_slice(o);
                }
                r
            })
            .collect()
    })
}

/// Σ_i rows[i] y^i lane by lane, from the highest row down (Horner).
#[inline(always)]
fn horner_kernel<const FMA: bool>(rows: &[[f64; 24]], y: f64) -> [f64; 24] {
    let mut acc = [0.0f64; 24];
    for row in rows.iter().rev() {
        for f in 0..24 {
            acc[f] = if FMA {
                acc[f].mul_add(y, row[f])
            } else {
                acc[f] * y + row[f]
            };
        }
    }
    acc
}

/// AVX2 + FMA build of the kernel; only called after the CPU features were detected.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn horner_avx2_fma(rows: &[[f64; 24]], y: f64) -> [f64; 24] {
    horner_kernel::<true>(rows, y)
}

fn horner(rows: &[[f64; 24]], y: f64) -> [f64; 24] {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the required target features are present on this CPU.
            return unsafe { horner_avx2_fma(rows, y) };
        }
    }
    horner_kernel::<false>(rows, y)
}

/// Number of table rows used at y = x² (all rows near contact).
#[inline]
fn rows_needed(y: f64) -> usize {
    let t = truncation_table();
    match t.iter().position(|&ymax| y <= ymax) {
        Some(j) => TRUNC_STEP * (j + 1),
        None => D_EVEN.len().max(D_ODD.len()),
    }
}

/// Evaluate the uniform form with the first `rows` rows of the tables (`rows` ≥ all: full sum).
pub(crate) fn pair_scalars_rows(s: f64, rows: usize) -> PairScalars {
    let xi = s - 2.0;
    let x = 2.0 / s;
    let y = x * x;
    // 1 − x² = ξ(4+ξ)/(2+ξ)², and ln(1 − x²) from ξ directly (no cancellation near contact).
    let one_m_y = xi * (4.0 + xi) / ((2.0 + xi) * (2.0 + xi));
    let ln_1my = if y < 0.5 {
        (-y).ln_1p()
    } else {
        (xi * (4.0 + xi)).ln() - 2.0 * (2.0 + xi).ln()
    };
    // ln((1+x)/(1−x)) = ln((4+ξ)/ξ).
    let ln_odd = (4.0 / xi).ln_1p();
    let even_b = [1.0 / one_m_y, -ln_1my, -one_m_y * ln_1my];
    let odd_b = [x / one_m_y, ln_odd, one_m_y * ln_odd];

    // Horner in y from the highest row down, all 22 scalars at once.
    let table = lane_table();
    let acc = horner(&table[..rows.min(table.len())], y);
    let (se, so) = (&acc[..11], &acc[11..22]);
    let mut out = [0.0f64; 22];
    for (o, def) in out.iter_mut().zip(SCALARS.iter()) {
        let (b, reg) = if def.odd {
            (&odd_b, x * so[def.family])
        } else {
            (&even_b, se[def.family])
        };
        *o = def.sigma * (def.g[0] * b[0] + def.g[1] * b[1] + def.g[2] * b[2] + reg);
    }
    PairScalars::from_array(out)
}

/// The 22 exact resistance scalars of two equal spheres at s = r/a > 2 (SPEC §2; reference
/// `two_sphere_series.md` §3), scaled as in the module docs.
///
/// `s ≤ 2` is not allowed (the caller clamps to s_eff = 2 + max(s − 2, δ/a)); this is only
/// checked by a `debug_assert`. See [`try_pair_scalars`] for a checked version.
pub fn pair_scalars(s: f64) -> PairScalars {
    debug_assert!(
        s > 2.0 && s.is_finite(),
        "pair_scalars: need finite s > 2, got {s}"
    );
    let x = 2.0 / s;
    pair_scalars_rows(s, rows_needed(x * x))
}

/// [`pair_scalars`] with input checking: `InvalidInput` (field `s`) unless s is finite and > 2.
pub fn try_pair_scalars(s: f64) -> Result<PairScalars> {
    check_separation(s)?;
    Ok(pair_scalars(s))
}

/// `InvalidInput` (field `s`) unless s = r/a is finite and > 2.
pub fn check_separation(s: f64) -> Result<()> {
    if !s.is_finite() || s <= 2.0 {
        return Err(HeteroaggError::invalid(
            "s",
            format!("centre distance s = r/a must be finite and > 2, got {s}"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
