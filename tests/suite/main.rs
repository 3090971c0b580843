//! The integration tests, as one test binary with a module per area (one link of the whole GUI
//! stack instead of one per file; `tests/alloc.rs` stays its own binary because it installs a
//! counting global allocator). Run one area with `cargo test --release --test suite ui::`.

mod batch;
mod classify;
mod cli;
mod convergence;
mod damage;
mod determinism;
mod emergence;
mod engine;
mod fuzz;
mod golden;
mod lab;
mod layers;
mod overlays;
mod physics;
mod quadruped;
mod render;
mod robots;
mod shaders;
mod signs;
mod soak;
mod ui;
mod urdf;
mod validation;

/// A robot file, URDF or scenario (`path` relative to the repository, or absolute) opened as the
/// loaders open it, under the overrides `sets`.
pub fn open_repo_file(path: &str, sets: &[&str]) -> chaoslab::Scenario {
    try_open_repo_file(path, sets).expect("opens")
}

/// Why [`open_repo_file`] refuses `path` with `sets`.
pub fn open_repo_file_err(path: &str, sets: &[&str]) -> String {
    try_open_repo_file(path, sets)
        .map(|_| ())
        .expect_err("refused")
}

fn try_open_repo_file(path: &str, sets: &[&str]) -> Result<chaoslab::Scenario, String> {
    use std::path::Path;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    let text = std::fs::read_to_string(&path).expect("readable");
    let read = |p: &Path| std::fs::read(p).map_err(|e| e.to_string());
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    chaoslab::lab::scenario_from_text(&text, &path, &sets, &read).map(|o| o.scenario)
}

/// Joint angle (rad) and rate (rad/s) of unit `unit` after `steps` physics steps of +1 Nm on it
/// alone, the other units slack: the sign tests' probe.
pub fn after_one_newton_metre(
    body: &mut chaoslab::sim::robot::articulated::Articulated,
    unit: usize,
    steps: usize,
) -> (f64, f64) {
    let mut torques = vec![0.0; body.n_units()];
    torques[unit] = 1.0;
    for _ in 0..steps {
        body.apply_loads(&torques);
        body.step_physics();
    }
    body.joint(unit)
}

/// A world's digest after `steps` steps of `scenario`.
pub fn digest_after(scenario: &chaoslab::Scenario, steps: usize) -> String {
    let mut w = chaoslab::World::new(scenario);
    for _ in 0..steps {
        w.step().expect("finite");
    }
    w.digest()
}
