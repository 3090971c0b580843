//! A robot from a file ([`RobotSpec`]) in rapier3d: one rigid body per link, one revolute joint
//! per non-root link with the file's range as a hard stop, a half-space floor with friction,
//! gravity along −z. Compiled once from the spec; the robot starts at rest, its root placed so
//! the lowest point of any link touches the floor. Links collide only with the floor.
//!
//! Joint angles and torques follow the file's axis (in the link's frame): a positive muscle
//! torque turns the link positively about it, and the reported angle grows (tested for every
//! unit). Motor units are the motor joints in file order; unit k's oscillators are 2k and 2k+1.

use glam::{Quat, Vec3};
use rapier3d::prelude::*;

use crate::sim::engine::{self, EngineKind, EngineParams, Loads, State, Workspace};
use crate::sim::model::compile::{compile, strips, Compiled};
use crate::sim::model::geometry::{
    carried, fin_below, link_mass_properties, parents, placed, rest_poses, rpy_quat, Placed,
};
use crate::sim::model::spec::{DamageSpec, Environment, RobotSpec};
use crate::sim::muscle::MuscleParams;
use crate::sim::scene::{Load, LoadKind, Part, SceneBody, SceneMesh};

use super::rapier_fluid::{self, RapierFluid};
use super::robot_groups;

/// An engine vector in f32.
fn f32v(v: glam::DVec3) -> Vec3 {
    Vec3::new(v.x as f32, v.y as f32, v.z as f32)
}

/// An engine rotation in f32.
fn f32q(q: glam::DQuat) -> Quat {
    Quat::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32)
}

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
    /// The middle of its range (rad).
    centre_rad: f32,
}

/// A robot compiled from a file.
pub struct Articulated {
    spec: RobotSpec,
    /// The rapier world.
    pub physics: PhysicsWorld,
    bodies: Vec<RigidBodyHandle>,
    /// Each link's colliders, one per shape.
    colliders: Vec<Vec<ColliderHandle>>,
    units: Vec<MotorJoint>,
    /// Each unit's muscle constants.
    muscles: Vec<MuscleParams>,
    /// Each link's length fraction (damage).
    scale: Vec<f64>,
    muscles_on: Vec<bool>,
    /// Each damage handle's state.
    active: Vec<bool>,
    /// Each link's joint to its parent (None for the root).
    joints: Vec<Option<ImpulseJointHandle>>,
    /// Whether each link is on the robot (a removed limb's are not).
    present: Vec<bool>,
    /// Whether the file has a `remove_limb` handle.
    removable: bool,
    /// Each unit's limb (0-based), and each limb's first unit: fixed by the file, read every
    /// step by the phase summary.
    unit_limbs: Vec<usize>,
    limb_units: Vec<usize>,
    /// The drawn triangles of every hull shape, and for each link's shapes their mesh index.
    meshes: Vec<SceneMesh>,
    mesh_of: Vec<Vec<Option<u16>>>,
    /// Each unit's fin ([`Articulated::fin_link`]).
    fins: Vec<Option<usize>>,
    /// The reduced-coordinate engine that moves the links (None: rapier moves them).
    reduced: Option<Box<Reduced>>,
    /// A fluid robot on rapier: its loads ([`super::rapier_fluid`]).
    fluid: Option<Box<RapierFluid>>,
    params: EngineParams,
    /// The step's per-unit buffers ([`Articulated::take_unit_buffers`]).
    unit_buffers: UnitBuffers,
}

/// Per-unit buffers of a step: each unit's joint (angle, rate), whether its muscles act, and
/// its muscles' stiffness (Nm/rad, written by the muscle model).
#[derive(Debug, Clone, Default)]
pub struct UnitBuffers {
    /// (angle from the range's middle (rad), rate (rad/s)) per unit.
    pub joints: Vec<(f64, f64)>,
    /// Whether each unit's muscles act.
    pub on: Vec<bool>,
    /// Each unit's muscle stiffness (Nm/rad).
    pub stiffness: Vec<f64>,
}

/// The engine's model of the robot, its state and buffers. The scene, the sensors, the centre
/// of mass and the push read its poses; the rapier bodies are written from them only where a
/// damage edits the rapier world (a returning link is placed on its parent's rapier body).
#[derive(Debug, Clone)]
struct Reduced {
    compiled: Compiled,
    state: State,
    ws: Workspace,
    loads: Loads,
    /// Set when a step found the mass matrix singular (reported as a blow-up).
    singular: bool,
}

/// The colliders of link `link` at `fraction` of its length along x (and of its mass): the mass
/// spreads over the shapes by volume, or, where the file gives the link's inertia, sits in the
/// body (see [`link_mass_properties`]) and the shapes weigh nothing.
fn colliders(spec: &RobotSpec, link: usize, fraction: f64, friction: f32) -> Vec<ColliderBuilder> {
    // A fluid robot's links touch nothing (no floor in water).
    let groups = if spec.environment.is_fluid() {
        InteractionGroups::none()
    } else {
        robot_groups()
    };
    let l = &spec.links[link];
    let shapes: Vec<Placed> = l.shapes().map(|s| placed(s, fraction)).collect();
    let mass = (l.mass_kg * fraction) as f32;
    let volumes: Vec<f32> = if shapes.len() > 1 {
        shapes.iter().map(Placed::volume).collect()
    } else {
        vec![1.0]
    };
    let total: f32 = volumes.iter().sum();
    shapes
        .iter()
        .zip(&volumes)
        .map(|(p, &v)| {
            let b = p.builder();
            let b = if l.inertia.is_some() {
                b.density(0.0)
            } else if shapes.len() == 1 {
                b.mass(mass)
            } else {
                b.mass(mass * v / total)
            };
            b.friction(friction).collision_groups(groups)
        })
        .collect()
}

/// The rapier world of `spec` on `params`, and its links' friction. A fluid robot has no
/// gravity and no friction: its bodies are weightless and touch nothing; on the reference engine
/// they swim in it (`rapier_fluid`), n rapier steps of dt/n with `rapier_iterations` each.
fn rapier_world(spec: &RobotSpec, params: &EngineParams) -> (PhysicsWorld, f32) {
    let (gravity_m_s2, friction, solver_iterations) = match spec.environment {
        Environment::Ground {
            gravity_m_s2,
            friction,
            solver_iterations,
            ..
        } => (gravity_m_s2, friction, solver_iterations),
        Environment::Fluid { .. } => (0.0, 0.0, 2),
    };
    let mut physics = super::ground_world(gravity_m_s2, friction as f32, solver_iterations);
    if spec.environment.is_fluid() && params.kind == EngineKind::Rapier {
        let n = params.physics_substeps.max(1);
        physics.integration_parameters.dt = (crate::sim::DT_S / n as f64) as f32;
        physics.integration_parameters.num_solver_iterations = params.rapier_iterations.max(1);
    }
    (physics, friction as f32)
}

impl Articulated {
    /// Compiles a (validated) robot file, standing at the origin, joints at the middle of their
    /// range, on the default engine (the reduced one).
    pub fn new(spec: &RobotSpec) -> Self {
        Self::with_engine(spec, &EngineParams::default())
    }

    /// Compiles a (validated) robot file for the engine `params` name: into rapier always (its
    /// shapes and masses; the reference engine's bodies), and into the reduced engine's model
    /// unless `params` asks for rapier.
    pub fn with_engine(spec: &RobotSpec, params: &EngineParams) -> Self {
        let (mut physics, friction) = rapier_world(spec, params);
        let in_fluid_on_rapier = spec.environment.is_fluid() && params.kind == EngineKind::Rapier;
        // Poses with the root at the origin, then lifted so the lowest point touches z = 0.
        let parent_of = parents(spec);
        let poses = rest_poses(spec);
        let low = spec
            .links
            .iter()
            .zip(&poses)
            .flat_map(|(l, &(t, r))| l.shapes().map(move |s| placed(s, 1.0).lowest_z(t, r)))
            .fold(f32::INFINITY, f32::min);
        // A swimmer floats at z = 0 (its plane of motion); a ground robot stands on the floor.
        let lift = if spec.environment.is_fluid() {
            Vec3::ZERO
        } else {
            Vec3::Z * -low
        };
        let mut bodies = Vec::with_capacity(spec.links.len());
        let mut colliders = Vec::with_capacity(spec.links.len());
        let mut units = Vec::new();
        let mut muscles = Vec::new();
        let mut joints = vec![None; spec.links.len()];
        for (i, l) in spec.links.iter().enumerate() {
            let (t, r) = poses[i];
            let welded = i == 0
                && matches!(
                    spec.environment,
                    Environment::Ground {
                        fixed_root: true,
                        ..
                    }
                );
            let mut builder = if welded {
                RigidBodyBuilder::fixed()
            } else {
                RigidBodyBuilder::dynamic()
            }
            .translation(t + lift)
            .rotation(r.to_scaled_axis())
            .can_sleep(false);
            if let Some(m) = link_mass_properties(spec, i, 1.0) {
                builder = builder.additional_mass_properties(m);
            }
            let b = physics.insert_body(builder);
            colliders.push(
                self::colliders(spec, i, 1.0, friction)
                    .into_iter()
                    .map(|c| {
                        physics
                            .colliders
                            .insert_with_parent(c, b, &mut physics.bodies)
                    })
                    .collect(),
            );
            bodies.push(b);
            let (Some(p), Some(j)) = (parent_of[i], l.joint) else {
                continue;
            };
            let rel = rpy_quat(j.rpy_rad);
            let centre = j.centre_rad as f32;
            let mut joint = RevoluteJointBuilder::new(v3(j.axis))
                .local_anchor1(v3(j.anchor_m))
                .local_anchor2(Vec3::ZERO)
                .contacts_enabled(false);
            if let Some((lower, upper)) = j.stops() {
                joint = joint.limits([lower as f32, upper as f32]);
            }
            let mut joint: GenericJoint = joint.build().into();
            // The parent's joint frame is the link's frame at zero angle.
            joint.local_frame1.rotation = rel * joint.local_frame1.rotation;
            let handle = physics.impulse_joints.insert(bodies[p], b, joint, true);
            joints[i] = Some(handle);
            if j.motor {
                units.push(MotorJoint {
                    link: i,
                    parent: bodies[p],
                    child: b,
                    handle,
                    centre_rad: centre,
                });
                muscles.push(j.muscle.unwrap_or(spec.muscle));
            }
        }
        let n_units = units.len();
        let mut out = Self {
            spec: spec.clone(),
            physics,
            bodies,
            colliders,
            units,
            muscles,
            scale: vec![1.0; spec.links.len()],
            muscles_on: vec![true; n_units],
            active: vec![false; spec.damages.len()],
            joints,
            present: vec![true; spec.links.len()],
            removable: spec
                .damages
                .iter()
                .any(|d| matches!(d, DamageSpec::RemoveLimb { .. })),
            meshes: Vec::new(),
            mesh_of: vec![Vec::new(); spec.links.len()],
            unit_limbs: Vec::new(),
            limb_units: Vec::new(),
            fins: Vec::new(),
            reduced: None,
            fluid: None,
            params: *params,
            unit_buffers: UnitBuffers {
                joints: vec![(0.0, 0.0); n_units],
                on: vec![false; n_units],
                stiffness: vec![0.0; n_units],
            },
        };
        out.fins = out.units.iter().map(|u| fin_below(spec, u.link)).collect();
        if params.kind == EngineKind::Reduced {
            out.recompile();
        } else if in_fluid_on_rapier {
            let mut fluid = RapierFluid::new(spec, params.physics_substeps, n_units);
            fluid.plane = out
                .physics
                .bodies
                .iter()
                .map(|(h, b)| (h, b.translation().z, *b.rotation()))
                .collect();
            out.fluid = Some(Box::new(fluid));
        }
        out.unit_limbs = out
            .units
            .iter()
            .map(|u| spec.links[u.link].limb.map_or(0, |l| l - 1))
            .collect();
        out.limb_units = (0..spec.limb_count())
            .map(|k| out.unit_limbs.iter().position(|&l| l == k).unwrap_or(0))
            .collect();
        for i in 0..spec.links.len() {
            out.remesh(i);
        }
        out
    }

    /// Recomputes link `i`'s hull meshes at its present length.
    fn remesh(&mut self, i: usize) {
        let shapes: Vec<Option<SceneMesh>> = self.spec.links[i]
            .shapes()
            .map(|s| placed(s, self.scale[i]).hull_mesh())
            .collect();
        let old = std::mem::take(&mut self.mesh_of[i]);
        self.mesh_of[i] = shapes
            .into_iter()
            .enumerate()
            .map(|(k, m)| {
                let m = m?;
                match old.get(k).copied().flatten() {
                    Some(at) => {
                        self.meshes[at as usize] = m;
                        Some(at)
                    }
                    None => {
                        self.meshes.push(m);
                        u16::try_from(self.meshes.len() - 1).ok()
                    }
                }
            })
            .collect();
    }

    /// The limb (0-based) of unit `u` (limb 0 past the last unit).
    pub fn unit_limb(&self, u: usize) -> usize {
        self.unit_limbs.get(u).copied().unwrap_or(0)
    }

    /// The first unit of limb `k` (0-based; unit 0 for a limb without one).
    pub fn limb_first_unit(&self, k: usize) -> usize {
        self.limb_units.get(k).copied().unwrap_or(0)
    }

    /// The meshes the scene's hulls name.
    pub fn scene_meshes(&self) -> &[SceneMesh] {
        &self.meshes
    }

    /// The robot file it was compiled from.
    pub fn spec(&self) -> &RobotSpec {
        &self.spec
    }

    /// Number of motor units.
    pub fn n_units(&self) -> usize {
        self.units.len()
    }

    /// Every unit's muscle constants, in unit order.
    pub fn muscles(&self) -> &[MuscleParams] {
        &self.muscles
    }

    /// Range ±this of unit `k`'s joint about the middle of its range (rad).
    pub fn range_rad(&self, k: usize) -> f64 {
        self.spec.links[self.units[k].link]
            .joint
            .map_or(0.0, |j| j.range_rad)
    }

    /// The hard stops of unit `k`'s joint (lower, upper; rad) from the centre its angle is read
    /// from; None for a continuous joint.
    pub fn stops_from_centre_rad(&self, k: usize) -> Option<(f64, f64)> {
        let j = self.spec.links[self.units[k].link].joint?;
        let (lower, upper) = j.stops()?;
        Some((lower - j.centre_rad, upper - j.centre_rad))
    }

    /// The link unit `k`'s joint carries.
    pub fn unit_link(&self, k: usize) -> usize {
        self.units[k].link
    }

    /// Angle (rad) from the middle of its range and rate (rad/s) of unit `k`'s joint, positive
    /// about the file's axis.
    pub fn joint(&self, k: usize) -> (f64, f64) {
        let u = &self.units[k];
        // A removed limb's joint reads zero (its frozen child is not on the robot).
        if !self.present[u.link] {
            return (0.0, 0.0);
        }
        if let Some(r) = &self.reduced {
            let Some(at) = r.compiled.link_of[u.link].filter(|&at| at > 0) else {
                return (0.0, 0.0);
            };
            return (
                r.state.theta_rad[at - 1] - u.centre_rad as f64,
                r.state.theta_dot_rad_s[at - 1],
            );
        }
        match self.rapier_hinge(u.link) {
            Some((angle, rate, _)) => (angle - u.centre_rad as f64, rate),
            None => (0.0, 0.0),
        }
    }

    /// Link `i`'s hinge on rapier: its angle (rad, within ±π), rate (rad/s) and world axis,
    /// read from the two bodies' rotations in the joint's frames.
    fn rapier_hinge(&self, i: usize) -> Option<(f64, f64, Vec3)> {
        let handle = self.joints.get(i).copied().flatten()?;
        let joint = self.physics.impulse_joints.get(handle)?;
        let (b1, b2) = (
            &self.physics.bodies[joint.body1()],
            &self.physics.bodies[joint.body2()],
        );
        let data = joint.data;
        let r1 = *b1.rotation() * data.local_frame1.rotation;
        let r2 = *b2.rotation() * data.local_frame2.rotation;
        let angle = super::hinge_angle_rad(r1.inverse() * r2);
        let axis = r1 * Vec3::X;
        let rate = (b2.angvel() - b1.angvel()).dot(axis);
        Some((angle as f64, rate as f64, axis))
    }

    /// Link `i`'s fluid strips at its present length (none on the ground).
    fn link_strips(&self, i: usize) -> Vec<engine::FluidStrip> {
        match &self.spec.environment {
            Environment::Fluid { hydro } => {
                strips(&self.spec, i, self.scale[i], hydro).unwrap_or_default()
            }
            Environment::Ground { .. } => Vec::new(),
        }
    }

    /// Every unit's (angle, rate) ([`Articulated::joint`]), whether its muscles act, and a
    /// zeroed stiffness per unit, in the body's own buffers (sized when it is built: the step
    /// allocates nothing); hand them back with [`Articulated::return_unit_buffers`].
    pub fn take_unit_buffers(&mut self) -> UnitBuffers {
        let mut b = std::mem::take(&mut self.unit_buffers);
        let n = self.n_units();
        b.joints.resize(n, (0.0, 0.0));
        b.on.resize(n, false);
        b.stiffness.resize(n, 0.0);
        for k in 0..n {
            b.joints[k] = self.joint(k);
            b.on[k] = self.muscles_on(k);
            b.stiffness[k] = 0.0;
        }
        b
    }

    /// Gives back the buffers of [`Articulated::take_unit_buffers`].
    pub fn return_unit_buffers(&mut self, b: UnitBuffers) {
        self.unit_buffers = b;
    }

    /// Whether the robot swims (a fluid robot file: the swimmer's controller form, its unit
    /// sensors the fin angles of [`Articulated::fin_angle_rad`]).
    pub fn in_fluid(&self) -> bool {
        self.spec.environment.is_fluid()
    }

    /// The fin of unit `k`: the first link below the unit's (in file order) on a sprung passive
    /// joint, if it has one.
    pub fn fin_link(&self, k: usize) -> Option<usize> {
        self.fins.get(k).copied().flatten()
    }

    /// The swimmer form's sensor of unit `k` (rad): its fin's bending φ from the fin joint's
    /// centre, or, for a unit without a fin, its own joint angle θ (0 for a removed link).
    pub fn fin_angle_rad(&self, k: usize) -> f64 {
        let Some(fin) = self.fin_link(k) else {
            return self.joint(k).0;
        };
        let centre = self.spec.links[fin].joint.map_or(0.0, |j| j.centre_rad);
        let Some(r) = &self.reduced else {
            return match (self.present[fin], self.rapier_hinge(fin)) {
                (true, Some((angle, _, _))) => angle - centre,
                _ => 0.0,
            };
        };
        match r.compiled.link_of[fin].filter(|&at| at > 0) {
            Some(at) => r.state.theta_rad[at - 1] - centre,
            None => 0.0,
        }
    }

    /// The joint axis of unit `k` in world coordinates.
    fn axis_world(&self, k: usize) -> Vec3 {
        let u = &self.units[k];
        let data = self.physics.impulse_joints.get(u.handle).map(|j| j.data);
        let frame = data.map_or(Quat::IDENTITY, |d| d.local_frame1.rotation);
        *self.physics.bodies[u.parent].rotation() * (frame * Vec3::X)
    }

    /// Whether unit `k`'s muscles act: switched on, and its link on the robot.
    pub fn muscles_on(&self, k: usize) -> bool {
        self.unit_acts(k)
    }

    fn unit_acts(&self, k: usize) -> bool {
        self.muscles_on[k] && self.present[self.units[k].link]
    }

    /// Applies muscle torque `torques_nm[k]` about each unit's axis, equal and opposite on its two
    /// links (zero for disabled muscles). Clears the previous step's forces first.
    pub fn apply_loads(&mut self, torques_nm: &[f64]) {
        self.apply_muscle_loads(torques_nm, &[]);
    }

    /// [`Articulated::apply_loads`] with each unit's muscle stiffness (Nm/rad; its damping is
    /// the muscle's δ): the reduced engine takes the torques as hinge loads and integrates their
    /// stiffness and damping implicitly; on rapier they are body torques, explicit.
    pub fn apply_muscle_loads(&mut self, torques_nm: &[f64], stiffness_nm_per_rad: &[f64]) {
        if let Some(r) = self.reduced.as_deref_mut() {
            r.loads.clear();
            let stiffness_nm_per_rad = if self.params.implicit_muscles {
                stiffness_nm_per_rad
            } else {
                &[]
            };
            for (k, u) in self.units.iter().enumerate() {
                let on = self.muscles_on[k] && self.present[u.link];
                let Some(at) = r.compiled.link_of[u.link].filter(|&at| at > 0 && on) else {
                    continue;
                };
                r.loads.hinge_torque_nm[at - 1] = torques_nm.get(k).copied().unwrap_or(0.0);
                r.loads.hinge_stiffness_nm_per_rad[at - 1] =
                    stiffness_nm_per_rad.get(k).copied().unwrap_or(0.0);
                r.loads.hinge_damping_nms[at - 1] = if stiffness_nm_per_rad.is_empty() {
                    0.0
                } else {
                    self.muscles[k].delta_nms
                };
            }
            return;
        }
        if self.fluid.is_some() {
            // Water on rapier: each unit's torque linearised about now, applied per sub-step.
            let implicit = self.params.implicit_muscles && !stiffness_nm_per_rad.is_empty();
            if let Some(f) = self.fluid.as_deref_mut() {
                f.held.clear();
            }
            for k in 0..self.units.len() {
                let (theta, theta_dot) = self.joint(k);
                let acts = self.unit_acts(k);
                let m = [
                    if acts {
                        torques_nm.get(k).copied().unwrap_or(0.0)
                    } else {
                        0.0
                    },
                    if acts && implicit {
                        stiffness_nm_per_rad.get(k).copied().unwrap_or(0.0)
                    } else {
                        0.0
                    },
                    if acts && implicit {
                        self.muscles[k].delta_nms
                    } else {
                        0.0
                    },
                    theta,
                    theta_dot,
                ];
                if let Some(f) = self.fluid.as_deref_mut() {
                    f.muscle[k] = m;
                }
            }
            return;
        }
        for (_, b) in self.physics.bodies.iter_mut() {
            b.reset_forces(false);
            b.reset_torques(false);
        }
        for (k, &asked) in torques_nm.iter().enumerate().take(self.units.len()) {
            let torque = if self.unit_acts(k) { asked } else { 0.0 };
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
            let t = if self.unit_acts(k) {
                torques_nm.get(k).copied().unwrap_or(0.0) as f32
            } else {
                0.0
            };
            let u = self.units[k];
            let (origin, axis) = match self.engine_link(u.link) {
                Some((r, at)) => {
                    let p = r.ws.poses();
                    (f32v(p.origin_m[at]), f32v(p.axis[at]))
                }
                None => (
                    self.physics.bodies[u.child].translation(),
                    self.axis_world(k),
                ),
            };
            out.push(Load {
                kind: LoadKind::JointTorque,
                part: self.part_of(u.link),
                origin: origin.to_array(),
                vector: (axis * t).to_array(),
            });
        }
        // The fluid's drag on each link with strips, at its centre of mass.
        if let Some(r) = self.reduced.as_deref() {
            for (at, &i) in r.compiled.spec_of.iter().enumerate() {
                if r.compiled.model.links[at].strips.is_empty() {
                    continue;
                }
                out.push(Load {
                    kind: LoadKind::FluidForce,
                    part: self.part_of(i),
                    origin: f32v(r.ws.poses().com_m[at]).to_array(),
                    vector: f32v(r.ws.fluid_force_n(&r.compiled.model, at)).to_array(),
                });
            }
        }
    }

    /// Starts every hinge at its rest angle plus `range_rad`·(2u − 1) (kept 0.01 rad inside its
    /// stops) and at the rate `rate_range_rad_s`·(2u − 1), u drawn from `uniform` in [0, 1)
    /// (angle then rate, hinge by hinge in the model's order), on the one engine; the reference
    /// engine's bodies are left as they are.
    pub fn perturb_joints(
        &mut self,
        range_rad: f64,
        rate_range_rad_s: f64,
        uniform: &mut dyn FnMut() -> f64,
    ) {
        let Some(r) = self.reduced.as_deref_mut() else {
            return;
        };
        for at in 1..r.compiled.spec_of.len() {
            let Some(j) = self.spec.links[r.compiled.spec_of[at]].joint else {
                continue;
            };
            let mut theta = j.centre_rad + range_rad * (2.0 * uniform() - 1.0);
            if let Some((lo, hi)) = j.stops() {
                theta = theta.clamp(lo + 0.01, (hi - 0.01).max(lo + 0.01));
            }
            r.state.theta_rad[at - 1] = theta;
            r.state.theta_dot_rad_s[at - 1] = rate_range_rad_s * (2.0 * uniform() - 1.0);
        }
        r.ws.sync(&r.compiled.model, &r.state);
    }

    /// Puts the whole body in uniform motion at `velocity_m_s` (x, y), its joints still: the
    /// root moves, every link with it (on the one engine; the reference engine's bodies are
    /// left as they are).
    pub fn set_drift_velocity(&mut self, velocity_m_s: [f64; 2]) {
        if let Some(r) = self.reduced.as_deref_mut() {
            r.state.base_vel_m_s = glam::DVec3::new(velocity_m_s[0], velocity_m_s[1], 0.0);
            r.state.base_angvel_rad_s = glam::DVec3::ZERO;
            r.state.theta_dot_rad_s.fill(0.0);
            r.ws.sync(&r.compiled.model, &r.state);
        }
    }

    /// Advances the links one step: on the reduced engine under its loads (muscles, push), else
    /// the rapier world.
    pub fn step_physics(&mut self) {
        let Some(r) = self.reduced.as_deref_mut() else {
            if self.fluid.is_some() {
                self.rapier_fluid_step();
            } else {
                self.physics.step();
            }
            return;
        };
        if r.singular {
            return;
        }
        // The muscles' hinge loads and the push's link loads are in place.
        if engine::step(
            &r.compiled.model,
            &mut r.state,
            &r.loads,
            &mut r.ws,
            crate::sim::DT_S,
        )
        .is_err()
        {
            r.singular = true;
        }
    }

    /// One step of dt of a fluid robot on rapier: `substeps` rapier steps, the muscles, springs,
    /// drag and held forces evaluated before each ([`super::rapier_fluid`]).
    fn rapier_fluid_step(&mut self) {
        let Some(f) = self.fluid.take() else {
            return;
        };
        for _ in 0..f.substeps {
            for (_, b) in self.physics.bodies.iter_mut() {
                b.reset_forces(false);
                b.reset_torques(false);
            }
            for k in 0..self.units.len() {
                if !self.unit_acts(k) {
                    continue;
                }
                let (theta, theta_dot) = self.joint(k);
                let tau = rapier_fluid::muscle_torque_nm(&f.muscle[k], theta, theta_dot);
                let t = self.axis_world(k) * tau as f32;
                let u = self.units[k];
                self.physics.bodies[u.child].add_torque(t, false);
                self.physics.bodies[u.parent].add_torque(-t, false);
            }
            for s in &f.springs {
                let Some((angle, rate, axis)) = self.rapier_hinge(s.link) else {
                    continue;
                };
                let Some(joint) =
                    self.joints[s.link].and_then(|h| self.physics.impulse_joints.get(h))
                else {
                    continue;
                };
                if !self.present[s.link] {
                    continue;
                }
                let (parent, child) = (joint.body1(), joint.body2());
                let tau = rapier_fluid::spring_torque_nm(&s.spring, angle - s.centre_rad, rate);
                let t = axis * tau as f32;
                self.physics.bodies[child].add_torque(t, false);
                self.physics.bodies[parent].add_torque(-t, false);
            }
            for (i, strips) in f.strips.iter().enumerate() {
                if self.present[i] && !strips.is_empty() {
                    rapier_fluid::add_strip_drag(&mut self.physics.bodies[self.bodies[i]], strips);
                }
            }
            for &(b, force, point) in &f.held {
                self.physics.bodies[b].add_force_at_point(force, point, false);
            }
            self.physics.step();
            for &(h, z_m, rest) in &f.plane {
                if let Some(b) = self.physics.bodies.get_mut(h) {
                    rapier_fluid::hold_in_plane(b, z_m, rest);
                }
            }
        }
        self.fluid = Some(f);
    }

    /// Writes the reduced engine's poses and velocities into the rapier bodies.
    fn show_reduced_poses(&mut self) {
        let Some(r) = self.reduced.as_deref() else {
            return;
        };
        let p = r.ws.poses();
        for (at, &i) in r.compiled.spec_of.iter().enumerate() {
            let b = &mut self.physics.bodies[self.bodies[i]];
            b.set_position(
                Pose::from_parts(f32v(p.origin_m[at]), f32q(p.rot[at])),
                false,
            );
            b.set_linvel(f32v(p.com_vel_m_s[at]), false);
            b.set_angvel(f32v(p.angvel_rad_s[at]), false);
        }
    }

    /// (Re)compiles the reduced engine's model for the links' present lengths and presence,
    /// carrying the root's state and every remaining hinge's angle and rate across; a returning
    /// link starts at the middle of its range, moving with its parent.
    fn recompile(&mut self) {
        // Validation compiled the whole body already, and damage only drops links or shortens
        // them: a failure here would be a bug, and the body keeps its present model.
        let Ok(compiled) = compile(&self.spec, &self.scale, &self.present, &self.params) else {
            debug_assert!(false, "a validated robot file failed to recompile");
            return;
        };
        let centre = |i: usize| self.spec.links[i].joint.map_or(0.0, |j| j.centre_rad);
        let theta: Vec<f64> = compiled.spec_of[1..].iter().map(|&i| centre(i)).collect();
        let state = match &self.reduced {
            Some(old) => {
                let mut s = old.state.clone();
                s.theta_rad = theta;
                s.theta_dot_rad_s = vec![0.0; s.theta_rad.len()];
                for (at, &i) in compiled.spec_of.iter().enumerate().skip(1) {
                    if let Some(o) = old.compiled.link_of[i].filter(|&o| o > 0) {
                        s.theta_rad[at - 1] = old.state.theta_rad[o - 1];
                        s.theta_dot_rad_s[at - 1] = old.state.theta_dot_rad_s[o - 1];
                    }
                }
                s
            }
            None => {
                let root = &self.physics.bodies[self.bodies[0]];
                let (t, q) = (root.translation(), *root.rotation());
                State::at_rest(
                    glam::DVec3::new(t.x as f64, t.y as f64, t.z as f64),
                    glam::DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64)
                        .normalize(),
                    theta,
                )
            }
        };
        let mut ws = Workspace::new(&compiled.model);
        ws.sync(&compiled.model, &state);
        let n = compiled.model.links.len();
        let singular = self.reduced.as_ref().is_some_and(|r| r.singular);
        self.reduced = Some(Box::new(Reduced {
            compiled,
            state,
            ws,
            loads: Loads::zero(n),
            singular,
        }));
        self.show_reduced_poses();
    }

    /// The scene part of link `i`: the root is the torso; in limb k, the last link (no child in
    /// the limb) is its distal part (`Tip(k − 1)`, what a click damages), the others `Limb(k − 1)`.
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
            Part::Limb(k)
        } else {
            Part::Tip(k)
        }
    }

    /// The rapier body of `part` (the first link that is that part).
    pub fn part_handle(&self, part: Part) -> Option<RigidBodyHandle> {
        (0..self.bodies.len())
            .find(|&i| self.part_of(i) == part)
            .map(|i| self.bodies[i])
    }

    /// Spec link `i` on the reduced engine: the engine and the link's index in its model (None
    /// where rapier moves the body, or the link is off the robot).
    fn engine_link(&self, i: usize) -> Option<(&Reduced, usize)> {
        let r = self.reduced.as_deref()?;
        Some((r, r.compiled.link_of.get(i).copied().flatten()?))
    }

    /// The first link that is `part`.
    fn part_link(&self, part: Part) -> Option<usize> {
        (0..self.bodies.len()).find(|&i| self.part_of(i) == part)
    }

    /// Pose of link `i`'s frame (origin, rotation).
    fn link_pose(&self, i: usize) -> (Vec3, Quat) {
        match self.engine_link(i) {
            Some((r, at)) => {
                let p = r.ws.poses();
                (f32v(p.origin_m[at]), f32q(p.rot[at]))
            }
            None => {
                let b = &self.physics.bodies[self.bodies[i]];
                (b.translation(), *b.rotation())
            }
        }
    }

    /// Pose of `part`'s first link (origin, rotation), if the robot has it.
    pub fn part_pose(&self, part: Part) -> Option<(Vec3, Quat)> {
        Some(self.link_pose(self.part_link(part)?))
    }

    /// Velocity (m/s) of world point `point_m` moving with `part`'s first link.
    pub fn velocity_at(&self, part: Part, point_m: Vec3) -> Option<Vec3> {
        let i = self.part_link(part)?;
        match self.engine_link(i) {
            Some((r, at)) => {
                let p = r.ws.poses();
                let x = glam::DVec3::new(point_m.x as f64, point_m.y as f64, point_m.z as f64);
                let v = p.com_vel_m_s[at] + p.angvel_rad_s[at].cross(x - p.com_m[at]);
                Some(f32v(v))
            }
            None => Some(self.physics.bodies[self.bodies[i]].velocity_at_point(point_m)),
        }
    }

    /// Adds force `force_n` (N) at world point `point_m` on `part`'s first link to the loads of
    /// the next step (after [`Articulated::apply_muscle_loads`] has set the step's own).
    pub fn add_force_at(&mut self, part: Part, force_n: Vec3, point_m: Vec3) {
        let Some(i) = self.part_link(part) else {
            return;
        };
        if let Some(r) = self.reduced.as_deref_mut() {
            let Some(at) = r.compiled.link_of[i] else {
                return;
            };
            let d = |v: Vec3| glam::DVec3::new(v.x as f64, v.y as f64, v.z as f64);
            let (f, x) = (d(force_n), d(point_m));
            r.loads.force_n[at] += f;
            r.loads.torque_nm[at] += (x - r.ws.poses().com_m[at]).cross(f);
            return;
        }
        if let Some(f) = self.fluid.as_deref_mut() {
            f.held.push((self.bodies[i], force_n, point_m));
            return;
        }
        self.physics.bodies[self.bodies[i]].add_force_at_point(force_n, point_m, true);
    }

    /// Centre of mass (x, y) and its velocity in the horizontal plane.
    pub fn com(&self) -> ([f64; 2], [f64; 2]) {
        if let Some(r) = &self.reduced {
            let p = r.ws.poses();
            let (mut m, mut c, mut v) = (0.0, glam::DVec3::ZERO, glam::DVec3::ZERO);
            for (i, l) in r.compiled.model.links.iter().enumerate() {
                m += l.mass_kg;
                c += p.com_m[i] * l.mass_kg;
                v += p.com_vel_m_s[i] * l.mass_kg;
            }
            if m <= 0.0 {
                return ([p.origin_m[0].x, p.origin_m[0].y], [0.0, 0.0]);
            }
            return ([c.x / m, c.y / m], [v.x / m, v.y / m]);
        }
        super::horizontal_com(
            &self.physics.bodies,
            self.bodies
                .iter()
                .zip(&self.present)
                .filter(|(_, &on)| on)
                .map(|(&b, _)| b),
        )
    }

    /// Heading: yaw of the root's x axis (rad).
    pub fn heading_rad(&self) -> f64 {
        let x = self.link_pose(0).1 * Vec3::X;
        libm::atan2f(x.y, x.x) as f64
    }

    /// Height of the root link's origin above the floor (m).
    pub fn root_height_m(&self) -> f64 {
        self.link_pose(0).0.z as f64
    }

    /// z component of the root's up axis (1 upright, < 0 overturned).
    pub fn uprightness(&self) -> f64 {
        (self.link_pose(0).1 * Vec3::Z).z as f64
    }

    /// Per link, whether it carries a damage switch that is in place (shortened, or its
    /// joint's muscles off): the view draws it greyed.
    pub fn links_damaged(&self) -> Vec<bool> {
        let mut damaged = vec![false; self.spec.links.len()];
        for (h, d) in self.spec.damages.iter().enumerate() {
            let link = match d {
                DamageSpec::ScaleLink { link, .. } | DamageSpec::DisableJoint { link, .. } => link,
                DamageSpec::RemoveLimb { .. } => continue,
            };
            if let Some(i) = self.spec.link_index(link).filter(|_| self.handle_active(h)) {
                damaged[i] = true;
            }
        }
        damaged
    }

    /// Body poses and shapes for a renderer; a damaged link ([`Self::links_damaged`]) in its
    /// colour mixed 70 % toward grey, so a switch in place shows in 3D.
    pub fn scene_bodies(&self, out: &mut Vec<SceneBody>) {
        let damaged = self.links_damaged();
        for (i, l) in self.spec.links.iter().enumerate() {
            if !self.present[i] {
                continue;
            }
            let pose = self.link_pose(i);
            let mesh = &self.mesh_of[i];
            for (k, s) in l.shapes().enumerate() {
                let (shape, centre, rotation) = placed(s, self.scale[i]).scene(mesh[k]);
                let mut b = SceneBody::from_pose(pose, self.part_of(i), shape, centre);
                b.rotation = (pose.1 * rotation).to_array();
                if damaged[i] {
                    b.colour = crate::sim::scene::damaged_colour(b.colour);
                }
                out.push(b);
            }
        }
    }

    /// Link `i`'s pose and velocities ([`super::body_words`]): the engine's where it moves the
    /// link, else its rapier body's (a removed link's frozen one).
    fn link_words(&self, i: usize) -> [f32; 13] {
        match self.engine_link(i) {
            Some((r, at)) => {
                let p = r.ws.poses();
                super::pose_words(
                    f32v(p.origin_m[at]),
                    f32q(p.rot[at]),
                    f32v(p.com_vel_m_s[at]),
                    f32v(p.angvel_rad_s[at]),
                )
            }
            None => super::body_words(&self.physics.bodies[self.bodies[i]]),
        }
    }

    /// Every link's pose and velocity in file order, as f32s.
    pub fn state_words(&self, out: &mut Vec<f32>) {
        for i in 0..self.bodies.len() {
            out.extend_from_slice(&self.link_words(i));
        }
    }

    /// The first body variable that is not finite: (link name, variable, value); a singular
    /// mass matrix of the reduced engine is reported on the root.
    pub fn first_non_finite(&self) -> Option<(String, &'static str, f64)> {
        if let Some(r) = &self.reduced {
            if r.singular {
                return Some((self.spec.links[0].name.clone(), "mass matrix", f64::NAN));
            }
            // The poses come from the engine's state: where every coordinate is finite in f32
            // (the words' precision), so are they (the scan below names what is not).
            // The sum of their magnitudes is finite in f32 when every one is (a NaN or a value
            // beyond f32 makes it infinite or NaN; a sum that overflows alone only costs the
            // scan, which then finds nothing).
            let s = &r.state;
            let abs = |v: glam::DVec3| v.abs().element_sum();
            let mut sum = abs(s.base_m) + abs(s.base_vel_m_s) + abs(s.base_angvel_rad_s);
            sum += s.base_rot.x.abs() + s.base_rot.y.abs() + s.base_rot.z.abs();
            sum += s.base_rot.w.abs();
            for (th, om) in s.theta_rad.iter().zip(&s.theta_dot_rad_s) {
                sum += th.abs() + om.abs();
            }
            if (sum as f32).is_finite() {
                return None;
            }
        }
        (0..self.bodies.len()).find_map(|i| {
            super::first_non_finite_in(&self.link_words(i))
                .map(|(var, v)| (self.spec.links[i].name.clone(), var, v))
        })
    }

    /// Link `i`'s length as a fraction of the file's (1 unless a damage scaled it).
    pub fn link_fraction(&self, i: usize) -> f64 {
        self.scale.get(i).copied().unwrap_or(1.0)
    }

    /// Whether link `i` is on the robot (not removed with its limb).
    pub fn link_present(&self, i: usize) -> bool {
        self.present.get(i).copied().unwrap_or(false)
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
        self.show_reduced_poses();
        self.active[i] = on;
        match &d {
            DamageSpec::ScaleLink { link, fraction, .. } => {
                if let Some(at) = self.spec.link_index(link) {
                    self.set_link_fraction(at, if on { *fraction } else { 1.0 });
                }
                self.active[i] = on;
                return;
            }
            DamageSpec::RemoveLimb { .. } => self.update_presence(),
            DamageSpec::DisableJoint { link, .. } => {
                if let Some(k) = self
                    .spec
                    .link_index(link)
                    .and_then(|at| self.units.iter().position(|u| u.link == at))
                {
                    self.set_unit_muscles(k, !on);
                }
                self.active[i] = on;
                return;
            }
        }
        if self.reduced.is_some() {
            self.recompile();
        }
    }

    /// Sets link `at`'s length and mass to `fraction` of the file's (1: intact), in rapier's
    /// shapes and masses and in the reduced engine's model (recompiled, the motion carried), and
    /// marks the `scale_link` handles on it in place while the link is shorter than the file's.
    pub fn set_link_fraction(&mut self, at: usize, fraction: f64) {
        self.show_reduced_poses();
        if at >= self.spec.links.len() {
            return;
        }
        for (h, d) in self.spec.damages.iter().enumerate() {
            if let DamageSpec::ScaleLink { link, .. } = d {
                if self.spec.link_index(link) == Some(at) {
                    self.active[h] = fraction < 1.0;
                }
            }
        }
        self.scale[at] = fraction;
        let friction = match self.spec.environment {
            Environment::Ground { friction, .. } => friction,
            Environment::Fluid { .. } => 0.0,
        };
        for c in std::mem::take(&mut self.colliders[at]) {
            self.physics.remove_collider(c);
        }
        let body = self.bodies[at];
        if let Some(m) = link_mass_properties(&self.spec, at, fraction) {
            self.physics.bodies[body].set_additional_mass_properties(m, true);
        }
        self.colliders[at] = colliders(&self.spec, at, fraction, friction as f32)
            .into_iter()
            .map(|c| {
                self.physics
                    .colliders
                    .insert_with_parent(c, body, &mut self.physics.bodies)
            })
            .collect();
        // The mass the COM and the push read, now (rapier would recompute it only when it
        // steps, which the one engine's bodies never do).
        let (bodies, cols) = (&mut self.physics.bodies, &self.physics.colliders);
        bodies[body].recompute_mass_properties_from_colliders(cols);
        self.remesh(at);
        if self.fluid.is_some() {
            let strips = self.link_strips(at);
            if let Some(f) = self.fluid.as_deref_mut() {
                f.strips[at] = strips;
            }
        }
        if !self.present[at] {
            self.update_presence();
        }
        if self.reduced.is_some() {
            self.recompile();
        }
    }

    /// Switches unit `k`'s muscles on or off (a flag of the state: the model stays), and marks
    /// the `disable_joint` handles on its link in place while they are off.
    pub fn set_unit_muscles(&mut self, k: usize, on: bool) {
        let Some(link) = self.units.get(k).map(|u| u.link) else {
            return;
        };
        self.muscles_on[k] = on;
        for (h, d) in self.spec.damages.iter().enumerate() {
            if let DamageSpec::DisableJoint { link: l, .. } = d {
                if self.spec.link_index(l) == Some(link) {
                    self.active[h] = !on;
                }
            }
        }
    }

    /// Which links are on the robot after the `remove_limb` handles in place: a link is absent
    /// when any active handle's subtree holds it (so nested removals compose in any order).
    /// Links coming back are put at rest on their parent (joints at the middle of their range,
    /// moving with the parent), parents first; absent links' bodies and colliders are disabled
    /// in rapier (no collisions, no integration) and their joints to their parents switched off.
    fn update_presence(&mut self) {
        self.show_reduced_poses();
        let n = self.spec.links.len();
        let mut want = vec![true; n];
        for (h, d) in self.spec.damages.iter().enumerate() {
            if let (true, DamageSpec::RemoveLimb { link, .. }) = (self.active[h], d) {
                if let Some(at) = self.spec.link_index(link) {
                    for i in carried(&self.spec, at) {
                        want[i] = false;
                    }
                }
            }
        }
        if want.iter().any(|&w| !w) || self.present.iter().any(|&p| !p) {
            let rest = rest_poses(&self.spec);
            let parent_of = parents(&self.spec);
            // File order lists parents first: a returning link's parent is already placed.
            for i in 0..n {
                let Some(parent) = parent_of[i] else { continue };
                if !want[i] || self.present[i] {
                    continue;
                }
                let pb = &self.physics.bodies[self.bodies[parent]];
                let (pt, pr) = (pb.translation(), *pb.rotation());
                let (pv, pw, pc) = (pb.linvel(), pb.angvel(), pb.center_of_mass());
                let ((rt, rr), (t, r)) = (rest[parent], rest[i]);
                let wt = pt + pr * (rr.inverse() * (t - rt));
                let b = &mut self.physics.bodies[self.bodies[i]];
                b.set_position(Pose::from_parts(wt, pr * (rr.inverse() * r)), true);
                b.set_linvel(pv + pw.cross(wt - pc), true);
                b.set_angvel(pw, true);
            }
        }
        for (i, &on) in want.iter().enumerate() {
            self.physics.bodies[self.bodies[i]].set_enabled(on);
            for &c in &self.colliders[i] {
                if let Some(c) = self.physics.colliders.get_mut(c) {
                    c.set_enabled(on);
                }
            }
            if let Some(j) =
                self.joints[i].and_then(|h| self.physics.impulse_joints.get_mut(h, true))
            {
                j.data.set_enabled(on);
            }
        }
        self.present = want;
    }

    /// The damage state as numbers for the digest: handles in place, link fractions, muscles on,
    /// links present.
    pub fn damage_words(&self) -> (Vec<u8>, Vec<f64>) {
        let flags = self
            .active
            .iter()
            .chain(self.muscles_on.iter())
            // Which links are on: only robots that can lose a limb carry it (the others' digests
            // stay as they were before limbs could be removed).
            .chain(self.present.iter().filter(|_| self.removable))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A non-finite coordinate of the one engine's state is found (and named on its link), and
    /// a finite state reports nothing: the quick check of the state stands for the scan of the
    /// shown poses.
    #[test]
    fn a_non_finite_engine_coordinate_is_reported() {
        let spec = crate::sim::model::paper_robot("swimmer").expect("the paper's swimmer");
        let mut a = Articulated::new(&spec);
        a.step_physics();
        assert_eq!(a.first_non_finite(), None);
        for poison in [f64::NAN, 1e40] {
            let mut b = Articulated::new(&spec);
            if let Some(r) = b.reduced.as_deref_mut() {
                r.state.theta_dot_rad_s[1] = poison;
                r.ws.sync(&r.compiled.model, &r.state);
            }
            b.show_reduced_poses();
            let found = b.first_non_finite();
            assert!(found.is_some(), "{poison}: not reported");
            let (link, _, _) = found.expect("reported");
            assert!(spec.link_index(&link).is_some(), "{link}");
        }
    }
}
