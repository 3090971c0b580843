//! Tests that catch wrong signs (issue 15, item 6): on every robot, +1 Nm of muscle torque on a
//! joint, the others slack, increases that joint's angle as the controller and the sensors read
//! it — on the swimmer in water, on the quadruped with gravity off (so no contact holds the leg),
//! on the one engine and (the quadruped) on the reference engine.

use chaoslab::sim::engine::{EngineKind, EngineParams};
use chaoslab::sim::model::quadruped::{quadruped_spec, QuadrupedParams, N_JOINTS};
use chaoslab::sim::model::swimmer::{swimmer_spec, SwimmerParams, N_ARMS};
use chaoslab::sim::robot::articulated::Articulated;

#[test]
fn plus_one_newton_metre_increases_each_swimmer_joint_angle() {
    for k in 0..N_ARMS {
        let mut s = Articulated::new(&swimmer_spec(&SwimmerParams::default()));
        // 15 ms: the light arm swings well inside its ±0.785 rad stop.
        let (angle, rate) = crate::after_one_newton_metre(&mut s, k, 6);
        assert!(
            angle > 1e-4 && rate > 0.0,
            "arm {}: +1 Nm gave θ = {angle} rad, θ' = {rate} rad/s",
            k + 1
        );
        for other in (0..N_ARMS).filter(|&o| o != k) {
            assert!(
                s.joint(other).0.abs() < angle,
                "arm {} moved more than the driven arm {}",
                other + 1,
                k + 1
            );
        }
    }
}

#[test]
fn plus_one_newton_metre_increases_each_quadruped_joint_angle() {
    let spec = quadruped_spec(&QuadrupedParams {
        gravity_m_s2: 0.0,
        ..QuadrupedParams::default()
    });
    for kind in [EngineKind::Reduced, EngineKind::Rapier] {
        for j in 0..N_JOINTS {
            let mut q = Articulated::with_engine(
                &spec,
                &EngineParams {
                    kind,
                    ..EngineParams::default()
                },
            );
            let (angle, rate) = crate::after_one_newton_metre(&mut q, j, 40);
            assert!(
                angle > 0.005 && rate > 0.0,
                "{kind:?} joint {}: +1 Nm gave θ = {angle} rad, θ' = {rate} rad/s",
                j + 1
            );
        }
    }
}
