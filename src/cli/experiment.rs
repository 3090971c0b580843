//! `chaoslab experiment`: batches of headless runs over seeds and conditions, in parallel (rayon),
//! each finished run appended as one JSON line so an interrupted batch resumes without losing or
//! repeating a run, and a markdown table of the result.
//!
//! Experiments so far: `fig15` — the quadruped with SAM off/on × learning off/on (paper Fig. 15):
//! after the first settle, how many cycles the gait keeps ≥ 50 % of its settled speed.

use std::collections::BTreeSet;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Mutex;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::analysis::summary::RunSummary;
use crate::World;

/// Which experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Which {
    /// Quadruped: SAM off/on × learning off/on; how long each settled gait holds.
    Fig15,
}

/// Arguments of `experiment`.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// The experiment.
    pub which: Which,
    /// Seeds per condition (1..=N).
    #[arg(long, default_value_t = 10)]
    pub runs: u64,
    /// Parallel runs (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Cycles per run.
    #[arg(long, default_value_t = 1500.0)]
    pub cycles: f64,
    /// Output folder (runs.jsonl, report.md).
    #[arg(long, default_value = "out/fig15")]
    pub out: PathBuf,
}

/// One finished run of an experiment.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunRecord {
    /// Condition name, e.g. `sam_on_learning_on`.
    pub condition: String,
    /// The run's summary.
    pub summary: RunSummary,
}

/// The four conditions of Fig. 15: (name, sam, learning).
pub const FIG15_CONDITIONS: [(&str, bool, bool); 4] = [
    ("sam_off_learning_off", false, false),
    ("sam_off_learning_on", false, true),
    ("sam_on_learning_off", true, false),
    ("sam_on_learning_on", true, true),
];

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// The markdown table of Fig. 15 from finished runs.
pub fn fig15_report(records: &[RunRecord], cycles: f64) -> String {
    let mut out = String::from(
        "| condition | runs | settled | hold ≥ 500 cycles | median hold (cycles, settled runs) | still holding at the end | median settled speed (m/s) |\n|---|---|---|---|---|---|---|\n",
    );
    for (name, _, _) in FIG15_CONDITIONS {
        let rs: Vec<&RunSummary> = records
            .iter()
            .filter(|r| r.condition == name)
            .map(|r| &r.summary)
            .collect();
        let settled: Vec<&&RunSummary> = rs.iter().filter(|s| s.hold_cycles.is_some()).collect();
        let mut holds: Vec<f64> = settled.iter().filter_map(|s| s.hold_cycles).collect();
        let long = holds.iter().filter(|&&h| h >= 500.0).count();
        let censored = settled.iter().filter(|s| s.hold_censored).count();
        let mut speeds: Vec<f64> = settled.iter().filter_map(|s| s.settled_speed_mps).collect();
        let fmt = |v: Option<f64>, p: usize| v.map_or("—".to_string(), |x| format!("{x:.p$}"));
        out += &format!(
            "| {name} | {} | {} | {long} | {} | {censored} | {} |\n",
            rs.len(),
            settled.len(),
            fmt(median(&mut holds), 0),
            fmt(median(&mut speeds), 4)
        );
    }
    out += &format!(
        "\nRuns of {cycles} cycles; a hold still going at the end counts its length so far.\n"
    );
    out
}

/// Runs the experiment.
pub fn experiment(args: &ExperimentArgs) -> Result<()> {
    anyhow::ensure!(args.runs >= 1, "--runs must be ≥ 1");
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create `{}`", args.out.display()))?;
    let jsonl = args.out.join("runs.jsonl");
    let mut records: Vec<RunRecord> = Vec::new();
    if jsonl.exists() {
        let text = std::fs::read_to_string(&jsonl)
            .with_context(|| format!("cannot read `{}`", jsonl.display()))?;
        for (i, line) in text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            let r: RunRecord = serde_json::from_str(line).with_context(|| {
                format!("`{}` line {}: not a run record", jsonl.display(), i + 1)
            })?;
            records.push(r);
        }
    }
    let done: BTreeSet<(String, u64)> = records
        .iter()
        .map(|r| (r.condition.clone(), r.summary.seed))
        .collect();
    let mut todo = Vec::new();
    for (name, sam, learning) in FIG15_CONDITIONS {
        for seed in 1..=args.runs {
            if !done.contains(&(name.to_string(), seed)) {
                todo.push((name, sam, learning, seed));
            }
        }
    }
    let bar = ProgressBar::new(todo.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} runs  ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&jsonl)
        .with_context(|| format!("cannot write `{}`", jsonl.display()))?;
    let file = Mutex::new(file);
    let new_records = Mutex::new(Vec::new());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0))
        .build()?;
    pool.install(|| {
        todo.par_iter()
            .try_for_each(|&(name, sam, learning, seed)| -> Result<()> {
                let sets = [
                    format!("controller.sam={sam}"),
                    format!("controller.learning={learning}"),
                ];
                let scenario =
                    super::load_scenario("quadruped", Some(seed), Some(args.cycles), &sets)?;
                let mut world = World::new(&scenario);
                let (tracker, error) = super::run::simulate(&mut world, |_, _| Ok(()))?;
                let summary = super::run::summarize(&world, &tracker, error.as_ref());
                let record = RunRecord {
                    condition: name.to_string(),
                    summary,
                };
                let line = serde_json::to_string(&record)?;
                {
                    let mut f = file
                        .lock()
                        .map_err(|_| anyhow::anyhow!("results file lock poisoned"))?;
                    writeln!(f, "{line}")?;
                    f.flush()?;
                }
                new_records
                    .lock()
                    .map_err(|_| anyhow::anyhow!("lock poisoned"))?
                    .push(record);
                bar.inc(1);
                Ok(())
            })
    })?;
    bar.finish_and_clear();
    records.extend(
        new_records
            .into_inner()
            .map_err(|_| anyhow::anyhow!("lock poisoned"))?,
    );
    records.sort_by(|a, b| {
        (a.condition.as_str(), a.summary.seed).cmp(&(b.condition.as_str(), b.summary.seed))
    });
    let report = fig15_report(&records, args.cycles);
    std::fs::write(args.out.join("report.md"), &report)?;
    print!("{report}");
    Ok(())
}
