//! The controller coupled to the swimmer: at μ = 0 the arms make full antagonistic strokes (the
//! sensor-sign trap of FINDINGS), and with search, SAM and learning on a seed discovers and keeps
//! a gait that moves. The 10-seed, 2000-cycle emergence figures are in the README (they take
//! minutes, not a test's seconds).

use chaoslab::sim::robot::swimmer::N_ARMS;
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
    let n = steps(&w, 40.0);
    let tail = steps(&w, 3.0);
    let mut amp = [0.0f64; N_ARMS];
    for i in 0..n {
        w.step().expect("finite");
        if i > n - tail {
            for (k, a) in amp.iter_mut().enumerate() {
                *a = a.max(w.body().joint(k).0.abs());
            }
        }
    }
    for (k, a) in amp.iter().enumerate() {
        assert!(*a > 0.5, "arm {} strokes only ±{a:.3} rad", k + 1);
    }
    // Within each unit l and r lock in antiphase, so their outputs' sum stays small.
    let c = w.controller();
    let gain = c.sam_a(0).exp();
    assert!(gain > 1.0 && gain < 30.0, "SAM gain e^A = {gain}");
}

#[test]
fn search_with_learning_settles_on_a_moving_gait() {
    // Seed 2 of the README table: settles at cycle 37 on a 0.034 m/s gait.
    let mut w = world(&["seed=2"]);
    let cycle_s = w.controller().params().cycle_s();
    let mut tracker = chaoslab::analysis::summary::RunTracker::default();
    // Run until the settled gait has been watched for its 100 cycles, or 500 cycles at most.
    while w.cycle() < 500.0 && tracker.settled_speed(cycle_s).is_none() {
        w.step().expect("finite");
        tracker.record(w.cycle(), w.controller().mu_eff() == 0.0, w.body().com().0);
    }
    let settled = tracker
        .settled_cycle()
        .expect("seed 2 settles within 500 cycles");
    let speed = tracker
        .settled_speed(cycle_s)
        .expect("settled gait measured");
    eprintln!("settled at cycle {settled:.0}, {speed:.4} m/s");
    assert!(speed > 0.01, "the settled gait moves: {speed} m/s");
}
