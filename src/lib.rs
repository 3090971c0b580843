//! chaoslab: a lab in which a robot discovers how to move.
//!
//! Layers (see ARCHITECTURE.md): [`sim`] is the pure deterministic core (controller, muscles,
//! robots, fluid, world step, scene snapshot); [`analysis`] measures runs; [`scenario`] loads and
//! validates run descriptions; [`lab`] runs a world live (driver, history, commands) for the
//! window, the page and the tests, without any GUI crate; `cli` holds the headless commands (native only). The `gui` feature
//! adds the renderer, the window's UI and app, and `web` (the browser entry, wasm32 only) on top;
//! nothing below depends on them.

pub mod analysis;
#[cfg(feature = "gui")]
pub mod app;
#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
#[cfg(not(target_arch = "wasm32"))]
pub mod files;
pub mod lab;
#[cfg(feature = "gui")]
pub mod render;
/// Scenarios live in the core (`sim::scenario`); this is the short path the edges use.
pub use sim::scenario;
pub mod sim;
#[cfg(feature = "gui")]
pub mod ui;
#[cfg(all(feature = "gui", target_arch = "wasm32"))]
pub mod web;

pub use scenario::Scenario;
pub use sim::world::World;
