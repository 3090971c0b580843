//! The one reduced-coordinate engine: a constant [`Model`] (a tree of rigid links on hinges, a
//! root that is free, planar or fixed, the links' inertias, floor-contact shapes and fluid
//! strips) and a separate mutable [`State`] (root pose and velocity, hinge angles and rates),
//! advanced by [`step`]. Every hinge holds exactly; hinge stops and floor contacts are one set of
//! velocity-level rows solved by projected Gauss–Seidel on the generalised velocities; passive
//! hinge springs are integrated implicitly in their linear part; the fluid's strip drag is a
//! passive force on any link that has strips.
//!
//! The engine knows no robot and no scenario: the robot layer compiles a robot file into a
//! [`Model`] ([`crate::sim::model::compile`]); the engine only moves it. Plain `f64` arithmetic
//! in a fixed order with every transcendental through `libm`, floor geometry through parry3d's
//! support features (in f32, deterministic), so the same model and state give the same bits
//! natively and in wasm. A step allocates nothing: [`Workspace`] holds every buffer, sized once
//! for its model.

mod model;
mod tree;

pub use model::{ContactShape, FluidStrip, Hinge, Link, Model, PlacedShape, RootKind};
pub use tree::{
    kinetic_energy_j, poses, step, Loads, Poses, SingularMassMatrix, SolveReport, State, Workspace,
    CONTACT_MARGIN_M, ERP, LIMIT_MARGIN_RAD,
};

#[cfg(test)]
mod tests;

use serde::{Deserialize, Serialize};

/// Which dynamics move a robot compiled from a file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EngineKind {
    /// This module's reduced-coordinate engine (the default).
    #[default]
    Reduced,
    /// rapier3d's impulse solver on the same links, shapes and joints: the reference of
    /// `chaoslab converge` (its own `solver_iterations` apply, from the robot file).
    Rapier,
}

/// The settings of the engine for a robot compiled from a file (scenario keys `engine.*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EngineParams {
    /// Which dynamics move the links.
    pub kind: EngineKind,
    /// Sub-steps of the reduced engine per 2.5 ms physics step. [choice] 1, chosen by the
    /// closed-loop convergence test of EXPERIMENTS.md (Stage E1). On rapier (the reference
    /// engine) a fluid robot takes this many rapier steps of dt/n, its loads evaluated before
    /// each (`robot::rapier_fluid`); a ground robot on rapier uses its `solver_iterations`.
    pub physics_substeps: usize,
    /// Gauss–Seidel sweeps at most per sub-step for the contacts and stops (it stops earlier
    /// once converged). [choice] 50, as the quadruped's reduced engine.
    pub contact_iterations: usize,
    /// The sweep stops once no row's velocity changes by more than this (m/s, rad/s). [choice]
    /// 1e-3, as the quadruped's reduced engine (Stage 0Q6).
    pub contact_tolerance_m_s: f64,
    /// Whether the muscles' stiffness and damping are integrated implicitly (backward Euler on
    /// their linear part: stable for any link at the full step); `false` applies the muscle
    /// torques explicitly, as the built-in robots' engines do (for comparisons). [choice] true:
    /// a muscle rule sized for a heavy limb stays stable on a light one (a removed limb's
    /// parent, a light URDF link).
    pub implicit_muscles: bool,
    /// Rapier's solver iterations per rapier step for a fluid robot on the reference engine
    /// (`kind = "rapier"`; a ground robot there uses its file's `solver_iterations`, the one
    /// engine ignores it). [choice] 1, as every fluid reference run before Stage T4; more is a
    /// diagnostic of the reference's own convergence.
    pub rapier_iterations: usize,
}

impl Default for EngineParams {
    fn default() -> Self {
        Self {
            kind: EngineKind::Reduced,
            physics_substeps: 1,
            contact_iterations: 50,
            contact_tolerance_m_s: 1e-3,
            implicit_muscles: true,
            rapier_iterations: 1,
        }
    }
}
