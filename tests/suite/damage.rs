//! Damage at the start and mid-run: the scenario events change the body at the named cycle, the
//! run goes on without a blow-up, and the shortened fin is drawn shorter.

use chaoslab::sim::scene::Part;
use chaoslab::{Scenario, World};

/// The length fraction of the paper's swimmer's link `name` (`fin_4`).
fn fraction(w: &World, name: &str) -> f64 {
    let a = w.body().articulated();
    a.link_fraction(a.spec().link_index(name).expect("the link"))
}

/// Whether the paper's swimmer's link `name` (`arm_2`) is on the robot.
fn present(w: &World, name: &str) -> bool {
    let a = w.body().articulated();
    a.link_present(a.spec().link_index(name).expect("the link"))
}

fn fin_half_length(w: &World, arm: u8) -> Option<f32> {
    w.scene()
        .bodies
        .iter()
        .find(|b| b.part == Part::Tip(arm))
        .map(|b| b.shape.half_length_x())
}

#[test]
fn damaged_fin_scenario_starts_with_a_tenth_of_fin_four() {
    let text = chaoslab::scenario::builtin("swimmer-damaged-fin").expect("built-in");
    let w = World::new(&Scenario::parse(text, "swimmer-damaged-fin", &[]).expect("valid"));
    let full = fin_half_length(&w, 0).expect("fin 1");
    let short = fin_half_length(&w, 3).expect("fin 4");
    assert!((short / full - 0.1).abs() < 1e-6, "{short} vs {full}");
    assert_eq!(fraction(&w, "fin_4"), 0.1);
    // The short fin's tiny inertia stays stable: speeds and fin angles stay physical.
    let mut w = w;
    let (mut max_speed, mut max_phi) = (0.0f64, 0.0f64);
    while w.cycle() < 20.0 {
        w.step().expect("finite");
        let (_, v) = w.body().com();
        max_speed = max_speed.max(v[0].hypot(v[1]));
        max_phi = max_phi.max(w.body().fin_angle_rad(3).expect("fin 4").abs());
    }
    assert!(max_speed < 0.3, "COM speed {max_speed} m/s");
    assert!(max_phi < 1.6, "short fin bent {max_phi} rad");
}

#[test]
fn three_armed_scenario_has_no_arm_four() {
    let text = chaoslab::scenario::builtin("swimmer-three-arms").expect("built-in");
    let w = World::new(&Scenario::parse(text, "swimmer-three-arms", &[]).expect("valid"));
    assert!(!present(&w, "arm_4"));
    assert_eq!(w.scene().bodies.len(), 1 + 2 * 3);
}

#[test]
fn mid_run_damage_happens_at_its_cycle_and_the_run_goes_on() {
    let text = "seed = 2\n\
        [[events]]\nat_cycle = 3\ndamage = { kind = \"remove_arm\", arm = 2 }\n\
        [[events]]\nat_cycle = 1.5\ndamage = { kind = \"shorten_fin\", arm = 4, fraction = 0.1 }\n";
    let s = Scenario::parse(text, "mid-run.toml", &[]).expect("valid");
    assert!(
        s.events[0].at_cycle < s.events[1].at_cycle,
        "events sorted by cycle"
    );
    let mut w = World::new(&s);
    let mut fin_cut_at = None;
    let mut arm_gone_at = None;
    let mut max_speed = 0.0f64;
    while w.cycle() < 6.0 {
        w.step().expect("no blow-up after damage");
        let (_, v) = w.body().com();
        max_speed = max_speed.max(v[0].hypot(v[1]));
        if fin_cut_at.is_none() && fraction(&w, "fin_4") < 1.0 {
            fin_cut_at = Some(w.cycle());
        }
        if arm_gone_at.is_none() && !present(&w, "arm_2") {
            arm_gone_at = Some(w.cycle());
        }
    }
    let dt_cycles = chaoslab::sim::DT_S / w.controller().params().cycle_s();
    let fin = fin_cut_at.expect("fin cut");
    let arm = arm_gone_at.expect("arm removed");
    assert!(fin >= 1.5 && fin < 1.5 + 2.0 * dt_cycles, "{fin}");
    assert!(arm >= 3.0 && arm < 3.0 + 2.0 * dt_cycles, "{arm}");
    // Physically bounded: a shortened fin must not make the passive dynamics unstable.
    assert!(
        max_speed < 0.3,
        "COM speed reached {max_speed} m/s after damage"
    );
    // The unit of the removed arm drives nothing.
    assert_eq!(w.torques_nm()[1], 0.0);
    // Re-attaching works too.
    w.apply(&chaoslab::sim::world::Command::Damage(
        chaoslab::scenario::Damage::RestoreArm { arm: 2 },
    ));
    assert!(present(&w, "arm_2"));
    for _ in 0..2000 {
        w.step().expect("no blow-up after repair");
    }
}

/// The viewer's push (a spring-damper from a grabbed point to a target, `Command::Push`) moves
/// either robot toward the target, is drawn as a load while it acts, and stops on `Push(None)`.
#[test]
fn a_push_pulls_the_robot_toward_its_target_and_stops_when_released() {
    use chaoslab::sim::scene::{LoadKind, Part};
    use chaoslab::sim::world::{Command, Push};
    for name in ["swimmer", "quadruped"] {
        let text = chaoslab::scenario::builtin(name).expect("built-in");
        let s = chaoslab::Scenario::parse(text, name, &["controller.search=false".into()])
            .expect("valid");
        let run = |push: bool| {
            let mut w = chaoslab::World::new(&s);
            let start = w.body().com().0;
            let grab = w
                .scene()
                .bodies
                .iter()
                .find(|b| b.part == Part::Torso)
                .expect("torso")
                .translation;
            if push {
                w.apply(&Command::Push(Some(Push {
                    part: Part::Torso,
                    grab_m: grab,
                    target_m: [grab[0] + 0.3, grab[1], grab[2]],
                })));
            }
            for _ in 0..800 {
                w.step().expect("no blow-up");
            }
            let arrow = w.scene().loads.iter().any(|l| l.kind == LoadKind::Push);
            assert_eq!(arrow, push, "{name}: the push is drawn while it acts");
            w.apply(&Command::Push(None));
            assert!(w.pushing().is_none());
            assert!(!w.scene().loads.iter().any(|l| l.kind == LoadKind::Push));
            w.body().com().0[0] - start[0]
        };
        let (free, pushed) = (run(false), run(true));
        eprintln!("{name}: 2 s free {free:.4} m, pushed {pushed:.4} m");
        assert!(
            pushed > free + 0.05,
            "{name}: pushed {pushed} m vs free {free} m in 2 s"
        );
        assert!(
            pushed < 0.35,
            "{name}: the spring does not overshoot far ({pushed} m)"
        );
    }
}

/// The push's law as the README states it: "a spring-damper — 20 N/m per kg of robot,
/// critically damped on the robot's mass, at most 5 N per kg". Checked on the force the world
/// applies (drawn as the push's load): from rest a point 10 cm from its target is pulled with
/// 2 N/kg and the robot's centre of mass takes 2 m/s²; later, with the point moving, the force
/// is k·(target − point) − 2√(k m)·v at the point; a target 1 m away gives the 5 N/kg cap.
#[test]
fn the_push_force_follows_its_spring_law_and_its_cap() {
    use chaoslab::sim::scene::LoadKind;
    use chaoslab::sim::world::{Command, Push};
    let text = chaoslab::scenario::builtin("swimmer").expect("built-in");
    let s = Scenario::parse(text, "swimmer", &["controller.search=false".into()]).expect("valid");
    let pushed = |w: &World| {
        w.scene()
            .loads
            .iter()
            .find(|l| l.kind == LoadKind::Push)
            .map(|l| (glam::Vec3::from(l.origin), glam::Vec3::from(l.vector)))
            .expect("the push is drawn")
    };
    let torso = |w: &World| w.body().part_pose(Part::Torso).expect("torso").0;
    for offset_m in [0.1f32, 1.0] {
        let mut w = World::new(&s);
        let m = w.body().total_mass_kg();
        let grab = torso(&w);
        let target = grab + glam::Vec3::new(offset_m, 0.0, 0.0);
        w.apply(&Command::Push(Some(Push {
            part: Part::Torso,
            grab_m: grab.to_array(),
            target_m: target.to_array(),
        })));
        w.step().expect("finite");
        let (_, f) = pushed(&w);
        let want = if offset_m == 0.1 { 2.0 * m } else { 5.0 * m };
        assert!(
            (f.x - want).abs() < 1e-3 * want && f.y.abs() < 1e-4 && f.z.abs() < 1e-4,
            "{offset_m} m from the target: {f} N on {m} kg, not {want} N along x"
        );
        if offset_m == 0.1 {
            let v = w.body().com().1;
            let a = v[0] / chaoslab::sim::DT_S;
            assert!((a - 2.0).abs() < 0.05, "the COM takes {a} m/s², not 2");
        }
        // Half a second on: the point moves, and the damping term acts.
        for _ in 0..200 {
            w.step().expect("finite");
        }
        // The grabbed point now, and its velocity, from the torso's pose (the torso is grabbed
        // at its centre, so the point is its origin).
        let (point, _) = w.body().part_pose(Part::Torso).expect("torso");
        let v = w
            .body()
            .velocity_at(Part::Torso, point)
            .expect("torso velocity");
        assert!(v.length() > 0.01, "the point moves: {v} m/s");
        w.step().expect("finite");
        let (at, f) = pushed(&w);
        assert!((at - point).length() < 1e-5, "pulled at {at}, not {point}");
        let k = 20.0 * m;
        let c = 2.0 * (k * m).sqrt();
        let mut law = k * (target - at) - c * v;
        if law.length() > 5.0 * m {
            law = law.normalize() * 5.0 * m;
        }
        assert!(
            (f - law).length() < 1e-3 * law.length().max(1.0),
            "{offset_m} m: force {f} N, the law gives {law} N"
        );
    }
}

/// Issue 34: a damage in place shows in 3D — the shortened fin, and a joint whose muscles are
/// off (which changes no shape), are drawn greyed; every other part keeps its colour, and the
/// repair gives the colours back.
#[test]
fn a_damaged_part_is_drawn_greyed() {
    let colours = |w: &World| -> Vec<(Part, [f32; 4])> {
        w.scene()
            .bodies
            .iter()
            .map(|b| (b.part, b.colour))
            .collect()
    };
    let grey = |c: [f32; 4]| {
        let m = (c[0] + c[1] + c[2]) / 3.0;
        c[..3].iter().map(|v| (v - m).abs()).fold(0.0f32, f32::max)
    };
    for (scenario, label) in [("swimmer", "fin 10 %"), ("quadruped", "knee off")] {
        let text = chaoslab::scenario::builtin(scenario).expect("built-in");
        let mut w = World::new(&Scenario::parse(text, scenario, &[]).expect("valid"));
        let before = colours(&w);
        let t = w
            .body()
            .damage_toggles()
            .into_iter()
            .find(|t| t.label == label)
            .expect("the switch");
        w.apply(&chaoslab::sim::world::Command::Damage(t.damage));
        let after = colours(&w);
        assert_eq!(before.len(), after.len());
        let changed: Vec<_> = before
            .iter()
            .zip(&after)
            .filter(|(a, b)| a.1 != b.1)
            .collect();
        assert!(
            !changed.is_empty(),
            "{scenario}: the damaged part is drawn differently"
        );
        for ((part, a), (_, b)) in &changed {
            assert!(
                grey(*b) < 0.5 * grey(*a),
                "{scenario} {part:?}: greyed {a:?} → {b:?}"
            );
        }
        assert!(
            changed.len() <= 2,
            "{scenario}: only the damaged link: {changed:?}"
        );
        w.apply(&chaoslab::sim::world::Command::Damage(t.repair));
        assert_eq!(colours(&w), before, "{scenario}: repaired, coloured again");
    }
}
