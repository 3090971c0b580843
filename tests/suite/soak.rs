//! The soak test, outside the normal suite (`cargo test --release --test suite soak -- --ignored`;
//! `.ci/run` runs it after the suite):
//! 10⁷ steps of the full swimmer (search, SAM, learning) with the resident memory sampled from
//! `/proc/self/statm` after the first 10⁶ steps and at the end: it must stay flat within 5 %.

use chaoslab::scenario::{builtin, Scenario};
use chaoslab::World;

/// Resident set size in bytes (Linux; None elsewhere).
fn rss_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

#[test]
#[ignore = "soak: 10⁷ steps, about a minute in release"]
fn ten_million_steps_keep_memory_flat() {
    let text = builtin("swimmer").expect("built-in");
    let s = Scenario::parse(text, "swimmer", &["cycles=4000".into()]).expect("valid");
    let mut world = World::new(&s);
    let mut after_warmup = None;
    for i in 0..10_000_000u64 {
        world.step().expect("no blow-up in 10⁷ steps");
        if i == 1_000_000 {
            after_warmup = rss_bytes();
        }
    }
    let (Some(a), Some(b)) = (after_warmup, rss_bytes()) else {
        // Linux always has it (CI runs this test there): its absence is a failure, not a pass.
        if cfg!(target_os = "linux") {
            panic!("/proc/self/statm unreadable on Linux: the memory check cannot run");
        }
        eprintln!(
            "SKIPPED soak memory check: /proc/self/statm not readable on this system (the check \
             reads Linux's resident set size; run it on Linux)"
        );
        return;
    };
    eprintln!("RSS after 1e6 steps {a} B, after 1e7 steps {b} B");
    assert!(
        (b as f64) <= 1.05 * a as f64,
        "RSS grew from {a} to {b} bytes over 9·10⁶ steps"
    );
}
