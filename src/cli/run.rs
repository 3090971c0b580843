//! `chaoslab run`: one headless run with a progress bar, a decimated CSV time series and a JSON
//! summary. A blow-up stops the run within the step, keeps the CSV written so far and exits ≠ 0.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::sim::DT_S;
use crate::World;

/// Arguments of `run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Built-in scenario name (see `chaoslab scenarios`), or a path to a scenario or robot file
    /// (.toml) or a URDF.
    pub scenario: String,
    /// RNG seed (overrides the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run length in oscillator cycles (overrides the scenario's).
    #[arg(long)]
    pub cycles: Option<f64>,
    /// Override any scenario key, e.g. `--set controller.mu_c=0.3` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Output folder (default out/<scenario>-seed<N>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// CSV rows per simulated second.
    #[arg(long, default_value_t = 2.0)]
    pub csv_hz: f64,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

fn header(out: &mut impl Write, n_units: usize) -> std::io::Result<()> {
    write!(out, "time_s,cycle,E,E_d,mu,eta")?;
    for k in 1..=n_units {
        write!(out, ",theta_{k}")?;
    }
    for k in 1..=n_units {
        write!(out, ",sensor_{k}l,sensor_{k}r")?;
    }
    for k in 1..=n_units {
        for side in ["l", "r"] {
            write!(out, ",A_{k}{side},B_{k}{side}")?;
        }
    }
    writeln!(out, ",com_x,com_y,heading")
}

fn row(out: &mut impl Write, w: &World) -> std::io::Result<()> {
    let c = w.controller();
    write!(
        out,
        "{:.4},{:.4},{:.6e},{:.6e},{:.6e},{:.6e}",
        w.time_s(),
        w.cycle(),
        c.e(),
        c.e_d(),
        c.mu(),
        c.eta()
    )?;
    let n_units = c.n_osc() / 2;
    for k in 0..n_units {
        write!(out, ",{:.6}", w.body().joint(k).0)?;
    }
    for s in w.sensors() {
        write!(out, ",{s:.6}")?;
    }
    for i in 0..c.n_osc() {
        write!(out, ",{:.6},{:.6}", c.sam_a(i), c.sam_b(i))?;
    }
    let (com, _) = w.body().com();
    writeln!(
        out,
        ",{:.6},{:.6},{:.6}",
        com[0],
        com[1],
        w.body().heading_rad()
    )
}

pub use crate::analysis::runner::{simulate, simulate_until, summarize};

/// Above this estimated size of `series.csv` (bytes), `run` warns before it starts.
pub const CSV_WARN_BYTES: u64 = 1_000_000_000;

/// Moves the finished `series.csv` and `summary.json` from `staging` into `out_dir`: the old
/// summary goes first, so a summary present always belongs to the series beside it.
fn publish(staging: &Path, out_dir: &Path) -> Result<()> {
    let old_summary = out_dir.join("summary.json");
    if old_summary.exists() {
        std::fs::remove_file(&old_summary)
            .with_context(|| format!("cannot replace `{}`", old_summary.display()))?;
    }
    for name in ["series.csv", "summary.json"] {
        let (from, to) = (staging.join(name), out_dir.join(name));
        std::fs::rename(&from, &to)
            .with_context(|| format!("cannot move `{}` to `{}`", from.display(), to.display()))?;
    }
    std::fs::remove_dir(staging)
        .with_context(|| format!("cannot remove `{}`", staging.display()))?;
    Ok(())
}

/// Removes `.partial-PID` folders of runs that were killed (their process is gone; only where
/// `/proc` tells).
fn remove_stale_staging(out_dir: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(out_dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(|n| n.strip_prefix(".partial-")) else {
            continue;
        };
        if pid.parse::<u32>().is_ok() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// Runs the scenario and writes its files.
pub fn run(args: &RunArgs) -> Result<()> {
    anyhow::ensure!(
        args.csv_hz > 0.0 && args.csv_hz <= 400.0,
        "--csv-hz {} is out of range: allowed 0 < csv_hz ≤ 400",
        args.csv_hz
    );
    let scenario = super::load_scenario(&args.scenario, args.seed, args.cycles, &args.sets)?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| super::default_out_dir(&scenario));
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("cannot create output folder `{}`", out_dir.display()))?;
    // Everything is written into a private folder inside the output folder first and moved into
    // place at the end, so a killed run never leaves a new series beside an old summary.
    let staging = out_dir.join(format!(".partial-{}", std::process::id()));
    remove_stale_staging(&out_dir);
    std::fs::create_dir_all(&staging)
        .with_context(|| format!("cannot create `{}`", staging.display()))?;
    let final_csv = out_dir.join("series.csv");
    let csv_path = staging.join("series.csv");
    let cannot_write = || format!("cannot write `{}`", csv_path.display());
    let mut csv = BufWriter::new(File::create(&csv_path).with_context(cannot_write)?);
    let mut world = World::new(&scenario);
    header(&mut csv, world.body().n_units()).with_context(cannot_write)?;
    let every = ((1.0 / args.csv_hz) / DT_S).round().max(1.0) as u64;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(scenario.cycles.ceil() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} cycles  {msg}  ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut first_row = Vec::new();
    row(&mut first_row, &world)?;
    csv.write_all(&first_row).with_context(cannot_write)?;
    let rows = scenario.total_steps() / every;
    let estimate_bytes = rows.saturating_mul(first_row.len() as u64);
    if estimate_bytes > CSV_WARN_BYTES {
        eprintln!(
            "warning: series.csv will be about {:.1} GB ({rows} rows at --csv-hz {}); a lower --csv-hz writes less",
            estimate_bytes as f64 / 1e9,
            args.csv_hz
        );
    }
    let started = std::time::Instant::now();
    let (tracker, error) = simulate(&mut world, |world, i| {
        if (i + 1) % every == 0 {
            row(&mut csv, world).with_context(cannot_write)?;
        }
        if (i + 1) % 4096 == 0 {
            bar.set_position(world.cycle() as u64);
            let rate = (i + 1) as f64 / started.elapsed().as_secs_f64().max(1e-9);
            bar.set_message(format!(
                "{:.0} steps/s  μ {:.3}  E {:.4} m/s",
                rate,
                world.controller().mu(),
                world.controller().e()
            ));
        }
        Ok::<(), anyhow::Error>(())
    })?;
    csv.flush().with_context(cannot_write)?;
    drop(csv);
    bar.finish_and_clear();
    let summary = summarize(&world, &tracker, error.as_ref());
    let json_path = staging.join("summary.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&summary)? + "\n")
        .with_context(|| format!("cannot write `{}`", json_path.display()))?;
    publish(&staging, &out_dir)?;
    if let Some(e) = error {
        anyhow::bail!(
            "{e}; the series up to that step is in `{}`",
            final_csv.display()
        );
    }
    if !args.quiet {
        println!(
            "{}: {} steps in {:.1} s ({:.0} steps/s); settled_cycle {} at {} m/s; mean_speed_last100 {:.4} m/s; wrote {}",
            scenario.name,
            summary.steps,
            started.elapsed().as_secs_f64(),
            summary.steps as f64 / started.elapsed().as_secs_f64().max(1e-9),
            summary.settled_cycle.map_or("none".to_string(), |c| format!("{c:.0}")),
            summary.settled_speed_mps.map_or("-".to_string(), |v| format!("{v:.4}")),
            summary.mean_speed_last100,
            out_dir.display()
        );
    }
    Ok(())
}
