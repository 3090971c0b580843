//! A robot from a file ([`RobotSpec`]) in rapier3d: one rigid body per link, one revolute joint
//! per non-root link with the file's range as a hard stop, a half-space floor with friction,
//! gravity along −z. Compiled once from the spec; the robot starts at rest, its root placed so
//! the lowest point of any link touches the floor. Links collide only with the floor.
//!
//! Joint angles and torques follow the file's axis (in the link's frame): a positive muscle
//! torque turns the link positively about it, and the reported angle grows (tested for every
//! unit). Motor units are the motor joints in file order; unit k's oscillators are 2k and 2k+1.

use glam::{EulerRot, Quat, Vec3};
use rapier3d::prelude::*;

use super::spec::{DamageSpec, Environment, RobotSpec, ShapeSpec};
use crate::sim::scene::{Load, LoadKind, Part, SceneBody, Shape};

use super::robot_groups;

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

/// One motor joint.
#[derive(Debug, Clone, Copy)]
struct MotorJoint {
    link: usize,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    handle: ImpulseJointHandle,
}

/// A robot compiled from a file.
pub struct Articulated {
    spec: RobotSpec,
    /// The rapier world.
    pub physics: PhysicsWorld,
    bodies: Vec<RigidBodyHandle>,
    colliders: Vec<ColliderHandle>,
    units: Vec<MotorJoint>,
    /// Each link's length fraction (damage).
    scale: Vec<f64>,
    muscles_on: Vec<bool>,
    /// Each damage handle's state.
    active: Vec<bool>,
}

/// A link's shape and its centre in the link's frame at `fraction` of its length along x: the
/// one description the collider and the scene are both made from.
fn scaled_shape(spec: &RobotSpec, link: usize, fraction: f64) -> (Shape, Vec3) {
    let f = fraction as f32;
    match spec.links[link].shape {
        ShapeSpec::Capsule {
            half_height_m,
            radius_m,
            offset_m,
        } => {
            let o = v3(offset_m);
            (
                Shape::Capsule {
                    half_height: half_height_m as f32 * f,
                    radius: radius_m as f32,
                },
                Vec3::new(o.x * f, o.y, o.z),
            )
        }
        ShapeSpec::Box {
            half_extents_m,
            offset_m,
        } => {
            let (h, o) = (v3(half_extents_m), v3(offset_m));
            (
                Shape::Cuboid {
                    half_extents: [h.x * f, h.y, h.z],
                },
                Vec3::new(o.x * f, o.y, o.z),
            )
        }
    }
}

/// The collider of a link at `fraction` of its length along x (and of its mass).
fn collider(spec: &RobotSpec, link: usize, fraction: f64, friction: f32) -> ColliderBuilder {
    let (shape, centre) = scaled_shape(spec, link, fraction);
    let b = match shape {
        Shape::Capsule {
            half_height,
            radius,
        } => ColliderBuilder::capsule_x(half_height, radius),
        Shape::Cuboid { half_extents: h } => ColliderBuilder::cuboid(h[0], h[1], h[2]),
    };
    b.translation(centre)
        .mass((spec.links[link].mass_kg * fraction) as f32)
        .friction(friction)
        .collision_groups(robot_groups())
}

/// The lowest z of a link's shape at the pose (t, r).
fn lowest_z(shape: &ShapeSpec, t: Vec3, r: Quat) -> f32 {
    match *shape {
        ShapeSpec::Capsule {
            half_height_m,
            radius_m,
            offset_m,
        } => {
            let c = t + r * v3(offset_m);
            let a = r * Vec3::X * half_height_m as f32;
            (c + a).z.min((c - a).z) - radius_m as f32
        }
        ShapeSpec::Box {
            half_extents_m,
            offset_m,
        } => {
            let h = v3(half_extents_m);
            let c = t + r * v3(offset_m);
            let mut low = f32::INFINITY;
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        low = low.min((c + r * Vec3::new(sx * h.x, sy * h.y, sz * h.z)).z);
                    }
                }
            }
            low
        }
    }
}

impl Articulated {
    /// Compiles a (validated) robot file into rapier, standing at the origin, joints at zero.
    pub fn new(spec: &RobotSpec) -> Self {
        let Environment::Ground {
            gravity_m_s2,
            friction,
            solver_iterations,
        } = spec.environment;
        let friction = friction as f32;
        let mut physics = super::ground_world(gravity_m_s2, friction, solver_iterations, 1, false);
        // Poses with the root at the origin, then lifted so the lowest point touches z = 0.
        let parent_of: Vec<Option<usize>> = spec
            .links
            .iter()
            .map(|l| l.parent.as_ref().and_then(|p| spec.link_index(p)))
            .collect();
        let mut poses: Vec<(Vec3, Quat)> = Vec::with_capacity(spec.links.len());
        for (i, l) in spec.links.iter().enumerate() {
            let pose = match (parent_of[i], l.joint) {
                (Some(p), Some(j)) => {
                    let (pt, pr) = poses[p];
                    let rel = Quat::from_euler(
                        EulerRot::ZYX,
                        j.rpy_rad[2] as f32,
                        j.rpy_rad[1] as f32,
                        j.rpy_rad[0] as f32,
                    );
                    (pt + pr * v3(j.anchor_m), pr * rel)
                }
                _ => (Vec3::ZERO, Quat::IDENTITY),
            };
            poses.push(pose);
        }
        let low = spec
            .links
            .iter()
            .zip(&poses)
            .map(|(l, &(t, r))| lowest_z(&l.shape, t, r))
            .fold(f32::INFINITY, f32::min);
        let lift = Vec3::Z * -low;
        let mut bodies = Vec::with_capacity(spec.links.len());
        let mut colliders = Vec::with_capacity(spec.links.len());
        let mut units = Vec::new();
        for (i, l) in spec.links.iter().enumerate() {
            let (t, r) = poses[i];
            let b = physics.insert_body(
                RigidBodyBuilder::dynamic()
                    .translation(t + lift)
                    .rotation(r.to_scaled_axis())
                    .can_sleep(false),
            );
            colliders.push(physics.colliders.insert_with_parent(
                collider(spec, i, 1.0, friction),
                b,
                &mut physics.bodies,
            ));
            bodies.push(b);
            let (Some(p), Some(j)) = (parent_of[i], l.joint) else {
                continue;
            };
            let rel = Quat::from_euler(
                EulerRot::ZYX,
                j.rpy_rad[2] as f32,
                j.rpy_rad[1] as f32,
                j.rpy_rad[0] as f32,
            );
            let range = j.range_rad as f32;
            let joint = RevoluteJointBuilder::new(v3(j.axis))
                .local_anchor1(v3(j.anchor_m))
                .local_anchor2(Vec3::ZERO)
                .contacts_enabled(false)
                .limits([-range, range]);
            let mut joint: GenericJoint = joint.build().into();
            // The parent's joint frame is the link's frame at zero angle.
            joint.local_frame1.rotation = rel * joint.local_frame1.rotation;
            let handle = physics.impulse_joints.insert(bodies[p], b, joint, true);
            if j.motor {
                units.push(MotorJoint {
                    link: i,
                    parent: bodies[p],
                    child: b,
                    handle,
                });
            }
        }
        let n_units = units.len();
        Self {
            spec: spec.clone(),
            physics,
            bodies,
            colliders,
            units,
            scale: vec![1.0; spec.links.len()],
            muscles_on: vec![true; n_units],
            active: vec![false; spec.damages.len()],
        }
    }

    /// The robot file it was compiled from.
    pub fn spec(&self) -> &RobotSpec {
        &self.spec
    }

    /// Number of motor units.
    pub fn n_units(&self) -> usize {
        self.units.len()
    }

    /// Range ±this of unit `k`'s joint (rad).
    pub fn range_rad(&self, k: usize) -> f64 {
        self.spec.links[self.units[k].link]
            .joint
            .map_or(0.0, |j| j.range_rad)
    }

    /// The link unit `k`'s joint carries.
    pub fn unit_link(&self, k: usize) -> usize {
        self.units[k].link
    }

    /// Angle (rad) and rate (rad/s) of unit `k`'s joint, positive about the file's axis.
    pub fn joint(&self, k: usize) -> (f64, f64) {
        let u = &self.units[k];
        let (b1, b2) = (
            &self.physics.bodies[u.parent],
            &self.physics.bodies[u.child],
        );
        let Some(data) = self.physics.impulse_joints.get(u.handle).map(|j| j.data) else {
            return (0.0, 0.0);
        };
        let r1 = *b1.rotation() * data.local_frame1.rotation;
        let r2 = *b2.rotation() * data.local_frame2.rotation;
        let rel = r1.inverse() * r2;
        let angle = 2.0 * libm::atan2f(rel.x, rel.w);
        let angle = if angle > std::f32::consts::PI {
            angle - std::f32::consts::TAU
        } else if angle < -std::f32::consts::PI {
            angle + std::f32::consts::TAU
        } else {
            angle
        };
        let rate = (b2.angvel() - b1.angvel()).dot(r1 * Vec3::X);
        (angle as f64, rate as f64)
    }

    /// The joint axis of unit `k` in world coordinates.
    fn axis_world(&self, k: usize) -> Vec3 {
        let u = &self.units[k];
        let data = self.physics.impulse_joints.get(u.handle).map(|j| j.data);
        let frame = data.map_or(Quat::IDENTITY, |d| d.local_frame1.rotation);
        *self.physics.bodies[u.parent].rotation() * (frame * Vec3::X)
    }

    /// Whether unit `k`'s muscles act.
    pub fn muscles_on(&self, k: usize) -> bool {
        self.muscles_on[k]
    }

    /// Applies muscle torque `torques_nm[k]` about each unit's axis, equal and opposite on its two
    /// links (zero for disabled muscles). Clears the previous step's forces first.
    pub fn apply_loads(&mut self, torques_nm: &[f64]) {
        for (_, b) in self.physics.bodies.iter_mut() {
            b.reset_forces(false);
            b.reset_torques(false);
        }
        for (k, &asked) in torques_nm.iter().enumerate().take(self.units.len()) {
            let torque = if self.muscles_on[k] { asked } else { 0.0 };
            if torque == 0.0 {
                continue;
            }
            let t = self.axis_world(k) * torque as f32;
            let u = self.units[k];
            self.physics.bodies[u.child].add_torque(t, false);
            self.physics.bodies[u.parent].add_torque(-t, false);
        }
    }

    /// The loads to draw: each unit's muscle torque about its axis, at its joint.
    pub fn loads(&self, torques_nm: &[f64], out: &mut Vec<Load>) {
        for k in 0..self.units.len() {
            let t = if self.muscles_on[k] {
                torques_nm.get(k).copied().unwrap_or(0.0) as f32
            } else {
                0.0
            };
            let u = self.units[k];
            out.push(Load {
                kind: LoadKind::JointTorque,
                part: self.part_of(u.link),
                origin: self.physics.bodies[u.child].translation().to_array(),
                vector: (self.axis_world(k) * t).to_array(),
            });
        }
    }

    /// Advances the rapier world one step.
    pub fn step_physics(&mut self) {
        self.physics.step();
    }

    /// The scene part of link `i`: the root is the torso; in limb k, the last link (no child in
    /// the limb) is its distal part (`Fin(k − 1)`, what a click damages), the others `Arm(k − 1)`.
    pub fn part_of(&self, i: usize) -> Part {
        let Some(limb) = self.spec.links[i].limb else {
            return Part::Torso;
        };
        let name = &self.spec.links[i].name;
        let has_child = self
            .spec
            .links
            .iter()
            .any(|l| l.parent.as_ref() == Some(name) && l.limb == Some(limb));
        let k = (limb - 1).min(u8::MAX as usize) as u8;
        if has_child {
            Part::Arm(k)
        } else {
            Part::Fin(k)
        }
    }

    /// The rapier body of `part` (the first link that is that part).
    pub fn part_handle(&self, part: Part) -> Option<RigidBodyHandle> {
        (0..self.bodies.len())
            .find(|&i| self.part_of(i) == part)
            .map(|i| self.bodies[i])
    }

    /// Centre of mass (x, y) and its velocity in the horizontal plane.
    pub fn com(&self) -> ([f64; 2], [f64; 2]) {
        super::horizontal_com(&self.physics.bodies, self.bodies.iter().copied())
    }

    /// Heading: yaw of the root's x axis (rad).
    pub fn heading_rad(&self) -> f64 {
        let x = *self.physics.bodies[self.bodies[0]].rotation() * Vec3::X;
        libm::atan2f(x.y, x.x) as f64
    }

    /// z component of the root's up axis (1 upright, < 0 overturned).
    pub fn uprightness(&self) -> f64 {
        (*self.physics.bodies[self.bodies[0]].rotation() * Vec3::Z).z as f64
    }

    /// Body poses and shapes for a renderer.
    pub fn scene_bodies(&self, out: &mut Vec<SceneBody>) {
        for i in 0..self.spec.links.len() {
            let (shape, centre) = scaled_shape(&self.spec, i, self.scale[i]);
            out.push(SceneBody::from_body(
                &self.physics.bodies[self.bodies[i]],
                self.part_of(i),
                shape,
                centre,
            ));
        }
    }

    /// Every link's pose and velocity in file order, as f32s.
    pub fn state_words(&self, out: &mut Vec<f32>) {
        for &h in &self.bodies {
            out.extend_from_slice(&super::body_words(&self.physics.bodies[h]));
        }
    }

    /// The first body variable that is not finite: (link name, variable, value).
    pub fn first_non_finite(&self) -> Option<(String, &'static str, f64)> {
        self.bodies.iter().enumerate().find_map(|(i, &h)| {
            super::first_non_finite_word(&self.physics.bodies[h])
                .map(|(var, v)| (self.spec.links[i].name.clone(), var, v))
        })
    }

    /// Whether damage handle `i` (0-based) is in place.
    pub fn handle_active(&self, i: usize) -> bool {
        self.active.get(i).copied().unwrap_or(false)
    }

    /// Puts damage handle `i` (0-based) in place or undoes it; an unknown handle does nothing.
    pub fn set_handle(&mut self, i: usize, on: bool) {
        let Some(d) = self.spec.damages.get(i).cloned() else {
            return;
        };
        self.active[i] = on;
        match d {
            DamageSpec::ScaleLink { link, fraction, .. } => {
                let Some(at) = self.spec.link_index(&link) else {
                    return;
                };
                let f = if on { fraction } else { 1.0 };
                self.scale[at] = f;
                let Environment::Ground { friction, .. } = self.spec.environment;
                self.physics.remove_collider(self.colliders[at]);
                self.colliders[at] = self.physics.colliders.insert_with_parent(
                    collider(&self.spec, at, f, friction as f32),
                    self.bodies[at],
                    &mut self.physics.bodies,
                );
            }
            DamageSpec::DisableJoint { link, .. } => {
                if let Some(k) = self
                    .spec
                    .link_index(&link)
                    .and_then(|at| self.units.iter().position(|u| u.link == at))
                {
                    self.muscles_on[k] = !on;
                }
            }
        }
    }

    /// The damage state as numbers for the digest: handles in place, link fractions, muscles on.
    pub fn damage_words(&self) -> (Vec<u8>, Vec<f64>) {
        let flags = self
            .active
            .iter()
            .chain(self.muscles_on.iter())
            .map(|&b| u8::from(b))
            .collect();
        (flags, self.scale.clone())
    }

    /// The limb of damage handle `i` (0-based limb index), from the link it acts on.
    pub fn handle_limb(&self, i: usize) -> Option<usize> {
        let d = self.spec.damages.get(i)?;
        let at = self.spec.link_index(d.link())?;
        self.spec.links[at].limb.map(|k| k - 1)
    }
}
