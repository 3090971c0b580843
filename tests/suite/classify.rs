//! The behaviour classifier on recorded runs whose behaviour is known by construction: the
//! swimmer body driven by prescribed muscle commands (no neural feedback) — a frog-like gait
//! swims straight (ST; with fin 4 shortened too, measured 0.86°/cycle), with one arm of the
//! in-phase pair commanded weakly it circles (STC, ≈ 10°/cycle on a radius of ≈ 0.8 body
//! lengths), bound antiphase stays in place (BA), one arm held still is a peg-leg (PL), tiny
//! commands vibrate (VB), and a travelling wave of 90° steps spins the body on the spot (R,
//! 46°/cycle). Accuracy is printed and must be 8/8.

use std::f64::consts::{FRAC_PI_2, PI};

use chaoslab::analysis::classify::{classify, Behaviour, Thresholds};
use chaoslab::analysis::summary::RunTracker;
use chaoslab::sim::engine::EngineParams;
use chaoslab::sim::model::swimmer::{swimmer_spec, SwimmerParams, N_ARMS};
use chaoslab::sim::robot::{Body, Damage};
use chaoslab::sim::DT_S;

const CYCLE_S: f64 = 8.13 * 0.8;
const BODY_LENGTH_M: f64 = 0.9;

/// Drives arm k with x_l = amp_k·sin(ωt + phase_k), x_r = −x_l for `cycles` cycles, recording as
/// a run would, and classifies the last 8 cycles.
fn recorded(
    fin4: f64,
    phases: [f64; N_ARMS],
    amp: [f64; N_ARMS],
    cycles: usize,
) -> (Behaviour, String) {
    let mut s = Body::new(
        &swimmer_spec(&SwimmerParams::default()),
        &EngineParams::default(),
    );
    if fin4 < 1.0 {
        s.apply_damage(Damage::ShortenFin {
            arm: 4,
            fraction: fin4,
        });
    }
    let steps_per_cycle = (CYCLE_S / DT_S).round() as usize;
    let omega = std::f64::consts::TAU / (steps_per_cycle as f64 * DT_S);
    let mut tracker = RunTracker::default();
    for i in 0..steps_per_cycle * cycles {
        let t = i as f64 * DT_S;
        let x: [(f64, f64); N_ARMS] = std::array::from_fn(|k| {
            let x_l = amp[k] * (omega * t + phases[k]).sin();
            (x_l, -x_l)
        });
        let mut torques = [0.0; N_ARMS];
        s.drive_muscles(&x, &mut torques);
        s.step_physics();
        let cycle = (i + 1) as f64 / steps_per_cycle as f64;
        let theta: [f64; 4] = std::array::from_fn(|k| s.joint(k).0);
        tracker.record_body(cycle, theta, s.heading_rad());
        tracker.record(cycle, true, s.com().0);
    }
    let f = tracker.features(12, CYCLE_S, BODY_LENGTH_M);
    let b = classify(&f, &Thresholds::default());
    (b, format!("{f:?}"))
}

const FROG: [f64; 4] = [0.0, FRAC_PI_2, 0.0, -FRAC_PI_2];
const WAVE: [f64; 4] = [0.0, FRAC_PI_2, PI, 1.5 * PI];
const BOUND_ANTIPHASE: [f64; 4] = [0.0, PI, 0.0, PI];

#[test]
fn recorded_runs_are_classified_as_constructed() {
    let full = [2.0; 4];
    // (name, expected class, fin 4 fraction, phases, command amplitudes)
    type Case = (&'static str, Behaviour, f64, [f64; 4], [f64; 4]);
    let cases: Vec<Case> = vec![
        ("frog-like", Behaviour::St, 1.0, FROG, full),
        ("frog-like, fin 4 at 10 %", Behaviour::St, 0.1, FROG, full),
        (
            "frog-like, arm 3 weak",
            Behaviour::Stc,
            1.0,
            FROG,
            [2.0, 2.0, 0.6, 2.0],
        ),
        (
            "frog-like, arm 1 weak",
            Behaviour::Stc,
            1.0,
            FROG,
            [0.6, 2.0, 2.0, 2.0],
        ),
        ("bound antiphase", Behaviour::Ba, 1.0, BOUND_ANTIPHASE, full),
        ("arm 2 held", Behaviour::Pl, 1.0, FROG, [2.0, 0.0, 2.0, 2.0]),
        ("tiny commands", Behaviour::Vb, 1.0, FROG, [0.05; 4]),
        ("90° wave", Behaviour::R, 1.0, WAVE, full),
    ];
    let mut right = 0;
    for (name, want, fin4, phases, amp) in &cases {
        let (got, f) = recorded(*fin4, *phases, *amp, 20);
        eprintln!("{name}: want {} got {} — {f}", want.label(), got.label());
        right += usize::from(got == *want);
    }
    eprintln!("accuracy on recorded runs: {right}/{}", cases.len());
    assert_eq!(right, cases.len());
}
