//! The pure, deterministic simulation core: neural controller, muscles, robots, hydrodynamics,
//! the world step and the scene snapshot. Nothing here knows of wgpu, egui, winit or the web,
//! reads a clock, spawns a thread or does I/O.

pub mod engine;
pub mod error;
pub mod hydro;
pub mod limits;
pub mod model;
pub mod muscle;
pub mod neural;
pub mod robot;
pub mod scenario;
pub mod scene;
pub mod world;

/// The fixed step of physics and controller (s). Paper: 0.0025.
pub const DT_S: f64 = 0.0025;
