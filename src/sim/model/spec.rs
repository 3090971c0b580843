//! Robot files: a robot as data (`assets/robots/*.toml`). A file lists links (shape, size, mass,
//! parent, the joint that carries it: anchor, rotation, axis, range, whether a motor unit drives
//! it), the environment, the muscle constants and named damage handles; [`RobotSpec::parse`]
//! checks it and names the field of any mistake. Every motor joint gets a motor unit: a BVP
//! pair, an Ekeberg muscle with the file's constants and the paper's sensors.
//!
//! Two environments: `ground` (gravity, friction, a half-space floor), with the quadruped's
//! controller form and muscle-stretch sensor (A.13); and `fluid` (the swimmer's strip drag in
//! the plane, no gravity), with the swimmer's form and fin-angle sensor (A.11–A.12). Either is
//! compiled into the one engine's constant model ([`super::compile`]) and moved by
//! [`crate::sim::robot::articulated::Articulated`]; a file with the paper's robot's tree gives
//! that robot's parameters instead ([`super::swimmer::SwimmerParams::with_body_from`],
//! [`super::quadruped::QuadrupedParams::with_body_from`]), so the scenario's keys apply to it.
//! A URDF compiles into the same spec ([`super::urdf`]).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::sim::muscle::MuscleParams;

/// A robot file that cannot be used.
#[derive(Debug, Error, PartialEq)]
pub enum RobotError {
    /// Not valid TOML, an unknown key or a wrong type.
    #[error("{source_name}: {message}")]
    Syntax {
        /// File name.
        source_name: String,
        /// The parser's message (line and field included).
        message: String,
    },
    /// A value that does not make a robot.
    #[error("{source_name}: `{field}`: {message}")]
    Invalid {
        /// File name.
        source_name: String,
        /// The field, e.g. `link[3].joint.axis`.
        field: String,
        /// What is wrong and what is allowed.
        message: String,
    },
}

/// Where the robot lives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Environment {
    /// A flat floor (the half-space z ≤ 0) with Coulomb friction, gravity along −z.
    Ground {
        /// Gravity (m/s²).
        #[serde(default = "default_gravity")]
        gravity_m_s2: f64,
        /// Friction coefficient of the robot's links on the floor.
        #[serde(default = "default_friction")]
        friction: f64,
        /// rapier solver iterations per step (the quadruped's converged 2 by default); the
        /// rapier reference's (`engine.kind = "rapier"`).
        #[serde(default = "default_iterations")]
        solver_iterations: usize,
        /// Whether the root link is welded to the world (an arm on a bench) instead of free.
        #[serde(default, skip_serializing_if = "is_false")]
        fixed_root: bool,
    },
    /// Water, motion in the horizontal plane, no gravity: each box face feels the strip drag of
    /// [`crate::sim::hydro`], on any tree of links (a planar root: x, y, yaw).
    Fluid {
        /// The fluid's density, drag coefficient and strips per face.
        #[serde(default)]
        hydro: crate::sim::hydro::HydroParams,
    },
}

impl Environment {
    /// Whether the robot swims (`fluid`) rather than stands (`ground`).
    pub fn is_fluid(&self) -> bool {
        matches!(self, Environment::Fluid { .. })
    }
}

fn default_gravity() -> f64 {
    9.81
}
fn default_friction() -> f64 {
    1.0
}
fn default_iterations() -> usize {
    2
}
/// A link's collision and drawing shape, in the link's frame: its centre at `offset_m`, turned
/// by `rpy_rad` (roll, pitch, yaw about x, y, z, applied as R = Rz·Ry·Rx).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// A capsule along local x: a cylinder of half length `half_height_m` with hemispherical
    /// caps of `radius_m`.
    Capsule {
        /// Half length of the cylinder (m).
        half_height_m: f64,
        /// Radius (m).
        radius_m: f64,
        /// Centre in the link's frame (m).
        #[serde(default)]
        offset_m: [f64; 3],
        /// Rotation in the link's frame (rad).
        #[serde(default, skip_serializing_if = "is_zero3")]
        rpy_rad: [f64; 3],
    },
    /// A box of half extents `half_extents_m`.
    Box {
        /// Half extents along local x, y, z (m).
        half_extents_m: [f64; 3],
        /// Centre in the link's frame (m).
        #[serde(default)]
        offset_m: [f64; 3],
        /// Rotation in the link's frame (rad).
        #[serde(default, skip_serializing_if = "is_zero3")]
        rpy_rad: [f64; 3],
    },
    /// A ball of `radius_m`.
    Sphere {
        /// Radius (m).
        radius_m: f64,
        /// Centre in the link's frame (m).
        #[serde(default)]
        offset_m: [f64; 3],
    },
    /// A cylinder along local x of half length `half_height_m`.
    Cylinder {
        /// Half length (m).
        half_height_m: f64,
        /// Radius (m).
        radius_m: f64,
        /// Centre in the link's frame (m).
        #[serde(default)]
        offset_m: [f64; 3],
        /// Rotation in the link's frame (rad).
        #[serde(default, skip_serializing_if = "is_zero3")]
        rpy_rad: [f64; 3],
    },
    /// The convex hull of `points_m` (a URDF mesh becomes one), placed by `offset_m`, `rpy_rad`.
    Hull {
        /// The points (m), at least 4 not in one plane.
        points_m: Vec<[f64; 3]>,
        /// Offset of the points in the link's frame (m).
        #[serde(default)]
        offset_m: [f64; 3],
        /// Rotation of the points in the link's frame (rad).
        #[serde(default, skip_serializing_if = "is_zero3")]
        rpy_rad: [f64; 3],
    },
}

fn is_zero3(v: &[f64; 3]) -> bool {
    v.iter().all(|&x| x == 0.0)
}

impl ShapeSpec {
    /// The shape's centre (or the points' origin) in the link's frame (m).
    pub fn offset_m(&self) -> [f64; 3] {
        match self {
            ShapeSpec::Capsule { offset_m, .. }
            | ShapeSpec::Box { offset_m, .. }
            | ShapeSpec::Sphere { offset_m, .. }
            | ShapeSpec::Cylinder { offset_m, .. }
            | ShapeSpec::Hull { offset_m, .. } => *offset_m,
        }
    }

    /// The shape's rotation in the link's frame (rad).
    pub fn rpy_rad(&self) -> [f64; 3] {
        match self {
            ShapeSpec::Capsule { rpy_rad, .. }
            | ShapeSpec::Box { rpy_rad, .. }
            | ShapeSpec::Cylinder { rpy_rad, .. }
            | ShapeSpec::Hull { rpy_rad, .. } => *rpy_rad,
            ShapeSpec::Sphere { .. } => [0.0; 3],
        }
    }

    /// Whether every size is finite and > 0 (a capsule's half height ≥ 0), the placement is
    /// finite, and a hull's points span a volume.
    fn sizes_ok(&self) -> bool {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let placed = self
            .offset_m()
            .iter()
            .chain(self.rpy_rad().iter())
            .all(|v| v.is_finite());
        placed
            && match self {
                ShapeSpec::Capsule {
                    half_height_m,
                    radius_m,
                    ..
                } => half_height_m.is_finite() && *half_height_m >= 0.0 && pos(*radius_m),
                ShapeSpec::Box { half_extents_m, .. } => half_extents_m.iter().all(|&v| pos(v)),
                ShapeSpec::Sphere { radius_m, .. } => pos(*radius_m),
                ShapeSpec::Cylinder {
                    half_height_m,
                    radius_m,
                    ..
                } => pos(*half_height_m) && pos(*radius_m),
                ShapeSpec::Hull { points_m, .. } => {
                    points_m.len() >= 4
                        && points_m.iter().flatten().all(|v| v.is_finite())
                        && hull_shape(points_m).is_some()
                }
            }
    }
}

/// A link's shapes and its hulls' points against [`MAX_SHAPES_PER_LINK`] and
/// [`MAX_HULL_POINTS`] (checked before any hull is built).
fn shape_counts(l: &LinkSpec) -> Result<(), String> {
    let n_shapes = l.shapes().count();
    if n_shapes > MAX_SHAPES_PER_LINK {
        return Err(format!(
            "{n_shapes} shapes; at most {MAX_SHAPES_PER_LINK} on one link"
        ));
    }
    let most_points = l
        .shapes()
        .map(|s| match s {
            ShapeSpec::Hull { points_m, .. } => points_m.len(),
            _ => 0,
        })
        .max()
        .unwrap_or(0);
    if most_points > MAX_HULL_POINTS {
        return Err(format!(
            "a hull of {most_points} points; at most {MAX_HULL_POINTS}"
        ));
    }
    Ok(())
}

/// The physical ranges of a link, the scenario keys' own (README "Every parameter": masses 1 g
/// to 1 t, lengths 1 mm to 10 m), for robot files and URDFs alike: its mass; each shape's
/// sizes (a diameter, a side or a length of at least 1 mm, at most 10 m; a hull's points within
/// 10 m of the link's frame); every offset within 10 m; each principal moment of an
/// `<inertial>` a radius of gyration of 0.1 mm to 10 m. (field, what is wrong).
fn physical_ranges(l: &LinkSpec) -> Result<(), (&'static str, String)> {
    const MASS_KG: (f64, f64) = (1e-3, 1e3);
    const HALF_SIZE_M: (f64, f64) = (0.5e-3, 10.0);
    const REACH_M: f64 = 10.0;
    if !(MASS_KG.0..=MASS_KG.1).contains(&l.mass_kg) {
        return Err(("mass_kg", format!("{} kg: allowed 1 g to 1 t", l.mass_kg)));
    }
    let far = |v: &[f64; 3]| v.iter().any(|x| x.abs() > REACH_M);
    for s in l.shapes() {
        let halves: Vec<f64> = match s {
            ShapeSpec::Box { half_extents_m, .. } => half_extents_m.to_vec(),
            ShapeSpec::Sphere { radius_m, .. } => vec![*radius_m],
            ShapeSpec::Cylinder {
                half_height_m,
                radius_m,
                ..
            } => vec![*half_height_m, *radius_m],
            ShapeSpec::Capsule { radius_m, .. } => vec![*radius_m],
            ShapeSpec::Hull { points_m, .. } => {
                if points_m.iter().any(far) {
                    return Err((
                        "shape",
                        "a hull point lies more than 10 m from the link's frame (a mesh in \
                         millimetres needs <mesh scale=\"0.001 0.001 0.001\">)"
                            .into(),
                    ));
                }
                Vec::new()
            }
        };
        if let Some(v) = halves
            .iter()
            .find(|&&v| !(HALF_SIZE_M.0..=HALF_SIZE_M.1).contains(&v))
        {
            return Err((
                "shape",
                format!("a half-size of {v} m: sizes must be 1 mm to 10 m across"),
            ));
        }
        if far(&s.offset_m()) {
            return Err(("shape", "its offset is more than 10 m away".into()));
        }
    }
    if l.joint.is_some_and(|j| far(&j.anchor_m)) {
        return Err((
            "joint.anchor_m",
            "more than 10 m from the parent's frame".into(),
        ));
    }
    if l.inertia.is_some_and(|i| far(&i.com_m)) {
        return Err((
            "inertia",
            "its centre of mass is more than 10 m away".into(),
        ));
    }
    if let Some(i) = l
        .inertia
        .filter(|i| i.inertia_kg_m2.iter().all(|v| v.is_finite()))
    {
        // Each principal moment as a radius of gyration √(I/m): a body 1 mm to 10 m across
        // (the shapes' own range) has one of 0.1 mm to 10 m.
        let p = principal_moments(&i.inertia_kg_m2);
        let r = |moment: f32| (f64::from(moment) / l.mass_kg).max(0.0).sqrt();
        if let Some(m) = p
            .into_iter()
            .find(|&m| m > 0.0 && !(1e-4..=10.0).contains(&r(m)))
        {
            return Err((
                "inertia",
                format!(
                    "a principal moment of {m:e} kg m² on {} kg is a radius of gyration of                      {:e} m: allowed 0.1 mm to 10 m",
                    l.mass_kg,
                    r(m)
                ),
            ));
        }
    }
    Ok(())
}

/// The principal moments of an inertia tensor (ixx, iyy, izz, ixy, ixz, iyz), kg m².
fn principal_moments(t: &[f64; 6]) -> [f32; 3] {
    let [ixx, iyy, izz, ixy, ixz, iyz] = t.map(|v| v as f32);
    let m = glam::Mat3::from_cols(
        glam::Vec3::new(ixx, ixy, ixz),
        glam::Vec3::new(ixy, iyy, iyz),
        glam::Vec3::new(ixz, iyz, izz),
    );
    rapier3d::dynamics::MassProperties::with_inertia_matrix(glam::Vec3::ZERO, 1.0, m)
        .principal_inertia()
        .to_array()
}

/// The convex hull of `points` as rapier builds it, or None if they span no volume.
pub(crate) fn hull_shape(points: &[[f64; 3]]) -> Option<rapier3d::geometry::SharedShape> {
    let pts: Vec<glam::Vec3> = points
        .iter()
        .map(|p| glam::Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32))
        .collect();
    rapier3d::geometry::SharedShape::convex_hull(&pts)
        .filter(|s| s.mass_properties(1.0).mass() > 0.0)
}

/// Whether an inertia tensor (ixx, iyy, izz, ixy, ixz, iyz) is one a body can have: principal
/// moments > 0, each at most the sum of the other two (to 0.1 % for rounding).
pub(crate) fn physical_inertia(t: &[f64; 6]) -> bool {
    let [a, b, c] = principal_moments(t);
    let slack = 1e-3 * (a + b + c);
    a > 0.0 && b > 0.0 && c > 0.0 && a <= b + c + slack && b <= a + c + slack && c <= a + b + slack
}

/// A link's mass distribution, where it is not the uniform fill of its shapes (a URDF's
/// `<inertial>`): centre of mass and inertia tensor about it, in the link's frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    /// Centre of mass in the link's frame (m).
    pub com_m: [f64; 3],
    /// The inertia tensor about the centre of mass (kg m²): ixx, iyy, izz, ixy, ixz, iyz.
    pub inertia_kg_m2: [f64; 6],
}

/// The revolute joint that carries a link on its parent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// The joint's position in the parent's frame (m); the link's frame starts there.
    pub anchor_m: [f64; 3],
    /// The link's frame relative to the parent's at zero angle: roll, pitch, yaw about x, y, z
    /// (rad), applied as R = Rz(yaw)·Ry(pitch)·Rx(roll).
    #[serde(default)]
    pub rpy_rad: [f64; 3],
    /// The joint axis in the link's frame; a positive angle and a positive muscle torque turn
    /// the link about it (right-hand rule).
    pub axis: [f64; 3],
    /// The range ±this (rad), a hard stop. A passive joint with a `spring` may leave it out
    /// (0): no stop.
    #[serde(default)]
    pub range_rad: f64,
    /// The middle of the range (rad): the joint moves in centre ± range, and the controller and
    /// the plots read its angle from there. 0 unless a URDF's limits are not symmetric.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub centre_rad: f64,
    /// The hard stops (lower, upper; rad, from the zero pose) where they are wider than
    /// centre ± range: a joint whose travel reaches ±π or beyond (a URDF's wide limits) keeps
    /// them as its stops while its motor unit works in centre ± range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stops_rad: Option<[f64; 2]>,
    /// A motor joint without stops (a URDF `continuous` joint): its motor unit works in
    /// centre ± range, its angle unwrapped.
    #[serde(default, skip_serializing_if = "is_false")]
    pub continuous: bool,
    /// Whether a motor unit (two oscillators, a muscle pair, their sensors) drives the joint.
    #[serde(default = "yes")]
    pub motor: bool,
    /// This joint's muscle constants, where they differ from the robot's `[muscle]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub muscle: Option<MuscleParams>,
    /// A passive spring and damper about the joint's centre (a swimmer's fin hinge); fluid
    /// robots only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spring: Option<SpringSpec>,
}

/// A passive joint's spring and damper: τ = −kφ − k₃φ³ − cφ̇ about the joint's centre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringSpec {
    /// Linear stiffness k (Nm/rad).
    pub stiffness_nm_per_rad: f64,
    /// Cubic stiffness k₃ (Nm/rad³).
    #[serde(default)]
    pub cubic_nm_per_rad3: f64,
    /// Damping c (Nms/rad).
    pub damping_nms: f64,
}

impl JointSpec {
    /// A joint at `anchor_m`, turned by `rpy_rad`, about `axis`, ±`range_rad` about 0, driven
    /// by a motor unit with the robot's muscle.
    pub fn motor(anchor_m: [f64; 3], rpy_rad: [f64; 3], axis: [f64; 3], range_rad: f64) -> Self {
        Self {
            anchor_m,
            rpy_rad,
            axis,
            range_rad,
            centre_rad: 0.0,
            stops_rad: None,
            continuous: false,
            motor: true,
            muscle: None,
            spring: None,
        }
    }

    /// The checks of `continuous` and `stops_rad`: (field, what is wrong).
    fn validate_stops(&self) -> Result<(), (&'static str, String)> {
        if self.continuous && (self.stops_rad.is_some() || !self.motor || self.spring.is_some()) {
            return Err((
                "joint.continuous",
                "a continuous joint is a motor joint without stops: no stops_rad, no spring".into(),
            ));
        }
        if let Some([lower, upper]) = self.stops_rad {
            let (lo, hi) = (
                self.centre_rad - self.range_rad,
                self.centre_rad + self.range_rad,
            );
            let fits = lower.is_finite()
                && upper.is_finite()
                && lower <= lo
                && hi <= upper
                && upper - lower <= 64.0 * std::f64::consts::PI;
            if !fits {
                return Err((
                    "joint.stops_rad",
                    format!(
                        "must be finite, within ±32π, and hold the motor's range centre ± range \
                         = [{lo:.4}, {hi:.4}]"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The hard stops (lower, upper; rad from the zero pose): none for a continuous joint or a
    /// passive joint without a range, else `stops_rad` or centre ± range.
    pub fn stops(&self) -> Option<(f64, f64)> {
        if self.continuous {
            return None;
        }
        match self.stops_rad {
            Some([lower, upper]) => Some((lower, upper)),
            None => (self.range_rad > 0.0).then_some((
                self.centre_rad - self.range_rad,
                self.centre_rad + self.range_rad,
            )),
        }
    }
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_false(v: &bool) -> bool {
    !*v
}

fn yes() -> bool {
    true
}

/// One rigid link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Unique name.
    pub name: String,
    /// The parent link's name; none for the one root (the torso), which comes first.
    #[serde(default)]
    pub parent: Option<String>,
    /// Mass (kg).
    pub mass_kg: f64,
    /// Shape.
    pub shape: ShapeSpec,
    /// More shapes of the same rigid link (a URDF link with several collision elements, or
    /// links merged through fixed joints); the mass spreads over all shapes by volume.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub more_shapes: Vec<ShapeSpec>,
    /// The mass distribution, where it is not the uniform fill of the shapes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<InertiaSpec>,
    /// Limb number (1, 2, …: the plots' limbs and the damage panel's rows); none for the torso.
    #[serde(default)]
    pub limb: Option<usize>,
    /// The joint to the parent (every link but the root has one).
    #[serde(default)]
    pub joint: Option<JointSpec>,
}

impl LinkSpec {
    /// A link of one shape filled uniformly: the root when `parent` and `joint` are none.
    pub fn new(
        name: String,
        parent: Option<String>,
        mass_kg: f64,
        shape: ShapeSpec,
        limb: Option<usize>,
        joint: Option<JointSpec>,
    ) -> Self {
        Self {
            name,
            parent,
            mass_kg,
            shape,
            more_shapes: Vec::new(),
            inertia: None,
            limb,
            joint,
        }
    }

    /// The root link (the torso) of one shape filled uniformly.
    pub fn root(name: &str, mass_kg: f64, shape: ShapeSpec) -> Self {
        Self::new(name.into(), None, mass_kg, shape, None, None)
    }

    /// All its shapes, `shape` first.
    pub fn shapes(&self) -> impl Iterator<Item = &ShapeSpec> {
        std::iter::once(&self.shape).chain(self.more_shapes.iter())
    }
}

/// A named damage handle (a switch in the damage panel, a scenario event) and what it does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DamageSpec {
    /// Scale a link's length along its x (and its mass) by `fraction` (0 < fraction ≤ 1).
    ScaleLink {
        /// The switch's label, e.g. `short`.
        label: String,
        /// The link's name.
        link: String,
        /// Length and mass fraction while damaged.
        fraction: f64,
    },
    /// Switch off both muscles of the joint that carries `link`.
    DisableJoint {
        /// The switch's label, e.g. `knee off`.
        label: String,
        /// The link whose joint loses its muscles.
        link: String,
    },
    /// Take `link` and everything below it off the robot (its joint and muscles gone); undone,
    /// the limb comes back at rest on its parent, joints at zero.
    RemoveLimb {
        /// The switch's label, e.g. `leg off`.
        label: String,
        /// The first link of what is removed (not the root).
        link: String,
    },
}

impl DamageSpec {
    /// The switch's label.
    pub fn label(&self) -> &str {
        match self {
            DamageSpec::ScaleLink { label, .. }
            | DamageSpec::DisableJoint { label, .. }
            | DamageSpec::RemoveLimb { label, .. } => label,
        }
    }

    /// The link it acts on.
    pub fn link(&self) -> &str {
        match self {
            DamageSpec::ScaleLink { link, .. }
            | DamageSpec::DisableJoint { link, .. }
            | DamageSpec::RemoveLimb { link, .. } => link,
        }
    }
}

/// A robot file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Its name.
    pub name: String,
    /// One line for people.
    #[serde(default)]
    pub description: String,
    /// The length "body lengths per cycle" divides by (m).
    pub body_length_m: f64,
    /// Where it lives.
    pub environment: Environment,
    /// The root's orientation at the start (roll, pitch, yaw about the world's x, y, z; rad,
    /// R = Rz·Ry·Rx), each within ±π: a file drawn with y up (the DeepMimic humanoid, Laikago's
    /// `laikago.urdf`) stands with [π/2, 0, 0]. Ground robots only.
    #[serde(default, skip_serializing_if = "is_zero3")]
    pub start_rpy_rad: [f64; 3],
    /// Muscle constants of every motor unit (default: the quadruped's, Table 2).
    #[serde(default = "MuscleParams::quadruped")]
    pub muscle: MuscleParams,
    /// The links, the root first, each after its parent.
    #[serde(rename = "link")]
    pub links: Vec<LinkSpec>,
    /// Damage handles, in the order the panel lists them.
    #[serde(default, rename = "damage")]
    pub damages: Vec<DamageSpec>,
}

/// Compares two robot files field by field (numbers to a relative 1e-9, so a file written with
/// decimals matches), skipping `name`, `description` and `body_length_m`; the first difference
/// as (field path, what differs).
pub(crate) fn first_difference(file: &RobotSpec, model: &RobotSpec) -> Option<(String, String)> {
    fn walk(a: &serde_json::Value, b: &serde_json::Value, path: &str) -> Option<(String, String)> {
        use serde_json::Value;
        match (a, b) {
            (Value::Number(x), Value::Number(y)) => {
                let (x, y) = (
                    x.as_f64().unwrap_or(f64::NAN),
                    y.as_f64().unwrap_or(f64::NAN),
                );
                let ok = (x - y).abs() <= 1e-9 * x.abs().max(y.abs()) + 1e-12;
                (!ok).then(|| {
                    (
                        path.to_string(),
                        format!("is {x}, the engine's shape has {y}"),
                    )
                })
            }
            (Value::Object(x), Value::Object(y)) => {
                let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
                keys.into_iter().find_map(|k| {
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    match (x.get(k), y.get(k)) {
                        (Some(u), Some(v)) => walk(u, v, &p),
                        (Some(_), None) => Some((p, "is not part of the engine's shape".into())),
                        (None, Some(_)) => Some((p, "is missing".into())),
                        (None, None) => None,
                    }
                })
            }
            (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
                .iter()
                .zip(y)
                .enumerate()
                .find_map(|(i, (u, v))| walk(u, v, &format!("{path}[{}]", i + 1))),
            (Value::Array(x), Value::Array(y)) => Some((
                path.to_string(),
                format!("has {} entries, the engine's shape {}", x.len(), y.len()),
            )),
            _ => (a != b).then(|| {
                (
                    path.to_string(),
                    format!("is {a}, the engine's shape has {b}"),
                )
            }),
        }
    }
    let value = |s: &RobotSpec| {
        let mut v = serde_json::to_value(s).unwrap_or_default();
        if let Some(o) = v.as_object_mut() {
            for k in ["name", "description", "body_length_m"] {
                o.remove(k);
            }
        }
        v
    };
    walk(&value(file), &value(model), "")
}

/// The parameters of a paper's robot whose spec builder `spec_of` the file `spec` is: `base` itself
/// where the file is its shape (decimals rounding apart, so a scenario naming the shipped file
/// runs bit for bit as before), else `read` (the parameters read from the file) if the file is
/// its shape; else the first difference, as (field, what differs).
pub(crate) fn body_from<P: Clone>(
    spec: &RobotSpec,
    base: &P,
    read: P,
    spec_of: fn(&P) -> RobotSpec,
) -> Result<P, (String, String)> {
    if first_difference(spec, &spec_of(base)).is_none() {
        return Ok(base.clone());
    }
    match first_difference(spec, &spec_of(&read)) {
        None => Ok(read),
        Some(d) => Err(d),
    }
}

/// The most links a robot file may have.
pub const MAX_LINKS: usize = 64;
/// Most shapes on one link, and most `<collision>` or `<visual>` elements on one URDF link
/// (real robots have a few): 50 000 once asked for 8 GiB, since merging fixed links grows with
/// the square of the count.
pub const MAX_SHAPES_PER_LINK: usize = 256;
/// Most points one hull shape may list (a mesh's hull has hundreds to a few thousand).
pub const MAX_HULL_POINTS: usize = 100_000;

impl RobotSpec {
    /// Parses and checks a robot file's text (`source_name` names it in errors).
    pub fn parse(text: &str, source_name: &str) -> Result<Self, RobotError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| RobotError::Syntax {
                source_name: source_name.to_string(),
                // The place and the reason, never the line itself: a robot file named by a
                // shared scenario may be any file (README "Files a scenario may read").
                message: match e.span() {
                    Some(span) => {
                        let before = &text[..span.start.min(text.len())];
                        let line = before.matches('\n').count() + 1;
                        let column =
                            before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                        format!(
                            "not valid TOML at line {line}, column {column}: {}",
                            e.message().trim()
                        )
                    }
                    None => format!("not valid TOML: {}", e.message().trim()),
                },
            })?;
        let spec: RobotSpec =
            serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
                RobotError::Syntax {
                    source_name: source_name.to_string(),
                    message: format!("field `{}`: {}", e.path(), e.inner().message()),
                }
            })?;
        spec.validate(source_name)?;
        Ok(spec)
    }

    /// Whether a TOML text is a robot file rather than a scenario (it has `[[link]]` tables).
    pub fn looks_like_robot_file(text: &str) -> bool {
        text.lines().any(|l| l.trim() == "[[link]]")
    }

    /// Indices of the links whose joints carry motor units, in unit order.
    pub fn motor_links(&self) -> Vec<usize> {
        self.links
            .iter()
            .enumerate()
            .filter(|(_, l)| l.joint.is_some_and(|j| j.motor))
            .map(|(i, _)| i)
            .collect()
    }

    /// The index of a link by name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Number of limbs (the largest limb number).
    pub fn limb_count(&self) -> usize {
        self.links.iter().filter_map(|l| l.limb).max().unwrap_or(0)
    }

    pub(crate) fn validate(&self, source_name: &str) -> Result<(), RobotError> {
        let bad = |field: String, message: String| RobotError::Invalid {
            source_name: source_name.to_string(),
            field,
            message,
        };
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.body_length_m) {
            return Err(bad("body_length_m".into(), "must be a length > 0 m".into()));
        }
        if !self
            .start_rpy_rad
            .iter()
            .all(|a| a.is_finite() && a.abs() <= std::f64::consts::PI)
        {
            return Err(bad(
                "start_rpy_rad".into(),
                format!(
                    "{:?}: each angle must be finite and within ±π rad",
                    self.start_rpy_rad
                ),
            ));
        }
        if self.environment.is_fluid() && !is_zero3(&self.start_rpy_rad) {
            return Err(bad(
                "start_rpy_rad".into(),
                "a fluid robot's root moves in the water's plane: it starts level".into(),
            ));
        }
        match self.environment {
            Environment::Ground {
                gravity_m_s2,
                friction,
                solver_iterations,
                ..
            } => {
                if !(gravity_m_s2.is_finite() && (0.0..=100.0).contains(&gravity_m_s2)) {
                    return Err(bad(
                        "environment.gravity_m_s2".into(),
                        "allowed 0 ≤ value ≤ 100 m/s²".into(),
                    ));
                }
                if !(friction.is_finite() && (0.0..=10.0).contains(&friction)) {
                    return Err(bad(
                        "environment.friction".into(),
                        "allowed 0 ≤ value ≤ 10".into(),
                    ));
                }
                if !(1..=64).contains(&solver_iterations) {
                    return Err(bad(
                        "environment.solver_iterations".into(),
                        "allowed 1 ≤ value ≤ 64".into(),
                    ));
                }
            }
            Environment::Fluid { hydro } => {
                let ok = |v: f64, hi: f64| v.is_finite() && v > 0.0 && v <= hi;
                if !ok(hydro.density_kg_m3, 1e5) {
                    return Err(bad(
                        "environment.hydro.density_kg_m3".into(),
                        "allowed 0 < value ≤ 100000 kg/m³".into(),
                    ));
                }
                if !ok(hydro.drag_coefficient, 10.0) {
                    return Err(bad(
                        "environment.hydro.drag_coefficient".into(),
                        "allowed 0 < value ≤ 10".into(),
                    ));
                }
                if !(1..=64).contains(&hydro.samples_per_face) {
                    return Err(bad(
                        "environment.hydro.samples_per_face".into(),
                        "allowed 1 ≤ value ≤ 64".into(),
                    ));
                }
            }
        }
        if self.links.is_empty() || self.links.len() > MAX_LINKS {
            return Err(bad(
                "link".into(),
                format!(
                    "a robot needs 1 to {MAX_LINKS} links, this has {}",
                    self.links.len()
                ),
            ));
        }
        for (i, l) in self.links.iter().enumerate() {
            self.validate_link(i, l, source_name)?;
        }
        if self.motor_links().is_empty() {
            return Err(bad(
                "link".into(),
                "no joint has a motor unit (`motor = true`)".into(),
            ));
        }
        let limbs = self.limb_count();
        for k in 1..=limbs {
            if !self.links.iter().any(|l| l.limb == Some(k)) {
                return Err(bad(
                    "link.limb".into(),
                    format!("limbs are numbered 1 to {limbs} without gaps: no link has limb {k}"),
                ));
            }
        }
        for (i, d) in self.damages.iter().enumerate() {
            let f = |what: &str| format!("damage[{}].{what}", i + 1);
            if let DamageSpec::ScaleLink { fraction, .. } = d {
                if !(fraction.is_finite() && *fraction > 0.0 && *fraction <= 1.0) {
                    return Err(bad(f("fraction"), "allowed 0 < value ≤ 1".into()));
                }
            }
            let link = d.link();
            let Some(at) = self.link_index(link) else {
                return Err(bad(f("link"), format!("no link is named `{link}`")));
            };
            if matches!(d, DamageSpec::DisableJoint { .. })
                && !self.links[at].joint.is_some_and(|j| j.motor)
            {
                return Err(bad(
                    f("link"),
                    format!("`{link}`'s joint has no motor unit to disable"),
                ));
            }
            if matches!(d, DamageSpec::RemoveLimb { .. }) && at == 0 {
                return Err(bad(
                    f("link"),
                    format!("`{link}` is the root: it cannot be removed"),
                ));
            }
            if self.links[at].limb.is_none() {
                return Err(bad(
                    f("link"),
                    format!("`{link}` belongs to no limb (give it `limb`)"),
                ));
            }
        }
        if self.environment.is_fluid() {
            // What the one engine needs of a swimmer (boxes, hinges about z).
            let n = self.links.len();
            super::compile::compile(
                self,
                &vec![1.0; n],
                &vec![true; n],
                &crate::sim::engine::EngineParams::default(),
            )
            .map_err(|message| bad("link".into(), message))?;
        }
        Ok(())
    }

    /// [`RobotSpec::validate`]'s checks of link `i` (`l`): its name, mass, shapes, inertia, limb
    /// and joint, the error naming the field and the link.
    fn validate_link(&self, i: usize, l: &LinkSpec, source_name: &str) -> Result<(), RobotError> {
        let f = |what: &str| format!("link[{}].{what}", i + 1);
        let bad = |field: String, message: String| RobotError::Invalid {
            source_name: source_name.to_string(),
            field,
            message: format!("{message} (link `{}`)", l.name),
        };
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if l.name.trim().is_empty() || self.links[..i].iter().any(|o| o.name == l.name) {
            return Err(bad(f("name"), "names must be non-empty and unique".into()));
        }
        if !pos(l.mass_kg) {
            return Err(bad(f("mass_kg"), "must be a mass > 0 kg".into()));
        }
        shape_counts(l).map_err(|message| bad(f("shape"), message))?;
        if !l.shapes().all(ShapeSpec::sizes_ok) {
            return Err(bad(f("shape"), "sizes must be finite and > 0 m".into()));
        }
        if let Err((field, message)) = physical_ranges(l) {
            return Err(bad(f(field), message));
        }
        if let Some(i) = l.inertia {
            let ok = i
                .com_m
                .iter()
                .chain(i.inertia_kg_m2.iter())
                .all(|v| v.is_finite())
                && i.inertia_kg_m2[..3].iter().all(|&v| v > 0.0);
            if !ok {
                return Err(bad(
                    f("inertia"),
                    "needs a finite centre of mass and ixx, iyy, izz > 0 kg m²".into(),
                ));
            }
            if !physical_inertia(&i.inertia_kg_m2) {
                return Err(bad(
                    f("inertia"),
                    "no body has this tensor: its principal moments must be > 0 and each at \
                     most the sum of the other two"
                        .into(),
                ));
            }
        }
        if let Some(k) = l.limb {
            if k == 0 {
                return Err(bad(f("limb"), "limbs are numbered from 1".into()));
            }
        }
        match (i, &l.parent, &l.joint) {
            (0, None, None) => {}
            (0, _, _) => {
                return Err(bad(
                    f("parent"),
                    "the first link is the root: no parent, no joint".into(),
                ))
            }
            (_, None, _) => {
                return Err(bad(
                    f("parent"),
                    "only the first link is a root: name this link's parent".into(),
                ))
            }
            (_, Some(_), None) => {
                return Err(bad(
                    f("joint"),
                    "a link with a parent needs its joint".into(),
                ))
            }
            (_, Some(p), Some(j)) => {
                if !self.links[..i].iter().any(|o| &o.name == p) {
                    return Err(bad(
                        f("parent"),
                        format!("`{p}` is not a link listed before this one"),
                    ));
                }
                let norm = j.axis.iter().map(|v| v * v).sum::<f64>().sqrt();
                if !(norm.is_finite() && (norm - 1.0).abs() < 1e-6) {
                    return Err(bad(f("joint.axis"), "must be a unit vector".into()));
                }
                let free = j.range_rad == 0.0 && !j.motor && j.spring.is_some();
                let in_range = j.range_rad.is_finite()
                    && j.range_rad > 0.0
                    && j.range_rad < std::f64::consts::PI;
                if !(free || in_range) {
                    return Err(bad(
                        f("joint.range_rad"),
                        "allowed 0 < value < π (0, no stop, only on a passive joint with a \
                         spring)"
                            .into(),
                    ));
                }
                if let Some(sp) = j.spring {
                    if !self.environment.is_fluid() {
                        return Err(bad(
                            f("joint.spring"),
                            "passive springs are supported on fluid robots (the swimmer's \
                             fin hinge) only"
                                .into(),
                        ));
                    }
                    let ok = [
                        sp.stiffness_nm_per_rad,
                        sp.cubic_nm_per_rad3,
                        sp.damping_nms,
                    ]
                    .iter()
                    .all(|v| v.is_finite() && *v >= 0.0);
                    if !ok {
                        return Err(bad(
                            f("joint.spring"),
                            "stiffness, cubic and damping must be finite and ≥ 0".into(),
                        ));
                    }
                }
                if !(j.centre_rad.is_finite()
                    && j.centre_rad.abs() + j.range_rad < std::f64::consts::PI)
                {
                    return Err(bad(
                        f("joint.centre_rad"),
                        "|centre| + range must stay below π".into(),
                    ));
                }
                if let Err((field, message)) = j.validate_stops() {
                    return Err(bad(f(field), message));
                }
                if let Some(m) = j.muscle {
                    let ok = [m.alpha_nm, m.beta_nm, m.gamma, m.delta_nms]
                        .iter()
                        .all(|v| v.is_finite() && *v > 0.0)
                        && m.k_reflex.is_finite();
                    if !ok {
                        return Err(bad(
                            f("joint.muscle"),
                            "α, β, γ, δ must be finite and > 0".into(),
                        ));
                    }
                }
                if !j
                    .anchor_m
                    .iter()
                    .chain(j.rpy_rad.iter())
                    .all(|v| v.is_finite())
                {
                    return Err(bad(f("joint"), "anchor and rotation must be finite".into()));
                }
            }
        }
        Ok(())
    }
}

/// The built-in robot files (`assets/robots/`), by name: a scenario's `robot_file` may name one.
pub const BUILTIN_ROBOTS: &[(&str, &str)] = &[
    (
        "swimmer",
        include_str!("../../../assets/robots/swimmer.toml"),
    ),
    (
        "quadruped",
        include_str!("../../../assets/robots/quadruped.toml"),
    ),
];

/// A built-in robot file's text by name.
pub fn builtin_robot(name: &str) -> Option<&'static str> {
    BUILTIN_ROBOTS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
}
