//! chaoslab: a lab in which a robot discovers how to move.
//!
//! Layers (see ARCHITECTURE.md): [`sim`] is the pure deterministic core (controller, muscles,
//! robots, fluid, world step, scene snapshot); [`analysis`] measures runs; [`scenario`] loads and
//! validates run descriptions; [`cli`] holds the headless commands. The `gui` feature will add the
//! window on top; nothing below depends on it.

pub mod analysis;
#[cfg(feature = "gui")]
pub mod app;
pub mod cli;
#[cfg(feature = "gui")]
pub mod render;
pub mod scenario;
pub mod sim;
#[cfg(feature = "gui")]
pub mod ui;

pub use scenario::Scenario;
pub use sim::world::World;
