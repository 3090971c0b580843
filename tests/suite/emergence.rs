//! The controller coupled to the swimmer: at μ = 0 the arms make full antagonistic strokes (the
//! sensor-sign trap of FINDINGS), and with search, SAM and learning on most of ten seeds fixed in
//! advance discover a fast gait, and recover one after a fin is cut (EXPERIMENTS.md, Stage T1a).

use chaoslab::sim::model::swimmer::N_ARMS;
use chaoslab::{Scenario, World};

fn world(sets: &[&str]) -> World {
    let text = chaoslab::scenario::builtin("swimmer").expect("built-in");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    World::new(&Scenario::parse(text, "swimmer", &sets).expect("valid"))
}

fn steps(w: &World, cycles: f64) -> usize {
    (cycles * w.controller().params().cycle_s() / chaoslab::sim::DT_S) as usize
}

#[test]
fn arms_make_full_strokes_at_mu_zero() {
    let mut w = world(&[
        "seed=4",
        "controller.search=false",
        "controller.mu_fixed=0.0",
        "controller.learning=false",
    ]);
    // 80 cycles: with the cubic fin spring (k3 = 1) seed 4's arm 2 passes a weak-stroke transient
    // near cycle 40 (±0.24 rad) and is back at the stop by cycle 60; the sign trap instead
    // collapses every arm for good.
    let n = steps(&w, 80.0);
    let tail = steps(&w, 3.0);
    let mut amp = [0.0f64; N_ARMS];
    // Per unit: Σ x_l x_r, Σ x_l², Σ x_r² over the tail (oscillators 2k and 2k + 1).
    let mut corr = [[0.0f64; 3]; N_ARMS];
    for i in 0..n {
        w.step().expect("finite");
        if i > n - tail {
            for (k, a) in amp.iter_mut().enumerate() {
                *a = a.max(w.body().joint(k).0.abs());
            }
            let c = w.controller();
            for (k, s) in corr.iter_mut().enumerate() {
                let (l, r) = (c.x_out(2 * k), c.x_out(2 * k + 1));
                s[0] += l * r;
                s[1] += l * l;
                s[2] += r * r;
            }
        }
    }
    for (k, a) in amp.iter().enumerate() {
        assert!(*a > 0.5, "arm {} strokes only ±{a:.3} rad", k + 1);
    }
    // Within each unit l and r lock in antiphase: their outputs' correlation is near −1.
    for (k, s) in corr.iter().enumerate() {
        let r = s[0] / (s[1] * s[2]).sqrt();
        assert!(
            r < -0.9,
            "unit {}: l and r correlate {r:.3}, not antiphase",
            k + 1
        );
    }
    let gain = w.controller().sam_a(0).exp();
    assert!(gain > 1.0 && gain < 30.0, "SAM gain e^A = {gain}");
}

/// EXPERIMENTS.md, Stage T1a (declared before any run of it): Fig. 13's protocol on ten seeds
/// never used before, 8101–8110, at the shipped default, through `chaoslab experiment fig13
/// --cycles 1400`. A run settles on a fast gait when μ stays 0 for 200 cycles at a mean speed
/// over the last 100 of them ≥ 0.5 × 0.0434 m/s (half the fastest gait of the README's ten-seed
/// table); fin 4 is then cut to 10 % — the `Damage` command a click queues — and the run is
/// watched 600 cycles. The counts are the README's claims, held as declared:
/// (E) ≥ 6 of 10 settle on a fast gait (README: 8 of 10);
/// (S) every damaged run but at most one restarts the search within 100 cycles (README: 9 of 9);
/// (R) ≥ 3 of 10 re-settle within 500 cycles of the damage (README: 5 of 9; Stage E7: 28 of
/// 45), at a median speed over their last 100 cycles ≥ 0.0099 m/s (half the damaged body's
/// straight swim at μ = 0, 0.0199 m/s, Stage E7).
#[test]
fn most_seeds_discover_a_fast_gait_and_recover_from_a_cut_fin() {
    let out = tempfile::tempdir().expect("temp dir");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_chaoslab"))
        .args([
            "experiment",
            "fig13",
            "--runs",
            "10",
            "--first-seed",
            "8101",
            "--cycles",
            "1400",
            "--no-figures",
            "--out",
        ])
        .arg(out.path())
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.path().join("runs.jsonl")).expect("runs.jsonl");
    let runs: Vec<chaoslab::cli::batch::RunRecord> = text
        .lines()
        .map(|l| serde_json::from_str(l).expect("a record"))
        .collect();
    assert_eq!(runs.len(), 10);
    for r in &runs {
        eprintln!(
            "seed {}: damaged at {:?}, searched {:?}, re-settled after {:?} cycles, before {:?} / last 100 {:?} m/s",
            r.summary.seed,
            r.damage_cycle,
            r.searched_within_100,
            r.recovery_cycles,
            r.speed_before_mps,
            r.speed_after_mps
        );
    }
    let damaged: Vec<_> = runs.iter().filter(|r| r.damage_cycle.is_some()).collect();
    assert!(
        damaged.len() >= 6,
        "(E) {} of 10 settled on a fast gait",
        damaged.len()
    );
    for r in &damaged {
        let before = r.speed_before_mps.expect("measured before the damage");
        assert!(
            before >= 0.5 * 0.0434,
            "seed {}: {before} m/s",
            r.summary.seed
        );
    }
    let searched = damaged
        .iter()
        .filter(|r| r.searched_within_100 == Some(true))
        .count();
    assert!(
        searched + 1 >= damaged.len(),
        "(S) {searched} of {} damaged runs searched within 100 cycles",
        damaged.len()
    );
    let mut after: Vec<f64> = damaged
        .iter()
        .filter(|r| r.recovery_cycles.is_some_and(|c| c <= 500.0))
        .map(|r| r.speed_after_mps.expect("measured after the damage"))
        .collect();
    assert!(
        after.len() >= 3,
        "(R) {} of 10 re-settled within 500 cycles",
        after.len()
    );
    after.sort_by(f64::total_cmp);
    let median = chaoslab::analysis::convergence::median(&after);
    assert!(
        median >= 0.0099,
        "(R) re-settled gaits swim at a median {median} m/s"
    );
}
