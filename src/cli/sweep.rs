//! `chaoslab sweep`: a scenario over the Cartesian product of `--grid` axes (any scenario keys,
//! as `--set` takes them) × seeds, each point × seed one run with `run`'s summary, as a batch of
//! [`super::batch`]: resumable and crash-safe, parallel, and a job array on Slurm or Kubernetes.
//! The report has one row per grid point (settled share, settle cycle, speed, hold, behaviour
//! shares, with 95 % intervals); a two-key grid also gets PNG heat maps.

use std::collections::BTreeSet;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use super::batch::{self, BatchArgs, Manifest, RunRecord};
use super::stats::{median_ci, wilson};
use crate::analysis::classify::Behaviour;
use crate::World;

/// The most runs (points × seeds) one sweep may hold.
pub const MAX_SWEEP_RUNS: u64 = 1_000_000;

/// The most values one `--grid` axis may have.
pub const MAX_AXIS_VALUES: usize = 1000;

/// Arguments of `sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Built-in scenario name, or a path to a scenario or robot file (.toml) or a URDF.
    pub scenario: String,
    /// One axis of the grid (repeatable): `KEY=V1,V2,…` (values as `--set` takes them) or
    /// `KEY=LO:HI:N` (N evenly spaced numbers from LO to HI), e.g.
    /// `--grid controller.mu_c=0.1:0.4:4 --grid controller.tau_e_cycles=2,5`.
    #[arg(long = "grid", value_name = "KEY=VALUES", required = true)]
    pub grid: Vec<String>,
    /// Seeds per grid point (first_seed, first_seed + 1, …).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=MAX_SWEEP_RUNS))]
    pub seeds: u64,
    /// The first seed.
    #[arg(long, default_value_t = 1)]
    pub first_seed: u64,
    /// Cycles per run (default: the scenario's).
    #[arg(long)]
    pub cycles: Option<f64>,
    /// Override scenario keys at every point (before the grid's).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Output folder (runs.jsonl, runs.csv, report.md, heat maps); default out/sweep-<scenario>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Skip the heat maps.
    #[arg(long)]
    pub no_figures: bool,
    /// Parallelism, job-array task, merge.
    #[command(flatten)]
    pub batch: BatchArgs,
}

/// One axis of the grid: a scenario key and its values, as `--set` text.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The scenario key, e.g. `controller.mu_c`.
    pub key: String,
    /// Its values in order.
    pub values: Vec<String>,
}

impl Axis {
    /// Its canonical text, `KEY=V1,V2,…` (the manifest records this, so `0:1:3` and `0,0.5,1`
    /// are the same axis).
    pub fn canonical(&self) -> String {
        format!("{}={}", self.key, self.values.join(","))
    }
}

/// A number as a grid value: twelve significant digits, shortest form (so 0.1 + 0.2 reads 0.3).
fn grid_number(v: f64) -> String {
    let rounded: f64 = format!("{v:.11e}").parse().unwrap_or(v);
    let text = format!("{rounded}");
    if text == "-0" {
        "0".to_string()
    } else {
        text
    }
}

/// Parses one `--grid KEY=V1,V2,…` or `KEY=LO:HI:N`.
pub fn parse_axis(text: &str) -> Result<Axis> {
    let (key, spec) = text.split_once('=').with_context(|| {
        format!(
            "--grid `{text}`: expected KEY=V1,V2,… or KEY=LO:HI:N, e.g. controller.mu_c=0.1:0.4:4"
        )
    })?;
    let key = key.trim();
    anyhow::ensure!(
        !key.is_empty() && !key.contains(char::is_whitespace),
        "--grid `{text}`: the key before `=` must be a scenario key such as controller.mu_c"
    );
    // The sweep sets these itself at every run, so a grid over them would be ignored.
    let own = match key {
        "seed" => Some("the seeds are the sweep's own: --seeds N --first-seed S"),
        "cycles" => Some("the run length is the sweep's own: --cycles C"),
        "robot_file" => Some("the robot is the scenario's: sweep each robot file on its own"),
        _ => None,
    };
    if let Some(instead) = own {
        anyhow::bail!("--grid `{text}`: `{key}` cannot be a grid axis ({instead})");
    }
    let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
    let values: Vec<String> = if parts.len() == 3 {
        let bad = || {
            anyhow::anyhow!(
                "--grid `{text}`: LO:HI:N needs two finite numbers and a count 1 ≤ N ≤ {MAX_AXIS_VALUES}"
            )
        };
        let lo: f64 = parts[0].parse().map_err(|_| bad())?;
        let hi: f64 = parts[1].parse().map_err(|_| bad())?;
        let n: usize = parts[2].parse().map_err(|_| bad())?;
        anyhow::ensure!(
            lo.is_finite() && hi.is_finite() && (1..=MAX_AXIS_VALUES).contains(&n),
            bad()
        );
        (0..n)
            .map(|i| {
                let v = if n == 1 {
                    lo
                } else if i == n - 1 {
                    hi
                } else {
                    lo + (hi - lo) * i as f64 / (n - 1) as f64
                };
                grid_number(v)
            })
            .collect()
    } else {
        anyhow::ensure!(
            parts.len() == 1,
            "--grid `{text}`: a range is LO:HI:N (three parts), a list V1,V2,…"
        );
        spec.split(',').map(|v| v.trim().to_string()).collect()
    };
    anyhow::ensure!(
        values.iter().all(|v| !v.is_empty()),
        "--grid `{text}`: an empty value (two commas, or a comma at an end)"
    );
    anyhow::ensure!(
        values.len() <= MAX_AXIS_VALUES,
        "--grid `{text}`: {} values, at most {MAX_AXIS_VALUES} allowed",
        values.len()
    );
    let distinct: BTreeSet<&String> = values.iter().collect();
    anyhow::ensure!(
        distinct.len() == values.len(),
        "--grid `{text}`: a value appears twice"
    );
    Ok(Axis {
        key: key.to_string(),
        values,
    })
}

/// One point of the grid: one value per axis (indices into the axes' values).
#[derive(Debug, Clone)]
pub struct Point {
    /// Index of its value on each axis.
    pub at: Vec<usize>,
    /// Its name in the records: `key=value` per axis, space-separated.
    pub label: String,
    /// The `--set` overrides of the point (the sweep's own `--set` first).
    pub sets: Vec<String>,
}

/// The grid's points, the last axis varying fastest.
pub fn points(axes: &[Axis], base_sets: &[String]) -> Vec<Point> {
    let mut out = vec![Vec::<usize>::new()];
    for axis in axes {
        out = out
            .into_iter()
            .flat_map(|at| {
                (0..axis.values.len()).map(move |i| {
                    let mut next = at.clone();
                    next.push(i);
                    next
                })
            })
            .collect();
    }
    out.into_iter()
        .map(|at| {
            let pairs: Vec<String> = axes
                .iter()
                .zip(&at)
                .map(|(a, &i)| format!("{}={}", a.key, a.values[i]))
                .collect();
            Point {
                label: pairs.join(" "),
                sets: base_sets.iter().cloned().chain(pairs).collect(),
                at,
            }
        })
        .collect()
}

/// One run of a point.
fn run_point(scenario: &str, point: &Point, seed: u64, cycles: f64) -> Result<RunRecord> {
    let s = super::load_scenario(scenario, Some(seed), Some(cycles), &point.sets)?;
    let mut world = World::new(&s);
    let (tracker, error) = super::run::simulate(&mut world, |_, _| Ok::<(), anyhow::Error>(()))?;
    Ok(RunRecord {
        condition: point.label.clone(),
        summary: super::run::summarize(&world, &tracker, error.as_ref()),
        damage_cycle: None,
        searched_within_100: None,
        recovery_cycles: None,
        speed_before_mps: None,
        speed_after_mps: None,
    })
}

/// Per-point figures of the report and the heat maps.
#[derive(Debug, Clone, Default)]
pub struct PointStats {
    /// Runs.
    pub runs: usize,
    /// Settled runs (100 cycles of μ = 0).
    pub settled: usize,
    /// Median settle cycle [95 % CI] of the settled runs.
    pub settle_cycle: Option<(f64, f64, f64)>,
    /// Median of the mean speed over the last 100 cycles (m/s) [95 % CI].
    pub speed_mps: Option<(f64, f64, f64)>,
    /// Median hold (cycles) of the settled runs [95 % CI].
    pub hold_cycles: Option<(f64, f64, f64)>,
    /// Runs per behaviour class ([`Behaviour::ALL`] order).
    pub behaviours: [usize; 7],
}

/// The statistics of one point's records.
pub fn point_stats(rs: &[&RunRecord]) -> PointStats {
    let settled: Vec<f64> = rs.iter().filter_map(|r| r.summary.settled_cycle).collect();
    let speeds: Vec<f64> = rs.iter().map(|r| r.summary.mean_speed_last100).collect();
    let holds: Vec<f64> = rs.iter().filter_map(|r| r.summary.hold_cycles).collect();
    let mut behaviours = [0; 7];
    for (k, b) in Behaviour::ALL.iter().enumerate() {
        behaviours[k] = rs
            .iter()
            .filter(|r| r.summary.behaviour.as_deref() == Some(b.label()))
            .count();
    }
    PointStats {
        runs: rs.len(),
        settled: settled.len(),
        settle_cycle: median_ci(&settled),
        speed_mps: median_ci(&speeds),
        hold_cycles: median_ci(&holds),
        behaviours,
    }
}

fn fmt_ci(v: Option<(f64, f64, f64)>, digits: usize) -> String {
    v.map_or("—".to_string(), |(m, a, b)| {
        format!("{m:.digits$} [{a:.digits$}, {b:.digits$}]")
    })
}

/// The markdown report: the sweep's settings and one row per grid point.
pub fn report(
    scenario: &str,
    axes: &[Axis],
    points: &[Point],
    stats: &[PointStats],
    cycles: f64,
    sets: &[String],
    seeds: (u64, u64),
) -> String {
    let mut out = format!("# Sweep of `{scenario}`\n\n");
    out += "Grid: ";
    out += &axes
        .iter()
        .map(|a| format!("`{}` ∈ {{{}}}", a.key, a.values.join(", ")))
        .collect::<Vec<_>>()
        .join(" × ");
    out += &format!(
        " ({} points); seeds {}–{} at each; {cycles} cycles per run{}.\n\n",
        points.len(),
        seeds.0,
        seeds.1,
        if sets.is_empty() {
            String::new()
        } else {
            format!("; `--set {}`", sets.join(" "))
        }
    );
    let classes = stats.iter().any(|s| s.behaviours.iter().sum::<usize>() > 0);
    let mut cols: Vec<String> = axes.iter().map(|a| format!("`{}`", a.key)).collect();
    cols.extend(
        [
            "runs",
            "settled (95 % CI)",
            "median settle cycle [95 % CI]",
            "median speed last 100 cycles, m/s [95 % CI]",
            "median hold, cycles [95 % CI]",
        ]
        .map(String::from),
    );
    if classes {
        cols.extend(Behaviour::ALL.iter().map(|b| b.label().to_string()));
    }
    out += &format!("| {} |\n|{}\n", cols.join(" | "), "---|".repeat(cols.len()));
    for (p, s) in points.iter().zip(stats) {
        let mut row: Vec<String> = axes
            .iter()
            .zip(&p.at)
            .map(|(a, &i)| a.values[i].clone())
            .collect();
        let (lo, hi) = wilson(s.settled, s.runs);
        row.push(s.runs.to_string());
        row.push(format!(
            "{} ({:.0}–{:.0} %)",
            s.settled,
            100.0 * lo,
            100.0 * hi
        ));
        row.push(fmt_ci(s.settle_cycle, 0));
        row.push(fmt_ci(s.speed_mps, 4));
        row.push(fmt_ci(s.hold_cycles, 0));
        if classes {
            for &k in &s.behaviours {
                let (lo, hi) = wilson(k, s.runs);
                row.push(if k == 0 {
                    "0".to_string()
                } else {
                    format!("{k} ({:.0}–{:.0} %)", 100.0 * lo, 100.0 * hi)
                });
            }
        }
        out += &format!("| {} |\n", row.join(" | "));
    }
    out += &format!(
        "\nSettled: 100 cycles of μ = 0; hold: cycles from the first settle during which the 10-cycle speed kept ≥ 50 % of the settled speed (a hold still going at the end counts so far){}. Intervals: Wilson for shares, order statistics for medians.\n",
        if classes {
            "; behaviour over the last 100 cycles (`analysis::classify`), runs and Wilson 95 % interval"
        } else {
            ""
        }
    );
    out
}

/// The per-run CSV with one column per grid key in front.
fn sweep_csv(axes: &[Axis], points: &[Point], records: &[RunRecord]) -> String {
    let base = batch::csv(records);
    let mut lines = base.lines();
    let keys: Vec<&str> = axes.iter().map(|a| a.key.as_str()).collect();
    let mut out = format!("{},{}\n", keys.join(","), lines.next().unwrap_or(""));
    for (r, line) in records.iter().zip(lines) {
        let values: Vec<String> = points.iter().find(|p| p.label == r.condition).map_or_else(
            || vec![String::new(); axes.len()],
            |p| {
                axes.iter()
                    .zip(&p.at)
                    .map(|(a, &i)| a.values[i].clone())
                    .collect()
            },
        );
        out += &format!("{},{line}\n", values.join(","));
    }
    out
}

/// Runs the sweep, or this process's task of it, or (`--merge`) only its report.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    let axes: Vec<Axis> = args
        .grid
        .iter()
        .map(|g| parse_axis(g))
        .collect::<Result<_>>()?;
    let mut keys = BTreeSet::new();
    for a in &axes {
        anyhow::ensure!(
            keys.insert(a.key.as_str()),
            "--grid: `{}` is given twice (one axis per key)",
            a.key
        );
        let in_sets = args
            .sets
            .iter()
            .any(|s| s.split_once('=').is_some_and(|(k, _)| k.trim() == a.key));
        anyhow::ensure!(
            !in_sets,
            "`{}` is both in --set and --grid: keep one",
            a.key
        );
    }
    let base = super::load_scenario(
        &args.scenario,
        Some(args.first_seed),
        args.cycles,
        &args.sets,
    )?;
    let cycles = base.cycles;
    let warning = super::short_run_warning(cycles);
    if let Some(w) = &warning {
        eprintln!("{w}");
    }
    // The grid's size from its axes, before any point is built (three axes of 1000 values
    // would be 10⁹ points).
    let n_points = axes
        .iter()
        .fold(1u64, |n, a| n.saturating_mul(a.values.len() as u64));
    let total = n_points.saturating_mul(args.seeds);
    anyhow::ensure!(
        total <= MAX_SWEEP_RUNS,
        "{n_points} points × {} seeds = {total} runs: at most {MAX_SWEEP_RUNS} in one sweep",
        args.seeds
    );
    let points = points(&axes, &args.sets);
    let last = args
        .first_seed
        .checked_add(args.seeds - 1)
        .with_context(|| {
            format!(
                "--first-seed {} with --seeds {}: the last seed would pass 2⁶⁴ − 1",
                args.first_seed, args.seeds
            )
        })?;
    // Every point must load before anything is written.
    for p in &points {
        super::load_scenario(&args.scenario, Some(args.first_seed), Some(cycles), &p.sets)
            .with_context(|| format!("grid point `{}`", p.label))?;
    }
    super::thread_pool(args.batch.jobs)?;
    let out_dir = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("out").join(format!("sweep-{}", super::folder_name(&base.name)))
    });
    let manifest = Manifest {
        experiment: format!("sweep {}", args.scenario),
        cycles,
        sets: args.sets.clone(),
        grid: axes.iter().map(Axis::canonical).collect(),
        options: Vec::new(),
        version: env!("CARGO_PKG_VERSION").to_string(),
    };
    let items: Vec<(&Point, u64)> = points
        .iter()
        .flat_map(|p| (args.first_seed..=last).map(move |seed| (p, seed)))
        .collect();
    let want: Vec<(String, u64)> = items.iter().map(|(p, s)| (p.label.clone(), *s)).collect();
    let Some(records) = batch::run_batch(
        &args.batch,
        &out_dir,
        &manifest,
        &items,
        |(p, seed)| (p.label.clone(), *seed),
        |&(p, seed)| run_point(&args.scenario, p, seed, cycles),
    )?
    else {
        return Ok(());
    };
    // The report covers exactly this sweep's points and seeds.
    let wanted: BTreeSet<(&str, u64)> = want.iter().map(|(c, s)| (c.as_str(), *s)).collect();
    let records: Vec<RunRecord> = records
        .into_iter()
        .filter(|r| wanted.contains(&(r.condition.as_str(), r.summary.seed)))
        .collect();
    let stats: Vec<PointStats> = points
        .iter()
        .map(|p| {
            let rs: Vec<&RunRecord> = records.iter().filter(|r| r.condition == p.label).collect();
            point_stats(&rs)
        })
        .collect();
    let csv_path = out_dir.join("runs.csv");
    std::fs::write(&csv_path, sweep_csv(&axes, &points, &records))
        .with_context(|| format!("cannot write `{}`", csv_path.display()))?;
    let mut text = report(
        &args.scenario,
        &axes,
        &points,
        &stats,
        cycles,
        &args.sets,
        (args.first_seed, last),
    );
    if let Some(w) = &warning {
        text = super::after_title(&text, w);
    }
    let report_path = out_dir.join("report.md");
    std::fs::write(&report_path, &text)
        .with_context(|| format!("cannot write `{}`", report_path.display()))?;
    print!("{text}");
    if !args.no_figures {
        match axes.len() {
            1 => {
                let figs = line_charts(&axes[0], &stats, &out_dir)?;
                println!("\nFigures in {}: {}", out_dir.display(), figs.join(", "));
            }
            2 | 3 => {
                let figs = heat_maps(&axes, &stats, &out_dir)?;
                println!("\nHeat maps in {}: {}", out_dir.display(), figs.join(", "));
            }
            n => println!(
                "\nNo figures: a sweep over {n} keys has no chart here (one key draws lines, \
                 two draw heat maps, three a set of heat maps per value of the third); the table \
                 above and runs.csv hold every point."
            ),
        }
    }
    Ok(())
}

/// The figures of a one-key grid: settled share, median settle cycle and median speed against
/// the key's values, each with its 95 % interval.
fn line_charts(
    axis: &Axis,
    stats: &[PointStats],
    out_dir: &std::path::Path,
) -> Result<Vec<String>> {
    type Line<'a> = (&'a str, &'a str, &'a str, Vec<Option<(f64, f64, f64)>>);
    let settled = stats
        .iter()
        .map(|s| {
            (s.runs > 0).then(|| {
                let (lo, hi) = wilson(s.settled, s.runs);
                (s.settled as f64 / s.runs as f64, lo, hi)
            })
        })
        .collect();
    let lines: [Line; 3] = [
        (
            "line_settled.png",
            "share of runs settled",
            "share (Wilson 95 %)",
            settled,
        ),
        (
            "line_settle_cycle.png",
            "median settle cycle",
            "cycle",
            stats.iter().map(|s| s.settle_cycle).collect(),
        ),
        (
            "line_speed.png",
            "median speed, last 100 cycles",
            "speed (m/s)",
            stats.iter().map(|s| s.speed_mps).collect(),
        ),
    ];
    let mut written = Vec::new();
    for (file, title, y_desc, points) in lines {
        super::figures::line_chart(
            &out_dir.join(file),
            title,
            &axis.key,
            &axis.values,
            &points,
            y_desc,
        )?;
        written.push(file.to_string());
    }
    Ok(written)
}

/// The heat maps of a two-key grid — settled share, median settle cycle, median speed, and
/// where the runs have behaviour classes (the swimmer's) the number of the six classes present
/// and the share in bound antiphase — or of a three-key grid, one set per value of the third key
/// (its files named after the value).
fn heat_maps(
    axes: &[Axis],
    stats: &[PointStats],
    out_dir: &std::path::Path,
) -> Result<Vec<String>> {
    let (x, y) = (&axes[1], &axes[0]);
    let slices: Vec<(String, String)> = match axes.get(2) {
        None => vec![(String::new(), String::new())],
        Some(z) => z
            .values
            .iter()
            .map(|v| {
                let tail = z.key.rsplit('.').next().unwrap_or(&z.key);
                // The value as one path component (the rule `out/` folder names follow).
                let name = crate::lab::folder_name(v);
                (format!("_{tail}={name}"), format!(", {tail} = {v}"))
            })
            .collect(),
    };
    let nz = slices.len();
    let (nx, ny) = (x.values.len(), y.values.len());
    // The swimmer's runs each get a class (unsettled included), the quadruped's none.
    let classified = stats.iter().any(|s| s.behaviours.iter().any(|&c| c > 0));
    let mut written = Vec::new();
    for (k, (suffix, what)) in slices.iter().enumerate() {
        // Points are row-major over (axis 0, axis 1[, axis 2]): cell (i, j) of slice k is
        // stats[(i * nx + j) * nz + k].
        let grid = |f: &dyn Fn(&PointStats) -> Option<f64>| -> Vec<Vec<Option<f64>>> {
            (0..ny)
                .map(|i| (0..nx).map(|j| f(&stats[(i * nx + j) * nz + k])).collect())
                .collect()
        };
        // (file, title, cells, decimals)
        type Map = (&'static str, &'static str, Vec<Vec<Option<f64>>>, usize);
        let mut maps: Vec<Map> = vec![
            (
                "heat_settled",
                "share of runs settled",
                grid(&|s| (s.runs > 0).then(|| s.settled as f64 / s.runs as f64)),
                2,
            ),
            (
                "heat_settle_cycle",
                "median settle cycle",
                grid(&|s| s.settle_cycle.map(|v| v.0)),
                0,
            ),
            (
                "heat_speed",
                "median speed, last 100 cycles (m/s)",
                grid(&|s| s.speed_mps.map(|v| v.0)),
                4,
            ),
        ];
        if classified {
            maps.push((
                "heat_classes",
                "classes present (of the six)",
                grid(&|s| {
                    (s.runs > 0)
                        .then(|| s.behaviours[..6].iter().filter(|&&c| c > 0).count() as f64)
                }),
                0,
            ));
            maps.push((
                "heat_ba_share",
                "share in bound antiphase (BA)",
                grid(&|s| (s.runs > 0).then(|| s.behaviours[5] as f64 / s.runs as f64)),
                2,
            ));
        }
        for (file, title, cells, digits) in maps {
            let file = format!("{file}{suffix}.png");
            super::figures::heat_map(
                &out_dir.join(&file),
                &format!("{title}{what}"),
                (&x.key, &x.values),
                (&y.key, &y.values),
                &cells,
                digits,
            )?;
            written.push(file);
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_evenly_spaced_with_short_values_and_lists_keep_their_text() {
        let a = parse_axis("controller.mu_c=0.1:0.3:3").expect("range");
        assert_eq!(a.values, ["0.1", "0.2", "0.3"]);
        assert_eq!(a.canonical(), "controller.mu_c=0.1,0.2,0.3");
        assert_eq!(
            parse_axis("controller.mu_c=0.1,0.2,0.3")
                .expect("list")
                .canonical(),
            a.canonical(),
            "a range and the same list are the same axis"
        );
        assert_eq!(
            parse_axis("k=-1:1:3").expect("range").values,
            ["-1", "0", "1"]
        );
        assert_eq!(parse_axis("k=5:9:1").expect("one").values, ["5"]);
        assert_eq!(
            parse_axis("controller.mu_zero_rule = reset, hold")
                .expect("words")
                .values,
            ["reset", "hold"]
        );
    }

    #[test]
    fn points_are_the_cartesian_product_last_axis_fastest() {
        let axes = [
            parse_axis("a=1,2").expect("a"),
            parse_axis("b=x,y,z").expect("b"),
        ];
        let ps = points(&axes, &["c=0".to_string()]);
        assert_eq!(ps.len(), 6);
        assert_eq!(ps[1].label, "a=1 b=y");
        assert_eq!(ps[1].at, [0, 1]);
        assert_eq!(ps[3].sets, ["c=0", "a=2", "b=x"]);
    }
}
