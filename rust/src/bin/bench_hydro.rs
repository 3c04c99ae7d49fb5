//! Micro-benchmark of `hydro::solver::velocities` on compact random clusters:
//! `bench_hydro [N ...]` prints min and median wall time (ms) of the full call (and min of `Resistance::assemble`), parallel and
//! sequential, next to the bare dense algebra (`time_dense_algebra`).

use heteroagg::hydro::solver::{time_dense_algebra, velocities, HydroOptions, Resistance};

struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / ((1u64 << 53) as f64)
    }

    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// Compact cluster of `n` unit spheres, gaps log-uniform in [1e-3, 0.3] (as `heteroagg.bench`).
fn compact_cluster(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = Lcg(seed);
    let mut pos = vec![[0.0; 3]];
    while pos.len() < n {
        let m = pos.len() as f64;
        let c: [f64; 3] = std::array::from_fn(|k| pos.iter().map(|p| p[k]).sum::<f64>() / m);
        let mut best: Option<([f64; 3], f64)> = None;
        for _ in 0..8 {
            let base = pos[(rng.uniform() * m) as usize % pos.len()];
            let v: [f64; 3] = std::array::from_fn(|_| rng.normal());
            let nv = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let gap = (1e-3f64.ln() + rng.uniform() * (0.3f64.ln() - 1e-3f64.ln())).exp();
            let x: [f64; 3] = std::array::from_fn(|k| base[k] + (2.0 + gap) * v[k] / nv);
            let dist = |p: &[f64; 3]| {
                ((p[0] - x[0]).powi(2) + (p[1] - x[1]).powi(2) + (p[2] - x[2]).powi(2)).sqrt()
            };
            if pos.iter().any(|p| dist(p) < 2.0 + 0.999e-3) {
                continue;
            }
            let d = dist(&c);
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((x, d));
            }
        }
        if let Some((x, _)) = best {
            pos.push(x);
        }
    }
    pos
}

fn stats(mut t: Vec<f64>) -> (f64, f64) {
    t.sort_by(f64::total_cmp);
    (1e3 * t[0], 1e3 * t[t.len() / 2])
}

/// `bench_hydro calls N K par|seq`: only K calls (for instruction/cycle counting).
fn calls(args: &[String]) {
    let n: usize = args[0].parse().expect("N");
    let k: usize = args[1].parse().expect("K");
    let opts = HydroOptions {
        parallel: args[2] == "par",
        ..Default::default()
    };
    let x = compact_cluster(n, 1);
    let f = vec![[0.1, -0.2, 0.3]; n];
    let t = vec![[0.0; 3]; n];
    for _ in 0..k {
        std::hint::black_box(velocities(&x, &f, &t, 1.0, &opts).expect("solve"));
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().is_some_and(|a| a == "calls") {
        calls(&args[1..]);
        return;
    }
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("N"))
        .collect();
    let sizes = if sizes.is_empty() {
        vec![50, 100, 200]
    } else {
        sizes
    };
    println!("| N | mode | call min | call median | assemble min | dense min | dense median |");
    for &n in &sizes {
        let x = compact_cluster(n, 1);
        let mut rng = Lcg(7 + n as u64);
        let f: Vec<[f64; 3]> = (0..n)
            .map(|_| std::array::from_fn(|_| rng.normal()))
            .collect();
        let t = vec![[0.0; 3]; n];
        let reps = if n <= 100 { 30 } else { 10 };
        for parallel in [true, false] {
            let opts = HydroOptions {
                parallel,
                ..Default::default()
            };
            velocities(&x, &f, &t, 1.0, &opts).expect("solve");
            let call: Vec<f64> = (0..reps)
                .map(|_| {
                    let t0 = std::time::Instant::now();
                    std::hint::black_box(velocities(&x, &f, &t, 1.0, &opts).expect("solve"));
                    t0.elapsed().as_secs_f64()
                })
                .collect();
            let asm: Vec<f64> = (0..reps)
                .map(|_| {
                    let t0 = std::time::Instant::now();
                    std::hint::black_box(Resistance::assemble(&x, &opts).expect("assemble"));
                    t0.elapsed().as_secs_f64()
                })
                .collect();
            let dense: Vec<f64> = (0..reps).map(|_| time_dense_algebra(n, parallel)).collect();
            let (c0, c1) = stats(call);
            let (d0, d1) = stats(dense);
            let (a0, _) = stats(asm);
            let mode = if parallel { "par" } else { "seq" };
            println!("| {n} | {mode} | {c0:.2} | {c1:.2} | {a0:.2} | {d0:.2} | {d1:.2} |");
        }
    }
}
