//! The validation table (src/sim/limits.rs) covers every numeric parameter: each field has a row,
//! each row a field, each range is enforced at both ends with the key named, the derived limits
//! hold, and the README's parameter reference is the table as the code renders it.

use chaoslab::scenario::{builtin, parameter_reference, Scenario, BUILTIN};
use chaoslab::sim::limits::{numeric_fields, End, LIMITS};
use chaoslab::sim::robot::RobotKind;

fn parse(sets: &[&str]) -> Result<Scenario, String> {
    let text = builtin("swimmer").expect("built-in swimmer");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::parse(text, "swimmer", &sets).map_err(|e| e.to_string())
}

#[test]
fn every_numeric_field_has_a_row_and_every_row_a_field() {
    for robot in [RobotKind::Swimmer, RobotKind::Quadruped] {
        let value = serde_json::to_value(Scenario::defaults(robot)).expect("serialise");
        let fields = numeric_fields(&value);
        for (key, _) in &fields {
            assert!(LIMITS.iter().any(|l| l.key == key), "no row for `{key}`");
        }
        for l in LIMITS {
            assert!(
                fields.iter().any(|(k, _)| k == l.key),
                "row `{}` names no field",
                l.key
            );
        }
    }
    for (name, text) in BUILTIN {
        Scenario::parse(text, name, &[]).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn every_range_is_enforced_at_both_ends_with_the_key_named() {
    let defaults = serde_json::to_value(Scenario::defaults(RobotKind::Swimmer)).expect("serialise");
    let mut checked = 0;
    for l in LIMITS {
        if l.key == "seed" {
            continue; // any u64: both ends are the type's own.
        }
        let pointer = format!("/{}", l.key.replace('.', "/"));
        let integer = defaults.pointer(&pointer).is_some_and(|v| v.is_u64());
        let below = match l.lo {
            End::In(a) if integer => format!("{}", a as i64 - 1),
            End::In(a) => format!("{:e}", a - a.abs().max(1e-3) * 0.01),
            End::Ex(a) => format!("{a:e}"),
        };
        let above = match l.hi {
            End::In(b) if integer => format!("{}", b as i64 + 1),
            End::In(b) => format!("{:e}", b + b.abs().max(1e-3) * 0.01),
            End::Ex(b) => format!("{b:e}"),
        };
        for v in [below, above, "nan".to_string()] {
            if integer && v == "nan" {
                continue;
            }
            let set = format!("{}={v}", l.key);
            let err = parse(&[&set])
                .err()
                .unwrap_or_else(|| panic!("`{set}` was accepted"));
            assert!(
                err.contains(&format!("`{}`", l.key)),
                "`{set}`: the message does not name the key: {err}"
            );
            checked += 1;
        }
    }
    assert!(checked > 2 * LIMITS.len(), "only {checked} checks");
}

#[test]
fn derived_limits_refuse_absurd_runs() {
    // 3e12 steps.
    let e = parse(&["controller.tau_s=100.0", "cycles=1e6"]).expect_err("too many steps");
    assert!(e.contains("cycles") && e.contains("steps"), "{e}");
    // Less than one step.
    let e = parse(&["cycles=1e-9"]).expect_err("zero steps");
    assert!(e.contains("cycles"), "{e}");
    // An event after the run's end.
    let e = parse(&[
        "cycles=3",
        "events=[{ at_cycle = 100.0, damage = { kind = \"remove_arm\", arm = 1 } }]",
    ])
    .expect_err("late event");
    assert!(e.contains("events[0].at_cycle"), "{e}");
    // μ_c above the quadruped form's cap, though inside the table's (the swimmer form's) range.
    let q = builtin("quadruped").expect("built-in quadruped");
    let e = Scenario::parse(q, "quadruped", &["controller.mu_c=0.39".into()])
        .expect_err("above the quadruped form's cap");
    assert!(e.to_string().contains("controller.mu_c"), "{e}");
    // The examples are refused by name.
    for (set, key) in [
        ("swimmer.muscle.alpha_nm=-1", "swimmer.muscle.alpha_nm"),
        ("swimmer.muscle.delta_nms=1e308", "swimmer.muscle.delta_nms"),
        (
            "quadruped.solver_iterations=1000000000",
            "quadruped.solver_iterations",
        ),
        (
            "quadruped.solver_iterations=0",
            "quadruped.solver_iterations",
        ),
        (
            "quadruped.segment_mass_kg=1e-6",
            "quadruped.segment_mass_kg",
        ),
    ] {
        let e = parse(&[set]).expect_err(set);
        assert!(e.contains(key), "`{set}`: {e}");
    }
    let e = parse(&["swimmer.muscle.gamma=nan"]).expect_err("nan");
    assert!(e.contains("swimmer.muscle.gamma"), "{e}");
    // A damage schedule is capped: at the cap it parses, one more is refused.
    let events = |n: usize| {
        let one =
            "{ at_cycle = 1.0, damage = { kind = \"shorten_fin\", arm = 4, fraction = 0.5 } }";
        format!("events=[{}]", vec![one; n].join(", "))
    };
    let max = chaoslab::scenario::MAX_EVENTS;
    parse(&["cycles=3", &events(max)]).expect("the cap's worth of events");
    let e = parse(&["cycles=3", &events(max + 1)]).expect_err("too many events");
    assert!(
        e.contains("events") && e.contains(&format!("at most {max}")),
        "{e}"
    );
}

#[test]
fn readme_parameter_reference_is_the_table() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let (begin, end) = ("<!-- parameters:begin -->\n", "<!-- parameters:end -->");
    let start = readme.find(begin).expect("README: parameters:begin marker") + begin.len();
    let stop = readme.find(end).expect("README: parameters:end marker");
    assert_eq!(
        &readme[start..stop],
        parameter_reference(),
        "README's parameter reference is stale: regenerate it with `chaoslab scenarios --reference`"
    );
}

/// Issue 32: a key no body reads is refused, not ignored — the other paper robot's keys, and
/// either robot's on a robot file that runs as its file says; the robot's own keys act.
#[test]
fn keys_of_a_body_the_scenario_does_not_run_are_refused() {
    let parse_as = |name: &str, sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Scenario::parse(builtin(name).expect("built-in"), name, &sets).map_err(|e| e.to_string())
    };
    let e = parse_as("quadruped", &["swimmer.torso_mass_kg=5"]).expect_err("swimmer key");
    assert!(
        e.contains("swimmer.torso_mass_kg") && e.contains("runs the quadruped"),
        "{e}"
    );
    let e = parse_as("swimmer", &["quadruped.segment_mass_kg=2"]).expect_err("quadruped key");
    assert!(
        e.contains("quadruped.segment_mass_kg") && e.contains("runs the swimmer"),
        "{e}"
    );
    // Each robot's own keys act.
    let s = parse_as("swimmer", &["swimmer.torso_mass_kg=5"]).expect("its own key");
    assert_eq!(s.swimmer.torso_mass_kg, 5.0);
    let q = parse_as("quadruped", &["quadruped.segment_mass_kg=2"]).expect("its own key");
    assert_eq!(q.quadruped.segment_mass_kg, 2.0);
    // A value equal to the default changes nothing and is not refused.
    let default = chaoslab::sim::model::swimmer::SwimmerParams::default().torso_mass_kg;
    parse_as(
        "quadruped",
        &[&format!("swimmer.torso_mass_kg={default:?}")],
    )
    .expect("the default value");
    // A URDF robot runs as its file says: neither robot's keys reach it.
    let e = crate::open_repo_file_err(
        "assets/robots/snake.urdf",
        &["quadruped.segment_mass_kg=0.5"],
    );
    assert!(
        e.contains("quadruped.segment_mass_kg") && e.contains("change the file instead"),
        "{e}"
    );
}
