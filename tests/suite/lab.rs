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

/// Issue 34: the shown rates are honest. Paused, 0 steps/s at once; after a change of speed the
/// real-time factor reads the new speed (within 3 %) from the first frame and one wall second
/// later, at 10 fps.
#[test]
fn the_shown_rates_settle_within_a_second_and_read_zero_when_paused() {
    let mut lab = Lab::new(&swimmer());
    let mut still = || 0.0;
    for _ in 0..10 {
        lab.advance(0.1, &mut still);
    }
    let rtf = lab.driver.real_time_factor;
    assert!((rtf - 1.0).abs() < 0.03, "1× after 1 s: {rtf}");
    lab.apply(LabCommand::SetSpeed(Some(10.0)));
    for _ in 0..10 {
        lab.advance(0.1, &mut still);
    }
    let rtf = lab.driver.real_time_factor;
    assert!((rtf - 10.0).abs() < 0.3, "10× after 1 s: {rtf}");
    lab.apply(LabCommand::SetSpeed(Some(1.0)));
    for _ in 0..10 {
        lab.advance(0.1, &mut still);
    }
    let rtf = lab.driver.real_time_factor;
    assert!((rtf - 1.0).abs() < 0.03, "back to 1× after 1 s: {rtf}");
    // As fast as possible, then 1× again: the first frame at 1× already reads 1×, not a
    // fading memory of the fast rate.
    lab.apply(LabCommand::SetSpeed(None));
    lab.advance(0.1, &mut still);
    lab.apply(LabCommand::SetSpeed(Some(1.0)));
    lab.advance(0.1, &mut still);
    let rtf = lab.driver.real_time_factor;
    assert!(
        (rtf - 1.0).abs() < 0.03,
        "the first frame back at 1×: {rtf}"
    );
    lab.apply(LabCommand::TogglePause);
    lab.advance(0.1, &mut still);
    assert_eq!(lab.driver.steps_per_s, 0.0, "paused");
    assert_eq!(lab.driver.real_time_factor, 0.0, "paused");
}

/// README, "Stepping": "a frame is credited with at most 0.25 s, so 1× keeps pace with the clock
/// even at 8 fps". The numbers are the README's, not the code's constants.
#[test]
fn a_slow_frame_is_credited_with_at_most_a_quarter_second() {
    let mut lab = Lab::new(&swimmer());
    let mut still = || 0.0;
    // 8 fps for 10 s of wall time: 10 s simulated, to the step.
    for _ in 0..80 {
        lab.advance(0.125, &mut still);
    }
    assert_eq!(lab.world.step_index(), (10.0 / DT_S).round() as u64);
    // A 3 s stall is credited with 0.25 s, not made up later.
    let before = lab.world.step_index();
    lab.advance(3.0, &mut still);
    assert_eq!(
        lab.world.step_index() - before,
        (0.25 / DT_S).round() as u64
    );
    let before = lab.world.step_index();
    lab.advance(0.1, &mut still);
    assert_eq!(
        lab.world.step_index() - before,
        (0.1 / DT_S).round() as u64,
        "no backlog from the stall"
    );
    // At 4× the credit is 0.25 s of wall time, 1 s simulated.
    lab.apply(LabCommand::SetSpeed(Some(4.0)));
    let before = lab.world.step_index();
    lab.advance(2.0, &mut still);
    assert_eq!(lab.world.step_index() - before, (1.0 / DT_S).round() as u64);
}

/// README, "Stepping": at "max" the simulation gets four times the frame's drawing time (a 0.8
/// share), between 25 and 100 ms. A fake clock charges each step 20 µs of wall time; frames are
/// drawn in 1, 15 and 100 ms; the driver sees only the frame times and the clock.
#[test]
fn at_max_speed_the_simulation_takes_four_times_the_drawing_time() {
    let mut lab = Lab::new(&swimmer());
    lab.apply(LabCommand::SetSpeed(None));
    // The driver reads the clock every 64 steps: each read advances it by 64 steps' cost.
    let tick_s = 64.0 * 20e-6;
    let mut t = 0.0;
    let mut clock = move || {
        t += tick_s;
        t
    };
    for (draw_s, want_sim_s) in [(0.015, 0.060), (0.001, 0.025), (0.100, 0.100)] {
        for _ in 0..60 {
            // A frame's wall time: its drawing plus the last frame's simulating.
            let frame_s = draw_s + lab.driver.sim_s;
            lab.advance(frame_s, &mut clock);
        }
        let sim_s = lab.driver.sim_s;
        assert!(
            (sim_s - want_sim_s).abs() <= 2.0 * tick_s,
            "drawing {draw_s} s: simulated for {sim_s} s of the frame, not {want_sim_s}"
        );
    }
    // The 15 ms frame's share, the README's 0.8.
    for _ in 0..60 {
        let frame_s = 0.015 + lab.driver.sim_s;
        lab.advance(frame_s, &mut clock);
    }
    let share = lab.driver.sim_s / (lab.driver.sim_s + 0.015);
    assert!((share - 0.8).abs() < 0.01, "share {share}");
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

/// Issue 34: a speed that is no number says so (the page's `?speed=banana`), one out of range
/// says that.
#[test]
fn a_bad_speed_says_which_way_it_is_bad() {
    use chaoslab::lab::parse_speed;
    assert_eq!(parse_speed("max"), Ok(None));
    assert_eq!(parse_speed(" 2.5 "), Ok(Some(2.5)));
    let e = parse_speed("banana").expect_err("no number");
    assert!(e.contains("not a number") && e.contains("banana"), "{e}");
    let e = parse_speed("5000").expect_err("too fast");
    assert!(e.contains("out of range"), "{e}");
}
