//! The headless commands (`run`, `bench`, `scenarios`): argument parsing with clap, progress with
//! indicatif, files written here. This is an edge of the program, so errors are `anyhow`.

pub mod batch;
pub mod bench;
pub mod converge;
pub mod experiment;
pub mod figure_backend;
pub mod figures;
pub mod gallery;
pub mod run;
#[cfg(feature = "gui")]
pub mod snapshot;
pub mod stats;
pub mod sweep;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

use crate::scenario::{builtin, Scenario, BUILTIN};

/// chaoslab: watch a robot discover how to move.
#[derive(Debug, Parser)]
#[command(name = "chaoslab", version, about)]
pub struct Cli {
    /// What to do; without one, the lab window opens (when built with the `gui` feature).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario headless; write DIR/series.csv and DIR/summary.json.
    Run(run::RunArgs),
    /// Print steps per second per robot (median over repeats) and the physics share.
    Bench(bench::BenchArgs),
    /// Compare the swimmer's solver settings with a fine reference (closed-loop cost × error).
    Converge(converge::ConvergeArgs),
    /// Closed-loop probes of conditions × seeds: SAM gains, fin bending, joint range, phases,
    /// opposite-arm locking (for calibration and sensitivity screens).
    Probe(converge::ProbeArgs),
    /// Run a batch experiment of the paper over seeds, in parallel, resumable.
    Experiment(experiment::ExperimentArgs),
    /// Run a scenario over a grid of parameter values × seeds (a batch like `experiment`:
    /// parallel, resumable, a Slurm/Kubernetes job array), with a report per grid point.
    Sweep(sweep::SweepArgs),
    /// Simulate, then render the 3D view off-screen to a PNG (no window, no display).
    #[cfg(feature = "gui")]
    Snapshot(snapshot::SnapshotArgs),
    /// Open the lab window on a scenario (what running with no command does, with options).
    #[cfg(feature = "gui")]
    Lab(LabArgs),
    /// Write a robot (a robot file, a URDF, or a built-in robot's name) as a robot file (TOML:
    /// what a URDF compiles to, muscles and damage handles included) or as a URDF.
    Export(ExportArgs),
    /// Load every URDF of a folder, check it stands, run the full system on declared seeds, and
    /// write a table of what each robot did (gallery.md, gallery.json) and a snapshot of each.
    Gallery(gallery::GalleryArgs),
    /// List the built-in scenarios.
    Scenarios {
        /// Print the parameter reference instead: every numeric key with its range, unit, reason
        /// and defaults, as the README's Markdown table.
        #[arg(long)]
        reference: bool,
    },
}

/// Arguments of `export`.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// A robot file (.toml), a URDF (.urdf), or a built-in robot (`swimmer`, `quadruped`).
    pub robot: String,
    /// The format to write.
    #[arg(long, value_enum, default_value = "toml")]
    pub to: ExportFormat,
    /// Write here instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// What `export` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportFormat {
    /// A chaoslab robot file.
    Toml,
    /// A URDF.
    Urdf,
}

/// Reads a robot by built-in name or path (robot file or URDF), printing the import's notes.
pub fn load_robot(spec: &str) -> Result<crate::sim::model::spec::RobotSpec> {
    if let Some(text) = crate::scenario::builtin_robot(spec) {
        return Ok(crate::sim::model::spec::RobotSpec::parse(text, spec)?);
    }
    let path = Path::new(spec);
    let text = crate::files::read_named_text(path).map_err(|e| {
        let names: Vec<&str> = crate::scenario::BUILTIN_ROBOTS
            .iter()
            .map(|(n, _)| *n)
            .collect();
        anyhow::anyhow!(
            "`{spec}`: cannot read it: {e} (built-in robots: {})",
            names.join(", ")
        )
    })?;
    let access = crate::files::Access::for_file(path);
    let read = |p: &Path| access.read(p);
    let (robot, notes) =
        crate::lab::robot_from_text(&text, path, &read).map_err(anyhow::Error::msg)?;
    for note in notes {
        eprintln!("{}: {note}", path.display());
    }
    Ok(robot)
}

fn export(args: &ExportArgs) -> Result<()> {
    // The paper's robots are written from their models (the shipped files are these).
    let robot = match crate::sim::model::paper_robot(&args.robot) {
        Some(robot) => robot,
        None => load_robot(&args.robot)?,
    };
    let text = match args.to {
        ExportFormat::Toml => {
            let body = toml::to_string(&robot).context("writing the robot as TOML")?;
            format!(
                "# {} as a chaoslab robot file, written by `chaoslab export` from `{}`.\n{body}",
                robot.name, args.robot
            )
        }
        ExportFormat::Urdf => {
            crate::sim::model::urdf::export(&robot).map_err(anyhow::Error::msg)?
        }
    };
    match &args.out {
        Some(p) => std::fs::write(p, text).with_context(|| format!("writing `{}`", p.display())),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

/// Arguments of `lab`.
#[cfg(feature = "gui")]
#[derive(Debug, clap::Args)]
pub struct LabArgs {
    /// Built-in scenario name, or a path to a scenario or robot file (.toml) or a URDF.
    #[arg(default_value = "swimmer")]
    pub scenario: String,
    /// RNG seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Simulated seconds per wall second (0.01–1000), or `max` for as fast as possible.
    #[arg(long, default_value = "1")]
    pub speed: String,
    /// Override scenario keys (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Print fps, steps/s, the real-time factor and the per-frame costs once a second.
    #[arg(long)]
    pub perf_log: bool,
    /// Start with the plots panel hidden.
    #[arg(long)]
    pub no_plots: bool,
}

/// Loads a scenario by built-in name or `.toml` path, with `seed`, `cycles` and `--set` overrides.
pub fn load_scenario(
    spec: &str,
    seed: Option<u64>,
    cycles: Option<f64>,
    sets: &[String],
) -> Result<Scenario> {
    let mut overrides = Vec::new();
    if let Some(c) = cycles {
        overrides.push(format!("cycles={c:?}"));
    }
    overrides.extend(sets.iter().cloned());
    let looks_like_path = spec.ends_with(".toml")
        || spec.ends_with(".urdf")
        || spec.contains('/')
        || spec.contains('\\');
    let mut scenario = if !looks_like_path {
        let text = builtin(spec).with_context(|| {
            let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
            format!("unknown scenario `{spec}`: built-in scenarios are {}, or give a path to a .toml scenario or robot file or a .urdf", names.join(", "))
        })?;
        let s = Scenario::parse(text, spec, &overrides)?;
        // A built-in scenario is parsed from its text, so a robot_file path set over it would
        // be read by no one: refused rather than ignored.
        if let Some(file) = s.robot_file.as_deref().filter(|_| s.robot_spec.is_none()) {
            if crate::scenario::builtin_robot(file).is_none() {
                anyhow::bail!(
                    "`robot_file = {file:?}` cannot be set over the built-in scenario `{spec}`: \
                     run the robot file itself (`chaoslab run {file}`) or a scenario file that \
                     names it"
                );
            }
        }
        s
    } else {
        let path = Path::new(spec);
        let text = crate::files::read_named_text(path)
            .map_err(|e| anyhow::anyhow!("`{}`: cannot read it: {e}", path.display()))?;
        let access = crate::files::Access::for_file(path);
        let read = |p: &Path| access.read(p);
        let opened = crate::lab::scenario_from_text(&text, path, &overrides, &read)
            .map_err(anyhow::Error::msg)?;
        for note in &opened.notes {
            eprintln!("{}: {note}", path.display());
        }
        opened.scenario
    };
    // Set after parsing: a seed is any u64, and TOML's integers stop at 2⁶³ − 1.
    if let Some(s) = seed {
        scenario.seed = s;
    }
    Ok(scenario)
}

/// The most worker threads `--jobs` may ask for.
pub const MAX_JOBS: usize = 256;

/// The worker pool of `--jobs` (default: one thread per core), bounded with the flag named.
pub fn thread_pool(jobs: Option<usize>) -> Result<rayon::ThreadPool> {
    if let Some(n) = jobs {
        anyhow::ensure!(
            (1..=MAX_JOBS).contains(&n),
            "--jobs {n}: allowed 1 ≤ jobs ≤ {MAX_JOBS} (one per core is the fastest)"
        );
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .with_context(|| {
            format!(
                "--jobs {}: cannot start that many threads",
                jobs.unwrap_or(0)
            )
        })
}

/// Runs the parsed command line.
pub fn main_with(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Run(args)) => run::run(&args),
        Some(Command::Bench(args)) => bench::bench(&args),
        Some(Command::Experiment(args)) => experiment::experiment(&args),
        Some(Command::Sweep(args)) => sweep::sweep(&args),
        Some(Command::Converge(args)) => converge::converge(&args),
        Some(Command::Probe(args)) => converge::probe(&args),
        #[cfg(feature = "gui")]
        Some(Command::Snapshot(args)) => snapshot::snapshot(&args),
        #[cfg(feature = "gui")]
        Some(Command::Lab(args)) => {
            let speed = crate::app::parse_speed(&args.speed).map_err(anyhow::Error::msg)?;
            let scenario = load_scenario(&args.scenario, args.seed, None, &args.sets)?;
            crate::app::run_window(crate::app::LabStart {
                scenario,
                speed,
                perf_log: args.perf_log,
                plots: !args.no_plots,
            })
        }
        Some(Command::Export(args)) => export(&args),
        Some(Command::Gallery(args)) => gallery::gallery(&args),
        Some(Command::Scenarios { reference }) => {
            if reference {
                print!("{}", crate::scenario::parameter_reference());
                return Ok(());
            }
            for (name, text) in BUILTIN {
                let s = Scenario::parse(text, name, &[])?;
                println!("{name:24} {}", s.description);
            }
            Ok(())
        }
        None => open_lab(),
    }
}

#[cfg(feature = "gui")]
fn open_lab() -> Result<()> {
    let text = builtin("swimmer").context("the built-in swimmer scenario")?;
    crate::app::run_window(crate::app::LabStart {
        scenario: Scenario::parse(text, "swimmer", &[])?,
        speed: Some(1.0),
        perf_log: false,
        plots: true,
    })
}

#[cfg(not(feature = "gui"))]
fn open_lab() -> Result<()> {
    anyhow::bail!(
        "this build has no window (built without the `gui` feature). Headless commands:\n  \
         chaoslab run swimmer --cycles 200 --out out/demo\n  chaoslab bench\n  chaoslab scenarios"
    )
}

pub use crate::lab::folder_name;

/// Default output folder of a run.
pub fn default_out_dir(s: &Scenario) -> PathBuf {
    PathBuf::from("out").join(format!("{}-seed{}", folder_name(&s.name), s.seed))
}

/// The cycles the batch measures look back over: the behaviour class, the settle test (μ = 0
/// for this long) and the last-window speeds.
pub const MEASURED_CYCLES: f64 = crate::analysis::summary::SETTLE_CYCLES;

/// A warning for a batch whose runs are shorter than [`MEASURED_CYCLES`] (every run then reads
/// "unsettled" and its speeds cover fewer cycles than the report's headers say), or `None`.
pub fn short_run_warning(cycles: f64) -> Option<String> {
    (cycles < MEASURED_CYCLES).then(|| {
        format!(
            "warning: runs of {cycles} cycles are shorter than the {MEASURED_CYCLES} cycles the \
             behaviour class, the settle test and the last-100-cycle speeds look back over: every \
             run reads \"unsettled\" and the speeds cover the whole run; give --cycles ≥ \
             {MEASURED_CYCLES}"
        )
    })
}

/// `report` with `warning` as a bold paragraph under its title (its first line).
pub fn after_title(report: &str, warning: &str) -> String {
    match report.split_once("\n\n") {
        Some((title, rest)) => format!("{title}\n\n**{warning}**\n\n{rest}"),
        None => format!("**{warning}**\n\n{report}"),
    }
}
