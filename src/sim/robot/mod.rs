//! The robots: bodies in rapier3d, their sensors and where muscle torques act.
//!
//! A [`Body`] hides which robot it is from the world step: it reports joint states, centre of
//! mass and scene shapes, takes one torque per motor unit, and steps its own rapier world.

pub mod planar;
pub mod quadruped;
pub mod swimmer;

use serde::{Deserialize, Serialize};

use crate::sim::neural::BvpForm;
use crate::sim::scene::{Load, SceneBody};

/// Names of the 13 words [`body_words`] gives per body.
pub const BODY_WORD_NAMES: [&str; 13] = [
    "x", "y", "z", "qx", "qy", "qz", "qw", "vx", "vy", "vz", "wx", "wy", "wz",
];

/// A body's pose and velocity as 13 words: translation, rotation (x, y, z, w), linear and angular
/// velocity. The one layout used for digests and blow-up checks.
pub fn body_words(b: &rapier3d::dynamics::RigidBody) -> [f32; 13] {
    let (t, r, v, w) = (b.translation(), b.rotation(), b.linvel(), b.angvel());
    [
        t.x, t.y, t.z, r.x, r.y, r.z, r.w, v.x, v.y, v.z, w.x, w.y, w.z,
    ]
}

/// The first non-finite word of a body: its name and value.
pub fn first_non_finite_word(b: &rapier3d::dynamics::RigidBody) -> Option<(&'static str, f64)> {
    let words = body_words(b);
    words
        .iter()
        .position(|x| !x.is_finite())
        .map(|i| (BODY_WORD_NAMES[i], words[i] as f64))
}

/// Which robot a scenario builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotKind {
    /// The 4-fin swimmer (4 motor units, planar, in water).
    Swimmer,
    /// The quadruped (8 motor units, 3D, on the ground).
    Quadruped,
}

impl RobotKind {
    /// Every robot, in a fixed order.
    pub const ALL: [RobotKind; 2] = [RobotKind::Swimmer, RobotKind::Quadruped];

    /// Number of motor units.
    pub fn n_units(self) -> usize {
        match self {
            RobotKind::Swimmer => swimmer::N_ARMS,
            RobotKind::Quadruped => quadruped::N_JOINTS,
        }
    }
    /// Name as used in scenario files and `bench`.
    pub fn name(self) -> &'static str {
        match self {
            RobotKind::Swimmer => "swimmer",
            RobotKind::Quadruped => "quadruped",
        }
    }
    /// The controller form of its motor units.
    pub fn form(self) -> BvpForm {
        match self {
            RobotKind::Swimmer => BvpForm::Swimmer,
            RobotKind::Quadruped => BvpForm::Quadruped,
        }
    }
}

/// A robot body in its own rapier world.
pub enum Body {
    /// The swimmer.
    Swimmer(swimmer::Swimmer),
    /// The quadruped.
    Quadruped(quadruped::Quadruped),
}

impl Body {
    /// Joint angle (rad) and rate (rad/s) of motor unit `k`.
    pub fn joint(&self, k: usize) -> (f64, f64) {
        match self {
            Body::Swimmer(s) => s.joint(k),
            Body::Quadruped(q) => q.joint(k),
        }
    }
    /// Motor unit `k`'s joint range ±range (rad) and how far beyond it the solver may let the
    /// joint go (rad): the plausibility guard's bound. None where no range is enforced.
    ///
    /// Tolerances: a hard stop 0.25 rad (2× the largest excess measured at any setting, 0.117 rad:
    /// the quadruped at 1 solver iteration, EXPERIMENTS.md Stage 0Q2; 0.034 at its default 2; the
    /// swimmer's reduced engine stops exactly); a soft limit 0.5 rad plus twice the deflection at
    /// which its spring balances the muscle's largest torque (it yields by design).
    pub fn joint_range_rad(&self, k: usize) -> Option<(f64, f64)> {
        let (mode, range, soft_nm_per_rad, alpha_nm) = match self {
            Body::Swimmer(s) => {
                let p = s.params();
                let stiff = p.soft_limit_stiffness_nm_per_rad;
                (
                    p.joint_limit_mode,
                    p.joint_limit_rad,
                    stiff,
                    p.muscle.alpha_nm,
                )
            }
            Body::Quadruped(q) => {
                let p = q.params();
                let range = if k % 2 == 0 {
                    p.hip_limit_rad
                } else {
                    p.knee_limit_rad
                };
                let stiff = p.soft_limit_stiffness_nm_per_rad;
                (p.joint_limit_mode, range, stiff, p.muscle.alpha_nm)
            }
        };
        match mode {
            swimmer::JointLimitMode::Hard => Some((range, 0.25)),
            // A soft spring yields until it balances the muscle (at most ≈ 2α at full
            // activation): twice that deflection on top of 0.5 rad; no spring, no range.
            swimmer::JointLimitMode::Soft if soft_nm_per_rad > 0.0 => {
                Some((range, 0.5 + 4.0 * alpha_nm / soft_nm_per_rad))
            }
            swimmer::JointLimitMode::Soft | swimmer::JointLimitMode::None => None,
        }
    }
    /// Centre of mass in the plane of travel (m) and its velocity (m/s).
    pub fn com(&self) -> ([f64; 2], [f64; 2]) {
        match self {
            Body::Swimmer(s) => s.com(),
            Body::Quadruped(q) => q.com(),
        }
    }
    /// Heading (rad).
    pub fn heading_rad(&self) -> f64 {
        match self {
            Body::Swimmer(s) => s.heading_rad(),
            Body::Quadruped(q) => q.heading_rad(),
        }
    }
    /// The length used for "body lengths per cycle" (m).
    pub fn body_length_m(&self) -> f64 {
        match self {
            Body::Swimmer(s) => {
                let p = s.params();
                p.torso_size_m + 2.0 * (p.arm_length_m + p.fin_length_m)
            }
            Body::Quadruped(q) => q.body_length_m(),
        }
    }
    /// Body poses and shapes for a renderer.
    pub fn scene_bodies(&self, out: &mut Vec<SceneBody>) {
        match self {
            Body::Swimmer(s) => s.scene_bodies(out),
            Body::Quadruped(q) => q.scene_bodies(out),
        }
    }
    /// Fluid forces and muscle torques for overlays, given the last step's muscle torques.
    pub fn loads(&self, torques_nm: &[f64], out: &mut Vec<Load>) {
        match self {
            Body::Swimmer(s) => s.loads(torques_nm, out),
            Body::Quadruped(q) => q.loads(torques_nm, out),
        }
    }
    /// Every body's pose and velocity, fixed order.
    pub fn state_words(&self, out: &mut Vec<f32>) {
        match self {
            Body::Swimmer(s) => s.state_words(out),
            Body::Quadruped(q) => q.state_words(out),
        }
    }
    /// The first non-finite body variable.
    pub fn first_non_finite(&self) -> Option<(String, &'static str, f64)> {
        match self {
            Body::Swimmer(s) => s.first_non_finite(),
            Body::Quadruped(q) => q.first_non_finite(),
        }
    }
    /// One rapier step.
    pub fn step_physics(&mut self) {
        match self {
            Body::Swimmer(s) => s.step_physics(),
            Body::Quadruped(q) => q.step_physics(),
        }
    }
    /// The rapier world holding the bodies (the reduced swimmer's mirror included: loads put on
    /// its bodies reach the reduced step).
    pub fn physics_mut(&mut self) -> &mut rapier3d::pipeline::PhysicsWorld {
        match self {
            Body::Swimmer(s) => &mut s.physics,
            Body::Quadruped(q) => &mut q.physics,
        }
    }
    /// The rapier body of `part`, if the robot has it.
    pub fn part_handle(
        &self,
        part: crate::sim::scene::Part,
    ) -> Option<rapier3d::dynamics::RigidBodyHandle> {
        match self {
            Body::Swimmer(s) => s.part_handle(part),
            Body::Quadruped(q) => q.part_handle(part),
        }
    }
    /// The swimmer, if it is one.
    pub fn as_swimmer(&self) -> Option<&swimmer::Swimmer> {
        match self {
            Body::Swimmer(s) => Some(s),
            Body::Quadruped(_) => None,
        }
    }
    /// The quadruped, if it is one.
    pub fn as_quadruped(&self) -> Option<&quadruped::Quadruped> {
        match self {
            Body::Quadruped(q) => Some(q),
            Body::Swimmer(_) => None,
        }
    }
}
