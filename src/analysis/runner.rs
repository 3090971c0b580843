//! The one runner of headless runs: a world stepped to its scenario's end (or a stop rule),
//! feeding a [`RunTracker`], then summarised with the behaviour class where the body has them.
//! `run`, `experiment`, `sweep` and the web page's headless digest all step through here, so a
//! run means the same everywhere.

use crate::analysis::classify::{classify, Thresholds};
use crate::analysis::summary::{RunSummary, RunTracker};
use crate::sim::error::BlowUp;
use crate::sim::world::World;
use crate::sim::DT_S;

/// Steps `world` to the end of its scenario, feeding a [`RunTracker`]; `each_step(world, i)` runs
/// after step `i` (CSV rows, progress). Stops at the first blow-up and returns it.
pub fn simulate<E>(
    world: &mut World,
    each_step: impl FnMut(&World, u64) -> Result<(), E>,
) -> Result<(RunTracker, Option<BlowUp>), E> {
    simulate_until(world, |_, _| false, each_step)
}

/// As [`simulate`], but once per cycle calls `per_cycle(world, tracker)`, which may apply
/// commands to the world (an experiment's state-triggered damage) and stops the run when it
/// returns true, e.g. once μ has stayed 0 long enough.
pub fn simulate_until<E>(
    world: &mut World,
    mut per_cycle: impl FnMut(&mut World, &RunTracker) -> bool,
    mut each_step: impl FnMut(&World, u64) -> Result<(), E>,
) -> Result<(RunTracker, Option<BlowUp>), E> {
    let s = world.scenario();
    let total_steps = s.total_steps();
    let steps_per_cycle = (s.controller.cycle_s() / DT_S).round().max(1.0) as u64;
    let mut tracker = RunTracker::default();
    for i in 0..total_steps {
        if i % steps_per_cycle == 0 && i > 0 && per_cycle(world, &tracker) {
            break;
        }
        if let Err(e) = world.step() {
            return Ok((tracker, Some(e)));
        }
        tracker.observe(world);
        each_step(world, i)?;
    }
    Ok((tracker, None))
}

/// The summary of a finished (or stopped) run.
pub fn summarize(world: &World, tracker: &RunTracker, error: Option<&BlowUp>) -> RunSummary {
    let s = world.scenario();
    let c = world.controller();
    let mut summary = tracker.summary(
        &s.name,
        s.seed,
        s.controller.cycle_s(),
        world.body().body_length_m(),
        c.e(),
        c.e_d(),
        world.digest(),
        error.map(|e| e.to_string()),
    );
    if world.body().has_behaviour_classes() {
        let f = tracker.features(100, s.controller.cycle_s(), world.body().body_length_m());
        summary.behaviour = Some(classify(&f, &Thresholds::default()).label().to_string());
    }
    summary
}
