//! Dynamics facts of the swimmer body under prescribed muscle commands (no neural feedback):
//! a travelling-phase gait moves it, bound antiphase does not, joint limits hold; it stays in
//! the plane by construction (a planar root and hinges about z), which is checked on the model.
//! The plausibility guard stops a body faster than the README's 20 m/s. The solver setting's
//! convergence is `tests/convergence.rs`.

use chaoslab::analysis::convergence::{prescribed_strokes as drive, FROG};
use chaoslab::sim::model::swimmer::SwimmerParams;

use std::f64::consts::{FRAC_PI_2, PI};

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
            o.min_amplitude_rad > 0.5,
            "every arm strokes: {}",
            o.min_amplitude_rad
        );
    }
}

#[test]
fn the_swimmer_moves_in_its_plane_by_construction() {
    // The one engine cannot move a planar root out of its plane, so the check that means
    // something is on the model: the root's generalised velocities are x, y and yaw, and every
    // hinge turns about z in the world (the poses at rest).
    use chaoslab::sim::engine::{poses, EngineParams, RootKind, State};
    use chaoslab::sim::model::compile::compile;
    use chaoslab::sim::model::swimmer::swimmer_spec;
    let spec = swimmer_spec(&SwimmerParams::default());
    let n = spec.links.len();
    let c = compile(
        &spec,
        &vec![1.0; n],
        &vec![true; n],
        &EngineParams::default(),
    )
    .expect("ok");
    assert_eq!(c.model.root, RootKind::Planar);
    let basis = c.model.root.basis();
    assert_eq!(basis.len(), 3);
    for (lin, ang) in basis {
        assert!(
            lin.z == 0.0 && ang.x == 0.0 && ang.y == 0.0,
            "{lin:?} {ang:?}"
        );
    }
    let hinges = c.model.links.len() - 1;
    let s = State::at_rest(
        glam::DVec3::ZERO,
        glam::DQuat::from_rotation_z(0.7),
        vec![0.3; hinges],
    );
    let p = poses(&c.model, &s);
    for (i, a) in p.axis.iter().enumerate().skip(1) {
        assert!(
            (a.z.abs() - 1.0).abs() < 1e-12,
            "link {i}'s hinge axis {a:?}"
        );
    }
}

#[test]
fn hard_joint_limits_hold_under_a_strong_drive() {
    let p = SwimmerParams::default();
    let limit = p.joint_limit_rad;
    for phases in [FROG, WAVE] {
        // Strong drive pushes every arm into its stops.
        let o = drive(&p, phases, 4.0, 6);
        assert!(
            o.max_theta_rad < limit + 0.02,
            "joint limit exceeded: {} > {limit}",
            o.max_theta_rad
        );
        assert!(
            o.max_theta_rad > limit - 0.02,
            "the drive should reach the stop: {}",
            o.max_theta_rad
        );
    }
}

/// README, "Running headless": a blow-up includes "the centre of mass faster than 20 m/s". The
/// quadruped set sliding along the floor at 21 m/s (friction takes ≈ 0.025 m/s per step) stops
/// in that step, named; at 19 m/s it runs on. The number is the README's.
#[test]
fn the_guard_stops_a_centre_of_mass_faster_than_20_m_s() {
    let text = chaoslab::scenario::builtin("quadruped").expect("built-in");
    let s = chaoslab::Scenario::parse(text, "quadruped", &[]).expect("valid");
    for (speed, trips) in [(19.0, false), (21.0, true), (-21.0, true)] {
        let mut w = chaoslab::World::new(&s);
        w.body_mut().set_drift_velocity([speed, 0.0]);
        let r = w.step();
        assert_eq!(r.is_err(), trips, "{speed} m/s: {r:?}");
        if let Err(e) = r {
            let m = e.to_string();
            assert!(
                e.variable == "com.speed_mps" && m.contains("faster than 20 m/s"),
                "{m}"
            );
            assert!((e.value - speed.abs()).abs() < 0.5, "{m}");
        }
    }
}

/// An independent reference for the fluid on the one engine: a body coasting along its axis
/// under quadratic drag has a closed form. A torso (0.2 m cube, 1.6 kg) with one arm straight
/// ahead (0.15 × 0.075 × 0.075 m, 0.34 kg) set moving at v₀ along x feels the drag of its leading
/// faces, F = −½ρC_d·A·v², and by symmetry no torque about the arm's hinge: moving +x the torso's
/// and the arm's end face (A = 0.04 + 0.005625 m²), moving −x the torso's alone (the arm's inner
/// face abuts the torso at the hinge and is not wetted). So m dv/dt = −K v² and
/// v(t) = v₀ / (1 + (K/m) |v₀| t). The engine's speed after 1 s must be
/// within 1 % of it at the default step and closer at 16 sub-steps (the error is the step's).
#[test]
fn a_body_coasting_in_water_slows_as_quadratic_drag_predicts() {
    use chaoslab::sim::engine::EngineParams;
    use chaoslab::sim::model::spec::RobotSpec;
    use chaoslab::sim::robot::articulated::Articulated;
    let text = r#"
name = "coaster"
body_length_m = 0.35
[environment]
kind = "fluid"
[environment.hydro]
density_kg_m3 = 1000.0
drag_coefficient = 1.2
samples_per_face = 4
[[link]]
name = "torso"
mass_kg = 1.6
[link.shape]
kind = "box"
half_extents_m = [0.1, 0.1, 0.1]
offset_m = [0.0, 0.0, 0.0]
[[link]]
name = "arm"
parent = "torso"
mass_kg = 0.34
limb = 1
[link.shape]
kind = "box"
half_extents_m = [0.075, 0.0375, 0.0375]
offset_m = [0.075, 0.0, 0.0]
[link.joint]
anchor_m = [0.1, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
range_rad = 0.785
motor = true
"#;
    let spec = RobotSpec::parse(text, "coaster.toml").expect("a valid robot file");
    let (rho, c_d, m) = (1000.0, 1.2, 1.6 + 0.34);
    let coast = |substeps, v0: f64| {
        let engine = EngineParams {
            physics_substeps: substeps,
            ..EngineParams::default()
        };
        let mut a = Articulated::with_engine(&spec, &engine);
        a.set_drift_velocity([v0, 0.0]);
        let steps = (1.0 / chaoslab::sim::DT_S).round() as usize;
        for _ in 0..steps {
            a.apply_loads(&[0.0]);
            a.step_physics();
        }
        let (_, v) = a.com();
        assert!(v[1].abs() < 1e-6, "no sideways motion: {}", v[1]);
        assert!(
            a.joint(0).0.abs() < 1e-6,
            "the arm stays straight: {}",
            a.joint(0).0
        );
        v[0]
    };
    for v0 in [0.2f64, -0.2] {
        let area_m2 = if v0 > 0.0 {
            0.2 * 0.2 + 0.075 * 0.075
        } else {
            0.2 * 0.2
        };
        let k = 0.5 * rho * c_d * area_m2;
        let exact = v0 / (1.0 + k / m * v0.abs() * 1.0);
        let (coarse, fine) = (coast(1, v0), coast(16, v0));
        let (e1, e16) = ((coarse / exact - 1.0).abs(), (fine / exact - 1.0).abs());
        eprintln!("v0 {v0}: exact {exact:.6}, default {coarse:.6} ({e1:.2e}), 16 sub-steps {fine:.6} ({e16:.2e})");
        assert!(e1 < 0.01, "default: {coarse} m/s against {exact}");
        assert!(e16 < e1, "16 sub-steps are closer: {e16} against {e1}");
    }
}

/// Issue 33's various initial states: with `controller.initial_joint_range_rad` the swimmer's
/// hinges (arms and fins) start away from rest, inside their stops, the same for a seed and
/// different across seeds; at the default 0 the body starts at rest and the run draws what it
/// always drew; on the ground the key is refused, named.
#[test]
fn a_various_body_start_is_seeded_and_inside_the_stops() {
    use chaoslab::{Scenario, World};
    let swimmer = |seed: u64, sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let mut s = Scenario::parse(
            chaoslab::scenario::builtin("swimmer").expect("built in"),
            "swimmer",
            &sets,
        )
        .expect("parses");
        s.seed = seed;
        World::new(&s)
    };
    let angles = |w: &World| -> Vec<f64> {
        (0..w.body().n_units())
            .map(|k| w.body().joint(k).0)
            .collect()
    };
    let various = ["controller.initial_joint_range_rad=0.5"];
    let (a, b, c) = (
        swimmer(7, &various),
        swimmer(7, &various),
        swimmer(8, &various),
    );
    assert_eq!(angles(&a), angles(&b), "the same seed, the same start");
    assert_ne!(angles(&a), angles(&c), "another seed, another start");
    let limit = std::f64::consts::FRAC_PI_4;
    for (k, th) in angles(&a).iter().enumerate() {
        assert!(
            th.abs() <= limit - 0.01 + 1e-12,
            "arm {k} at {th}, stop at ±{limit}"
        );
    }
    assert!(
        angles(&a).iter().any(|th| th.abs() > 0.05),
        "some arm starts away from rest: {:?}",
        angles(&a)
    );
    // The fins too: one step on, the sensors (the fins' angles) are the various start's.
    let mut rest = swimmer(7, &[]);
    assert!(
        angles(&rest).iter().all(|th| *th == 0.0),
        "{:?}",
        angles(&rest)
    );
    // Its neural start is the rest start's: drawn first, from the same seed.
    assert_eq!(
        a.controller().state()[..8],
        rest.controller().state()[..8],
        "neural states drawn before the body's"
    );
    let mut a = a;
    a.step().expect("steps");
    rest.step().expect("steps");
    let largest = |w: &World| w.sensors().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        largest(&a) > 0.05 && largest(&rest) < 0.01,
        "fins: {:?} against {:?} from rest",
        a.sensors(),
        rest.sensors()
    );
    let e = Scenario::parse(
        chaoslab::scenario::builtin("quadruped").expect("built in"),
        "quadruped",
        &["controller.initial_joint_range_rad=0.1".to_string()],
    )
    .map(|_| ())
    .expect_err("refused on the ground");
    let e = e.to_string();
    assert!(
        e.contains("controller.initial_joint_range_rad") && e.contains("water"),
        "{e}"
    );
}

/// `engine.rapier_iterations` reaches the reference engine for a fluid robot (Stage T4's
/// diagnostic): more iterations change the swimmer's trajectory on rapier, 1 is the default, and
/// the one engine ignores the key.
#[test]
fn rapier_iterations_reach_the_fluid_reference_engine() {
    let text = chaoslab::scenario::builtin("swimmer").expect("built-in");
    let digest = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let scenario = chaoslab::Scenario::parse(text, "swimmer", &sets).expect("valid");
        crate::digest_after(&scenario, 200)
    };
    let rapier = ["engine.kind=\"rapier\"", "engine.physics_substeps=2"];
    let with = |extra: &str| digest(&[rapier[0], rapier[1], extra]);
    assert_eq!(digest(&rapier), with("engine.rapier_iterations=1"));
    assert_ne!(digest(&rapier), with("engine.rapier_iterations=3"));
    assert_eq!(digest(&[]), digest(&["engine.rapier_iterations=3"]));
    let refused =
        chaoslab::Scenario::parse(text, "swimmer", &["engine.rapier_iterations=0".into()]);
    assert!(refused.is_err(), "0 iterations accepted");
}
