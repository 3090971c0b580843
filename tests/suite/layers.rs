//! The layering rule of ARCHITECTURE.md, checked on the sources: the core (`src/sim/`,
//! `src/analysis/`) names nothing above it — no `crate::` path outside `sim` and `analysis`, no
//! GUI, window or web crate — and stays pure: no file system, clock, threads or hash-ordered maps.
//! (`cargo check --no-default-features --lib` proves the GUI part again from the compiler's side.)

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("source folder")
        .flatten()
        .map(|e| e.path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// What the core may not mention, and why.
const FORBIDDEN: &[(&str, &str)] = &[
    ("egui", "GUI crate"),
    ("eframe", "GUI crate"),
    ("wgpu", "GPU crate"),
    ("winit", "window crate"),
    ("web_sys", "web crate"),
    ("wasm_bindgen", "web crate"),
    ("std::fs", "file system"),
    ("std::time", "clock"),
    ("Instant::", "clock"),
    ("SystemTime", "clock"),
    ("std::thread", "threads"),
    ("rayon", "threads"),
    ("HashMap", "hash order"),
    ("HashSet", "hash order"),
];

/// The rule's breaches in one file's text: (line, what).
fn violations(text: &str) -> Vec<(usize, String)> {
    let mut wrong = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            let path = &rest[at + "crate::".len()..];
            if !(path.starts_with("sim") || path.starts_with("analysis")) {
                wrong.push((n + 1, format!("upward `crate::{}`", path.trim())));
            }
            rest = path;
        }
        for (word, why) in FORBIDDEN {
            if code.contains(word) {
                wrong.push((n + 1, format!("{why} (`{word}`)")));
            }
        }
    }
    wrong
}

#[test]
fn the_core_imports_nothing_above_it_and_stays_pure() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&root.join("sim"), &mut files);
    rust_files(&root.join("analysis"), &mut files);
    assert!(files.len() >= 20, "found only {} core files", files.len());
    let mut wrong = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read source");
        for (line, what) in violations(&text) {
            wrong.push(format!("{}:{line}: {what}", f.display()));
        }
    }
    assert!(
        wrong.is_empty(),
        "the core reaches outside its layer:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_scan_catches_each_kind_of_breach_and_passes_clean_code() {
    let bad =
        "use crate::app::LabApp;\nlet t = std::time::Instant::now();\nlet m: HashMap<u8, u8>;";
    let found = violations(bad);
    assert_eq!(
        found.iter().map(|(l, _)| *l).collect::<Vec<_>>(),
        vec![1, 2, 2, 3],
        "{found:?}"
    );
    let good = "use crate::sim::world::World; // crate::app in a comment is fine\nuse crate::analysis::phase;";
    assert!(violations(good).is_empty());
}

/// Names that pick one robot out by kind: outside `src/sim/robot/` code reads a body through
/// its interface (`Body`'s methods), never by asking which robot it is.
const ROBOT_KIND_NAMES: &[&str] = &[
    "Body::Swimmer",
    "Body::Quadruped",
    "as_swimmer()",
    "as_quadruped()",
    "RobotKind::Swimmer",
    "RobotKind::Quadruped",
];

/// The files that read the body for the world step, the summary, the classifier, the scene and
/// the UI (issue 15's list); the scenario's per-robot parameter tables and the robot-specific
/// probes of `analysis/convergence.rs` are the robot files' work still to come.
const READ_THROUGH_THE_INTERFACE: &[&str] = &[
    "sim/world.rs",
    "sim/scene.rs",
    "analysis/summary.rs",
    "analysis/classify.rs",
    "render/mod.rs",
    "ui/mod.rs",
    "app/mod.rs",
    "cli/run.rs",
    "web.rs",
];

#[test]
fn world_summary_scene_and_ui_never_ask_which_robot_it_is() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut wrong = Vec::new();
    for rel in READ_THROUGH_THE_INTERFACE {
        let path = root.join(rel);
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for name in ROBOT_KIND_NAMES {
                if code.contains(name) {
                    wrong.push(format!("src/{rel}:{}: `{name}`", n + 1));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "code outside the robot module picks a robot by kind:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_lab_layer_names_no_gui_and_reads_no_clock() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&root.join("lab"), &mut files);
    assert!(!files.is_empty(), "src/lab/ has files");
    let above = [
        "crate::app",
        "crate::ui",
        "crate::render",
        "crate::web",
        "crate::cli",
    ];
    let mut wrong = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read source");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            let gui_or_clock = FORBIDDEN
                .iter()
                .filter(|(_, why)| !matches!(*why, "file system" | "hash order" | "threads"))
                .map(|(w, _)| *w);
            for word in gui_or_clock.chain(above) {
                if code.contains(word) {
                    wrong.push(format!("{}:{}: `{word}`", f.display(), n + 1));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "the lab layer reaches up:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_panels_and_the_renderer_know_nothing_of_the_app() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&root.join("ui"), &mut files);
    rust_files(&root.join("render"), &mut files);
    let mut wrong = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read source");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for word in ["crate::app", "LabApp", "crate::web", "crate::cli"] {
                if code.contains(word) {
                    wrong.push(format!("{}:{}: `{word}`", f.display(), n + 1));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "ui/render reach up into the app:\n{}",
        wrong.join("\n")
    );
}

/// The one engine moves a model it is given: it names no robot, scenario or world module (the
/// robot layer compiles robot files into its model, never the other way round).
#[test]
fn the_engine_imports_no_robot_scenario_or_world() {
    let wrong = words_in("src/sim/engine", 3, &ENGINE_BELOW);
    assert!(
        wrong.is_empty(),
        "the engine reaches into the robot layer:\n{}",
        wrong.join("\n")
    );
}

/// What the engine's and the model's code may not name: the layers built on them.
const ENGINE_BELOW: [&str; 5] = [
    "sim::robot",
    "sim::scenario",
    "sim::world",
    "sim::neural",
    "super::super",
];

/// Each code line (comments dropped) of the Rust files under `dir` (relative to the crate, at
/// least `min_files` of them) that names one of `words`, as `file:line: `word``.
fn words_in(dir: &str, min_files: usize, words: &[&str]) -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    assert!(files.len() >= min_files, "{dir} has its files");
    let mut wrong = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read source");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for word in words {
                if code.contains(word) {
                    wrong.push(format!("{}:{}: `{word}`", f.display(), n + 1));
                }
            }
        }
    }
    wrong
}

/// The command line and the window are two front ends over the lab: the window's code names
/// nothing of the command line's, and the command line only starts the window
/// (`run_window` with its `LabStart`, and `parse_speed` for its flag), reading none of its
/// internals.
#[test]
fn the_app_and_the_command_line_share_only_the_window_start() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let (mut app, mut cli) = (Vec::new(), Vec::new());
    rust_files(&root.join("app"), &mut app);
    rust_files(&root.join("cli"), &mut cli);
    assert!(
        !app.is_empty() && !cli.is_empty(),
        "src/app and src/cli have files"
    );
    let mut wrong = Vec::new();
    for f in &app {
        let text = std::fs::read_to_string(f).expect("read source");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            if code.contains("crate::cli") {
                wrong.push(format!("{}:{}: `crate::cli`", f.display(), n + 1));
            }
        }
    }
    const START: [&str; 3] = ["run_window", "LabStart", "parse_speed"];
    for f in &cli {
        let text = std::fs::read_to_string(f).expect("read source");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            let mut rest = code;
            while let Some(at) = rest.find("crate::app::") {
                let path = &rest[at + "crate::app::".len()..];
                if !START.iter().any(|s| path.starts_with(s)) {
                    wrong.push(format!("{}:{}: `crate::app::{}`", f.display(), n + 1, path));
                }
                rest = path;
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "the window and the command line reach into each other:\n{}",
        wrong.join("\n")
    );
}

/// The model layer (robot files, URDF, geometry, compilation) lies below every body: it names
/// no robot body, scenario, world or controller module (the bodies are built from it, never the
/// other way round).
#[test]
fn the_model_imports_no_body_scenario_world_or_controller() {
    let mut words = ENGINE_BELOW.to_vec();
    words.push("crate::scenario");
    let wrong = words_in("src/sim/model", 4, &words);
    assert!(
        wrong.is_empty(),
        "the model reaches up into the bodies:\n{}",
        wrong.join("\n")
    );
}

/// The body lies below the scenario: the robot layer is handed a spec and the engine's
/// settings, and names no scenario or world module (the scenario builds the body, never the
/// other way round), so no import circle joins them.
#[test]
fn the_body_imports_no_scenario_or_world() {
    let wrong = words_in(
        "src/sim/robot",
        2,
        &["sim::scenario", "crate::scenario", "sim::world", "Scenario"],
    );
    assert!(
        wrong.is_empty(),
        "the body reaches up into the scenario:\n{}",
        wrong.join("\n")
    );
}

/// Each function of `text` longer than `limit` lines: (first line, name, lines), a function
/// being a line that starts (after its indent) with `fn`, `pub fn`, `pub(crate) fn`, … and runs
/// to the first line that is its indent and `}` (rustfmt's layout).
fn long_functions(text: &str, limit: usize) -> Vec<(usize, String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let body = line.trim_start();
        let indent = &line[..line.len() - body.len()];
        let rest = body
            .strip_prefix("pub(crate) ")
            .or_else(|| body.strip_prefix("pub(super) "))
            .or_else(|| body.strip_prefix("pub "))
            .unwrap_or(body);
        let rest = rest.strip_prefix("const ").unwrap_or(rest);
        let rest = rest.strip_prefix("unsafe ").unwrap_or(rest);
        let Some(sig) = rest.strip_prefix("fn ") else {
            continue;
        };
        let name: String = sig
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let close = format!("{indent}}}");
        if let Some(end) = lines[i + 1..].iter().position(|l| *l == close) {
            let len = end + 2;
            if len > limit {
                out.push((i + 1, name, len));
            }
        }
    }
    out
}

#[test]
fn no_function_is_over_150_lines() {
    // Issue 30's bound: a function a reader can hold (`urdf::import` was 466 lines).
    let mut files = Vec::new();
    rust_files(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &mut files,
    );
    let mut long = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("readable source");
        for (line, name, len) in long_functions(&text, 150) {
            long.push(format!("{}:{line} `{name}` {len} lines", f.display()));
        }
    }
    assert!(
        long.is_empty(),
        "functions over 150 lines:\n{}",
        long.join("\n")
    );
    // The scan finds functions at all: a 3-line one is longer than 2.
    assert_eq!(
        long_functions("    pub fn f() {\n        1\n    }\n", 2),
        vec![(1, "f".to_string(), 3)]
    );
}
