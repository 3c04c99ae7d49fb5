//! Engine-level tests of the Monte Carlo loop (SPEC §6).

use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::aggregate::{centroid, outer_radius};
use super::*;
use crate::error::Result;
use crate::interrupt::Interrupt;

fn ballistic_config(n: u64, seed: u64) -> McConfig {
    McConfig {
        x_a: 0.7,
        n_particles: n,
        seed,
        strain_end: 1e4,
        model: "ballistic".into(),
        contact_gap: 1e-9,
        surface_orientations: 4,
        surface_darts: 200,
        ..McConfig::default()
    }
}

fn engine(n: u64, seed: u64) -> Engine {
    Engine::new(ballistic_config(n, seed), Arc::new(Ballistic)).unwrap()
}

/// eqs 1–2: the O(N) power-sum total equals the direct double sum.
#[test]
fn total_frequency_matches_direct_sum() {
    let mut e = engine(60, 3);
    e.advance(30, None).unwrap();
    let r: Vec<f64> = e
        .population()
        .iter()
        .map(|a| a.ballistic_radius())
        .collect();
    let mut direct = 0.0;
    for i in 0..r.len() {
        for j in i + 1..r.len() {
            direct += (4.0 / 3.0) * 1.2f64.powi(3) * (r[i] + r[j]).powi(3) / e.volume();
        }
    }
    let f = e.total_frequency();
    assert!((f - direct).abs() <= 1e-12 * direct, "{f} vs {direct}");
    // Monomers only: f_tot = N(N−1)/2 · (4/3)ζ³ 8a³/ΔV.
    let e0 = engine(50, 1);
    let expect = 50.0 * 49.0 / 2.0 * (4.0 / 3.0) * 1.2f64.powi(3) * 8.0 / e0.volume();
    assert!((e0.total_frequency() - expect).abs() < 1e-13 * expect);
}

/// eq 4: unordered pairs are picked with probability f_ij/f_tot (chi-square over all pairs).
#[test]
fn pair_selection_frequencies() {
    let mut e = engine(20, 8);
    e.advance(5, None).unwrap();
    let n = e.population().len();
    assert_eq!(n, 15);
    let r: Vec<f64> = e
        .population()
        .iter()
        .map(|a| a.ballistic_radius())
        .collect();
    assert!(r.iter().any(|&x| x > 1.0));
    let (w, total) = e.partial_sums();
    let mut counts = vec![0u64; n * n];
    let samples = 600_000u64;
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    for _ in 0..samples {
        let (i, j) = e.select_pair(&w, total, rng.random(), rng.random());
        assert_ne!(i, j);
        counts[i.min(j) * n + i.max(j)] += 1;
    }
    let norm: f64 = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .map(|(i, j)| (r[i] + r[j]).powi(3))
        .sum();
    let mut chi2 = 0.0;
    let mut dof = 0;
    for i in 0..n {
        for j in i + 1..n {
            let expect = samples as f64 * (r[i] + r[j]).powi(3) / norm;
            chi2 += (counts[i * n + j] as f64 - expect).powi(2) / expect;
            dof += 1;
        }
    }
    // dof = 104; P(chi2 > 160) ≈ 3e-4.
    assert_eq!(dof, 105);
    assert!(chi2 < 160.0, "chi2 = {chi2} for {dof} pairs");
}

/// Volume doubling clones the population and doubles ΔV: the size distribution per volume and
/// φ = Σ P (4/3)πa³/ΔV are unchanged; φ is conserved by every event.
#[test]
fn volume_doubling_preserves_distribution_and_phi() {
    let mut e = engine(40, 5);
    let phi = |e: &Engine| {
        let p: usize = e.population().iter().map(|a| a.size()).sum();
        p as f64 * (4.0 / 3.0) * std::f64::consts::PI / e.volume()
    };
    let mut seen = 0;
    let mut prev_pop: Vec<Aggregate> = e.population().to_vec();
    let mut prev_v = e.volume();
    while seen < 3 {
        e.advance(1, None).unwrap();
        assert!((phi(&e) - 1e-4).abs() < 1e-16, "phi = {}", phi(&e));
        if e.doublings() > seen {
            seen = e.doublings();
            let pop = e.population();
            let half = pop.len() / 2;
            assert_eq!(pop.len(), 2 * half);
            assert!((e.volume() - 2.0 * prev_v).abs() < 1e-9 * prev_v);
            // histogram of sizes per volume equal before the clone (after the merge) and after
            for k in 0..half {
                assert_eq!(pop[k + half].positions, pop[k].positions);
                assert_eq!(pop[k + half].types, pop[k].types);
                assert_ne!(pop[k + half].id, pop[k].id);
            }
            let mass_before: usize = prev_pop.iter().map(|a| a.size()).sum();
            let mass_half: usize = pop[..half].iter().map(|a| a.size()).sum();
            assert_eq!(mass_before, mass_half);
            assert_eq!(half as f64, (0.75f64 * 40.0).ceil() - 1.0);
        }
        prev_pop = e.population().to_vec();
        prev_v = e.volume();
    }
    let ids: std::collections::HashSet<u64> = e.population().iter().map(|a| a.id).collect();
    assert_eq!(ids.len(), e.population().len(), "ids are unique");
}

/// A model that checks the set-up geometry (SPEC §4) and returns Missed with the shapes unchanged.
struct Probe {
    seen: Mutex<Vec<[f64; 4]>>,
}

impl EncounterModel for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn encounter(&self, input: &EncounterInput) -> Result<EncounterOutput> {
        let ci = centroid(input.positions_i);
        let cj = centroid(input.positions_j);
        let ri = outer_radius(input.positions_i);
        let rj = outer_radius(input.positions_j);
        assert!(ci.iter().all(|c| c.abs() < 1e-12));
        assert!((cj[0] - input.offset[0]).abs() < 1e-12 && (cj[1] - input.offset[1]).abs() < 1e-12);
        let expect_z = -input.offset[1].signum() * (5.0 * ri + rj);
        assert!((cj[2] - expect_z).abs() < 1e-9, "{} vs {}", cj[2], expect_z);
        let rho = 1.2 * (ri + rj);
        self.seen.lock().unwrap().push([
            input.offset[0],
            input.offset[1],
            rho,
            input.positions_i.len() as f64,
        ]);
        let mut positions = input.positions_i.to_vec();
        positions.extend_from_slice(input.positions_j);
        Ok(EncounterOutput {
            outcome: Outcome::Missed,
            positions,
            steps: 1,
            strain: 0.5,
            wall_seconds: 0.0,
        })
    }
}

#[test]
fn placement_and_missed_encounters() {
    let cfg = McConfig {
        model: "probe".into(),
        strain_end: 1e12,
        ..ballistic_config(10, 2)
    };
    let probe = Arc::new(Probe {
        seen: Mutex::new(Vec::new()),
    });
    let mut e = Engine::new(cfg, probe.clone()).unwrap();
    e.advance(200, None).unwrap();
    assert_eq!(e.population().len(), 10);
    assert_eq!(e.aggregation_events(), 0);
    let seen = probe.seen.lock().unwrap();
    assert_eq!(seen.len(), 200);
    // monomers: ρ = 1.2·(2) and offsets inside the disk
    for s in seen.iter() {
        assert!((s[2] - 2.4).abs() < 1e-12);
        assert!(s[0].hypot(s[1]) <= s[2]);
    }
    assert!(e.tables().events.outcome.iter().all(|&o| o == 1));
    assert!(e.tables().events.id_product.iter().all(|&o| o == NO_ID));
}

/// Quiescence intervals (eq 3): with only monomers and a Missed model, f_tot is constant, so the
/// strain increments are exponential with mean 1/f_tot (checked to 4 standard errors).
#[test]
fn quiescence_intervals_are_exponential() {
    let cfg = McConfig {
        model: "probe".into(),
        n_particles: 10,
        strain_end: 1e12,
        ..ballistic_config(10, 4)
    };
    let mut e = Engine::new(
        cfg,
        Arc::new(Probe {
            seen: Mutex::new(Vec::new()),
        }),
    )
    .unwrap();
    let f = e.total_frequency();
    let n = 20_000;
    e.advance(n, None).unwrap();
    let s = &e.tables().events.strain;
    let incr: Vec<f64> = std::iter::once(s[0])
        .chain(s.windows(2).map(|w| w[1] - w[0]))
        .collect();
    let mean = incr.iter().sum::<f64>() / n as f64;
    let var = incr.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
    let se = (1.0 / f) / (n as f64).sqrt();
    assert!(
        (mean - 1.0 / f).abs() < 4.0 * se,
        "mean {mean} vs {}",
        1.0 / f
    );
    assert!((var.sqrt() * f - 1.0).abs() < 0.05);
}

#[test]
fn stops_at_strain_end_and_max_encounters() {
    let mut cfg = ballistic_config(30, 1);
    cfg.strain_end = 300.0;
    let mut e = Engine::new(cfg.clone(), Arc::new(Ballistic)).unwrap();
    assert_eq!(e.run_to_end().unwrap(), Status::Done(StopReason::StrainEnd));
    assert!(e.strain() <= 300.0 && e.encounters() > 0);
    cfg.max_encounters = Some(7);
    cfg.strain_end = 1e9;
    let mut e = Engine::new(cfg, Arc::new(Ballistic)).unwrap();
    assert_eq!(
        e.run_to_end().unwrap(),
        Status::Done(StopReason::MaxEncounters)
    );
    assert_eq!(e.encounters(), 7);
    assert_eq!(e.tables().events.len(), 7);
}

/// Realizations are pure functions of (seed, config): identical for 1 and 2 threads and equal
/// to sequential runs.
#[test]
fn realizations_independent_of_thread_count() {
    let cfg = ballistic_config(80, 0);
    let seeds = [4u64, 9, 17];
    let run = |threads: usize| -> Vec<McTables> {
        run_realizations(
            &cfg,
            &seeds,
            Some(threads),
            Arc::new(Ballistic),
            &Interrupt::new(),
        )
        .unwrap()
        .into_iter()
        .map(|r| r.0)
        .collect()
    };
    let (a, b) = (run(1), run(2));
    for k in 0..seeds.len() {
        assert!(a[k].same_result(&b[k]));
        let mut e = engine(80, seeds[k]);
        e.run_to_end().unwrap();
        assert!(e.tables().same_result(&a[k]));
        assert!(a[k].timeseries.len() > 10);
    }
    assert!(!a[0].same_result(&a[1]));
}

/// Ballistic, except that during encounter `at`, the first time it is run, Ctrl-C arrives: it
/// requests the token it is given and then either returns what a polling model returns (a long
/// encounter stopped, `in_encounter`) or completes, so that the stop lands in the work that
/// follows (the snapshot analysis when one is due).
struct InterruptedAt {
    at: u64,
    in_encounter: bool,
    fired: std::sync::atomic::AtomicBool,
}

impl EncounterModel for InterruptedAt {
    fn name(&self) -> &str {
        "ballistic"
    }
    fn collision_radius(&self, positions: &[[f64; 3]]) -> f64 {
        Ballistic.collision_radius(positions)
    }
    fn encounter(&self, input: &EncounterInput) -> Result<EncounterOutput> {
        if input.encounter_index == self.at && !self.fired.swap(true, Ordering::Relaxed) {
            input.interrupt.request();
            if self.in_encounter {
                input.interrupt.check()?;
            }
        }
        Ballistic.encounter(input)
    }
}

/// An interrupt inside an encounter discards that encounter: the state is the one after the
/// previous encounter, and continuing (directly or from a checkpoint) gives the uninterrupted
/// result bit for bit.
#[test]
fn interrupted_encounter_is_discarded_and_the_run_continues_exactly() {
    let mut full = engine(80, 5);
    full.run_to_end().unwrap();

    let model = Arc::new(InterruptedAt {
        at: 41,
        in_encounter: true,
        fired: Default::default(),
    });
    let mut e = Engine::new(ballistic_config(80, 5), model.clone()).unwrap();
    let err = e.advance(u64::MAX, None).unwrap_err();
    assert_eq!(err, crate::error::HeteroaggError::Interrupted);
    assert_eq!(e.encounters(), 41);
    // Still requested: the engine refuses to go on until the token is cleared.
    assert!(e.advance(1, None).is_err());
    assert_eq!(e.encounters(), 41);

    let dir = std::env::temp_dir().join(format!("heteroagg-mc-int-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ck.bin");
    e.save_checkpoint(&path).unwrap();
    let mut resumed =
        Engine::load_checkpoint(&path, Some(&ballistic_config(80, 5)), model).unwrap();
    assert!(!resumed.interrupt().is_requested());
    resumed.run_to_end().unwrap();
    assert!(resumed.tables().same_result(full.tables()));

    e.interrupt().clear();
    e.run_to_end().unwrap();
    assert!(e.tables().same_result(full.tables()));
    assert_eq!(e.population(), full.population());
    std::fs::remove_dir_all(&dir).unwrap();

    // Parallel realizations stop on a requested token.
    let stop = Interrupt::new();
    stop.request();
    let r = run_realizations(
        &ballistic_config(40, 1),
        &[1, 2, 3],
        Some(2),
        Arc::new(Ballistic),
        &stop,
    );
    assert_eq!(r.err(), Some(crate::error::HeteroaggError::Interrupted));
}

/// An interrupt during a snapshot analysis rolls the whole encounter back (tables, population,
/// counters), and the continued run equals the uninterrupted one.
#[test]
fn interrupted_snapshot_rolls_the_encounter_back() {
    let cfg = McConfig {
        snapshot_every: 20,
        ..ballistic_config(80, 9)
    };
    let mut full = Engine::new(cfg.clone(), Arc::new(Ballistic)).unwrap();
    full.run_to_end().unwrap();
    let mut prefix = Engine::new(cfg.clone(), Arc::new(Ballistic)).unwrap();
    prefix.advance(59, None).unwrap();

    let model = Arc::new(InterruptedAt {
        at: 59,
        in_encounter: false,
        fired: Default::default(),
    });
    let mut e = Engine::new(cfg, model).unwrap();
    let err = e.advance(u64::MAX, None).unwrap_err();
    assert_eq!(err, crate::error::HeteroaggError::Interrupted);
    assert_eq!(e.encounters(), 59);
    assert!(e.tables().same_result(prefix.tables()));
    assert_eq!(e.population(), prefix.population());
    assert_eq!(e.strain().to_bits(), prefix.strain().to_bits());
    e.interrupt().clear();
    e.run_to_end().unwrap();
    assert!(e.tables().same_result(full.tables()));
}

/// Ballistic, but every encounter whose index is 3 mod 7 suspends on its first call (as the
/// SD-DEM does at the wall-clock limit, or on Ctrl-C when `by_interrupt`) and completes when
/// it is given back its state; the state names the encounter.
struct SuspendsOnce {
    by_interrupt: bool,
    suspensions: std::sync::atomic::AtomicU64,
}

impl EncounterModel for SuspendsOnce {
    fn name(&self) -> &str {
        "ballistic"
    }
    fn collision_radius(&self, positions: &[[f64; 3]]) -> f64 {
        Ballistic.collision_radius(positions)
    }
    fn encounter(&self, input: &EncounterInput) -> Result<EncounterOutput> {
        Ballistic.encounter(input)
    }
    fn encounter_resumable(&self, input: &EncounterInput) -> Result<EncounterEnd> {
        let tag = input.encounter_index.to_le_bytes().to_vec();
        match input.resume {
            Some(state) => {
                assert_eq!(
                    state,
                    tag.as_slice(),
                    "resumed with another encounter's state"
                );
                Ballistic.encounter(input).map(EncounterEnd::Done)
            }
            None if input.encounter_index % 7 == 3 => {
                self.suspensions.fetch_add(1, Ordering::Relaxed);
                if self.by_interrupt {
                    input.interrupt.request();
                }
                Ok(EncounterEnd::Suspended(tag))
            }
            None => Ballistic.encounter(input).map(EncounterEnd::Done),
        }
    }
}

/// A suspended encounter is kept as pending (not committed), saved in the checkpoint and
/// continued after a resume, by the wall-clock limit (`Status::WallTimeLimit`) or by an
/// interrupt (`Err(Interrupted)`); the realization is bit for bit the uninterrupted one.
#[test]
fn suspended_encounters_continue_after_checkpoint_resume() {
    let mut full = engine(60, 4);
    full.run_to_end().unwrap();
    for by_interrupt in [false, true] {
        let model = Arc::new(SuspendsOnce {
            by_interrupt,
            suspensions: Default::default(),
        });
        let mut e = Engine::new(ballistic_config(60, 4), model.clone()).unwrap();
        let mut stops = 0;
        loop {
            match e.advance(u64::MAX, None) {
                Ok(Status::Done(_)) => break,
                Ok(Status::WallTimeLimit) => assert!(!by_interrupt),
                Err(err) => {
                    assert!(by_interrupt);
                    assert_eq!(err, crate::error::HeteroaggError::Interrupted);
                }
                Ok(other) => panic!("unexpected status {other:?}"),
            }
            stops += 1;
            // Suspended, not committed: the next encounter is still to be done.
            assert_eq!(e.encounters() % 7, 3);
            assert_eq!(e.tables().events.encounter.len() as u64, e.encounters());
            let bytes = e.checkpoint_bytes();
            e = Engine::from_checkpoint_bytes(
                &bytes,
                Some(&ballistic_config(60, 4)),
                model.clone(),
            )
            .unwrap();
            assert!(e.pending.is_some());
        }
        assert!(stops >= 3, "{stops} suspensions");
        assert_eq!(model.suspensions.load(Ordering::Relaxed), stops);
        assert!(e.tables().same_result(full.tables()));
        assert_eq!(e.population(), full.population());
        assert!(e.pending.is_none());
    }
    // A pending part that is not for the next encounter is a corrupt checkpoint.
    let model = Arc::new(SuspendsOnce {
        by_interrupt: false,
        suspensions: Default::default(),
    });
    let mut e = Engine::new(ballistic_config(60, 4), model.clone()).unwrap();
    assert_eq!(e.advance(u64::MAX, None).unwrap(), Status::WallTimeLimit);
    e.pending.as_mut().unwrap().encounter += 1;
    let err = Engine::from_checkpoint_bytes(&e.checkpoint_bytes(), None, model)
        .err()
        .unwrap();
    assert!(err.to_string().contains("not the next one"), "{err}");
}

/// Resume from a checkpoint written mid-run gives bit-for-bit the uninterrupted result.
#[test]
fn checkpoint_resume_is_bit_exact() {
    let mut full = engine(100, 21);
    full.run_to_end().unwrap();

    let mut part = engine(100, 21);
    part.advance(137, None).unwrap();
    let dir = std::env::temp_dir().join(format!("heteroagg-mc-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ck.bin");
    part.save_checkpoint(&path).unwrap();
    drop(part);
    let mut resumed =
        Engine::load_checkpoint(&path, Some(&ballistic_config(100, 21)), Arc::new(Ballistic))
            .unwrap();
    assert_eq!(resumed.encounters(), 137);
    resumed.run_to_end().unwrap();
    assert!(resumed.tables().same_result(full.tables()));
    assert_eq!(resumed.population(), full.population());
    assert_eq!(resumed.strain().to_bits(), full.strain().to_bits());
    // the stored config is readable alone
    assert_eq!(checkpoint_config(&path).unwrap().seed, 21);

    // mismatched configuration
    let err = Engine::load_checkpoint(&path, Some(&ballistic_config(100, 22)), Arc::new(Ballistic))
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("different configuration") && err.contains("seed"),
        "{err}"
    );
    // corrupt file
    let mut bytes = std::fs::read(&path).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0x40;
    std::fs::write(&path, &bytes).unwrap();
    let err = Engine::load_checkpoint(&path, None, Arc::new(Ballistic))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("corrupt checkpoint"), "{err}");
    std::fs::write(&path, b"garbage").unwrap();
    assert!(Engine::load_checkpoint(&path, None, Arc::new(Ballistic)).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Rewrite checkpoint `bytes` (current format) as format version 2: the same payload without
/// the events' CPU-time column, with header and checksum recomputed.
fn as_version_2(bytes: &[u8]) -> Vec<u8> {
    let payload = &bytes[20..bytes.len() - 8];
    let name = b"Events.cpu_time";
    let at = payload
        .windows(name.len())
        .position(|w| w == name)
        .expect("cpu_time column")
        - 2;
    let n_at = at + 2 + name.len() + 1;
    let n = u64::from_le_bytes(payload[n_at..n_at + 8].try_into().unwrap()) as usize;
    let mut p = payload[..at].to_vec();
    p.extend_from_slice(&payload[n_at + 8 + 8 * n..]);
    let mut out = super::codec::MAGIC.to_vec();
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(p.len() as u64).to_le_bytes());
    out.extend_from_slice(&p);
    out.extend_from_slice(&super::codec::fnv1a64(&p).to_le_bytes());
    out
}

/// Every encounter records its CPU time; a version-2 checkpoint (no CPU-time column) still
/// resumes, with NaN for the CPU time of its earlier encounters and bit-exact results.
#[test]
fn cpu_time_recorded_and_version_2_checkpoints_resume() {
    let mut full = engine(80, 5);
    full.run_to_end().unwrap();
    let ev = &full.tables().events;
    assert_eq!(ev.cpu_time.len(), ev.encounter.len());
    #[cfg(unix)]
    assert!(ev.cpu_time.iter().all(|&c| c.is_finite() && c >= 0.0));

    let mut part = engine(80, 5);
    part.advance(40, None).unwrap();
    let v2 = as_version_2(&part.checkpoint_bytes());
    assert_eq!(u32::from_le_bytes(v2[8..12].try_into().unwrap()), 2);
    let mut resumed =
        Engine::from_checkpoint_bytes(&v2, Some(&ballistic_config(80, 5)), Arc::new(Ballistic))
            .unwrap();
    let cpu = &resumed.tables().events.cpu_time;
    assert_eq!(cpu.len(), 40);
    assert!(cpu.iter().all(|c| c.is_nan()));
    resumed.run_to_end().unwrap();
    assert!(resumed.tables().same_result(full.tables()));
    #[cfg(unix)]
    assert!(resumed.tables().events.cpu_time[40..]
        .iter()
        .all(|c| c.is_finite()));
    // a format outside the readable range is named in the error
    let mut v9 = v2.clone();
    v9[8..12].copy_from_slice(&9u32.to_le_bytes());
    let err = Engine::from_checkpoint_bytes(&v9, None, Arc::new(Ballistic))
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("format version 9") && err.contains("2 to 4"),
        "{err}"
    );
}

#[test]
fn observables_are_consistent() {
    let mut e = engine(120, 6);
    e.run_to_end().unwrap();
    let t = e.tables();
    let ts = &t.timeseries;
    assert_eq!(ts.encounter[0], 0);
    assert_eq!(
        (ts.monomer_a[0], ts.monomer_b[0], ts.small[0], ts.large[0]),
        (1.0, 1.0, 0.0, 0.0)
    );
    // Every 10 encounters, then the final state of the completed run.
    let last = ts.len() - 1;
    assert!(ts.encounter[..last].windows(2).all(|w| w[1] - w[0] == 10));
    assert_eq!(ts.encounter[last], e.encounters());
    assert!(ts.encounter[last] - ts.encounter[last - 1] <= 10);
    // number conservation: Σ_P P n_P ΔV0/N0 = 1, with monomers x_a·m_a + (1−x_a)·m_b.
    for k in 0..ts.len() {
        let n_norm = ts.n_aggregates[k] as f64 * ts.volume[0] / ts.volume[k] / 120.0;
        assert!((ts.mean_size[k] * n_norm - 1.0).abs() < 1e-12);
        let n_a0 = (0.7f64 * 120.0).round();
        let mono = ts.monomer_a[k] * n_a0 / 120.0 + ts.monomer_b[k] * (120.0 - n_a0) / 120.0;
        assert!((mono + ts.small[k] + ts.large[k] - n_norm).abs() < 1e-12);
    }
    // snapshots: particle rows match cluster sizes; composition adds up
    let c = &t.clusters;
    assert!(!c.is_empty());
    assert_eq!(c.size.iter().sum::<u64>() as usize, t.particles.len());
    assert!(c
        .size
        .iter()
        .zip(c.n_a.iter().zip(&c.n_b))
        .all(|(&p, (&a, &b))| p == a + b && p >= 2));
    assert!(c
        .r_outer
        .iter()
        .zip(&c.r_g)
        .all(|(&ro, &rg)| ro >= rg && rg > 1.0));
    // ballistic contact structures: no overlaps in a snapshot cluster
    for a in e.population().iter().filter(|a| a.size() > 1).take(20) {
        for p in 0..a.size() {
            for q in p + 1..a.size() {
                assert!(aggregate::dist2(&a.positions[p], &a.positions[q]).sqrt() > 2.0 - 1e-9);
            }
        }
    }
    assert!(e.tables().events.outcome.iter().all(|&o| o == 0));
}

#[test]
fn invalid_configs_name_the_field() {
    let bad = |f: &dyn Fn(&mut McConfig), field: &str| {
        let mut c = ballistic_config(10, 0);
        f(&mut c);
        let err = Engine::new(c, Arc::new(Ballistic))
            .err()
            .unwrap()
            .to_string();
        assert!(err.starts_with(field), "{err}");
    };
    bad(&|c| c.x_a = 1.5, "x_a");
    bad(&|c| c.n_particles = 1, "n_particles");
    bad(&|c| c.volume_fraction = 0.0, "volume_fraction");
    bad(&|c| c.zeta = f64::NAN, "zeta");
    bad(&|c| c.strain_end = -1.0, "strain_end");
    bad(&|c| c.sample_every = 0, "sample_every");
    bad(&|c| c.model = "sd-dem".into(), "encounter_model");
}

#[test]
fn restructure_strain_may_be_zero_but_not_negative() {
    let mut c = ballistic_config(10, 0);
    c.restructure_strain = 0.0;
    assert!(c.validate().is_ok());
    c.restructure_strain = -1.0;
    assert!(c
        .validate()
        .unwrap_err()
        .to_string()
        .starts_with("restructure_strain"));
}

/// Missed encounters keep the shapes returned by the model (here: j's particles pushed apart
/// along x), re-centred, with the same ids; aggregated ones get a fresh id.
struct Stretch;

impl EncounterModel for Stretch {
    fn name(&self) -> &str {
        "stretch"
    }
    fn encounter(&self, input: &EncounterInput) -> Result<EncounterOutput> {
        let mut positions = input.positions_i.to_vec();
        positions.extend(
            input
                .positions_j
                .iter()
                .enumerate()
                .map(|(k, p)| [p[0] + 3.0 * k as f64, p[1], p[2]]),
        );
        let outcome = if input.encounter_index % 2 == 0 {
            Outcome::Aggregated
        } else {
            Outcome::Timeout
        };
        Ok(EncounterOutput {
            outcome,
            positions,
            steps: 3,
            strain: 1.0,
            wall_seconds: 0.0,
        })
    }
}

#[test]
fn model_shapes_are_kept() {
    let cfg = McConfig {
        model: "stretch".into(),
        strain_end: 1e12,
        ..ballistic_config(40, 3)
    };
    let mut e = Engine::new(cfg, Arc::new(Stretch)).unwrap();
    e.advance(6, None).unwrap();
    let ev = &e.tables().events;
    assert_eq!(ev.outcome, vec![0, 2, 0, 2, 0, 2]);
    assert_eq!(e.aggregation_events(), 3);
    for k in 0..6 {
        if ev.outcome[k] == 0 {
            assert!(ev.id_product[k] >= 40);
        } else {
            assert_eq!(ev.id_product[k], NO_ID);
        }
    }
    for a in e.population() {
        let c = a.centre_of_mass();
        assert!(c.iter().all(|x| x.abs() < 1e-12));
        if a.size() > 1 {
            // the merged structures carry the model's coordinates (not re-derived by the engine)
            assert!(a.outer_radius() > 2.0);
        }
    }
    assert_eq!(ev.steps, vec![3; 6]);
}

/// Snapshot structure columns equal a direct `analysis::analyse_clusters` call on the stored
/// coordinates with the snapshot's seed; with the ballistic contact tolerance every particle of
/// a cluster touches another one, so ⟨n_c⟩ of the B particles is ≥ 1.
#[test]
fn snapshot_structure_matches_direct_analysis() {
    use crate::analysis::{analyse_clusters, AnalysisOptions};
    let mut e = engine(80, 5);
    e.advance(300, None).unwrap();
    let t = e.tables();
    let c = &t.clusters;
    let p = &t.particles;
    assert!(!c.snapshot.is_empty());
    let last = *c.snapshot.last().unwrap();
    let rows: Vec<usize> = (0..c.snapshot.len())
        .filter(|&r| c.snapshot[r] == last)
        .collect();
    let mut clusters = Vec::new();
    for &r in &rows {
        let (pos, ty): (Vec<[f64; 3]>, Vec<u8>) = (0..p.snapshot.len())
            .filter(|&k| p.snapshot[k] == last && p.id[k] == c.id[r])
            .map(|k| ([p.x[k], p.y[k], p.z[k]], p.kind[k]))
            .unzip();
        clusters.push((pos, ty));
    }
    let input: Vec<(&[[f64; 3]], &[u8])> = clusters
        .iter()
        .map(|(x, t)| (x.as_slice(), t.as_slice()))
        .collect();
    let opts = AnalysisOptions {
        contact_gap: 1e-9,
        accessible: true,
        orientations: 4,
        darts: 200,
        seed: super::snapshot_seed(5, last),
        ..Default::default()
    };
    let want = analyse_clusters(&input, 1.0, &opts).unwrap();
    for (k, &r) in rows.iter().enumerate() {
        let w = &want[k];
        assert_eq!(c.phi_a[r].to_bits(), w.phi_a.to_bits());
        assert_eq!(
            c.phi_a_accessible[r].to_bits(),
            w.phi_a_accessible.to_bits()
        );
        assert_eq!(c.n_c_minority[r].to_bits(), w.n_c_minority_mean.to_bits());
        assert_eq!(c.theta_mean[r].to_bits(), w.theta_mean.to_bits());
        assert_eq!(c.n_theta[r], w.n_theta as u64);
        if c.n_b[r] > 0 {
            assert!(c.n_c_minority[r] >= 1.0, "B without contact");
        }
    }
    assert!(rows.windows(2).all(|w| c.id[w[0]] < c.id[w[1]]));
    // distinct snapshots use distinct dart streams
    assert_ne!(super::snapshot_seed(5, 0), super::snapshot_seed(5, 1));
}

/// The time series ends with the final state of a completed realization, whether it stopped at
/// `strain_end` or `max_encounters`, and gets no duplicate row when the end falls on the interval.
#[test]
fn time_series_ends_with_the_final_state() {
    for (max_encounters, sample_every) in [(None, 7), (Some(45), 7), (Some(42), 7)] {
        let cfg = McConfig {
            sample_every,
            max_encounters,
            ..ballistic_config(80, 4)
        };
        let mut e = Engine::new(cfg, Arc::new(Ballistic)).unwrap();
        e.run_to_end().unwrap();
        let ts = &e.tables().timeseries;
        let last = ts.encounter.len() - 1;
        assert_eq!(ts.encounter[last], e.encounters());
        assert_eq!(ts.strain[last], e.strain());
        assert_eq!(ts.n_aggregates[last], e.population().len() as u64);
        assert!((ts.mean_size[last] - e.mean_size()).abs() < 1e-15);
        assert!(
            ts.encounter.windows(2).all(|w| w[0] < w[1]),
            "{:?}",
            ts.encounter
        );
        if let Some(m) = max_encounters {
            assert_eq!(e.encounters(), m);
        }
        // Every row but the last is on the sampling interval.
        assert!(ts.encounter[..last].iter().all(|k| k % sample_every == 0));
    }
}
