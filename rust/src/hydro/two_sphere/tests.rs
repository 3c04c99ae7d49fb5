//! Tests of the two-sphere scalars against the reference tables (tests/data/reference), the exact
//! S_k check values, far-field and isolated limits, the matching constants, Jeffery's closed form
//! for X^C and the continuity of the adaptive truncation.

use super::*;
use series::{d_coefficients, s_coefficients, FAMILY_NAMES};

/// Parse a reference csv: header names and rows of numbers.
fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(|h| h.trim().to_string())
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn value(p: &PairScalars, name: &str) -> f64 {
    let i = PairScalars::NAMES.iter().position(|n| *n == name).unwrap();
    p.to_array()[i]
}

/// Largest error |F − F_ref| / max(|F_ref|, floor) over a table, for rows with s in [s_lo, s_hi).
fn max_table_error(text: &str, s_lo: f64, s_hi: f64, floor: f64) -> (f64, String) {
    let (header, rows) = parse_csv(text);
    let mut worst = (0.0, String::new());
    for row in rows.iter().filter(|r| r[0] >= s_lo && r[0] < s_hi) {
        let p = pair_scalars(row[0]);
        for (name, &f_ref) in header.iter().zip(row.iter()).skip(1) {
            let err = (value(&p, name) - f_ref).abs() / f_ref.abs().max(floor);
            if err > worst.0 {
                worst = (err, format!("{name} at s = {}", row[0]));
            }
        }
    }
    worst
}

const SERIES_VALUES: &str =
    include_str!("../../../../tests/data/reference/two_sphere_series_values.csv");
const LINE_OF_CENTRES: &str =
    include_str!("../../../../tests/data/reference/line_of_centres_exact.csv");
const TOWNSEND_ABC: &str =
    include_str!("../../../../tests/data/reference/two_sphere_resistance_equal.csv");
const TOWNSEND_GHM: &str =
    include_str!("../../../../tests/data/reference/two_sphere_resistance_equal_GHM.csv");
const RELATIVE_MOTION: &str =
    include_str!("../../../../tests/data/reference/relative_motion_equal.csv");

fn family(name: &str) -> usize {
    FAMILY_NAMES.iter().position(|n| *n == name).unwrap()
}

#[test]
fn s_k_check_values() {
    // Reference §1e: exact rational values of the first S_k.
    let s = s_coefficients(12);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs().max(1.0);
    let xa = [1.0, 1.5, 2.25, 2.375, 93.0 / 16.0, 387.0 / 32.0];
    for (k, v) in xa.iter().enumerate() {
        assert!(close(s[family("XA")][k], *v), "S^XA_{k} = {}", s[0][k]);
    }
    let ya = [1.0, 0.75, 9.0 / 16.0, 59.0 / 64.0];
    for (k, v) in ya.iter().enumerate() {
        assert!(close(s[family("YA")][k], *v), "S^YA_{k}");
    }
    assert!(close(s[family("YB")][2], -1.5));
    assert!(close(s[family("XG")][2], 3.75));
    assert!(close(s[family("XC")][3], 1.0));
    assert!(close(s[family("YC")][3], 0.5));
}

#[test]
fn committed_table_matches_regenerated() {
    // The committed K = 400 table starts with exactly the d_m a K = 60 run produces.
    let k = 60;
    let (even, odd) = d_coefficients(&s_coefficients(k));
    assert_eq!(coeffs::K_MAX, 400);
    assert_eq!(coeffs::D_EVEN.len(), 201);
    assert_eq!(coeffs::D_ODD.len(), 200);
    let mut worst = 0.0f64;
    for (new, old) in even
        .iter()
        .zip(coeffs::D_EVEN.iter())
        .chain(odd.iter().zip(coeffs::D_ODD.iter()))
    {
        for f in 0..11 {
            let scale = old[f].abs().max(1e-300);
            worst = worst.max((new[f] - old[f]).abs() / scale);
        }
    }
    assert!(worst <= 1e-13, "max relative difference {worst:e}");
}

#[test]
fn matches_series_reference_values() {
    // Independent K = 400 implementation, nine digits (converged to ≤ 3e-6 for s ≥ 2.01).
    let (far, at) = max_table_error(SERIES_VALUES, 2.01, f64::INFINITY, 0.1);
    println!("series values, s >= 2.01: max err {far:.2e} ({at})");
    assert!(far <= 1e-5, "{far:e} at {at}");
    let (near, at) = max_table_error(SERIES_VALUES, 2.0, 2.01, 0.1);
    println!("series values, s < 2.01: max err {near:.2e} ({at})");
    assert!(near <= 1e-4, "{near:e} at {at}");
}

#[test]
fn matches_exact_line_of_centres() {
    // Exact bispherical X11A ± X12A (12 digits); reference §4: ≤ 4.5e-7 down to s = 2.0005.
    let (_, rows) = parse_csv(LINE_OF_CENTRES);
    let (mut e_sum, mut e_diff) = (0.0f64, 0.0f64);
    for r in rows {
        let p = pair_scalars(r[0]);
        let es = ((p.x11a + p.x12a) - r[1]).abs() / r[1].abs();
        let ed = ((p.x11a - p.x12a) - r[2]).abs() / r[2].abs();
        if r[0] >= 2.01 {
            assert!(es <= 1e-5 && ed <= 1e-5, "s = {}: {es:e} {ed:e}", r[0]);
        } else {
            assert!(es <= 1e-4 && ed <= 1e-4, "s = {}: {es:e} {ed:e}", r[0]);
        }
        e_sum = e_sum.max(es);
        e_diff = e_diff.max(ed);
    }
    println!("line of centres: max rel err sum {e_sum:.2e}, difference {e_diff:.2e}");
}

#[test]
fn matches_townsend_tables() {
    // Five-digit tables (Lamb's method for s ≥ 2.05, near-field forms closer in): every entry
    // within 2e-3 relative, with a 0.1 absolute floor (zero crossings of Y11H, Y12M).
    for (name, text) in [("A-C", TOWNSEND_ABC), ("G-M", TOWNSEND_GHM)] {
        let (err, at) = max_table_error(text, 2.0, f64::INFINITY, 0.1);
        println!("Townsend {name}: max err {err:.2e} ({at})");
        assert!(err <= 2e-3, "{err:e} at {at}");
        // The Lamb-method rows (s ≥ 2.05) agree far better (reference §5a).
        let (err, at) = max_table_error(text, 2.05, f64::INFINITY, 0.1);
        println!("Townsend {name}, s >= 2.05: max err {err:.2e} ({at})");
        assert!(err <= 2e-4, "{err:e} at {at}");
    }
}

#[test]
fn relative_motion_a_and_g() {
    // Batchelor–Green A = 4(X11G − X12G)/(3s(X11A − X12A)) and G = 1/(X11A − X12A), 5 digits.
    let (header, rows) = parse_csv(RELATIVE_MOTION);
    let (ig, ia) = (
        header.iter().position(|h| h == "G").unwrap(),
        header.iter().position(|h| h == "A").unwrap(),
    );
    for r in rows {
        let s = r[0];
        let p = pair_scalars(s);
        let g = 1.0 / (p.x11a - p.x12a);
        let a = 4.0 * (p.x11g - p.x12g) / (3.0 * s * (p.x11a - p.x12a));
        assert!(
            (g - r[ig]).abs() <= 1e-5 + 1e-4 * r[ig],
            "G at {s}: {g} vs {}",
            r[ig]
        );
        assert!(
            (a - r[ia]).abs() <= 1e-5 + 1e-4 * r[ia],
            "A at {s}: {a} vs {}",
            r[ia]
        );
    }
}

#[test]
fn far_field_leading_terms() {
    // Reference §2 leading terms; remainder of relative order s⁻² (bounded by 20 s^-(k+2)).
    for s in [30.0, 100.0] {
        let p = pair_scalars(s);
        let checks = [
            (
                p.x12a,
                -1.5 / s - 19.0 / (8.0 * s.powi(3)),
                20.0 / s.powi(5),
            ),
            (
                p.x11a,
                1.0 + 9.0 / (4.0 * s * s) + 93.0 / (16.0 * s.powi(4)),
                20.0 / s.powi(6),
            ),
            (
                p.y12a,
                -0.75 / s - 59.0 / (64.0 * s.powi(3)),
                20.0 / s.powi(5),
            ),
            (p.y12b, 1.5 / (s * s), 20.0 / s.powi(4)),
            (p.x12c, -1.0 / s.powi(3), 20.0 / s.powi(5)),
            (p.y12c, 0.5 / s.powi(3), 20.0 / s.powi(5)),
        ];
        for (i, (f, lead, tol)) in checks.iter().enumerate() {
            assert!(
                (f - lead).abs() <= *tol,
                "check {i} at s = {s}: {f} vs {lead}"
            );
        }
    }
}

#[test]
fn uniform_form_equals_direct_far_field_series() {
    // Independent path: the direct series σ Σ S_k s^-k (reference §2), converged at s ≥ 4.
    let s_k = s_coefficients(80);
    for s in [4.0, 6.0, 10.0] {
        let p = pair_scalars(s).to_array();
        for (f, def) in p.iter().zip(series::SCALARS.iter()) {
            let direct: f64 = (0..=80usize)
                .filter(|k| (k % 2 == 1) == def.odd)
                .map(|k| s_k[def.family][k] * s.powi(-(k as i32)))
                .sum::<f64>()
                * def.sigma;
            assert!(
                (f - direct).abs() <= 1e-11 * direct.abs().max(1.0),
                "{} at s = {s}: {f} vs {direct}",
                def.name
            );
        }
    }
}

#[test]
fn isolated_sphere_limit() {
    // s → ∞: self terms of A, C, M → 1, everything else → 0.
    let ones = ["X11A", "Y11A", "X11C", "Y11C", "X11M", "Y11M", "Z11M"];
    for s in [1e4, 1e8] {
        let p = pair_scalars(s);
        for (name, v) in PairScalars::NAMES.iter().zip(p.to_array()) {
            let target = if ones.contains(name) { 1.0 } else { 0.0 };
            assert!((v - target).abs() <= 2.0 / s, "{name} at s = {s}: {v}");
        }
    }
}

/// Matching constants σA of reference §3a from the K = 400 partial sums (6 decimals).
const MATCHING_CONSTANTS: [(&str, f64, f64); 22] = [
    ("X11A", 0.995360, 1e-6),
    ("X12A", -0.350219, 1e-6),
    ("Y11A", 0.998324, 1e-6),
    ("Y12A", -0.273663, 1e-6),
    ("Y11B", 0.238970, 2e-6),
    ("Y12B", -0.001667, 2e-6),
    ("X11C", 1.051800, 1e-6),
    ("X12C", -0.150257, 1e-6),
    ("Y11C", 0.702847, 5e-6),
    ("Y12C", -0.027436, 3e-6),
    ("X11G", -0.469281, 1e-5),
    ("X12G", 0.195424, 1e-6),
    ("Y11G", -0.141061, 3e-6),
    ("Y12G", 0.102416, 3e-6),
    ("Y11H", -0.074074, 1e-6),
    ("Y12H", -0.029353, 1e-6),
    ("X11M", 0.717318, 2e-5),
    ("X12M", -0.145984, 1e-5),
    ("Y11M", 0.884518, 1e-5),
    ("Y12M", -0.207682, 3e-5),
    ("Z11M", 1.025091, 3e-6),
    ("Z12M", -0.072308, 3e-6),
];

#[test]
fn near_field_matching_constants() {
    // (a) the partial sums of the committed table equal the reference K = 400 sums (same
    // truncation, so only the 6-decimal rounding is left); (b) the evaluated F approaches
    // σ[g1/ξ + g2 L + A + g3 ξL] as ξ → 0.
    let ln2 = std::f64::consts::LN_2;
    let zeta3 = 1.202_056_903_159_594_2;
    let mut worst_ref_unc: f64 = 0.0;
    for (def, (name, a_ref, unc)) in series::SCALARS.iter().zip(MATCHING_CONSTANTS) {
        assert_eq!(def.name, name);
        let f = def.family;
        let a = if def.odd {
            def.g[0] / 4.0 + 2.0 * ln2 * def.g[1] + coeffs::D_ODD.iter().map(|r| r[f]).sum::<f64>()
        } else {
            0.75 * def.g[0] + coeffs::D_EVEN.iter().map(|r| r[f]).sum::<f64>()
        };
        let signed = def.sigma * a;
        // X^C constants are listed as the exact 7ζ(3)/8, −ζ(3)/8; the K = 400 sum is 3.6e-6 off.
        let tol = if def.family == 3 { 5e-6 } else { 6e-7 };
        assert!((signed - a_ref).abs() <= tol, "{name}: {signed} vs {a_ref}");
        worst_ref_unc = worst_ref_unc.max(unc);
        // (b): at ξ = 1e-7 the omitted O(ξ) and O(ξ² L) terms are < 1e-6.
        let xi: f64 = 1e-7;
        let l = (1.0 / xi).ln();
        let near = def.sigma * (def.g[0] / xi + def.g[1] * l + a + def.g[2] * xi * l);
        let v = value(&pair_scalars(2.0 + xi), name);
        assert!(
            (v - near).abs() <= 1e-6 * near.abs().max(1.0),
            "{name}: {v} vs {near}"
        );
    }
    // X^C: the exact contact values 7ζ(3)/8 and −ζ(3)/8, within the truncation error.
    let p = pair_scalars(2.0 + 1e-9);
    assert!((p.x11c - 7.0 * zeta3 / 8.0).abs() <= 5e-6, "{}", p.x11c);
    assert!((p.x12c + zeta3 / 8.0).abs() <= 5e-6, "{}", p.x12c);
    assert!(worst_ref_unc <= 3e-5);
}

/// Jeffery (1915) closed form for X^C at λ = 1 (reference §6).
fn jeffery_xc(s: f64) -> (f64, f64) {
    let alpha = (s / 2.0).acosh();
    let (mut minus, mut plus) = (0.0, 0.0);
    let mut n = 1;
    loop {
        let r = alpha.sinh() / (n as f64 * alpha).sinh();
        let t = r * r * r;
        minus += t;
        plus += if n % 2 == 1 { t } else { -t };
        if t < 1e-18 {
            break;
        }
        n += 1;
    }
    (0.5 * (plus + minus), 0.5 * (plus - minus))
}

#[test]
fn xc_matches_jeffery_closed_form() {
    // Reference §4: 2e-7 at s = 2.01, 8e-7 at 2.005, 3.5e-6 at 2.0001; ~1e-12 at s ≥ 3.
    for (s, tol) in [
        (2.0001, 5e-6),
        (2.001, 3e-6),
        (2.01, 5e-7),
        (2.1, 1e-9),
        (3.0, 1e-11),
        (6.0, 1e-11),
    ] {
        let p = pair_scalars(s);
        let (x11, x12) = jeffery_xc(s);
        assert!(
            (p.x11c - x11).abs() <= tol,
            "X11C at {s}: {} vs {x11}",
            p.x11c
        );
        assert!(
            (p.x12c - x12).abs() <= tol,
            "X12C at {s}: {} vs {x12}",
            p.x12c
        );
    }
}

#[test]
fn truncation_is_continuous() {
    // At every change of the number of terms, the truncated sum equals the full one to the tail
    // tolerance, so F has no visible jump there; also check a fine scan for smoothness.
    let full_rows = coeffs::D_EVEN.len();
    let table = truncation_table();
    assert!(!table.is_empty());
    for &ymax in table {
        let s_break = 2.0 / ymax.sqrt();
        for s in [s_break * (1.0 - 1e-12), s_break * (1.0 + 1e-12)] {
            let a = pair_scalars(s).to_array();
            let b = pair_scalars_rows(s, full_rows).to_array();
            for i in 0..22 {
                assert!(
                    (a[i] - b[i]).abs() <= 2.0 * TAIL_TOLERANCE,
                    "{} at s = {s}",
                    i
                );
            }
        }
    }
    // Second differences on a fine grid stay at the size set by the curvature (no jumps).
    let h = 1e-3;
    let mut s = 2.2;
    while s < 8.0 {
        let (a, b, c) = (
            pair_scalars(s - h).to_array(),
            pair_scalars(s).to_array(),
            pair_scalars(s + h).to_array(),
        );
        for i in 0..22 {
            let d2 = (a[i] - 2.0 * b[i] + c[i]) / (h * h);
            let bound = 50.0 * b[i].abs().max(0.01) / ((s - 2.0) * (s - 2.0));
            assert!(
                d2.abs() <= bound,
                "{} at s = {s}: {d2}",
                PairScalars::NAMES[i]
            );
        }
        s += 0.0137;
    }
}

#[test]
fn simd_kernel_matches_plain_kernel() {
    let table = lane_table();
    for y in [0.1, 0.5, 0.9, 0.999] {
        let a = horner(table, y);
        let b = horner_kernel::<false>(table, y);
        for f in 0..24 {
            assert!(
                (a[f] - b[f]).abs() <= 1e-14 * b[f].abs().max(1.0),
                "lane {f}, y = {y}"
            );
        }
    }
}

#[test]
fn uses_all_terms_near_contact() {
    assert_eq!(rows_needed((2.0f64 / 2.05).powi(2)), coeffs::D_EVEN.len());
    assert!(rows_needed((2.0f64 / 6.0).powi(2)) < 40);
}

#[test]
fn rejects_bad_separation() {
    for s in [2.0, 1.5, -3.0, f64::NAN, f64::INFINITY] {
        match try_pair_scalars(s) {
            Err(HeteroaggError::InvalidInput { field, .. }) => assert_eq!(field, "s"),
            other => panic!("s = {s}: {other:?}"),
        }
    }
    assert!(try_pair_scalars(2.5).is_ok());
}

#[test]
#[ignore = "timing; run with --ignored --nocapture"]
fn timing_pair_scalars() {
    for s in [2.001, 2.1, 3.0, 6.0] {
        let mut med = Vec::new();
        for _ in 0..7 {
            let n = 20_000;
            let t0 = std::time::Instant::now();
            let mut acc = 0.0;
            for i in 0..n {
                acc += pair_scalars(std::hint::black_box(s + 1e-9 * i as f64)).x11a;
            }
            std::hint::black_box(acc);
            med.push(t0.elapsed().as_secs_f64() / n as f64 * 1e9);
        }
        med.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let x = 2.0 / s;
        println!(
            "s = {s}: {:.0} ns/call median of 7 ({:.0} min), {} rows",
            med[3],
            med[0],
            rows_needed(x * x)
        );
    }
}
