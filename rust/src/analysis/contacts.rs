//! Contact network of a cluster (cell list, O(N)), coordination numbers and three-particle
//! angles (SPEC §7, paper eq 13).

use super::{dist2, validate_cluster, validate_contact_gap, TYPE_B};
use crate::error::Result;

/// Contacts of every particle in compressed-row form: the neighbours of particle `i` are
/// `neighbours[offsets[i]..offsets[i + 1]]`, sorted by index. Each pair appears in both rows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ContactList {
    pub offsets: Vec<usize>,
    pub neighbours: Vec<usize>,
}

impl ContactList {
    /// Neighbours (contacts) of particle `i`, sorted by index.
    pub fn of(&self, i: usize) -> &[usize] {
        &self.neighbours[self.offsets[i]..self.offsets[i + 1]]
    }
    /// Number of contacts of particle `i`.
    pub fn degree(&self, i: usize) -> usize {
        self.offsets[i + 1] - self.offsets[i]
    }
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Uniform grid over the bounding box with cell side ≥ `cutoff`, so all partners of a particle
/// within `cutoff` lie in the 27 surrounding cells. The cell side is enlarged when the box would
/// need more than ~4N cells (sparse or far-flung sets), which keeps memory and time O(N).
struct CellGrid {
    lo: [f64; 3],
    side: f64,
    dims: [usize; 3],
    start: Vec<usize>,
    order: Vec<usize>,
}

impl CellGrid {
    fn new(positions: &[[f64; 3]], cutoff: f64) -> Self {
        let n = positions.len();
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in positions {
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        if n == 0 {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        let limit = (4 * n).max(64) as f64;
        let mut side = cutoff;
        let mut dims_f = [1.0f64; 3];
        for _ in 0..64 {
            for d in 0..3 {
                dims_f[d] = ((hi[d] - lo[d]) / side).floor() + 1.0;
            }
            let total = dims_f[0] * dims_f[1] * dims_f[2];
            if total <= limit {
                break;
            }
            side *= (total / limit).cbrt().max(1.01);
        }
        let dims = [dims_f[0] as usize, dims_f[1] as usize, dims_f[2] as usize];
        let ncell = dims[0] * dims[1] * dims[2];
        let mut grid = Self {
            lo,
            side,
            dims,
            start: vec![0; ncell + 1],
            order: vec![0; n],
        };
        let cells: Vec<usize> = positions.iter().map(|p| grid.cell_of(p)).collect();
        for &c in &cells {
            grid.start[c + 1] += 1;
        }
        for c in 0..ncell {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            grid.order[fill[c]] = i;
            fill[c] += 1;
        }
        grid
    }

    fn coord(&self, p: &[f64; 3]) -> [usize; 3] {
        let mut ijk = [0usize; 3];
        for d in 0..3 {
            let v = ((p[d] - self.lo[d]) / self.side).floor();
            ijk[d] = (v.max(0.0) as usize).min(self.dims[d] - 1);
        }
        ijk
    }

    fn cell_of(&self, p: &[f64; 3]) -> usize {
        let [i, j, k] = self.coord(p);
        (i * self.dims[1] + j) * self.dims[2] + k
    }
}

/// Contact list of a cluster: pairs with gap h = |r_ij| − 2a ≤ `contact_gap` (SPEC §4, §7).
/// Cell-list search, O(N) time and memory.
pub fn contact_list(positions: &[[f64; 3]], radius: f64, contact_gap: f64) -> Result<ContactList> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(crate::error::HeteroaggError::invalid(
            "radius",
            format!("must be finite and > 0, got {radius}"),
        ));
    }
    validate_contact_gap(contact_gap, radius)?;
    Ok(contact_list_unchecked(positions, radius, contact_gap))
}

pub(crate) fn contact_list_unchecked(
    positions: &[[f64; 3]],
    radius: f64,
    contact_gap: f64,
) -> ContactList {
    let n = positions.len();
    let cutoff = 2.0 * radius + contact_gap;
    let cut2 = cutoff * cutoff;
    let grid = CellGrid::new(positions, cutoff);
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0);
    let mut neighbours = Vec::new();
    for (i, p) in positions.iter().enumerate() {
        let row_start = neighbours.len();
        let c = grid.coord(p);
        let range = |d: usize| c[d].saturating_sub(1)..=(c[d] + 1).min(grid.dims[d] - 1);
        for ci in range(0) {
            for cj in range(1) {
                for ck in range(2) {
                    let cell = (ci * grid.dims[1] + cj) * grid.dims[2] + ck;
                    for &j in &grid.order[grid.start[cell]..grid.start[cell + 1]] {
                        if j != i && dist2(p, &positions[j]) <= cut2 {
                            neighbours.push(j);
                        }
                    }
                }
            }
        }
        neighbours[row_start..].sort_unstable();
        offsets.push(neighbours.len());
    }
    ContactList {
        offsets,
        neighbours,
    }
}

/// Coordination number (number of contacts, h ≤ `contact_gap`) of every particle (SPEC §7).
pub fn coordination_numbers(
    positions: &[[f64; 3]],
    types: &[u8],
    radius: f64,
    contact_gap: f64,
) -> Result<Vec<u32>> {
    validate_cluster(positions, types, radius)?;
    validate_contact_gap(contact_gap, radius)?;
    let cl = contact_list_unchecked(positions, radius, contact_gap);
    Ok((0..cl.len()).map(|i| cl.degree(i) as u32).collect())
}

/// Mean coordination number of the minority (type 1, B) particles of a cluster, counting
/// contacts with particles of either type (paper Fig 9). NaN if the cluster has no B.
pub fn minority_coordination(
    positions: &[[f64; 3]],
    types: &[u8],
    radius: f64,
    contact_gap: f64,
) -> Result<f64> {
    validate_cluster(positions, types, radius)?;
    validate_contact_gap(contact_gap, radius)?;
    let cl = contact_list_unchecked(positions, radius, contact_gap);
    Ok(minority_mean(&cl, types))
}

pub(crate) fn minority_mean(cl: &ContactList, types: &[u8]) -> f64 {
    let (mut sum, mut count) = (0usize, 0usize);
    for (i, &t) in types.iter().enumerate() {
        if t == TYPE_B {
            sum += cl.degree(i);
            count += 1;
        }
    }
    if count == 0 {
        f64::NAN
    } else {
        sum as f64 / count as f64
    }
}

/// Three-particle angles in degrees (SPEC §7, paper eq 13): for every particle of type `center`
/// and every unordered pair of its contacting neighbours of type `ends`,
/// θ = 2 arcsin(d / (4a)), d the distance between the two end particles (the arcsin argument is
/// clamped to [−1, 1]). θ is the angle at the centre when both ends sit at 2a from it; it runs
/// from 60° (triangle) to 180° (straight chain). Order: centres by index, then pairs (j < k) by
/// index.
pub fn three_particle_angles(
    positions: &[[f64; 3]],
    types: &[u8],
    radius: f64,
    center: u8,
    ends: u8,
    contact_gap: f64,
) -> Result<Vec<f64>> {
    validate_cluster(positions, types, radius)?;
    validate_contact_gap(contact_gap, radius)?;
    for (name, t) in [("center", center), ("ends", ends)] {
        if t > TYPE_B {
            return Err(crate::error::HeteroaggError::invalid(
                name,
                format!("must be 0 (A) or 1 (B), got {t}"),
            ));
        }
    }
    let cl = contact_list_unchecked(positions, radius, contact_gap);
    Ok(angles_from_contacts(
        &cl, positions, types, radius, center, ends,
    ))
}

pub(crate) fn angles_from_contacts(
    cl: &ContactList,
    positions: &[[f64; 3]],
    types: &[u8],
    radius: f64,
    center: u8,
    ends: u8,
) -> Vec<f64> {
    let mut out = Vec::new();
    let mut nb: Vec<usize> = Vec::new();
    for (i, &t) in types.iter().enumerate() {
        if t != center {
            continue;
        }
        nb.clear();
        nb.extend(cl.of(i).iter().copied().filter(|&j| types[j] == ends));
        for (m, &j) in nb.iter().enumerate() {
            for &k in &nb[m + 1..] {
                let d = dist2(&positions[j], &positions[k]).sqrt();
                let s = (d / (4.0 * radius)).clamp(-1.0, 1.0);
                out.push(2.0 * s.asin().to_degrees());
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn octahedron() -> (Vec<[f64; 3]>, Vec<u8>) {
        let mut p = vec![[0.0; 3]];
        for d in 0..3 {
            for s in [-2.0, 2.0] {
                let mut x = [0.0; 3];
                x[d] = s;
                p.push(x);
            }
        }
        let mut t = vec![0u8; 7];
        t[0] = 1;
        (p, t)
    }

    #[test]
    fn octahedron_coordination_and_angles() {
        let (p, t) = octahedron();
        let nc = coordination_numbers(&p, &t, 1.0, 0.0).unwrap();
        assert_eq!(nc, vec![6, 1, 1, 1, 1, 1, 1]);
        assert_eq!(minority_coordination(&p, &t, 1.0, 0.0).unwrap(), 6.0);
        let mut th = three_particle_angles(&p, &t, 1.0, 1, 0, 0.0).unwrap();
        th.sort_by(f64::total_cmp);
        assert_eq!(th.len(), 15);
        // 12 neighbouring pairs at d = 2√2 a: θ = 2 asin(√2/2) = 90°; 3 opposite pairs, d = 4a.
        for &x in &th[..12] {
            assert!((x - 90.0).abs() < 1e-12, "{x}");
        }
        for &x in &th[12..] {
            assert!((x - 180.0).abs() < 1e-12, "{x}");
        }
    }

    #[test]
    fn cell_list_matches_brute_force() {
        // Pseudo-random cloud (LCG), including a far outlier that forces coarse cells.
        let mut s: u64 = 12345;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut p: Vec<[f64; 3]> = (0..300)
            .map(|_| [8.0 * rnd(), 8.0 * rnd(), 8.0 * rnd()])
            .collect();
        p.push([1e6, -3e5, 7.0]);
        let gap = 0.3;
        let cl = contact_list(&p, 1.0, gap).unwrap();
        for i in 0..p.len() {
            let brute: Vec<usize> = (0..p.len())
                .filter(|&j| j != i && dist2(&p[i], &p[j]).sqrt() - 2.0 <= gap)
                .collect();
            assert_eq!(cl.of(i), brute.as_slice(), "particle {i}");
        }
    }

    #[test]
    fn rejects_bad_input() {
        let (p, mut t) = octahedron();
        assert!(coordination_numbers(&p, &t, -1.0, 0.0).is_err());
        assert!(coordination_numbers(&p, &t, 1.0, -2.5).is_err());
        t[3] = 2;
        assert!(coordination_numbers(&p, &t, 1.0, 0.0).is_err());
    }
}
