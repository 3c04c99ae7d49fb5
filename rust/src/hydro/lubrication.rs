//! Pair lubrication correction R2B,exact − R2B,∞ (SPEC §2; `reference/fts_assembly.md` §3–4).
//!
//! For a pair at s = r/a the correction is built from the 22 difference scalars
//! Δ = [exact(s_eff) − far(s)] · w(s), plugged into the tensor forms of KK ch. 11 (§3.2–3.3), with
//! d from the row sphere to its partner. `exact` is `two_sphere::pair_scalars` evaluated at
//! s_eff = 2 + max(s − 2, δ) (δ = lubrication cutoff in radii); `far` is
//! `far_field::pair_scalars_far(s)`, the inverse of the two-body M∞ with the same r ≥ 2a clamp,
//! so that for N = 2 the assembled R equals R2B,exact(s_eff) exactly.
//!
//! **Where the correction stops.** The difference scalars decay like s^-6 to s^-7 (measured with
//! the reference exact values: max |Δ| = 2.3e-3 at s = 4, 1.8e-4 at s = 6, 6.8e-6 at s = 10; the
//! largest are X11A, X11G, X12A). The taper w(s) is 1 for s ≤ `TAPER_START` = 7, 0 for
//! s ≥ `TAPER_END` = 8, and the C² quintic smoothstep in between, so velocities stay continuous
//! (with continuous first and second derivatives) in r. The cut changes two-sphere velocities
//! (forces, torques, shear; s ≥ 7, relative to the isolated-sphere response) by at most
//! 1.8e-5 (test `solver::tests::taper_error_below_1e4_and_continuous`).
//!
//! **Speed.** Δ(s) is smooth for s ≥ `TABLE_START`; there it is read from a table (uniform
//! spacing `TABLE_STEP`, 4-point Lagrange interpolation, error < 1e-8, test
//! `table_matches_direct`), built once per process (about 1100 nodes). Below `TABLE_START` the
//! exact scalars are evaluated directly at s_eff.

#![allow(clippy::needless_range_loop)] // index-heavy small dense kernels

use std::f64::consts::PI;
use std::sync::OnceLock;

use super::far_field::{
    basis_contractions, cross3, pair_index, pair_scalars_far, projector_combination,
};
use super::two_sphere::PairScalars;

/// Full pair correction for s ≤ TAPER_START (radii).
pub const TAPER_START: f64 = 7.0;
/// No pair correction for s ≥ TAPER_END (radii).
pub const TAPER_END: f64 = 8.0;
/// Difference scalars are tabulated on [TABLE_START, TAPER_END].
pub const TABLE_START: f64 = 2.5;
/// Spacing of the difference-scalar table (radii).
pub const TABLE_STEP: f64 = 0.005;

/// The exact two-sphere scalars used by the solver (`two_sphere::pair_scalars`).
#[inline]
pub fn exact_scalars(s: f64) -> PairScalars {
    super::two_sphere::pair_scalars(s)
}

/// Taper weight w(s): 1 for s ≤ TAPER_START, 0 for s ≥ TAPER_END, C² quintic in between.
pub fn taper(s: f64) -> f64 {
    if s <= TAPER_START {
        1.0
    } else if s >= TAPER_END {
        0.0
    } else {
        let t = (s - TAPER_START) / (TAPER_END - TAPER_START);
        1.0 - t * t * t * (10.0 - 15.0 * t + 6.0 * t * t)
    }
}

/// Untapered difference scalars exact(2 + max(s − 2, δ)) − far(s) for a given exact source.
pub fn difference_scalars_with(
    s: f64,
    cutoff: f64,
    exact: &dyn Fn(f64) -> PairScalars,
) -> PairScalars {
    let s_eff = 2.0 + (s - 2.0).max(cutoff);
    exact(s_eff).sub(&pair_scalars_far(s))
}

fn table() -> &'static Vec<[f64; 22]> {
    static TABLE: OnceLock<Vec<[f64; 22]>> = OnceLock::new();
    TABLE.get_or_init(|| {
        // Two extra nodes on each side for the 4-point stencil.
        let n = ((TAPER_END - TABLE_START) / TABLE_STEP).round() as usize + 3;
        (0..n)
            .map(|i| {
                let s = TABLE_START + (i as f64 - 1.0) * TABLE_STEP;
                exact_scalars(s).sub(&pair_scalars_far(s)).to_array()
            })
            .collect()
    })
}

fn table_lookup(s: f64) -> [f64; 22] {
    let tab = table();
    let x = (s - TABLE_START) / TABLE_STEP + 1.0;
    let i = (x.floor() as usize).clamp(1, tab.len() - 3);
    let t = x - i as f64;
    // Lagrange weights on nodes i−1, i, i+1, i+2 at offset t ∈ [0, 1).
    let w0 = -t * (t - 1.0) * (t - 2.0) / 6.0;
    let w1 = (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0;
    let w2 = -(t + 1.0) * t * (t - 2.0) / 2.0;
    let w3 = (t + 1.0) * t * (t - 1.0) / 6.0;
    std::array::from_fn(|k| {
        w0 * tab[i - 1][k] + w1 * tab[i][k] + w2 * tab[i + 1][k] + w3 * tab[i + 2][k]
    })
}

/// Tapered difference scalars Δ(s)·w(s) used by the solver; `None` if s ≥ TAPER_END.
/// `cutoff` = δ/a.
pub fn correction_scalars(s: f64, cutoff: f64) -> Option<PairScalars> {
    if s >= TAPER_END {
        return None;
    }
    let w = taper(s);
    let d = if s >= TABLE_START && 2.0 + cutoff <= TABLE_START {
        table_lookup(s)
    } else {
        difference_scalars_with(s, cutoff, &exact_scalars).to_array()
    };
    Some(PairScalars::from_array(std::array::from_fn(|k| w * d[k])))
}

/// The 3×3 block b ε_ijk n_k (the Y^B coupling of torque and translation).
#[inline]
fn eps_dot(b: f64, n: &[f64; 3]) -> [[f64; 3]; 3] {
    [
        [0.0, b * n[2], -b * n[1]],
        [-b * n[2], 0.0, b * n[0]],
        [b * n[1], -b * n[0], 0.0],
    ]
}

/// 22×22 two-sphere resistance matrix in the pair ordering [U₁,Ω₁,U₂,Ω₂ | E₁,E₂]
/// (`far_field::pair_index`) for scalars `sc` and unit vector `d` from sphere 1 to sphere 2:
/// (F^p, T^p, S^p) = R (U − u∞, Ω − ω∞, −E∞). Tensor forms of `fts_assembly.md` §3.2 projected on
/// the 5-basis; each row sphere uses d from itself to its partner (§3.3, T6), and the blocks
/// F←Ω, F←E, T←E are the transposes of T←U, S←U, S←Ω of the partner row (§3.1, T7).
pub fn pair_resistance(sc: &PairScalars, d: [f64; 3]) -> [[f64; 22]; 22] {
    let mut r = [[0.0; 22]; 22];
    let (ka, kb, kc, km) = (6.0 * PI, 4.0 * PI, 8.0 * PI, 20.0 * PI / 3.0);
    for row in 0..2 {
        let n = if row == 0 { d } else { [-d[0], -d[1], -d[2]] };
        let (w, q) = basis_contractions(&n);
        for col in 0..2 {
            // '11' scalars for the self block, '12' for the partner.
            let (xa, ya, yb, xc, yc, xg, yg, yh, xm, ym, zm) = if col == row {
                (
                    sc.x11a, sc.y11a, sc.y11b, sc.x11c, sc.y11c, sc.x11g, sc.y11g, sc.y11h,
                    sc.x11m, sc.y11m, sc.z11m,
                )
            } else {
                (
                    sc.x12a, sc.y12a, sc.y12b, sc.x12c, sc.y12c, sc.x12g, sc.y12g, sc.y12h,
                    sc.x12m, sc.y12m, sc.z12m,
                )
            };
            let ri = |k: usize| pair_index(row, k);
            let ci = |k: usize| pair_index(col, k);
            for i in 0..3 {
                for j in 0..3 {
                    let dij = if i == j { 1.0 } else { 0.0 };
                    let nn = n[i] * n[j];
                    r[ri(i)][ci(j)] = ka * (xa * nn + ya * (dij - nn));
                    r[ri(3 + i)][ci(3 + j)] = kc * (xc * nn + yc * (dij - nn));
                }
            }
            // B (T_row ← U_col) = 4π Y^B ε_ijk n_k
            let bb = kb * yb;
            let bmat = eps_dot(bb, &n);
            for i in 0..3 {
                for j in 0..3 {
                    r[ri(3 + i)][ci(j)] = bmat[i][j];
                    r[ci(j)][ri(3 + i)] = bmat[i][j]; // F_col ← Ω_row
                }
            }
            for b in 0..5 {
                let nxw = cross3(&n, &w[b]);
                for k in 0..3 {
                    // G (S_row ← U_col), H (S_row ← Ω_col)
                    let g = kb * (xg * q[b] * n[k] + yg * (2.0 * w[b][k] - 2.0 * q[b] * n[k]));
                    let h = 2.0 * kc * yh * nxw[k];
                    r[ri(6 + b)][ci(k)] = g;
                    r[ci(k)][ri(6 + b)] = g;
                    r[ri(6 + b)][ci(3 + k)] = h;
                    r[ci(3 + k)][ri(6 + b)] = h;
                }
            }
            let m = projector_combination(&w, &q, xm, ym, zm);
            for b in 0..5 {
                for c in 0..5 {
                    r[ri(6 + b)][ci(6 + c)] = km * m[b][c];
                }
            }
        }
    }
    r
}

/// The 12×12 (F,T) ← (U,Ω) part of `pair_resistance` (pair ordering [U₁,Ω₁,U₂,Ω₂]).
pub fn pair_resistance_fu(sc: &PairScalars, d: [f64; 3]) -> [[f64; 12]; 12] {
    let mut r = [[0.0; 12]; 12];
    let (ka, kb, kc) = (6.0 * PI, 4.0 * PI, 8.0 * PI);
    for row in 0..2 {
        let n = if row == 0 { d } else { [-d[0], -d[1], -d[2]] };
        for col in 0..2 {
            let (xa, ya, yb, xc, yc) = if col == row {
                (sc.x11a, sc.y11a, sc.y11b, sc.x11c, sc.y11c)
            } else {
                (sc.x12a, sc.y12a, sc.y12b, sc.x12c, sc.y12c)
            };
            let (ri, ci) = (6 * row, 6 * col);
            for i in 0..3 {
                for j in 0..3 {
                    let dij = if i == j { 1.0 } else { 0.0 };
                    let nn = n[i] * n[j];
                    r[ri + i][ci + j] = ka * (xa * nn + ya * (dij - nn));
                    r[ri + 3 + i][ci + 3 + j] = kc * (xc * nn + yc * (dij - nn));
                }
            }
            let bb = kb * yb;
            let bmat = eps_dot(bb, &n);
            for i in 0..3 {
                for j in 0..3 {
                    r[ri + 3 + i][ci + j] = bmat[i][j];
                    r[ci + j][ri + 3 + i] = bmat[i][j];
                }
            }
        }
    }
    r
}

/// (F, T) of both spheres from the pair's (F,T) ← E coupling applied to a uniform strain E
/// (symmetric traceless 3×3), in closed form: for row sphere a with n = d from a to its partner,
/// F_a = 4π[(X11G − X12G)(n·E·n) n + (Y11G − Y12G)(2E·n − 2(n·E·n) n)],
/// T_a = 16π (Y11H + Y12H) n × (E·n). Returns [F₁, T₁, F₂, T₂].
pub fn pair_fe_strain(sc: &PairScalars, d: [f64; 3], e: &[[f64; 3]; 3]) -> [f64; 12] {
    let mut out = [0.0; 12];
    for row in 0..2 {
        let n = if row == 0 { d } else { [-d[0], -d[1], -d[2]] };
        let en: [f64; 3] = std::array::from_fn(|i| (0..3).map(|j| e[i][j] * n[j]).sum());
        let nen = en[0] * n[0] + en[1] * n[1] + en[2] * n[2];
        let (gx, gy) = (sc.x11g - sc.x12g, sc.y11g - sc.y12g);
        let nxen = cross3(&n, &en);
        for k in 0..3 {
            out[6 * row + k] = 4.0 * PI * (gx * nen * n[k] + gy * (2.0 * en[k] - 2.0 * nen * n[k]));
            out[6 * row + 3 + k] = 16.0 * PI * (sc.y11h + sc.y12h) * nxen[k];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::far_field::{pair_grand_mobility, read_pair_scalars, spd_inverse};
    use super::*;

    #[test]
    fn pair_resistance_of_far_scalars_is_inverse_of_pair_mobility() {
        // The tensor forms with the R2B,∞ scalars must reproduce the full 22×22 inverse of the
        // two-body M∞ for an arbitrary line of centres (checks every block, sign and transpose).
        for (s, dir) in [
            (2.3, [1.0f64, 2.0, -0.5]),
            (3.7, [-0.3, 0.1, 0.9]),
            (2.0, [0.0, 1.0, 0.0]),
        ] {
            let nrm = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
            let d = [dir[0] / nrm, dir[1] / nrm, dir[2] / nrm];
            let inv = spd_inverse(&pair_grand_mobility([s * d[0], s * d[1], s * d[2]])).unwrap();
            let tens = pair_resistance(&pair_scalars_far(s), d);
            let scale = inv.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..22 {
                for j in 0..22 {
                    assert!(
                        (inv[i][j] - tens[i][j]).abs() < 1e-12 * scale,
                        "s={s} ({i},{j}): {} vs {}",
                        inv[i][j],
                        tens[i][j]
                    );
                }
            }
        }
    }

    #[test]
    fn pair_resistance_reads_back_its_scalars() {
        let sc = PairScalars::from_array(std::array::from_fn(|k| {
            0.1 + 0.37 * k as f64 - 0.01 * (k * k) as f64
        }));
        let back = read_pair_scalars(&pair_resistance(&sc, [1.0, 0.0, 0.0])).to_array();
        for (k, v) in sc.to_array().iter().enumerate() {
            assert!((back[k] - v).abs() < 1e-13, "{}", PairScalars::NAMES[k]);
        }
    }

    #[test]
    fn fu_and_strain_helpers_match_full_pair_matrix() {
        use super::super::far_field::sym_to_v5;
        let sc = PairScalars::from_array(std::array::from_fn(|k| {
            0.2 + 0.31 * k as f64 - 0.013 * (k * k) as f64
        }));
        let d = [0.48, -0.6, 0.64];
        let full = pair_resistance(&sc, d);
        let fu = pair_resistance_fu(&sc, d);
        let e = [[0.3, 0.1, -0.2], [0.1, -0.5, 0.4], [-0.2, 0.4, 0.2]];
        let e5 = sym_to_v5(&e);
        let fe = pair_fe_strain(&sc, d, &e);
        for i in 0..12 {
            for j in 0..12 {
                assert!((full[i][j] - fu[i][j]).abs() < 1e-13);
            }
            let want: f64 = (12..22).map(|j| full[i][j] * e5[(j - 12) % 5]).sum();
            assert!((fe[i] - want).abs() < 1e-12, "{i}: {} vs {want}", fe[i]);
        }
    }

    #[test]
    fn taper_is_smooth_and_bounded() {
        assert_eq!(taper(TAPER_START), 1.0);
        assert_eq!(taper(TAPER_END), 0.0);
        let h = 1e-6;
        for s in [TAPER_START, TAPER_END] {
            let d1 = (taper(s + h) - taper(s - h)) / (2.0 * h);
            assert!(d1.abs() < 1e-6);
        }
        let mut prev = 1.0;
        for i in 0..=100 {
            let w = taper(TAPER_START + i as f64 * 0.01);
            assert!(w <= prev + 1e-15 && (0.0..=1.0).contains(&w));
            prev = w;
        }
    }

    #[test]
    fn table_matches_direct() {
        let mut worst = 0.0f64;
        for i in 0..200 {
            let s = TABLE_START + 0.0013 + i as f64 * 0.0271;
            if s >= TAPER_END {
                break;
            }
            let a = table_lookup(s);
            let b = difference_scalars_with(s, 2e-4, &exact_scalars).to_array();
            for k in 0..22 {
                worst = worst.max((a[k] - b[k]).abs());
            }
        }
        assert!(worst < 1e-8, "table interpolation error {worst}");
    }
}
