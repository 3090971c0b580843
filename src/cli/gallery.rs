//! `chaoslab gallery`: every URDF in a folder (searched to any depth, in name order) loaded as
//! a new user would, its zero pose checked for standing, then the full system run on each
//! declared seed; one table (`gallery.md`, and `gallery.json`) says per robot how many motor
//! units it got, whether it stands, and what the runs did — or why it was refused — and one
//! snapshot per robot (`<robot>.png`, the first seed's last pose with its trail) shows it. The
//! robots stay where their makers put them: the command reads the folder, it copies nothing.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use rayon::prelude::*;
use serde::Serialize;

use crate::analysis::summary::RunSummary;
use crate::World;

/// Arguments of `gallery`.
#[derive(Debug, Args)]
pub struct GalleryArgs {
    /// The folder of URDFs (each with its meshes beside it, as its maker ships it).
    pub folder: PathBuf,
    /// Seeds, comma-separated, each run once per robot.
    #[arg(long, value_delimiter = ',', default_value = "1")]
    pub seeds: Vec<u64>,
    /// Cycles of the full system per run.
    #[arg(long, default_value_t = 300.0)]
    pub cycles: f64,
    /// Output folder: gallery.md, gallery.json, one PNG per robot.
    #[arg(long, default_value = "out/gallery")]
    pub out: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// No snapshots (a build or a machine without a GPU adapter).
    #[arg(long)]
    pub no_snapshots: bool,
    /// Override a key for every robot, as `run --set` does (repeatable), e.g.
    /// `--set start_rpy_rad=[1.5707963,0,0]` for a folder of URDFs drawn with y up.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
}

/// How far a robot must move in a run to count as moving, in body lengths (issue 31).
pub const MOVED_BODY_LENGTHS: f64 = 0.5;

/// One robot of the gallery.
#[derive(Debug, Clone, Serialize)]
pub struct Entry {
    /// The URDF's path as given under the folder.
    pub file: String,
    /// The robot's name (its `<robot name>`), none when refused.
    pub name: Option<String>,
    /// Why it was refused, when it was.
    pub refused: Option<String>,
    /// Motor units.
    pub motor_units: usize,
    /// Body length (m): its extent along x at rest.
    pub body_length_m: f64,
    /// How far the centre of mass lies inside its support polygon in the zero pose (m;
    /// negative: it tips over).
    pub stance_margin_m: f64,
    /// Notes of the import (elements ignored, joints read another way).
    pub notes: usize,
    /// One run per seed.
    pub runs: Vec<Run>,
    /// Its snapshot, relative to the output folder.
    pub snapshot: Option<String>,
}

impl Entry {
    /// Net displacement of run `k` in body lengths.
    pub fn moved_bl(&self, k: usize) -> f64 {
        self.runs[k].moved_m / self.body_length_m
    }
}

/// The URDFs under `folder`, to any depth, in path order.
pub fn urdfs(folder: &Path) -> Result<Vec<PathBuf>> {
    let mut found = Vec::new();
    let mut stack = vec![folder.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let entries = std::fs::read_dir(&dir)
            .with_context(|| format!("cannot read the folder `{}`", dir.display()))?;
        for e in entries.flatten() {
            let p = e.path();
            let Ok(kind) = e.file_type() else { continue };
            if kind.is_dir() {
                stack.push(p);
            } else if p
                .extension()
                .is_some_and(|x| x.eq_ignore_ascii_case("urdf"))
            {
                found.push(p);
            }
        }
    }
    found.sort();
    Ok(found)
}

/// Loads one URDF as `chaoslab run` would, with `cycles` and the `sets` overrides.
fn open(path: &Path, cycles: f64, sets: &[String]) -> Result<crate::lab::Opened, String> {
    let text = crate::files::read_named_text(path).map_err(|e| e.to_string())?;
    let access = crate::files::Access::for_file(path);
    let read = |p: &Path| access.read(p);
    let mut overrides = vec![format!("cycles={cycles:?}")];
    overrides.extend(sets.iter().cloned());
    crate::lab::scenario_from_text(&text, path, &overrides, &read)
}

/// One run of a robot: its summary, how it stood and moved after its first cycle, its last
/// scene.
#[derive(Debug, Clone, Serialize)]
pub struct Run {
    /// The run's summary.
    pub summary: RunSummary,
    /// How far the root turned away from upright in the first cycle (rad): a robot that stood
    /// keeps it small; one that tipped over shows it.
    pub tilt_after_first_cycle_rad: f64,
    /// The start: the start ramp's cycles (`controller.start_ramp_cycles`, rounded up) and one
    /// full cycle after it.
    pub start_cycles: u64,
    /// The largest turn of the root away from upright over the start (rad), sampled every
    /// [`TILT_EVERY_STEPS`] steps: a robot that tips while its drive rises, or in its first
    /// cycle at full drive, shows it here.
    pub max_tilt_in_start_rad: f64,
    /// The centre of mass's horizontal displacement from the end of the first cycle to the
    /// end (m): the settling of the zero pose onto its feet does not count as moving.
    pub moved_m: f64,
    /// The last scene (for the snapshot).
    #[serde(skip)]
    pub scene: crate::sim::scene::Scene,
}

/// The scene's root rotation and centre of mass.
fn root_and_com(w: &World) -> (glam::Quat, [f32; 3]) {
    let scene = w.scene();
    let q = scene
        .bodies
        .first()
        .map_or(glam::Quat::IDENTITY, |b| glam::Quat::from_array(b.rotation));
    (q, scene.com)
}

/// Steps between the samples of the root's tilt over the start.
pub const TILT_EVERY_STEPS: u64 = 10;

/// The angle (rad) between the root's up at rotation `q` and at the start `q0`.
fn tilt_rad(q: glam::Quat, q0: glam::Quat) -> f64 {
    let up = (q * q0.inverse()) * glam::Vec3::Z;
    (up.z.clamp(-1.0, 1.0) as f64).acos()
}

/// Runs `scenario` at `seed`.
fn run_one(mut scenario: crate::Scenario, seed: u64) -> Run {
    scenario.seed = seed;
    let mut world = World::new(&scenario);
    let steps_per_cycle = (scenario.controller.cycle_s() / crate::sim::DT_S)
        .round()
        .max(1.0) as u64;
    let start_cycles = scenario.controller.start_ramp_cycles.max(0.0).ceil() as u64 + 1;
    let (q0, _) = root_and_com(&world);
    let mut after_first = None;
    let mut max_tilt = 0.0f64;
    let (tracker, blow_up) = super::run::simulate(&mut world, |w, i| {
        if i + 1 == steps_per_cycle {
            after_first = Some(root_and_com(w));
        }
        if i < start_cycles * steps_per_cycle && (i + 1) % TILT_EVERY_STEPS == 0 {
            max_tilt = max_tilt.max(tilt_rad(root_and_com(w).0, q0));
        }
        Ok::<(), std::convert::Infallible>(())
    })
    .unwrap_or_else(|e| match e {});
    let summary = super::run::summarize(&world, &tracker, blow_up.as_ref());
    let (_, com_end) = root_and_com(&world);
    let (q1, com1) = after_first.unwrap_or((q0, com_end));
    Run {
        summary,
        tilt_after_first_cycle_rad: tilt_rad(q1, q0),
        start_cycles,
        max_tilt_in_start_rad: max_tilt,
        moved_m: ((com_end[0] - com1[0]) as f64).hypot((com_end[1] - com1[1]) as f64),
        scene: world.scene(),
    }
}

/// Runs the command.
pub fn gallery(args: &GalleryArgs) -> Result<()> {
    anyhow::ensure!(
        args.cycles.is_finite() && args.cycles > 0.0 && args.cycles <= 1e5,
        "--cycles {} is out of range: allowed 0 < cycles ≤ 1e5",
        args.cycles
    );
    anyhow::ensure!(!args.seeds.is_empty(), "--seeds names no seed");
    let files = urdfs(&args.folder)?;
    anyhow::ensure!(
        !files.is_empty(),
        "no .urdf file under `{}`",
        args.folder.display()
    );
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create `{}`", args.out.display()))?;
    // Each file loaded once: its runs clone the scenario, its entry reads the robot.
    let opened: Vec<Result<crate::lab::Opened, String>> = files
        .iter()
        .map(|f| open(f, args.cycles, &args.sets))
        .collect();
    let pool = super::thread_pool(args.jobs)?;
    let jobs: Vec<(usize, u64)> = (0..files.len())
        .flat_map(|f| args.seeds.iter().map(move |&s| (f, s)))
        .collect();
    eprintln!(
        "gallery: {} URDFs × {} seeds × {} cycles",
        files.len(),
        args.seeds.len(),
        args.cycles
    );
    let results: Vec<(usize, u64, Result<Run, String>)> = pool.install(|| {
        jobs.par_iter()
            .map(|&(f, seed)| {
                let r = opened[f]
                    .as_ref()
                    .map(|o| run_one(o.scenario.clone(), seed))
                    .map_err(Clone::clone);
                eprintln!("  {} seed {seed}: done", files[f].display());
                (f, seed, r)
            })
            .collect()
    });
    let mut entries = Vec::new();
    for (f, path) in files.iter().enumerate() {
        let shown = path
            .strip_prefix(&args.folder)
            .unwrap_or(path)
            .display()
            .to_string();
        entries.push(entry(path, &opened[f], &shown, args, f, &results)?);
    }
    write_report(args, &entries)
}

/// The gallery's entry for file `f`: its load, stance, runs and snapshot.
fn entry(
    path: &Path,
    opened: &Result<crate::lab::Opened, String>,
    shown: &str,
    args: &GalleryArgs,
    f: usize,
    results: &[(usize, u64, Result<Run, String>)],
) -> Result<Entry> {
    let mut e = Entry {
        file: shown.to_string(),
        name: None,
        refused: None,
        motor_units: 0,
        body_length_m: 0.0,
        stance_margin_m: 0.0,
        notes: 0,
        runs: Vec::new(),
        snapshot: None,
    };
    let opened = match opened {
        Ok(o) => o,
        Err(why) => {
            // Named as the table names it, not by the folder's path on this machine.
            let full = path.display().to_string();
            e.refused = Some(why.replace(&full, shown));
            return Ok(e);
        }
    };
    let Some(spec) = opened.scenario.robot_spec.as_ref() else {
        e.refused = Some("not a robot".into());
        return Ok(e);
    };
    e.name = Some(spec.name.clone());
    e.motor_units = spec
        .links
        .iter()
        .filter(|l| l.joint.is_some_and(|j| j.motor))
        .count();
    e.body_length_m = spec.body_length_m;
    e.stance_margin_m = crate::sim::model::geometry::stance(spec).margin_m;
    e.notes = opened.notes.len();
    let mut first_scene = None;
    for (_, _, r) in results.iter().filter(|(g, _, _)| *g == f) {
        match r {
            Ok(run) => {
                e.runs.push(run.clone());
                first_scene.get_or_insert(&run.scene);
            }
            Err(why) => e.refused = Some(why.clone()),
        }
    }
    if let (Some(scene), false) = (first_scene, args.no_snapshots) {
        let file = format!(
            "{}.png",
            crate::lab::folder_name(shown.trim_end_matches(".urdf"))
        );
        snapshot(scene, &args.out.join(&file))?;
        e.snapshot = Some(file);
    }
    Ok(e)
}

#[cfg(feature = "gui")]
fn snapshot(scene: &crate::sim::scene::Scene, to: &Path) -> Result<()> {
    use crate::render::{write_png, OrbitCamera, Renderer};
    let mut renderer = Renderer::headless()?;
    renderer.overlays.trail = true;
    let (w, h) = (480, 360);
    let rgba = renderer.render_to_rgba(scene, &OrbitCamera::framing(scene), w, h)?;
    write_png(to, w, h, &rgba).with_context(|| format!("cannot write `{}`", to.display()))
}

#[cfg(not(feature = "gui"))]
fn snapshot(_: &crate::sim::scene::Scene, _: &Path) -> Result<()> {
    anyhow::bail!(
        "this build has no renderer (built without the `gui` feature): use --no-snapshots"
    )
}

/// The gallery as a Markdown table, one row per robot.
pub fn markdown(entries: &[Entry], seeds: &[u64], cycles: f64, sets: &[String]) -> String {
    let mut md = format!(
        "| robot | file | motor units | body length | stands | per seed ({}): moved (body lengths), settled at cycle | moved ≥ {MOVED_BODY_LENGTHS} BL |\n|---|---|---|---|---|---|---|\n",
        seeds
            .iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    );
    for e in entries {
        let Some(name) = &e.name else {
            md.push_str(&format!(
                "| – | `{}` | – | – | – | refused: {} | – |\n",
                e.file,
                e.refused.as_deref().unwrap_or("?").replace('|', "\\|")
            ));
            continue;
        };
        let runs: Vec<String> = (0..e.runs.len())
            .map(|k| {
                let r = &e.runs[k].summary;
                match &r.error {
                    Some(err) => format!("blow-up: {}", err.replace('|', "\\|")),
                    None => format!(
                        "{:.2}, {}",
                        e.moved_bl(k),
                        r.settled_cycle
                            .map_or("not settled".into(), |c| format!("{c:.0}"))
                    ),
                }
            })
            .collect();
        let moved = (0..e.runs.len())
            .filter(|&k| e.runs[k].summary.error.is_none() && e.moved_bl(k) >= MOVED_BODY_LENGTHS)
            .count();
        let tilt_deg = e
            .runs
            .iter()
            .map(|r| r.max_tilt_in_start_rad.to_degrees())
            .fold(0.0, f64::max);
        let start = e.runs.first().map_or(1, |r| r.start_cycles);
        let cycles = if start == 1 { "cycle" } else { "cycles" };
        let (word, side, margin) = if e.stance_margin_m >= 0.0 {
            ("yes", "inside", e.stance_margin_m)
        } else {
            ("no", "outside", -e.stance_margin_m)
        };
        let stands = format!(
            "{word}: CoM {margin:.3} m {side}; tilt ≤ {tilt_deg:.0}° in the first {start} {cycles}"
        );
        md.push_str(&format!(
            "| {name} | `{}` | {} | {:.2} m | {stands} | {} | {moved}/{} |\n",
            e.file,
            e.motor_units,
            e.body_length_m,
            runs.join("; "),
            e.runs.len()
        ));
    }
    if !sets.is_empty() {
        md.push_str(&format!(
            "\nEvery robot with `--set {}`.\n",
            sets.join("` `--set ")
        ));
    }
    md.push_str(&format!(
        "\n{cycles} cycles of the full system per run (chaotic search, SAM, learning). Body length: \
         the robot's extent along x at rest. Stands: its centre of mass over its support polygon \
         in the zero pose, and the largest turn of its root from upright over the start (the \
         start ramp's cycles and one full cycle after it). Moved: the centre of mass's \
         horizontal displacement from the end of the first cycle (so the zero pose settling \
         onto its feet does not count) to the end.\n"
    ));
    md
}

fn write_report(args: &GalleryArgs, entries: &[Entry]) -> Result<()> {
    let md = markdown(entries, &args.seeds, args.cycles, &args.sets);
    let md_path = args.out.join("gallery.md");
    std::fs::write(&md_path, &md)
        .with_context(|| format!("cannot write `{}`", md_path.display()))?;
    let json_path = args.out.join("gallery.json");
    let json = serde_json::to_string_pretty(entries)?;
    std::fs::write(&json_path, json)
        .with_context(|| format!("cannot write `{}`", json_path.display()))?;
    print!("{md}");
    println!("wrote {} and {}", md_path.display(), json_path.display());
    Ok(())
}
