//! `chaoslab bench`: full steps per second of each robot on one core (median over repeats) and
//! the share of that time spent inside the rapier step. Timing lives here, never in the core.

use std::time::Instant;

use anyhow::Result;
use clap::Args;

use crate::sim::robot::RobotKind;
use crate::World;

/// Arguments of `bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Steps per repeat.
    #[arg(long, default_value_t = 40_000)]
    pub steps: u64,
    /// Repeats (the median is printed).
    #[arg(long, default_value_t = 7)]
    pub repeats: usize,
    /// Only this robot (`swimmer` or `quadruped`); default both.
    #[arg(long)]
    pub robot: Option<String>,
    /// Override scenario keys for the benchmarked worlds, e.g. `--set swimmer.solver_iterations=4`
    /// (each robot's scenario carries both bodies' sections, so any key applies to both runs).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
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
    if let Some(r) = &args.robot {
        anyhow::ensure!(
            RobotKind::ALL.iter().any(|k| k.name() == r),
            "--robot `{r}`: allowed swimmer, quadruped"
        );
    }
    for robot in RobotKind::ALL {
        if args.robot.as_deref().is_some_and(|r| r != robot.name()) {
            continue;
        }
        let scenario = super::load_scenario(robot.name(), Some(1), None, &args.sets)?;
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
        println!(
            "{} steps_per_s {:.0} physics_share {:.3}",
            robot.name(),
            median(&mut rates),
            median(&mut shares)
        );
    }
    Ok(())
}
