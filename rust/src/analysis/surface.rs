//! Surface composition φ_A of a cluster by the dart method (SPEC §7, paper "Surface
//! Composition"), and a hindrance-aware variant.
//!
//! One *view*: rotate the cluster by an orientation Q (uniform on SO(3)), look along −z' (the
//! viewer sits at +z'), project onto the (x', y') plane. The enclosing circle is centred at the
//! projected centre of mass, with radius R = max_p ρ_p + r_hit (ρ_p the projected distance of
//! centre p from the projected centre of mass), so it contains the whole projection (it is not the
//! minimal enclosing circle). `darts` points are drawn uniformly in the square [−R, R]².
//!
//! - [`SurfaceMethod::Paper`]: r_hit = a. A dart hits particle p if its projected distance to p is
//!   ρ ≤ a; it belongs to the front-most surface it hits, i.e. the particle with the largest
//!   visible height z'_p + sqrt(a² − ρ²).
//! - [`SurfaceMethod::Accessible`]: a probe sphere of radius a is lowered along −z' with its
//!   centre on the dart's line and stops at the first particle it touches: the one that maximises
//!   z'_p + sqrt((2a)² − ρ²) among those with ρ ≤ 2a, so r_hit = 2a. Surface buried in crevices
//!   that no other particle of the same size can reach (the flaw the paper notes of its own
//!   method) is never counted. This equals ballistic deposition of a probe from a random
//!   direction: φ_A is the probability that the first particle touched is an A.
//!
//! Per view, φ_A,k = hits on A / hits on the cluster; the result is the mean of φ_A,k over the
//! views (ratios averaged, as the paper averages over orientations; views without a hit are left
//! out). Orientation k uses its own random stream (ChaCha8, `set_stream`), so results do not
//! depend on the number of threads.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::shape::centre_of_mass;
use super::{validate_cluster, TYPE_A};
use crate::error::{HeteroaggError, Result};
use crate::interrupt::Interrupt;

/// Which surface the darts sample (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurfaceMethod {
    /// The paper's dart method: front-most visible surface of the projection.
    Paper,
    /// Hindrance-aware: the surface a probe sphere of radius a, coming along the view axis, touches.
    Accessible,
}

impl SurfaceMethod {
    /// Parse "paper" or "accessible".
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "paper" => Ok(Self::Paper),
            "accessible" => Ok(Self::Accessible),
            _ => Err(HeteroaggError::invalid(
                "method",
                format!("unknown surface method {name:?}; expected \"paper\" or \"accessible\""),
            )),
        }
    }
    fn hit_radius(self, radius: f64) -> f64 {
        match self {
            Self::Paper => radius,
            Self::Accessible => 2.0 * radius,
        }
    }
}

/// Dart counts of one view.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ViewCounts {
    /// Darts that hit an A particle.
    pub hits_a: u64,
    /// Darts that hit a B particle.
    pub hits_b: u64,
    /// Darts thrown (hits and misses).
    pub darts: u64,
    /// Half side R of the dart square, in the unit of the positions.
    pub half_side: f64,
}

impl ViewCounts {
    /// φ_A of this view, None without any hit.
    pub fn phi_a(&self) -> Option<f64> {
        let hits = self.hits_a + self.hits_b;
        (hits > 0).then(|| self.hits_a as f64 / hits as f64)
    }
}

/// Uniform uniform [0, 1) with 53 random bits.
#[inline]
fn unit_f64<R: Rng>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Rotation matrix uniform on SO(3) (Haar measure), from a uniform random unit quaternion
/// (Shoemake 1992: q = (√(1−u₁) sin 2πu₂, √(1−u₁) cos 2πu₂, √u₁ sin 2πu₃, √u₁ cos 2πu₃)).
pub fn random_rotation<R: Rng>(rng: &mut R) -> [[f64; 3]; 3] {
    use std::f64::consts::TAU;
    let (u1, u2, u3) = (unit_f64(rng), unit_f64(rng), unit_f64(rng));
    let (s1, s2) = ((1.0 - u1).sqrt(), u1.sqrt());
    let (x, y) = (s1 * (TAU * u2).sin(), s1 * (TAU * u2).cos());
    let (z, w) = (s2 * (TAU * u3).sin(), s2 * (TAU * u3).cos());
    crate::geometry::rotation_matrix([w, x, y, z])
}

/// One projected particle inside a grid cell.
#[derive(Clone, Copy)]
struct Disc {
    x: f64,
    y: f64,
    z: f64,
    is_a: bool,
}

/// Projected discs bucketed on a uniform 2-D grid covering [−R, R]²; every disc is listed in each
/// cell it overlaps, and each cell's list is sorted by decreasing depth z' (front first), which
/// lets a dart stop as soon as no later disc can be higher than the best hit.
struct ViewGrid {
    half_side: f64,
    n: usize,
    start: Vec<u32>,
    discs: Vec<Disc>,
}

/// Grid cells per hit radius (cell side = r_hit / CELLS_PER_RADIUS); 2 was fastest in the
/// benchmark for 100-particle clusters.
const CELLS_PER_RADIUS: f64 = 2.0;

impl ViewGrid {
    fn new(proj: &[Disc], r_hit: f64) -> Self {
        let rho_max = proj
            .iter()
            .map(|d| (d.x * d.x + d.y * d.y).sqrt())
            .fold(0.0f64, f64::max);
        let half_side = rho_max + r_hit;
        let n = ((2.0 * half_side * CELLS_PER_RADIUS / r_hit).ceil() as usize).clamp(1, 4096);
        let side = 2.0 * half_side / n as f64;
        let cell_lo = |c: usize| -half_side + c as f64 * side;
        let idx = |v: f64| (((v + half_side) / side).floor().max(0.0) as usize).min(n - 1);
        let r2 = r_hit * r_hit;
        // Cells overlapped by each disc (distance from the disc centre to the cell rectangle ≤ r).
        let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(proj.len() * 16);
        for (p, d) in proj.iter().enumerate() {
            let (i0, i1) = (idx(d.x - r_hit), idx(d.x + r_hit));
            let (j0, j1) = (idx(d.y - r_hit), idx(d.y + r_hit));
            for i in i0..=i1 {
                let dx = (cell_lo(i) - d.x).max(d.x - cell_lo(i + 1)).max(0.0);
                for j in j0..=j1 {
                    let dy = (cell_lo(j) - d.y).max(d.y - cell_lo(j + 1)).max(0.0);
                    if dx * dx + dy * dy <= r2 {
                        pairs.push(((i * n + j) as u32, p as u32));
                    }
                }
            }
        }
        // Sort by cell, then front to back (ties by index, for a total order).
        pairs.sort_unstable_by(|a, b| {
            a.0.cmp(&b.0).then_with(|| {
                proj[b.1 as usize]
                    .z
                    .total_cmp(&proj[a.1 as usize].z)
                    .then(a.1.cmp(&b.1))
            })
        });
        let mut start = vec![0u32; n * n + 1];
        for &(c, _) in &pairs {
            start[c as usize + 1] += 1;
        }
        for c in 0..n * n {
            start[c + 1] += start[c];
        }
        let discs = pairs.iter().map(|&(_, p)| proj[p as usize]).collect();
        Self {
            half_side,
            n,
            start,
            discs,
        }
    }
}

/// Throw `darts` darts at one view; returns the counts.
fn throw_darts(proj: &[Disc], r_hit: f64, darts: u64, rng: &mut ChaCha8Rng) -> ViewCounts {
    let grid = ViewGrid::new(proj, r_hit);
    let r2 = r_hit * r_hit;
    let nf = grid.n as f64;
    let scale = 1.0 / 4_294_967_296.0; // 2^-32
    let (mut hits_a, mut hits_b) = (0u64, 0u64);
    for _ in 0..darts {
        // Two 32-bit uniforms per 64-bit draw: ample resolution (2R / 2^32) for a dart.
        let u = rng.next_u64();
        let ux = (u >> 32) as f64 * scale;
        let uy = (u & 0xffff_ffff) as f64 * scale;
        let (i, j) = ((ux * nf) as usize, (uy * nf) as usize);
        let x = (2.0 * ux - 1.0) * grid.half_side;
        let y = (2.0 * uy - 1.0) * grid.half_side;
        let cell = i * grid.n + j;
        let (s, e) = (grid.start[cell] as usize, grid.start[cell + 1] as usize);
        let mut best = f64::NEG_INFINITY;
        let mut best_a = false;
        for d in &grid.discs[s..e] {
            if d.z + r_hit <= best {
                break; // sorted front to back: nothing further down can rise above `best`
            }
            let (dx, dy) = (x - d.x, y - d.y);
            let rho2 = dx * dx + dy * dy;
            if rho2 <= r2 {
                let h = d.z + (r2 - rho2).sqrt();
                if h > best {
                    best = h;
                    best_a = d.is_a;
                }
            }
        }
        if best > f64::NEG_INFINITY {
            if best_a {
                hits_a += 1;
            } else {
                hits_b += 1;
            }
        }
    }
    ViewCounts {
        hits_a,
        hits_b,
        darts,
        half_side: grid.half_side,
    }
}

fn project(positions: &[[f64; 3]], types: &[u8], q: &[[f64; 3]; 3]) -> Vec<Disc> {
    let c = centre_of_mass(positions);
    positions
        .iter()
        .zip(types)
        .map(|(p, &t)| {
            let r = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
            let dot = |row: &[f64; 3]| row[0] * r[0] + row[1] * r[1] + row[2] * r[2];
            Disc {
                x: dot(&q[0]),
                y: dot(&q[1]),
                z: dot(&q[2]),
                is_a: t == TYPE_A,
            }
        })
        .collect()
}

fn validate_darts(orientations: usize, darts: u64) -> Result<()> {
    if orientations == 0 || orientations as u64 > u32::MAX as u64 {
        return Err(HeteroaggError::invalid(
            "orientations",
            format!("must be in 1..=2^32-1, got {orientations}"),
        ));
    }
    if darts == 0 {
        return Err(HeteroaggError::invalid("darts", "must be >= 1"));
    }
    Ok(())
}

fn validate_surface_cluster(positions: &[[f64; 3]], types: &[u8], radius: f64) -> Result<()> {
    validate_cluster(positions, types, radius)?;
    if positions.is_empty() {
        return Err(HeteroaggError::invalid("positions", "cluster is empty"));
    }
    Ok(())
}

/// Dart stream of view `k` of cluster `cluster` (cluster 0 for single-cluster calls).
fn view_rng(seed: u64, cluster: u64, k: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((cluster << 32) | k);
    rng
}

/// Orientation of view `k` of cluster `cluster`: drawn from its own stream (top bit set), so the
/// darts of a view are the same whether its rotation is drawn or given explicitly.
fn view_rotation(seed: u64, cluster: u64, k: u64) -> [[f64; 3]; 3] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((1u64 << 63) | (cluster << 32) | k);
    random_rotation(&mut rng)
}

/// The `count` random view matrices that [`surface_counts`] uses with this `seed` (view k is
/// element k), e.g. to draw the projection of a given view.
pub fn random_rotations(count: usize, seed: u64) -> Vec<[[f64; 3]; 3]> {
    (0..count as u64)
        .map(|k| view_rotation(seed, 0, k))
        .collect()
}

/// Per-view dart counts for `orientations` random orientations (uniform on SO(3)).
/// View k draws its orientation from [`random_rotations`]`(.., seed)[k]` and its darts from
/// stream k of ChaCha8 seeded by `seed`.
pub fn surface_counts(
    positions: &[[f64; 3]],
    types: &[u8],
    radius: f64,
    method: SurfaceMethod,
    orientations: usize,
    darts: u64,
    seed: u64,
) -> Result<Vec<ViewCounts>> {
    validate_surface_cluster(positions, types, radius)?;
    validate_darts(orientations, darts)?;
    Ok(counts_unchecked(
        positions,
        types,
        radius,
        method,
        orientations,
        darts,
        seed,
        0,
        &Interrupt::new(),
    ))
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn counts_unchecked(
    positions: &[[f64; 3]],
    types: &[u8],
    radius: f64,
    method: SurfaceMethod,
    orientations: usize,
    darts: u64,
    seed: u64,
    cluster: u64,
    interrupt: &Interrupt,
) -> Vec<ViewCounts> {
    let r_hit = method.hit_radius(radius);
    (0..orientations)
        .into_par_iter()
        .map(|k| {
            // After a stop request the remaining views are skipped; the caller discards them.
            if interrupt.is_requested() {
                return ViewCounts::default();
            }
            let q = view_rotation(seed, cluster, k as u64);
            let mut rng = view_rng(seed, cluster, k as u64);
            let proj = project(positions, types, &q);
            throw_darts(&proj, r_hit, darts, &mut rng)
        })
        .collect()
}

/// Per-view dart counts for given rotation matrices (rows: x', y', view axis z'; the viewer is
/// at +z'). View k draws its darts from stream k of ChaCha8 seeded by `seed`.
pub fn surface_counts_for_rotations(
    positions: &[[f64; 3]],
    types: &[u8],
    radius: f64,
    method: SurfaceMethod,
    rotations: &[[[f64; 3]; 3]],
    darts: u64,
    seed: u64,
) -> Result<Vec<ViewCounts>> {
    validate_surface_cluster(positions, types, radius)?;
    validate_darts(rotations.len().max(1), darts)?;
    for (k, q) in rotations.iter().enumerate() {
        for a in 0..3 {
            for b in 0..3 {
                let dot: f64 = (0..3).map(|c| q[a][c] * q[b][c]).sum();
                let want = if a == b { 1.0 } else { 0.0 };
                if !dot.is_finite() || (dot - want).abs() > 1e-9 {
                    return Err(HeteroaggError::invalid(
                        "rotations",
                        format!("matrix {k} is not orthonormal (row {a}·row {b} = {dot})"),
                    ));
                }
            }
        }
    }
    let r_hit = method.hit_radius(radius);
    Ok(rotations
        .par_iter()
        .enumerate()
        .map(|(k, q)| {
            let mut rng = view_rng(seed, 0, k as u64);
            let proj = project(positions, types, q);
            throw_darts(&proj, r_hit, darts, &mut rng)
        })
        .collect())
}

/// Mean of the per-view φ_A over the views that were hit at least once.
pub(crate) fn mean_phi(counts: &[ViewCounts]) -> Result<f64> {
    let phis: Vec<f64> = counts.iter().filter_map(ViewCounts::phi_a).collect();
    if phis.is_empty() {
        return Err(HeteroaggError::numerical(
            "surface_composition",
            "no dart hit the cluster in any orientation; increase `darts`",
        ));
    }
    Ok(phis.iter().sum::<f64>() / phis.len() as f64)
}

/// Surface composition φ_A (fraction of the sampled surface belonging to A), averaged over
/// `orientations` random views with `darts` darts each (paper: 100 × 10⁵). See the module
/// documentation for the two methods.
pub fn surface_composition(
    positions: &[[f64; 3]],
    types: &[u8],
    radius: f64,
    method: SurfaceMethod,
    orientations: usize,
    darts: u64,
    seed: u64,
) -> Result<f64> {
    mean_phi(&surface_counts(
        positions,
        types,
        radius,
        method,
        orientations,
        darts,
        seed,
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_are_orthonormal_and_isotropic() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 20_000;
        let mut zz = [0.0; 3];
        for _ in 0..n {
            let q = random_rotation(&mut rng);
            for a in 0..3 {
                for b in 0..3 {
                    let dot: f64 = (0..3).map(|c| q[a][c] * q[b][c]).sum();
                    assert!((dot - if a == b { 1.0 } else { 0.0 }).abs() < 1e-12);
                }
                zz[a] += q[2][a] * q[2][a] / n as f64;
            }
        }
        // View axis uniform on the sphere: <n_i^2> = 1/3, sd of the mean ≈ 0.30/sqrt(n) = 0.002.
        for v in zz {
            assert!((v - 1.0 / 3.0).abs() < 0.01, "{v}");
        }
    }

    #[test]
    fn dimer_side_view_is_half() {
        let p = [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
        let t = [0u8, 1u8];
        let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let c = surface_counts_for_rotations(&p, &t, 1.0, SurfaceMethod::Paper, &[id], 200_000, 3)
            .unwrap();
        let phi = c[0].phi_a().unwrap();
        // Binomial sd: sqrt(0.25 / hits) ≈ 0.0022 for ~ 50% hits.
        assert!((phi - 0.5).abs() < 0.01, "{phi}");
        // Hit fraction = 2πa² / (2R)², R = 2a.
        let hit = (c[0].hits_a + c[0].hits_b) as f64 / 200_000.0;
        assert!(
            (hit - 2.0 * std::f64::consts::PI / 16.0).abs() < 0.005,
            "{hit}"
        );
    }

    #[test]
    fn independent_of_thread_count() {
        let p: Vec<[f64; 3]> = (0..10)
            .map(|i| [2.0 * i as f64, 0.3 * i as f64, 0.0])
            .collect();
        let t: Vec<u8> = (0..10).map(|i| (i % 3 == 0) as u8).collect();
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| surface_composition(&p, &t, 1.0, SurfaceMethod::Paper, 16, 5000, 9))
                .unwrap()
        };
        assert_eq!(run(1).to_bits(), run(3).to_bits());
        // Explicit rotations = the drawn ones give the same darts.
        let drawn = surface_counts(&p, &t, 1.0, SurfaceMethod::Accessible, 5, 3000, 9).unwrap();
        let given = surface_counts_for_rotations(
            &p,
            &t,
            1.0,
            SurfaceMethod::Accessible,
            &random_rotations(5, 9),
            3000,
            9,
        )
        .unwrap();
        assert_eq!(drawn, given);
    }
}
