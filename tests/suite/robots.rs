//! Robot files: the quadruped's file (`assets/robots/quadruped.toml`) gives the built-in
//! quadruped — the same compiled body, the same trajectory — its handles damage it, +1 Nm
//! raises every joint angle, it stands, and it moves under the chaotic search; malformed files
//! are refused with the field named.

use chaoslab::sim::model::spec::{RobotError, RobotSpec};
use chaoslab::sim::world::Command;
use chaoslab::{Scenario, World};

fn scenario(name: &str) -> Scenario {
    let text = chaoslab::scenario::builtin(name).expect("built-in");
    Scenario::parse(text, name, &[]).expect("valid")
}

fn words(w: &World) -> Vec<f32> {
    let mut v = Vec::new();
    w.body().state_words(&mut v);
    v
}

#[test]
fn the_quadruped_file_builds_the_built_in_quadruped() {
    // The file has the paper's quadruped's shape, so it gives the quadruped's parameters: the
    // same compiled body as the built-in, the same trajectory bit for bit.
    let file = scenario("quadruped-file");
    let built_in = scenario("quadruped");
    assert!(file.robot_spec.is_some() && !file.articulated);
    assert_eq!(file.quadruped, built_in.quadruped);
    let (mut file, mut built_in) = (World::new(&file), World::new(&built_in));
    assert_eq!(file.body().n_units(), 8);
    assert_eq!(words(&file), words(&built_in), "the same poses at rest");
    for _ in 0..400 {
        file.step().expect("finite");
        built_in.step().expect("finite");
    }
    assert_eq!(file.digest(), built_in.digest());
    // The comparison is of motion: the joints moved.
    assert!((0..8).any(|k| file.body().joint(k).0.abs() > 1e-3));
}

/// The built-in quadruped file with `gravity_m_s2` replaced.
fn quadruped_spec(gravity: &str) -> RobotSpec {
    let text = chaoslab::scenario::builtin_robot("quadruped").expect("built-in robot");
    let text = text.replace("gravity_m_s2 = 9.81", &format!("gravity_m_s2 = {gravity}"));
    RobotSpec::parse(&text, "quadruped.toml").expect("valid")
}

#[test]
fn a_positive_torque_raises_every_joint_angle_of_the_file_robot() {
    let spec = quadruped_spec("0.0");
    for k in 0..8 {
        let mut body = chaoslab::sim::robot::articulated::Articulated::new(&spec);
        let (angle, rate) = crate::after_one_newton_metre(&mut body, k, 40);
        assert!(
            angle > 1e-3 && rate > 0.0,
            "unit {k}: +1 Nm gave θ = {angle}, θ̇ = {rate}"
        );
    }
}

#[test]
fn the_file_robot_stands_its_handles_damage_it_and_it_moves_under_the_search() {
    let mut w = World::new(&scenario("quadruped-file"));
    let up = |w: &World| w.body().articulated().uprightness();
    // 20 cycles of the chaotic search: upright throughout, and it has moved.
    let steps = (20.0 * w.controller().params().cycle_s() / chaoslab::sim::DT_S) as usize;
    let start = w.body().com().0;
    let mut lowest_up: f64 = 1.0;
    for _ in 0..steps {
        w.step().expect("finite");
        lowest_up = lowest_up.min(up(&w));
    }
    let end = w.body().com().0;
    let moved = (end[0] - start[0]).hypot(end[1] - start[1]);
    assert!(lowest_up > 0.9, "the torso tipped to {lowest_up}");
    assert!(moved > 0.05, "moved {moved} m in 20 cycles");
    // Handles: the panel's switches are the file's, limb by limb, and a click on a lower leg
    // toggles the limb's first handle.
    let toggles = w.body().damage_toggles();
    assert_eq!(toggles.len(), 12);
    assert_eq!((toggles[0].label.as_str(), toggles[0].limb), ("short", 0));
    assert_eq!(w.body().limb_count(), 4);
    let click = w
        .body()
        .click_damage(chaoslab::sim::scene::Part::Tip(2))
        .expect("a handle");
    w.apply(&Command::Damage(click));
    let after = w.body().damage_toggles();
    assert!(
        after.iter().filter(|t| t.damaged).count() == 1 && after[6].damaged,
        "{after:?}"
    );
    let before = w.digest();
    w.apply(&Command::Damage(after[6].repair));
    assert_ne!(w.digest(), before, "the damage state is in the digest");
    // `knee off` of leg 1 (handle 3) zeroes that unit's torque.
    w.apply(&Command::Damage(chaoslab::scenario::Damage::Handle {
        handle: 3,
        active: true,
    }));
    w.step().expect("finite");
    assert_eq!(w.torques_nm()[1], 0.0);
}

#[test]
fn malformed_robot_files_are_refused_with_the_field_named() {
    let good = chaoslab::scenario::builtin_robot("quadruped").expect("built-in robot");
    let cases: [(&str, &str, &str); 9] = [
        (
            "parent = \"torso\"",
            "parent = \"tail\"",
            "not a link listed before",
        ),
        (
            "axis = [0.0, 0.0, 1.0]",
            "axis = [0.0, 0.0, 3.0]",
            "unit vector",
        ),
        ("mass_kg = 7.6", "mass_kg = -1.0", "mass > 0"),
        (
            "link = \"lower_1\"",
            "link = \"lower_9\"",
            "no link is named",
        ),
        ("fraction = 0.5", "fraction = 1.5", "0 < value ≤ 1"),
        // The scenario keys' physical ranges hold for robot files too.
        ("mass_kg = 7.6", "mass_kg = 1e-30", "allowed 1 g to 1 t"),
        ("mass_kg = 7.6", "mass_kg = 1e6", "allowed 1 g to 1 t"),
        (
            "anchor_m = [0.35, 0.05, 0.0]",
            "anchor_m = [1e30, 0.05, 0.0]",
            "more than 10 m",
        ),
        (
            "body_length_m = 0.9",
            "body_length_m = 0.9\nwheels = 4",
            "unknown field",
        ),
    ];
    for (from, to, needle) in cases {
        assert!(good.contains(from), "{from}");
        let text = good.replacen(from, to, 1);
        let e = RobotSpec::parse(&text, "bad.toml").expect_err(needle);
        let msg = e.to_string();
        assert!(msg.starts_with("bad.toml") && msg.contains(needle), "{msg}");
        assert!(matches!(
            e,
            RobotError::Syntax { .. } | RobotError::Invalid { .. }
        ));
    }
    assert!(RobotSpec::looks_like_robot_file(good));
    assert!(!RobotSpec::looks_like_robot_file(
        chaoslab::scenario::builtin("quadruped").expect("s")
    ));
}

/// A scenario parsed from `text` with `sets`.
fn parse(text: &str, sets: &[&str]) -> Result<Scenario, String> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::parse(text, "test.toml", &sets).map_err(|e| e.to_string())
}

#[test]
fn the_shipped_robot_files_are_the_paper_robots_models() {
    for name in ["swimmer", "quadruped"] {
        let text = chaoslab::scenario::builtin_robot(name).expect("shipped");
        let mut file = RobotSpec::parse(text, name).expect("valid");
        let model = chaoslab::sim::model::paper_robot(name).expect("a paper robot");
        (file.name, file.description) = (model.name.clone(), model.description.clone());
        assert_eq!(
            file, model,
            "assets/robots/{name}.toml is `chaoslab export {name}`"
        );
    }
    // Every built-in scenario names its robot file.
    for (name, text) in chaoslab::scenario::BUILTIN {
        let s = Scenario::parse(text, name, &[]).expect("parses");
        assert!(
            s.robot_file.is_some() && s.robot_spec.is_some(),
            "{name} names no robot file"
        );
    }
}

#[test]
fn a_fluid_robot_file_of_the_swimmers_tree_is_the_swimmer_with_its_own_sizes() {
    use chaoslab::sim::model::swimmer::{swimmer_spec, SwimmerParams};
    // A swimmer with 0.3 m fins, written as a robot file and dropped as one: the swimmer's
    // scenario with the file's sizes, bit for bit the built-in swimmer with the same fins.
    let long = SwimmerParams {
        fin_length_m: 0.3,
        ..SwimmerParams::default()
    };
    let text = toml::to_string(&swimmer_spec(&long)).expect("writes");
    let read = |_: &std::path::Path| Err::<Vec<u8>, String>("no files".into());
    let opened =
        chaoslab::lab::scenario_from_text(&text, std::path::Path::new("long.toml"), &[], &read)
            .expect("opens");
    let s = opened.scenario;
    assert_eq!(s.robot, chaoslab::sim::robot::RobotKind::Swimmer);
    assert_eq!(s.swimmer.fin_length_m, 0.3);
    assert!(
        !s.articulated,
        "the paper's swimmer from the file's parameters"
    );
    let built_in = parse(
        chaoslab::scenario::builtin("swimmer").expect("built-in"),
        &["swimmer.fin_length_m=0.3"],
    )
    .expect("valid");
    assert_eq!(
        crate::digest_after(&s, 300),
        crate::digest_after(&built_in, 300)
    );
    // The scenario's `swimmer.*` keys go over the file's values.
    let over = parse(
        "robot_file = \"swimmer\"\n[swimmer]\nfin_length_m = 0.25\n",
        &["swimmer.arm_mass_kg=0.4"],
    )
    .expect("valid");
    assert_eq!(
        (over.swimmer.fin_length_m, over.swimmer.arm_mass_kg),
        (0.25, 0.4)
    );
    // A scenario changed after parsing is not silently reset by attaching a robot.
    let mut changed = parse("robot_file = \"swimmer\"\n", &[]).expect("valid");
    changed.seed = 99;
    let e = changed
        .with_robot(swimmer_spec(&long))
        .expect_err("changed after parsing")
        .to_string();
    assert!(e.contains("attach the robot file first"), "{e}");
    // The file's handles reach the body: handle 8 removes arm 4, as the three-armed
    // swimmer's event does.
    let by_handle = parse(
        "robot_file = \"swimmer\"\n[[events]]\nat_cycle = 0\ndamage = { kind = \"handle\", handle = 8, active = true }\n",
        &[],
    )
    .expect("valid");
    let three = parse(
        "robot_file = \"swimmer\"\n[[events]]\nat_cycle = 0\ndamage = { kind = \"remove_arm\", arm = 4 }\n",
        &[],
    )
    .expect("valid");
    assert_eq!(
        crate::digest_after(&by_handle, 200),
        crate::digest_after(&three, 200)
    );
}

#[test]
fn a_fluid_robot_file_the_engines_cannot_take_is_refused_with_the_link_named() {
    let good = chaoslab::scenario::builtin_robot("swimmer").expect("shipped");
    // Arm 2's shoulder moved off the torso's face: not the swimmer's tree any more, so the file
    // runs as it is (it was refused before there was one engine).
    let moved = good.replacen(
        "anchor_m = [0.0, 0.1, 0.0]",
        "anchor_m = [0.02, 0.1, 0.0]",
        1,
    );
    let spec = RobotSpec::parse(&moved, "moved.toml").expect("a fluid tree of its own");
    let s = Scenario::parse(
        chaoslab::scenario::builtin("swimmer").expect("built-in"),
        "s",
        &[],
    )
    .expect("valid")
    .with_robot(spec)
    .expect("fits");
    assert!(s.articulated, "runs as the file says");
    assert_eq!(World::new(&s).body().n_units(), 4);
    let cases: [(&str, &str, &str); 3] = [
        // A fin without its spring.
        (
            "[link.joint.spring]\nstiffness_nm_per_rad = 0.1",
            "[link.joint.springs]\nstiffness_nm_per_rad = 0.1",
            "unknown field",
        ),
        // A round torso: the strip drag acts on box faces.
        (
            "kind = \"box\"\nhalf_extents_m = [0.1, 0.1, 0.1]",
            "kind = \"sphere\"\nradius_m = 0.1",
            "link `torso`: a fluid robot's shapes are boxes",
        ),
        // A shoulder that turns out of the plane of motion.
        (
            "anchor_m = [0.1, 0.0, 0.0]\nrpy_rad = [0.0, 0.0, 0.0]\naxis = [0.0, 0.0, 1.0]",
            "anchor_m = [0.1, 0.0, 0.0]\nrpy_rad = [0.0, 0.0, 0.0]\naxis = [0.0, 1.0, 0.0]",
            "link `arm_1`: a fluid robot moves in the horizontal plane, so its joints turn about z",
        ),
    ];
    for (from, to, needle) in cases {
        assert!(good.contains(from), "{from}");
        let text = good.replacen(from, to, 1);
        let msg = RobotSpec::parse(&text, "bad.toml")
            .expect_err(needle)
            .to_string();
        assert!(
            msg.starts_with("bad.toml") && msg.contains(needle),
            "{needle}: {msg}"
        );
    }
    // A spring on a ground robot.
    let knee = "range_rad = 0.3141592653589793 }";
    let quadruped = chaoslab::scenario::builtin_robot("quadruped").expect("shipped");
    assert!(quadruped.contains(knee));
    let sprung = quadruped.replacen(
        knee,
        "range_rad = 0.3141592653589793, spring = { stiffness_nm_per_rad = 1.0, damping_nms = 0.1 } }",
        1,
    );
    let msg = RobotSpec::parse(&sprung, "bad.toml")
        .expect_err("spring")
        .to_string();
    assert!(
        msg.contains("joint.spring") && msg.contains("fluid robots"),
        "{msg}"
    );
    // A file's environment sets the controller form: a swimmer is not a quadruped.
    let e = parse("robot = \"quadruped\"\nrobot_file = \"swimmer\"\n", &[]).expect_err("form");
    assert!(e.contains("`robot`") && e.contains("fluid"), "{e}");
    // The swimmer's file runs on the one engine and on the reference engine, rapier, which
    // takes the fluid too.
    parse("robot_file = \"swimmer\"\n", &[]).expect("the one engine has the fluid");
    parse(
        "robot_file = \"swimmer\"\n[engine]\nkind = \"rapier\"\n",
        &[],
    )
    .expect("rapier has the fluid");
}

#[test]
fn the_swimmer_exported_as_a_urdf_floats_and_swims_as_the_built_in_one() {
    let swimmer = chaoslab::sim::model::paper_robot("swimmer").expect("paper robot");
    let urdf = chaoslab::sim::model::urdf::export(&swimmer).expect("exports");
    assert_eq!(urdf.matches("type=\"continuous\"").count(), 4, "{urdf}");
    assert_eq!(urdf.matches("type=\"revolute\"").count(), 4);
    assert_eq!(urdf.matches("<dynamics damping=\"0.045\"").count(), 4);
    assert_eq!(urdf.matches("<spring joint=").count(), 4);
    // Read back, the `<chaoslab>` element makes it a fluid robot of the swimmer's tree: the
    // built-in swimmer, bit for bit, which swims.
    let none = |_: &std::path::Path| Err::<Vec<u8>, String>("no meshes".into());
    let opened =
        chaoslab::lab::scenario_from_text(&urdf, std::path::Path::new("swimmer.urdf"), &[], &none)
            .expect("imports");
    let built_in = scenario("swimmer");
    let (mut a, mut b) = (World::new(&opened.scenario), World::new(&built_in));
    assert!(!opened.scenario.articulated, "the swimmer's tree");
    let steps = (20.0 * a.controller().params().cycle_s() / chaoslab::sim::DT_S) as usize;
    let start = a.body().com().0;
    for _ in 0..steps {
        a.step().expect("finite");
        b.step().expect("finite");
    }
    assert_eq!(a.digest(), b.digest());
    let end = a.body().com().0;
    let moved = (end[0] - start[0]).hypot(end[1] - start[1]);
    assert!(moved > 0.5, "swam {moved} m in 20 cycles");
    println!("the swimmer's URDF swam {moved:.2} m in 20 cycles");
    // A DTD does not stop the extension being read.
    let with_dtd = urdf.replacen("?>\n", "?>\n<!DOCTYPE robot>\n", 1);
    assert!(with_dtd.contains("<!DOCTYPE robot>"));
    let opened = chaoslab::lab::scenario_from_text(
        &with_dtd,
        std::path::Path::new("swimmer.urdf"),
        &[],
        &none,
    )
    .expect("imports with a DTD");
    assert_eq!(
        opened.scenario.robot,
        chaoslab::sim::robot::RobotKind::Swimmer
    );
    // Without the extension a URDF has no fluid: a ground robot whose continuous fin joints
    // are motor joints by the import's rule (no stops, a working range of ±0.15π).
    let at = urdf.find("  <chaoslab>").expect("extension");
    let bare = format!("{}</robot>\n", &urdf[..at]);
    let (ground, _) =
        chaoslab::lab::robot_from_text(&bare, std::path::Path::new("bare.urdf"), &none)
            .expect("a ground robot");
    assert!(!ground.environment.is_fluid());
    let fin = ground
        .links
        .iter()
        .find(|l| l.name == "fin_1")
        .expect("fin_1");
    let j = fin.joint.expect("joint");
    assert!(j.continuous && j.motor && j.spring.is_none() && j.stops().is_none());
    // A spring without the fluid is refused.
    let fluid_line: String = urdf
        .lines()
        .find(|l| l.contains("<fluid "))
        .expect("a fluid line")
        .to_string();
    let dry = urdf.replacen(&fluid_line, "", 1);
    let e = chaoslab::lab::robot_from_text(&dry, std::path::Path::new("dry.urdf"), &none)
        .expect_err("no fluid");
    assert!(e.contains("chaoslab.spring") && e.contains("fluid"), "{e}");
    // An unknown element inside <chaoslab> is named.
    let odd = urdf.replacen("<fluid ", "<fluids ", 1);
    let e = chaoslab::lab::robot_from_text(&odd, std::path::Path::new("odd.urdf"), &none)
        .expect_err("unknown element");
    assert!(e.contains("chaoslab.fluids"), "{e}");
}
