//! No allocation in the step (issue 13): a counting global allocator, per thread, around 10 000
//! full steps of each robot after a warm-up, with and without a damage before it. The step is
//! the inner loop of every experiment, sweep and the lab's fast-forward; an allocation there
//! costs time and makes its speed depend on the allocator.
//!
//! The swimmer's and the quadruped's steps (on the one engine, the default) allocate nothing.
//! The quadruped on the reference engine, rapier (`engine.kind = "rapier"`), allocates
//! 9 times per step, all inside rapier 0.36: 6 in its pipeline (narrow phase, solver) and 3 from
//! its modified-body list, which `PhysicsPipeline::step` takes (`mem::take`) each step, so the
//! first force written next step grows a new one (backtraces taken with this file's counter). The
//! test pins that count, so any allocation of our own in that step fails it too.
#![allow(unsafe_code)] // a `GlobalAlloc` is an unsafe trait; it only forwards to `System`

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use chaoslab::{Scenario, World};

thread_local! {
    /// Allocations (and reallocations) made by this thread.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

struct Counting;

fn count() {
    // `try_with`: the slot may be gone while a thread is torn down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every method forwards to `System` with the same arguments; counting touches only a
// const-initialised thread-local `Cell`, which never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract is forwarded unchanged.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(|c| c.get())
}

/// Allocations made by `steps` steps of `name` with `sets`, after `warm_up` steps.
fn allocations_in_steps(name: &str, sets: &[&str], warm_up: u64, steps: u64) -> u64 {
    let text = chaoslab::scenario::builtin(name).expect("built-in scenario");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let scenario = Scenario::parse(text, name, &sets).expect("scenario parses");
    let mut world = World::new(&scenario);
    for _ in 0..warm_up {
        world.step().expect("warm-up step");
    }
    let before = allocations();
    for _ in 0..steps {
        world.step().expect("step");
    }
    allocations() - before
}

/// Allocations per step inside rapier's quadruped step (see the module doc), plus 0.01.
const RAPIER_PER_STEP: f64 = 9.01;

#[test]
fn the_step_does_not_allocate() {
    // The counter itself works: a Vec allocates once.
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 64]);
    assert_eq!(allocations() - before, 1, "the counting allocator counts");
    drop(v);

    // (scenario, overrides, allowed allocations per step).
    let cases: [(&str, &[&str], f64); 8] = [
        // A robot file on the one engine (the quadruped's file), and with a damage handle in
        // place during the warm-up (a damage recompiles the model: it may allocate, once).
        ("quadruped-file", &[], 0.0),
        (
            "quadruped-file",
            &["events=[{at_cycle=1.0, damage={kind=\"handle\", handle=1, active=true}}]"],
            0.0,
        ),
        ("swimmer", &[], 0.0),
        // Search and learning on, fin 4 shortened during the warm-up (a damage rebuilds a collider: it may allocate, once).
        (
            "swimmer",
            &["events=[{at_cycle=1.0, damage={kind=\"shorten_fin\", arm=4, fraction=0.1}}]"],
            0.0,
        ),
        ("quadruped", &[], 0.0),
        // A lower leg shortened during the warm-up (a damage rebuilds a collider: it may allocate, once).
        (
            "quadruped",
            &["events=[{at_cycle=1.0, damage={kind=\"shorten_lower_leg\", leg=2, fraction=0.5}}]"],
            0.0,
        ),
        // rapier's own, see above; the 0.01 covers its rare contact-graph growth.
        ("quadruped", &["engine.kind=\"rapier\""], RAPIER_PER_STEP),
        (
            "quadruped",
            &[
                "engine.kind=\"rapier\"",
                "events=[{at_cycle=1.0, damage={kind=\"disable_joint\", joint=3}}]",
            ],
            RAPIER_PER_STEP,
        ),
    ];
    for (name, sets, per_step) in cases {
        let steps = 10_000;
        let n = allocations_in_steps(name, sets, 4_000, steps);
        assert!(
            n as f64 <= per_step * steps as f64,
            "{name} {sets:?}: {n} allocations in {steps} steps after the warm-up (allowed {per_step} per step)"
        );
    }
}
