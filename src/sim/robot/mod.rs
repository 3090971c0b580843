//! The robots: bodies in rapier3d, their sensors and where muscle torques act.
//!
//! A [`Robot`] hides which body it is from the world step: it reports joint states and raw
//! sensors, takes one torque per motor unit, and steps its own rapier world.

pub mod swimmer;

use serde::{Deserialize, Serialize};

/// Which robot a scenario builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotKind {
    /// The 4-fin swimmer (4 motor units, planar, in water).
    Swimmer,
}

impl RobotKind {
    /// Number of motor units.
    pub fn n_units(self) -> usize {
        match self {
            RobotKind::Swimmer => swimmer::N_ARMS,
        }
    }
    /// Name as used in scenario files and `bench`.
    pub fn name(self) -> &'static str {
        match self {
            RobotKind::Swimmer => "swimmer",
        }
    }
}
