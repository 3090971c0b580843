//! A plain-data snapshot of what to draw: body poses, shapes and colours, the centre-of-mass
//! trail, the loads for overlays (fluid forces, muscle torques) and the clock. Renderers (window,
//! headless PNG) consume only this.

use glam::Vec3;
use serde::{Deserialize, Serialize};

/// What a body is, for colour and picking.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Part {
    /// The torso.
    Torso,
    /// A proximal link of limb k (0-based): the swimmer's arm, the quadruped's upper leg, any
    /// link of a file robot's limb k but its last.
    Limb(u8),
    /// The distal part of limb k (0-based), what a click damages: the swimmer's fin, the
    /// quadruped's lower leg, the last link of a file robot's limb.
    Tip(u8),
}

/// A drawable shape in the body's drawing frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// A box with these half extents (m).
    Cuboid {
        /// Half extents along local x, y, z (m).
        half_extents: [f32; 3],
    },
    /// A capsule along local x: a cylinder of half length `half_height` capped by hemispheres.
    Capsule {
        /// Half length of the cylindrical part (m).
        half_height: f32,
        /// Radius (m).
        radius: f32,
    },
    /// A ball.
    Sphere {
        /// Radius (m).
        radius: f32,
    },
    /// A cylinder along local x.
    Cylinder {
        /// Half length (m).
        half_height: f32,
        /// Radius (m).
        radius: f32,
    },
    /// A convex hull: triangles `Scene::meshes[mesh]` around the body's translation, within the
    /// box of `half_extents` (picking uses the box).
    Hull {
        /// Index into [`Scene::meshes`].
        mesh: u16,
        /// Half extents of its bounding box in its frame (m).
        half_extents: [f32; 3],
    },
}

/// A triangle soup (three corners per triangle, counter-clockwise seen from outside), in the
/// frame of the scene body that draws it. Shared, not copied, from frame to frame.
pub type SceneMesh = std::sync::Arc<[[f32; 3]]>;

impl Shape {
    /// Half its length along local x (m): a capsule's or cylinder's half height, a box's half
    /// extent, a ball's radius.
    pub fn half_length_x(&self) -> f32 {
        match *self {
            Shape::Cuboid { half_extents } => half_extents[0],
            Shape::Capsule { half_height, .. } | Shape::Cylinder { half_height, .. } => half_height,
            Shape::Sphere { radius } => radius,
            Shape::Hull { half_extents, .. } => half_extents[0],
        }
    }

    /// The radius of a ball about its centre that holds it (m).
    pub fn bounding_radius(&self) -> f32 {
        let norm = |h: [f32; 3]| (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        match *self {
            Shape::Cuboid { half_extents } | Shape::Hull { half_extents, .. } => norm(half_extents),
            Shape::Capsule {
                half_height,
                radius,
            } => half_height + radius,
            Shape::Sphere { radius } => radius,
            Shape::Cylinder {
                half_height,
                radius,
            } => (half_height * half_height + radius * radius).sqrt(),
        }
    }
}

impl Scene {
    /// The radius of a ball about the centre of mass that holds every body (m).
    pub fn reach_m(&self) -> f32 {
        self.bodies
            .iter()
            .map(|b| {
                let d = [0, 1, 2].map(|k| b.translation[k] - self.com[k]);
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() + b.shape.bounding_radius()
            })
            .fold(0.0, f32::max)
    }
}

/// One body of the scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SceneBody {
    /// What it is.
    pub part: Part,
    /// Its shape, centred at `translation`.
    pub shape: Shape,
    /// World position of the shape's centre (m).
    pub translation: [f32; 3],
    /// World orientation (quaternion x, y, z, w).
    pub rotation: [f32; 4],
    /// Linear colour RGBA.
    pub colour: [f32; 4],
}

/// The colour of each limb (and its distal part and its plots): limb 1–8, then again.
pub const ARM_COLOURS: [[f32; 4]; 8] = [
    [0.90, 0.30, 0.25, 1.0],
    [0.25, 0.65, 0.30, 1.0],
    [0.25, 0.45, 0.90, 1.0],
    [0.95, 0.70, 0.15, 1.0],
    [0.65, 0.35, 0.85, 1.0],
    [0.20, 0.75, 0.80, 1.0],
    [0.90, 0.45, 0.65, 1.0],
    [0.55, 0.50, 0.30, 1.0],
];

/// The colour a damaged part is drawn in: its own mixed 70 % toward a mid grey.
pub fn damaged_colour(c: [f32; 4]) -> [f32; 4] {
    let mix = |v: f32| 0.3 * v + 0.7 * 0.42;
    [mix(c[0]), mix(c[1]), mix(c[2]), c[3]]
}

impl Part {
    /// Base colour of a part.
    pub fn colour(self) -> [f32; 4] {
        match self {
            Part::Torso => [0.75, 0.75, 0.78, 1.0],
            Part::Limb(k) => {
                let c = ARM_COLOURS[k as usize % ARM_COLOURS.len()];
                [c[0] * 0.7, c[1] * 0.7, c[2] * 0.7, 1.0]
            }
            Part::Tip(k) => ARM_COLOURS[k as usize % ARM_COLOURS.len()],
        }
    }
}

impl SceneBody {
    /// A scene body from a rapier body whose shape centre sits at `centre_local` in its frame.
    pub fn from_body(
        b: &rapier3d::dynamics::RigidBody,
        part: Part,
        shape: Shape,
        centre_local: Vec3,
    ) -> Self {
        Self::from_pose((b.translation(), *b.rotation()), part, shape, centre_local)
    }

    /// [`Self::from_body`] for a body pose (origin, rotation) held outside rapier.
    pub fn from_pose(
        (origin, r): (Vec3, glam::Quat),
        part: Part,
        shape: Shape,
        centre_local: Vec3,
    ) -> Self {
        let t = origin + r * centre_local;
        Self {
            part,
            shape,
            translation: t.to_array(),
            rotation: r.to_array(),
            colour: part.colour(),
        }
    }

    /// A scene body from a rapier body whose shape sits at `centre_local`, turned by
    /// `rotation_local`, in its frame.
    pub fn from_body_posed(
        b: &rapier3d::dynamics::RigidBody,
        part: Part,
        shape: Shape,
        centre_local: Vec3,
        rotation_local: glam::Quat,
    ) -> Self {
        let mut s = Self::from_body(b, part, shape, centre_local);
        s.rotation = (*b.rotation() * rotation_local).to_array();
        s
    }
}

/// What a load arrow shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LoadKind {
    /// Fluid force on a body (N), drawn from its centre of mass.
    FluidForce,
    /// Muscle torque about a joint axis (Nm), drawn from the joint, right-hand rule.
    JointTorque,
    /// A push from the viewer (N), drawn from the point pushed (always shown while it acts).
    Push,
}

/// One load, in physical units, for an overlay arrow.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Load {
    /// What it is.
    pub kind: LoadKind,
    /// Which body (fluid force) or which limb's joint (torque).
    pub part: Part,
    /// Point of application (m).
    pub origin: [f32; 3],
    /// The force (N) or torque (Nm) vector.
    pub vector: [f32; 3],
}

/// Everything a renderer needs for one frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// The bodies, in a fixed order.
    pub bodies: Vec<SceneBody>,
    /// Robot centre of mass (m).
    pub com: [f32; 3],
    /// Past centre-of-mass positions, oldest first (m), ending at `com`.
    pub trail: Vec<[f32; 3]>,
    /// Fluid forces and muscle torques of the last step.
    pub loads: Vec<Load>,
    /// Simulated time (s).
    pub time_s: f64,
    /// Oscillator cycles elapsed.
    pub cycle: f64,
    /// Whether the robot lives in water (draw a seabed) or on ground (draw a ground grid).
    pub in_water: bool,
    /// The meshes [`Shape::Hull`] bodies name.
    pub meshes: Vec<SceneMesh>,
}
