//! The neural controller of the paper: BVP motor units, sensor adaptation, evaluation and
//! feedback bifurcation, oscillator learning, and the [`Controller`] that advances them together.

pub mod bvp;
pub mod controller;
pub mod evaluation;
pub mod learning;
pub mod params;
pub mod sam;

pub use bvp::BvpForm;
pub use controller::{Controller, ControllerInputs, Layout};
pub use params::ControllerParams;
