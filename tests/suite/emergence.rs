//! The controller coupled to the swimmer: at μ = 0 the arms make full antagonistic strokes (the
//! sensor-sign trap of FINDINGS), and with search, SAM and learning on a seed discovers and keeps
//! a gait that moves. The 10-seed, 2000-cycle emergence figures are in the README (they take
//! minutes, not a test's seconds).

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

#[test]
fn search_with_learning_settles_on_a_moving_gait() {
    // Seed 9 of the README table: settles at cycle 42 on a 0.041 m/s gait. (Seed 2, used before
    // the physics was converged, does not settle within 500 cycles at the new default.)
    let mut w = world(&["seed=9"]);
    let cycle_s = w.controller().params().cycle_s();
    let mut tracker = chaoslab::analysis::summary::RunTracker::default();
    // Run until the settled gait has been watched for its 100 cycles, or 500 cycles at most.
    while w.cycle() < 500.0 && tracker.settled_speed(cycle_s).is_none() {
        w.step().expect("finite");
        tracker.record(w.cycle(), w.controller().mu_eff() == 0.0, w.body().com().0);
    }
    let settled = tracker
        .settled_cycle()
        .expect("seed 9 settles within 500 cycles");
    let speed = tracker
        .settled_speed(cycle_s)
        .expect("settled gait measured");
    eprintln!("settled at cycle {settled:.0}, {speed:.4} m/s");
    assert!(speed > 0.01, "the settled gait moves: {speed} m/s");
}

/// Mean COM speed over cycles `from..to` from the positions at whole cycles (m/s).
fn speed_between(coms: &[[f64; 2]], from: usize, to: usize, cycle_s: f64) -> f64 {
    let d: f64 = (from..to)
        .map(|c| (coms[c + 1][0] - coms[c][0]).hypot(coms[c + 1][1] - coms[c][1]))
        .sum();
    d / ((to - from) as f64 * cycle_s)
}

/// The lab's damage-and-recovery story on one seed (README, "Does the swimmer discover
/// swimming?"): settled on a fast gait, the fin of arm 4 is cut to 10 % (the command a click in
/// the window queues), the performance drop starts the search, and within 120 cycles a swimming
/// gait is settled again (seed 9 on the one engine: re-settles at cycle 381 on 0.018 m/s; on the
/// hand-built planar engine it was 357 on 0.018 m/s, at the paper's controller step 373 on 0.024).
#[test]
fn a_damaged_fin_starts_a_search_that_settles_on_a_swimming_gait_again() {
    let mut w = world(&[
        "seed=9",
        "events=[{at_cycle=300.0, damage={kind=\"shorten_fin\", arm=4, fraction=0.1}}]",
    ]);
    let cycle_s = w.controller().params().cycle_s();
    let per_cycle = steps(&w, 1.0);
    let mut coms = vec![w.body().com().0];
    // Cycles (whole) at which μ was above its threshold at least once.
    let mut searching = vec![false; 521];
    for i in 0..steps(&w, 520.0) {
        w.step().expect("no blow-up");
        let c = (w.cycle() as usize).min(520);
        searching[c] |= w.controller().mu_eff() > 0.0;
        if (i + 1) % per_cycle == 0 {
            coms.push(w.body().com().0);
        }
    }
    let before = speed_between(&coms, 200, 300, cycle_s);
    assert!(
        !searching[200..300].iter().any(|&s| s),
        "settled before the damage"
    );
    // ≥ 0.5 × the fastest settled gait of the README's ten seeds (0.043 m/s).
    assert!(before > 0.022, "the settled gait is fast: {before} m/s");
    let started = searching[300..310].iter().position(|&s| s);
    assert!(
        started.is_some(),
        "the damage starts a search within 10 cycles"
    );
    // The first 100-cycle stretch without search after the damage starts by cycle 420.
    let resettled = (301..=420)
        .find(|&c| !searching[c..c + 100].iter().any(|&s| s))
        .expect("settled again within 120 cycles of the damage");
    let after = speed_between(&coms, resettled, resettled + 99, cycle_s);
    eprintln!("settled again at cycle {resettled}, {after:.4} m/s");
    // More than half the damaged body's straight swim at μ = 0 (0.0197 m/s, Fig. 11's μ = 0 arm
    // in EXPERIMENTS.md), five times the bound on bound antiphase's drift (0.0019 m/s).
    assert!(after > 0.0099, "and swims again: {after} m/s");
}
