//! Encounter models: the plug-in point of the Monte Carlo loop (SPEC §4, §6).
//!
//! The engine samples the pair, the offset and the orientations, places the two aggregates and
//! hands them to an [`EncounterModel`]; the model decides the outcome and returns the final
//! particle coordinates. `Ballistic` (every encounter aggregates, R = a P^{1/3}) validates the
//! engine against the Smoluchowski equation; the Stokesian-dynamics DEM implements the same trait.

use std::sync::Arc;
use std::time::Instant;

use super::aggregate::{self, dist2};
use crate::error::{HeteroaggError, Result};
use crate::interrupt::Interrupt;

/// Outcome of one encounter (SPEC §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// A particle of i touched a particle of j; the output holds the merged structure.
    Aggregated = 0,
    /// No contact; j went downstream to the mirror position.
    Missed = 1,
    /// Strain limit reached without contact (counted as missed, reported separately).
    Timeout = 2,
}

impl Outcome {
    /// Integer code used in the tables (0 aggregated, 1 missed, 2 timeout).
    pub fn code(self) -> u8 {
        self as u8
    }
    /// Inverse of [`Outcome::code`].
    pub fn from_code(c: u8) -> Result<Self> {
        match c {
            0 => Ok(Self::Aggregated),
            1 => Ok(Self::Missed),
            2 => Ok(Self::Timeout),
            _ => Err(HeteroaggError::invalid(
                "outcome",
                format!("unknown outcome code {c}"),
            )),
        }
    }
}

/// The two aggregates of one encounter, already rotated and placed (SPEC §4 set-up): lengths in
/// radii, i with its centre of mass at the origin, j centred at (x, y, −sign(y)(5R_i + R_j)).
#[derive(Clone, Debug)]
pub struct EncounterInput<'a> {
    pub positions_i: &'a [[f64; 3]],
    pub types_i: &'a [u8],
    pub positions_j: &'a [[f64; 3]],
    pub types_j: &'a [u8],
    /// Offset (x, y) of j in the cross section, radii.
    pub offset: [f64; 2],
    /// Index of this encounter in the realization (0-based); with `seed`, names a random stream.
    pub encounter_index: u64,
    /// Seed of the realization.
    pub seed: u64,
    /// Stop token the model polls during a long encounter (see [`crate::interrupt`]).
    pub interrupt: &'a Interrupt,
    /// [`EncounterModel::encounter_resumable`]: suspend once this instant has passed (the
    /// session's wall-clock limit); `None` for no limit.
    pub deadline: Option<Instant>,
    /// [`EncounterModel::encounter_resumable`]: the state of this encounter returned by an
    /// earlier suspended call, to continue from.
    pub resume: Option<&'a [u8]>,
}

/// End of [`EncounterModel::encounter_resumable`].
#[derive(Clone, Debug)]
pub enum EncounterEnd {
    Done(EncounterOutput),
    /// Suspended by the interrupt token or the deadline: the model's own encoded state, to be
    /// passed back as `resume` with the same input.
    Suspended(Vec<u8>),
}

/// Result of one encounter.
#[derive(Clone, Debug)]
pub struct EncounterOutput {
    pub outcome: Outcome,
    /// Final centres of all particles, i's first then j's, in the frame of the input (radii).
    /// Aggregated: the merged structure. Missed/Timeout: each aggregate's new shape.
    pub positions: Vec<[f64; 3]>,
    /// Integration steps taken (0 for the ballistic model).
    pub steps: u64,
    /// Strain γ̇Δt simulated in the encounter.
    pub strain: f64,
    /// Wall time of the encounter, seconds (informative only; not part of the state).
    pub wall_seconds: f64,
}

/// An encounter model. Must be thread-safe: one instance serves parallel realizations.
pub trait EncounterModel: Send + Sync {
    /// Model name as used in configurations ("ballistic", "sd-dem").
    fn name(&self) -> &str;

    /// Radius entering the encounter frequency (eq 1) and the cross section, in radii.
    /// Default: the outer radius max_p |x_p − x_cm| + a.
    fn collision_radius(&self, positions: &[[f64; 3]]) -> f64 {
        aggregate::outer_radius(positions)
    }

    /// Run one encounter (ignores `deadline` and `resume`; an interrupt is an error).
    fn encounter(&self, input: &EncounterInput) -> Result<EncounterOutput>;

    /// Run one encounter that may be suspended by `interrupt` or `deadline` and continued
    /// from `resume`, with the result of the uninterrupted encounter. Default: models whose
    /// encounters are short run [`Self::encounter`] and cannot resume.
    fn encounter_resumable(&self, input: &EncounterInput) -> Result<EncounterEnd> {
        if input.resume.is_some() {
            return Err(HeteroaggError::invalid(
                "resume",
                format!("the {} model cannot resume an encounter", self.name()),
            ));
        }
        self.encounter(input).map(EncounterEnd::Done)
    }
}

/// Validation model (SPEC §6): every encounter aggregates and an aggregate of P primaries has
/// the collision radius R = a P^{1/3}.
///
/// The merged coordinates stay a physical contact structure: j is translated along the line from
/// its particle nearest to i's centre towards i's particle nearest to that one, up to the first
/// contact of any pair (first root of |x_q + s d − x_p| = 2a), so no particles overlap.
#[derive(Clone, Copy, Debug, Default)]
pub struct Ballistic;

impl EncounterModel for Ballistic {
    fn name(&self) -> &str {
        "ballistic"
    }

    fn collision_radius(&self, positions: &[[f64; 3]]) -> f64 {
        (positions.len() as f64).cbrt()
    }

    fn encounter(&self, input: &EncounterInput) -> Result<EncounterOutput> {
        let t0 = std::time::Instant::now();
        let pi = input.positions_i;
        let pj = input.positions_j;
        if pi.is_empty() || pj.is_empty() {
            return Err(HeteroaggError::invalid(
                "positions",
                "empty aggregate in encounter",
            ));
        }
        let ci = aggregate::centroid(pi);
        let q_star = argmin(pj, &ci);
        let p_star = argmin(pi, &pj[q_star]);
        let w = sub(&pi[p_star], &pj[q_star]);
        let len = dist2(&pi[p_star], &pj[q_star]).sqrt();
        if len.is_nan() || len <= 0.0 {
            return Err(HeteroaggError::numerical(
                "ballistic",
                "coincident particles",
            ));
        }
        let d = [w[0] / len, w[1] / len, w[2] / len];
        let s_min = first_contact(pi, pj, &d, (len - 2.0).max(0.0));
        let mut positions = Vec::with_capacity(pi.len() + pj.len());
        positions.extend_from_slice(pi);
        positions.extend(pj.iter().map(|q| {
            [
                q[0] + s_min * d[0],
                q[1] + s_min * d[1],
                q[2] + s_min * d[2],
            ]
        }));
        Ok(EncounterOutput {
            outcome: Outcome::Aggregated,
            positions,
            steps: 0,
            strain: 0.0,
            wall_seconds: t0.elapsed().as_secs_f64(),
        })
    }
}

/// Model parameters passed from the configuration to [`make_model`].
#[derive(Clone, Debug, PartialEq)]
pub struct ModelOptions {
    /// Strain γ̇Δt of restructuring after first contact (SPEC §4, default 10).
    pub restructure_strain: f64,
    /// Strain limit of one encounter (SPEC §4, default 500).
    pub max_encounter_strain: f64,
    /// Physical parameters by name, SI (the fields of `PhysicalParams`: "radius", "shear_rate",
    /// "psi_a", "psi_b", "hamaker", ...), and "encounter_tolerance", the DEM step tolerance in
    /// radii.
    pub physical: Vec<(String, f64)>,
}

impl ModelOptions {
    /// A physical parameter by name (SI), if given.
    pub fn physical(&self, name: &str) -> Option<f64> {
        self.physical
            .iter()
            .find(|(k, _)| k == name)
            .map(|&(_, v)| v)
    }
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            restructure_strain: 10.0,
            max_encounter_strain: 500.0,
            physical: vec![("radius".into(), 500e-9), ("shear_rate".into(), 10.0)],
        }
    }
}

/// Build an encounter model by name ("ballistic" or "sd-dem").
pub fn make_model(name: &str, opts: &ModelOptions) -> Result<Arc<dyn EncounterModel>> {
    match name {
        "ballistic" => Ok(Arc::new(Ballistic)),
        "sd-dem" => Ok(Arc::new(crate::dem::encounter::SdDem::from_model_options(
            opts,
        )?)),
        other => Err(HeteroaggError::invalid(
            "encounter_model",
            format!("unknown encounter model {other:?} (expected \"sd-dem\" or \"ballistic\")"),
        )),
    }
}

/// Root s ≥ 0 of |w + s d|² = 4 (w = x_q − x_p, |d| = 1) if q, moving along d, hits p.
#[inline]
fn contact_root(w: &[f64; 3], d: &[f64; 3]) -> Option<f64> {
    let b = dot(w, d);
    if b >= 0.0 {
        return None; // receding along d
    }
    let disc = b * b - (dot(w, w) - 4.0);
    if disc < 0.0 {
        return None;
    }
    Some((-b - disc.sqrt()).max(0.0))
}

/// Smallest translation s ∈ [0, s_max] of the particles `pj` along the unit vector `d` at which
/// one of them touches one of `pi` (unit spheres), s_max if none does before.
///
/// Only pairs whose separation perpendicular to d is below 2a can touch, so the particles of
/// i are binned on a square grid of side 2a in the plane ⊥ d and each particle of j checks the
/// 3×3 neighbouring cells: O(P_i + P_j) instead of O(P_i P_j).
pub fn first_contact(pi: &[[f64; 3]], pj: &[[f64; 3]], d: &[f64; 3], s_max: f64) -> f64 {
    // orthonormal basis (e1, e2) of the plane ⊥ d
    let helper = if d[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let c = dot(&helper, d);
    let e1 = {
        let v = [
            helper[0] - c * d[0],
            helper[1] - c * d[1],
            helper[2] - c * d[2],
        ];
        let n = dot(&v, &v).sqrt();
        [v[0] / n, v[1] / n, v[2] / n]
    };
    let e2 = [
        d[1] * e1[2] - d[2] * e1[1],
        d[2] * e1[0] - d[0] * e1[2],
        d[0] * e1[1] - d[1] * e1[0],
    ];
    let cell = |x: &[f64; 3]| {
        (
            (dot(x, &e1) * 0.5).floor() as i64,
            (dot(x, &e2) * 0.5).floor() as i64,
        )
    };
    let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> =
        std::collections::HashMap::with_capacity(pi.len());
    for (k, p) in pi.iter().enumerate() {
        grid.entry(cell(p)).or_default().push(k);
    }
    let mut s_min = s_max;
    for q in pj {
        let (cu, cv) = cell(q);
        for du in -1..=1 {
            for dv in -1..=1 {
                if let Some(list) = grid.get(&(cu + du, cv + dv)) {
                    for &k in list {
                        if let Some(s) = contact_root(&sub(q, &pi[k]), d) {
                            s_min = s_min.min(s);
                        }
                    }
                }
            }
        }
    }
    s_min
}

fn argmin(points: &[[f64; 3]], target: &[f64; 3]) -> usize {
    let mut best = 0;
    let mut best_d = f64::INFINITY;
    for (k, p) in points.iter().enumerate() {
        let d = dist2(p, target);
        if d < best_d {
            best_d = d;
            best = k;
        }
    }
    best
}

#[inline]
fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ballistic_merge_touches_without_overlap() {
        let pi = vec![[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.8, 0.3]];
        let pj = vec![[0.5, 0.2, -12.0], [0.5, 2.2, -12.0]];
        let input = EncounterInput {
            positions_i: &pi,
            types_i: &[0, 0, 1],
            positions_j: &pj,
            types_j: &[1, 0],
            offset: [0.5, 1.2],
            encounter_index: 0,
            seed: 0,
            interrupt: &Interrupt::new(),
            deadline: None,
            resume: None,
        };
        let out = Ballistic.encounter(&input).unwrap();
        assert_eq!(out.outcome, Outcome::Aggregated);
        assert_eq!(out.positions.len(), 5);
        let mut min_d = f64::INFINITY;
        for p in &out.positions[..3] {
            for q in &out.positions[3..] {
                min_d = min_d.min(dist2(p, q).sqrt());
            }
        }
        assert!(
            (min_d - 2.0).abs() < 1e-12,
            "closest inter-aggregate distance {min_d}"
        );
        // j moved rigidly
        let d0 = dist2(&pj[0], &pj[1]);
        assert!((dist2(&out.positions[3], &out.positions[4]) - d0).abs() < 1e-12);
        assert!((Ballistic.collision_radius(&pi) - 3f64.cbrt()).abs() < 1e-15);
    }

    /// The grid search finds the same first contact as the direct search over all pairs.
    #[test]
    fn first_contact_matches_brute_force() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for trial in 0..200 {
            let mut cloud = |n: usize, c: [f64; 3]| -> Vec<[f64; 3]> {
                (0..n)
                    .map(|_| {
                        let r: [f64; 3] = [rng.random(), rng.random(), rng.random()];
                        [
                            c[0] + 12.0 * r[0] - 6.0,
                            c[1] + 12.0 * r[1] - 6.0,
                            c[2] + 12.0 * r[2] - 6.0,
                        ]
                    })
                    .collect()
            };
            let pi = cloud(1 + trial % 40, [0.0; 3]);
            let pj = cloud(1 + trial % 23, [1.0, -2.0, -40.0]);
            let d = {
                let v = [0.3 * (trial as f64).sin(), 0.2, 1.0];
                let n = dot(&v, &v).sqrt();
                [v[0] / n, v[1] / n, v[2] / n]
            };
            let mut brute = 1e3;
            for p in &pi {
                for q in &pj {
                    if let Some(s) = contact_root(&sub(q, p), &d) {
                        brute = f64::min(brute, s);
                    }
                }
            }
            assert_eq!(first_contact(&pi, &pj, &d, 1e3), brute, "trial {trial}");
        }
    }

    #[test]
    fn model_selection() {
        assert_eq!(
            make_model("ballistic", &ModelOptions::default())
                .unwrap()
                .name(),
            "ballistic"
        );
        assert_eq!(
            make_model("sd-dem", &ModelOptions::default())
                .unwrap()
                .name(),
            "sd-dem"
        );
        assert!(make_model("foo", &ModelOptions::default()).is_err());
    }
}
