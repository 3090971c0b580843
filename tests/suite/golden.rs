//! A committed digest per built-in scenario and per URDF robot of `assets/robots/` (as rapier's
//! snapshot-portability test): each is
//! stepped 1500 steps from its own seed and its final state's SHA-256 must equal the one in
//! `tests/golden/digests.txt`. Any change to the physics, the controller, a robot's geometry or a
//! default parameter shows up here as a named digest; when the change is meant, rewrite the file
//! with `CHAOSLAB_BLESS=1 cargo test --release --test suite golden` and commit it with the
//! change, so the review sees which robots moved.

use chaoslab::scenario::BUILTIN;
use chaoslab::{Scenario, World};

const STEPS: usize = 1500;
const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/digests.txt");

/// The URDF robots of `assets/robots/`, each in the quadruped's scenario.
const URDFS: [&str; 3] = ["hexapod", "snake", "quadruped"];

fn digests() -> Vec<(String, String)> {
    let run = |s: &Scenario| {
        let mut w = World::new(s);
        for _ in 0..STEPS {
            w.step().expect("finite");
        }
        w.digest()
    };
    let mut out: Vec<(String, String)> = BUILTIN
        .iter()
        .map(|(name, text)| {
            let s = Scenario::parse(text, name, &[]).expect("a built-in scenario parses");
            (name.to_string(), run(&s))
        })
        .collect();
    for name in URDFS {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("assets/robots/{name}.urdf"));
        let text = std::fs::read_to_string(&path).expect("readable");
        let read = |p: &std::path::Path| std::fs::read(p).map_err(|e| e.to_string());
        let opened = chaoslab::lab::scenario_from_text(&text, &path, &[], &read).expect("opens");
        out.push((format!("{name}.urdf"), run(&opened.scenario)));
    }
    out
}

#[test]
fn every_built_in_scenario_ends_on_its_committed_digest() {
    let now = digests();
    let text: String = now
        .iter()
        .map(|(n, d)| format!("{n} {STEPS} {d}\n"))
        .collect();
    if std::env::var_os("CHAOSLAB_BLESS").is_some() {
        std::fs::write(FILE, &text).expect("write the golden digests");
        eprintln!("golden: wrote {FILE}");
        return;
    }
    let committed = std::fs::read_to_string(FILE).unwrap_or_else(|e| {
        panic!(
            "{FILE}: {e}; create it with CHAOSLAB_BLESS=1 cargo test --release --test suite golden"
        )
    });
    let mut wrong = Vec::new();
    for (name, digest) in &now {
        let want = committed.lines().find_map(|l| {
            let mut w = l.split_whitespace();
            (w.next() == Some(name.as_str()) && w.next() == Some(&STEPS.to_string()))
                .then(|| w.next().map(str::to_string))
                .flatten()
        });
        if want.as_deref() != Some(digest.as_str()) {
            wrong.push(format!(
                "{name}: now {digest}, committed {}",
                want.unwrap_or_else(|| "nothing".to_string())
            ));
        }
    }
    assert!(
        wrong.is_empty(),
        "final states moved after {STEPS} steps (if meant, rebless with CHAOSLAB_BLESS=1 and commit):\n{}",
        wrong.join("\n")
    );
}
