//! The swimmer's default physics meets the closed-loop convergence criterion stated in the README
//! ("Converged physics"): (a) bound antiphase at μ = 0 stays in place (drift < 5 % of the fastest
//! gait's 0.037 m/s); (b) the 10 %-length fin's bending is within 10 % of a 16 × finer step; (c) a
//! prescribed stroke's distance is within 5 % of it. Each criterion is shown to be able to fail:
//! rapier's impulse hinges at 1 iteration fail (a), and at 4 iterations still fail (b). The
//! reduced-coordinate engine is also checked against rapier where rapier does converge (the intact
//! body at 16 iterations).

use chaoslab::analysis::convergence::{
    closed_loop, prescribed_strokes, prescribed_strokes_with_fin, relative_error, BOUND_ANTIPHASE,
    FROG,
};
use chaoslab::sim::robot::swimmer::{SwimmerEngine, SwimmerParams};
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

fn rapier(iterations: usize) -> SwimmerParams {
    SwimmerParams {
        engine: SwimmerEngine::Rapier,
        solver_iterations: iterations,
        physics_substeps: 1,
        ..SwimmerParams::default()
    }
}

fn fine() -> SwimmerParams {
    SwimmerParams {
        physics_substeps: 16,
        ..SwimmerParams::default()
    }
}

#[test]
fn prescribed_stroke_at_the_default_matches_a_finer_step_and_converged_rapier() {
    let default = SwimmerParams::default();
    let a = prescribed_strokes(&default, FROG, 2.0, 12);
    let b = prescribed_strokes(&fine(), FROG, 2.0, 12);
    let r = prescribed_strokes(&rapier(16), FROG, 2.0, 12);
    eprintln!(
        "frog: default {:.4} m/cycle, fin φ rms {:.4}; 16 sub-steps {:.4}, {:.4}; rapier 16 it. {:.4}, {:.4}",
        a.per_cycle_m,
        a.fin_bending_rms_rad[0],
        b.per_cycle_m,
        b.fin_bending_rms_rad[0],
        r.per_cycle_m,
        r.fin_bending_rms_rad[0]
    );
    assert!(relative_error(a.per_cycle_m, b.per_cycle_m) < 0.05);
    // An independent solver on the same bodies: rapier's 16 iterations converge the intact body.
    assert!(relative_error(a.per_cycle_m, r.per_cycle_m) < 0.01);
    assert!(relative_error(a.torso_yaw_rate_rms, r.torso_yaw_rate_rms) < 0.02);
    for k in 0..4 {
        assert!(
            relative_error(a.fin_bending_rms_rad[k], b.fin_bending_rms_rad[k]) < 0.02,
            "fin {}: {} vs {}",
            k + 1,
            a.fin_bending_rms_rad[k],
            b.fin_bending_rms_rad[k]
        );
        assert!(relative_error(a.fin_bending_rms_rad[k], r.fin_bending_rms_rad[k]) < 0.02);
    }
    assert!(a.max_theta_rad < default.joint_limit_rad + 1e-9);
}

#[test]
fn damaged_fin_bending_converges_at_the_default_and_not_in_rapier() {
    let rms = |p: &SwimmerParams| {
        prescribed_strokes_with_fin(p, BOUND_ANTIPHASE, 2.0, 6, 0.1).fin_bending_rms_rad[3]
    };
    let (a, b, r4) = (
        rms(&SwimmerParams::default()),
        rms(&fine()),
        rms(&rapier(4)),
    );
    eprintln!("fin 4 at 10 %: default {a:.4} rad, 16 sub-steps {b:.4}, rapier 4 it. {r4:.4}");
    assert!(relative_error(a, b) < 0.10, "{a} vs {b}");
    // The criterion can fail: rapier's hinge error turns into rotation of the light fin.
    assert!(
        relative_error(r4, b) > 0.10,
        "rapier at 4 iterations: {r4} vs {b}"
    );
}

#[test]
fn bound_antiphase_stays_in_place_at_the_default_and_drifts_in_one_rapier_iteration() {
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
    // The criterion can fail: with rapier's impulse hinges at one iteration the same seed's BA
    // drifts at ≈ 0.006 m/s.
    let coarse = closed_loop(
        &mu_zero_swimmer(
            1,
            &[
                "swimmer.engine=\"rapier\"",
                "swimmer.solver_iterations=1",
                "swimmer.physics_substeps=1",
            ],
        ),
        100,
    )
    .expect("no blow-up");
    assert!(
        coarse.mean_speed_mps > BA_DRIFT_MAX_MPS,
        "one rapier iteration: {} m/s",
        coarse.mean_speed_mps
    );
}

/// The quadruped's default (the reduced engine, chosen by the distributional criterion in
/// EXPERIMENTS.md Stage 0Q4; before it rapier at 2 sub-steps, Stage 0Q2) keeps criterion (c): at
/// μ = 0 no joint goes more than 0.05 rad past its range over 200 cycles, on the two seeds of
/// Stage 0Q2 where rapier at 1 sub-step did not (3001: 0.066 rad, 3005: 0.117), which this test
/// also checks so that it can fail.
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
        &[
            "quadruped.engine=\"rapier\"",
            "quadruped.solver_iterations=1",
        ],
    );
    assert!(coarse > 0.05, "seed 3005 at 1 iteration: {coarse} rad");
}
