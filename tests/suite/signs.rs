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

/// What `World::sensors()` hands the controller (issue 35), against the formulas of SPEC §3
/// written out here from the state the step read: the swimmer form's unit k senses its fin's
/// bending φ and −φ (eq. A.11–A.12); the quadruped form's eq. A.13,
/// s_{l,r} = (σ_{l,r} + 1)(1 ∓ θ/Φ) − 2 with σ_{l,r} = tanh(x_{l,r} ∓ k_m s_m),
/// s_m = θ/Φ + sgn(θ̇/Φ)·sqrt|θ̇/Φ|, Φ = 2α/(βγ), x the outputs times the start ramp's drive —
/// for the paper's robots and a robot file (whose first 2000 steps lie inside its ramp).
#[test]
fn the_controller_receives_the_sensor_values_of_spec_section_3() {
    use chaoslab::{Scenario, World};
    let world = |name: &str, file: Option<&str>| {
        let sets = [
            "controller.update_every_steps=1".to_string(),
            "seed=5".into(),
        ];
        match file {
            None => {
                let text = chaoslab::scenario::builtin(name).expect("built-in");
                World::new(&Scenario::parse(text, name, &sets).expect("valid"))
            }
            Some(path) => World::new(&crate::open_repo_file(
                path,
                &["controller.update_every_steps=1", "seed=5"],
            )),
        }
    };
    for (label, file) in [
        ("swimmer", None),
        ("quadruped", None),
        ("swimmer-6", Some("assets/robots/swimmer-6.toml")),
        ("snake", Some("assets/robots/snake.urdf")),
    ] {
        let mut w = world(label, file);
        let n = w.body().n_units();
        let fluid = w.body().in_water();
        let (mut largest, mut checked) = (0.0f64, 0);
        for step in 0..2000 {
            // The state the next step's sensors read.
            let body = w.body();
            let want: Vec<f64> = (0..n)
                .flat_map(|k| {
                    if fluid {
                        let phi = body.fin_angle_rad(k).expect("a fin or the joint");
                        return [phi, -phi];
                    }
                    let (th, thd) = body.joint(k);
                    let m = body.articulated().muscles()[k];
                    let cap_phi = 2.0 * m.alpha_nm / (m.beta_nm * m.gamma);
                    let v = thd / cap_phi;
                    let s_m = th / cap_phi + v.signum() * v.abs().sqrt();
                    let c = w.controller();
                    // The muscles' activation: the outputs times the start ramp's drive (1 on
                    // the paper's robots; a robot file's first 2 cycles less).
                    let drive = c
                        .params()
                        .drive_at(w.step_index() as f64 * chaoslab::sim::DT_S);
                    let sigma_l = (drive * c.x_out(2 * k) - m.k_reflex * s_m).tanh();
                    let sigma_r = (drive * c.x_out(2 * k + 1) + m.k_reflex * s_m).tanh();
                    [
                        (sigma_l + 1.0) * (1.0 - th / cap_phi) - 2.0,
                        (sigma_r + 1.0) * (1.0 + th / cap_phi) - 2.0,
                    ]
                })
                .collect();
            w.step().expect("finite");
            if step % 97 != 0 {
                continue;
            }
            let got = w.sensors();
            assert_eq!(got.len(), 2 * n, "{label}");
            for (i, (g, e)) in got.iter().zip(&want).enumerate() {
                assert!(
                    (g - e).abs() <= 1e-12 * (1.0 + e.abs()),
                    "{label} step {step}: sensor {i} is {g}, SPEC gives {e}"
                );
                largest = largest.max(e.abs());
            }
            checked += 1;
        }
        // The values checked are not all zero: the bodies move.
        assert!(
            checked > 10 && largest > 1e-3,
            "{label}: largest sensor {largest}"
        );
    }
}
