//! The robots: bodies in rapier3d, their sensors and where muscle torques act.
//!
//! A [`Body`] hides which robot it is from the world step: it reports joint states, centre of
//! mass and scene shapes, takes one torque per motor unit, and steps its own bodies — through
//! rapier, or (the paper's two robots, by default) through an exact reduced-coordinate engine
//! ([`planar`], [`floating`]) that mirrors its poses into the rapier bodies.

pub mod articulated;
pub mod floating;
mod kin;
pub mod linalg;
pub mod planar;
pub mod quadruped;
pub mod swimmer;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::sim::model::spec;
use crate::sim::neural::{BvpForm, Controller, ControllerInputs};
use crate::sim::scenario::{Damage, Scenario};
use crate::sim::scene::{Load, Part, SceneBody};
use crate::sim::DT_S;
use quadruped::{N_JOINTS, N_LEGS};
use swimmer::N_ARMS;

/// Collision group of a ground robot's links: they touch only the floor.
pub(crate) const ROBOT_GROUP: rapier3d::geometry::Group = rapier3d::geometry::Group::GROUP_1;
/// Collision group of the floor.
pub(crate) const GROUND_GROUP: rapier3d::geometry::Group = rapier3d::geometry::Group::GROUP_2;

/// The paper's two robots as robot files, generated from their default parameters:
/// `swimmer` ([`swimmer::swimmer_spec`]) and `quadruped` ([`quadruped::quadruped_spec`]). The
/// shipped `assets/robots/{swimmer,quadruped}.toml` are these (a test holds them equal).
pub fn paper_robot(name: &str) -> Option<spec::RobotSpec> {
    match name {
        "swimmer" => Some(swimmer::swimmer_spec(&swimmer::SwimmerParams::default())),
        "quadruped" => Some(quadruped::quadruped_spec(
            &quadruped::QuadrupedParams::default(),
        )),
        _ => None,
    }
}

/// The paper's robot a scenario names, as a robot spec built from its `swimmer.*` /
/// `quadruped.*` parameters ([`swimmer::swimmer_spec`], [`quadruped::quadruped_spec`]): what the
/// one engine runs for a built-in robot.
pub fn builtin_spec(scenario: &Scenario) -> spec::RobotSpec {
    match scenario.robot {
        RobotKind::Swimmer => swimmer::swimmer_spec(&scenario.swimmer),
        RobotKind::Quadruped => quadruped::quadruped_spec(&scenario.quadruped),
    }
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

/// A rapier world for a robot on the ground, shared by the built-in quadruped and robot files:
/// gravity along −z, the step's dt, the solver settings, no continuous collision detection (the
/// bodies move slowly), and the floor as the half-space z ≤ 0 with `friction` (a capsule–plane
/// contact is a support-point query, several times cheaper than capsule–box, and has no edge),
/// inserted first.
pub(crate) fn ground_world(
    gravity_m_s2: f64,
    friction: f32,
    solver_iterations: usize,
    pgs_iterations: usize,
    warmstart_joints: bool,
) -> rapier3d::pipeline::PhysicsWorld {
    use rapier3d::prelude::*;
    let mut physics = PhysicsWorld::new();
    physics.gravity = glam::Vec3::new(0.0, 0.0, -gravity_m_s2 as f32);
    physics.integration_parameters.dt = DT_S as f32;
    physics.integration_parameters.num_solver_iterations = solver_iterations.max(1);
    physics.integration_parameters.num_internal_pgs_iterations = pgs_iterations.max(1);
    physics.integration_parameters.warmstart_joints = warmstart_joints;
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
}

impl ControlTiming {
    /// The paper's scheme: one controller step of [`DT_S`] per physics step, torques from the
    /// new outputs.
    pub const EVERY_STEP: ControlTiming = ControlTiming {
        update_dt_s: Some(DT_S),
        output_fraction: 1.0,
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
                controller.x_out(2 * j),
                controller.x_out(2 * j + 1),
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
        timing.output_fraction,
        torques_nm,
        stiffness_nm_per_rad,
    );
}

/// Each unit's muscle torque from the controller's outputs at fraction `w` of its step (0 where
/// `on` is false), and its stiffness where `stiffness_nm_per_rad` has room for it: the output half
/// of every robot's control step, whatever the sensors.
fn muscle_outputs(
    joints: &[(f64, f64)],
    muscles: &[crate::sim::muscle::MuscleParams],
    on: &[bool],
    controller: &Controller,
    w: f64,
    torques_nm: &mut [f64],
    stiffness_nm_per_rad: &mut [f64],
) {
    unit_torques(
        joints,
        muscles,
        on,
        |j| {
            (
                controller.x_out_between(2 * j, w),
                controller.x_out_between(2 * j + 1, w),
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

/// The first non-finite word of a body: its name and value.
pub fn first_non_finite_word(b: &rapier3d::dynamics::RigidBody) -> Option<(&'static str, f64)> {
    first_non_finite_in(&body_words(b))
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
    /// A robot from a file.
    Articulated(Box<articulated::Articulated>),
}

impl Body {
    /// Builds the body a scenario names, at rest.
    pub fn new(scenario: &Scenario) -> Self {
        if let Some(spec) = scenario
            .robot_spec
            .as_ref()
            .filter(|_| scenario.articulated)
        {
            return Body::Articulated(Box::new(articulated::Articulated::with_engine(
                spec,
                &scenario.engine,
            )));
        }
        // The paper's robots (built in, or a file with their tree) on the one engine: compiled
        // from their builders, with the scenario's `swimmer.*` / `quadruped.*` keys.
        if scenario.robot_engine == crate::sim::scenario::RobotEngine::Articulated {
            return Body::Articulated(Box::new(articulated::Articulated::with_engine(
                &builtin_spec(scenario),
                &scenario.engine,
            )));
        }
        match scenario.robot {
            RobotKind::Swimmer => Body::Swimmer(swimmer::Swimmer::new(&scenario.swimmer)),
            RobotKind::Quadruped => Body::Quadruped(quadruped::Quadruped::new(&scenario.quadruped)),
        }
    }

    /// Applies the muscle torques of prescribed oscillator outputs, `x[k] = (x_l, x_r)` for
    /// unit k, with no controller (written to `torques_nm`): the prescribed probes' path
    /// through the same muscles and loads as [`Body::control`].
    pub fn drive_muscles(&mut self, x: &[(f64, f64)], torques_nm: &mut [f64]) {
        match self {
            Body::Swimmer(s) => {
                let states = s.arm_states();
                let joints = states.map(|st| (st.theta_rad, st.theta_dot_rad_s));
                let on: [bool; N_ARMS] = std::array::from_fn(|k| s.has_arm(k));
                let mut torques = [0.0; N_ARMS];
                let muscles = [s.params().muscle; N_ARMS];
                unit_torques(&joints, &muscles, &on, |k| x[k], &mut torques, &mut []);
                torques_nm[..N_ARMS].copy_from_slice(&torques);
                s.apply_loads(&torques, &states);
            }
            Body::Quadruped(q) => {
                let joints: [(f64, f64); N_JOINTS] = std::array::from_fn(|j| q.joint(j));
                let on: [bool; N_JOINTS] = std::array::from_fn(|j| q.muscles_on(j));
                let mut torques = [0.0; N_JOINTS];
                let muscles = [q.params().muscle; N_JOINTS];
                unit_torques(&joints, &muscles, &on, |j| x[j], &mut torques, &mut []);
                torques_nm[..N_JOINTS].copy_from_slice(&torques);
                q.apply_loads(&torques);
            }
            Body::Articulated(a) => {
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
        }
    }

    /// The swimmer form's sensor of unit `k`: its fin's bending φ (rad), for a body in water
    /// whose unit has a fin.
    pub fn fin_angle_rad(&self, k: usize) -> Option<f64> {
        match self {
            Body::Swimmer(s) => (k < N_ARMS).then(|| s.fin(k).0),
            Body::Articulated(a) if a.in_fluid() && k < a.n_units() => {
                a.fin_link(k).map(|_| a.fin_angle_rad(k))
            }
            _ => None,
        }
    }

    /// One control step before the physics. When `timing` says the controller updates now, it
    /// reads the body's sensors into `sensors` (one per oscillator: the swimmer's fin angle φ
    /// and −φ; the quadruped's muscle stretch, eq. A.13) and advances `controller` with them and
    /// the COM velocity; then it applies the muscle torques of the outputs at `timing`'s point
    /// (written to `torques_nm`, one per motor unit; 0 for a removed arm or a disabled joint).
    pub fn control(
        &mut self,
        controller: &mut Controller,
        timing: ControlTiming,
        sensors: &mut [f64],
        torques_nm: &mut [f64],
    ) {
        let w = timing.output_fraction;
        match self {
            Body::Swimmer(swimmer) => {
                let states = swimmer.arm_states();
                if let Some(h_s) = timing.update_dt_s {
                    for (k, st) in states.iter().enumerate() {
                        sensors[2 * k] = st.phi_rad;
                        sensors[2 * k + 1] = -st.phi_rad;
                    }
                    let (_, v) = swimmer.com();
                    controller.step(
                        h_s,
                        &ControllerInputs {
                            sensors: &*sensors,
                            velocity_mps: v,
                        },
                    );
                }
                let muscle = swimmer.params().muscle;
                let mut torques = [0.0; N_ARMS];
                for (k, st) in states.iter().enumerate() {
                    let (x_l, x_r) = (
                        controller.x_out_between(2 * k, w),
                        controller.x_out_between(2 * k + 1, w),
                    );
                    let out = muscle.torque(x_l, x_r, st.theta_rad, st.theta_dot_rad_s);
                    torques[k] = if swimmer.has_arm(k) {
                        out.torque_nm
                    } else {
                        0.0
                    };
                }
                torques_nm.copy_from_slice(&torques);
                swimmer.apply_loads(&torques, &states);
            }
            Body::Quadruped(quad) => {
                let joints: [(f64, f64); N_JOINTS] = std::array::from_fn(|j| quad.joint(j));
                let (_, v) = quad.com();
                let on: [bool; N_JOINTS] = std::array::from_fn(|j| quad.muscles_on(j));
                let muscle = quad.params().muscle;
                stretch_control(
                    &joints,
                    &[muscle; N_JOINTS],
                    &on,
                    v,
                    controller,
                    timing,
                    sensors,
                    torques_nm,
                    &mut [],
                );
                let mut torques = [0.0; N_JOINTS];
                torques.copy_from_slice(torques_nm);
                quad.apply_loads(&torques);
            }
            Body::Articulated(a) if a.in_fluid() => {
                // The swimmer form (eq. A.11–A.12): unit k senses its fin's bending, φ and −φ.
                let n = a.n_units();
                if let Some(h_s) = timing.update_dt_s {
                    for k in 0..n {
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
                let mut b = a.take_unit_buffers();
                muscle_outputs(
                    &b.joints,
                    a.muscles(),
                    &b.on,
                    controller,
                    w,
                    torques_nm,
                    &mut b.stiffness,
                );
                a.apply_muscle_loads(torques_nm, &b.stiffness);
                a.return_unit_buffers(b);
            }
            Body::Articulated(a) => {
                // The body's own buffers: the step allocates nothing.
                let mut b = a.take_unit_buffers();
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
                a.apply_muscle_loads(torques_nm, &b.stiffness);
                a.return_unit_buffers(b);
            }
        }
    }

    /// Applies a damage (or its repair). Validation refuses damage that does not fit the robot;
    /// a UI command of the wrong kind does nothing.
    pub fn apply_damage(&mut self, d: Damage) {
        let d = match (&*self, d) {
            (Body::Swimmer(_) | Body::Quadruped(_), Damage::Handle { handle, active }) => {
                match self.builtin_handle(handle, active) {
                    Some(d) => d,
                    None => return,
                }
            }
            _ => d,
        };
        match (self, d) {
            (Body::Swimmer(s), Damage::ShortenFin { arm, fraction }) => {
                s.set_fin_fraction(arm - 1, fraction)
            }
            (Body::Swimmer(s), Damage::RemoveArm { arm }) => s.set_arm_present(arm - 1, false),
            (Body::Swimmer(s), Damage::RestoreArm { arm }) => s.set_arm_present(arm - 1, true),
            (Body::Quadruped(q), Damage::DisableJoint { joint }) => {
                q.set_muscles_on(joint - 1, false)
            }
            (Body::Quadruped(q), Damage::EnableJoint { joint }) => {
                q.set_muscles_on(joint - 1, true)
            }
            (Body::Quadruped(q), Damage::ShortenLowerLeg { leg, fraction }) => {
                q.set_lower_fraction(leg - 1, fraction)
            }
            (Body::Articulated(a), Damage::Handle { handle, active }) if handle >= 1 => {
                a.set_handle(handle - 1, active)
            }
            // The paper's damage commands on its robots compiled from their builders (their
            // links are named `fin_k`, `arm_k`, `lower_k` there).
            (Body::Articulated(a), d) => paper_damage(a, d),
            // Validation refuses damage that does not fit the robot; a UI command of the
            // wrong kind does nothing.
            _ => {}
        }
    }

    /// A hand-built body's damage for handle `handle` (1-based) of its robot file, in the order
    /// [`swimmer::swimmer_spec`] and [`quadruped::quadruped_spec`] list them: per arm the fin at
    /// 10 % and the arm removed; per leg the lower leg at 50 %, the hip off, the knee off.
    fn builtin_handle(&self, handle: usize, active: bool) -> Option<Damage> {
        let h = handle.checked_sub(1)?;
        match self {
            Body::Swimmer(_) if h < 2 * N_ARMS => {
                let arm = h / 2 + 1;
                Some(match (h % 2, active) {
                    (0, on) => Damage::ShortenFin {
                        arm,
                        fraction: if on { 0.1 } else { 1.0 },
                    },
                    (_, true) => Damage::RemoveArm { arm },
                    (_, false) => Damage::RestoreArm { arm },
                })
            }
            Body::Quadruped(_) if h < 3 * N_LEGS => {
                let leg = h / 3 + 1;
                let joint = 2 * (leg - 1) + h % 3;
                Some(match (h % 3, active) {
                    (0, on) => Damage::ShortenLowerLeg {
                        leg,
                        fraction: if on { 0.5 } else { 1.0 },
                    },
                    (_, true) => Damage::DisableJoint { joint },
                    (_, false) => Damage::EnableJoint { joint },
                })
            }
            _ => None,
        }
    }

    /// Feeds the damage state (arms present, fin and lower-leg fractions, muscles on) into a
    /// state digest.
    pub fn hash_damage(&self, h: &mut Sha256) {
        match self {
            Body::Swimmer(s) => {
                for k in 0..N_ARMS {
                    h.update([u8::from(s.has_arm(k))]);
                    h.update(s.fin_fraction(k).to_bits().to_le_bytes());
                }
            }
            Body::Quadruped(q) => {
                for j in 0..N_JOINTS {
                    h.update([u8::from(q.muscles_on(j))]);
                }
                for l in 0..N_LEGS {
                    h.update(q.lower_fraction(l).to_bits().to_le_bytes());
                }
            }
            Body::Articulated(a) => {
                let (flags, scales) = a.damage_words();
                h.update(&flags);
                for f in scales {
                    h.update(f.to_bits().to_le_bytes());
                }
            }
        }
    }

    /// Number of motor units (one BVP pair and one muscle pair each).
    pub fn n_units(&self) -> usize {
        match self {
            Body::Swimmer(_) => swimmer::N_ARMS,
            Body::Quadruped(_) => quadruped::N_JOINTS,
            Body::Articulated(a) => a.n_units(),
        }
    }

    /// The robot file's body, if it is one.
    pub fn as_articulated(&self) -> Option<&articulated::Articulated> {
        match self {
            Body::Articulated(a) => Some(a),
            _ => None,
        }
    }

    /// Whether the body moves in water (the scene draws water and fluid forces).
    pub fn in_water(&self) -> bool {
        match self {
            Body::Swimmer(_) => true,
            Body::Quadruped(_) => false,
            Body::Articulated(a) => a.in_fluid(),
        }
    }

    /// Whether the paper's behaviour classes (ST, STC, R, PL, VB, BA: `analysis::classify`)
    /// describe this body's gaits: the swimmer's; the paper defines none for the quadruped.
    pub fn has_behaviour_classes(&self) -> bool {
        match self {
            Body::Swimmer(_) => true,
            Body::Quadruped(_) => false,
            Body::Articulated(a) => a.in_fluid() && a.n_units() == N_ARMS,
        }
    }

    /// Limbs (the swimmer's arms, the quadruped's legs), each one row of the damage panel and one
    /// colour in the plots.
    pub fn limb_count(&self) -> usize {
        match self {
            Body::Swimmer(_) => swimmer::N_ARMS,
            Body::Quadruped(_) => quadruped::N_LEGS,
            Body::Articulated(a) => a.spec().limb_count(),
        }
    }

    /// Limb `k`'s name (0-based `k`, numbered from 1 as the paper does).
    pub fn limb_name(&self, k: usize) -> String {
        match self {
            Body::Swimmer(_) => format!("arm {}", k + 1),
            Body::Quadruped(_) => format!("leg {}", k + 1),
            Body::Articulated(a) if a.in_fluid() => format!("arm {}", k + 1),
            Body::Articulated(a) if a.spec().name == "quadruped" => format!("leg {}", k + 1),
            Body::Articulated(_) => format!("limb {}", k + 1),
        }
    }

    /// The body's damage handles as switches, limb by limb, with their state now.
    pub fn damage_toggles(&self) -> Vec<DamageToggle> {
        let mut out = Vec::new();
        match self {
            Body::Swimmer(s) => {
                for k in 0..swimmer::N_ARMS {
                    let arm = k + 1;
                    out.push(DamageToggle {
                        limb: k,
                        label: "fin 10 %".into(),
                        damaged: s.fin_fraction(k) < 1.0,
                        damage: Damage::ShortenFin { arm, fraction: 0.1 },
                        repair: Damage::ShortenFin { arm, fraction: 1.0 },
                    });
                    out.push(DamageToggle {
                        limb: k,
                        label: "removed".into(),
                        damaged: !s.has_arm(k),
                        damage: Damage::RemoveArm { arm },
                        repair: Damage::RestoreArm { arm },
                    });
                }
            }
            Body::Quadruped(q) => {
                for k in 0..quadruped::N_LEGS {
                    let leg = k + 1;
                    out.push(DamageToggle {
                        limb: k,
                        label: "short".into(),
                        damaged: q.lower_fraction(k) < 1.0,
                        damage: Damage::ShortenLowerLeg { leg, fraction: 0.5 },
                        repair: Damage::ShortenLowerLeg { leg, fraction: 1.0 },
                    });
                    for (j, label) in [(2 * k, "hip off"), (2 * k + 1, "knee off")] {
                        out.push(DamageToggle {
                            limb: k,
                            label: label.into(),
                            damaged: !q.muscles_on(j),
                            damage: Damage::DisableJoint { joint: j + 1 },
                            repair: Damage::EnableJoint { joint: j + 1 },
                        });
                    }
                }
            }
            Body::Articulated(a) => {
                for (i, d) in a.spec().damages.iter().enumerate() {
                    let handle = i + 1;
                    out.push(DamageToggle {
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
                    });
                }
            }
        }
        out
    }

    /// What a click on `part` in the view asks for: the first switch of the clicked limb's
    /// distal part (a fin, a lower leg) flipped; nothing for the torso or an upper limb.
    pub fn click_damage(&self, part: Part) -> Option<Damage> {
        let Part::Tip(k) = part else {
            return None;
        };
        self.damage_toggles()
            .into_iter()
            .find(|t| t.limb == k as usize)
            .map(|t| if t.damaged { t.repair } else { t.damage })
    }
    /// The motor unit whose angle stands for limb `k` (0-based) in the phase plots: the
    /// swimmer's arm joint, the quadruped's hip, a file robot's first joint in the limb.
    pub fn limb_unit(&self, k: usize) -> usize {
        match self {
            Body::Swimmer(_) => k,
            Body::Quadruped(_) => 2 * k,
            Body::Articulated(a) => a.limb_first_unit(k),
        }
    }

    /// The limb (0-based) motor unit `u` belongs to.
    pub fn unit_limb(&self, u: usize) -> usize {
        match self {
            Body::Swimmer(_) => u,
            Body::Quadruped(_) => u / 2,
            Body::Articulated(a) => a.unit_limb(u),
        }
    }

    /// Joint angle (rad) and rate (rad/s) of motor unit `k`.
    pub fn joint(&self, k: usize) -> (f64, f64) {
        match self {
            Body::Swimmer(s) => s.joint(k),
            Body::Quadruped(q) => q.joint(k),
            Body::Articulated(a) => a.joint(k),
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
            // A file's joints stop hard at their ranges.
            Body::Articulated(a) => return Some((a.range_rad(k), 0.25)),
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
            Body::Articulated(a) => a.com(),
        }
    }
    /// Heading (rad).
    pub fn heading_rad(&self) -> f64 {
        match self {
            Body::Swimmer(s) => s.heading_rad(),
            Body::Quadruped(q) => q.heading_rad(),
            Body::Articulated(a) => a.heading_rad(),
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
            Body::Articulated(a) => a.spec().body_length_m,
        }
    }
    /// The triangle meshes of the robot's hull shapes, for the scene.
    pub fn scene_meshes(&self) -> &[crate::sim::scene::SceneMesh] {
        match self {
            Body::Articulated(a) => a.scene_meshes(),
            Body::Swimmer(_) | Body::Quadruped(_) => &[],
        }
    }

    /// Body poses and shapes for a renderer (hulls name [`Body::scene_meshes`]).
    pub fn scene_bodies(&self, out: &mut Vec<SceneBody>) {
        match self {
            Body::Swimmer(s) => s.scene_bodies(out),
            Body::Quadruped(q) => q.scene_bodies(out),
            Body::Articulated(a) => a.scene_bodies(out),
        }
    }
    /// Fluid forces and muscle torques for overlays, given the last step's muscle torques.
    pub fn loads(&self, torques_nm: &[f64], out: &mut Vec<Load>) {
        match self {
            Body::Swimmer(s) => s.loads(torques_nm, out),
            Body::Quadruped(q) => q.loads(torques_nm, out),
            Body::Articulated(a) => a.loads(torques_nm, out),
        }
    }
    /// Every body's pose and velocity, fixed order.
    pub fn state_words(&self, out: &mut Vec<f32>) {
        match self {
            Body::Swimmer(s) => s.state_words(out),
            Body::Quadruped(q) => q.state_words(out),
            Body::Articulated(a) => a.state_words(out),
        }
    }
    /// The first non-finite body variable.
    pub fn first_non_finite(&self) -> Option<(String, &'static str, f64)> {
        match self {
            Body::Swimmer(s) => s.first_non_finite(),
            Body::Quadruped(q) => q.first_non_finite(),
            Body::Articulated(a) => a.first_non_finite(),
        }
    }
    /// One rapier step.
    pub fn step_physics(&mut self) {
        match self {
            Body::Swimmer(s) => s.step_physics(),
            Body::Quadruped(q) => q.step_physics(),
            Body::Articulated(a) => a.step_physics(),
        }
    }
    /// Pose of `part`'s body (origin, m; rotation), if the robot has it.
    pub fn part_pose(&self, part: crate::sim::scene::Part) -> Option<(glam::Vec3, glam::Quat)> {
        match self {
            Body::Swimmer(s) => s.part_pose(part),
            Body::Quadruped(q) => q.part_pose(part),
            Body::Articulated(a) => a.part_pose(part),
        }
    }
    /// Velocity (m/s) of world point `point_m` moving with `part`'s body.
    pub fn velocity_at(
        &self,
        part: crate::sim::scene::Part,
        point_m: glam::Vec3,
    ) -> Option<glam::Vec3> {
        match self {
            Body::Swimmer(s) => s.velocity_at(part, point_m),
            Body::Quadruped(q) => q.velocity_at(part, point_m),
            Body::Articulated(a) => a.velocity_at(part, point_m),
        }
    }
    /// Adds force `force_n` (N) at world point `point_m` on `part` to the loads of the next
    /// physics step (after [`Body::control`] has set the step's own loads).
    pub fn add_force_at(
        &mut self,
        part: crate::sim::scene::Part,
        force_n: glam::Vec3,
        point_m: glam::Vec3,
    ) {
        match self {
            Body::Swimmer(s) => s.add_force_at(part, force_n, point_m),
            Body::Quadruped(q) => q.add_force_at(part, force_n, point_m),
            Body::Articulated(a) => a.add_force_at(part, force_n, point_m),
        }
    }
    /// Total mass of the robot's bodies (kg).
    pub fn total_mass_kg(&self) -> f32 {
        self.rapier_bodies().iter().map(|(_, b)| b.mass()).sum()
    }
    /// The rapier bodies as they stand: their masses are always current, but under the swimmer's
    /// and the quadruped's reduced engines their poses are those of the last damage (read
    /// poses through [`Body::part_pose`]).
    fn rapier_bodies(&self) -> &rapier3d::dynamics::RigidBodySet {
        match self {
            Body::Swimmer(s) => &s.physics.bodies,
            Body::Quadruped(q) => &q.physics.bodies,
            Body::Articulated(a) => &a.physics.bodies,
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
            Body::Articulated(a) => a.part_handle(part),
        }
    }
    /// The swimmer, if it is one.
    pub fn as_swimmer(&self) -> Option<&swimmer::Swimmer> {
        match self {
            Body::Swimmer(s) => Some(s),
            Body::Quadruped(_) | Body::Articulated(_) => None,
        }
    }
    /// The quadruped, if it is one.
    pub fn as_quadruped(&self) -> Option<&quadruped::Quadruped> {
        match self {
            Body::Quadruped(q) => Some(q),
            Body::Swimmer(_) | Body::Articulated(_) => None,
        }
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
