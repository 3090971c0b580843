//! Tests that catch wrong signs (issue 15, item 6): on every robot, +1 Nm of muscle torque on a
//! joint, the others slack, increases that joint's angle as the controller and the sensors read
//! it — on the swimmer (both engines) in water, on the quadruped with gravity off (so no contact
//! holds the leg).

use chaoslab::sim::robot::quadruped::{Quadruped, QuadrupedParams, N_JOINTS};
use chaoslab::sim::robot::swimmer::{Swimmer, SwimmerEngine, SwimmerParams, N_ARMS};

#[test]
fn plus_one_newton_metre_increases_each_swimmer_joint_angle() {
    for engine in [SwimmerEngine::Reduced, SwimmerEngine::Rapier] {
        for k in 0..N_ARMS {
            let mut s = Swimmer::new(&SwimmerParams {
                engine,
                ..SwimmerParams::default()
            });
            let mut torques = [0.0; N_ARMS];
            torques[k] = 1.0;
            // 15 ms: the light arm swings well inside its ±0.785 rad stop.
            for _ in 0..6 {
                let states = s.arm_states();
                s.apply_loads(&torques, &states);
                s.step_physics();
            }
            let (angle, rate) = s.joint(k);
            assert!(
                angle > 1e-4 && rate > 0.0,
                "{engine:?} arm {}: +1 Nm gave θ = {angle} rad, θ' = {rate} rad/s",
                k + 1
            );
            for other in (0..N_ARMS).filter(|&o| o != k) {
                assert!(
                    s.joint(other).0.abs() < angle,
                    "{engine:?}: arm {} moved more than the driven arm {}",
                    other + 1,
                    k + 1
                );
            }
        }
    }
}

#[test]
fn plus_one_newton_metre_increases_each_quadruped_joint_angle() {
    for j in 0..N_JOINTS {
        let mut q = Quadruped::new(&QuadrupedParams {
            gravity_m_s2: 0.0,
            ..QuadrupedParams::default()
        });
        let mut torques = [0.0; N_JOINTS];
        torques[j] = 1.0;
        for _ in 0..40 {
            q.apply_loads(&torques);
            q.step_physics();
        }
        let (angle, rate) = q.joint(j);
        assert!(
            angle > 0.005 && rate > 0.0,
            "joint {}: +1 Nm gave θ = {angle} rad, θ' = {rate} rad/s",
            j + 1
        );
    }
}
