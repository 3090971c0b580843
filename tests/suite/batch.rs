//! Batches as job arrays: the tasks of an `experiment` or a `sweep` (from `--shard`, Slurm's
//! `SLURM_ARRAY_TASK_*` or Kubernetes' `JOB_COMPLETION_INDEX`) each write their own shard file in
//! one folder, take the items k ≡ i (mod n), and `--merge` writes a report, CSV and figures equal
//! byte for byte to a one-process run's; a merge with runs missing, a resume with another grid
//! and malformed grids are refused with a message.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Command, Output};

use super::cli::png_size;

/// Runs chaoslab with `env` set (and no job-array variables inherited from the test's own
/// environment).
fn chaoslab_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_chaoslab"));
    cmd.args(args);
    for k in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_STEP",
        "JOB_COMPLETION_INDEX",
    ] {
        cmd.env_remove(k);
    }
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("run chaoslab")
}

fn ok(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "failed: {err}");
    String::from_utf8_lossy(&o.stdout).to_string()
}

fn refused(o: &Output, needles: &[&str]) {
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "expected failure, stderr: {e}");
    assert!(!e.contains("panicked"), "panic: {e}");
    for n in needles {
        assert!(e.contains(n), "`{n}` missing from: {e}");
    }
}

/// (condition, seed, digest) of every record in a runs file.
fn keys(path: &Path) -> BTreeSet<(String, u64, String)> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("a JSON line");
            (
                v["condition"].as_str().expect("condition").to_string(),
                v["summary"]["seed"].as_u64().expect("seed"),
                v["summary"]["digest"].as_str().expect("digest").to_string(),
            )
        })
        .collect()
}

fn same_files(a: &Path, b: &Path, names: &[&str]) {
    for n in names {
        let (x, y) = (
            std::fs::read(a.join(n)).unwrap_or_else(|e| panic!("{n} in {}: {e}", a.display())),
            std::fs::read(b.join(n)).unwrap_or_else(|e| panic!("{n} in {}: {e}", b.display())),
        );
        assert!(
            x == y,
            "{n} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn experiment_tasks_in_one_folder_merge_into_the_one_process_run() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (tasks, whole) = (dir.path().join("tasks"), dir.path().join("whole"));
    let args = |out: &Path, extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = [
            "experiment",
            "table1",
            "--runs",
            "3",
            "--cycles",
            "2",
            "--quiet",
            "--jobs",
            "1",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        v.push(out.display().to_string());
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let run = |out: &Path, extra: &[&str]| {
        let a = args(out, extra);
        chaoslab_env(&a.iter().map(String::as_str).collect::<Vec<_>>(), &[])
    };
    let note = ok(&run(&tasks, &["--shard", "1/2"]));
    assert!(note.contains("--merge"), "a task says how to merge: {note}");
    assert!(!tasks.join("report.md").exists(), "a task writes no report");
    // A merge before the second task has run counts what is missing.
    refused(
        &run(&tasks, &["--merge"]),
        &["--merge", "4 of 9 runs", "no record"],
    );
    ok(&run(&tasks, &["--shard", "2/2"]));
    // Items in order (three conditions × seeds 1–3): task 1 has items 0, 2, 4, 6, 8.
    let one = keys(&tasks.join("runs.shard-1-of-2.jsonl"));
    let two = keys(&tasks.join("runs.shard-2-of-2.jsonl"));
    let conditions = ["mu0_sam", "mu0_fixed_gain", "mu0_matched_gain"];
    let items: Vec<(String, u64)> = conditions
        .iter()
        .flat_map(|c| (1..=3).map(move |s| (c.to_string(), s)))
        .collect();
    let of = |set: &BTreeSet<(String, u64, String)>| -> BTreeSet<(String, u64)> {
        set.iter().map(|(c, s, _)| (c.clone(), *s)).collect()
    };
    let want_one: BTreeSet<(String, u64)> = items.iter().step_by(2).cloned().collect();
    assert_eq!(of(&one), want_one);
    assert_eq!(one.len() + two.len(), 9);
    ok(&run(&tasks, &["--merge"]));
    ok(&run(&whole, &[]));
    same_files(&tasks, &whole, &["report.md", "runs.csv", "behaviours.png"]);
    assert_eq!(png_size(&tasks.join("behaviours.png")), (960, 540));
    let all: BTreeSet<_> = one.union(&two).cloned().collect();
    assert_eq!(all, keys(&whole.join("runs.jsonl")), "digests included");
}

const SWEEP: [&str; 12] = [
    "sweep",
    "swimmer",
    "--grid",
    "controller.mu_c=0.2:0.35:2",
    "--grid",
    "controller.tau_e_cycles=2,5",
    "--seeds",
    "2",
    "--cycles",
    "4",
    "--quiet",
    "--no-figures",
];

fn sweep(out: &Path, extra: &[&str], env: &[(&str, &str)]) -> Output {
    let out = out.display().to_string();
    let mut a: Vec<&str> = SWEEP.to_vec();
    a.extend(["--jobs", "1", "--out", &out]);
    a.extend(extra);
    chaoslab_env(&a, env)
}

#[test]
fn sweep_tasks_from_slurm_and_kubernetes_merge_into_the_one_process_run() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = |n: &str| dir.path().join(n);
    ok(&sweep(&d("whole"), &[], &[]));
    // Slurm numbers an array 1–3 here (SLURM_ARRAY_TASK_MIN = 1).
    for id in ["1", "2", "3"] {
        let env = [
            ("SLURM_ARRAY_TASK_ID", id),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ];
        let note = ok(&sweep(&d("slurm"), &[], &env));
        assert!(
            note.contains(&format!("Slurm array task {id} of 3")),
            "{note}"
        );
    }
    for i in ["0", "1"] {
        ok(&sweep(
            &d("k8s"),
            &["--task-count", "2"],
            &[("JOB_COMPLETION_INDEX", i)],
        ));
    }
    // 4 points × 2 seeds = 8 items; Slurm task 1 of 3 has items 0, 3, 6.
    let first = keys(&d("slurm").join("runs.shard-1-of-3.jsonl"));
    assert_eq!(first.len(), 3);
    assert!(first
        .iter()
        .any(|(c, s, _)| c == "controller.mu_c=0.2 controller.tau_e_cycles=2" && *s == 1));
    let whole = keys(&d("whole").join("runs.jsonl"));
    assert_eq!(whole.len(), 8);
    for name in ["slurm", "k8s"] {
        let mut merged = BTreeSet::new();
        for e in std::fs::read_dir(d(name)).expect("list") {
            let p = e.expect("entry").path();
            if p.extension().is_some_and(|x| x == "jsonl") {
                merged.extend(keys(&p));
            }
        }
        assert_eq!(merged, whole, "{name}: every run once, digests equal");
        ok(&sweep(&d(name), &["--merge"], &[]));
        same_files(&d(name), &d("whole"), &["report.md", "runs.csv"]);
    }
    let report = std::fs::read_to_string(d("whole").join("report.md")).expect("report");
    assert!(report.contains("| 0.35 | 5 | 2 |"), "{report}");
    let csv = std::fs::read_to_string(d("whole").join("runs.csv")).expect("csv");
    assert!(
        csv.starts_with("controller.mu_c,controller.tau_e_cycles,condition,seed,"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 9);
    // A rerun without a task finds nothing to do and writes the same report.
    ok(&sweep(&d("slurm"), &[], &[]));
    same_files(&d("slurm"), &d("whole"), &["report.md", "runs.csv"]);
}

/// A three-key grid draws one set of heat maps per value of the third key, each slice's cells
/// from its own points: the slices of a key that changes the runs differ.
#[test]
fn sweep_three_key_grid_writes_heat_maps_per_value_of_the_third() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("maps3");
    let o = out.display().to_string();
    let a = [
        "sweep",
        "swimmer",
        "--grid",
        "controller.mu_c=0.2,0.35",
        "--grid",
        "controller.tau_e_cycles=2,5",
        "--grid",
        "swimmer.torso_mass_kg=1.6,6.4",
        "--seeds",
        "1",
        "--cycles",
        "4",
        "--quiet",
        "--out",
        &o,
    ];
    ok(&chaoslab_env(&a, &[]));
    let read = |n: &str| std::fs::read(out.join(n)).unwrap_or_else(|e| panic!("{n}: {e}"));
    for m in [
        "heat_settled",
        "heat_settle_cycle",
        "heat_speed",
        "heat_classes",
        "heat_ba_share",
    ] {
        for v in ["1.6", "6.4"] {
            let n = format!("{m}_torso_mass_kg={v}.png");
            assert_eq!(png_size(&out.join(&n)), (960, 540), "{n}");
        }
    }
    assert_ne!(
        read("heat_speed_torso_mass_kg=1.6.png"),
        read("heat_speed_torso_mass_kg=6.4.png"),
        "a heavier torso swims at other speeds"
    );
}

#[test]
fn sweep_two_key_grid_writes_heat_maps() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("maps");
    let mut a: Vec<&str> = SWEEP[..11].to_vec();
    let o = out.display().to_string();
    a.extend(["--out", &o]);
    ok(&chaoslab_env(&a, &[]));
    // The swimmer's runs are classified: the number of classes and BA's share are mapped too.
    for n in [
        "heat_settled.png",
        "heat_settle_cycle.png",
        "heat_speed.png",
        "heat_classes.png",
        "heat_ba_share.png",
    ] {
        assert_eq!(png_size(&out.join(n)), (960, 540), "{n}");
    }
    // The speed map's cells are coloured: more than the white, black and grey of an empty plot.
    let file = std::fs::File::open(out.join("heat_speed.png")).expect("png");
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("png");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    reader.next_frame(&mut buf).expect("frame");
    let colours: BTreeSet<[u8; 3]> = buf.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
    let strong = colours
        .iter()
        .filter(|c| c.iter().max().unwrap_or(&0) - c.iter().min().unwrap_or(&0) > 60)
        .count();
    assert!(strong >= 2, "coloured cells: {strong} saturated colours");
    // A colour bar beside the map: viridis from its top (the largest value, yellow) to its
    // bottom (the smallest, dark purple), in the column right of the cells.
    let (w, h) = png_size(&out.join("heat_speed.png"));
    let px = |x: u32, y: u32| {
        let i = ((y * w + x) * 3) as usize;
        [buf[i], buf[i + 1], buf[i + 2]]
    };
    let x = w - 120 + 24;
    let bar: Vec<(u32, [u8; 3])> = (0..h)
        .map(|y| (y, px(x, y)))
        .filter(|(_, c)| c[0].abs_diff(c[2]) > 40 || c[1].abs_diff(c[2]) > 40)
        .collect();
    assert!(
        bar.len() > 200,
        "a colour bar of {} coloured rows",
        bar.len()
    );
    let (top, bottom) = (bar[0].1, bar[bar.len() - 1].1);
    assert!(
        top[0] > 200 && top[1] > 180 && top[2] < 90,
        "yellow at the top: {top:?}"
    );
    assert!(
        bottom[0] < 110 && bottom[1] < 40 && bottom[2] > 60,
        "purple at the bottom: {bottom:?}"
    );
    let report = std::fs::read_to_string(out.join("report.md")).expect("report");
    assert!(
        report.contains("shorter than the 100 cycles"),
        "a 4-cycle sweep warns in its report: {report}"
    );
}

#[test]
fn sweep_one_key_grid_draws_lines_and_four_keys_say_why_none() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("lines").display().to_string();
    let o = chaoslab_env(
        &[
            "sweep",
            "swimmer",
            "--grid",
            "controller.mu_c=0.2,0.3,0.35",
            "--seeds",
            "2",
            "--cycles",
            "4",
            "--quiet",
            "--out",
            &out,
        ],
        &[],
    );
    let said = ok(&o);
    let warned = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(warned.contains("shorter than the 100 cycles"), "{warned}");
    for n in [
        "line_settled.png",
        "line_settle_cycle.png",
        "line_speed.png",
    ] {
        assert!(said.contains(n), "{said}");
        assert_eq!(png_size(&Path::new(&out).join(n)), (960, 540), "{n}");
    }
    // The speed line is drawn in the first condition colour (31, 119, 180).
    let file = std::fs::File::open(Path::new(&out).join("line_speed.png")).expect("png");
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("png");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    reader.next_frame(&mut buf).expect("frame");
    let blue = buf
        .chunks(3)
        .filter(|p| p[0].abs_diff(31) < 20 && p[1].abs_diff(119) < 20 && p[2].abs_diff(180) < 20)
        .count();
    assert!(blue > 300, "the median line and whiskers: {blue} pixels");
    let out3 = dir.path().join("four").display().to_string();
    let said = ok(&chaoslab_env(
        &[
            "sweep",
            "swimmer",
            "--grid",
            "controller.mu_c=0.2,0.3",
            "--grid",
            "controller.tau_e_cycles=2",
            "--grid",
            "controller.tau_h_cycles=5",
            "--grid",
            "swimmer.torso_mass_kg=1.6",
            "--seeds",
            "1",
            "--cycles",
            "4",
            "--quiet",
            "--out",
            &out3,
        ],
        &[],
    ));
    assert!(said.contains("No figures: a sweep over 4 keys"), "{said}");
}

#[test]
fn sweep_refuses_bad_grids_other_settings_and_broken_arrays() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("s");
    let o = out.display().to_string();
    let bad = |grid: &str, needles: &[&str]| {
        refused(
            &chaoslab_env(&["sweep", "swimmer", "--grid", grid, "--out", &o], &[]),
            needles,
        );
    };
    bad(
        "controller.mu_c",
        &["--grid `controller.mu_c`", "KEY=V1,V2"],
    );
    bad("controller.mu_c=0.1,,0.2", &["empty value"]);
    bad("controller.mu_c=0.1:0.2", &["LO:HI:N"]);
    bad("controller.mu_c=0.1:0.2:0", &["count 1 ≤ N"]);
    bad("controller.mu_c=0.1,0.1", &["appears twice"]);
    bad(
        "controller.mu_c=0.1,0.9",
        &["grid point", "controller.mu_c", "0.403"],
    );
    bad("controller.nonsense=1,2", &["grid point", "nonsense"]);
    // Keys the sweep sets itself at every run would be ignored: refused, saying what to use.
    bad("seed=1,2,3", &["`seed` cannot be a grid axis", "--seeds"]);
    bad(
        "cycles=10,20",
        &["`cycles` cannot be a grid axis", "--cycles"],
    );
    bad(
        "robot_file=a.toml,b.toml",
        &["`robot_file` cannot be a grid axis"],
    );
    refused(
        &chaoslab_env(
            &[
                "sweep",
                "swimmer",
                "--grid",
                "controller.mu_c=0.1,0.2",
                "--set",
                "controller.mu_c=0.3",
                "--out",
                &o,
            ],
            &[],
        ),
        &["both in --set and --grid"],
    );
    // Three axes of 1000 values: 10⁹ points, refused from the axes' sizes at once (the grid was
    // once built in memory first, and the process aborted at 4.7 GB before the check).
    refused(
        &chaoslab_env(
            &[
                "sweep",
                "swimmer",
                "--grid",
                "controller.mu_c=0.01:0.3:1000",
                "--grid",
                "controller.tau_e_cycles=1:10:1000",
                "--grid",
                "controller.tau_h_cycles=1:10:1000",
                "--out",
                &o,
            ],
            &[],
        ),
        &["1000000000 points", "at most 1000000"],
    );
    assert!(!out.exists(), "nothing written for a refused sweep");
    ok(&sweep(&out, &[], &[]));
    // The same folder with another grid is refused, the difference named.
    let other = chaoslab_env(
        &[
            "sweep",
            "swimmer",
            "--grid",
            "controller.mu_c=0.2,0.3",
            "--grid",
            "controller.tau_e_cycles=2,5",
            "--seeds",
            "2",
            "--cycles",
            "4",
            "--quiet",
            "--no-figures",
            "--out",
            &o,
        ],
        &[],
    );
    refused(&other, &["--grid", "asked", "another --out"]);
    // Array variables that do not describe a contiguous array, or an index without its count.
    refused(
        &sweep(
            &dir.path().join("t"),
            &[],
            &[
                ("SLURM_ARRAY_TASK_ID", "7"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ],
        ),
        &["contiguous", "--array=0-2"],
    );
    refused(
        &sweep(&dir.path().join("t"), &[], &[("JOB_COMPLETION_INDEX", "1")]),
        &["JOB_COMPLETION_INDEX", "--task-count"],
    );
    refused(
        &sweep(&dir.path().join("t"), &["--task-count", "2"], &[]),
        &["--task-count", "JOB_COMPLETION_INDEX is not set"],
    );
    refused(
        &sweep(&dir.path().join("none"), &["--merge"], &[]),
        &["no manifest.json"],
    );
}

#[test]
fn a_task_cut_mid_write_is_left_out_of_a_merge_and_redone_by_its_rerun() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("cut");
    let env = |i: &'static str| [("SLURM_ARRAY_TASK_ID", i), ("SLURM_ARRAY_TASK_COUNT", "2")];
    ok(&sweep(&out, &[], &env("0")));
    ok(&sweep(&out, &[], &env("1")));
    // Task 2's last record loses its end, as a kill mid-write would leave it.
    let shard = out.join("runs.shard-2-of-2.jsonl");
    let text = std::fs::read_to_string(&shard).expect("shard");
    let cut = &text[..text.len() - 20];
    std::fs::write(&shard, cut).expect("cut");
    refused(&sweep(&out, &["--merge"], &[]), &["1 of 8 runs"]);
    ok(&sweep(&out, &[], &env("1")));
    assert!(
        out.join("runs.shard-2-of-2.jsonl.partial").exists(),
        "the cut line is kept aside"
    );
    assert_eq!(
        std::fs::read_to_string(&shard).expect("shard"),
        text,
        "the redone run is bit for bit the cut one"
    );
    ok(&sweep(&out, &["--merge"], &[]));
}
