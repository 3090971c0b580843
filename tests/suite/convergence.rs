//! The paper's robots' default physics (the one engine at one sub-step) meets the closed-loop
//! convergence criterion stated in the README ("Converged physics"): (a) bound antiphase at
//! μ = 0 stays in place (drift < 5 % of the fastest gait's 0.037 m/s); (b) the 10 %-length fin's
//! bending is within 10 % of a 16 × finer step; (c) a prescribed stroke's distance is within 5 %
//! of it. The quadruped's stops hold where the reference engine, rapier, at one iteration does
//! not, so that check can fail.

use chaoslab::analysis::convergence::{
    closed_loop, prescribed_strokes_of, relative_error, PrescribedOutcome, BOUND_ANTIPHASE, FROG,
};
use chaoslab::sim::engine::EngineParams;
use chaoslab::sim::model::swimmer::{swimmer_spec, SwimmerParams};
use chaoslab::sim::robot::Body;
use chaoslab::Scenario;

/// 5 % of the fastest settled gait in the README's ten-seed table (0.037 m/s).
const BA_DRIFT_MAX_MPS: f64 = 0.05 * 0.037;

fn mu_zero_swimmer(seed: u64, extra: &[&str]) -> Scenario {
    mu_zero("swimmer", seed, extra)
}

/// The closed-loop probe's scenario: `robot` at μ = 0 for 300 cycles (search and learning off).
fn mu_zero(robot: &str, seed: u64, extra: &[&str]) -> Scenario {
    let text = chaoslab::scenario::builtin(robot).expect("built-in robot");
    let mut sets: Vec<String> = [
        "controller.search=false",
        "controller.mu_fixed=0.0",
        "controller.learning=false",
        "cycles=300",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    sets.push(format!("seed={seed}"));
    sets.extend(extra.iter().map(|s| s.to_string()));
    Scenario::parse(text, robot, &sets).expect("valid overrides")
}

/// The one engine at 16 sub-steps of dt/16: the reference of the comparisons.
fn fine() -> EngineParams {
    EngineParams {
        physics_substeps: 16,
        ..EngineParams::default()
    }
}

/// The prescribed strokes of the paper's swimmer on `engine`.
fn strokes(engine: &EngineParams, phases: [f64; 4], cycles: usize, fin4: f64) -> PrescribedOutcome {
    let spec = swimmer_spec(&SwimmerParams::default());
    prescribed_strokes_of(&mut Body::new(&spec, engine), phases, 2.0, cycles, fin4)
}

#[test]
fn prescribed_stroke_at_the_default_matches_a_finer_step() {
    let a = strokes(&EngineParams::default(), FROG, 12, 1.0);
    let b = strokes(&fine(), FROG, 12, 1.0);
    eprintln!(
        "frog: default {:.4} m/cycle, fin φ rms {:.4}, yaw-rate rms {:.4}; 16 sub-steps {:.4}, {:.4}, {:.4}",
        a.per_cycle_m,
        a.fin_bending_rms_rad[0],
        a.torso_yaw_rate_rms,
        b.per_cycle_m,
        b.fin_bending_rms_rad[0],
        b.torso_yaw_rate_rms
    );
    // The frog stroke swims (≈ 0.13 m/cycle), so the comparison is of motion.
    assert!(a.per_cycle_m > 0.05, "{}", a.per_cycle_m);
    assert!(relative_error(a.per_cycle_m, b.per_cycle_m) < 0.05);
    for k in 0..4 {
        assert!(
            relative_error(a.fin_bending_rms_rad[k], b.fin_bending_rms_rad[k]) < 0.02,
            "fin {}: {} vs {}",
            k + 1,
            a.fin_bending_rms_rad[k],
            b.fin_bending_rms_rad[k]
        );
    }
    // The hard stops hold (a velocity row with a speculative margin: within 0.01 rad, the
    // criterion of Stage E1).
    let limit = SwimmerParams::default().joint_limit_rad;
    assert!(
        a.max_theta_rad < limit + 0.01,
        "{} vs {limit}",
        a.max_theta_rad
    );
}

#[test]
fn damaged_fin_bending_converges_at_the_default() {
    let rms = |e: &EngineParams| strokes(e, BOUND_ANTIPHASE, 6, 0.1).fin_bending_rms_rad[3];
    let (a, b) = (rms(&EngineParams::default()), rms(&fine()));
    eprintln!("fin 4 at 10 %: default {a:.4} rad, 16 sub-steps {b:.4}");
    assert!(a > 0.01, "the short fin bends: {a} rad");
    assert!(relative_error(a, b) < 0.10, "{a} vs {b}");
}

#[test]
fn bound_antiphase_stays_in_place_at_the_default() {
    let s = mu_zero_swimmer(1, &[]);
    let o = closed_loop(&s, 100).expect("no blow-up");
    eprintln!(
        "default: {} at {:.5} m/s, phases {:?}",
        o.behaviour, o.mean_speed_mps, o.phase_diffs_pi
    );
    assert_eq!(o.behaviour, "BA", "seed 1 at μ = 0 ends in bound antiphase");
    assert!(
        o.mean_speed_mps < BA_DRIFT_MAX_MPS,
        "bound antiphase drifts at {} m/s",
        o.mean_speed_mps
    );
}

/// The quadruped's default (the one engine, Stages 0Q4 and E4–E6) keeps criterion (c): at μ = 0
/// no joint goes more than 0.05 rad past its range over 200 cycles, on the two seeds of Stage 0Q2
/// where rapier at 1 iteration did not (3001: 0.066 rad, 3005: 0.117); the reference engine at
/// one iteration is checked too, so that the test can fail.
#[test]
fn quadruped_default_holds_its_joint_ranges_where_one_iteration_does_not() {
    let probe = |seed: u64, extra: &[&str]| {
        let mut extra = extra.to_vec();
        extra.push("cycles=200");
        closed_loop(&mu_zero("quadruped", seed, &extra), 100)
            .expect("no blow-up")
            .max_limit_excess_rad
    };
    for seed in [3001, 3005] {
        let excess = probe(seed, &[]);
        assert!(
            excess <= 0.05,
            "seed {seed}: {excess} rad past a stop at the default"
        );
    }
    let coarse = probe(
        3005,
        &["engine.kind=\"rapier\"", "quadruped.solver_iterations=1"],
    );
    assert!(coarse > 0.05, "seed 3005 at 1 iteration: {coarse} rad");
}

/// Stage 0Q2's distributional criterion (a) and (b) of `x` against `reference`: the median
/// ratio and the KS statistic with its α = 0.05 critical value.
fn distribution_against(x: &[f64], reference: &[f64]) -> (f64, f64, f64) {
    use chaoslab::analysis::convergence::{ks_critical_05, ks_statistic, median};
    (
        median(x) / median(reference),
        ks_statistic(x, reference),
        ks_critical_05(x.len(), reference.len()),
    )
}

/// Rapier at 16 sub-steps with the controller every step, the quadruped's closed-loop probe
/// (μ = 0, SAM on, search and learning off, the last 100 of 200 cycles), seeds 8201–8224 in
/// order (m/s). Source: EXPERIMENTS.md, Stage T1b, measured once with `chaoslab converge
/// --quadruped --seeds 8201,…,8224 --cycles 200 --reference
/// 'rapier16:kind="rapier",quadruped.solver_iterations=16,controller.update_every_steps=1'`;
/// a change of the controller's or the quadruped's defaults must remeasure them.
const RAPIER_16_CLOSED_LOOP_MPS: [f64; 24] = [
    0.0016, 0.0069, 0.0176, 0.0131, 0.0097, 0.0088, 0.0183, 0.0109, 0.0134, 0.0022, 0.0205, 0.0043,
    0.0140, 0.0140, 0.0055, 0.0127, 0.0106, 0.0056, 0.0162, 0.0151, 0.0087, 0.0031, 0.0029, 0.0096,
];

/// EXPERIMENTS.md, Stage T1b: the quadruped's default (the one engine, the controller every 4
/// steps) on 24 seeds never used for tuning against the independent reference above, by Stage
/// 0Q2's criterion: (a) median speed within [0.80, 1.25] of rapier's, (b) KS ≤ 0.392, (c) no
/// joint 0.05 rad past its range on any seed. Per seed the gaits differ (chaos); the
/// distribution is the claim.
#[test]
fn quadruped_closed_loop_matches_rapier_at_16_substeps_as_a_distribution() {
    let seeds: Vec<u64> = (8201..=8224).collect();
    let probe = |seeds: &[u64]| {
        seeds
            .iter()
            .map(|&seed| {
                let o = closed_loop(&mu_zero("quadruped", seed, &["cycles=200"]), 100)
                    .expect("no blow-up");
                (o.mean_speed_mps, o.max_limit_excess_rad)
            })
            .collect::<Vec<_>>()
    };
    let (a, b) = seeds.split_at(12);
    let outs: Vec<(f64, f64)> = std::thread::scope(|scope| {
        let second = scope.spawn(|| probe(b));
        let mut first = probe(a);
        first.extend(second.join().expect("the probes ran"));
        first
    });
    let speeds: Vec<f64> = outs.iter().map(|o| o.0).collect();
    let excess = outs.iter().map(|o| o.1).fold(0.0, f64::max);
    let (ratio, d, critical) = distribution_against(&speeds, &RAPIER_16_CLOSED_LOOP_MPS);
    eprintln!("default: {speeds:.4?}\nmedian ratio {ratio:.3}, KS {d:.3} (critical {critical:.3})");
    assert!((critical - 0.392).abs() < 1e-3, "24 against 24");
    assert!((0.80..=1.25).contains(&ratio), "(a) median ratio {ratio}");
    assert!(d <= critical, "(b) KS {d} > {critical}");
    assert!(excess <= 0.05, "(c) {excess} rad past a stop");
}

/// The independent engine in water: rapier at 16 sub-steps of dt/16 (`engine.kind = "rapier"`).
fn rapier_16() -> EngineParams {
    EngineParams {
        kind: chaoslab::sim::engine::EngineKind::Rapier,
        physics_substeps: 16,
        ..EngineParams::default()
    }
}

/// EXPERIMENTS.md, Stage T2: the swimmer's default (the one engine) against the independent
/// reference, rapier at 16 sub-steps with the same strips, fin springs and muscles: the frog
/// stroke's distance per cycle within 5 % and the 10 %-length fin's bending in the
/// bound-antiphase stroke within 10 % (Stage 0's criteria (c) and (b)). Rapier's bodies are not
/// locked to the plane; they are projected back into it after every rapier step
/// (`rapier_fluid::hold_in_plane`), which the out-of-plane bound checks.
#[test]
fn swimmer_prescribed_strokes_match_rapier_at_16_substeps() {
    let (a, r) = (
        strokes(&EngineParams::default(), FROG, 12, 1.0),
        strokes(&rapier_16(), FROG, 12, 1.0),
    );
    eprintln!(
        "frog: default {:.4} m/cycle, rapier 16 {:.4}; rapier out of plane {:.2e}",
        a.per_cycle_m, r.per_cycle_m, r.max_out_of_plane
    );
    assert!(r.per_cycle_m > 0.05, "rapier swims: {}", r.per_cycle_m);
    assert!(relative_error(a.per_cycle_m, r.per_cycle_m) < 0.05);
    assert!(r.max_out_of_plane < 1e-3, "{}", r.max_out_of_plane);
    let rms = |e: &EngineParams| strokes(e, BOUND_ANTIPHASE, 6, 0.1).fin_bending_rms_rad[3];
    let (a, r) = (rms(&EngineParams::default()), rms(&rapier_16()));
    eprintln!("fin 4 at 10 %: default {a:.4} rad, rapier 16 {r:.4}");
    assert!(r > 0.01, "the short fin bends on rapier: {r} rad");
    assert!(relative_error(a, r) < 0.10, "{a} vs {r}");
}

/// The seeds of Stage T5 (EXPERIMENTS.md), never used before it.
const T5_SEEDS: [u64; 2] = [9601, 9602];

/// Rapier at 16 sub-steps with the controller every step, Stage T2's intact probe (μ = 0, SAM
/// on, search and learning off, the last 100 of 300 cycles) on seeds 9601 and 9602: its class
/// and fin 1's bending rms (rad). Source: EXPERIMENTS.md, Stage T5, run I, measured once with
/// `chaoslab probe --seeds 9601,9602 --cycles 300 --setting
/// 'rapier16:engine.kind="rapier",engine.physics_substeps=16,controller.update_every_steps=1'`.
const RAPIER_16_INTACT: [(&str, f64); 2] = [("BA", 0.3123), ("BA", 0.3117)];

/// EXPERIMENTS.md, Stage T5 (a5): in closed loop the intact swimmer's default (the one engine,
/// the controller every 8 steps) settles where rapier at 16 sub-steps does — bound antiphase,
/// drifting at < 0.0019 m/s (Stage 0's (a)), its fin bending within 5 % of rapier's.
#[test]
fn swimmer_intact_closed_loop_matches_rapier_at_16_substeps() {
    for (seed, (class, fin1)) in T5_SEEDS.into_iter().zip(RAPIER_16_INTACT) {
        let o = closed_loop(&mu_zero_swimmer(seed, &[]), 100).expect("no blow-up");
        eprintln!(
            "seed {seed}: {} at {:.4} m/s, fin 1 φ rms {:.4} rad (rapier 16: {class}, {fin1})",
            o.behaviour, o.mean_speed_mps, o.fin_bending_rms_rad[0]
        );
        assert_eq!(o.behaviour, class, "seed {seed}");
        assert!(
            o.mean_speed_mps < BA_DRIFT_MAX_MPS,
            "seed {seed}: {}",
            o.mean_speed_mps
        );
        let e = relative_error(o.fin_bending_rms_rad[0], fin1);
        assert!(
            e < 0.05,
            "seed {seed}: fin 1 {} against {fin1}",
            o.fin_bending_rms_rad[0]
        );
    }
}
