//! The robot body the world steps: one [`Body`] for every robot — a robot file, a URDF, or the
//! paper's swimmer and quadruped built from their parameters ([`crate::sim::model::swimmer`],
//! [`crate::sim::model::quadruped`]) — compiled into the one engine's constant model and moved
//! by it ([`articulated`], [`crate::sim::engine`]), or by rapier3d as the reference engine.
//!
//! The body hides which robot it is from the world step: it reports joint states, centre of
//! mass and scene shapes, takes one torque per motor unit from the controller's outputs through
//! the muscles, applies damage (a [`Damage`] command: an edit of the spec recompiled with the
//! state carried over, or a flag in the state), and steps. It knows no scenario: the scenario
//! layer hands it a spec and the engine's settings.

pub mod articulated;
mod rapier_fluid;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::sim::engine::EngineParams;
use crate::sim::model::quadruped::N_JOINTS;
use crate::sim::model::spec;
use crate::sim::model::swimmer::N_ARMS;
use crate::sim::neural::{BvpForm, Controller, ControllerInputs};
use crate::sim::scene::{Load, Part, SceneBody};
use crate::sim::DT_S;

/// Collision group of a ground robot's links: they touch only the floor.
pub(crate) const ROBOT_GROUP: rapier3d::geometry::Group = rapier3d::geometry::Group::GROUP_1;
/// Collision group of the floor.
pub(crate) const GROUND_GROUP: rapier3d::geometry::Group = rapier3d::geometry::Group::GROUP_2;

/// A damage (or repair) to the body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Damage {
    /// Set the fin of `arm` (1–4) to `fraction` of its length (paper: 0.1).
    ShortenFin {
        /// Arm number, 1–4.
        arm: usize,
        /// New length as a fraction of the full length, in (0, 1].
        fraction: f64,
    },
    /// Remove `arm` (1–4) and its fin.
    RemoveArm {
        /// Arm number, 1–4.
        arm: usize,
    },
    /// Re-attach a removed `arm` (1–4).
    RestoreArm {
        /// Arm number, 1–4.
        arm: usize,
    },
    /// Quadruped: switch off both muscles of `joint` (1–8; 2·leg − 1 is a hip, 2·leg its knee).
    DisableJoint {
        /// Joint number, 1–8.
        joint: usize,
    },
    /// Quadruped: switch a joint's muscles back on.
    EnableJoint {
        /// Joint number, 1–8.
        joint: usize,
    },
    /// Quadruped: set lower leg `leg` (1–4) to `fraction` of its length.
    ShortenLowerLeg {
        /// Leg number, 1–4 (front-left, front-right, rear-left, rear-right).
        leg: usize,
        /// New length as a fraction of the full length, in (0, 1].
        fraction: f64,
    },
    /// A robot from a file: put its damage handle `handle` (1-based, in the file's order) in
    /// place (`active = true`) or undo it.
    Handle {
        /// Handle number, 1 to the file's count.
        handle: usize,
        /// In place (true) or undone (false).
        active: bool,
    },
}

/// The angle (rad, in (−π, π]) of a hinge whose relative rotation `rel` (child joint frame in
/// the parent's) turns about the frames' x axis.
pub(crate) fn hinge_angle_rad(rel: glam::Quat) -> f32 {
    let angle = 2.0 * libm::atan2f(rel.x, rel.w);
    if angle > std::f32::consts::PI {
        angle - std::f32::consts::TAU
    } else if angle < -std::f32::consts::PI {
        angle + std::f32::consts::TAU
    } else {
        angle
    }
}

/// The collision groups of a ground robot's links.
pub(crate) fn robot_groups() -> rapier3d::geometry::InteractionGroups {
    use rapier3d::geometry::{InteractionGroups, InteractionTestMode};
    InteractionGroups::new(ROBOT_GROUP, GROUND_GROUP, InteractionTestMode::And)
}

/// A rapier world for a robot on the ground (the reference engine's, and every body's rapier
/// mirror of shapes and masses): gravity along −z, the step's dt, `solver_iterations` (one PGS
/// pass each, no joint warm start), no continuous collision detection (the
/// bodies move slowly), and the floor as the half-space z ≤ 0 with `friction` (a capsule–plane
/// contact is a support-point query, several times cheaper than capsule–box, and has no edge),
/// inserted first.
pub(crate) fn ground_world(
    gravity_m_s2: f64,
    friction: f32,
    solver_iterations: usize,
) -> rapier3d::pipeline::PhysicsWorld {
    use rapier3d::prelude::*;
    let mut physics = PhysicsWorld::new();
    physics.gravity = glam::Vec3::new(0.0, 0.0, -gravity_m_s2 as f32);
    physics.integration_parameters.dt = DT_S as f32;
    physics.integration_parameters.num_solver_iterations = solver_iterations.max(1);
    physics.integration_parameters.num_internal_pgs_iterations = 1;
    physics.integration_parameters.warmstart_joints = false;
    physics.integration_parameters.max_ccd_substeps = 0;
    let ground = physics.insert_body(RigidBodyBuilder::fixed());
    physics.colliders.insert_with_parent(
        ColliderBuilder::new(SharedShape::halfspace(glam::Vec3::Z))
            .friction(friction)
            .collision_groups(InteractionGroups::new(
                GROUND_GROUP,
                ROBOT_GROUP,
                InteractionTestMode::And,
            )),
        ground,
        &mut physics.bodies,
    );
    physics
}

/// Centre of mass (x, y) of `parts` and its velocity in the horizontal plane, mass-weighted; the
/// first part's position (at rest) if they have no mass.
pub fn horizontal_com(
    bodies: &rapier3d::dynamics::RigidBodySet,
    parts: impl Iterator<Item = rapier3d::dynamics::RigidBodyHandle> + Clone,
) -> ([f64; 2], [f64; 2]) {
    let (mut m, mut pos, mut vel) = (0.0f64, [0.0f64; 2], [0.0f64; 2]);
    for h in parts.clone() {
        let b = &bodies[h];
        let mass = b.mass() as f64;
        let c = b.center_of_mass();
        let v = b.linvel();
        m += mass;
        pos[0] += mass * c.x as f64;
        pos[1] += mass * c.y as f64;
        vel[0] += mass * v.x as f64;
        vel[1] += mass * v.y as f64;
    }
    if m <= 0.0 {
        let t = parts
            .clone()
            .next()
            .map_or(glam::Vec3::ZERO, |h| bodies[h].translation());
        return ([t.x as f64, t.y as f64], [0.0, 0.0]);
    }
    ([pos[0] / m, pos[1] / m], [vel[0] / m, vel[1] / m])
}

/// When, within a physics step, the controller advances and where its outputs are read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlTiming {
    /// `Some(h)`: the controller takes one RK4 step of `h` (s) now, from sensors read now;
    /// `None`: it holds (`controller.update_every_steps` > 1, between updates).
    pub update_dt_s: Option<f64>,
    /// How far through the controller's last step its outputs are read for the torques: 1 is
    /// its end (every step at k = 1), j / k for the j-th physics step of an update.
    pub output_fraction: f64,
    /// The share of the oscillators' outputs the muscles receive, in [0, 1]: 1 but during a
    /// start ramp (`controller.start_ramp_cycles`).
    pub drive: f64,
}

impl ControlTiming {
    /// The paper's scheme: one controller step of [`DT_S`] per physics step, torques from the
    /// new outputs.
    pub const EVERY_STEP: ControlTiming = ControlTiming {
        update_dt_s: Some(DT_S),
        output_fraction: 1.0,
        drive: 1.0,
    };
}

/// One control step of muscle-stretch motor units (the quadruped's rules, and every robot
/// file's): when the controller updates, each muscle senses its stretch, s = (σ + 1)(1 ∓ θ/Φ) − 2
/// (eq. A.13), from the activations of the current outputs and the joint angle, and the
/// controller steps with those sensors and the COM velocity; then the outputs at `timing`'s
/// point give the torques (0 where `on` is false) and each muscle pair's stiffness
/// β(σ_l + σ_r + γ) (Nm/rad; its damping is the muscle's δ), for an engine that integrates the
/// muscle implicitly.
#[allow(clippy::too_many_arguments)]
fn stretch_control(
    joints: &[(f64, f64)],
    muscles: &[crate::sim::muscle::MuscleParams],
    on: &[bool],
    velocity_mps: [f64; 2],
    controller: &mut Controller,
    timing: ControlTiming,
    sensors: &mut [f64],
    torques_nm: &mut [f64],
    stiffness_nm_per_rad: &mut [f64],
) {
    if let Some(h_s) = timing.update_dt_s {
        for (j, &(th, thd)) in joints.iter().enumerate() {
            let muscle = &muscles[j];
            let phi = muscle.phi_rad();
            let out = muscle.torque(
                timing.drive * controller.x_out(2 * j),
                timing.drive * controller.x_out(2 * j + 1),
                th,
                thd,
            );
            sensors[2 * j] = (out.sigma_l + 1.0) * (1.0 - th / phi) - 2.0;
            sensors[2 * j + 1] = (out.sigma_r + 1.0) * (1.0 + th / phi) - 2.0;
        }
        controller.step(
            h_s,
            &ControllerInputs {
                sensors: &*sensors,
                velocity_mps,
            },
        );
    }
    muscle_outputs(
        joints,
        muscles,
        on,
        controller,
        timing,
        torques_nm,
        stiffness_nm_per_rad,
    );
}

/// Each unit's muscle torque from the controller's outputs at `timing`'s fraction of its step,
/// times its drive (0 where `on` is false), and its stiffness where `stiffness_nm_per_rad` has
/// room for it: the output half of every robot's control step, whatever the sensors.
fn muscle_outputs(
    joints: &[(f64, f64)],
    muscles: &[crate::sim::muscle::MuscleParams],
    on: &[bool],
    controller: &Controller,
    timing: ControlTiming,
    torques_nm: &mut [f64],
    stiffness_nm_per_rad: &mut [f64],
) {
    let (w, drive) = (timing.output_fraction, timing.drive);
    unit_torques(
        joints,
        muscles,
        on,
        // 1·x is x, bit for bit: without a ramp the torques are unchanged.
        |j| {
            (
                drive * controller.x_out_between(2 * j, w),
                drive * controller.x_out_between(2 * j + 1, w),
            )
        },
        torques_nm,
        stiffness_nm_per_rad,
    );
}

/// Each unit's muscle torque from its oscillator outputs `x(j) = (x_l, x_r)` (0 where `on` is
/// false), and its stiffness where `stiffness_nm_per_rad` has room for it.
fn unit_torques(
    joints: &[(f64, f64)],
    muscles: &[crate::sim::muscle::MuscleParams],
    on: &[bool],
    x: impl Fn(usize) -> (f64, f64),
    torques_nm: &mut [f64],
    stiffness_nm_per_rad: &mut [f64],
) {
    for (j, &(th, thd)) in joints.iter().enumerate() {
        let (x_l, x_r) = x(j);
        let out = muscles[j].torque(x_l, x_r, th, thd);
        torques_nm[j] = if on[j] { out.torque_nm } else { 0.0 };
        if let Some(k) = stiffness_nm_per_rad.get_mut(j) {
            *k = if on[j] {
                muscles[j].stiffness_nm_per_rad(&out)
            } else {
                0.0
            };
        }
    }
}

/// One switch of a body's damage panel (and of a click in the view): which limb it belongs to,
/// its label, whether the damage is in place now, and the commands that make and undo it.
#[derive(Debug, Clone, PartialEq)]
pub struct DamageToggle {
    /// The limb (0-based), see [`Body::limb_name`].
    pub limb: usize,
    /// The switch's label, e.g. `fin 10 %`.
    pub label: String,
    /// Whether the damage is in place now.
    pub damaged: bool,
    /// The damage.
    pub damage: Damage,
    /// Its repair.
    pub repair: Damage,
}

/// Names of the 13 words [`body_words`] gives per body.
pub const BODY_WORD_NAMES: [&str; 13] = [
    "x", "y", "z", "qx", "qy", "qz", "qw", "vx", "vy", "vz", "wx", "wy", "wz",
];

/// A body's pose and velocity as 13 words: translation, rotation (x, y, z, w), linear and angular
/// velocity. The one layout used for digests and blow-up checks.
pub fn body_words(b: &rapier3d::dynamics::RigidBody) -> [f32; 13] {
    pose_words(b.translation(), *b.rotation(), b.linvel(), b.angvel())
}

/// [`body_words`] of a pose and velocities held outside rapier.
pub fn pose_words(t: glam::Vec3, r: glam::Quat, v: glam::Vec3, w: glam::Vec3) -> [f32; 13] {
    [
        t.x, t.y, t.z, r.x, r.y, r.z, r.w, v.x, v.y, v.z, w.x, w.y, w.z,
    ]
}

/// The first non-finite of a body's [`body_words`]: its name and value.
pub fn first_non_finite_in(words: &[f32; 13]) -> Option<(&'static str, f64)> {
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
            RobotKind::Swimmer => N_ARMS,
            RobotKind::Quadruped => N_JOINTS,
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
/// A robot body: a robot spec compiled into the one engine (or the reference engine), with
/// its motion, damage and sensors.
pub struct Body(Box<articulated::Articulated>);

impl Body {
    /// Compiles a (validated) robot spec onto the engine `engine` names, at rest.
    pub fn new(spec: &spec::RobotSpec, engine: &EngineParams) -> Self {
        Body(Box::new(articulated::Articulated::with_engine(
            spec, engine,
        )))
    }

    /// The compiled body: its spec, links and engine state.
    pub fn articulated(&self) -> &articulated::Articulated {
        &self.0
    }

    /// Puts the whole body in uniform motion at `velocity_m_s` (x, y), its joints still (on the
    /// one engine; see [`articulated::Articulated::set_drift_velocity`]).
    pub fn set_drift_velocity(&mut self, velocity_m_s: [f64; 2]) {
        self.0.set_drift_velocity(velocity_m_s);
    }

    /// Applies the muscle torques of prescribed oscillator outputs, `x[k] = (x_l, x_r)` for
    /// unit k, with no controller (written to `torques_nm`): the prescribed probes' path
    /// through the same muscles and loads as [`Body::control`].
    pub fn drive_muscles(&mut self, x: &[(f64, f64)], torques_nm: &mut [f64]) {
        let a = &mut self.0;
        let mut b = a.take_unit_buffers();
        unit_torques(
            &b.joints,
            a.muscles(),
            &b.on,
            |k| x[k],
            torques_nm,
            &mut b.stiffness,
        );
        a.apply_muscle_loads(torques_nm, &b.stiffness);
        a.return_unit_buffers(b);
    }

    /// The swimmer form's sensor of unit `k`: its fin's bending φ (rad), for a body in water
    /// whose unit has a fin.
    pub fn fin_angle_rad(&self, k: usize) -> Option<f64> {
        let a = &self.0;
        (a.in_fluid() && k < a.n_units())
            .then(|| a.fin_link(k).map(|_| a.fin_angle_rad(k)))
            .flatten()
    }

    /// One control step before the physics. When `timing` says the controller updates now, it
    /// reads the body's sensors into `sensors` (one per oscillator: in water the fin angle φ
    /// and −φ, eq. A.11–A.12; on the ground the muscle stretch, eq. A.13) and advances
    /// `controller` with them and the COM velocity; then it applies the muscle torques of the
    /// outputs at `timing`'s point (written to `torques_nm`, one per motor unit; 0 for a removed
    /// limb or a disabled joint).
    pub fn control(
        &mut self,
        controller: &mut Controller,
        timing: ControlTiming,
        sensors: &mut [f64],
        torques_nm: &mut [f64],
    ) {
        let a = &mut self.0;
        // The body's own buffers: the step allocates nothing.
        let mut b = a.take_unit_buffers();
        if a.in_fluid() {
            // The swimmer form (eq. A.11–A.12): unit k senses its fin's bending, φ and −φ.
            if let Some(h_s) = timing.update_dt_s {
                for k in 0..a.n_units() {
                    let phi = a.fin_angle_rad(k);
                    sensors[2 * k] = phi;
                    sensors[2 * k + 1] = -phi;
                }
                let (_, v) = a.com();
                controller.step(
                    h_s,
                    &ControllerInputs {
                        sensors: &*sensors,
                        velocity_mps: v,
                    },
                );
            }
            muscle_outputs(
                &b.joints,
                a.muscles(),
                &b.on,
                controller,
                timing,
                torques_nm,
                &mut b.stiffness,
            );
        } else {
            let (_, v) = a.com();
            stretch_control(
                &b.joints,
                a.muscles(),
                &b.on,
                v,
                controller,
                timing,
                sensors,
                torques_nm,
                &mut b.stiffness,
            );
        }
        a.apply_muscle_loads(torques_nm, &b.stiffness);
        a.return_unit_buffers(b);
    }

    /// Applies a damage (or its repair). Validation refuses damage that does not fit the robot;
    /// a UI command of the wrong kind does nothing.
    pub fn apply_damage(&mut self, d: Damage) {
        let a = &mut self.0;
        match d {
            Damage::Handle { handle, active } if handle >= 1 => a.set_handle(handle - 1, active),
            Damage::Handle { .. } => {}
            // The paper's damage commands on its robots built from their parameters (their
            // links are named `fin_k`, `arm_k`, `lower_k` there).
            d => paper_damage(a, d),
        }
    }

    /// Feeds the damage state (limbs present, link fractions, muscles on) into a state digest.
    pub fn hash_damage(&self, h: &mut Sha256) {
        let (flags, scales) = self.0.damage_words();
        h.update(&flags);
        for f in scales {
            h.update(f.to_bits().to_le_bytes());
        }
    }

    /// Number of motor units (one BVP pair and one muscle pair each).
    pub fn n_units(&self) -> usize {
        self.0.n_units()
    }

    /// Whether the body moves in water (the scene draws water and fluid forces).
    pub fn in_water(&self) -> bool {
        self.0.in_fluid()
    }

    /// Whether the paper's behaviour classes (ST, STC, R, PL, VB, BA: `analysis::classify`)
    /// describe this body's gaits: a four-unit swimmer's; the paper defines none for the
    /// quadruped.
    pub fn has_behaviour_classes(&self) -> bool {
        self.0.in_fluid() && self.0.n_units() == N_ARMS
    }

    /// Limbs (the swimmer's arms, the quadruped's legs), each one row of the damage panel and one
    /// colour in the plots.
    pub fn limb_count(&self) -> usize {
        self.0.spec().limb_count()
    }

    /// Limb `k`'s name (0-based `k`, numbered from 1 as the paper does).
    pub fn limb_name(&self, k: usize) -> String {
        let a = &self.0;
        if a.in_fluid() {
            format!("arm {}", k + 1)
        } else if a.spec().name == "quadruped" {
            format!("leg {}", k + 1)
        } else {
            format!("limb {}", k + 1)
        }
    }

    /// The body's damage handles as switches, limb by limb, with their state now.
    pub fn damage_toggles(&self) -> Vec<DamageToggle> {
        let a = &self.0;
        a.spec()
            .damages
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let handle = i + 1;
                DamageToggle {
                    limb: a.handle_limb(i).unwrap_or(0),
                    label: d.label().to_string(),
                    damaged: a.handle_active(i),
                    damage: Damage::Handle {
                        handle,
                        active: true,
                    },
                    repair: Damage::Handle {
                        handle,
                        active: false,
                    },
                }
            })
            .collect()
    }

    /// What a click on `part` in the view asks for: a switch of the clicked distal part (a fin,
    /// a lower leg, a tibia) flipped — the first switch on a link drawn as that part, else the
    /// first of its limb; nothing for the torso or an upper limb.
    pub fn click_damage(&self, part: Part) -> Option<Damage> {
        let Part::Tip(k) = part else {
            return None;
        };
        let a = &self.0;
        let toggles = self.damage_toggles();
        let on_the_part = a.spec().damages.iter().position(|d| {
            a.spec()
                .link_index(d.link())
                .is_some_and(|i| a.part_of(i) == part)
        });
        on_the_part
            .and_then(|h| toggles.get(h).cloned())
            .or_else(|| toggles.into_iter().find(|t| t.limb == k as usize))
            .map(|t| if t.damaged { t.repair } else { t.damage })
    }

    /// The motor unit whose angle stands for limb `k` (0-based) in the phase plots: the
    /// swimmer's arm joint, the quadruped's hip, a file robot's first joint in the limb.
    pub fn limb_unit(&self, k: usize) -> usize {
        self.0.limb_first_unit(k)
    }

    /// The limb (0-based) motor unit `u` belongs to.
    pub fn unit_limb(&self, u: usize) -> usize {
        self.0.unit_limb(u)
    }

    /// Joint angle (rad) and rate (rad/s) of motor unit `k`.
    pub fn joint(&self, k: usize) -> (f64, f64) {
        self.0.joint(k)
    }

    /// Motor unit `k`'s hard stops (lower, upper; rad, from the centre its angle is read from)
    /// and how far beyond them the solver may let the joint go (rad): the plausibility guard's
    /// bound; None for a continuous joint. The tolerance is 0.25 rad (2× the largest excess any
    /// engine setting ever measured, 0.117 rad: rapier at 1 iteration, EXPERIMENTS.md Stage
    /// 0Q2; the one engine's stops hold to 0.001 rad, Stage E1).
    pub fn joint_range_rad(&self, k: usize) -> Option<((f64, f64), f64)> {
        Some((self.0.stops_from_centre_rad(k)?, 0.25))
    }

    /// Centre of mass in the plane of travel (m) and its velocity (m/s).
    pub fn com(&self) -> ([f64; 2], [f64; 2]) {
        self.0.com()
    }

    /// Heading (rad).
    pub fn heading_rad(&self) -> f64 {
        self.0.heading_rad()
    }

    /// Starts every hinge away from rest ([`articulated::Articulated::perturb_joints`]).
    pub fn perturb_joints(
        &mut self,
        range_rad: f64,
        rate_range_rad_s: f64,
        uniform: &mut dyn FnMut() -> f64,
    ) {
        self.0.perturb_joints(range_rad, rate_range_rad_s, uniform);
    }

    /// The length used for "body lengths per cycle" (m).
    pub fn body_length_m(&self) -> f64 {
        self.0.spec().body_length_m
    }

    /// The triangle meshes of the robot's hull shapes, for the scene.
    pub fn scene_meshes(&self) -> &[crate::sim::scene::SceneMesh] {
        self.0.scene_meshes()
    }

    /// Body poses and shapes for a renderer (hulls name [`Body::scene_meshes`]).
    pub fn scene_bodies(&self, out: &mut Vec<SceneBody>) {
        self.0.scene_bodies(out)
    }

    /// Fluid forces and muscle torques for overlays, given the last step's muscle torques.
    pub fn loads(&self, torques_nm: &[f64], out: &mut Vec<Load>) {
        self.0.loads(torques_nm, out)
    }

    /// Every link's pose and velocity, fixed order.
    pub fn state_words(&self, out: &mut Vec<f32>) {
        self.0.state_words(out)
    }

    /// The first non-finite body variable.
    pub fn first_non_finite(&self) -> Option<(String, &'static str, f64)> {
        self.0.first_non_finite()
    }

    /// One physics step.
    pub fn step_physics(&mut self) {
        self.0.step_physics()
    }

    /// Pose of `part`'s link (origin, m; rotation), if the robot has it.
    pub fn part_pose(&self, part: Part) -> Option<(glam::Vec3, glam::Quat)> {
        self.0.part_pose(part)
    }

    /// Velocity (m/s) of world point `point_m` moving with `part`'s link.
    pub fn velocity_at(&self, part: Part, point_m: glam::Vec3) -> Option<glam::Vec3> {
        self.0.velocity_at(part, point_m)
    }

    /// Adds force `force_n` (N) at world point `point_m` on `part` to the loads of the next
    /// physics step (after [`Body::control`] has set the step's own loads).
    pub fn add_force_at(&mut self, part: Part, force_n: glam::Vec3, point_m: glam::Vec3) {
        self.0.add_force_at(part, force_n, point_m)
    }

    /// Total mass of the robot's links present (kg).
    pub fn total_mass_kg(&self) -> f32 {
        self.0.physics.bodies.iter().map(|(_, b)| b.mass()).sum()
    }

    /// The rapier body of `part`, if the robot has it.
    pub fn part_handle(&self, part: Part) -> Option<rapier3d::dynamics::RigidBodyHandle> {
        self.0.part_handle(part)
    }
}

/// The paper's damage commands on a robot compiled from the paper's builders
/// ([`builtin_spec`]): the fin of arm k is link `fin_k`, the arm `arm_k` (removed by its
/// `remove_limb` handle), the lower leg `lower_k`, joint j unit j − 1. A command naming a link
/// the robot does not have does nothing (validation refuses it first).
fn paper_damage(a: &mut articulated::Articulated, d: Damage) {
    let link = |name: String| a.spec().link_index(&name);
    match d {
        Damage::ShortenFin { arm, fraction } => {
            if let Some(at) = link(format!("fin_{arm}")) {
                a.set_link_fraction(at, fraction);
            }
        }
        Damage::ShortenLowerLeg { leg, fraction } => {
            if let Some(at) = link(format!("lower_{leg}")) {
                a.set_link_fraction(at, fraction);
            }
        }
        Damage::RemoveArm { arm } | Damage::RestoreArm { arm } => {
            let name = format!("arm_{arm}");
            let handle = a.spec().damages.iter().position(
                |h| matches!(h, spec::DamageSpec::RemoveLimb { link, .. } if *link == name),
            );
            if let Some(h) = handle {
                a.set_handle(h, matches!(d, Damage::RemoveArm { .. }));
            }
        }
        Damage::DisableJoint { joint } if joint >= 1 => a.set_unit_muscles(joint - 1, false),
        Damage::EnableJoint { joint } if joint >= 1 => a.set_unit_muscles(joint - 1, true),
        Damage::DisableJoint { .. } | Damage::EnableJoint { .. } | Damage::Handle { .. } => {}
    }
}
