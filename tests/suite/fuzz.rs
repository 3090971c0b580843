//! The fuzz suite: mutated scenario files and `--set` lines are either refused with one message
//! or run, never a panic, a hang or a write outside the output folder (proptest, a fixed case
//! count and seed so a failure reproduces); so are mutated robot files and URDFs, their meshes
//! swapped for devices, FIFOs, folders, link loops and paths out of their folder; and a batch killed at random points, with its last
//! record torn in half as a kill inside a write would leave it, resumes to every run exactly once,
//! the same records as an uninterrupted batch.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use chaoslab::scenario::{builtin, Scenario};
use chaoslab::sim::limits::{End, LIMITS};
use chaoslab::World;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// A fixed-seed runner: the same cases on every machine.
fn runner(cases: u32) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]),
    )
}

/// Values a hostile user might put after `key=`.
fn hostile_value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:e}")),
        (-1e6f64..1e6).prop_map(|v| format!("{v}")),
        any::<i64>().prop_map(|v| v.to_string()),
        Just("18446744073709551616".to_string()),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("true".to_string()),
        Just("\"text\"".to_string()),
        Just("[1, 2]".to_string()),
        Just("{ a = 1 }".to_string()),
        Just("".to_string()),
        "[ -~]{0,12}",
    ]
}

/// A key: a real one, a real one with a typo'd or extra part, or noise.
fn hostile_key() -> impl Strategy<Value = String> {
    let keys: Vec<&'static str> = LIMITS.iter().map(|l| l.key).collect();
    prop_oneof![
        proptest::sample::select(keys.clone()).prop_map(str::to_string),
        proptest::sample::select(keys).prop_map(|k| format!("{k}.x")),
        "[a-z_.]{1,20}",
        Just("events".to_string()),
        Just("robot".to_string()),
        Just("name".to_string()),
    ]
}

#[test]
fn hostile_set_lines_are_refused_or_run_never_a_panic() {
    let text = builtin("swimmer").expect("built-in");
    let in_range = (proptest::sample::select(LIMITS.to_vec()), 0.0f64..1.0).prop_map(|(l, u)| {
        let (End::In(lo) | End::Ex(lo), End::In(hi) | End::Ex(hi)) = (l.lo, l.hi);
        let hi = hi.min(lo.abs().max(1.0) * 1e3);
        let v = lo + u * (hi - lo);
        let integer = ["iterations", "substeps", "samples_per_face", "seed"]
            .iter()
            .any(|k| l.key.ends_with(k));
        let v = if integer {
            format!("{}", v.round().max(lo) as u64)
        } else {
            format!("{v:?}")
        };
        (l.key.to_string(), v)
    });
    let pair = prop_oneof![(hostile_key(), hostile_value()), in_range];
    let strategy = proptest::collection::vec(pair, 1..4);
    let accepted = std::cell::Cell::new(0usize);
    let result = runner(512).run(&strategy, |sets| {
        let sets: Vec<String> = sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        if let Ok(mut s) = Scenario::parse(text, "swimmer", &sets) {
            accepted.set(accepted.get() + 1);
            // Accepted: it must build and step (a blow-up is a named error, not a panic).
            s.cycles = s.cycles.min(1.0);
            let mut world = World::new(&s);
            for _ in 0..50 {
                if world.step().is_err() {
                    break;
                }
            }
        }
        Ok(())
    });
    result.expect("no panic");
    // Both paths were exercised.
    assert!(
        (20..500).contains(&accepted.get()),
        "{} of 512 accepted",
        accepted.get()
    );
}

/// One mutation of a scenario file's text.
#[derive(Debug, Clone)]
enum Edit {
    Delete(usize),
    Insert(usize, char),
    DuplicateLine(usize),
    ReplaceNumber(usize, String),
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut t: Vec<char> = text.chars().collect();
    for e in edits {
        match e {
            Edit::Delete(i) if !t.is_empty() => {
                let i = i % t.len();
                t.remove(i);
            }
            Edit::Insert(i, c) => {
                let i = i % (t.len() + 1);
                t.insert(i, *c);
            }
            Edit::DuplicateLine(i) => {
                let s: String = t.iter().collect();
                let lines: Vec<&str> = s.lines().collect();
                if !lines.is_empty() {
                    let k = i % lines.len();
                    let mut out: Vec<&str> = lines[..=k].to_vec();
                    out.push(lines[k]);
                    out.extend_from_slice(&lines[k + 1..]);
                    t = out.join("\n").chars().collect();
                }
            }
            Edit::ReplaceNumber(i, v) => {
                let s: String = t.iter().collect();
                let starts: Vec<usize> = s
                    .char_indices()
                    .filter(|(j, c)| {
                        c.is_ascii_digit()
                            && (*j == 0 || !s[..*j].ends_with(|p: char| p.is_ascii_alphanumeric()))
                    })
                    .map(|(j, _)| j)
                    .collect();
                if !starts.is_empty() {
                    let a = starts[i % starts.len()];
                    let b = s[a..]
                        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-'))
                        .map_or(s.len(), |n| a + n);
                    t = format!("{}{v}{}", &s[..a], &s[b..]).chars().collect();
                }
            }
            _ => {}
        }
    }
    t.into_iter().collect()
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(Edit::Delete),
        (
            any::<usize>(),
            proptest::sample::select(vec![
                '=', '[', ']', '"', '.', '\n', '#', 'x', '0', '-', '{', ','
            ])
        )
            .prop_map(|(i, c)| Edit::Insert(i, c)),
        any::<usize>().prop_map(Edit::DuplicateLine),
        (any::<usize>(), hostile_value()).prop_map(|(i, v)| Edit::ReplaceNumber(i, v)),
    ]
}

/// A file with every section of the swimmer's scenario, so that mutations reach every table
/// (`[quadruped]` keys on a swimmer are refused whenever they differ from the defaults: such a
/// key would be ignored).
const FULL: &str = r#"name = "fuzzed"
description = "every section"
robot = "swimmer"
seed = 4
cycles = 2000

[controller]
mu_c = 0.35
tau_e_cycles = 5.0
mu_threshold = 0.0001

[swimmer]
fin_length_m = 0.2
joint_limit_rad = 0.785
fin_damping_nms = 0.045
muscle = { alpha_nm = 1.076, beta_nm = 0.108, gamma = 20.0, delta_nms = 0.152, k_reflex = 0.1 }
hydro = { density_kg_m3 = 1000.0, drag_coefficient = 1.2, samples_per_face = 4 }

[[events]]
at_cycle = 0.5
damage = { kind = "shorten_fin", arm = 4, fraction = 0.1 }
"#;

#[test]
fn mutated_scenario_files_are_refused_or_run_never_a_panic() {
    Scenario::parse(FULL, "fuzzed.toml", &[]).expect("the unmutated file is valid");
    let strategy = proptest::collection::vec(edit(), 1..5);
    let accepted = std::cell::Cell::new(0usize);
    runner(512)
        .run(&strategy, |edits| {
            let text = apply(FULL, &edits);
            if let Ok(mut s) = Scenario::parse(&text, "fuzzed.toml", &[]) {
                accepted.set(accepted.get() + 1);
                s.cycles = s.cycles.min(1.0);
                s.events.retain(|e| e.at_cycle <= s.cycles);
                let mut world = World::new(&s);
                for _ in 0..50 {
                    if world.step().is_err() {
                        break;
                    }
                }
            }
            Ok(())
        })
        .expect("no panic");
    // The generator's own check, not a claim: some mutations must still run (the run path is
    // fuzzed too) and most must be refused (≈ 4 % run with this seed since `[quadruped]` keys
    // left the swimmer's file; 20 was the floor before, with 19 now).
    assert!(
        (10..500).contains(&accepted.get()),
        "{} of 512 accepted",
        accepted.get()
    );
}

/// Runs the binary with a wall-clock bound; None if it had to be killed (a hang).
fn run_bounded(cwd: &Path, args: &[&str], limit: Duration) -> Option<Output> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_chaoslab"))
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn chaoslab");
    let started = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return Some(child.wait_with_output().expect("output"));
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.flatten()
                .map(|e| e.file_name().to_string_lossy().to_string())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn the_binary_on_mutated_files_exits_0_or_1_in_bounded_time_and_writes_only_under_out() {
    let root = tempfile::tempdir().expect("tempdir");
    let cwd = root.path().join("a").join("cwd");
    std::fs::create_dir_all(&cwd).expect("mkdir");
    let file = cwd.join("fuzzed.toml");
    let strategy = proptest::collection::vec(edit(), 1..4).prop_map(|e| apply(FULL, &e));
    runner(24)
        .run(&strategy, |text| {
            std::fs::write(&file, &text).expect("write");
            let o = run_bounded(
                &cwd,
                &["run", "fuzzed.toml", "--cycles", "0.5", "--quiet"],
                Duration::from_secs(60),
            );
            let o = o.ok_or_else(|| TestCaseError::fail(format!("hang on:\n{text}")))?;
            let e = String::from_utf8_lossy(&o.stderr);
            let code = o.status.code();
            prop_assert!(
                code == Some(0) || code == Some(1),
                "exit {code:?} on:\n{text}\n{e}"
            );
            prop_assert!(!e.contains("panicked"), "panic on:\n{text}\n{e}");
            if code == Some(1) {
                prop_assert!(
                    e.trim().lines().count() >= 1 && e.starts_with("error:"),
                    "{e}"
                );
            }
            // Nothing outside cwd/out (and the file itself).
            prop_assert_eq!(entries(root.path()), vec!["a".to_string()]);
            prop_assert_eq!(entries(&root.path().join("a")), vec!["cwd".to_string()]);
            for name in entries(&cwd) {
                prop_assert!(name == "fuzzed.toml" || name == "out", "wrote `{}`", name);
            }
            for name in entries(&cwd.join("out")) {
                prop_assert!(!name.starts_with('.'), "out/{} is hidden", name);
            }
            Ok(())
        })
        .expect("clean exits only");
    // The names that tried to escape `out/` (issue 14), each: the run succeeds, inside `out/`.
    for (name, folder) in [
        ("/elsewhere/x", "_elsewhere_x-seed4"),
        ("../../x", "_._.._x-seed4"),
        ("..", "scenario-seed4"),
        ("a/../../b", "a_.._.._b-seed4"),
        ("", "scenario-seed4"),
    ] {
        let text = FULL.replace("name = \"fuzzed\"", &format!("name = \"{name}\""));
        std::fs::write(&file, &text).expect("write");
        let o = run_bounded(
            &cwd,
            &["run", "fuzzed.toml", "--cycles", "0.5", "--quiet"],
            Duration::from_secs(120),
        )
        .expect("no hang");
        assert!(
            o.status.success(),
            "name `{name}`: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            cwd.join("out").join(folder).join("summary.json").exists(),
            "name `{name}`: {:?}",
            entries(&cwd.join("out"))
        );
        assert_eq!(entries(root.path()), vec!["a".to_string()], "name `{name}`");
    }
}

/// (condition, seed, digest) of every record in `runs.jsonl`, sorted.
fn records(dir: &Path) -> Vec<(String, u64, String)> {
    let text = std::fs::read_to_string(dir.join("runs.jsonl")).unwrap_or_default();
    let mut v: Vec<(String, u64, String)> = text
        .lines()
        .map(|l| {
            let r: serde_json::Value = serde_json::from_str(l).expect("complete record");
            (
                r["condition"].as_str().expect("condition").to_string(),
                r["summary"]["seed"].as_u64().expect("seed"),
                r["summary"]["digest"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Complete lines in `runs.jsonl` (a torn last line not counted).
fn records_lenient(dir: &Path) -> usize {
    let text = std::fs::read_to_string(dir.join("runs.jsonl")).unwrap_or_default();
    text.lines()
        .filter(|l| serde_json::from_str::<serde_json::Value>(l).is_ok())
        .count()
}

#[test]
fn a_batch_killed_at_random_points_resumes_to_every_run_exactly_once() {
    let root = tempfile::tempdir().expect("tempdir");
    let args = |out: &Path| -> Vec<String> {
        [
            "experiment",
            "table1",
            "--runs",
            "4",
            "--cycles",
            "12",
            "--jobs",
            "1",
            "--quiet",
            "--no-figures",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([out.display().to_string()])
        .collect()
    };
    let whole = root.path().join("whole");
    let a = args(&whole);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let o = run_bounded(root.path(), &a, Duration::from_secs(300)).expect("no hang");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let want = records(&whole);
    assert_eq!(want.len(), 12, "three conditions × four seeds");

    let killed = root.path().join("killed");
    let a = args(&killed);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    // Kill points from a fixed-seed generator, spread over the batch's run time.
    let mut rng = <rand_chacha::ChaCha8Rng as rand_core::SeedableRng>::seed_from_u64(3);
    let mut counts = Vec::new();
    for round in 0..4u64 {
        // Kill once the batch has written k more records (k = 1–3), a random 0–150 ms later:
        // inside a run, or inside a write, whatever the machine's speed.
        let before = records_lenient(&killed);
        let k = 1 + rand_core::RngCore::next_u64(&mut rng) % 3;
        let extra = Duration::from_millis(rand_core::RngCore::next_u64(&mut rng) % 150);
        let mut child = Command::new(env!("CARGO_BIN_EXE_chaoslab"))
            .args(&a)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn");
        let started = Instant::now();
        while records_lenient(&killed) < (before + k as usize).min(11)
            && child.try_wait().expect("wait").is_none()
            && started.elapsed() < Duration::from_secs(120)
        {
            std::thread::sleep(Duration::from_millis(5));
        }
        std::thread::sleep(extra);
        let _ = child.kill();
        let _ = child.wait();
        counts.push(records_lenient(&killed));
        // Every other round, tear the last record in half, as a kill inside its write would.
        let jsonl = killed.join("runs.jsonl");
        if round % 2 == 1 {
            if let Ok(text) = std::fs::read_to_string(&jsonl) {
                if let Some(last) = text.trim_end().lines().last() {
                    let keep = text.trim_end().len() - last.len() / 2;
                    std::fs::write(&jsonl, &text[..keep]).expect("tear");
                }
            }
        }
    }
    // The kills landed inside the batch, not only before or after it.
    assert!(
        counts.iter().any(|&n| n > 0 && n < 12),
        "records after each kill: {counts:?}"
    );
    let o = run_bounded(root.path(), &a, Duration::from_secs(300)).expect("no hang");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        records(&killed),
        want,
        "every run exactly once, as in the uninterrupted batch"
    );
}

/// Structure-aware edits of a robot file or URDF: the text edits above, and a mesh's or file's
/// name swapped for a hostile one (a device, a FIFO, a folder, a symbolic-link loop, a path out
/// of the robot's folders, a missing file).
#[derive(Debug, Clone)]
enum RobotEdit {
    Text(Edit),
    Mesh(usize, usize),
}

/// The names a hostile file might give a mesh (relative ones resolve in the fuzz folder).
const HOSTILE_MESHES: [&str; 8] = [
    "/dev/zero",
    "/dev/urandom",
    "fifo.stl",
    "meshes",
    "loop.stl",
    "package://../../../../../../etc/passwd",
    "file:///etc/hostname",
    "missing.stl",
];

fn robot_edit() -> impl Strategy<Value = RobotEdit> {
    prop_oneof![
        3 => edit().prop_map(RobotEdit::Text),
        1 => (any::<usize>(), 0..HOSTILE_MESHES.len()).prop_map(|(i, m)| RobotEdit::Mesh(i, m)),
    ]
}

fn apply_robot(text: &str, edits: &[RobotEdit]) -> String {
    let mut t = text.to_string();
    for e in edits {
        match e {
            RobotEdit::Text(e) => t = apply(&t, std::slice::from_ref(e)),
            RobotEdit::Mesh(i, m) => {
                let at: Vec<usize> = t
                    .match_indices("filename=\"")
                    .map(|(k, _)| k + 10)
                    .collect();
                if let Some(&a) = at.get(i % at.len().max(1)) {
                    let b = t[a..].find('"').map_or(t.len(), |n| a + n);
                    t = format!("{}{}{}", &t[..a], HOSTILE_MESHES[*m], &t[b..]);
                }
            }
        }
    }
    t
}

/// Issue 32: mutated robot files and URDFs (the shipped ones, meshes included, in a folder
/// with a FIFO and a symbolic-link loop beside them) are refused with one message or load and
/// step, never a panic or a hang (each case has 30 s), read through the command line's file
/// rule (`files::Access`).
#[test]
fn mutated_robot_files_and_urdfs_are_refused_or_load_never_a_panic_or_hang() {
    let dir = tempfile::tempdir().expect("tempdir");
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/robots");
    let robots = dir.path().join("robots");
    std::fs::create_dir_all(robots.join("meshes")).expect("mkdir");
    for f in ["hexapod_foot.obj", "hexapod_head.dae", "hexapod_torso.stl"] {
        std::fs::copy(repo.join("meshes").join(f), robots.join("meshes").join(f)).expect("copy");
    }
    let fifo = std::process::Command::new("mkfifo")
        .arg(robots.join("fifo.stl"))
        .status()
        .is_ok_and(|s| s.success());
    assert!(fifo, "mkfifo (coreutils) makes the FIFO case");
    #[cfg(unix)]
    std::os::unix::fs::symlink("loop.stl", robots.join("loop.stl")).expect("symlink loop");
    for name in [
        "hexapod.urdf",
        "snake.urdf",
        "swimmer-3.toml",
        "quadruped.toml",
    ] {
        let text = std::fs::read_to_string(repo.join(name)).expect("readable");
        let path = robots.join(name);
        let strategy = proptest::collection::vec(robot_edit(), 1..4);
        let loaded = std::cell::Cell::new(0usize);
        runner(48)
            .run(&strategy, |edits| {
                let t = apply_robot(&text, &edits);
                let (tx, rx) = std::sync::mpsc::channel();
                let (t2, p2) = (t.clone(), path.clone());
                std::thread::spawn(move || {
                    let access = chaoslab::files::Access::for_file(&p2);
                    let read = |p: &Path| access.read(p);
                    let r = std::panic::catch_unwind(|| {
                        let loaded = chaoslab::lab::scenario_from_text(&t2, &p2, &[], &read);
                        loaded.map(|o| {
                            let mut w = World::new(&o.scenario);
                            for _ in 0..20 {
                                if w.step().is_err() {
                                    break;
                                }
                            }
                        })
                    });
                    let _ = tx.send(r.map(|r| r.map_err(|e| e.to_string())));
                });
                match rx.recv_timeout(Duration::from_secs(30)) {
                    Err(_) => Err(TestCaseError::fail(format!("{name}: a hang on {edits:?}"))),
                    Ok(Err(_)) => Err(TestCaseError::fail(format!("{name}: a panic on {edits:?}"))),
                    Ok(Ok(Ok(()))) => {
                        loaded.set(loaded.get() + 1);
                        Ok(())
                    }
                    Ok(Ok(Err(e))) => {
                        prop_assert!(!e.trim().is_empty() && e.lines().count() <= 3, "{e}");
                        prop_assert!(
                            !e.contains("root:x:0:0"),
                            "a refused file's text was quoted: {e}"
                        );
                        Ok(())
                    }
                }
            })
            .expect("refused or loaded, never a panic or a hang");
        // The generator's own check: some mutations still load (the load path is fuzzed too).
        assert!(loaded.get() > 0, "{name}: no mutation loaded");
    }
}
