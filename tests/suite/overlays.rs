//! The scene's overlay data: the centre-of-mass trail is bounded and ends at the centre of mass,
//! fluid forces oppose the motion of the body they act on, and the drawn muscle torques are the
//! ones the world applied, about the joint axes.

use chaoslab::sim::scene::{Load, LoadKind, Part, Scene};
use chaoslab::sim::world::{TRAIL_EVERY_STEPS, TRAIL_LEN};
use chaoslab::{Scenario, World};

fn world(name: &str) -> World {
    let text = chaoslab::scenario::builtin(name).expect("built-in");
    World::new(&Scenario::parse(text, name, &["seed=3".to_string()]).expect("valid"))
}

#[test]
fn trail_is_bounded_and_ends_at_the_centre_of_mass() {
    let mut w = world("swimmer");
    assert_eq!(w.trail_len(), TRAIL_LEN, "the default ring");
    // A short ring shows the same bound without simulating TRAIL_LEN points (205 000 steps).
    let len = 40;
    w.set_trail_len(len);
    let steps = (len as u64 + 5) * TRAIL_EVERY_STEPS;
    for _ in 0..steps {
        w.step().expect("finite");
    }
    assert_eq!(w.trail().len(), len, "the ring keeps at most its length");
    let scene = w.scene();
    assert_eq!(scene.trail.len(), len + 1);
    assert_eq!(scene.trail.last(), Some(&scene.com));
    // Consecutive points 0.25 s apart cannot be further apart than a fast swimmer moves.
    let max_jump = scene
        .trail
        .windows(2)
        .map(|p| ((p[1][0] - p[0][0]).powi(2) + (p[1][1] - p[0][1]).powi(2)).sqrt())
        .fold(0.0f32, f32::max);
    assert!(max_jump < 0.1, "trail jumps {max_jump} m in 0.25 s");
    let moved = ((scene.trail[0][0] - scene.com[0]).powi(2)
        + (scene.trail[0][1] - scene.com[1]).powi(2))
    .sqrt();
    // Motion, not rounding: the searching swimmer covers centimetres in 10 s (float noise on a
    // still body would be below a micrometre).
    assert!(moved > 0.01, "the swimmer moved {moved} m over 10 s");
}

#[test]
fn fluid_forces_oppose_a_uniform_drift() {
    use chaoslab::sim::engine::EngineParams;
    use chaoslab::sim::model::swimmer::{swimmer_spec, SwimmerParams};
    use chaoslab::sim::robot::articulated::Articulated;
    for vx in [0.3f32, -0.3] {
        let mut s = Articulated::with_engine(
            &swimmer_spec(&SwimmerParams::default()),
            &EngineParams::default(),
        );
        s.set_drift_velocity([vx as f64, 0.0]);
        let mut loads = Vec::new();
        s.loads(&[0.0; 4], &mut loads);
        let forces: Vec<_> = loads
            .iter()
            .filter(|l| l.kind == LoadKind::FluidForce)
            .collect();
        assert_eq!(forces.len(), 9, "torso, four arms, four fins");
        let total: f32 = forces.iter().map(|l| l.vector[0]).sum();
        for l in &forces {
            assert!(
                l.vector[0] * vx <= 0.0,
                "{:?} is pushed along the drift",
                l.part
            );
            assert!(
                l.vector[1].abs() < 1e-4 && l.vector[2].abs() < 1e-4,
                "{:?}",
                l.part
            );
        }
        // The torso cube (0.2 m) meets the flow broadside: ½ ρ C_d A v² = ½·1000·1.2·0.04·0.09 = 2.16 N.
        let torso = forces
            .iter()
            .find(|l| l.part == Part::Torso)
            .expect("torso");
        assert!(
            (torso.vector[0].abs() - 2.16).abs() < 0.05,
            "{:?}",
            torso.vector
        );
        assert!(
            total.abs() > torso.vector[0].abs(),
            "arms and fins add drag"
        );
    }
}

/// Steps `w` `steps` times and returns its scene and the joint-torque loads in it.
fn stepped_torques(w: &mut World, steps: usize) -> (Scene, Vec<Load>) {
    for _ in 0..steps {
        w.step().expect("finite");
    }
    let scene = w.scene();
    let torques = scene
        .loads
        .iter()
        .filter(|l| l.kind == LoadKind::JointTorque)
        .copied()
        .collect();
    (scene, torques)
}

#[test]
fn drawn_muscle_torques_are_the_applied_ones() {
    let mut w = world("swimmer");
    let (_, torques) = stepped_torques(&mut w, 4000);
    assert_eq!(torques.len(), 4);
    assert!(
        torques.iter().any(|l| l.vector[2].abs() > 1e-3),
        "the muscles work"
    );
    for (k, l) in torques.iter().enumerate() {
        assert_eq!(l.part, Part::Limb(k as u8));
        assert_eq!(l.vector[0], 0.0);
        assert_eq!(l.vector[1], 0.0);
        assert_eq!(l.vector[2], w.torques_nm()[k] as f32, "arm {k}");
    }
}

#[test]
fn quadruped_torques_lie_along_the_joint_axes() {
    let mut w = world("quadruped");
    let (scene, torques) = stepped_torques(&mut w, 2000);
    assert_eq!(torques.len(), 8);
    assert!(
        scene.loads.iter().all(|l| l.kind == LoadKind::JointTorque),
        "no fluid on land"
    );
    for (j, l) in torques.iter().enumerate() {
        let m = (l.vector[0].powi(2) + l.vector[1].powi(2) + l.vector[2].powi(2)).sqrt();
        assert!(
            (m - w.torques_nm()[j].abs() as f32).abs() < 1e-4 * (1.0 + m),
            "joint {j}"
        );
        // Hips turn about (near-)vertical axes, knees about horizontal ones.
        let vertical = l.vector[2].abs() / m.max(1e-9);
        if m > 1e-3 {
            if j % 2 == 0 {
                assert!(vertical > 0.9, "hip {j} axis is vertical: {vertical}");
            } else {
                assert!(vertical < 0.3, "knee {j} axis is horizontal: {vertical}");
            }
        }
    }
}
