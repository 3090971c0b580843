//! The lab layer without a window: the driver keeps a set speed in step with the clock it is
//! given (here a fake one, so the counts are exact), pauses, steps once, samples the history
//! every `SAMPLE_EVERY` steps, marks damage and pushes, refuses invalid parameters with a
//! message, and a reset or load replaces the world and starts the history again.

use chaoslab::lab::{Lab, LabCommand, SAMPLE_EVERY};
use chaoslab::scenario::Damage;
use chaoslab::sim::world::Command;
use chaoslab::sim::DT_S;
use chaoslab::Scenario;

fn swimmer() -> Scenario {
    let text = chaoslab::scenario::builtin("swimmer").expect("built-in");
    Scenario::parse(text, "swimmer", &[]).expect("valid")
}

#[test]
fn the_driver_keeps_a_set_speed_with_the_clock_it_is_given() {
    let mut lab = Lab::new(&swimmer());
    // A clock that never advances inside a frame: no budget cuts, so the counts are exact.
    let mut still = || 0.0;
    for _ in 0..10 {
        lab.advance(0.1, &mut still);
    }
    let per_frame = (0.1 / DT_S).round() as u64;
    assert_eq!(
        lab.world.step_index(),
        10 * per_frame,
        "1× for 1 s of wall time"
    );
    assert_eq!(lab.history.len() as u64, 10 * per_frame / SAMPLE_EVERY);
    lab.apply(LabCommand::SetSpeed(Some(2.0)));
    lab.advance(0.1, &mut still);
    assert_eq!(
        lab.world.step_index(),
        12 * per_frame,
        "2× takes twice the steps"
    );
    lab.apply(LabCommand::TogglePause);
    lab.advance(0.1, &mut still);
    assert_eq!(lab.world.step_index(), 12 * per_frame, "paused: no steps");
    lab.apply(LabCommand::Step);
    assert_eq!(
        lab.world.step_index(),
        12 * per_frame + 1,
        "one step while paused"
    );
    // At "as fast as possible" a clock that runs out the budget stops the frame early.
    lab.apply(LabCommand::TogglePause);
    lab.apply(LabCommand::SetSpeed(None));
    let mut t = 0.0;
    let mut ticking = move || {
        t += 0.01;
        t
    };
    let before = lab.world.step_index();
    lab.advance(0.05, &mut ticking);
    let took = lab.world.step_index() - before;
    assert!(took > 0 && took < 10_000, "a budgeted frame: {took} steps");
}

#[test]
fn commands_mark_refuse_and_restart() {
    let mut lab = Lab::new(&swimmer());
    let mut still = || 0.0;
    lab.advance(0.5, &mut still);
    assert!(
        !lab.apply(LabCommand::Sim(Command::Damage(Damage::ShortenFin {
            arm: 4,
            fraction: 0.1
        })))
    );
    assert_eq!(lab.damage_marks.len(), 1);
    assert!(lab.world.body().damage_toggles().iter().any(|t| t.damaged));
    // A controller setting out of range is refused with a message and changes nothing.
    let mut p = lab.scenario().controller.clone();
    p.mu_c = 5.0;
    lab.apply(LabCommand::Sim(Command::SetController(p)));
    assert!(
        lab.message.as_deref().is_some_and(|m| m.contains("mu_c")),
        "{:?}",
        lab.message
    );
    assert_ne!(lab.scenario().controller.mu_c, 5.0);
    // A reset replaces the world: history and marks start again.
    assert!(lab.apply(LabCommand::Reset(9)));
    assert_eq!((lab.world.step_index(), lab.scenario().seed), (0, 9));
    assert!(lab.history.is_empty() && lab.damage_marks.is_empty());
    let q = Scenario::parse(
        chaoslab::scenario::builtin("quadruped").expect("built-in"),
        "quadruped",
        &[],
    )
    .expect("valid");
    assert!(lab.apply(LabCommand::Load(Box::new(q))));
    assert_eq!(lab.world.body().limb_name(0), "leg 1");
}
