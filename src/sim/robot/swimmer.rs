//! The 4-fin swimmer of Table 2 in rapier3d: a cube torso, four arms hinged to its side faces
//! about the plane normal (z), and at each arm tip a fin on a passive hinge modelled as a damped
//! torsional spring. All bodies are locked to the x–y plane (no z translation, no x/y rotation);
//! there is no gravity and there are no colliders: the bodies never touch, and the fluid is
//! [`crate::sim::hydro`].
//!
//! Body frames: the torso's origin is its centre; an arm's and a fin's origin is the hinge at their
//! root, with local +x pointing outward, so a fin can be shortened by changing only its mass
//! properties and its wetted strips. Arm k (1–4) points along yaw (k − 1)·π/2. Joint angle θ is
//! the arm's yaw minus the torso's, fin angle φ the fin's yaw minus the arm's, both about +z: the
//! same rotational sense, so that s_l = +φ gives full antagonistic strokes (FINDINGS trap 1).

use std::f32::consts::FRAC_PI_2;

use glam::{Quat, Vec3};
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use super::kin::Kin;
use super::planar::{
    self, LeverMemo, PlanarBodies, PlanarFrame, PlanarJoints, PlanarLoads, PlanarState,
};
use crate::sim::hydro::{self, HydroParams, Strips};
use crate::sim::muscle::MuscleParams;
use crate::sim::scene::{Load, LoadKind, Part, SceneBody, Shape};

/// How the ±0.25π joint range is enforced ([choice], FINDINGS trap 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointLimitMode {
    /// rapier joint limits: a hard stop.
    Hard,
    /// A stiff spring and damper act beyond the range.
    Soft,
    /// No limit: the muscle alone bounds the swing.
    None,
}

/// How rapier represents the swimmer's hinges ([choice], measured in the README's convergence
/// table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointModel {
    /// Impulse joints: every body has 6 coordinates and the hinge is a constraint solved
    /// iteratively (its error shrinks with `solver_iterations`).
    Impulse,
    /// Multibody (reduced-coordinate) joints: the tree of hinges has exactly one coordinate per
    /// hinge, so the hinge itself has no constraint error.
    Multibody,
}

/// Which dynamics move the swimmer's bodies ([`SwimmerParams::engine`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SwimmerEngine {
    /// Exact planar dynamics in reduced coordinates ([`super::planar`]): no hinge error, fin
    /// spring and damper implicit; the rapier bodies only mirror its poses.
    Reduced,
    /// rapier's impulse or multibody solver (`solver_iterations`, `joint_model`, … apply).
    Rapier,
}

/// How the fin hinge's linear spring and damper are applied ([`SwimmerParams::fin_spring_model`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FinSpringModel {
    /// rapier's force-based joint motor (implicit).
    Motor,
    /// Explicit torques −kφ − cφ̇, recomputed at every physics sub-step.
    Explicit,
}

/// Geometry, masses, passive dynamics and solver settings of the swimmer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SwimmerParams {
    /// Torso cube edge (m). Table 2: 0.2.
    pub torso_size_m: f64,
    /// Torso mass (kg). Table 2: 1.6.
    pub torso_mass_kg: f64,
    /// Arm length, root to tip (m). Table 2: 0.15.
    pub arm_length_m: f64,
    /// Arm cross-section edge (m). Table 2: 0.075.
    pub arm_width_m: f64,
    /// Arm mass (kg). Table 2: 0.34.
    pub arm_mass_kg: f64,
    /// Fin length, radial (m). Table 2: 0.2.
    pub fin_length_m: f64,
    /// Fin depth, along the plane normal (m). Table 2: 0.2.
    pub fin_depth_m: f64,
    /// Fin thickness (m). [choice] 0.01 (not given).
    pub fin_thickness_m: f64,
    /// Fin mass (kg). Table 2: 0.375.
    pub fin_mass_kg: f64,
    /// Joint range ±this (rad). Table 2: 0.25π.
    pub joint_limit_rad: f64,
    /// How the joint range is enforced. [choice]
    pub joint_limit_mode: JointLimitMode,
    /// Soft-limit spring beyond the range (Nm/rad).
    pub soft_limit_stiffness_nm_per_rad: f64,
    /// Soft-limit damper beyond the range (Nms/rad).
    pub soft_limit_damping_nms: f64,
    /// Fin hinge spring, linear part (Nm/rad). Table 2: 0.1.
    pub fin_stiffness_nm_per_rad: f64,
    /// Fin hinge spring, cubic part (Nm/rad³). [choice] The paper says "nonlinear"; 1.0, the
    /// reading whose intact-fin SAM gain is the paper's A ≈ 2 (EXPERIMENTS.md, issue 12 Stage 2).
    pub fin_cubic_nm_per_rad3: f64,
    /// Fin hinge damping (Nms/rad). Table 2: 0.045.
    pub fin_damping_nms: f64,
    /// Which dynamics step the bodies. [choice] `reduced`, chosen by the closed-loop convergence
    /// criterion of the README ("Converged physics"); the keys from `solver_iterations` to
    /// `joint_model` apply to `rapier` only.
    pub engine: SwimmerEngine,
    /// rapier solver iterations (substeps of its TGS-soft solver). [choice] Chosen by the
    /// closed-loop convergence criterion of the README ("Converged physics").
    pub solver_iterations: usize,
    /// rapier PGS iterations inside each solver iteration (rapier default 1).
    pub pgs_iterations: usize,
    /// rapier stabilisation iterations inside each solver iteration (rapier default 1).
    pub stabilization_iterations: usize,
    /// Warm-start joint impulses from the previous step (rapier default off).
    pub warmstart_joints: bool,
    /// Natural frequency of the joints' constraint regularisation (Hz; rapier default 1e6, i.e.
    /// as stiff as the solver allows). Lower values make the hinges soft.
    pub joint_natural_frequency_hz: f64,
    /// Impulse or multibody hinges.
    pub joint_model: JointModel,
    /// How the fin's linear spring and damper act: through the wrist joint's motor (implicit in
    /// rapier, stable for any fin) or as explicit torques (a check of the motor; needs
    /// sub-steps for a shortened fin, whose damper is stiff).
    pub fin_spring_model: FinSpringModel,
    /// Physics steps of dt/n per control step of dt, loads held (n = 1: one step); the paper's dt
    /// is kept for the controller. [choice] 1 under `reduced`, which meets the closed-loop
    /// convergence criterion at 1 (README, "Converged physics"). Under `rapier`, 1 solver
    /// iteration × 4 sub-steps is the same scheme as 4 solver iterations (agreeing to 4–5 digits)
    /// but keeps native and wasm bit-identical, which rapier's own sub-stepping did not.
    pub physics_substeps: usize,
    /// Muscle constants.
    pub muscle: MuscleParams,
    /// Fluid.
    pub hydro: HydroParams,
}

impl Default for SwimmerParams {
    fn default() -> Self {
        Self {
            torso_size_m: 0.2,
            torso_mass_kg: 1.6,
            arm_length_m: 0.15,
            arm_width_m: 0.075,
            arm_mass_kg: 0.34,
            fin_length_m: 0.2,
            fin_depth_m: 0.2,
            fin_thickness_m: 0.01,
            fin_mass_kg: 0.375,
            joint_limit_rad: 0.25 * std::f64::consts::PI,
            joint_limit_mode: JointLimitMode::Hard,
            soft_limit_stiffness_nm_per_rad: 20.0,
            soft_limit_damping_nms: 0.3,
            fin_stiffness_nm_per_rad: 0.1,
            fin_cubic_nm_per_rad3: 1.0,
            fin_damping_nms: 0.045,
            engine: SwimmerEngine::Reduced,
            solver_iterations: 1,
            pgs_iterations: 1,
            stabilization_iterations: 1,
            warmstart_joints: false,
            joint_natural_frequency_hz: 1.0e6,
            joint_model: JointModel::Impulse,
            physics_substeps: 1,
            fin_spring_model: FinSpringModel::Motor,
            muscle: MuscleParams::swimmer(),
            hydro: HydroParams::default(),
        }
    }
}

/// Number of arms (motor units).
pub const N_ARMS: usize = 4;

/// Joint and fin angles of one arm, read once per step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ArmState {
    /// Joint angle θ (rad).
    pub theta_rad: f64,
    /// Joint rate θ̇ (rad/s).
    pub theta_dot_rad_s: f64,
    /// Fin bending angle φ (rad).
    pub phi_rad: f64,
    /// Fin bending rate φ̇ (rad/s).
    pub phi_dot_rad_s: f64,
}

#[derive(Debug, Clone)]
struct Arm {
    arm: RigidBodyHandle,
    fin: RigidBodyHandle,
    arm_strips: Strips,
    fin_strips: Strips,
}

/// Slots of [`Swimmer::kin`]: the torso, then arm k's arm and fin.
const TORSO_SLOT: usize = 0;
const fn arm_slot(k: usize) -> usize {
    1 + 2 * k
}
const fn fin_slot(k: usize) -> usize {
    2 + 2 * k
}
const N_SLOTS: usize = 1 + 2 * N_ARMS;

/// The swimmer: its rapier world, body handles and damage state.
pub struct Swimmer {
    params: SwimmerParams,
    /// The rapier world (gravity zero). Under the reduced engine its bodies hold the poses of the
    /// last damage, not of every step.
    pub(crate) physics: PhysicsWorld,
    torso: RigidBodyHandle,
    torso_strips: Strips,
    arms: Box<[Option<Arm>; N_ARMS]>,
    fin_fraction: [f64; N_ARMS],
    /// The reduced-coordinate state (the truth under [`SwimmerEngine::Reduced`]; unused under
    /// rapier).
    planar: PlanarState,
    /// The reduced engine's lever arms at the last coordinates read (a cache, not state).
    lever_memo: Box<LeverMemo>,
    /// Under the reduced engine, every body's pose, velocities and loads ([`Kin`]), by slot.
    mirror: Box<[Kin; N_SLOTS]>,
    /// Whether `mirror` has moved on since the rapier bodies were last written.
    rapier_stale: bool,
    /// Under the reduced engine, [`Swimmer::com`] of the mirror as last written (the step reads
    /// it twice, before and after the physics).
    com_cache: ([f64; 2], [f64; 2]),
}

fn yaw(q: Quat) -> f32 {
    2.0 * libm::atan2f(q.z, q.w)
}

fn wrap(a: f32) -> f32 {
    let mut a = a;
    while a > std::f32::consts::PI {
        a -= std::f32::consts::TAU;
    }
    while a <= -std::f32::consts::PI {
        a += std::f32::consts::TAU;
    }
    a
}

fn planar() -> LockedAxes {
    LockedAxes::TRANSLATION_LOCKED_Z | LockedAxes::ROTATION_LOCKED_X | LockedAxes::ROTATION_LOCKED_Y
}

/// Mass properties of a box along local x from `x0` to `x1`.
fn box_mprops(mass: f64, x0: f64, x1: f64, ly: f64, lz: f64) -> MassProperties {
    let lx = x1 - x0;
    let m = mass as f32;
    let (lx, ly, lz) = (lx as f32, ly as f32, lz as f32);
    let inertia = Vec3::new(
        m * (ly * ly + lz * lz),
        m * (lx * lx + lz * lz),
        m * (lx * lx + ly * ly),
    ) / 12.0;
    MassProperties::new(Vec3::new(0.5 * (x0 + x1) as f32, 0.0, 0.0), m, inertia)
}

impl Swimmer {
    /// Builds the swimmer at the origin, at rest, with all joints at zero.
    pub fn new(params: &SwimmerParams) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vec3::ZERO;
        let ip = &mut physics.integration_parameters;
        ip.dt = (crate::sim::DT_S / params.physics_substeps.max(1) as f64) as f32;
        ip.num_solver_iterations = params.solver_iterations.max(1);
        ip.num_internal_pgs_iterations = params.pgs_iterations.max(1);
        ip.num_internal_stabilization_iterations = params.stabilization_iterations.max(1);
        ip.warmstart_joints = params.warmstart_joints;
        // No colliders, so no continuous collision detection is needed.
        physics.integration_parameters.max_ccd_substeps = 0;
        let h = 0.5 * params.torso_size_m;
        let torso = physics.insert_body(
            RigidBodyBuilder::dynamic()
                .locked_axes(planar())
                .can_sleep(false)
                .additional_mass_properties({
                    let mut mp = box_mprops(
                        params.torso_mass_kg,
                        -h,
                        h,
                        params.torso_size_m,
                        params.torso_size_m,
                    );
                    mp.local_com = Vec3::ZERO;
                    mp
                }),
        );
        let torso_strips = hydro::box_strips(
            -h as f32,
            h as f32,
            h as f32,
            h as f32,
            0b1111,
            &params.hydro,
        );
        let mut s = Self {
            params: params.clone(),
            physics,
            torso,
            torso_strips,
            arms: Box::new([None, None, None, None]),
            fin_fraction: [1.0; N_ARMS],
            planar: PlanarState::default(),
            lever_memo: Box::default(),
            mirror: Box::new([Kin::REST; N_SLOTS]),
            rapier_stale: false,
            com_cache: ([0.0; 2], [0.0; 2]),
        };
        for k in 0..N_ARMS {
            s.attach_arm(k);
        }
        s.mirror_planar(true);
        s
    }

    fn reduced(&self) -> bool {
        self.params.engine == SwimmerEngine::Reduced
    }

    /// Masses and lengths for the reduced dynamics, from the parameters and the damage state.
    fn planar_bodies(&self) -> PlanarBodies {
        let p = &self.params;
        let box_izz = |m: f64, lx: f64, ly: f64| m * (lx * lx + ly * ly) / 12.0;
        let fin_length_m = self.fin_fraction.map(|f| p.fin_length_m * f);
        let fin_mass_kg = self.fin_fraction.map(|f| p.fin_mass_kg * f);
        PlanarBodies {
            shoulder_offset_m: 0.5 * p.torso_size_m,
            torso_mass_kg: p.torso_mass_kg,
            torso_inertia_kg_m2: box_izz(p.torso_mass_kg, p.torso_size_m, p.torso_size_m),
            arm_length_m: p.arm_length_m,
            arm_mass_kg: p.arm_mass_kg,
            arm_inertia_kg_m2: box_izz(p.arm_mass_kg, p.arm_length_m, p.arm_width_m),
            fin_length_m,
            fin_mass_kg,
            fin_inertia_kg_m2: std::array::from_fn(|k| {
                box_izz(fin_mass_kg[k], fin_length_m[k], p.fin_thickness_m)
            }),
            present: std::array::from_fn(|k| self.arms[k].is_some()),
        }
    }

    /// The reduced state's poses and velocities as f32 body frames, written as rapier's setters
    /// would write them: [`Kin`] per slot, in f32 as rapier holds them (fluid, scene and digest
    /// read these). `mass_changed` (construction, damage) writes them into the rapier bodies as
    /// well, refreshes those bodies' mass properties and reads everything back, so the mirror
    /// starts from rapier's own values; every step after that updates only the mirror, with
    /// rapier's arithmetic (`set_position` skips a pose equal to the old one and otherwise moves
    /// the centre of mass, `pose * local_com`; the velocity setters skip equal values), so the
    /// bits are those rapier would hold, without rapier's refresh of the world inertia, which
    /// nothing under this engine reads.
    fn mirror_planar(&mut self, mass_changed: bool) {
        if !self.reduced() {
            return;
        }
        let poses = planar::poses(&self.planar_bodies(), &self.planar, &mut self.lever_memo);
        let frame = |f: &PlanarFrame| {
            let half = 0.5 * f.yaw_rad;
            // `sincos`: the bits of `sin` and `cos` with one argument reduction (planar.rs test).
            let (sin, cos) = libm::sincos(half);
            let rot = Quat::from_xyzw(0.0, 0.0, sin as f32, cos as f32);
            let origin = Vec3::new(f.origin_m[0] as f32, f.origin_m[1] as f32, 0.0);
            let v = f.com_velocity_m_s;
            (
                Pose::from_parts(origin, rot),
                Vec3::new(v[0] as f32, v[1] as f32, 0.0),
                Vec3::new(0.0, 0.0, f.yaw_rate_rad_s as f32),
            )
        };
        let mut frames = [(TORSO_SLOT, frame(&poses.torso)); N_SLOTS];
        let mut n = 1;
        for (k, a) in self.arms.iter().enumerate() {
            if a.is_some() {
                frames[n] = (arm_slot(k), frame(&poses.arms[k]));
                frames[n + 1] = (fin_slot(k), frame(&poses.fins[k]));
                n += 2;
            }
        }
        if mass_changed {
            let colliders = &self.physics.colliders;
            for &(slot, (pose, linvel, angvel)) in &frames[..n] {
                let Some(h) = self.slot_handle(slot) else {
                    continue;
                };
                let b = &mut self.physics.bodies[h];
                b.set_position(pose, false);
                b.recompute_mass_properties_from_colliders(colliders);
                b.set_linvel(linvel, false);
                b.set_angvel(angvel, false);
                self.mirror[slot].reread(b);
            }
            self.rapier_stale = false;
            self.com_cache = self.mass_weighted_com();
            return;
        }
        for &(slot, (pose, linvel, angvel)) in &frames[..n] {
            self.mirror[slot].set_frame(pose, linvel, angvel);
        }
        self.rapier_stale = true;
        self.com_cache = self.mass_weighted_com();
    }

    /// Writes the mirror's poses and velocities into the rapier bodies (under the reduced engine,
    /// before damage changes those bodies).
    fn sync_rapier(&mut self) {
        if !self.rapier_stale {
            return;
        }
        for slot in 0..N_SLOTS {
            let Some(h) = self.slot_handle(slot) else {
                continue;
            };
            self.mirror[slot].write_into(&mut self.physics.bodies[h]);
        }
        self.rapier_stale = false;
    }

    /// The rapier body in `slot`, if that arm is attached.
    fn slot_handle(&self, slot: usize) -> Option<RigidBodyHandle> {
        if slot == TORSO_SLOT {
            return Some(self.torso);
        }
        let a = self.arms.get((slot - 1) / 2)?.as_ref()?;
        Some(if slot % 2 == 1 { a.arm } else { a.fin })
    }

    /// The body in `slot` as the step reads it (the mirror under the reduced engine; copied from
    /// rapier otherwise). A detached arm's slot reads as at rest.
    fn kin(&self, slot: usize) -> std::borrow::Cow<'_, Kin> {
        if self.reduced() {
            return std::borrow::Cow::Borrowed(&self.mirror[slot]);
        }
        std::borrow::Cow::Owned(
            self.slot_handle(slot)
                .map_or(Kin::REST, |h| Kin::of(&self.physics.bodies[h])),
        )
    }

    /// The loads queued on the mirror's bodies, per body, as (F_x, F_y, τ_z) at the centre of mass.
    fn planar_loads(&self) -> PlanarLoads {
        let read = |slot: usize| {
            let m = &self.mirror[slot];
            [m.force.x as f64, m.force.y as f64, m.torque.z as f64]
        };
        let mut loads = PlanarLoads {
            torso: read(TORSO_SLOT),
            ..PlanarLoads::default()
        };
        for (k, a) in self.arms.iter().enumerate() {
            if a.is_some() {
                loads.arms[k] = read(arm_slot(k));
                loads.fins[k] = read(fin_slot(k));
            }
        }
        loads
    }

    /// One control step of the reduced dynamics: `physics_substeps` steps of dt/n, loads held.
    fn step_planar(&mut self) {
        let p = &self.params;
        let n = p.physics_substeps.max(1);
        let h_s = crate::sim::DT_S / n as f64;
        let explicit = p.fin_spring_model == FinSpringModel::Explicit;
        let joints = PlanarJoints {
            fin_stiffness_nm_per_rad: if explicit {
                0.0
            } else {
                p.fin_stiffness_nm_per_rad
            },
            fin_damping_nms: if explicit { 0.0 } else { p.fin_damping_nms },
            joint_limit_rad: (p.joint_limit_mode == JointLimitMode::Hard)
                .then_some(p.joint_limit_rad),
        };
        let (k_fin, c_fin) = (p.fin_stiffness_nm_per_rad, p.fin_damping_nms);
        let bodies = self.planar_bodies();
        let held = self.planar_loads();
        for _ in 0..n {
            let mut loads = held;
            if explicit {
                for k in 0..N_ARMS {
                    let (ip, s) = (planar::phi_index(k), &self.planar);
                    let t = -k_fin * s.q[ip] - c_fin * s.v[ip];
                    loads.fins[k][2] += t;
                    loads.arms[k][2] -= t;
                }
            }
            if planar::step(
                &bodies,
                &joints,
                &loads,
                &mut self.planar,
                h_s,
                &mut self.lever_memo,
            )
            .is_err()
            {
                // A singular mass matrix cannot happen for positive masses; if it does, the
                // world's finiteness check reports the bodies.
                self.planar.q = [f64::NAN; planar::N_DOF];
                break;
            }
        }
        self.mirror_planar(false);
    }

    /// The rapier body of `part` (a removed arm has none).
    pub fn part_handle(&self, part: Part) -> Option<RigidBodyHandle> {
        match part {
            Part::Torso => Some(self.torso),
            Part::Limb(k) => self.arms.get(k as usize)?.as_ref().map(|a| a.arm),
            Part::Tip(k) => self.arms.get(k as usize)?.as_ref().map(|a| a.fin),
        }
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &SwimmerParams {
        &self.params
    }

    fn fin_strips(&self, fraction: f64) -> Strips {
        let p = &self.params;
        hydro::box_strips(
            0.0,
            (p.fin_length_m * fraction) as f32,
            0.5 * p.fin_thickness_m as f32,
            0.5 * p.fin_depth_m as f32,
            0b1110,
            &p.hydro,
        )
    }

    fn fin_mprops(&self, fraction: f64) -> MassProperties {
        let p = &self.params;
        box_mprops(
            p.fin_mass_kg * fraction,
            0.0,
            p.fin_length_m * fraction,
            p.fin_thickness_m,
            p.fin_depth_m,
        )
    }

    /// Creates arm `k` (0-based) and its fin, attached to the torso at joint angle 0.
    fn attach_arm(&mut self, k: usize) {
        let p = self.params.clone();
        let torso = &self.physics.bodies[self.torso];
        let torso_pos = torso.translation();
        let torso_rot = *torso.rotation();
        let torso_lin = torso.linvel();
        let torso_ang = torso.angvel();
        let psi = FRAC_PI_2 * k as f32;
        let local_rot = Quat::from_rotation_z(psi);
        let dir_local = local_rot * Vec3::X;
        let hinge_local = dir_local * (0.5 * p.torso_size_m as f32);
        let rot = torso_rot * local_rot;
        let hinge_world = torso_pos + torso_rot * hinge_local;
        let tip_world = hinge_world + rot * Vec3::X * p.arm_length_m as f32;
        let vel_at = |pt: Vec3| torso_lin + torso_ang.cross(pt - torso_pos);
        let arm = self.physics.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(hinge_world)
                .rotation(rot.to_scaled_axis())
                .linvel(vel_at(
                    hinge_world + rot * Vec3::X * (0.5 * p.arm_length_m as f32),
                ))
                .angvel(torso_ang)
                .can_sleep(false)
                .additional_mass_properties(box_mprops(
                    p.arm_mass_kg,
                    0.0,
                    p.arm_length_m,
                    p.arm_width_m,
                    p.arm_width_m,
                )),
        );
        let frac = self.fin_fraction[k];
        let fin = self.physics.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(tip_world)
                .rotation(rot.to_scaled_axis())
                .linvel(vel_at(
                    tip_world + rot * Vec3::X * (0.5 * (p.fin_length_m * frac) as f32),
                ))
                .angvel(torso_ang)
                .can_sleep(false)
                .additional_mass_properties(self.fin_mprops(frac)),
        );
        let mut shoulder = RevoluteJointBuilder::new(Vec3::Z)
            .local_anchor1(hinge_local)
            .local_anchor2(Vec3::ZERO);
        if p.joint_limit_mode == JointLimitMode::Hard {
            let l = p.joint_limit_rad as f32;
            shoulder = shoulder.limits([-l, l]);
        }
        let softness = SpringCoefficients::new(p.joint_natural_frequency_hz as f32, 1.0);
        let mut shoulder: GenericJoint = shoulder.softness(softness).build().into();
        shoulder.local_frame1.rotation = local_rot * shoulder.local_frame1.rotation;
        self.insert_joint(self.torso, arm, shoulder);
        // The fin's linear spring and damper are the wrist joint's motor, which rapier solves
        // implicitly: a shortened fin (inertia ÷ 1000) would make an explicit damper unstable.
        let mut wrist = RevoluteJointBuilder::new(Vec3::Z)
            .local_anchor1(Vec3::X * p.arm_length_m as f32)
            .local_anchor2(Vec3::ZERO)
            .softness(softness);
        if p.fin_spring_model == FinSpringModel::Motor {
            wrist = wrist.motor_model(MotorModel::ForceBased).motor_position(
                0.0,
                p.fin_stiffness_nm_per_rad as f32,
                p.fin_damping_nms as f32,
            );
        }
        self.insert_joint(arm, fin, wrist.build().into());
        let w = 0.5 * p.arm_width_m as f32;
        let arm_strips = hydro::box_strips(0.0, p.arm_length_m as f32, w, w, 0b1110, &p.hydro);
        let fin_strips = self.fin_strips(frac);
        self.arms[k] = Some(Arm {
            arm,
            fin,
            arm_strips,
            fin_strips,
        });
    }

    /// Adds a hinge between `parent` and `child` in the chosen joint model.
    fn insert_joint(
        &mut self,
        parent: RigidBodyHandle,
        child: RigidBodyHandle,
        joint: GenericJoint,
    ) {
        match self.params.joint_model {
            JointModel::Impulse => {
                self.physics
                    .impulse_joints
                    .insert(parent, child, joint, true);
            }
            JointModel::Multibody => {
                // The swimmer is a tree rooted at the torso, so every insertion succeeds.
                let handle = self
                    .physics
                    .multibody_joints
                    .insert(parent, child, joint, true);
                // rapier gives every free angular DOF of a multibody a default damping of
                // 0.1 Nms/rad; Table 2 has no such damper (the fin's 0.045 is the wrist motor's),
                // so it is removed.
                if let Some((mb, _)) = handle.and_then(|h| self.physics.multibody_joints.get_mut(h))
                {
                    mb.damping_mut().fill(0.0);
                }
            }
        }
    }

    /// Whether arm `k` (0-based) is attached.
    pub fn has_arm(&self, k: usize) -> bool {
        self.arms.get(k).is_some_and(|a| a.is_some())
    }

    /// Fin length of arm `k` as a fraction of the full length.
    pub fn fin_fraction(&self, k: usize) -> f64 {
        self.fin_fraction[k]
    }

    /// Removes arm `k` and its fin (damage), or re-attaches them at joint angle 0 (repair).
    pub fn set_arm_present(&mut self, k: usize, present: bool) {
        self.sync_rapier();
        match (present, self.arms[k].take()) {
            (false, Some(a)) => {
                self.physics.remove_body(a.fin);
                self.physics.remove_body(a.arm);
            }
            (true, None) => {
                self.attach_arm(k);
                for i in [planar::theta_index(k), planar::phi_index(k)] {
                    self.planar.q[i] = 0.0;
                    self.planar.v[i] = 0.0;
                }
            }
            (_, kept) => self.arms[k] = kept,
        }
        self.mirror_planar(true);
    }

    /// Sets the fin of arm `k` to `fraction` of its full length (0.1 = the paper's damaged fin).
    pub fn set_fin_fraction(&mut self, k: usize, fraction: f64) {
        self.sync_rapier();
        self.fin_fraction[k] = fraction;
        let mp = self.fin_mprops(fraction);
        let strips = self.fin_strips(fraction);
        if let Some(a) = self.arms[k].as_mut() {
            a.fin_strips = strips;
            self.physics.bodies[a.fin].set_additional_mass_properties(mp, true);
        }
        self.mirror_planar(true);
    }

    /// Joint and fin states of every arm (zero for a removed arm), each body's yaw read once.
    pub fn arm_states(&self) -> [ArmState; N_ARMS] {
        if self.reduced() {
            let (q, v) = (&self.planar.q, &self.planar.v);
            return std::array::from_fn(|k| {
                if self.arms[k].is_none() {
                    return ArmState::default();
                }
                let (it, ip) = (planar::theta_index(k), planar::phi_index(k));
                ArmState {
                    theta_rad: q[it],
                    theta_dot_rad_s: v[it],
                    phi_rad: q[ip],
                    phi_dot_rad_s: v[ip],
                }
            });
        }
        let bodies = &self.physics.bodies;
        let torso = &bodies[self.torso];
        let (yaw_t, w_t) = (yaw(*torso.rotation()), torso.angvel().z);
        let mut out = [ArmState::default(); N_ARMS];
        for (k, a) in self.arms.iter().enumerate() {
            let Some(a) = a else { continue };
            let (arm, fin) = (&bodies[a.arm], &bodies[a.fin]);
            let (yaw_a, w_a) = (yaw(*arm.rotation()), arm.angvel().z);
            let (yaw_f, w_f) = (yaw(*fin.rotation()), fin.angvel().z);
            out[k] = ArmState {
                theta_rad: wrap(yaw_a - yaw_t - FRAC_PI_2 * k as f32) as f64,
                theta_dot_rad_s: (w_a - w_t) as f64,
                phi_rad: wrap(yaw_f - yaw_a) as f64,
                phi_dot_rad_s: (w_f - w_a) as f64,
            };
        }
        out
    }

    /// Joint angle θ (rad) and rate (rad/s) of arm `k`; zero for a removed arm.
    pub fn joint(&self, k: usize) -> (f64, f64) {
        self.relative(k, false)
    }

    /// Fin bending angle φ (rad) and rate of arm `k`; zero for a removed arm.
    pub fn fin(&self, k: usize) -> (f64, f64) {
        self.relative(k, true)
    }

    fn relative(&self, k: usize, fin: bool) -> (f64, f64) {
        let Some(a) = &self.arms[k] else {
            return (0.0, 0.0);
        };
        if self.reduced() {
            let i = if fin {
                planar::phi_index(k)
            } else {
                planar::theta_index(k)
            };
            return (self.planar.q[i], self.planar.v[i]);
        }
        let (parent, child) = if fin {
            (a.arm, a.fin)
        } else {
            (self.torso, a.arm)
        };
        let bp = &self.physics.bodies[parent];
        let bc = &self.physics.bodies[child];
        let rest = if fin { 0.0 } else { FRAC_PI_2 * k as f32 };
        let angle = wrap(yaw(*bc.rotation()) - yaw(*bp.rotation()) - rest);
        let rate = bc.angvel().z - bp.angvel().z;
        (angle as f64, rate as f64)
    }

    /// Yaw of the torso (rad): the robot's heading.
    pub fn heading_rad(&self) -> f64 {
        yaw(self.kin(TORSO_SLOT).rotation()) as f64
    }

    /// Centre of mass of the whole robot (m) and its velocity (m/s), in the plane.
    pub fn com(&self) -> ([f64; 2], [f64; 2]) {
        if self.reduced() {
            return self.com_cache;
        }
        self.mass_weighted_com()
    }

    fn mass_weighted_com(&self) -> ([f64; 2], [f64; 2]) {
        let p = &self.params;
        let mut parts = [(TORSO_SLOT, p.torso_mass_kg, 0.0); 1 + 2 * N_ARMS];
        let mut n = 1;
        for (k, a) in self.arms.iter().enumerate() {
            if a.is_some() {
                let fl = p.fin_length_m * self.fin_fraction[k];
                parts[n] = (arm_slot(k), p.arm_mass_kg, 0.5 * p.arm_length_m);
                parts[n + 1] = (fin_slot(k), p.fin_mass_kg * self.fin_fraction[k], 0.5 * fl);
                n += 2;
            }
        }
        let (mut m, mut pos, mut vel) = (0.0f64, [0.0f64; 2], [0.0f64; 2]);
        for &(slot, mass, com_x) in &parts[..n] {
            let b = self.kin(slot);
            let c = b.translation() + b.rotation() * (Vec3::X * com_x as f32);
            let lv = b.linvel;
            m += mass;
            pos[0] += mass * c.x as f64;
            pos[1] += mass * c.y as f64;
            vel[0] += mass * lv.x as f64;
            vel[1] += mass * lv.y as f64;
        }
        ([pos[0] / m, pos[1] / m], [vel[0] / m, vel[1] / m])
    }

    /// Applies one step's loads: `torques_nm[k]` on arm k about its shoulder (and the reaction on
    /// the torso), the passive fin springs, the soft joint limits if chosen, and the fluid.
    pub fn apply_loads(&mut self, torques_nm: &[f64; N_ARMS], states: &[ArmState; N_ARMS]) {
        let p = &self.params;
        let mut joint_torque = [0.0f32; N_ARMS];
        let mut fin_torque = [0.0f32; N_ARMS];
        for k in 0..N_ARMS {
            if self.arms[k].is_none() {
                continue;
            }
            let ArmState {
                theta_rad: th,
                theta_dot_rad_s: thd,
                phi_rad: phi,
                ..
            } = states[k];
            let mut t = torques_nm[k];
            if p.joint_limit_mode == JointLimitMode::Soft && th.abs() > p.joint_limit_rad {
                let over = th - p.joint_limit_rad * th.signum();
                t += -p.soft_limit_stiffness_nm_per_rad * over - p.soft_limit_damping_nms * thd;
            }
            joint_torque[k] = t as f32;
            // The linear spring and the damper act through the wrist motor; only the cubic part
            // (zero by default) is applied here.
            fin_torque[k] = (-p.fin_cubic_nm_per_rad3 * phi * phi * phi) as f32;
        }
        // Each body's load, by slot, in the order rapier's `add_force`/`add_torque` received
        // them before the mirror existed.
        let mut loads = [(Vec3::ZERO, Vec3::ZERO); N_SLOTS];
        let fluid = |m: &Kin, strips: &Strips| {
            hydro::body_load(
                strips,
                m.translation(),
                m.rotation(),
                m.com,
                m.linvel,
                m.angvel,
            )
        };
        let (f, t) = fluid(&self.kin(TORSO_SLOT), &self.torso_strips);
        let mut torso_torque = t;
        for k in 0..N_ARMS {
            let Some(a) = &self.arms[k] else { continue };
            let (fa, ta) = fluid(&self.kin(arm_slot(k)), &a.arm_strips);
            let (ff, tf) = fluid(&self.kin(fin_slot(k)), &a.fin_strips);
            loads[arm_slot(k)] = (fa, ta + Vec3::Z * (joint_torque[k] - fin_torque[k]));
            loads[fin_slot(k)] = (ff, tf + Vec3::Z * fin_torque[k]);
            torso_torque -= Vec3::Z * joint_torque[k];
        }
        loads[TORSO_SLOT] = (f, torso_torque);
        if self.reduced() {
            for (slot, &(f, t)) in loads.iter().enumerate() {
                if self.slot_handle(slot).is_some() {
                    let m = &mut self.mirror[slot];
                    (m.force, m.torque) = (Vec3::ZERO, Vec3::ZERO);
                    m.add_load(f, t);
                }
            }
            return;
        }
        let bodies = &mut self.physics.bodies;
        for (_, b) in bodies.iter_mut() {
            b.reset_forces(false);
            b.reset_torques(false);
        }
        for (slot, &(f, t)) in loads.iter().enumerate() {
            let Some(h) = self.slot_handle(slot) else {
                continue;
            };
            let b = &mut self.physics.bodies[h];
            b.add_force(f, false);
            b.add_torque(t, false);
        }
    }

    /// Sets every body moving at the uniform velocity `v_mps` in the plane, none turning (the start
    /// of the fluid's drag checks).
    pub fn set_drift_velocity(&mut self, v_mps: [f64; 2]) {
        if self.reduced() {
            self.planar.v = [0.0; planar::N_DOF];
            self.planar.v[0] = v_mps[0];
            self.planar.v[1] = v_mps[1];
            self.mirror_planar(false);
            return;
        }
        let v = Vec3::new(v_mps[0] as f32, v_mps[1] as f32, 0.0);
        for (_, b) in self.physics.bodies.iter_mut() {
            b.set_linvel(v, true);
            b.set_angvel(Vec3::ZERO, true);
        }
    }

    /// The velocity of world point `point_m` on `part` (m/s), as rapier's `velocity_at_point`.
    pub fn velocity_at(&self, part: Part, point_m: Vec3) -> Option<Vec3> {
        Some(self.kin(self.part_slot(part)?).velocity_at_point(point_m))
    }

    /// Pose of `part`'s body: its origin (m) and rotation.
    pub fn part_pose(&self, part: Part) -> Option<(Vec3, Quat)> {
        let m = self.kin(self.part_slot(part)?);
        Some((m.translation(), m.rotation()))
    }

    /// Adds force `force_n` at world point `point_m` on `part` to the loads the next physics step
    /// applies (rapier's `add_force_at_point`; after [`Self::apply_loads`]).
    pub fn add_force_at(&mut self, part: Part, force_n: Vec3, point_m: Vec3) {
        let Some(slot) = self.part_slot(part) else {
            return;
        };
        if self.reduced() {
            self.mirror[slot].add_force_at_point(force_n, point_m);
            return;
        }
        if let Some(h) = self.slot_handle(slot) {
            self.physics.bodies[h].add_force_at_point(force_n, point_m, true);
        }
    }

    /// The slot of `part`'s body, if it is attached.
    fn part_slot(&self, part: Part) -> Option<usize> {
        let slot = match part {
            Part::Torso => TORSO_SLOT,
            Part::Limb(k) => arm_slot(k as usize),
            Part::Tip(k) => fin_slot(k as usize),
        };
        (slot < N_SLOTS && self.slot_handle(slot).is_some()).then_some(slot)
    }

    /// The loads to draw: the fluid force on every body at its present velocity (from its centre
    /// of mass) and muscle torque `torques_nm[k]` about each shoulder (+z).
    pub fn loads(&self, torques_nm: &[f64], out: &mut Vec<Load>) {
        let mut fluid = |slot: usize, strips: &Strips, part: Part| {
            let b = self.kin(slot);
            let (f, _) = hydro::body_load(
                strips,
                b.translation(),
                b.rotation(),
                b.com,
                b.linvel,
                b.angvel,
            );
            out.push(Load {
                kind: LoadKind::FluidForce,
                part,
                origin: b.com.to_array(),
                vector: f.to_array(),
            });
        };
        fluid(TORSO_SLOT, &self.torso_strips, Part::Torso);
        for (k, a) in self.arms.iter().enumerate() {
            let Some(a) = a else { continue };
            fluid(arm_slot(k), &a.arm_strips, Part::Limb(k as u8));
            fluid(fin_slot(k), &a.fin_strips, Part::Tip(k as u8));
        }
        for (k, a) in self.arms.iter().enumerate() {
            if a.is_none() {
                continue;
            }
            let t = torques_nm.get(k).copied().unwrap_or(0.0) as f32;
            out.push(Load {
                kind: LoadKind::JointTorque,
                part: Part::Limb(k as u8),
                origin: self.kin(arm_slot(k)).translation().to_array(),
                vector: (Vec3::Z * t).to_array(),
            });
        }
    }

    /// Advances the rapier world one step.
    pub fn step_physics(&mut self) {
        if self.reduced() {
            self.step_planar();
            return;
        }
        let explicit = self.params.fin_spring_model == FinSpringModel::Explicit;
        for _ in 0..self.params.physics_substeps.max(1) {
            let mut spring = [0.0f32; N_ARMS];
            if explicit {
                let (k, c) = (
                    self.params.fin_stiffness_nm_per_rad,
                    self.params.fin_damping_nms,
                );
                for (j, t) in spring.iter_mut().enumerate() {
                    let (phi, phi_dot) = self.fin(j);
                    *t = (-k * phi - c * phi_dot) as f32;
                }
                self.add_fin_torques(spring);
            }
            self.physics.step();
            if explicit {
                self.add_fin_torques(spring.map(|t| -t));
            }
        }
    }

    /// Adds torque `t[k]` about +z to fin k and its reaction to arm k.
    fn add_fin_torques(&mut self, t: [f32; N_ARMS]) {
        for (k, a) in self.arms.iter().enumerate() {
            let Some(a) = a else { continue };
            self.physics.bodies[a.fin].add_torque(Vec3::Z * t[k], false);
            self.physics.bodies[a.arm].add_torque(-Vec3::Z * t[k], false);
        }
    }

    /// Body poses and shapes for a renderer.
    pub fn scene_bodies(&self, out: &mut Vec<SceneBody>) {
        let p = &self.params;
        let pose = |slot: usize| {
            let m = self.kin(slot);
            (m.translation(), m.rotation())
        };
        let h = 0.5 * p.torso_size_m as f32;
        out.push(SceneBody::from_pose(
            pose(TORSO_SLOT),
            Part::Torso,
            Shape::Cuboid {
                half_extents: [h, h, h],
            },
            Vec3::ZERO,
        ));
        for k in 0..N_ARMS {
            if self.arms[k].is_none() {
                continue;
            }
            let w = 0.5 * p.arm_width_m as f32;
            let l = 0.5 * p.arm_length_m as f32;
            out.push(SceneBody::from_pose(
                pose(arm_slot(k)),
                Part::Limb(k as u8),
                Shape::Cuboid {
                    half_extents: [l, w, w],
                },
                Vec3::X * l,
            ));
            let fl = 0.5 * (p.fin_length_m * self.fin_fraction[k]) as f32;
            out.push(SceneBody::from_pose(
                pose(fin_slot(k)),
                Part::Tip(k as u8),
                Shape::Cuboid {
                    half_extents: [
                        fl,
                        0.5 * p.fin_thickness_m as f32,
                        0.5 * p.fin_depth_m as f32,
                    ],
                },
                Vec3::X * fl,
            ));
        }
    }

    /// The first body variable that is not finite: (body name, variable, value).
    pub fn first_non_finite(&self) -> Option<(String, &'static str, f64)> {
        if self.reduced() {
            // Only a mirror with a non-finite word is searched.
            if super::kin::all_finite(&self.mirror[..]) {
                return None;
            }
        }
        let check = |slot: usize, name: &dyn Fn() -> String| {
            super::first_non_finite_in(&self.kin(slot).words()).map(|(var, v)| (name(), var, v))
        };
        if let Some(e) = check(TORSO_SLOT, &|| "torso".to_string()) {
            return Some(e);
        }
        for (k, a) in self.arms.iter().enumerate() {
            if a.is_none() {
                continue;
            }
            if let Some(e) = check(arm_slot(k), &|| format!("arm {}", k + 1)) {
                return Some(e);
            }
            if let Some(e) = check(fin_slot(k), &|| format!("fin {}", k + 1)) {
                return Some(e);
            }
        }
        None
    }

    /// Every body's pose and velocity, in a fixed order (torso, then per arm: arm, fin), as f32s.
    pub fn state_words(&self, out: &mut Vec<f32>) {
        out.extend_from_slice(&self.kin(TORSO_SLOT).words());
        for (k, a) in self.arms.iter().enumerate() {
            if a.is_some() {
                out.extend_from_slice(&self.kin(arm_slot(k)).words());
                out.extend_from_slice(&self.kin(fin_slot(k)).words());
            }
        }
    }
}

/// The swimmer as a robot file: torso `torso`, arms `arm_1`…`arm_4` (arm k along yaw
/// (k − 1)·π/2, a motor joint about z at the torso's side face), fins `fin_1`…`fin_4` (a passive
/// joint about z at the arm's tip with the fin spring), each arm and fin limb k, and the
/// panel's two handles per arm (fin at 10 %, arm removed). `assets/robots/swimmer.toml` is this
/// at the defaults (`chaoslab export swimmer`).
pub fn swimmer_spec(p: &SwimmerParams) -> crate::sim::model::spec::RobotSpec {
    use crate::sim::model::spec::{
        DamageSpec, Environment, JointSpec, LinkSpec, RobotSpec, ShapeSpec, SpringSpec,
    };
    let h = 0.5 * p.torso_size_m;
    let clean = |v: f64| if v.abs() < 1e-12 { 0.0 } else { v };
    // A box from its root along local x: length, then the y and z edges.
    let bar = |length: f64, y: f64, z: f64| ShapeSpec::Box {
        half_extents_m: [0.5 * length, 0.5 * y, 0.5 * z],
        offset_m: [0.5 * length, 0.0, 0.0],
        rpy_rad: [0.0; 3],
    };
    let torso = ShapeSpec::Box {
        half_extents_m: [h; 3],
        offset_m: [0.0; 3],
        rpy_rad: [0.0; 3],
    };
    let mut links = vec![LinkSpec::root("torso", p.torso_mass_kg, torso)];
    let mut damages = Vec::new();
    for k in 0..N_ARMS {
        // Arm k's yaw (k − 1)·π/2, written in (−π, π] (arm 4 at −π/2).
        let quarter = if k == 3 { -1.0 } else { k as f64 };
        let psi = std::f64::consts::FRAC_PI_2 * quarter;
        let limb = k + 1;
        let (arm, fin) = (format!("arm_{limb}"), format!("fin_{limb}"));
        links.push(LinkSpec::new(
            arm.clone(),
            Some("torso".into()),
            p.arm_mass_kg,
            bar(p.arm_length_m, p.arm_width_m, p.arm_width_m),
            Some(limb),
            Some(JointSpec::motor(
                [clean(h * libm::cos(psi)), clean(h * libm::sin(psi)), 0.0],
                [0.0, 0.0, psi],
                [0.0, 0.0, 1.0],
                p.joint_limit_rad,
            )),
        ));
        let wrist = JointSpec {
            range_rad: 0.0,
            motor: false,
            spring: Some(SpringSpec {
                stiffness_nm_per_rad: p.fin_stiffness_nm_per_rad,
                cubic_nm_per_rad3: p.fin_cubic_nm_per_rad3,
                damping_nms: p.fin_damping_nms,
            }),
            ..JointSpec::motor([p.arm_length_m, 0.0, 0.0], [0.0; 3], [0.0, 0.0, 1.0], 0.0)
        };
        links.push(LinkSpec::new(
            fin.clone(),
            Some(arm.clone()),
            p.fin_mass_kg,
            bar(p.fin_length_m, p.fin_thickness_m, p.fin_depth_m),
            Some(limb),
            Some(wrist),
        ));
        damages.push(DamageSpec::ScaleLink {
            label: "fin 10 %".into(),
            link: fin,
            fraction: 0.1,
        });
        damages.push(DamageSpec::RemoveLimb {
            label: "removed".into(),
            link: arm,
        });
    }
    RobotSpec {
        name: "swimmer".into(),
        description: "The 4-fin swimmer of Table 2".into(),
        body_length_m: p.torso_size_m + 2.0 * (p.arm_length_m + p.fin_length_m),
        environment: Environment::Fluid { hydro: p.hydro },
        muscle: p.muscle,
        links,
        damages,
    }
}

impl SwimmerParams {
    /// These parameters with the body of a fluid robot file: sizes, masses, the joint range,
    /// the fin spring, the muscles and the fluid read from `spec`; the engine settings kept.
    /// The file must be the swimmer's tree (the planar engine's shape): the error names the
    /// first field where it is not, as (field, message).
    pub fn with_body_from(
        &self,
        spec: &crate::sim::model::spec::RobotSpec,
    ) -> Result<SwimmerParams, (String, String)> {
        use crate::sim::model::spec::{Environment, ShapeSpec};
        let shape_note = "the planar engine takes the swimmer's tree: link 1 a box torso, then \
                          for each of 4 arms an arm box on a motor joint and a fin box on a \
                          sprung passive joint (`chaoslab export swimmer` writes one)";
        let Environment::Fluid { hydro } = spec.environment else {
            return Err((
                "environment.kind".into(),
                "a swimmer lives in `fluid`".into(),
            ));
        };
        if spec.links.len() != 1 + 2 * N_ARMS {
            return Err((
                "link".into(),
                format!("has {} links: {shape_note}", spec.links.len()),
            ));
        }
        let half = |i: usize| match &spec.links[i].shape {
            ShapeSpec::Box { half_extents_m, .. } => Ok(*half_extents_m),
            _ => Err((
                format!("link[{}].shape", i + 1),
                format!("not a box: {shape_note}"),
            )),
        };
        let joint = |i: usize| {
            spec.links[i]
                .joint
                .ok_or_else(|| (format!("link[{}].joint", i + 1), shape_note.to_string()))
        };
        let (torso, arm, fin) = (half(0)?, half(1)?, half(2)?);
        let (shoulder, wrist) = (joint(1)?, joint(2)?);
        let spring = wrist
            .spring
            .ok_or_else(|| ("link[3].joint.spring".to_string(), shape_note.to_string()))?;
        let p = SwimmerParams {
            torso_size_m: 2.0 * torso[0],
            torso_mass_kg: spec.links[0].mass_kg,
            arm_length_m: 2.0 * arm[0],
            arm_width_m: 2.0 * arm[1],
            arm_mass_kg: spec.links[1].mass_kg,
            fin_length_m: 2.0 * fin[0],
            fin_depth_m: 2.0 * fin[2],
            fin_thickness_m: 2.0 * fin[1],
            fin_mass_kg: spec.links[2].mass_kg,
            joint_limit_rad: shoulder.range_rad,
            fin_stiffness_nm_per_rad: spring.stiffness_nm_per_rad,
            fin_cubic_nm_per_rad3: spring.cubic_nm_per_rad3,
            fin_damping_nms: spring.damping_nms,
            muscle: spec.muscle,
            hydro,
            ..self.clone()
        };
        crate::sim::model::spec::body_from(spec, self, p, swimmer_spec)
            .map_err(|(field, what)| (field, format!("{what}: {shape_note}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mirror holds what rapier would: once written into the rapier bodies, every pose,
    /// velocity and centre of mass reads back bit for bit, after steps under muscle torques and
    /// the fluid and after a damage in between.
    #[test]
    fn the_reduced_mirror_writes_into_rapier_bit_for_bit() {
        let mut s = Swimmer::new(&SwimmerParams::default());
        for n in 0..400 {
            if n == 200 {
                s.set_fin_fraction(1, 0.1);
            }
            let states = s.arm_states();
            let t = 0.01 * n as f64;
            let torques = std::array::from_fn(|k| 0.4 * libm::sin(6.0 * t + k as f64));
            s.apply_loads(&torques, &states);
            s.step_physics();
        }
        assert!(s.rapier_stale, "the steps wrote only the mirror");
        let mut words = Vec::new();
        s.state_words(&mut words);
        let mirror_coms: Vec<Vec3> = (0..N_SLOTS).map(|slot| s.mirror[slot].com).collect();
        s.sync_rapier();
        let mut from_rapier = Vec::new();
        let handles: Vec<RigidBodyHandle> = (0..N_SLOTS)
            .filter_map(|slot| s.slot_handle(slot))
            .collect();
        for &h in &handles {
            from_rapier.extend_from_slice(&super::super::body_words(&s.physics.bodies[h]));
        }
        let bits = |w: &[f32]| w.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&words), bits(&from_rapier));
        for (slot, &h) in handles.iter().enumerate() {
            let c = s.physics.bodies[h].center_of_mass();
            assert_eq!(
                c.to_array().map(f32::to_bits),
                mirror_coms[slot].to_array().map(f32::to_bits)
            );
        }
        // And the robot moved, so the comparison was not of rest poses.
        assert!(s.com().0[0].hypot(s.com().0[1]) > 1e-4);
    }
}
