//! `chaoslab converge`: the one engine's numerical settings against a fine reference (the same
//! engine at 16 sub-steps), as a cost × error table: the swimmer's probes by default, the
//! quadruped's with `--quadruped`, any robot file's or URDF's with `--robot`. For each setting it runs the closed-loop probes of [`crate::analysis::convergence`]
//! (bound antiphase drift at μ = 0, damaged-fin bending at μ = 0) on the given seeds and the
//! prescribed frog-like stroke, and prints the errors against the reference setting with the
//! steps per second each run achieved. Wall-clock timing lives here, never in the core.

use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use rayon::prelude::*;

use crate::analysis::convergence::{self, ClosedLoopOutcome, FROG};
use crate::Scenario;

/// Arguments of `converge`.
#[derive(Debug, Args)]
pub struct ConvergeArgs {
    /// Seeds of the closed-loop probes (comma-separated).
    #[arg(long, default_value = "1,2", value_delimiter = ',')]
    pub seeds: Vec<u64>,
    /// Cycles of each closed-loop probe (the last 100 are measured).
    #[arg(long, default_value_t = 300.0)]
    pub cycles: f64,
    /// A setting to compare, as `label:key=value,key=value` (repeatable): bare keys are the
    /// one engine's (`engine.*`: `kind`, `physics_substeps`, `contact_iterations`,
    /// `contact_tolerance_m_s`, `implicit_muscles`); keys that start with `controller.`,
    /// `swimmer.` or `quadruped.` are taken as named (`k2:controller.update_every_steps=2`).
    /// Without any, a built-in list: the engine at 1, 2 and 4 sub-steps, and with explicit
    /// muscles.
    #[arg(long = "setting")]
    pub settings: Vec<String>,
    /// The reference setting, in the same form. The default steps the controller every physics
    /// step (`controller.update_every_steps=1`); the other settings run at the scenario's own
    /// (the swimmer's 8, the quadruped's 4) unless they name it.
    #[arg(long, default_value = DEFAULT_REFERENCE)]
    pub reference: String,
    /// Extra overrides for every run (`--set controller.mu_zero_rule="reset"`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Only the prescribed strokes (frog-like, and bound antiphase with fin 4 at 10 %): no
    /// closed-loop probes. Fast; for screening joint models and sub-steps.
    #[arg(long)]
    pub prescribed_only: bool,
    /// The quadruped instead: a prescribed trot and the closed-loop probe at each setting,
    /// default list the engine at 1 and 2 sub-steps and the reference engine, rapier, at 16
    /// iterations (`kind="rapier",quadruped.solver_iterations=16`), against the engine at 16
    /// sub-steps.
    #[arg(long)]
    pub quadruped: bool,
    /// A ground robot file or URDF instead: the closed-loop probe at each engine setting
    /// (settings `label:key=value,…` with the `engine.*` keys `kind`, `physics_substeps`,
    /// `contact_iterations`, `contact_tolerance_m_s`, `implicit_muscles`, the controller's
    /// `update_every_steps`, or rapier's `solver_iterations`; default
    /// the reduced engine at 1, 2, 4 and the control 32 sub-steps and rapier at 16 iterations,
    /// against the reduced engine at 16 sub-steps), compared as distributions over the seeds
    /// (EXPERIMENTS.md, Stages U1 and E1). A run that trips the plausibility guard is reported
    /// and counts as failing.
    #[arg(long, value_name = "ROBOT")]
    pub robot: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
}

fn converge_quadruped(args: &ConvergeArgs) -> Result<()> {
    // The controller at the paper's step in the reference, as in Stages 0Q2–0Q5 (the
    // scenario's own is 4).
    let mut list = vec![args.reference.clone()];
    if args.settings.is_empty() {
        list.extend(
            [
                "sub1:physics_substeps=1",
                "sub2:physics_substeps=2",
                "rapier-it16:kind=\"rapier\",quadruped.solver_iterations=16",
            ]
            .map(String::from),
        );
    } else {
        list.extend(args.settings.iter().cloned());
    }
    // Every setting is loaded and checked before anything runs.
    let mut loaded = Vec::with_capacity(list.len());
    for text in &list {
        let setting = parse_setting(text)?;
        let mut sets = args.sets.clone();
        sets.extend(setting.sets.iter().cloned());
        let scenario = super::load_scenario("quadruped", Some(1), None, &sets)
            .with_context(|| format!("setting `{}`", setting.label))?;
        loaded.push((setting.label, scenario));
    }
    println!(
        "| setting | steps/s | trot m/cycle (rel. to {}) | max joint-range excess (rad) |",
        list[0].split(':').next().unwrap_or("")
    );
    println!("|---|---|---|---|");
    let mut reference = None;
    for (label, scenario) in &loaded {
        let started = Instant::now();
        let o = convergence::prescribed_trot(scenario, 2.0, 12);
        let steps = 12.0 * 8.13 * 0.4 / crate::sim::DT_S;
        let r = *reference.get_or_insert(o.per_cycle_m);
        println!(
            "| {} | {:.0} | {:.4} ({:+.1} %) | {:.3} |",
            label,
            steps / started.elapsed().as_secs_f64().max(1e-9),
            o.per_cycle_m,
            100.0 * (o.per_cycle_m / r - 1.0),
            o.max_limit_excess_rad
        );
    }
    if args.prescribed_only {
        return Ok(());
    }
    anyhow::ensure!(!args.seeds.is_empty(), "--seeds: give at least one seed");
    anyhow::ensure!(
        args.cycles >= 110.0 && args.cycles <= 1e5,
        "--cycles {} is out of range: allowed 110 ≤ cycles ≤ 1e5 (the last 100 are measured)",
        args.cycles
    );
    println!(
        "\nClosed loop (μ = 0, SAM on, search and learning off; {} cycles, last 100 measured), seeds {:?}:\n",
        args.cycles, args.seeds
    );
    println!(
        "| setting | steps/s | speed per seed, m/s (rel. to {}) | median |rel.| | hip phases 1–2, 1–3, 1–4 (π) per seed | max joint-range excess (rad) |",
        list[0].split(':').next().unwrap_or("")
    );
    println!("|---|---|---|---|---|---|");
    let pool = super::thread_pool(args.jobs)?;
    let mut reference: Option<Vec<f64>> = None;
    let mut distribution = Vec::new();
    for text in &list {
        let setting = parse_setting(text)?;
        let mut sets = args.sets.clone();
        sets.extend(setting.sets.iter().cloned());
        sets.extend(MU0_PROBE.map(String::from));
        let started = Instant::now();
        let outs: Vec<(ClosedLoopOutcome, f64)> = pool.install(|| {
            args.seeds
                .par_iter()
                .map(|&seed| -> Result<(ClosedLoopOutcome, f64)> {
                    let s = super::load_scenario("quadruped", Some(seed), Some(args.cycles), &sets)
                        .with_context(|| format!("setting `{}`", setting.label))?;
                    let o = convergence::closed_loop(&s, 100)?;
                    let e = o.max_limit_excess_rad;
                    Ok((o, e))
                })
                .collect::<Result<_>>()
        })?;
        let steps: u64 = outs.iter().map(|(o, _)| o.steps).sum();
        let speeds: Vec<f64> = outs.iter().map(|(o, _)| o.mean_speed_mps).collect();
        let r = reference.get_or_insert_with(|| speeds.clone()).clone();
        distribution.push((
            setting.label.clone(),
            convergence::median(&speeds),
            convergence::ks_statistic(&speeds, &r),
            outs.iter().map(|(_, e)| *e).fold(0.0, f64::max),
        ));
        let mut rel: Vec<f64> = speeds
            .iter()
            .zip(&r)
            .map(|(v, r)| convergence::relative_error(*v, *r))
            .collect();
        rel.sort_by(f64::total_cmp);
        let median = if rel.len() % 2 == 1 {
            rel[rel.len() / 2]
        } else {
            0.5 * (rel[rel.len() / 2 - 1] + rel[rel.len() / 2])
        };
        let per_seed = speeds
            .iter()
            .zip(&r)
            .map(|(v, r)| format!("{v:.4} ({:+.1} %)", 100.0 * (v / r - 1.0)))
            .collect::<Vec<_>>()
            .join("; ");
        let hips = outs
            .iter()
            .map(|(o, _)| phases(o))
            .collect::<Vec<_>>()
            .join("; ");
        let excess = outs.iter().map(|(_, e)| *e).fold(0.0, f64::max);
        println!(
            "| {} | {:.0} | {per_seed} | {:.1} % | {hips} | {excess:.3} |",
            setting.label,
            // Per core: all steps over the wall time and the threads that ran them.
            steps as f64
                / started.elapsed().as_secs_f64().max(1e-9)
                / pool.current_num_threads().min(args.seeds.len()).max(1) as f64,
            100.0 * median
        );
    }
    print_distribution(&distribution, args.seeds.len());
    Ok(())
}

/// The distributional comparison over all seeds (EXPERIMENTS.md, Stage 0Q2): per setting the
/// median speed, its ratio to the reference's, the two-sample KS statistic against the reference
/// with its α = 0.05 critical value, and the largest joint-range excess.
fn print_distribution(rows: &[(String, f64, f64, f64)], seeds: usize) {
    let Some((_, reference_median, _, _)) = rows.first() else {
        return;
    };
    let critical = convergence::ks_critical_05(seeds, seeds);
    println!(
        "\nDistribution over the {seeds} seeds (KS critical value at α = 0.05: {critical:.3}):\n"
    );
    println!("| setting | median speed (m/s) | median / reference | KS D | max joint-range excess (rad) |");
    println!("|---|---|---|---|---|");
    for (label, median, d, excess) in rows {
        println!(
            "| {label} | {median:.4} | {:.3} | {d:.3}{} | {excess:.3} |",
            median / reference_median.abs().max(1e-12),
            if *d > critical { " (differs)" } else { "" }
        );
    }
}

/// The closed-loop probes' controller: μ fixed at 0, search and learning off (SAM as set).
const MU0_PROBE: [&str; 3] = [
    "controller.search=false",
    "controller.mu_fixed=0.0",
    "controller.learning=false",
];

/// The paper's robots' reference: the one engine at 16 sub-steps of dt/16, the controller at
/// the paper's step, as in Stage 0 (the built-in swimmer's own is 8: Stage 0S1; the
/// quadruped's 4: Stage 0Q5).
const DEFAULT_REFERENCE: &str = "sub16:physics_substeps=16,controller.update_every_steps=1";

const BUILTIN: &[&str] = &[
    "sub1:physics_substeps=1",
    "sub2:physics_substeps=2",
    "sub4:physics_substeps=4",
    "explicit:implicit_muscles=false",
];

struct Setting {
    label: String,
    sets: Vec<String>,
}

/// The `events` override that cuts fin 4 to `fraction` of its length at `cycle` (the paper's
/// damage from the start: `fin4_damaged_at(0.0, 0.1)`).
fn fin4_damaged_at(cycle: f64, fraction: f64) -> String {
    format!(
        "events=[{{ at_cycle = {cycle:?}, damage = {{ kind = \"shorten_fin\", arm = 4, fraction = {fraction:?} }} }}]"
    )
}

/// Parses `label:key=value,key=value`: bare keys are the engine's (`engine.`), keys of the
/// controller and of the paper's robots' sections are taken as named.
fn parse_setting(text: &str) -> Result<Setting> {
    parse_setting_with(text, "engine.")
}

/// Parses `label:key=value,key=value`, each key not of the controller, the engine or the
/// paper's robots' sections prefixed by `prefix`.
fn parse_setting_with(text: &str, prefix: &str) -> Result<Setting> {
    let (label, keys) = text
        .split_once(':')
        .with_context(|| format!("--setting `{text}`: expected label:key=value,key=value"))?;
    let sets = keys
        .split(',')
        .filter(|k| !k.trim().is_empty())
        .map(|k| {
            let k = k.trim();
            if ["controller.", "engine.", "swimmer.", "quadruped."]
                .iter()
                .any(|p| k.starts_with(p))
            {
                k.to_string()
            } else {
                format!("{prefix}{k}")
            }
        })
        .collect();
    Ok(Setting {
        label: label.to_string(),
        sets,
    })
}

/// One setting's measurements.
struct Row {
    label: String,
    ba: Vec<ClosedLoopOutcome>,
    damaged: Vec<ClosedLoopOutcome>,
    frog: convergence::PrescribedOutcome,
    ba_damaged: convergence::PrescribedOutcome,
    steps_per_s: f64,
}

fn measure(setting: &Setting, args: &ConvergeArgs) -> Result<Row> {
    let mut sets = args.sets.clone();
    sets.extend(setting.sets.iter().cloned());
    sets.extend(MU0_PROBE.map(String::from));
    let mut damaged_sets = sets.clone();
    damaged_sets.push(fin4_damaged_at(0.0, 0.1));
    let started = Instant::now();
    let mut steps = 0u64;
    let (mut ba, mut damaged) = (Vec::new(), Vec::new());
    for &seed in args.seeds.iter().filter(|_| !args.prescribed_only) {
        let s = super::load_scenario("swimmer", Some(seed), Some(args.cycles), &sets)?;
        let o = convergence::closed_loop(&s, 100)?;
        steps += o.steps;
        ba.push(o);
        let s = super::load_scenario("swimmer", Some(seed), Some(args.cycles), &damaged_sets)?;
        let o = convergence::closed_loop(&s, 100)?;
        steps += o.steps;
        damaged.push(o);
    }
    let body = super::load_scenario("swimmer", Some(1), None, &sets)?;
    let frog = convergence::prescribed_strokes_of(&mut body.body(), FROG, 2.0, 12, 1.0);
    let ba_damaged = convergence::prescribed_strokes_of(
        &mut body.body(),
        convergence::BOUND_ANTIPHASE,
        2.0,
        12,
        0.1,
    );
    steps += 2 * (12.0 * 8.13 * 0.8 / crate::sim::DT_S).round() as u64;
    Ok(Row {
        label: setting.label.clone(),
        ba,
        damaged,
        frog,
        ba_damaged,
        steps_per_s: steps as f64 / started.elapsed().as_secs_f64().max(1e-9),
    })
}

fn phases(o: &ClosedLoopOutcome) -> String {
    o.phase_diffs_pi
        .iter()
        .map(|p| p.map_or("—".to_string(), |v| format!("{v:.2}")))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `converge --robot`: a file robot's solver iterations, as distributions over seeds.
fn converge_robot(args: &ConvergeArgs, robot: &str) -> Result<()> {
    anyhow::ensure!(!args.seeds.is_empty(), "--seeds: give at least one seed");
    anyhow::ensure!(
        args.cycles >= 110.0 && args.cycles <= 1e5,
        "--cycles {} is out of range: allowed 110 ≤ cycles ≤ 1e5 (the last 100 are measured)",
        args.cycles
    );
    let mut list = vec![if args.reference == DEFAULT_REFERENCE {
        "sub16:physics_substeps=16".to_string()
    } else {
        args.reference.clone()
    }];
    if args.settings.is_empty() {
        list.extend(
            [
                "sub1:physics_substeps=1",
                "sub2:physics_substeps=2",
                "sub4:physics_substeps=4",
                "sub32:physics_substeps=32",
                "rapier-it16:kind=rapier,solver_iterations=16",
            ]
            .map(String::from),
        );
    } else {
        list.extend(args.settings.iter().cloned());
    }
    let list: Vec<(String, Vec<(String, String)>)> = list
        .iter()
        .map(|t| robot_setting(t))
        .collect::<Result<_>>()?;
    // The probe's keys first, so that `--set` can change them (e.g. μ fixed at μ_c).
    let mut sets: Vec<String> = MU0_PROBE.map(String::from).to_vec();
    sets.extend(args.sets.iter().cloned());
    let base = super::load_scenario(robot, None, Some(args.cycles), &sets)?;
    // Each setting's scenario, checked before any run.
    let scenarios: Vec<(String, Scenario)> = list
        .iter()
        .map(|(label, keys)| Ok((label.clone(), setting_scenario(&base, label, keys)?)))
        .collect::<Result<_>>()?;
    println!(
        "Closed loop of `{robot}` ({}; {} cycles, last 100 measured), seeds {:?}:\n",
        if base.controller.mu_fixed > 0.0 {
            format!(
                "μ fixed at {}, search and learning off",
                base.controller.mu_fixed
            )
        } else {
            "μ = 0, SAM on, search and learning off".to_string()
        },
        args.cycles,
        args.seeds
    );
    println!(
        "| setting | steps/s per core | speed per seed, m/s | max joint-range excess (rad) | tripped the guard |"
    );
    println!("|---|---|---|---|---|");
    let pool = super::thread_pool(args.jobs)?;
    let mut distribution = Vec::new();
    for (label, scenario) in &scenarios {
        let started = Instant::now();
        let outs: Vec<std::result::Result<ClosedLoopOutcome, String>> = pool.install(|| {
            args.seeds
                .par_iter()
                .map(|&seed| {
                    let mut s = scenario.clone();
                    s.seed = seed;
                    convergence::closed_loop(&s, 100).map_err(|e| format!("seed {seed}: {e}"))
                })
                .collect()
        });
        let steps: u64 = outs.iter().flatten().map(|o| o.steps).sum();
        // A tripped run has no speed; it counts as failing (c) through an infinite excess.
        let speeds: Vec<f64> = outs
            .iter()
            .map(|o| o.as_ref().map_or(f64::NAN, |o| o.mean_speed_mps))
            .collect();
        let excess = outs
            .iter()
            .map(|o| o.as_ref().map_or(f64::INFINITY, |o| o.max_limit_excess_rad))
            .fold(0.0, f64::max);
        let tripped: Vec<&String> = outs.iter().filter_map(|o| o.as_ref().err()).collect();
        let finite: Vec<f64> = speeds.iter().copied().filter(|v| v.is_finite()).collect();
        distribution.push((label.clone(), finite, excess));
        println!(
            "| {label} | {:.0} | {} | {excess:.3} | {} |",
            steps as f64
                / started.elapsed().as_secs_f64().max(1e-9)
                / pool.current_num_threads().min(args.seeds.len()).max(1) as f64,
            speeds
                .iter()
                .map(|v| format!("{v:.4}"))
                .collect::<Vec<_>>()
                .join(" "),
            if tripped.is_empty() {
                "none".to_string()
            } else {
                tripped
                    .iter()
                    .map(|t| t.as_str())
                    .collect::<Vec<_>>()
                    .join("; ")
            }
        );
    }
    let reference = distribution
        .first()
        .map(|d| d.1.clone())
        .unwrap_or_default();
    let rows: Vec<(String, f64, f64, f64)> = distribution
        .iter()
        .map(|(label, speeds, excess)| {
            (
                label.clone(),
                convergence::median(speeds),
                convergence::ks_statistic(speeds, &reference),
                *excess,
            )
        })
        .collect();
    print_distribution(&rows, args.seeds.len());
    Ok(())
}

/// `base` under one `converge --robot` setting's keys (engine keys, `update_every_steps`,
/// rapier's `solver_iterations`), validated.
fn setting_scenario(base: &Scenario, label: &str, keys: &[(String, String)]) -> Result<Scenario> {
    use crate::sim::model::spec::Environment;
    let mut s = base.clone();
    for (key, value) in keys {
        // The forms `--setting`'s help names for every mode: `engine.k` and
        // `controller.update_every_steps` are the bare keys.
        let key = key.strip_prefix("engine.").unwrap_or(key);
        let key = match key {
            "controller.update_every_steps" => "update_every_steps",
            "quadruped.solver_iterations" => "solver_iterations",
            k => k,
        };
        if key == "update_every_steps" {
            s.controller.update_every_steps = value
                .parse::<u32>()
                .ok()
                .filter(|n| (1..=16).contains(n))
                .with_context(|| {
                    format!("setting `{label}`: update_every_steps={value}: allowed 1 ≤ k ≤ 16")
                })?;
            continue;
        }
        if key == "solver_iterations" {
            let n = value
                .parse::<usize>()
                .ok()
                .filter(|n| (1..=64).contains(n))
                .with_context(|| {
                    format!("setting `{label}`: solver_iterations={value}: allowed 1 ≤ N ≤ 64")
                })?;
            match s.robot_spec.as_mut().map(|r| &mut r.environment) {
                Some(Environment::Ground {
                    solver_iterations, ..
                }) => *solver_iterations = n,
                // The paper's quadruped from its parameters.
                None => s.quadruped.solver_iterations = n,
                Some(Environment::Fluid { .. }) => {}
            }
            continue;
        }
        let text = format!("{key} = {value}");
        let table: toml::Table = toml::from_str(&text)
            .with_context(|| format!("setting `{label}`: `{text}` is not a TOML value"))?;
        let mut engine = toml::Value::try_from(s.engine)?;
        if let (Some(t), Some((k, v))) = (engine.as_table_mut(), table.into_iter().next()) {
            anyhow::ensure!(
                t.contains_key(&k),
                "setting `{label}`: unknown key `{k}` (engine keys: kind, physics_substeps, contact_iterations, contact_tolerance_m_s, implicit_muscles; the controller's update_every_steps; or solver_iterations for rapier)"
            );
            t.insert(k, v);
        }
        s.engine = engine
            .try_into()
            .with_context(|| format!("setting `{label}`: `{text}`"))?;
    }
    s.validate()
        .map_err(|e| anyhow::anyhow!("setting `{label}`: {e}"))?;
    Ok(s)
}

/// A file robot's setting `label:key=value,…`: engine keys (`kind`, `physics_substeps`,
/// `contact_iterations`, `contact_tolerance_m_s`, `implicit_muscles`), the controller's
/// `update_every_steps`, or rapier's `solver_iterations`.
fn robot_setting(text: &str) -> Result<(String, Vec<(String, String)>)> {
    let (label, rest) = text
        .split_once(':')
        .with_context(|| format!("setting `{text}`: expected label:key=value,…"))?;
    let keys = rest
        .split(',')
        .map(|kv| {
            let (k, v) = kv
                .split_once('=')
                .with_context(|| format!("setting `{text}`: `{kv}` is not key=value"))?;
            let v = v.trim();
            // A bare word (rapier, reduced) is a string.
            let v = if v.parse::<f64>().is_err() && !v.starts_with('"') {
                format!("\"{v}\"")
            } else {
                v.to_string()
            };
            Ok((k.trim().to_string(), v))
        })
        .collect::<Result<_>>()?;
    Ok((label.to_string(), keys))
}

/// Runs every setting and prints the table.
pub fn converge(args: &ConvergeArgs) -> Result<()> {
    if let Some(robot) = &args.robot {
        return converge_robot(args, robot);
    }
    if args.quadruped {
        return converge_quadruped(args);
    }
    anyhow::ensure!(!args.seeds.is_empty(), "--seeds: give at least one seed");
    anyhow::ensure!(
        args.cycles >= 110.0 && args.cycles <= 1e5,
        "--cycles {} is out of range: allowed 110 ≤ cycles ≤ 1e5 (the last 100 are measured)",
        args.cycles
    );
    let mut settings = vec![parse_setting(&args.reference)?];
    let list: Vec<String> = if args.settings.is_empty() {
        BUILTIN.iter().map(|s| s.to_string()).collect()
    } else {
        args.settings.clone()
    };
    for s in &list {
        settings.push(parse_setting(s)?);
    }
    // Every setting must parse before anything runs.
    for s in &settings {
        let mut sets = args.sets.clone();
        sets.extend(s.sets.iter().cloned());
        super::load_scenario("swimmer", Some(1), None, &sets)
            .with_context(|| format!("setting `{}`", s.label))?;
    }
    let pool = super::thread_pool(args.jobs)?;
    eprintln!(
        "{} settings × {} seeds × 2 closed-loop probes of {} cycles, and a 12-cycle prescribed stroke…",
        settings.len(),
        args.seeds.len(),
        args.cycles
    );
    let rows: Vec<Result<Row>> =
        pool.install(|| settings.par_iter().map(|s| measure(s, args)).collect());
    let rows: Vec<Row> = rows.into_iter().collect::<Result<_>>()?;
    let reference = &rows[0];
    if args.prescribed_only {
        println!("| setting | steps/s | frog m/cycle (rel.) | frog fin 1 φ rms | frog torso yaw-rate rms (rad/s) | BA, fin 4 at 10 %: fin 4 φ rms | fin 1 φ rms | m/cycle |");
        println!("|---|---|---|---|---|---|---|---|");
        for r in &rows {
            println!(
                "| {} | {:.0} | {:.4} ({:+.1} %) | {:.3} | {:.3} | {:.4} | {:.3} | {:.4} |",
                r.label,
                r.steps_per_s,
                r.frog.per_cycle_m,
                100.0 * (r.frog.per_cycle_m / reference.frog.per_cycle_m - 1.0),
                r.frog.fin_bending_rms_rad[0],
                r.frog.torso_yaw_rate_rms,
                r.ba_damaged.fin_bending_rms_rad[3],
                r.ba_damaged.fin_bending_rms_rad[0],
                r.ba_damaged.per_cycle_m
            );
        }
        return Ok(());
    }
    println!(
        "| setting | steps/s | BA probe: behaviour, speed m/s, phases (π) per seed | damaged fin φ rms (rad), rel. to ref | intact fin 1 φ rms | frog m/cycle, rel. to ref |"
    );
    println!("|---|---|---|---|---|---|");
    for r in &rows {
        let ba: Vec<String> =
            r.ba.iter()
                .zip(&args.seeds)
                .map(|(o, s)| {
                    format!(
                        "s{s}: {} {:.4} ({})",
                        o.behaviour,
                        o.mean_speed_mps,
                        phases(o)
                    )
                })
                .collect();
        let dmg: Vec<String> = r
            .damaged
            .iter()
            .zip(&reference.damaged)
            .map(|(o, refo)| {
                format!(
                    "{:.3} ({:+.0} %)",
                    o.fin_bending_rms_rad[3],
                    100.0 * (o.fin_bending_rms_rad[3] / refo.fin_bending_rms_rad[3] - 1.0)
                )
            })
            .collect();
        let intact: Vec<String> =
            r.ba.iter()
                .map(|o| format!("{:.3}", o.fin_bending_rms_rad[0]))
                .collect();
        println!(
            "| {} | {:.0} | {} | {} | {} | {:.4} ({:+.1} %) |",
            r.label,
            r.steps_per_s,
            ba.join("; "),
            dmg.join(", "),
            intact.join(", "),
            r.frog.per_cycle_m,
            100.0 * (r.frog.per_cycle_m / reference.frog.per_cycle_m - 1.0)
        );
    }
    Ok(())
}

/// Arguments of `probe`.
#[derive(Debug, Args)]
pub struct ProbeArgs {
    /// Seeds (comma-separated).
    #[arg(long, default_value = "1,2", value_delimiter = ',')]
    pub seeds: Vec<u64>,
    /// Cycles of each run (the last 100 are measured).
    #[arg(long, default_value_t = 200.0)]
    pub cycles: f64,
    /// A condition, as `label:key=value,key=value` over full scenario keys (repeatable), e.g.
    /// `mu0.37:controller.mu_fixed=0.37`.
    #[arg(long = "setting", required = true)]
    pub settings: Vec<String>,
    /// Overrides for every run. Without any `controller.search`, runs hold μ at `mu_fixed`
    /// (default 0) with learning off.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Also run each condition with the fin of arm 4 at 10 % from the start.
    #[arg(long)]
    pub damaged: bool,
    /// Run only the damaged condition (fin 4 at 10 % from the start), not the intact one.
    #[arg(long, conflicts_with = "damaged")]
    pub damaged_only: bool,
    /// With `--damaged` or `--damaged-only`: cut the fin at this cycle of the run instead of at
    /// the start, so the damaged body starts from the intact gait it settled on (Fig. 13's
    /// protocol at μ = 0). It must leave the last 100 cycles, which are measured, after it.
    #[arg(long, value_name = "CYCLE")]
    pub damage_at_cycle: Option<f64>,
    /// With `--damaged` or `--damaged-only`: the cut fin's length as a fraction of its own
    /// (default 0.1, the paper's damage), for sensitivity screens around it.
    #[arg(long, value_name = "FRACTION")]
    pub damage_fraction: Option<f64>,
    /// A ground robot file or URDF instead: the closed-loop probe at each setting of its
    /// `solver_iterations` (settings `label:solver_iterations=N`; default 2, 4, 8 and the
    /// control 32 against 16), compared as distributions over the seeds (EXPERIMENTS.md, Stage
    /// U1). A run that trips the plausibility guard is reported and counts as failing.
    #[arg(long, value_name = "ROBOT")]
    pub robot: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// Refuses `option` (given as `value`), which `does` something to the damaged condition, where
/// no damaged condition runs.
fn shapes_the_damaged_run(args: &ProbeArgs, option: &str, value: f64, does: &str) -> Result<()> {
    anyhow::ensure!(
        args.damaged || args.damaged_only,
        "{option} {value}: it {does}; add --damaged or --damaged-only"
    );
    Ok(())
}

/// Runs closed-loop probes of conditions × seeds and prints the intermediate quantities the
/// paper states or implies: SAM log gain A of intact and damaged fins, joint range, speed, phases
/// and the opposite-arm locking index.
pub fn probe(args: &ProbeArgs) -> Result<()> {
    anyhow::ensure!(!args.seeds.is_empty(), "--seeds: give at least one seed");
    anyhow::ensure!(
        args.cycles >= 110.0 && args.cycles <= 1e5,
        "--cycles {} is out of range: allowed 110 ≤ cycles ≤ 1e5 (the last 100 are measured)",
        args.cycles
    );
    let damage_at = args.damage_at_cycle.unwrap_or(0.0);
    if let Some(at) = args.damage_at_cycle {
        shapes_the_damaged_run(args, "--damage-at-cycle", at, "times the damaged condition")?;
        anyhow::ensure!(
            at.is_finite() && at >= 0.0 && at <= args.cycles - 100.0,
            "--damage-at-cycle {at} is out of range: allowed 0 ≤ cycle ≤ {} (the run's last 100 cycles are measured after it)",
            args.cycles - 100.0
        );
    }
    let fraction = args.damage_fraction.unwrap_or(0.1);
    if let Some(f) = args.damage_fraction {
        shapes_the_damaged_run(
            args,
            "--damage-fraction",
            f,
            "sizes the damaged condition's cut",
        )?;
        anyhow::ensure!(
            f > 0.0 && f < 1.0,
            "--damage-fraction {f} is out of range: allowed 0 < fraction < 1 (of the fin's length)"
        );
    }
    let damage_event = fin4_damaged_at(damage_at, fraction);
    let percent = format!("{} %", 100.0 * fraction);
    let damage_label = if damage_at > 0.0 {
        format!("{percent} from cycle {damage_at}")
    } else {
        percent
    };
    let mut jobs = Vec::new();
    for text in &args.settings {
        let setting = parse_setting_with(text, "")?;
        let label = setting.label.as_str();
        let mut sets = vec![
            "controller.search=false".to_string(),
            "controller.learning=false".to_string(),
        ];
        sets.extend(args.sets.iter().cloned());
        sets.extend(setting.sets.iter().cloned());
        for damaged in [false, true] {
            if (damaged && !(args.damaged || args.damaged_only)) || (!damaged && args.damaged_only)
            {
                continue;
            }
            let mut sets = sets.clone();
            if damaged {
                sets.push(damage_event.clone());
            }
            for &seed in &args.seeds {
                let s = super::load_scenario("swimmer", Some(seed), Some(args.cycles), &sets)
                    .with_context(|| format!("setting `{label}`"))?;
                jobs.push((label.to_string(), damaged, seed, s));
            }
        }
    }
    let pool = super::thread_pool(args.jobs)?;
    let started = Instant::now();
    let results: Vec<Result<ClosedLoopOutcome, crate::sim::error::BlowUp>> = pool.install(|| {
        jobs.par_iter()
            .map(|(_, _, _, s)| convergence::closed_loop(s, 100))
            .collect()
    });
    eprintln!(
        "{} runs in {:.0} s",
        jobs.len(),
        started.elapsed().as_secs_f64()
    );
    println!("| condition | fin 4 | seed | behaviour | speed m/s | phases 1–2, 1–3, 1–4 (π) | A arm 1–4 | φ rms arm 1, 4 (rad) | max θ (rad) | lock 1–3, 2–4 |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for ((label, damaged, seed, _), r) in jobs.iter().zip(&results) {
        let fin4 = if *damaged {
            damage_label.as_str()
        } else {
            "full"
        };
        match r {
            Ok(o) => println!(
                "| {label} | {fin4} | {seed} | {} | {:.4} | {} | {} | {:.4}, {:.4} | {:.3} | {:.2}, {:.2} |",
                o.behaviour,
                o.mean_speed_mps,
                phases(o),
                o.sam_gain
                    .iter()
                    .map(|g| format!("{:.2}", g.ln()))
                    .collect::<Vec<_>>()
                    .join(", "),
                o.fin_bending_rms_rad[0],
                o.fin_bending_rms_rad[3],
                o.max_theta_rad,
                o.locking_index[0],
                o.locking_index[1]
            ),
            Err(e) => println!("| {label} | {fin4} | {seed} | blew up: {e} | | | | | | |"),
        }
    }
    Ok(())
}
