//! Same scenario and seed → the same final digest, bit for bit; different seeds differ.

use chaoslab::{Scenario, World};

fn digest(seed: u64, steps: usize) -> String {
    let text = chaoslab::scenario::builtin("swimmer").expect("built-in swimmer scenario");
    let s = Scenario::parse(text, "swimmer", &[format!("seed={seed}")]).expect("valid scenario");
    let mut w = World::new(&s);
    for _ in 0..steps {
        w.step().expect("no blow-up");
    }
    w.digest()
}

#[test]
fn same_seed_same_digest_different_seed_differs() {
    let steps = 20_000;
    let a = digest(7, steps);
    let b = digest(7, steps);
    let c = digest(8, steps);
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(a.len(), 64);
}
