//! The `chaoslab` binary: headless runs write their files; bad input exits ≠ 0 with one message
//! naming the file, the field and the allowed range, never a panic; a blow-up stops the run,
//! names the variable and the time, and keeps the CSV written so far.

use std::path::Path;
use std::process::{Command, Output};

fn chaoslab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_chaoslab"))
        .args(args)
        // A test run inside a job array must not make each command one task of it.
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .expect("run chaoslab")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write scenario");
    p.display().to_string()
}

fn assert_clean_error(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert!(!o.status.success(), "expected failure, stderr: {e}");
    assert!(!e.contains("panicked"), "panic: {e}");
    for n in needles {
        assert!(e.contains(n), "`{n}` missing from: {e}");
    }
}

#[test]
fn run_writes_series_and_summary() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    let o = chaoslab(&[
        "run",
        "swimmer",
        "--seed",
        "3",
        "--cycles",
        "10",
        "--quiet",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    for key in [
        "seed",
        "cycles",
        "settled_cycle",
        "mean_speed_last100",
        "displacement_m",
        "digest",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(summary["seed"], 3);
    // 10 cycles of 6.504 s in 0.0025 s steps are 26 016 steps: recorded as 10, not
    // 10.000000000000002.
    assert_eq!(summary["steps"], 26_016);
    assert_eq!(summary["cycles"].as_f64(), Some(10.0), "{summary}");
    let csv = std::fs::read_to_string(out.join("series.csv")).expect("csv");
    let header = csv.lines().next().expect("header");
    for col in [
        "time_s",
        "cycle",
        "E",
        "E_d",
        "mu",
        "eta",
        "theta_1",
        "sensor_1l",
        "sensor_4r",
        "A_1l",
        "B_4r",
        "com_x",
        "com_y",
        "heading",
    ] {
        assert!(header.split(',').any(|c| c == col), "csv lacks {col}");
    }
    // 10 cycles × 6.5 s × 2 Hz ≈ 130 rows plus the initial one.
    let rows = csv.lines().count() - 1;
    assert!((128..=134).contains(&rows), "{rows} rows");
}

#[test]
fn bad_input_is_named_not_panicked() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let unknown = write(
        d,
        "unknown.toml",
        "robot = \"swimmer\"\n[controller]\nmu_cc = 0.3\n",
    );
    assert_clean_error(
        &chaoslab(&["run", &unknown, "--cycles", "1"]),
        &["unknown.toml", "controller", "mu_cc", "mu_c"],
    );
    let wrong_type = write(d, "wrong.toml", "[controller]\ntau_s = \"fast\"\n");
    assert_clean_error(
        &chaoslab(&["run", &wrong_type, "--cycles", "1"]),
        &["wrong.toml", "controller.tau_s", "f64"],
    );
    // Empty and foreign files are refused by their content, whatever their extension (an
    // empty file was the default scenario); a non-finite number is called that, not NaN.
    for (name, text, needle) in [
        ("empty.urdf", "", "the file is empty"),
        ("comment.toml", "# nothing\n\n", "the file is empty"),
        (
            "model.urdf",
            "<?xml version=\"1.0\"?>\n<sdf version=\"1.6\"><model name=\"m\"/></sdf>\n",
            "root is <sdf>",
        ),
    ] {
        let p = write(d, name, text);
        assert_clean_error(&chaoslab(&["run", &p, "--cycles", "1"]), &[name, needle]);
    }
    assert_clean_error(
        &chaoslab(&["run", "swimmer", "--cycles", "inf"]),
        &["cycles", "not a finite number"],
    );
    // A robot_file path over a built-in scenario would be read by no one: refused.
    assert_clean_error(
        &chaoslab(&[
            "run",
            "swimmer",
            "--cycles",
            "1",
            "--set",
            "robot_file=\"x.toml\"",
        ]),
        &["robot_file", "x.toml", "built-in scenario `swimmer`"],
    );
    let negative = write(d, "neg.toml", "[controller]\ntau_e_cycles = -5\n");
    assert_clean_error(
        &chaoslab(&["run", &negative, "--cycles", "1"]),
        &["neg.toml", "controller.tau_e_cycles", "-5", "0.01 ≤ value"],
    );
    let mu_c = chaoslab(&[
        "run",
        "swimmer",
        "--cycles",
        "1",
        "--set",
        "controller.mu_c=0.45",
    ]);
    // μ_c's cap is the form's own cycle-death point: 0.403 for the swimmer, 0.356 for the
    // quadruped.
    assert_clean_error(&mu_c, &["swimmer", "controller.mu_c", "0.45", "0.403"]);
    let mu_c_quad = chaoslab(&[
        "run",
        "quadruped",
        "--cycles",
        "1",
        "--set",
        "controller.mu_c=0.38",
    ]);
    assert_clean_error(
        &mu_c_quad,
        &["quadruped", "controller.mu_c", "0.38", "0.356"],
    );
    let missing = d.join("nope.toml").display().to_string();
    assert_clean_error(&chaoslab(&["run", &missing]), &["nope.toml", "cannot read"]);
    assert_clean_error(
        &chaoslab(&["run", "no-such-scenario"]),
        &["no-such-scenario", "swimmer-damaged-fin"],
    );
    let bad_arm = write(
        d,
        "arm.toml",
        "[[events]]\nat_cycle = 0\ndamage = { kind = \"remove_arm\", arm = 7 }\n",
    );
    assert_clean_error(
        &chaoslab(&["run", &bad_arm, "--cycles", "1"]),
        &["arm.toml", "events[0].damage.arm", "1–4"],
    );
    let syntax = write(d, "syntax.toml", "[controller\n");
    assert_clean_error(&chaoslab(&["run", &syntax]), &["syntax.toml", "TOML"]);
    #[cfg(feature = "gui")]
    {
        assert_clean_error(
            &chaoslab(&["lab", "swimmer", "--speed", "0"]),
            &["speed `0`", "0.01–1000", "max"],
        );
        assert_clean_error(
            &chaoslab(&["lab", "no-such-scenario"]),
            &["no-such-scenario", "built-in scenarios"],
        );
        assert_clean_error(
            &chaoslab(&[
                "snapshot",
                "swimmer",
                "--overlay",
                "sparks",
                "--out",
                "x.png",
            ]),
            &["sparks", "trail"],
        );
    }
}

#[test]
fn blow_up_stops_names_variable_and_keeps_csv() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("blow");
    // A muscle damper of 120 Nms/rad (in range: 100× the quadruped's) is far too stiff for the
    // explicit muscle step on the swimmer's light arms at dt = 2.5 ms (the default implicit
    // muscles take it).
    let o = chaoslab(&[
        "run",
        "swimmer",
        "--cycles",
        "50",
        "--quiet",
        "--csv-hz",
        "400",
        "--set",
        "swimmer.muscle.delta_nms=120",
        "--set",
        "engine.implicit_muscles=false",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert_clean_error(&o, &["blow-up", "t = ", "series.csv"]);
    let e = stderr(&o);
    assert!(
        e.contains("x[unit") || e.contains("y[unit") || e.contains("joint[unit"),
        "names the variable: {e}"
    );
    let csv = std::fs::read_to_string(out.join("series.csv")).expect("csv kept");
    assert!(csv.lines().count() >= 2, "header and rows kept");
    let summary = std::fs::read_to_string(out.join("summary.json")).expect("summary kept");
    assert!(summary.contains("blow-up"));
}

#[test]
fn bench_prints_one_line_per_robot() {
    // Every robot's line, in the form the side-by-side scripts read: the two built-in robots by
    // default, a URDF robot by its file's stem.
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/robots/snake.urdf");
    for (args, names) in [
        (vec![], vec!["swimmer", "quadruped"]),
        (vec!["--robot", urdf], vec!["snake"]),
    ] {
        let mut all = vec!["bench", "--steps", "2000", "--repeats", "1"];
        all.extend(args);
        let o = chaoslab(&all);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = String::from_utf8_lossy(&o.stdout);
        let lines: Vec<&str> = text.lines().filter(|l| l.contains("steps_per_s")).collect();
        assert_eq!(lines.len(), names.len(), "{text}");
        for (line, name) in lines.iter().zip(&names) {
            let f: Vec<&str> = line.split_whitespace().collect();
            assert_eq!(f.len(), 5, "{line}");
            assert_eq!(f[0], *name, "{line}");
            assert_eq!(f[1], "steps_per_s");
            assert!(f[2].parse::<f64>().expect("number") > 0.0, "{line}");
            assert_eq!(f[3], "physics_share");
            let share: f64 = f[4].parse().expect("number");
            // Physics is part of a step, never all of it (the controller and muscles run too).
            assert!(share > 0.0 && share < 1.0, "{line}");
        }
    }
}

#[test]
fn experiment_fig15_resumes_without_repeating_runs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("fig15");
    let out_s = out.to_str().expect("utf8");
    let args = [
        "experiment",
        "fig15",
        "--runs",
        "1",
        "--cycles",
        "3",
        "--jobs",
        "2",
        "--out",
        out_s,
    ];
    let o = chaoslab(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines = |p: &Path| {
        std::fs::read_to_string(p)
            .expect("runs.jsonl")
            .lines()
            .count()
    };
    assert_eq!(lines(&out.join("runs.jsonl")), 4, "one run per condition");
    let report = std::fs::read_to_string(out.join("report.md")).expect("report");
    for c in [
        "sam_off_learning_off",
        "sam_off_learning_on",
        "sam_on_learning_off",
        "sam_on_learning_on",
    ] {
        assert!(report.contains(c), "{c} missing");
    }
    // The traces re-simulate seed 1 of each condition: the same runs as the records.
    assert!(!stderr(&o).contains("re-simulated"), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("shorter than the 100 cycles"),
        "{}",
        stderr(&o)
    );
    // Figures: sorted hold times, one speed trace per condition, a phase trace per condition.
    let mut figs = vec!["hold_times.png".to_string(), "speed.png".to_string()];
    figs.extend(
        ["sam_off_learning_off", "sam_on_learning_on"]
            .iter()
            .map(|c| format!("phase_{c}.png")),
    );
    for f in &figs {
        assert_eq!(png_size(&out.join(f)), (960, 540), "{f}");
        std::fs::remove_file(out.join(f)).expect("remove");
    }
    // A second call finds every run done: nothing is repeated; `--no-figures` draws none.
    let mut again = args.to_vec();
    again.push("--no-figures");
    let o = chaoslab(&again);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(lines(&out.join("runs.jsonl")), 4);
    assert!(figs.iter().all(|f| !out.join(f).exists()));
    // The batch runs are the same runs as `chaoslab run`: same digest.
    let single = dir.path().join("single");
    let o = chaoslab(&[
        "run",
        "quadruped",
        "--seed",
        "1",
        "--cycles",
        "3",
        "--quiet",
        "--set",
        "controller.sam=false",
        "--set",
        "controller.learning=false",
        "--out",
        single.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(single.join("summary.json")).expect("summary"),
    )
    .expect("json");
    let jsonl = std::fs::read_to_string(out.join("runs.jsonl")).expect("runs");
    let rec = jsonl
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).expect("json line"))
        .find(|r| r["condition"] == "sam_off_learning_off")
        .expect("condition present");
    assert_eq!(rec["summary"]["digest"], summary["digest"]);
}

/// Width and height of a PNG file.
pub fn png_size(path: &Path) -> (u32, u32) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("a PNG");
    let info = reader.info();
    (info.width, info.height)
}

#[test]
fn probe_measures_each_condition_and_seed_and_converge_refuses_bad_settings() {
    let o = chaoslab(&[
        "probe",
        "--seeds",
        "3,4",
        "--cycles",
        "110",
        "--jobs",
        "2",
        "--setting",
        "low:controller.mu_fixed=0.30",
        "--setting",
        "high:controller.mu_fixed=0.39",
    ]);
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("| low") || l.starts_with("| high"))
        .collect();
    assert_eq!(rows.len(), 4, "{out}");
    // Every row carries the SAM gains of the four arms and two locking indices in [0, 1].
    for r in &rows {
        let cells: Vec<&str> = r.split('|').map(str::trim).collect();
        let lock: Vec<f64> = cells[10]
            .split(", ")
            .map(|v| v.parse().expect("number"))
            .collect();
        assert!(lock.iter().all(|v| (0.0..=1.0).contains(v)), "{r}");
        assert_eq!(cells[7].split(", ").count(), 4, "{r}");
    }
    // μ_fixed above the swimmer form's cycle death is refused by name.
    assert_clean_error(
        &chaoslab(&["probe", "--setting", "dead:controller.mu_fixed=0.41"]),
        &["dead", "controller.mu_fixed", "0.403"],
    );
    assert_clean_error(
        &chaoslab(&["converge", "--prescribed-only", "--setting", "no-colon"]),
        &["no-colon", "label:key=value"],
    );
    // The damaged condition's timing and size are refused without a damaged condition, and
    // where they leave it unmeasured or undamaged.
    let refused: [(&[&str], &[&str]); 4] = [
        (
            &["--damage-at-cycle", "50"],
            &["--damage-at-cycle", "--damaged-only"],
        ),
        (
            &["--damaged-only", "--damage-at-cycle", "250"],
            &["--damage-at-cycle 250", "0 ≤ cycle ≤ 200"],
        ),
        (
            &["--damage-fraction", "0.2"],
            &["--damage-fraction", "--damaged"],
        ),
        (
            &["--damaged", "--damage-fraction", "1"],
            &["--damage-fraction 1", "0 < fraction < 1"],
        ),
    ];
    for (extra, names) in refused {
        let mut a = vec!["probe", "--cycles", "300", "--setting", "d:"];
        a.extend_from_slice(extra);
        assert_clean_error(&chaoslab(&a), names);
    }
    assert_clean_error(
        &chaoslab(&[
            "converge",
            "--prescribed-only",
            "--setting",
            "x:physics_substeps=0",
        ]),
        &["engine.physics_substeps", "1 ≤ value ≤ 64"],
    );
    // A removed hand-built engine's key in a setting is refused, saying what to use instead.
    assert_clean_error(
        &chaoslab(&[
            "converge",
            "--quadruped",
            "--prescribed-only",
            "--setting",
            "r2:quadruped.reduced_substeps=2",
        ]),
        &[
            "r2",
            "quadruped.reduced_substeps",
            "engine.physics_substeps",
        ],
    );
    // `--robot` takes the keys in the forms every mode names (`controller.…`, `engine.…`):
    // their values are checked, not their names refused as unknown.
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/robots/snake.urdf");
    for (setting, named) in [
        ("k:controller.update_every_steps=17", "1 ≤ k ≤ 16"),
        ("s:engine.physics_substeps=0", "engine.physics_substeps"),
    ] {
        let o = chaoslab(&["converge", "--robot", urdf, "--setting", setting]);
        assert_clean_error(&o, &[named]);
        assert!(
            !stderr(&o).contains("unknown key"),
            "{setting}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn experiment_resume_sets_a_cut_record_aside_and_redoes_its_run() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("cut");
    let run = || {
        chaoslab(&[
            "experiment",
            "table1",
            "--runs",
            "2",
            "--cycles",
            "2",
            "--quiet",
            "--no-figures",
            "--out",
            out.to_str().expect("utf8"),
        ])
    };
    let o = run();
    assert!(o.status.success(), "{}", stderr(&o));
    // Two cycles are shorter than the classifier's window: said on stderr and in the report.
    assert!(
        stderr(&o).contains("shorter than the 100 cycles"),
        "{}",
        stderr(&o)
    );
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    assert!(
        report.starts_with("# Experiment table1\n\n**warning: runs of 2 cycles"),
        "{report}"
    );
    let jsonl = out.join("runs.jsonl");
    let csv_first = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
    let whole = std::fs::read_to_string(&jsonl).expect("runs.jsonl");
    let lines: Vec<&str> = whole.lines().collect();
    assert_eq!(lines.len(), 6, "three conditions × two seeds");
    // A kill in the middle of writing the last record: half of it, no newline.
    let last = lines[5];
    let cut = format!("{}\n{}", lines[..5].join("\n"), &last[..last.len() / 2]);
    std::fs::write(&jsonl, &cut).expect("write");
    let o = run();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("cut off"), "{}", stderr(&o));
    let partial = std::fs::read_to_string(out.join("runs.jsonl.partial")).expect("kept aside");
    assert_eq!(partial.trim_end(), &last[..last.len() / 2]);
    // Every run exactly once, the redone one complete and equal to the original.
    let again = std::fs::read_to_string(&jsonl).expect("runs.jsonl");
    let mut keys: Vec<(String, u64)> = again
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("complete record");
            (
                v["condition"].as_str().expect("condition").to_string(),
                v["summary"]["seed"].as_u64().expect("seed"),
            )
        })
        .collect();
    assert!(again.ends_with('\n'));
    keys.sort();
    let n = keys.len();
    keys.dedup();
    assert_eq!((n, keys.len()), (6, 6), "{again}");
    assert!(
        again.lines().any(|l| l == last),
        "the redone run is bit for bit the cut one"
    );
    // Records read back keep every digit (serde_json's float_roundtrip), so the CSV rewritten
    // from them is the first one.
    let csv_again = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
    assert_eq!(csv_again, csv_first);
}

#[test]
fn experiment_folder_refuses_other_settings_and_a_second_writer() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("one");
    let run = |cycles: &str| {
        chaoslab(&[
            "experiment",
            "table1",
            "--runs",
            "1",
            "--cycles",
            cycles,
            "--quiet",
            "--no-figures",
            "--out",
            out.to_str().expect("utf8"),
        ])
    };
    let o = run("2");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("manifest.json").exists());
    assert!(
        !out.join(".lock").exists(),
        "the lock is gone after the run"
    );
    // A resume with other settings is refused, the difference named.
    assert_clean_error(&run("3"), &["--cycles 2", "asked: 3", "another --out"]);
    // A live process holding the folder's lock (this test's own) refuses a second writer.
    let lock = out.join(".lock");
    std::fs::write(&lock, format!("{}\n", std::process::id())).expect("lock");
    assert_clean_error(&run("2"), &["another chaoslab", "is writing", ".lock"]);
    // A lock left by a process that is gone is taken over.
    std::fs::write(&lock, "4000000000\n").expect("stale lock");
    let o = run("2");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("taking over"), "{}", stderr(&o));
    assert!(!lock.exists());
}

/// fig13's `--fastest-mps` is refused on another experiment and out of range, and recorded in
/// the folder's manifest: a resume with another value is refused, the difference named.
#[test]
fn experiment_fastest_mps_is_fig13s_and_kept_with_its_runs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("f13");
    let run = |which: &str, v: &str| {
        chaoslab(&[
            "experiment",
            which,
            "--runs",
            "1",
            "--cycles",
            "2",
            "--quiet",
            "--no-figures",
            "--fastest-mps",
            v,
            "--out",
            out.to_str().expect("utf8"),
        ])
    };
    assert_clean_error(
        &run("table1", "0.02"),
        &["--fastest-mps", "fig13", "table1"],
    );
    assert_clean_error(&run("fig13", "0"), &["--fastest-mps 0 ", "out of range"]);
    assert!(!out.exists(), "nothing written for a refused command");
    let o = run("fig13", "0.025");
    assert!(o.status.success(), "{}", stderr(&o));
    let manifest = std::fs::read_to_string(out.join("manifest.json")).expect("manifest");
    assert!(manifest.contains("--fastest-mps 0.025"), "{manifest}");
    let report = std::fs::read_to_string(out.join("report.md")).expect("report");
    assert!(
        report.contains("≥ 0.0125 m/s (half the fastest, 0.025 m/s)"),
        "{report}"
    );
    // Too short to damage: no run damaged, with the interval of 0 of 1 (not of 0 of 0).
    assert!(
        report.contains("| runs damaged | 0 of 1 (0–79 %) |"),
        "{report}"
    );
    assert_clean_error(
        &run("fig13", "0.03"),
        &["--fastest-mps 0.025", "--fastest-mps 0.03"],
    );
}

#[test]
fn the_issue_14_inputs_are_refused_by_name_or_accepted_as_they_should() {
    let dir = tempfile::tempdir().expect("tempdir");
    let deep = format!("{}b=1", "a.".repeat(60_000));
    let out = dir.path().join("never");
    let o_out = out.to_str().expect("utf8");
    for (args, needles) in [
        (
            vec!["run", "swimmer", "--cycles", "1", "--set", deep.as_str()],
            vec!["--set", "parts"],
        ),
        (
            vec![
                "experiment",
                "table1",
                "--runs",
                "18446744073709551615",
                "--cycles",
                "1",
            ],
            vec!["--runs"],
        ),
        (
            vec![
                "experiment",
                "table1",
                "--runs",
                "2",
                "--jobs",
                "100000",
                "--out",
                o_out,
            ],
            vec!["--jobs", "256"],
        ),
        (
            vec![
                "experiment",
                "table1",
                "--runs",
                "2",
                "--cycles",
                "1e-9",
                "--out",
                o_out,
            ],
            vec!["cycles", "steps"],
        ),
        (
            vec![
                "run",
                "swimmer",
                "--set",
                "controller.tau_s=1e9",
                "--cycles",
                "1",
            ],
            vec!["controller.tau_s"],
        ),
        (
            vec!["run", "swimmer", "--set", "swimmer.muscle.gamma=nan"],
            vec!["swimmer.muscle.gamma"],
        ),
    ] {
        let o = chaoslab(&args);
        assert_clean_error(&o, &needles);
        // 1 for our refusals, 2 for clap's (a flag's own range).
        assert!(
            matches!(o.status.code(), Some(1 | 2)),
            "{args:?}: {:?}",
            o.status
        );
    }
    assert!(!out.exists(), "a refused experiment wrote its folder");
    // Any u64 is a seed.
    let seeded = dir.path().join("seeded");
    let o = chaoslab(&[
        "run",
        "swimmer",
        "--seed",
        "18446744073709551615",
        "--cycles",
        "1",
        "--quiet",
        "--out",
        seeded.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = std::fs::read_to_string(seeded.join("summary.json")).expect("summary");
    assert!(summary.contains("18446744073709551615"), "{summary}");
}

/// Linux only: a killed run's staging folder is recognised as dead through `/proc`.
#[cfg(target_os = "linux")]
#[test]
fn a_killed_run_leaves_the_previous_files_untouched() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("r");
    let o_out = out.to_str().expect("utf8");
    let o = chaoslab(&["run", "swimmer", "--cycles", "2", "--quiet", "--out", o_out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (csv, summary) = (
        std::fs::read(out.join("series.csv")).expect("csv"),
        std::fs::read(out.join("summary.json")).expect("summary"),
    );
    let mut child = Command::new(env!("CARGO_BIN_EXE_chaoslab"))
        .args([
            "run", "swimmer", "--cycles", "5000", "--quiet", "--csv-hz", "400", "--out", o_out,
        ])
        .spawn()
        .expect("spawn");
    // Wait until it is writing (its staging folder exists), then kill it.
    let started = std::time::Instant::now();
    while !std::fs::read_dir(&out)
        .expect("out")
        .flatten()
        .any(|e| e.file_name().to_string_lossy().starts_with(".partial-"))
    {
        assert!(
            started.elapsed().as_secs() < 60,
            "no staging folder appeared"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().expect("kill");
    child.wait().expect("wait");
    assert_eq!(
        std::fs::read(out.join("series.csv")).expect("csv"),
        csv,
        "series replaced"
    );
    assert_eq!(
        std::fs::read(out.join("summary.json")).expect("summary"),
        summary,
        "summary replaced"
    );
    // The next run into the folder removes the dead run's staging and publishes its own.
    let o = chaoslab(&["run", "swimmer", "--cycles", "1", "--quiet", "--out", o_out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let names: Vec<String> = std::fs::read_dir(&out)
        .expect("out")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    assert!(
        !names.iter().any(|n| n.starts_with(".partial-")),
        "{names:?}"
    );
    assert_ne!(
        std::fs::read(out.join("summary.json")).expect("summary"),
        summary
    );
}

#[test]
fn a_urdf_runs_and_exports_from_the_command_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let hexapod = root.join("assets/robots/hexapod.urdf");
    let hexapod = hexapod.to_str().expect("utf8");
    // A run of a URDF robot: the ignored <transmission> is noted, the summary written.
    let out = dir.path().join("hexapod");
    let o = chaoslab(&[
        "run",
        hexapod,
        "--cycles",
        "1",
        "--quiet",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("ignored 1 <transmission>"),
        "{}",
        stderr(&o)
    );
    assert!(out.join("summary.json").exists());
    // Exported as a robot file, it loads back as the same robot (the same digest after a run).
    let toml = dir.path().join("hexapod.toml");
    let o = chaoslab(&["export", hexapod, "--out", toml.to_str().expect("utf8")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let again = dir.path().join("again");
    let o = chaoslab(&[
        "run",
        toml.to_str().expect("utf8"),
        "--cycles",
        "1",
        "--quiet",
        "--out",
        again.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let digest = |p: &Path| {
        let v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(p.join("summary.json")).expect("summary"),
        )
        .expect("json");
        v["digest"].as_str().expect("digest").to_string()
    };
    assert_eq!(
        digest(&out),
        digest(&again),
        "the exported robot file is the same robot"
    );
    // Bad input: a missing file and an unknown export format are named.
    let o = chaoslab(&["export", "nowhere.urdf"]);
    assert_clean_error(&o, &["nowhere.urdf", "cannot read"]);
    let o = chaoslab(&["export", "quadruped", "--to", "sdf"]);
    assert_clean_error(&o, &["sdf"]);
}

/// Issue 32's file-access rule, through the binary: a scenario may name files below its folder
/// and the folder above only, regular files only, and an error never quotes a file's lines.
#[test]
fn a_scenario_reads_only_the_files_the_rule_allows_and_quotes_none() {
    let dir = tempfile::tempdir().expect("tempdir");
    let deep = dir.path().join("a").join("b");
    std::fs::create_dir_all(&deep).expect("folders");
    let robot = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/robots/quadruped.toml"
    ))
    .expect("robot file");
    // Two folders up: outside.
    write(dir.path(), "far.toml", &robot);
    let scenario = |file: &str| format!("robot_file = \"{file}\"\ncycles = 1\n");
    let run = |name: &str, file: &str| {
        let s = write(&deep, name, &scenario(file));
        chaoslab(&[
            "run",
            &s,
            "--quiet",
            "--out",
            &dir.path().join("out").display().to_string(),
        ])
    };
    assert_clean_error(
        &run("s1.toml", "../../far.toml"),
        &["far.toml", "outside the folders"],
    );
    assert_clean_error(
        &run("s2.toml", "/dev/zero"),
        &["/dev/zero", "outside the folders"],
    );
    // One folder up is the ROS layout's and allowed: it runs.
    write(&dir.path().join("a"), "near.toml", &robot);
    let o = run("s3.toml", "../near.toml");
    assert!(o.status.success(), "{}", stderr(&o));
    // A folder and a FIFO beside the scenario are refused, not read (a FIFO would block).
    std::fs::create_dir_all(deep.join("dir.toml")).expect("folder");
    assert_clean_error(&run("s4.toml", "dir.toml"), &["is a folder"]);
    let fifo = deep.join("pipe.toml");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    if made {
        assert_clean_error(&run("s5.toml", "pipe.toml"), &["not a regular file"]);
    }
    // A file that is not a robot file: its lines are never quoted, its place is.
    write(
        &deep,
        "secret.toml",
        "[default]\naws_secret_access_key = AKIASECRET123\n",
    );
    let o = run("s6.toml", "secret.toml");
    assert_clean_error(&o, &["line 2"]);
    assert!(!stderr(&o).contains("AKIASECRET123"), "{}", stderr(&o));
    // The file named on the command line: regular files only.
    assert_clean_error(
        &chaoslab(&["run", "/dev/zero", "--quiet"]),
        &["not a regular file"],
    );
    // A URDF's mesh may not climb out either.
    let urdf = r#"<robot name="t">
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="package://x/../../../../../../../etc/passwd"/></geometry></collision></link>
</robot>"#;
    let u = write(&deep, "t.urdf", urdf);
    assert_clean_error(
        &chaoslab(&["run", &u, "--quiet"]),
        &["mesh", "outside the folders"],
    );
}

/// A full standard output ends a command with exit code 1 and one line, not a panic (issue 32).
#[cfg(target_os = "linux")]
#[test]
fn a_full_standard_output_is_one_line_and_exit_1() {
    for args in [
        &["export", "quadruped", "--to", "urdf"][..],
        &["run", "swimmer", "--cycles", "1", "--out"][..],
        &["scenarios"][..],
        &["bench", "--steps", "200", "--repeats", "1"][..],
        &[
            "experiment",
            "table1",
            "--runs",
            "1",
            "--cycles",
            "2",
            "--no-figures",
            "--quiet",
            "--out",
        ][..],
        &[
            "sweep",
            "swimmer",
            "--grid",
            "controller.mu_c=0.2,0.3",
            "--seeds",
            "1",
            "--cycles",
            "2",
            "--quiet",
            "--out",
        ][..],
    ] {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut a: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        if a.last().map(String::as_str) == Some("--out") {
            a.push(dir.path().join("o").display().to_string());
        }
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .expect("/dev/full");
        let o = Command::new(env!("CARGO_BIN_EXE_chaoslab"))
            .args(&a)
            .stdout(full)
            .output()
            .expect("run chaoslab");
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{a:?}: {e}");
        assert!(!e.contains("panicked"), "{a:?}: {e}");
        assert!(e.contains("cannot write to standard output"), "{a:?}: {e}");
        // One line of error (the short runs' warning aside).
        let lines = e.trim().lines().filter(|l| !l.starts_with("warning:"));
        assert_eq!(lines.count(), 1, "{a:?}: {e}");
    }
}

/// Issue 32: a file's text in an error (a TOML line, a name) reaches the terminal with its
/// control characters escaped: an escape sequence in a shared file cannot drive the terminal.
#[test]
fn escape_sequences_from_a_file_are_shown_escaped() {
    let dir = tempfile::tempdir().expect("tempdir");
    for text in [
        "name = \"x\u{1b}[31mred\"\n",
        "cycles = 3\n[controller]\nmu_c\u{1b}[2J = 0.3\n",
    ] {
        let f = write(dir.path(), "esc.toml", text);
        let o = chaoslab(&[
            "run",
            &f,
            "--quiet",
            "--out",
            &dir.path().join("o").display().to_string(),
        ]);
        assert!(!o.status.success());
        assert!(
            !o.stderr.contains(&0x1b),
            "a raw escape reached stderr: {:?}",
            stderr(&o)
        );
        assert!(stderr(&o).contains("\\u{1b}"), "{}", stderr(&o));
    }
}

/// `chaoslab gallery` reads every URDF under a folder (its meshes beside it), runs each on the
/// declared seeds, and writes one table row per robot: a robot that loads with its motor units
/// and its runs, a refused one with the refusal's reason; the JSON holds the same.
#[test]
fn gallery_writes_a_row_per_urdf_refusals_included() {
    let dir = tempfile::tempdir().expect("tempdir");
    let robots = dir.path().join("robots");
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/robots");
    std::fs::create_dir_all(robots.join("ballquad/meshes")).expect("mkdir");
    std::fs::create_dir_all(robots.join("slider")).expect("mkdir");
    for f in ["ballquad.urdf", "meshes/foot.obj"] {
        std::fs::copy(repo.join(f), robots.join("ballquad").join(f)).expect("copy");
    }
    let slider = std::fs::read_to_string(repo.join("ballquad.urdf"))
        .expect("read")
        .replace(
            r#"name="tail" type="continuous""#,
            r#"name="tail" type="prismatic""#,
        );
    write(&robots.join("slider"), "slider.urdf", &slider);
    let out = dir.path().join("out");
    let o = chaoslab(&[
        "gallery",
        robots.to_str().expect("utf8"),
        "--seeds",
        "5,6",
        "--cycles",
        "2",
        "--jobs",
        "1",
        "--no-snapshots",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(out.join("gallery.md")).expect("gallery.md");
    let row = |file: &str| {
        md.lines()
            .find(|l| l.contains(file))
            .unwrap_or_else(|| panic!("no row for {file} in {md}"))
            .to_string()
    };
    let ok = row("ballquad/ballquad.urdf");
    assert!(
        ok.starts_with("| ballquad |") && ok.contains("| 17 |"),
        "{ok}"
    );
    assert!(ok.contains("yes: CoM"), "stands: {ok}");
    let refused = row("slider/slider.urdf");
    assert!(
        refused.contains("refused") && refused.contains("prismatic"),
        "{refused}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("gallery.json")).expect("json"))
            .expect("parses");
    let entries = json.as_array().expect("a list");
    assert_eq!(entries.len(), 2);
    let runs = entries[0]["runs"].as_array().expect("runs");
    assert_eq!(runs.len(), 2, "one per seed");
    assert_eq!(runs[0]["summary"]["seed"], 5);
    assert_eq!(runs[1]["summary"]["seed"], 6);
    assert!(runs[0]["summary"]["error"].is_null(), "{}", runs[0]);
}
