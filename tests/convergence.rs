//! The swimmer's default solver setting meets the closed-loop convergence criterion stated in the
//! README ("Converged physics"): bound antiphase at μ = 0 stays in place (drift < 5 % of the
//! fastest gait's 0.037 m/s), and a prescribed stroke's distance and fin bending are within 5 %
//! and 2 % of 16 solver iterations. One iteration without sub-steps (the old default) fails the
//! first, which is
//! what made Fig. 6's search accept bound antiphase.

use chaoslab::analysis::convergence::{closed_loop, prescribed_strokes, relative_error, FROG};
use chaoslab::sim::robot::swimmer::SwimmerParams;
use chaoslab::Scenario;

/// 5 % of the fastest settled gait in the README's ten-seed table (0.037 m/s).
const BA_DRIFT_MAX_MPS: f64 = 0.05 * 0.037;

fn mu_zero_swimmer(seed: u64, extra: &[&str]) -> Scenario {
    let text = chaoslab::scenario::builtin("swimmer").expect("built-in swimmer");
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
    Scenario::parse(text, "swimmer", &sets).expect("valid overrides")
}

#[test]
fn prescribed_stroke_at_the_default_is_within_tolerance_of_sixteen_iterations() {
    let default = SwimmerParams::default();
    let fine = SwimmerParams {
        solver_iterations: 16,
        physics_substeps: 1,
        ..SwimmerParams::default()
    };
    let a = prescribed_strokes(&default, FROG, 2.0, 12);
    let b = prescribed_strokes(&fine, FROG, 2.0, 12);
    eprintln!(
        "default ({} iterations × {} sub-steps): {:.4} m/cycle, fin φ rms {:.4}; 16: {:.4}, {:.4}",
        default.solver_iterations,
        default.physics_substeps,
        a.per_cycle_m,
        a.fin_bending_rms_rad[0],
        b.per_cycle_m,
        b.fin_bending_rms_rad[0]
    );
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
    assert!(a.max_theta_rad < default.joint_limit_rad + 0.02);
}

#[test]
fn bound_antiphase_stays_in_place_at_the_default_and_drifts_at_one_iteration() {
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
    // The criterion can fail: at one solver iteration and no sub-steps the same seed's BA drifts
    // at ≈ 0.0064 m/s.
    let coarse = closed_loop(
        &mu_zero_swimmer(
            1,
            &["swimmer.solver_iterations=1", "swimmer.physics_substeps=1"],
        ),
        100,
    )
    .expect("no blow-up");
    assert!(
        coarse.mean_speed_mps > BA_DRIFT_MAX_MPS,
        "one iteration: {} m/s",
        coarse.mean_speed_mps
    );
}
