//! `chaoslab experiment`: batches of headless runs over seeds and conditions, in parallel (rayon),
//! each finished run appended as one JSON line in one write so an interrupted batch resumes
//! without losing or repeating a run (a cut last line is set aside in `runs.jsonl.partial`;
//! `manifest.json` refuses a resume with other settings, `.lock` a second process; a Slurm or
//! Kubernetes job array, or `--shard i/n`, runs one task's share and `--merge` the report: see
//! [`super::batch`]),
//! a CSV of per-run results and a markdown report beside the paper's numbers, with 95 %
//! intervals.
//!
//! The experiments themselves are listed in [`catalogue`] and reported by [`report`]; this module
//! runs them (one run, the traces for the figures, the batch).
//!
//! Experiments: `table1` (μ fixed at 0: which behaviours the swimmer falls into with SAM, the
//! paper's fixed gain 7.4 and the gain matched to SAM's settled one), `fig6` (without vs with chaotic search), `fig10` (SAM vs a fixed sensor gain: how long
//! the search takes), `fig11` (damaged fin, learning off/on), `fig13` (fin 4 damaged 200 cycles
//! after a settle on a fast gait: whether the search restarts and how soon it re-settles), `fig15` (quadruped, SAM × learning: how long a gait holds). Runs that
//! only need their settled behaviour stop once μ has stayed 0 for [`STOP_AFTER_MU0_CYCLES`].

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use rayon::prelude::*;

use super::batch::{self, BatchArgs};
pub use super::batch::{csv, Manifest, RunRecord};
use super::figures::{self, RunTrace, TimesOfRuns};
use crate::analysis::summary::{RunSummary, RunTracker, SETTLE_CYCLES};
use crate::sim::error::BlowUp;
use crate::World;

pub mod catalogue;
pub mod report;

pub use catalogue::*;
pub use report::*;

/// What happened around a [`SettleDamage`].
#[derive(Debug, Clone, Copy, Default)]
struct DamageOutcome {
    /// Cycle of the damage, if it came.
    damage_cycle: Option<f64>,
    /// First per-cycle check after the damage that found μ ≠ 0 (or a new μ = 0 stretch).
    rose_cycle: Option<f64>,
    /// Cycles from the damage to the start of the first 100-cycle μ = 0 stretch after μ rose.
    recovery_cycles: Option<f64>,
}

/// The most seeds per condition `--runs` may ask for.
pub const MAX_RUNS: u64 = 100_000;

/// Arguments of `experiment`.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// The experiment.
    pub which: Which,
    /// Seeds per condition (first_seed, first_seed + 1, …: N of them).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=MAX_RUNS))]
    pub runs: u64,
    /// The first seed (default 1). Confirmation runs use seeds never used before (EXPERIMENTS.md).
    #[arg(long, default_value_t = 1)]
    pub first_seed: u64,
    /// Override scenario keys in every condition (appended after the condition's own), e.g.
    /// `--set controller.mu_zero_rule=reset`. Record them with the results.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Cycles per run (default: the experiment's own, see EXPERIMENTS.md).
    #[arg(long)]
    pub cycles: Option<f64>,
    /// Output folder (runs.jsonl, runs.csv, report.md); default out/<experiment>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// fig13 only: the fastest gait of the body under test (m/s); the damage waits for a settled
    /// gait at least half as fast. Default: the default swimmer's, 0.0434 (README's lab table).
    #[arg(long, value_name = "M_PER_S")]
    pub fastest_mps: Option<f64>,
    /// Skip the PNG figures (which re-simulate one seed per condition for the traces of fig11,
    /// fig13 and fig15).
    #[arg(long)]
    pub no_figures: bool,
    /// Parallelism, job-array task, merge.
    #[command(flatten)]
    pub batch: BatchArgs,
}

/// Simulates one run of a condition to its end or its stop rule, calling `each_step` after
/// every step.
fn simulate_condition(
    c: &Condition,
    seed: u64,
    cycles: f64,
    each_step: impl FnMut(&World, u64) -> Result<()>,
) -> Result<(World, RunTracker, Option<BlowUp>, DamageOutcome)> {
    let cap = c.cap(cycles);
    let scenario = super::load_scenario(c.scenario, Some(seed), Some(cap), &c.sets)?;
    let mut world = World::new(&scenario);
    let stop = c.stop_after_mu0;
    let trigger = c.after_settle;
    let mut outcome = DamageOutcome::default();
    let cycle_s = scenario.controller.cycle_s();
    let (tracker, error) = super::run::simulate_until(
        &mut world,
        |w, t| {
            let now = t.last_cycle();
            if let Some(sd) = trigger {
                return settle_damage_check(&sd, &mut outcome, w, t, cap, cycle_s);
            }
            stop.is_some_and(|(len, not_before)| {
                t.zero_since()
                    .is_some_and(|since| since >= not_before && now - since >= len)
            })
        },
        each_step,
    )?;
    Ok((world, tracker, error, outcome))
}

/// The once-per-cycle rule of a [`SettleDamage`]: damages the body when a μ = 0 stretch has
/// lasted `after_mu0_cycles` on a fast enough gait (and enough of the run is left to watch),
/// then watches for μ leaving 0 and for the next settle. Returns true to stop the run.
fn settle_damage_check(
    sd: &SettleDamage,
    outcome: &mut DamageOutcome,
    world: &mut World,
    t: &RunTracker,
    cap_cycles: f64,
    cycle_s: f64,
) -> bool {
    let now = t.last_cycle();
    let Some(d) = outcome.damage_cycle else {
        if now > cap_cycles - sd.watch_cycles {
            return true; // too late to damage and still watch the recovery
        }
        let fast = t.zero_since().is_some_and(|since| {
            let whole = now.floor() as usize;
            now - since >= sd.after_mu0_cycles
                && t.mean_speed_between(whole.saturating_sub(100), whole, cycle_s)
                    .is_some_and(|v| v >= sd.min_speed_mps)
        });
        if fast {
            world.apply(&crate::sim::world::Command::Damage(sd.damage));
            outcome.damage_cycle = Some(now);
        }
        return false;
    };
    if outcome.rose_cycle.is_none() && t.zero_since().is_none_or(|since| since > d) {
        outcome.rose_cycle = Some(now);
    }
    if outcome.rose_cycle.is_some() {
        if let Some(since) = t.zero_since() {
            if now - since >= SETTLE_CYCLES {
                outcome.recovery_cycles = Some(since - d);
                return true;
            }
        }
    }
    now - d >= sd.watch_cycles
}

/// One run of a condition.
fn run_one(c: &Condition, seed: u64, cycles: f64) -> Result<RunRecord> {
    let (world, tracker, error, outcome) = simulate_condition(c, seed, cycles, |_, _| Ok(()))?;
    let summary = super::run::summarize(&world, &tracker, error.as_ref());
    let mut record = RunRecord {
        condition: c.name.to_string(),
        summary,
        damage_cycle: None,
        searched_within_100: None,
        recovery_cycles: None,
        speed_before_mps: None,
        speed_after_mps: None,
    };
    if c.after_settle.is_some() {
        let cycle_s = world.scenario().controller.cycle_s();
        if let Some(d) = outcome.damage_cycle {
            let d_whole = d.floor() as usize;
            record.damage_cycle = Some(d);
            record.searched_within_100 = Some(outcome.rose_cycle.is_some_and(|r| r - d <= 100.0));
            record.recovery_cycles = outcome.recovery_cycles;
            record.speed_before_mps =
                tracker.mean_speed_between(d_whole.saturating_sub(100), d_whole, cycle_s);
            record.speed_after_mps = Some(tracker.mean_speed_last(100, cycle_s));
        }
    }
    Ok(record)
}

/// Joint-angle samples per cycle in a [`RunTrace`].
pub const TRACE_SAMPLES_PER_CYCLE: usize = 16;

/// Re-simulates one run of a condition (bit for bit the run of its record, if the same build
/// made it) and records its trace for the figures; also returns the final state's digest.
pub fn trace_run(c: &Condition, seed: u64, cycles: f64) -> Result<(RunTrace, String, Option<f64>)> {
    let m = TRACE_SAMPLES_PER_CYCLE;
    let mut trace = RunTrace {
        samples_per_cycle: m,
        ..RunTrace::default()
    };
    let mut next_sample = 1.0;
    let mut next_cycle = 1.0;
    let (world, tracker, _, outcome) = simulate_condition(c, seed, cycles, |w, _| {
        let cycle = w.cycle();
        while cycle * m as f64 >= next_sample {
            trace.theta_rad.push(w.limb_angles());
            next_sample += 1.0;
        }
        if cycle >= next_cycle {
            trace.mu_per_cycle.push(w.controller().mu_eff());
            next_cycle += 1.0;
        }
        Ok(())
    })?;
    let cycle_s = world.scenario().controller.cycle_s();
    trace.speed_mps_per_cycle = tracker
        .com_per_cycle()
        .windows(2)
        .map(|p| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]) / cycle_s)
        .collect();
    Ok((trace, world.digest(), outcome.damage_cycle))
}

/// Writes the experiment's figures into `out_dir` (re-simulating the first seed of a condition
/// where a figure needs its trace) and returns their file names.
pub fn write_figures(
    which: Which,
    records: &[RunRecord],
    cycles: f64,
    out_dir: &Path,
    extra_sets: &[String],
    fastest_mps: f64,
) -> Result<Vec<String>> {
    use crate::analysis::classify::Behaviour;
    let conditions = which.conditions_with(extra_sets, fastest_mps);
    let present: Vec<&Condition> = conditions
        .iter()
        .filter(|c| !runs_of(records, c.name).is_empty())
        .collect();
    let mut written = Vec::new();
    let mut put = |name: &str| -> std::path::PathBuf {
        written.push(name.to_string());
        out_dir.join(name)
    };
    let title = |what: &str| format!("{}: {what}", which.name());
    if !which.classes().is_empty() {
        let bars: Vec<(String, [usize; 7])> = present
            .iter()
            .map(|c| {
                let rs = runs_of(records, c.name);
                let counts = std::array::from_fn(|b| in_class(&rs, Behaviour::ALL[b]).count());
                (c.name.to_string(), counts)
            })
            .collect();
        figures::behaviour_bars(
            &put("behaviours.png"),
            &title("behaviour over the last 100 cycles"),
            &bars,
        )?;
    }
    let cap = |c: &Condition| c.cap(cycles);
    let times_of = |c: &Condition, time: fn(&RunSummary) -> (Option<f64>, bool)| -> TimesOfRuns {
        let v = runs_of(records, c.name)
            .iter()
            .map(|r| time(&r.summary))
            .collect();
        (c.name.to_string(), v)
    };
    let searching: Vec<&&Condition> = present
        .iter()
        .filter(|c| c.stop_after_mu0.is_some())
        .collect();
    if !searching.is_empty() {
        let series: Vec<TimesOfRuns> = searching
            .iter()
            .map(|c| times_of(c, |s| (s.settled_cycle, s.settled_cycle.is_none())))
            .collect();
        let top = searching.iter().map(|c| cap(c)).fold(0.0, f64::max);
        figures::sorted_times(
            &put("settle_times.png"),
            &title("exploration time (first cycle of 100 with μ = 0), sorted"),
            "cycles to settle",
            &series,
            top,
            &format!("settled within {top:.0} cycles"),
        )?;
    }
    if which == Which::Fig15 {
        let series: Vec<TimesOfRuns> = present
            .iter()
            .map(|c| times_of(c, |s| (s.hold_cycles, s.hold_censored)))
            .map(|(name, v)| (name, v.into_iter().filter(|t| t.0.is_some()).collect()))
            .collect();
        figures::sorted_times(
            &put("hold_times.png"),
            &title("settled runs: cycles the gait keeps ≥ 50 % of its speed, sorted (hollow: still holding at the end)"),
            "hold (cycles)",
            &series,
            cycles,
            "lost the gait",
        )?;
    }
    // Traces of the first seed of each condition that needs one.
    let traced: Vec<&Condition> = match which {
        Which::Fig11 | Which::Fig13 | Which::Fig15 => present.clone(),
        _ => Vec::new(),
    };
    let traces: Vec<(String, u64, RunTrace, Option<f64>)> = traced
        .par_iter()
        .map(|c| {
            // fig13: the first seed that was damaged, if any.
            let runs = runs_of(records, c.name);
            let first = runs
                .iter()
                .copied()
                .filter(|r| c.after_settle.is_none() || r.damage_cycle.is_some())
                .min_by_key(|r| r.summary.seed)
                .or_else(|| runs.iter().copied().min_by_key(|r| r.summary.seed));
            let seed = first.map_or(1, |r| r.summary.seed);
            let (trace, digest, damage_cycle) = trace_run(c, seed, cycles)?;
            if first.is_some_and(|r| r.summary.digest != digest) {
                eprintln!(
                    "warning: {} seed {seed} re-simulated for its trace ends in another state than its record in runs.jsonl (made by another build?): the trace figures show the re-simulated run",
                    c.name
                );
            }
            Ok((c.name.to_string(), seed, trace, damage_cycle))
        })
        .collect::<Result<_>>()?;
    let mark = traces.iter().find_map(|t| t.3);
    for (name, seed, t, damage_cycle) in &traces {
        figures::phase_trace(
            &put(&format!("phase_{name}.png")),
            &title(&format!("{name}, seed {seed}: phase differences")),
            t,
            *damage_cycle,
        )?;
    }
    if !traces.is_empty() {
        let lines: Vec<(String, RunTrace)> = traces
            .iter()
            .map(|(n, s, t, _)| (format!("{n}, seed {s}"), t.clone()))
            .collect();
        figures::speed_traces(
            &put("speed.png"),
            &title("speed of one run per condition"),
            &lines,
            mark,
        )?;
    }
    Ok(written)
}

/// Runs the experiment, or this process's task of it, or (`--merge`) only its report.
pub fn experiment(args: &ExperimentArgs) -> Result<()> {
    anyhow::ensure!(args.runs >= 1, "--runs must be ≥ 1");
    let which = args.which;
    let cycles = args.cycles.unwrap_or(which.default_cycles());
    anyhow::ensure!(
        cycles.is_finite() && cycles > 0.0,
        "--cycles {cycles} is out of range: allowed > 0"
    );
    if let Some(v) = args.fastest_mps {
        anyhow::ensure!(
            which == Which::Fig13,
            "--fastest-mps is fig13's option (the speed its damage waits for): {} has no damage after a settle",
            which.name()
        );
        anyhow::ensure!(
            v.is_finite() && v > 0.0,
            "--fastest-mps {v} is out of range: allowed > 0 m/s"
        );
    }
    let fastest_mps = args.fastest_mps.unwrap_or(FIG13_FASTEST_MPS);
    super::thread_pool(args.batch.jobs)?;
    let warning = super::short_run_warning(cycles);
    if let Some(w) = &warning {
        eprintln!("{w}");
    }
    // Every condition's scenario must load before anything is written.
    for c in which.conditions_with(&args.sets, fastest_mps) {
        super::load_scenario(
            c.scenario,
            Some(args.first_seed),
            Some(c.cap(cycles)),
            &c.sets,
        )
        .with_context(|| format!("condition `{}`", c.name))?;
    }
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(which.name()));
    let manifest = Manifest {
        experiment: which.name().to_string(),
        cycles,
        sets: args.sets.clone(),
        grid: Vec::new(),
        options: args
            .fastest_mps
            .map(|v| format!("--fastest-mps {v}"))
            .into_iter()
            .collect(),
        version: env!("CARGO_PKG_VERSION").to_string(),
    };
    let last = args
        .first_seed
        .checked_add(args.runs - 1)
        .with_context(|| {
            format!(
                "--first-seed {} with --runs {}: the last seed would pass 2⁶⁴ − 1",
                args.first_seed, args.runs
            )
        })?;
    let conditions = which.conditions_with(&args.sets, fastest_mps);
    // The batch's items in their fixed order: conditions as listed, seeds ascending.
    let items: Vec<(&Condition, u64)> = conditions
        .iter()
        .flat_map(|c| (args.first_seed..=last).map(move |seed| (c, seed)))
        .collect();
    let Some(records) = batch::run_batch(
        &args.batch,
        &out_dir,
        &manifest,
        &items,
        |(c, seed)| (c.name.to_string(), *seed),
        |&(c, seed)| run_one(c, seed, cycles),
    )?
    else {
        return Ok(());
    };
    let csv_path = out_dir.join("runs.csv");
    std::fs::write(&csv_path, csv(&records))
        .with_context(|| format!("cannot write `{}`", csv_path.display()))?;
    let mut report = report(which, &records, cycles, fastest_mps);
    if let Some(w) = &warning {
        report = super::after_title(&report, w);
    }
    let report_path = out_dir.join("report.md");
    std::fs::write(&report_path, &report)
        .with_context(|| format!("cannot write `{}`", report_path.display()))?;
    print!("{report}");
    if !args.no_figures {
        let figs = write_figures(which, &records, cycles, &out_dir, &args.sets, fastest_mps)?;
        println!("\nFigures in {}: {}", out_dir.display(), figs.join(", "));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// fig13's protocol on seed 10 (not a confirmation seed): the damage comes no sooner than 200
    /// cycles after the first settle, on a fast gait (a μ = 0 stretch on a gait of at least half
    /// the fastest that has lasted 200 cycles), the search restarts, and the run stops once the
    /// next stretch has lasted 100 cycles, or when the watch after the damage ends.
    #[test]
    fn fig13_damages_200_cycles_after_a_fast_settle_and_stops_once_resettled() {
        let c = &Which::Fig13.conditions()[0];
        let r = run_one(c, 10, Which::Fig13.default_cycles()).expect("run");
        let settled = r.summary.settled_cycle.expect("settles before the damage");
        let d = r.damage_cycle.expect("damaged");
        assert!(
            d >= settled + FIG13_AFTER_SETTLE_CYCLES - 1.5,
            "settled at {settled}, damaged at {d}"
        );
        let before = r.speed_before_mps.expect("speed before");
        assert!(before >= 0.5 * FIG13_FASTEST_MPS, "{before} m/s");
        assert_eq!(r.searched_within_100, Some(true));
        let end = match r.recovery_cycles {
            Some(rec) => {
                assert!(rec > 0.0 && rec <= FIG13_RECOVER_WITHIN_CYCLES, "{rec}");
                d + rec + SETTLE_CYCLES
            }
            None => d + FIG13_WATCH_CYCLES,
        };
        assert!(
            (r.summary.cycles - end).abs() <= 1.5,
            "stopped at {} (damage {d}, re-settle {:?} after it)",
            r.summary.cycles,
            r.recovery_cycles
        );
        // A run whose damage could not be watched for long enough is never damaged.
        let short = run_one(c, 10, FIG13_WATCH_CYCLES + 100.0).expect("run");
        assert_eq!(short.damage_cycle, None);
        assert!(short.summary.cycles <= 101.5, "{}", short.summary.cycles);
    }

    /// `--fastest-mps` moves fig13's threshold (half of it) and no other condition; with a speed
    /// no gait reaches, seed 10's fast settle (damaged under the default above) is never damaged.
    #[test]
    fn fig13_waits_for_half_the_fastest_gait_it_is_given() {
        let c = &Which::Fig13.conditions_with(&[], 1.0)[0];
        assert_eq!(c.after_settle.map(|sd| sd.min_speed_mps), Some(0.5));
        assert!(Which::Fig11
            .conditions_with(&[], 1.0)
            .iter()
            .all(|c| c.after_settle.is_none()));
        let r = run_one(c, 10, Which::Fig13.default_cycles()).expect("run");
        assert_eq!(r.damage_cycle, None);
    }
}
