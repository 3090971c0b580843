//! `chaoslab bench`: full steps per second of each robot on one core (median over repeats) and
//! the share of that time spent inside the physics step; with `--instructions`, instructions per
//! step counted by `perf stat` or, where the host has no hardware counters (VMs), valgrind's
//! callgrind — figures that do not move with the host's load. Timing lives here, never in the
//! core.

use std::time::Instant;

use anyhow::Result;
use clap::Args;

use crate::sim::robot::RobotKind;
use crate::World;

/// Arguments of `bench`.
#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Steps per repeat.
    #[arg(long, default_value_t = 40_000)]
    pub steps: u64,
    /// Repeats (the median is printed).
    #[arg(long, default_value_t = 7)]
    pub repeats: usize,
    /// Only this robot: `swimmer`, `quadruped`, or a robot file or URDF (any scenario name or
    /// path `run` takes); default both built-in robots.
    #[arg(long)]
    pub robot: Option<String>,
    /// Override scenario keys for the benchmarked worlds, e.g. `--set engine.physics_substeps=4`
    /// (with both built-in robots, a `swimmer.*` key goes to the swimmer's run only and a
    /// `quadruped.*` key to the quadruped's; every other key to both).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Also count instructions per step: runs this binary's bench twice under `perf stat` (or
    /// `valgrind --tool=callgrind` where perf has no counters) with two step counts and divides
    /// the difference, so start-up and warm-up cancel.
    #[arg(long)]
    pub instructions: bool,
}

/// Steps of the two counted runs of `--instructions` (their difference is divided by).
const COUNT_STEPS: [u64; 2] = [2_000, 12_000];

/// Instructions a command executes (user space), by `perf stat` or callgrind; the tool's name.
fn count_instructions(args: &[String]) -> Result<(u64, &'static str)> {
    use std::process::Command;
    let exe = std::env::current_exe()?;
    let perf = Command::new("perf")
        .args(["stat", "-x", ",", "-e", "instructions:u", "--"])
        .arg(&exe)
        .args(args)
        .output();
    if let Ok(out) = perf {
        let err = String::from_utf8_lossy(&out.stderr);
        let counted = err.lines().find_map(|l| {
            let mut f = l.split(',');
            let v = f.next()?.trim().parse::<u64>().ok()?;
            f.nth(1)
                .is_some_and(|name| name.starts_with("instructions"))
                .then_some(v)
        });
        if let (true, Some(v)) = (out.status.success(), counted) {
            return Ok((v, "perf"));
        }
    }
    let out = Command::new("valgrind")
        .args(["--tool=callgrind", "--callgrind-out-file=/dev/null"])
        .arg(&exe)
        .args(args)
        .output()
        .map_err(|e| {
            anyhow::anyhow!(
                "--instructions needs `perf` with hardware counters or `valgrind` (apt-get install valgrind): {e}"
            )
        })?;
    let err = String::from_utf8_lossy(&out.stderr);
    anyhow::ensure!(
        out.status.success(),
        "valgrind failed ({}): {}",
        out.status,
        err.lines().last().unwrap_or("")
    );
    let v = err
        .lines()
        .find_map(|l| {
            let (_, rest) = l.split_once("Collected :")?;
            rest.trim().parse::<u64>().ok()
        })
        .ok_or_else(|| anyhow::anyhow!("valgrind printed no `Collected :` line"))?;
    Ok((v, "callgrind"))
}

/// Instructions per full step of `robot`: two counted runs, difference over the step difference.
fn instructions_per_step(robot: &str, sets: &[String]) -> Result<(f64, &'static str)> {
    let mut counts = [0u64; 2];
    let mut tool = "";
    for (c, steps) in counts.iter_mut().zip(COUNT_STEPS) {
        let mut a: Vec<String> = ["bench", "--robot", robot, "--repeats", "1", "--steps"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.push(steps.to_string());
        for s in sets {
            a.push("--set".to_string());
            a.push(s.clone());
        }
        (*c, tool) = count_instructions(&a)?;
    }
    let per = counts[1].saturating_sub(counts[0]) as f64 / (COUNT_STEPS[1] - COUNT_STEPS[0]) as f64;
    Ok((per, tool))
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Runs the benchmark and prints one line per robot.
pub fn bench(args: &BenchArgs) -> Result<()> {
    anyhow::ensure!(
        args.steps > 0 && args.repeats > 0,
        "--steps and --repeats must be ≥ 1"
    );
    let robots: Vec<String> = match &args.robot {
        Some(r) => vec![r.clone()],
        None => RobotKind::ALL
            .iter()
            .map(|k| k.name().to_string())
            .collect(),
    };
    for robot in &robots {
        // The other paper robot's keys would be refused (they shape a body this run has not).
        let sets: Vec<String> = args
            .sets
            .iter()
            .filter(|s| {
                let other = match robot.as_str() {
                    "swimmer" => "quadruped.",
                    "quadruped" => "swimmer.",
                    _ => return true,
                };
                args.robot.is_some() || !s.trim_start().starts_with(other)
            })
            .cloned()
            .collect();
        let args = &BenchArgs {
            sets,
            ..args.clone()
        };
        let scenario = super::load_scenario(robot, Some(1), None, &args.sets)?;
        let mut world = World::new(&scenario);
        for _ in 0..2_000 {
            world.step()?;
        }
        let mut rates = Vec::new();
        let mut shares = Vec::new();
        for _ in 0..args.repeats {
            let mut physics_s = 0.0;
            let t0 = Instant::now();
            for _ in 0..args.steps {
                world.pre_physics();
                let p0 = Instant::now();
                world.physics();
                physics_s += p0.elapsed().as_secs_f64();
                world.post_physics()?;
            }
            let total = t0.elapsed().as_secs_f64();
            rates.push(args.steps as f64 / total);
            shares.push(physics_s / total);
        }
        let counted = if args.instructions {
            let (per, tool) = instructions_per_step(robot, &args.sets)?;
            format!(" instructions_per_step {per:.0} ({tool})")
        } else {
            String::new()
        };
        // A file robot is named by its file's stem (one word, as side-by-side scripts read it).
        let name = std::path::Path::new(robot)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or(robot);
        println!(
            "{name} steps_per_s {:.0} physics_share {:.3}{counted}",
            median(&mut rates),
            median(&mut shares)
        );
    }
    Ok(())
}
