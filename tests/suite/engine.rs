//! The one reduced-coordinate engine (`src/sim/engine/`) on whole robots: swimmers of other
//! trees under the full system, the URDF robots' hard stops under maximal chaos, and the
//! paper's robots built from their parameters with their keys and damage commands.

use chaoslab::{Scenario, World};

fn open(path: &str, sets: &[&str]) -> Scenario {
    crate::open_repo_file(path, sets)
}

/// Swimmers of three, five and six arms (robot files, no Rust of their own) swim under the full
/// system: every arm strokes, the stops hold, the search is driven (μ rises above μ_c/2 while
/// the body is slower than it expects), and the body travels. (When the search settles is
/// EXPERIMENTS.md's question, Stage E3: on seed 2 μ first reaches 0 at cycles 180, 71 and 94.)
#[test]
fn swimmers_of_three_five_and_six_arms_swim_under_the_full_system() {
    const CYCLES: f64 = 60.0;
    for n in [3usize, 5, 6] {
        let file = format!("assets/robots/swimmer-{n}.toml");
        let s = open(&file, &["seed=2"]);
        assert!(s.controller.search && s.controller.sam && s.controller.learning);
        let mut w = World::new(&s);
        let a = w.body().articulated();
        assert!(a.in_fluid() && w.body().in_water());
        assert_eq!(w.body().n_units(), n);
        let range: Vec<f64> = (0..n).map(|k| a.range_rad(k)).collect();
        let steps = (CYCLES * w.controller().params().cycle_s() / chaoslab::sim::DT_S) as usize;
        let start = w.body().com().0;
        let (mut swing, mut excess, mut mu_max) = (vec![0.0f64; n], 0.0f64, 0.0f64);
        for i in 0..steps {
            w.step().unwrap_or_else(|e| panic!("{file}: {e}"));
            for (k, sw) in swing.iter_mut().enumerate() {
                let th = w.body().joint(k).0;
                if i > steps / 2 {
                    *sw = sw.max(th.abs());
                }
                excess = excess.max(th.abs() - range[k]);
            }
            mu_max = mu_max.max(w.controller().mu());
        }
        let end = w.body().com().0;
        let moved = (end[0] - start[0]).hypot(end[1] - start[1]);
        println!(
            "{file}: moved {moved:.2} m in {CYCLES} cycles, swings {swing:.2?} rad, \
             stop excess {excess:.1e} rad, μ up to {mu_max:.3}"
        );
        assert!(
            swing.iter().all(|&s| s > 0.3),
            "{file}: an arm does not stroke: {swing:?}"
        );
        assert!(excess < 0.01, "{file}: a joint {excess} rad past its stop");
        let mu_c = w.controller().params().mu_c;
        assert!(
            mu_max > 0.5 * mu_c,
            "{file}: μ stayed at {mu_max} (μ_c {mu_c})"
        );
        assert!(moved > 0.3, "{file}: moved only {moved} m");
    }
}

/// Every shipped robot file on the one engine holds its hard stops (excess < 0.01 rad) under
/// maximal chaos (μ fixed at 0.32, search off) — what rapier at 4 iterations did not for the
/// hexapod (Stage U1: 0.25 rad past a stop).
#[test]
fn robot_files_hold_their_stops_under_maximal_chaos() {
    const CYCLES: f64 = 20.0;
    for file in [
        "assets/robots/hexapod.urdf",
        "assets/robots/snake.urdf",
        "assets/robots/quadruped.urdf",
        "assets/robots/swimmer-3.toml",
        "assets/robots/swimmer-5.toml",
        "assets/robots/swimmer-6.toml",
    ] {
        let s = open(
            file,
            &["controller.search=false", "controller.mu_fixed=0.32"],
        );
        let mut w = World::new(&s);
        let a = w.body().articulated();
        let n = a.n_units();
        let range: Vec<f64> = (0..n).map(|k| a.range_rad(k)).collect();
        let steps = (CYCLES * w.controller().params().cycle_s() / chaoslab::sim::DT_S) as usize;
        let mut excess = f64::NEG_INFINITY;
        for _ in 0..steps {
            w.step().unwrap_or_else(|e| panic!("{file}: {e}"));
            for (k, r) in range.iter().enumerate() {
                excess = excess.max(w.body().joint(k).0.abs() - r);
            }
        }
        println!("{file}: largest stop excess over {CYCLES} cycles at μ = μ_c: {excess:.1e} rad");
        assert!(excess < 0.01, "{file}: a joint {excess} rad past its stop");
        // Chaos drives the joints to their stops: the check is not of a body at rest.
        assert!(
            excess > -0.05,
            "{file}: no joint came near a stop ({excess})"
        );
    }
}

/// An arm on a bench: a robot file whose root is welded to the world (`fixed_root`). Its root
/// stays exactly where it was placed while chaos swings its joints against their stops.
#[test]
fn a_fixed_root_stays_put_while_its_joints_swing() {
    let text = r#"
name = "arm"
body_length_m = 0.5
[environment]
kind = "ground"
fixed_root = true
[[link]]
name = "base"
mass_kg = 2.0
shape = { kind = "box", half_extents_m = [0.1, 0.1, 0.05] }
[[link]]
name = "upper"
parent = "base"
mass_kg = 0.5
limb = 1
shape = { kind = "capsule", half_height_m = 0.1, radius_m = 0.03, offset_m = [0.1, 0.0, 0.0] }
joint = { anchor_m = [0.0, 0.0, 0.1], axis = [0.0, 0.0, 1.0], range_rad = 0.8 }
[[link]]
name = "fore"
parent = "upper"
mass_kg = 0.3
limb = 1
shape = { kind = "capsule", half_height_m = 0.1, radius_m = 0.025, offset_m = [0.1, 0.0, 0.0] }
joint = { anchor_m = [0.2, 0.0, 0.0], axis = [0.0, 1.0, 0.0], range_rad = 0.6 }
"#;
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("arm.toml");
    std::fs::write(&path, text).expect("write");
    let s = open(
        path.to_str().expect("utf-8 path"),
        &["controller.search=false", "controller.mu_fixed=0.3"],
    );
    let mut w = World::new(&s);
    let start = w
        .body()
        .part_pose(chaoslab::sim::scene::Part::Torso)
        .expect("root");
    let steps = (10.0 * w.controller().params().cycle_s() / chaoslab::sim::DT_S) as usize;
    let (mut swing, mut excess) = ([0.0f64; 2], f64::NEG_INFINITY);
    let ranges = [0.8, 0.6];
    for _ in 0..steps {
        w.step().expect("finite");
        for k in 0..2 {
            let th = w.body().joint(k).0.abs();
            swing[k] = swing[k].max(th);
            excess = excess.max(th - ranges[k]);
        }
    }
    let end = w
        .body()
        .part_pose(chaoslab::sim::scene::Part::Torso)
        .expect("root");
    assert_eq!(start, end, "the welded root moved");
    assert!(
        swing.iter().all(|&s| s > 0.2),
        "joints barely move: {swing:?}"
    );
    assert!(excess < 0.01, "a joint {excess} rad past its stop");
}

/// The paper's robots compiled from their builders onto the one engine: the scenario's
/// `swimmer.*` / `quadruped.*` keys shape the compiled body, the paper's damage commands act on
/// the links they name, and the removed hand-built engines' settings are refused with the keys
/// to use instead.
#[test]
fn the_paper_robots_compile_onto_the_one_engine_with_their_keys_and_damage() {
    let parse = |robot: &str, sets: &[&str]| {
        let text = chaoslab::scenario::builtin(robot).expect("built-in");
        let all: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Scenario::parse(text, robot, &all)
    };
    // A longer fin (a `swimmer.*` key) is in the compiled body: the body length grows.
    let short = World::new(&parse("swimmer", &[]).expect("valid"));
    let long = World::new(&parse("swimmer", &["swimmer.fin_length_m=0.3"]).expect("valid"));
    assert!(
        long.body().body_length_m() > short.body().body_length_m() + 0.15,
        "{} vs {}",
        long.body().body_length_m(),
        short.body().body_length_m()
    );
    assert!(short.body().has_behaviour_classes() && short.body().in_water());
    assert_eq!(short.body().limb_name(0), "arm 1");

    // The paper's damage commands: fin 4 at 10 % shortens its fin; arm 2 removed and restored.
    let s = parse(
        "swimmer",
        &[
            "controller.search=false",
            "events=[{at_cycle=1.0, damage={kind=\"shorten_fin\", arm=4, fraction=0.1}}, \
             {at_cycle=2.0, damage={kind=\"remove_arm\", arm=2}}, \
             {at_cycle=3.0, damage={kind=\"restore_arm\", arm=2}}]",
        ],
    )
    .expect("valid");
    let mut w = World::new(&s);
    let step_cycles = |w: &mut World, c: f64| {
        let n = (c * w.controller().params().cycle_s() / chaoslab::sim::DT_S) as usize;
        for _ in 0..n {
            w.step().expect("finite");
        }
    };
    let mass = w.body().total_mass_kg();
    step_cycles(&mut w, 1.5);
    let toggles = w.body().damage_toggles();
    assert!(
        toggles[6].damaged && toggles[6].label == "fin 10 %",
        "{toggles:?}"
    );
    assert!(
        w.body().total_mass_kg() < mass - 0.3,
        "the fin lost 90 % of 0.375 kg"
    );
    step_cycles(&mut w, 1.0);
    assert!(w.body().damage_toggles()[3].damaged, "arm 2 removed");
    assert_eq!(
        w.body().joint(1),
        (0.0, 0.0),
        "a removed arm's joint reads zero"
    );
    step_cycles(&mut w, 1.0);
    assert!(!w.body().damage_toggles()[3].damaged, "arm 2 back");
    step_cycles(&mut w, 1.0);
    assert!(w.body().joint(1).0.abs() > 1e-3, "arm 2 strokes again");

    // The quadruped: a knee's muscles off, a lower leg at half its length.
    let q = parse(
        "quadruped",
        &[
            "events=[{at_cycle=0.5, damage={kind=\"disable_joint\", joint=4}}, \
             {at_cycle=0.5, damage={kind=\"shorten_lower_leg\", leg=3, fraction=0.5}}]",
        ],
    )
    .expect("valid");
    let mut w = World::new(&q);
    assert_eq!(w.body().limb_name(2), "leg 3");
    step_cycles(&mut w, 1.0);
    let t = w.body().damage_toggles();
    // Per leg: short, hip off, knee off.
    assert!(t[5].damaged && t[5].label == "knee off", "{t:?}");
    assert!(t[6].damaged && t[6].label == "short", "{t:?}");
    assert!(!t[0].damaged && !t[4].damaged);

    // The removed hand-built engines' settings are refused, naming the key and what to use.
    for (robot, key, instead) in [
        (
            "swimmer",
            "swimmer.physics_substeps=4",
            "engine.physics_substeps",
        ),
        ("swimmer", "swimmer.joint_limit_mode=\"soft\"", "stop hard"),
        (
            "quadruped",
            "quadruped.reduced_substeps=2",
            "engine.physics_substeps",
        ),
        ("quadruped", "robot_engine=\"articulated\"", "leave it out"),
    ] {
        let e = parse(robot, &[key]).expect_err("refused").to_string();
        assert!(e.contains(key.split('=').next().expect("a key")), "{e}");
        assert!(e.contains(instead), "{e}");
    }
}
