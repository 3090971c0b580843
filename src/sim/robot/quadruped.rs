//! The paper's quadruped (Table 2, eq. A.13): a capsule torso along x and four legs of two capsule
//! segments in a sprawled posture, on a flat ground with Coulomb friction 1.0 and gravity along −z.
//! The bodies are built in rapier3d; by default ([`QuadrupedEngine::Reduced`]) they are moved by the
//! reduced-coordinate engine of [`super::floating`], which reads their masses and keeps their poses,
//! velocities and loads in a mirror of what rapier would hold ([`super::kin`], written into the
//! rapier bodies only for damage), and under [`QuadrupedEngine::Rapier`] by rapier's own solver.
//!
//! Geometry ([choice], the paper gives only sizes, masses and ranges): the hips sit at the torso's
//! surface, ±`hip_x_m` fore and aft of its centre. Each upper leg points straight out sideways,
//! horizontal; its hip joint turns about the vertical (z), swinging the leg fore–aft. Each lower leg
//! hangs from the knee, tilted `lower_leg_splay_rad` outward from vertical (default 0: straight
//! down); its knee joint turns about the fore–aft axis, swinging the foot sideways and up. The
//! wide stance (feet 0.8 m apart across, 0.7 m along) keeps the centre of mass far inside the support
//! polygon, so the robot cannot overturn within the joint ranges (tested). Robot parts collide
//! only with the ground. Unit order: leg 1 front-left, 2 front-right, 3 rear-left, 4 rear-right;
//! unit 2·(leg − 1) is that leg's hip, the next its knee.

use glam::{Quat, Vec3};
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use crate::sim::muscle::MuscleParams;
use crate::sim::scene::{Load, LoadKind, Part, SceneBody, Shape};

/// Number of legs.
pub const N_LEGS: usize = 4;
/// Number of joints (motor units).
pub const N_JOINTS: usize = 2 * N_LEGS;

/// Geometry, masses, ranges, friction and solver settings of the quadruped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QuadrupedParams {
    /// Torso capsule radius (m). Table 2: 0.05.
    pub torso_radius_m: f64,
    /// Torso length, end to end (m). Table 2: 0.9.
    pub torso_length_m: f64,
    /// Torso mass (kg). Table 2: 7.6.
    pub torso_mass_kg: f64,
    /// Leg segment radius (m). Table 2: 0.05.
    pub segment_radius_m: f64,
    /// Leg segment length, joint to joint (m). Table 2: 0.3.
    pub segment_length_m: f64,
    /// Leg segment mass (kg). Table 2: 1.44.
    pub segment_mass_kg: f64,
    /// Hips at ±this along the torso from its centre (m). [choice] 0.35.
    pub hip_x_m: f64,
    /// Lower leg tilt outward from vertical at rest (rad). [choice] 0: the weight then puts no
    /// torque on the knees at rest, and one solver iteration holds the knee range within 0.05
    /// rad (with 0.35 rad of splay the knees overshoot their stops by up to 0.3 rad).
    pub lower_leg_splay_rad: f64,
    /// Hip range ±this (rad). Table 2: 0.15π.
    pub hip_limit_rad: f64,
    /// Knee range ±this (rad). Table 2: 0.1π.
    pub knee_limit_rad: f64,
    /// How the ranges are enforced: rapier limits (`hard`), a stiff spring-damper beyond the
    /// range (`soft`), or both. [choice]
    pub joint_limit_mode: crate::sim::robot::swimmer::JointLimitMode,
    /// Spring beyond the range in `soft` mode (Nm/rad). [choice]
    pub soft_limit_stiffness_nm_per_rad: f64,
    /// Damper beyond the range in `soft` mode (Nms/rad). [choice]
    pub soft_limit_damping_nms: f64,
    /// Coulomb friction coefficient. Table 2: 1.0.
    pub friction: f64,
    /// Gravity (m/s²).
    pub gravity_m_s2: f64,
    /// rapier solver iterations (substeps). [choice] 2: the cheapest setting whose distribution of
    /// closed-loop speeds over 24 seeds matches 16 iterations' (EXPERIMENTS.md, Stage 0Q2: median
    /// ratio 0.95, KS 0.125; 1 iteration 0.72 and a joint 0.117 rad past its stop).
    pub solver_iterations: usize,
    /// rapier PGS iterations inside each solver iteration. [choice]
    pub pgs_iterations: usize,
    /// Warm-start joint impulses from the previous step. [choice]
    pub warmstart_joints: bool,
    /// Which dynamics move the bodies: rapier's impulse solver (`solver_iterations`,
    /// `pgs_iterations` and `warmstart_joints` apply), or the exact reduced-coordinate tree
    /// ([`super::floating`]; `reduced_substeps` and `contact_iterations` apply).
    pub engine: QuadrupedEngine,
    /// Sub-steps per control step of the reduced engine. [choice]
    pub reduced_substeps: usize,
    /// Gauss–Seidel sweeps at most per sub-step for the reduced engine's contacts and stops (it
    /// stops earlier once converged). [choice]
    pub contact_iterations: usize,
    /// The reduced engine's sweep stops once no contact or stop row's velocity changes by more
    /// than this (m/s, rad/s). [choice] 1e-3: within the converged physics' spread on 24 seeds
    /// (EXPERIMENTS.md, Stage 0Q6; 1e-4 and 1e-6 passed too, Stage 0Q4).
    pub contact_tolerance_m_s: f64,
    /// Muscle constants (Table 2).
    pub muscle: MuscleParams,
}

impl Default for QuadrupedParams {
    fn default() -> Self {
        Self {
            torso_radius_m: 0.05,
            torso_length_m: 0.9,
            torso_mass_kg: 7.6,
            segment_radius_m: 0.05,
            segment_length_m: 0.3,
            segment_mass_kg: 1.44,
            hip_x_m: 0.35,
            lower_leg_splay_rad: 0.0,
            hip_limit_rad: 0.15 * std::f64::consts::PI,
            knee_limit_rad: 0.1 * std::f64::consts::PI,
            joint_limit_mode: crate::sim::robot::swimmer::JointLimitMode::Hard,
            soft_limit_stiffness_nm_per_rad: 400.0,
            soft_limit_damping_nms: 4.0,
            friction: 1.0,
            gravity_m_s2: 9.81,
            solver_iterations: 2,
            pgs_iterations: 1,
            warmstart_joints: false,
            engine: QuadrupedEngine::Reduced,
            reduced_substeps: 1,
            contact_iterations: 50,
            contact_tolerance_m_s: 1e-3,
            muscle: MuscleParams::quadruped(),
        }
    }
}

/// Which dynamics move the quadruped's bodies ([`QuadrupedParams::engine`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QuadrupedEngine {
    /// rapier's impulse solver with its joints, limits and contacts.
    Rapier,
    /// Exact reduced-coordinate dynamics ([`super::floating`]): no hinge error; contacts and
    /// stops solved on the generalised velocities; the rapier bodies only mirror its poses.
    Reduced,
}

/// The reduced engine's model, state and last poses.
struct Reduced {
    links: [TreeLink; N_BODIES],
    settings: TreeSettings,
    state: TreeState,
    warm: WarmStart,
    /// [`super::floating::poses`] of `state`, always current.
    poses: TreePoses,
    /// Every tree body's pose, velocities and queued loads as rapier would hold them ([`Kin`],
    /// tree order): the steps update these, and the rapier bodies only when damage needs them.
    mirror: [Kin; N_BODIES],
    /// Whether `mirror` has moved on since the rapier bodies were last written.
    rapier_stale: bool,
}

/// The tree slots (torso 0, upper leg k 1 + 2k, lower leg k 2 + 2k) of joint `j`'s parent and
/// child body.
fn joint_slots(j: usize) -> (usize, usize) {
    let leg = j / 2;
    if j % 2 == 0 {
        (0, 1 + 2 * leg)
    } else {
        (1 + 2 * leg, 2 + 2 * leg)
    }
}

#[derive(Debug, Clone, Copy)]
struct Joint {
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    handle: ImpulseJointHandle,
    /// Joint axis in the parent's frame.
    axis_parent: Vec3,
}

/// The quadruped: its rapier world, bodies, joints and damage state.
pub struct Quadruped {
    params: QuadrupedParams,
    /// The rapier world. Under the reduced engine its bodies hold the poses of the last damage,
    /// not of every step (read them through [`Quadruped::rapier_bodies_synced`]).
    pub physics: PhysicsWorld,
    torso: RigidBodyHandle,
    upper: [RigidBodyHandle; N_LEGS],
    lower: [RigidBodyHandle; N_LEGS],
    lower_collider: [ColliderHandle; N_LEGS],
    joints: [Joint; N_JOINTS],
    lower_fraction: [f64; N_LEGS],
    muscles_on: [bool; N_JOINTS],
    /// The reduced engine (None under rapier's).
    reduced: Option<Box<Reduced>>,
}

use super::floating::{
    TreeLink, TreeLoads, TreePoses, TreeSettings, TreeState, WarmStart, N_BODIES,
};
use super::kin::Kin;
use super::robot_groups;
use glam::{DMat3, DQuat, DVec3};

fn dvec(v: Vec3) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64)
}

fn dquat(q: Quat) -> DQuat {
    DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64).normalize()
}

impl Quadruped {
    /// Builds the quadruped standing at the origin, all joints at zero.
    pub fn new(params: &QuadrupedParams) -> Self {
        let p = params;
        let mut physics = super::ground_world(
            p.gravity_m_s2,
            p.friction as f32,
            p.solver_iterations,
            p.pgs_iterations,
            p.warmstart_joints,
        );
        let r = p.segment_radius_m as f32;
        let seg = p.segment_length_m as f32;
        let splay = p.lower_leg_splay_rad as f32;
        // Height of the hips above ground: the foot's capsule end touches z = 0.
        let hip_z = seg * libm::cosf(splay) + r;
        let torso_half = (0.5 * p.torso_length_m - p.torso_radius_m).max(0.0) as f32;
        let torso = physics.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(Vec3::new(0.0, 0.0, hip_z))
                .can_sleep(false),
        );
        physics.colliders.insert_with_parent(
            ColliderBuilder::capsule_x(torso_half, p.torso_radius_m as f32)
                .mass(p.torso_mass_kg as f32)
                .friction(p.friction as f32)
                .collision_groups(robot_groups()),
            torso,
            &mut physics.bodies,
        );
        let mut upper = [torso; N_LEGS];
        let mut lower = [torso; N_LEGS];
        let mut lower_collider = [ColliderHandle::invalid(); N_LEGS];
        let mut joints = Vec::with_capacity(N_JOINTS);
        for leg in 0..N_LEGS {
            let front = leg < 2;
            let left = leg % 2 == 0;
            let psi = if left {
                std::f32::consts::FRAC_PI_2
            } else {
                -std::f32::consts::FRAC_PI_2
            };
            let yaw = Quat::from_rotation_z(psi);
            let hip_local = Vec3::new(if front { p.hip_x_m } else { -p.hip_x_m } as f32, 0.0, 0.0)
                + yaw * Vec3::X * p.torso_radius_m as f32;
            let hip_world = Vec3::new(0.0, 0.0, hip_z) + hip_local;
            let u = physics.insert_body(
                RigidBodyBuilder::dynamic()
                    .translation(hip_world)
                    .rotation(yaw.to_scaled_axis())
                    .can_sleep(false),
            );
            physics.colliders.insert_with_parent(
                ColliderBuilder::capsule_x(0.5 * seg, r)
                    .translation(Vec3::X * 0.5 * seg)
                    .mass(p.segment_mass_kg as f32)
                    .friction(p.friction as f32)
                    .collision_groups(robot_groups()),
                u,
                &mut physics.bodies,
            );
            // Lower leg frame: the upper leg's, turned about its local y so that local x points
            // down and out.
            let tilt = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2 - splay);
            let knee_world = hip_world + yaw * Vec3::X * seg;
            let l = physics.insert_body(
                RigidBodyBuilder::dynamic()
                    .translation(knee_world)
                    .rotation((yaw * tilt).to_scaled_axis())
                    .can_sleep(false),
            );
            let lc = physics.colliders.insert_with_parent(
                Self::lower_collider(p, 1.0),
                l,
                &mut physics.bodies,
            );
            let hard = p.joint_limit_mode == crate::sim::robot::swimmer::JointLimitMode::Hard;
            let hip_limit = p.hip_limit_rad as f32;
            let mut hip = RevoluteJointBuilder::new(Vec3::Z)
                .local_anchor1(hip_local)
                .local_anchor2(Vec3::ZERO)
                .contacts_enabled(false);
            if hard {
                hip = hip.limits([-hip_limit, hip_limit]);
            }
            let mut hip: GenericJoint = hip.build().into();
            hip.local_frame1.rotation = yaw * hip.local_frame1.rotation;
            let h = physics.impulse_joints.insert(torso, u, hip, true);
            joints.push(Joint {
                parent: torso,
                child: u,
                handle: h,
                axis_parent: Vec3::Z,
            });
            let knee_limit = p.knee_limit_rad as f32;
            let mut knee = RevoluteJointBuilder::new(Vec3::Y)
                .local_anchor1(Vec3::X * seg)
                .local_anchor2(Vec3::ZERO)
                .contacts_enabled(false);
            if hard {
                knee = knee.limits([-knee_limit, knee_limit]);
            }
            let mut knee: GenericJoint = knee.build().into();
            knee.local_frame1.rotation = tilt * knee.local_frame1.rotation;
            let k = physics.impulse_joints.insert(u, l, knee, true);
            // A positive knee torque about −y (in the upper leg's frame) lifts the foot up and out.
            joints.push(Joint {
                parent: u,
                child: l,
                handle: k,
                axis_parent: -Vec3::Y,
            });
            upper[leg] = u;
            lower[leg] = l;
            lower_collider[leg] = lc;
        }
        let joints: [Joint; N_JOINTS] = std::array::from_fn(|i| joints[i]);
        let mut q = Self {
            params: params.clone(),
            physics,
            torso,
            upper,
            lower,
            lower_collider,
            joints,
            lower_fraction: [1.0; N_LEGS],
            muscles_on: [true; N_JOINTS],
            reduced: None,
        };
        if p.engine == QuadrupedEngine::Reduced {
            q.reduced = Some(Box::new(q.build_reduced()));
        }
        q
    }

    /// The rapier bodies in the reduced tree's order: torso, then per leg upper and lower.
    fn tree_handles(&self) -> [RigidBodyHandle; N_BODIES] {
        std::array::from_fn(|i| self.handle(i))
    }

    /// The rapier body in tree slot `i` (see [`Self::tree_handles`]).
    fn handle(&self, i: usize) -> RigidBodyHandle {
        match i {
            0 => self.torso,
            i if i % 2 == 1 => self.upper[(i - 1) / 2],
            i => self.lower[(i - 2) / 2],
        }
    }

    /// The body in tree slot `i` as the step reads it: the mirror under the reduced engine,
    /// copied from rapier's body otherwise.
    fn kin(&self, i: usize) -> std::borrow::Cow<'_, Kin> {
        if let Some(r) = &self.reduced {
            return std::borrow::Cow::Borrowed(&r.mirror[i]);
        }
        std::borrow::Cow::Owned(Kin::of(&self.physics.bodies[self.handle(i)]))
    }

    /// Writes the reduced engine's mirror into the rapier bodies if it has moved on (before
    /// damage changes those bodies).
    fn sync_rapier(&mut self) {
        let handles = self.tree_handles();
        let Some(r) = self.reduced.as_deref_mut() else {
            return;
        };
        if !r.rapier_stale {
            return;
        }
        super::kin::write_all(&r.mirror, &handles, &mut self.physics.bodies);
        r.rapier_stale = false;
    }

    /// The rapier bodies with every pose and velocity current (under the reduced engine
    /// [`Self::physics`] holds those of the last damage; this is a copy with the mirror written
    /// in). For checks against rapier's own view.
    pub fn rapier_bodies_synced(&self) -> std::borrow::Cow<'_, RigidBodySet> {
        match &self.reduced {
            Some(r) if r.rapier_stale => {
                let mut bodies = self.physics.bodies.clone();
                super::kin::write_all(&r.mirror, &self.tree_handles(), &mut bodies);
                std::borrow::Cow::Owned(bodies)
            }
            _ => std::borrow::Cow::Borrowed(&self.physics.bodies),
        }
    }

    /// Mass, centre of mass and inertia of tree body `i` as rapier holds them, and its capsule.
    fn tree_link_body(&self, i: usize, link: &mut TreeLink) {
        let p = &self.params;
        let b = &self.physics.bodies[self.tree_handles()[i]];
        let mp = b.mass_properties().local_mprops;
        link.mass_kg = mp.mass() as f64;
        link.com_m = dvec(mp.local_com);
        let im = mp.reconstruct_inertia_matrix();
        link.inertia_kg_m2 = DMat3::from_cols(dvec(im.x_axis), dvec(im.y_axis), dvec(im.z_axis));
        let (len, r) = match i {
            0 => (
                (0.5 * p.torso_length_m - p.torso_radius_m).max(0.0),
                p.torso_radius_m,
            ),
            i if i % 2 == 1 => (p.segment_length_m, p.segment_radius_m),
            i => (
                p.segment_length_m * self.lower_fraction[(i - 2) / 2],
                p.segment_radius_m,
            ),
        };
        link.sphere_m = if i == 0 {
            [DVec3::new(-len, 0.0, 0.0), DVec3::new(len, 0.0, 0.0)]
        } else {
            [DVec3::ZERO, DVec3::new(len, 0.0, 0.0)]
        };
        link.radius_m = r;
    }

    /// The reduced engine at the rapier bodies' rest poses: each body's frame on its hinge, the
    /// hinge axes as the muscles push about them.
    fn build_reduced(&self) -> Reduced {
        let p = &self.params;
        let handles = self.tree_handles();
        let bodies = &self.physics.bodies;
        let mut links = [TreeLink {
            parent: 0,
            anchor_m: DVec3::ZERO,
            axis: DVec3::Z,
            rest: DQuat::IDENTITY,
            mass_kg: 0.0,
            com_m: DVec3::ZERO,
            inertia_kg_m2: DMat3::ZERO,
            sphere_m: [DVec3::ZERO; 2],
            radius_m: 0.0,
        }; N_BODIES];
        for (i, link) in links.iter_mut().enumerate() {
            if i > 0 {
                let parent = if i % 2 == 1 { 0 } else { i - 1 };
                let (bp, bc) = (&bodies[handles[parent]], &bodies[handles[i]]);
                let rp = dquat(*bp.rotation());
                link.parent = parent;
                link.anchor_m = rp.inverse() * (dvec(bc.translation()) - dvec(bp.translation()));
                link.rest = (rp.inverse() * dquat(*bc.rotation())).normalize();
                link.axis = dvec(self.joints[i - 1].axis_parent);
            }
            self.tree_link_body(i, link);
        }
        let hard = p.joint_limit_mode == crate::sim::robot::swimmer::JointLimitMode::Hard;
        let settings = TreeSettings {
            gravity_m_s2: p.gravity_m_s2,
            friction: p.friction,
            limit_rad: std::array::from_fn(|j| match (hard, j % 2) {
                (false, _) => f64::INFINITY,
                (true, 0) => p.hip_limit_rad,
                (true, _) => p.knee_limit_rad,
            }),
            substeps: p.reduced_substeps.max(1),
            contact_iterations: p.contact_iterations.max(1),
            contact_tolerance_m_s: p.contact_tolerance_m_s,
        };
        let torso = &bodies[self.torso];
        let state = TreeState {
            base_m: dvec(torso.translation()),
            base_rot: dquat(*torso.rotation()),
            base_vel_m_s: DVec3::ZERO,
            base_angvel_rad_s: DVec3::ZERO,
            theta_rad: [0.0; N_JOINTS],
            theta_dot_rad_s: [0.0; N_JOINTS],
        };
        let poses = super::floating::poses(&links, &state);
        Reduced {
            links,
            settings,
            state,
            warm: WarmStart::default(),
            poses,
            mirror: handles.map(|h| Kin::of(&bodies[h])),
            rapier_stale: false,
        }
    }

    /// One control step of the reduced engine: the mirror's queued loads held over
    /// `reduced_substeps` sub-steps, then every pose and velocity written into the mirror as
    /// rapier's setters would write them into its bodies.
    fn step_reduced(&mut self) {
        let Some(r) = self.reduced.as_deref_mut() else {
            return;
        };
        let mut loads = TreeLoads::default();
        for (i, m) in r.mirror.iter().enumerate() {
            loads.force_n[i] = dvec(m.force);
            loads.torque_nm[i] = dvec(m.torque);
        }
        let n = r.settings.substeps.max(1);
        let h_s = crate::sim::DT_S / n as f64;
        for _ in 0..n {
            if super::floating::substep(
                &r.links,
                &r.settings,
                &loads,
                &mut r.state,
                &mut r.poses,
                &mut r.warm,
                h_s,
            )
            .is_err()
            {
                // Positive masses cannot give a singular matrix; if it happens, the world's
                // finiteness check reports the bodies.
                r.state.base_m = DVec3::NAN;
                r.poses = super::floating::poses(&r.links, &r.state);
                break;
            }
        }
        let f = |v: DVec3| Vec3::new(v.x as f32, v.y as f32, v.z as f32);
        for (i, m) in r.mirror.iter_mut().enumerate() {
            let q = r.poses.rot[i];
            let rot = Quat::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32);
            m.set_frame(
                Pose::from_parts(f(r.poses.origin_m[i]), rot),
                f(r.poses.com_vel_m_s[i]),
                f(r.poses.angvel_rad_s[i]),
            );
        }
        r.rapier_stale = true;
    }

    fn lower_collider(p: &QuadrupedParams, fraction: f64) -> ColliderBuilder {
        let seg = (p.segment_length_m * fraction) as f32;
        ColliderBuilder::capsule_x(0.5 * seg, p.segment_radius_m as f32)
            .translation(Vec3::X * 0.5 * seg)
            .mass((p.segment_mass_kg * fraction) as f32)
            .friction(p.friction as f32)
            .collision_groups(robot_groups())
    }

    /// The rapier body of `part`: the torso, upper leg k (`Limb(k)`) or lower leg k (`Tip(k)`).
    pub fn part_handle(&self, part: Part) -> Option<RigidBodyHandle> {
        Self::part_slot(part).map(|i| self.handle(i))
    }

    /// The tree slot of `part`'s body.
    fn part_slot(part: Part) -> Option<usize> {
        match part {
            Part::Torso => Some(0),
            Part::Limb(k) if (k as usize) < N_LEGS => Some(1 + 2 * k as usize),
            Part::Tip(k) if (k as usize) < N_LEGS => Some(2 + 2 * k as usize),
            _ => None,
        }
    }

    /// Pose of `part`'s body: its origin (m) and rotation.
    pub fn part_pose(&self, part: Part) -> Option<(Vec3, Quat)> {
        let k = self.kin(Self::part_slot(part)?);
        Some((k.translation(), k.rotation()))
    }

    /// The velocity of world point `point_m` on `part` (m/s), as rapier's `velocity_at_point`.
    pub fn velocity_at(&self, part: Part, point_m: Vec3) -> Option<Vec3> {
        Some(self.kin(Self::part_slot(part)?).velocity_at_point(point_m))
    }

    /// Adds force `force_n` at world point `point_m` on `part` to the loads the next physics
    /// step applies (rapier's `add_force_at_point`; after [`Self::apply_loads`]).
    pub fn add_force_at(&mut self, part: Part, force_n: Vec3, point_m: Vec3) {
        let Some(slot) = Self::part_slot(part) else {
            return;
        };
        if let Some(r) = self.reduced.as_deref_mut() {
            r.mirror[slot].add_force_at_point(force_n, point_m);
            return;
        }
        let h = self.handle(slot);
        self.physics.bodies[h].add_force_at_point(force_n, point_m, true);
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &QuadrupedParams {
        &self.params
    }

    /// Angle (rad) and rate (rad/s) of joint `j` (0-based unit order), positive as the muscle
    /// torque is positive.
    pub fn joint(&self, j: usize) -> (f64, f64) {
        if let Some(r) = &self.reduced {
            return (r.state.theta_rad[j], r.state.theta_dot_rad_s[j]);
        }
        let jt = &self.joints[j];
        let b1 = &self.physics.bodies[jt.parent];
        let b2 = &self.physics.bodies[jt.child];
        let data = &self.physics.impulse_joints.get(jt.handle).map(|j| j.data);
        let Some(data) = data else { return (0.0, 0.0) };
        // Relative rotation of the joint frames, as a twist about the joint's axis.
        let r1 = *b1.rotation() * data.local_frame1.rotation;
        let r2 = *b2.rotation() * data.local_frame2.rotation;
        let rel = r1.inverse() * r2;
        // The revolute axis is the frames' local x; `axis_parent` gives the sign convention.
        let sign = if jt.axis_parent == -Vec3::Y {
            -1.0
        } else {
            1.0
        };
        let angle = super::hinge_angle_rad(rel);
        let axis_world = *b1.rotation() * (data.local_frame1.rotation * Vec3::X);
        let rate = (b2.angvel() - b1.angvel()).dot(axis_world);
        ((angle * sign) as f64, (rate * sign) as f64)
    }

    /// rapier's own angle of joint `j` (for checking the sign and offset conventions).
    pub fn rapier_angle(&self, j: usize) -> f64 {
        let jt = &self.joints[j];
        let bodies = self.rapier_bodies_synced();
        let (b1, b2) = (&bodies[jt.parent], &bodies[jt.child]);
        self.physics
            .impulse_joints
            .get(jt.handle)
            .and_then(|ij| {
                ij.data
                    .as_revolute()
                    .map(|r| r.angle(b1.rotation(), b2.rotation()) as f64)
            })
            .unwrap_or(0.0)
    }

    /// Fraction of full length of lower leg `leg` (0-based).
    pub fn lower_fraction(&self, leg: usize) -> f64 {
        self.lower_fraction[leg]
    }

    /// Whether joint `j`'s muscles act.
    pub fn muscles_on(&self, j: usize) -> bool {
        self.muscles_on[j]
    }

    /// Switches joint `j`'s muscles off (damage) or on.
    pub fn set_muscles_on(&mut self, j: usize, on: bool) {
        self.muscles_on[j] = on;
    }

    /// Sets lower leg `leg` to `fraction` of its length (damage).
    pub fn set_lower_fraction(&mut self, leg: usize, fraction: f64) {
        self.sync_rapier();
        self.lower_fraction[leg] = fraction;
        self.physics.remove_collider(self.lower_collider[leg]);
        let b = Self::lower_collider(&self.params, fraction);
        self.lower_collider[leg] =
            self.physics
                .colliders
                .insert_with_parent(b, self.lower[leg], &mut self.physics.bodies);
        if self.reduced.is_some() {
            // rapier would recompute the body's mass at its next step, which this engine skips.
            let body = &mut self.physics.bodies[self.lower[leg]];
            body.recompute_mass_properties_from_colliders(&self.physics.colliders);
            if let Some(mut r) = self.reduced.take() {
                let slot = 2 + 2 * leg;
                self.tree_link_body(slot, &mut r.links[slot]);
                r.poses = super::floating::poses(&r.links, &r.state);
                r.mirror[slot].reread(&self.physics.bodies[self.lower[leg]]);
                self.reduced = Some(r);
            }
        }
    }

    /// Applies muscle torque `torques_nm[j]` about each joint axis, equal and opposite on its two
    /// bodies (zero for disabled muscles).
    pub fn apply_loads(&mut self, torques_nm: &[f64; N_JOINTS]) {
        // Forces too: a push from the viewer adds one each step.
        if let Some(r) = self.reduced.as_deref_mut() {
            r.mirror.iter_mut().for_each(Kin::reset_loads);
        } else {
            for (_, b) in self.physics.bodies.iter_mut() {
                b.reset_forces(false);
                b.reset_torques(false);
            }
        }
        let p = &self.params;
        let soft = p.joint_limit_mode == crate::sim::robot::swimmer::JointLimitMode::Soft;
        for (j, jt) in self.joints.iter().enumerate() {
            let mut torque = if self.muscles_on[j] {
                torques_nm[j]
            } else {
                0.0
            };
            if soft {
                let limit = if j % 2 == 0 {
                    p.hip_limit_rad
                } else {
                    p.knee_limit_rad
                };
                let (th, thd) = self.joint(j);
                if th.abs() > limit {
                    torque += -p.soft_limit_stiffness_nm_per_rad * (th - limit * th.signum())
                        - p.soft_limit_damping_nms * thd;
                }
            }
            if torque == 0.0 {
                continue;
            }
            let (parent, child) = joint_slots(j);
            let axis = self.kin(parent).rotation() * jt.axis_parent;
            let t = axis * torque as f32;
            if let Some(r) = self.reduced.as_deref_mut() {
                r.mirror[child].add_load(Vec3::ZERO, t);
                r.mirror[parent].add_load(Vec3::ZERO, -t);
                continue;
            }
            self.physics.bodies[jt.child].add_torque(t, false);
            self.physics.bodies[jt.parent].add_torque(-t, false);
        }
    }

    /// The loads to draw: muscle torque `torques_nm[j]` about each joint axis, at the joint.
    pub fn loads(&self, torques_nm: &[f64], out: &mut Vec<Load>) {
        for (j, jt) in self.joints.iter().enumerate() {
            let t = if self.muscles_on[j] {
                torques_nm.get(j).copied().unwrap_or(0.0) as f32
            } else {
                0.0
            };
            let (parent, child) = joint_slots(j);
            let axis = self.kin(parent).rotation() * jt.axis_parent;
            let leg = (j / 2) as u8;
            out.push(Load {
                kind: LoadKind::JointTorque,
                part: if j % 2 == 0 {
                    Part::Limb(leg)
                } else {
                    Part::Tip(leg)
                },
                origin: self.kin(child).translation().to_array(),
                vector: (axis * t).to_array(),
            });
        }
    }

    /// Advances the bodies one step (rapier's world, or the reduced engine).
    pub fn step_physics(&mut self) {
        if self.reduced.is_some() {
            self.step_reduced();
        } else {
            self.physics.step();
        }
    }

    fn parts(&self) -> impl Iterator<Item = RigidBodyHandle> + Clone + '_ {
        self.tree_handles().into_iter()
    }

    /// Centre of mass (x, y) and its velocity in the horizontal plane.
    pub fn com(&self) -> ([f64; 2], [f64; 2]) {
        if let Some(r) = &self.reduced {
            let (mut m, mut c, mut v) = (0.0, DVec3::ZERO, DVec3::ZERO);
            for (i, l) in r.links.iter().enumerate() {
                m += l.mass_kg;
                c += r.poses.com_m[i] * l.mass_kg;
                v += r.poses.com_vel_m_s[i] * l.mass_kg;
            }
            return ([c.x / m, c.y / m], [v.x / m, v.y / m]);
        }
        super::horizontal_com(&self.physics.bodies, self.parts())
    }

    /// Heading: yaw of the torso's long axis (rad).
    pub fn heading_rad(&self) -> f64 {
        let x = self.kin(0).rotation() * Vec3::X;
        libm::atan2f(x.y, x.x) as f64
    }

    /// z component of the torso's up axis (1 upright, < 0 overturned).
    pub fn uprightness(&self) -> f64 {
        (self.kin(0).rotation() * Vec3::Z).z as f64
    }

    /// Body length used for displacement per cycle: the torso length (m).
    pub fn body_length_m(&self) -> f64 {
        self.params.torso_length_m
    }

    /// Body poses and shapes for a renderer.
    pub fn scene_bodies(&self, out: &mut Vec<SceneBody>) {
        let p = &self.params;
        let pose = |i: usize| {
            let k = self.kin(i);
            (k.translation(), k.rotation())
        };
        let half = (0.5 * p.torso_length_m - p.torso_radius_m) as f32;
        out.push(SceneBody::from_pose(
            pose(0),
            Part::Torso,
            Shape::Capsule {
                half_height: half,
                radius: p.torso_radius_m as f32,
            },
            Vec3::ZERO,
        ));
        let r = p.segment_radius_m as f32;
        for leg in 0..N_LEGS {
            let seg = p.segment_length_m as f32;
            out.push(SceneBody::from_pose(
                pose(1 + 2 * leg),
                Part::Limb(leg as u8),
                Shape::Capsule {
                    half_height: 0.5 * seg,
                    radius: r,
                },
                Vec3::X * 0.5 * seg,
            ));
            let ls = (p.segment_length_m * self.lower_fraction[leg]) as f32;
            out.push(SceneBody::from_pose(
                pose(2 + 2 * leg),
                Part::Tip(leg as u8),
                Shape::Capsule {
                    half_height: 0.5 * ls,
                    radius: r,
                },
                Vec3::X * 0.5 * ls,
            ));
        }
    }

    /// Every body's pose and velocity in a fixed order, as f32s.
    pub fn state_words(&self, out: &mut Vec<f32>) {
        for i in 0..N_BODIES {
            out.extend_from_slice(&self.kin(i).words());
        }
    }

    /// The first body variable that is not finite: (body name, variable, value).
    pub fn first_non_finite(&self) -> Option<(String, &'static str, f64)> {
        if let Some(r) = &self.reduced {
            // Only a mirror with a non-finite word is searched.
            if super::kin::all_finite(&r.mirror) {
                return None;
            }
        }
        (0..N_BODIES).find_map(|b| {
            super::first_non_finite_in(&self.kin(b).words()).map(|(var, v)| {
                let body = match b {
                    0 => "torso".to_string(),
                    b => format!(
                        "{} leg {}",
                        if b % 2 == 1 { "upper" } else { "lower" },
                        (b - 1) / 2 + 1
                    ),
                };
                (body, var, v)
            })
        })
    }
}

/// The quadruped as a robot file: torso `torso` (a capsule along x), per leg k an upper leg
/// `upper_k` on the hip (a motor joint about the vertical at the torso's surface, ±`hip_x_m`
/// fore and aft) and a lower leg `lower_k` on the knee, and the panel's three handles per leg
/// (lower leg at 50 %, hip off, knee off). `assets/robots/quadruped.toml` is this at the
/// defaults (`chaoslab export quadruped`).
pub fn quadruped_spec(p: &QuadrupedParams) -> crate::sim::model::spec::RobotSpec {
    use crate::sim::model::spec::{
        DamageSpec, Environment, JointSpec, LinkSpec, RobotSpec, ShapeSpec,
    };
    let half_seg = 0.5 * p.segment_length_m;
    let segment = ShapeSpec::Capsule {
        half_height_m: half_seg,
        radius_m: p.segment_radius_m,
        offset_m: [half_seg, 0.0, 0.0],
        rpy_rad: [0.0; 3],
    };
    let torso = ShapeSpec::Capsule {
        half_height_m: (0.5 * p.torso_length_m - p.torso_radius_m).max(0.0),
        radius_m: p.torso_radius_m,
        offset_m: [0.0; 3],
        rpy_rad: [0.0; 3],
    };
    let mut links = vec![LinkSpec::root("torso", p.torso_mass_kg, torso)];
    let mut damages = Vec::new();
    for leg in 0..N_LEGS {
        let (front, left) = (leg < 2, leg % 2 == 0);
        let k = leg + 1;
        let side = if left { 1.0 } else { -1.0 };
        let (upper, lower) = (format!("upper_{k}"), format!("lower_{k}"));
        let hip = JointSpec::motor(
            [
                if front { p.hip_x_m } else { -p.hip_x_m },
                side * p.torso_radius_m,
                0.0,
            ],
            [0.0, 0.0, side * std::f64::consts::FRAC_PI_2],
            [0.0, 0.0, 1.0],
            p.hip_limit_rad,
        );
        let knee = JointSpec::motor(
            [p.segment_length_m, 0.0, 0.0],
            [
                0.0,
                std::f64::consts::FRAC_PI_2 - p.lower_leg_splay_rad,
                0.0,
            ],
            [0.0, -1.0, 0.0],
            p.knee_limit_rad,
        );
        for (name, parent, joint) in [
            (upper.clone(), "torso".to_string(), hip),
            (lower.clone(), upper.clone(), knee),
        ] {
            links.push(LinkSpec::new(
                name,
                Some(parent),
                p.segment_mass_kg,
                segment.clone(),
                Some(k),
                Some(joint),
            ));
        }
        damages.push(DamageSpec::ScaleLink {
            label: "short".into(),
            link: lower.clone(),
            fraction: 0.5,
        });
        for (label, link) in [("hip off", upper), ("knee off", lower)] {
            damages.push(DamageSpec::DisableJoint {
                label: label.into(),
                link,
            });
        }
    }
    RobotSpec {
        name: "quadruped".into(),
        description: "The Table 2 quadruped".into(),
        body_length_m: p.torso_length_m,
        environment: Environment::Ground {
            gravity_m_s2: p.gravity_m_s2,
            friction: p.friction,
            solver_iterations: p.solver_iterations,
            fixed_root: false,
        },
        muscle: p.muscle,
        links,
        damages,
    }
}

impl QuadrupedParams {
    /// These parameters with the body of a ground robot file that has the quadruped's exact
    /// shape (that of [`quadruped_spec`], to a relative 1e-9): sizes, masses, hip placement,
    /// splay, ranges, gravity, friction, solver iterations and muscles read from `spec`, the
    /// other settings kept. None where the file has another shape (it then runs on the generic
    /// articulated body).
    pub fn with_body_from(
        &self,
        spec: &crate::sim::model::spec::RobotSpec,
    ) -> Option<QuadrupedParams> {
        use crate::sim::model::spec::{Environment, ShapeSpec};
        let Environment::Ground {
            gravity_m_s2,
            friction,
            solver_iterations,
            fixed_root: false,
        } = spec.environment
        else {
            return None;
        };
        if spec.links.len() != 1 + N_JOINTS {
            return None;
        }
        let capsule = |i: usize| match spec.links[i].shape {
            ShapeSpec::Capsule {
                half_height_m,
                radius_m,
                ..
            } => Some((half_height_m, radius_m)),
            _ => None,
        };
        let ((torso_half, torso_radius_m), (seg_half, segment_radius_m)) =
            (capsule(0)?, capsule(1)?);
        let (hip, knee) = (spec.links[1].joint?, spec.links[2].joint?);
        let p = QuadrupedParams {
            torso_radius_m,
            torso_length_m: 2.0 * (torso_half + torso_radius_m),
            torso_mass_kg: spec.links[0].mass_kg,
            segment_radius_m,
            segment_length_m: 2.0 * seg_half,
            segment_mass_kg: spec.links[1].mass_kg,
            hip_x_m: hip.anchor_m[0],
            lower_leg_splay_rad: std::f64::consts::FRAC_PI_2 - knee.rpy_rad[1],
            hip_limit_rad: hip.range_rad,
            knee_limit_rad: knee.range_rad,
            friction,
            gravity_m_s2,
            solver_iterations,
            muscle: spec.muscle,
            ..self.clone()
        };
        crate::sim::model::spec::body_from(spec, self, p, quadruped_spec).ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reduced engine's mirror holds what rapier would: once written into the rapier bodies,
    /// every pose, velocity and centre of mass reads back bit for bit, after steps under muscle
    /// torques and a push, and after a shortened lower leg in between.
    #[test]
    fn the_reduced_mirror_writes_into_rapier_bit_for_bit() {
        let mut q = Quadruped::new(&QuadrupedParams::default());
        for n in 0..400 {
            if n == 200 {
                q.set_lower_fraction(2, 0.5);
            }
            let t = 0.01 * n as f64;
            let torques = std::array::from_fn(|j| 3.0 * libm::sin(4.0 * t + j as f64));
            q.apply_loads(&torques);
            q.add_force_at(
                Part::Torso,
                Vec3::new(5.0, 0.0, 1.0),
                Vec3::new(0.2, 0.0, 0.4),
            );
            q.step_physics();
        }
        assert!(
            q.reduced.as_ref().is_some_and(|r| r.rapier_stale),
            "the steps wrote only the mirror"
        );
        let mut words = Vec::new();
        q.state_words(&mut words);
        let mirror_coms: Vec<Vec3> = (0..N_BODIES).map(|i| q.kin(i).com).collect();
        q.sync_rapier();
        let mut from_rapier = Vec::new();
        for h in q.tree_handles() {
            from_rapier.extend_from_slice(&super::super::body_words(&q.physics.bodies[h]));
        }
        let bits = |w: &[f32]| w.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&words), bits(&from_rapier));
        for (i, h) in q.tree_handles().into_iter().enumerate() {
            let c = q.physics.bodies[h].center_of_mass();
            assert_eq!(
                c.to_array().map(f32::to_bits),
                mirror_coms[i].to_array().map(f32::to_bits)
            );
        }
        // And the robot moved, so the comparison was not of rest poses.
        let (c, _) = q.com();
        assert!(c[0].hypot(c[1]) > 1e-3, "com {c:?}");
        // The finiteness check sees the mirror: a NaN in lower leg 3's angular velocity is named.
        assert_eq!(q.first_non_finite(), None);
        if let Some(r) = q.reduced.as_deref_mut() {
            r.mirror[6].angvel.y = f32::NAN;
        }
        let (body, var, v) = q.first_non_finite().expect("the NaN is found");
        assert_eq!((body.as_str(), var), ("lower leg 3", "wy"));
        assert!(v.is_nan());
    }
}
