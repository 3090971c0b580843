//! Dynamics facts of the swimmer body under prescribed muscle commands (no neural feedback):
//! a travelling-phase gait moves it, bound antiphase does not, it stays in the plane, joint
//! limits hold, and one rapier solver iteration (the default, for speed) stays within a stated
//! tolerance of four.

use chaoslab::sim::muscle::MuscleParams;
use chaoslab::sim::robot::swimmer::{Swimmer, SwimmerParams, N_ARMS};
use chaoslab::sim::DT_S;

/// Swimmer cycle at τ = 0.8 s (s).
const CYCLE_S: f64 = 8.13 * 0.8;

struct Outcome {
    /// Net COM displacement over the last `n` whole cycles, per cycle (m).
    per_cycle_m: f64,
    /// Largest |θ| seen (rad).
    max_theta: f64,
    /// Largest out-of-plane coordinate seen (z, or rotation about x/y as a quaternion part).
    max_out_of_plane: f64,
    /// Smallest per-arm stroke amplitude seen over the last cycles (rad).
    min_amplitude: f64,
}

/// Drives arm k with x_l = amp·sin(ωt + phase_k), x_r = −x_l for `cycles` cycles.
fn drive(params: &SwimmerParams, phases: [f64; N_ARMS], amp: f64, cycles: usize) -> Outcome {
    let mut s = Swimmer::new(params);
    let muscle = MuscleParams::swimmer();
    let steps_per_cycle = (CYCLE_S / DT_S).round() as usize;
    let omega = std::f64::consts::TAU / (steps_per_cycle as f64 * DT_S);
    let mut coms = Vec::new();
    let (mut max_theta, mut max_oop) = (0.0f64, 0.0f64);
    let mut amp_seen = [0.0f64; N_ARMS];
    for i in 0..steps_per_cycle * cycles {
        if i % steps_per_cycle == 0 {
            coms.push(s.com().0);
        }
        let t = i as f64 * DT_S;
        let mut torques = [0.0; N_ARMS];
        let states = s.arm_states();
        for k in 0..N_ARMS {
            let x_l = amp * (omega * t + phases[k]).sin();
            let (th, thd) = (states[k].theta_rad, states[k].theta_dot_rad_s);
            torques[k] = muscle.torque(x_l, -x_l, th, thd).torque_nm;
            max_theta = max_theta.max(th.abs());
            if i > steps_per_cycle * (cycles - 3) {
                amp_seen[k] = amp_seen[k].max(th.abs());
            }
        }
        s.apply_loads(&torques, &states);
        s.step_physics();
        let mut words = Vec::new();
        s.state_words(&mut words);
        for b in words.chunks(13) {
            max_oop = max_oop.max((b[2].abs()).max(b[3].abs()).max(b[4].abs()) as f64);
        }
    }
    coms.push(s.com().0);
    let n = cycles / 2;
    let a = coms[coms.len() - 1 - n];
    let b = coms[coms.len() - 1];
    Outcome {
        per_cycle_m: (b[0] - a[0]).hypot(b[1] - a[1]) / n as f64,
        max_theta,
        max_out_of_plane: max_oop,
        min_amplitude: amp_seen.iter().copied().fold(f64::INFINITY, f64::min),
    }
}

use std::f64::consts::{FRAC_PI_2, PI};

/// Frog-like gait (phase differences 1–2, 1–3, 1–4 of −π/2, 0, π: one opposite pair in phase,
/// the other in antiphase).
const FROG: [f64; 4] = [0.0, FRAC_PI_2, 0.0, -FRAC_PI_2];
/// 90° steps around the body.
const WAVE: [f64; 4] = [0.0, FRAC_PI_2, PI, 1.5 * PI];
/// Bound antiphase: 1–2, 1–3, 1–4 = π, 0, π.
const BOUND_ANTIPHASE: [f64; 4] = [0.0, PI, 0.0, PI];

#[test]
fn prescribed_gaits_move_and_bound_antiphase_does_not() {
    let p = SwimmerParams::default();
    let frog = drive(&p, FROG, 2.0, 12);
    let wave = drive(&p, WAVE, 2.0, 12);
    let ba = drive(&p, BOUND_ANTIPHASE, 2.0, 12);
    eprintln!(
        "per cycle: frog {:.4} m, wave {:.4} m, bound antiphase {:.5} m",
        frog.per_cycle_m, wave.per_cycle_m, ba.per_cycle_m
    );
    let best = frog.per_cycle_m.max(wave.per_cycle_m);
    assert!(
        best > 0.05,
        "a prescribed gait should swim at least 0.05 m per cycle, got {best}"
    );
    assert!(
        ba.per_cycle_m < 0.05 * best,
        "bound antiphase should stay in place: {} vs {best}",
        ba.per_cycle_m
    );
    for o in [&frog, &wave, &ba] {
        assert!(
            o.min_amplitude > 0.5,
            "every arm strokes: {}",
            o.min_amplitude
        );
    }
}

#[test]
fn body_stays_in_the_plane_and_hard_joint_limits_hold() {
    let p = SwimmerParams::default();
    let limit = p.joint_limit_rad;
    for phases in [FROG, WAVE] {
        // Strong drive pushes every arm into its stops.
        let o = drive(&p, phases, 4.0, 6);
        assert!(
            o.max_out_of_plane < 1e-4,
            "left the plane: {}",
            o.max_out_of_plane
        );
        assert!(
            o.max_theta < limit + 0.02,
            "joint limit exceeded: {} > {limit}",
            o.max_theta
        );
        assert!(
            o.max_theta > limit - 0.02,
            "the drive should reach the stop: {}",
            o.max_theta
        );
    }
}

/// The default of one solver iteration against four: joint limits within 0.02 rad of the range
/// and the swimming distance per cycle within 10 %.
#[test]
fn one_solver_iteration_stays_within_tolerance_of_four() {
    let p1 = SwimmerParams {
        solver_iterations: 1,
        ..SwimmerParams::default()
    };
    let p4 = SwimmerParams {
        solver_iterations: 4,
        ..SwimmerParams::default()
    };
    let a = drive(&p1, FROG, 2.0, 12);
    let b = drive(&p4, FROG, 2.0, 12);
    eprintln!(
        "1 iteration {:.4} m/cycle, max θ {:.4}; 4 iterations {:.4} m/cycle, max θ {:.4}",
        a.per_cycle_m, a.max_theta, b.per_cycle_m, b.max_theta
    );
    assert!((a.per_cycle_m / b.per_cycle_m - 1.0).abs() < 0.10);
    assert!(a.max_theta < p1.joint_limit_rad + 0.02 && b.max_theta < p1.joint_limit_rad + 0.02);
}

#[test]
fn soft_and_no_limit_modes_let_the_muscle_bound_the_swing() {
    use chaoslab::sim::robot::swimmer::JointLimitMode;
    let soft = SwimmerParams {
        joint_limit_mode: JointLimitMode::Soft,
        ..SwimmerParams::default()
    };
    let none = SwimmerParams {
        joint_limit_mode: JointLimitMode::None,
        ..SwimmerParams::default()
    };
    let s = drive(&soft, FROG, 2.0, 6);
    let n = drive(&none, FROG, 2.0, 6);
    // Without a limit the muscle's resting swing (Φ ≈ 1 rad) shows; the soft limit holds it near
    // the range.
    assert!(
        n.max_theta > s.max_theta,
        "{} vs {}",
        n.max_theta,
        s.max_theta
    );
    assert!(s.max_theta < soft.joint_limit_rad + 0.15, "{}", s.max_theta);
}
