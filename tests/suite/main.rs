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
