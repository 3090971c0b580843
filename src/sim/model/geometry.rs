//! The geometry and mass of a robot spec, shared by everything built from it: each shape placed
//! in its link's frame at a length fraction (the one description the one engine's contact
//! shapes, rapier's colliders, the scene and the standing height are made from), each link's
//! mass properties (the file's inertia, or its shapes filled uniformly; parry3d's), the links'
//! rest poses, and the inertia, support moment and reach a motor unit's muscle rule reads.

use std::f32::consts::FRAC_PI_2;

use glam::{EulerRot, Quat, Vec3};
use rapier3d::prelude::*;

use super::spec::{RobotSpec, ShapeSpec};
use crate::sim::scene::{SceneMesh, Shape};

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

/// R = Rz(yaw)·Ry(pitch)·Rx(roll) from (roll, pitch, yaw).
pub(crate) fn rpy_quat(rpy: [f64; 3]) -> Quat {
    Quat::from_euler(EulerRot::ZYX, rpy[2] as f32, rpy[1] as f32, rpy[0] as f32)
}

/// A shape's geometry, in f32.
pub(crate) enum Geom {
    Capsule { half_height: f32, radius: f32 },
    Cuboid { half: Vec3 },
    Ball { radius: f32 },
    Cylinder { half_height: f32, radius: f32 },
    Hull { points: Vec<Vec3> },
}

/// One shape of a link at a fraction of the link's length along its x: the one description
/// the collider, the scene and the standing height are all made from.
pub(crate) struct Placed {
    pub(crate) geom: Geom,
    /// Centre (a hull's origin) in the link's frame.
    pub(crate) centre: Vec3,
    /// Rotation in the link's frame.
    pub(crate) rotation: Quat,
    /// Whether the file gave a rotation (the collider gets one only then).
    pub(crate) rotated: bool,
}

/// Shape `shape` of a link whose length along x is scaled by `fraction`: the centre's x scales;
/// so does an extent lying along the link's x (a capsule's or cylinder's length, a box's side);
/// a hull's points scale along the link's x; a ball keeps its size.
pub(crate) fn placed(shape: &ShapeSpec, fraction: f64) -> Placed {
    let f = fraction as f32;
    let o = v3(shape.offset_m());
    let rotation = rpy_quat(shape.rpy_rad());
    let rotated = shape.rpy_rad() != [0.0; 3];
    let centre = Vec3::new(o.x * f, o.y, o.z);
    let along_x = |local: Vec3| (rotation * local).x.abs() > 0.7;
    // A capsule's or cylinder's length scales where it lies along the link's x.
    let length = |half_height_m: f64| half_height_m as f32 * if along_x(Vec3::X) { f } else { 1.0 };
    let geom = match shape {
        ShapeSpec::Capsule {
            half_height_m,
            radius_m,
            ..
        } => Geom::Capsule {
            half_height: length(*half_height_m),
            radius: *radius_m as f32,
        },
        ShapeSpec::Cylinder {
            half_height_m,
            radius_m,
            ..
        } => Geom::Cylinder {
            half_height: length(*half_height_m),
            radius: *radius_m as f32,
        },
        ShapeSpec::Box { half_extents_m, .. } => {
            let h = v3(*half_extents_m);
            let s = |axis: Vec3, v: f32| if along_x(axis) { v * f } else { v };
            Geom::Cuboid {
                half: Vec3::new(s(Vec3::X, h.x), s(Vec3::Y, h.y), s(Vec3::Z, h.z)),
            }
        }
        ShapeSpec::Sphere { radius_m, .. } => Geom::Ball {
            radius: *radius_m as f32,
        },
        ShapeSpec::Hull { points_m, .. } => Geom::Hull {
            points: points_m
                .iter()
                .map(|&p| {
                    if f == 1.0 {
                        return v3(p);
                    }
                    // In the link's frame, scaled along x, and back.
                    let mut q = o + rotation * v3(p);
                    q.x *= f;
                    rotation.inverse() * (q - centre)
                })
                .collect(),
        },
    };
    Placed {
        geom,
        centre,
        rotation,
        rotated,
    }
}

impl Placed {
    /// The rapier shape.
    pub(crate) fn builder(&self) -> ColliderBuilder {
        let b = match &self.geom {
            Geom::Capsule {
                half_height,
                radius,
            } => ColliderBuilder::capsule_x(*half_height, *radius),
            Geom::Cuboid { half } => ColliderBuilder::cuboid(half.x, half.y, half.z),
            Geom::Ball { radius } => ColliderBuilder::ball(*radius),
            // rapier's cylinders lie along y: turned onto x.
            Geom::Cylinder {
                half_height,
                radius,
            } => ColliderBuilder::cylinder(*half_height, *radius),
            Geom::Hull { points } => {
                ColliderBuilder::convex_hull(points).unwrap_or_else(|| ColliderBuilder::ball(0.01))
            }
        };
        let turn = match self.geom {
            Geom::Cylinder { .. } => self.rotation * Quat::from_rotation_z(-FRAC_PI_2),
            _ => self.rotation,
        };
        let b = b.translation(self.centre);
        if self.rotated || matches!(self.geom, Geom::Cylinder { .. }) {
            b.rotation(turn.to_scaled_axis())
        } else {
            b
        }
    }

    /// The volume (m³), to share a link's mass among its shapes.
    pub(crate) fn volume(&self) -> f32 {
        self.builder().build().shape().mass_properties(1.0).mass()
    }

    /// A hull's triangles around the centre of its bounding box (None for other shapes, or points
    /// that span no volume).
    pub(crate) fn hull_mesh(&self) -> Option<SceneMesh> {
        let Geom::Hull { points } = &self.geom else {
            return None;
        };
        let (vertices, faces) = rapier3d::parry::transformation::try_convex_hull(points).ok()?;
        let lo = points.iter().fold(Vec3::INFINITY, |a, &p| a.min(p));
        let hi = points.iter().fold(Vec3::NEG_INFINITY, |a, &p| a.max(p));
        let mid = (hi + lo) * 0.5;
        let soup: Vec<[f32; 3]> = faces
            .iter()
            .flat_map(|f| f.iter().map(|&i| (vertices[i as usize] - mid).to_array()))
            .collect();
        Some(soup.into())
    }

    /// The scene's shape, its centre and rotation in the link's frame (a hull: `mesh`, centred on
    /// its bounding box).
    pub(crate) fn scene(&self, mesh: Option<u16>) -> (Shape, Vec3, Quat) {
        let (shape, centre) = match &self.geom {
            Geom::Capsule {
                half_height,
                radius,
            } => (
                Shape::Capsule {
                    half_height: *half_height,
                    radius: *radius,
                },
                self.centre,
            ),
            Geom::Cuboid { half } => (
                Shape::Cuboid {
                    half_extents: half.to_array(),
                },
                self.centre,
            ),
            Geom::Ball { radius } => (Shape::Sphere { radius: *radius }, self.centre),
            Geom::Cylinder {
                half_height,
                radius,
            } => (
                Shape::Cylinder {
                    half_height: *half_height,
                    radius: *radius,
                },
                self.centre,
            ),
            Geom::Hull { points } => {
                let lo = points.iter().fold(Vec3::INFINITY, |a, &p| a.min(p));
                let hi = points.iter().fold(Vec3::NEG_INFINITY, |a, &p| a.max(p));
                let half_extents = ((hi - lo) * 0.5).to_array();
                (
                    match mesh {
                        Some(mesh) => Shape::Hull { mesh, half_extents },
                        None => Shape::Cuboid { half_extents },
                    },
                    self.centre + self.rotation * ((hi + lo) * 0.5),
                )
            }
        };
        (shape, centre, self.rotation)
    }

    /// The lowest z of the shape when its link is at the pose (t, r).
    pub(crate) fn lowest_z(&self, t: Vec3, r: Quat) -> f32 {
        let c = t + r * self.centre;
        let rot = r * self.rotation;
        match &self.geom {
            Geom::Capsule {
                half_height,
                radius,
            } => {
                let a = rot * Vec3::X * *half_height;
                (c + a).z.min((c - a).z) - radius
            }
            Geom::Cylinder {
                half_height,
                radius,
            } => {
                let axis = rot * Vec3::X;
                let a = axis * *half_height;
                let disc = (1.0 - axis.z * axis.z).max(0.0).sqrt();
                (c + a).z.min((c - a).z) - radius * disc
            }
            Geom::Ball { radius } => c.z - radius,
            Geom::Cuboid { half } => {
                let mut low = f32::INFINITY;
                for sx in [-1.0, 1.0] {
                    for sy in [-1.0, 1.0] {
                        for sz in [-1.0, 1.0] {
                            low = low.min(
                                (c + rot * Vec3::new(sx * half.x, sy * half.y, sz * half.z)).z,
                            );
                        }
                    }
                }
                low
            }
            Geom::Hull { points } => points
                .iter()
                .map(|&p| (c + rot * p).z)
                .fold(f32::INFINITY, f32::min),
        }
    }
}

/// A link's mass properties from its file inertia, scaled with its length `fraction` (mass and
/// inertia by the fraction, the centre of mass along x).
pub(crate) fn link_mass_properties(
    spec: &RobotSpec,
    link: usize,
    fraction: f64,
) -> Option<MassProperties> {
    spec.links[link].inertia?;
    Some(mass_at(spec, link, fraction))
}

/// Each link's parent index (None for the root).
pub(crate) fn parents(spec: &RobotSpec) -> Vec<Option<usize>> {
    spec.links
        .iter()
        .map(|l| l.parent.as_ref().and_then(|p| spec.link_index(p)))
        .collect()
}

/// Each link's pose (translation, rotation) at rest: the root at the origin turned by its
/// `start_rpy_rad`, joints at zero.
pub(crate) fn rest_poses(spec: &RobotSpec) -> Vec<(Vec3, Quat)> {
    let parent_of = parents(spec);
    let mut poses: Vec<(Vec3, Quat)> = Vec::with_capacity(spec.links.len());
    for (i, l) in spec.links.iter().enumerate() {
        let pose = match (parent_of[i], l.joint) {
            (Some(p), Some(j)) => {
                let (pt, pr) = poses[p];
                let mut r = pr * rpy_quat(j.rpy_rad);
                // At rest a joint sits in the middle of its range.
                if j.centre_rad != 0.0 {
                    r *= Quat::from_axis_angle(v3(j.axis).normalize(), j.centre_rad as f32);
                }
                (pt + pr * v3(j.anchor_m), r)
            }
            _ => (Vec3::ZERO, rpy_quat(spec.start_rpy_rad)),
        };
        poses.push(pose);
    }
    poses
}

/// A link's mass properties in its own frame: the file's inertia, or its shapes filled
/// uniformly (the mass spread by volume, as the colliders do).
pub(crate) fn link_mass(spec: &RobotSpec, link: usize) -> MassProperties {
    mass_at(spec, link, 1.0)
}

/// [`link_mass`] at `fraction` of the link's length (and mass), as its colliders are then: the
/// exact tensor of [`inertia_at`], diagonalised at a scale where parry's eigen-solver is sound
/// (it takes any eigenvector for a matrix whose entries are all below ≈ 1e−7, which a small
/// link's inertia at unit density is).
pub(crate) fn mass_at(spec: &RobotSpec, link: usize, fraction: f64) -> MassProperties {
    let (mass, com, inertia) = inertia_at(spec, link, fraction);
    diagonalised(mass, com, inertia)
}

/// Mass properties of a tensor, diagonalised at the scale of its trace (see [`mass_at`]).
fn diagonalised(mass: f32, com: Vec3, inertia: glam::Mat3) -> MassProperties {
    let trace = inertia.x_axis.x + inertia.y_axis.y + inertia.z_axis.z;
    if trace.is_nan() || trace <= 0.0 || !trace.is_finite() {
        return MassProperties::new(com, mass, Vec3::ZERO);
    }
    let mut m = MassProperties::with_inertia_matrix(com, 1.0, inertia * (1.0 / trace));
    m.set_mass(trace, true);
    m.set_mass(mass, false);
    m
}

/// A link's mass (kg), centre of mass and inertia tensor about it (kg·m², in the link's frame)
/// at `fraction` of its length: the file's inertia (mass and tensor scaled by the fraction, the
/// centre of mass along x), or its shapes filled uniformly (the mass spread by volume, as the
/// colliders do), each shape's tensor turned into the link's frame and moved to the common
/// centre of mass. Built from each shape's closed-form (or hull) mass properties computed at a
/// density that makes its inertia of order one, then scaled to its share of the mass, so no
/// eigen-decomposition of a tiny matrix ever decides an axis.
pub(crate) fn inertia_at(spec: &RobotSpec, link: usize, fraction: f64) -> (f32, Vec3, glam::Mat3) {
    let l = &spec.links[link];
    let f = fraction as f32;
    let mass = (l.mass_kg * fraction) as f32;
    if let Some(i) = l.inertia {
        let c = v3(i.com_m);
        let [ixx, iyy, izz, ixy, ixz, iyz] = i.inertia_kg_m2.map(|v| v as f32 * f);
        let m = glam::Mat3::from_cols(
            Vec3::new(ixx, ixy, ixz),
            Vec3::new(ixy, iyy, iyz),
            Vec3::new(ixz, iyz, izz),
        );
        return (mass, Vec3::new(c.x * f, c.y, c.z), m);
    }
    let (com, inertia) = uniform_fill(l.shapes(), mass, fraction);
    (mass, com, inertia)
}

/// `shapes` filled uniformly to `mass` (kg): their centre of mass and the tensor about it, in
/// the link's frame (x scaled by `fraction`, as [`inertia_at`] takes it).
pub(crate) fn uniform_fill<'a>(
    shapes: impl Iterator<Item = &'a ShapeSpec>,
    mass: f32,
    fraction: f64,
) -> (Vec3, glam::Mat3) {
    let shapes: Vec<Placed> = shapes.map(|s| placed(s, fraction)).collect();
    let volumes: Vec<f32> = shapes.iter().map(Placed::volume).collect();
    let total: f32 = volumes.iter().sum();
    // Each shape's share of the mass, its centre of mass and its tensor about that centre.
    let parts: Vec<(f32, Vec3, glam::Mat3)> = shapes
        .iter()
        .zip(&volumes)
        .map(|(p, &vol)| {
            let share = if total > 0.0 {
                vol / total
            } else {
                1.0 / shapes.len() as f32
            };
            let m_s = mass * share;
            let c = p.builder().build();
            let reach = c.shape().compute_local_aabb().half_extents().max_element();
            let unit = 1.0 / (vol.max(1e-30) * (reach * reach).max(1e-30));
            let mp = c.shape().mass_properties(unit).transform_by(c.position());
            let scale = if mp.mass() > 0.0 {
                m_s / mp.mass()
            } else {
                0.0
            };
            (m_s, mp.local_com, mp.reconstruct_inertia_matrix() * scale)
        })
        .collect();
    let com = if mass > 0.0 {
        parts.iter().map(|(m, c, _)| *c * *m).sum::<Vec3>() / mass
    } else {
        shapes.first().map_or(Vec3::ZERO, |p| p.centre)
    };
    let mut inertia = glam::Mat3::ZERO;
    for (m, c, i) in parts {
        let d = c - com;
        let shift = glam::Mat3::from_diagonal(Vec3::splat(d.length_squared()))
            - glam::Mat3::from_cols(d * d.x, d * d.y, d * d.z);
        inertia += i + shift * m;
    }
    (com, inertia)
}

/// The first link below `link` (in file order) on a sprung passive joint.
pub(crate) fn fin_below(spec: &RobotSpec, link: usize) -> Option<usize> {
    carried(spec, link).into_iter().find(|&i| {
        i != link
            && spec.links[i]
                .joint
                .is_some_and(|j| !j.motor && j.spring.is_some())
    })
}

/// The links the joint of `link` carries: `link` and all links below it.
pub(crate) fn carried(spec: &RobotSpec, link: usize) -> Vec<usize> {
    let parent_of = parents(spec);
    let below = |mut i: usize| loop {
        if i == link {
            return true;
        }
        match parent_of[i] {
            Some(up) => i = up,
            None => return false,
        }
    };
    (0..spec.links.len()).filter(|&i| below(i)).collect()
}

/// The moment of inertia (kg m²) the muscles of the joint of `link` turn, at rest: the inertia
/// of what the joint carries (the link and all below it) and of the rest of the robot, each
/// about the joint's axis, combined as the reduced inertia I_c·I_p/(I_c + I_p) of two bodies
/// turned against each other (a leg on a heavy torso: ≈ the leg's; a snake's first joint: ≈
/// the head's).
pub fn joint_inertia_kg_m2(spec: &RobotSpec, link: usize) -> f64 {
    let poses = rest_poses(spec);
    let Some(j) = spec.links[link].joint else {
        return 0.0;
    };
    let (p, r) = poses[link];
    let axis = r * v3(j.axis);
    let about_axis = |i: usize| {
        let (t, q) = poses[i];
        let w = link_mass(spec, i).transform_by(&Pose::from_parts(t, q));
        let arm = (w.local_com - p).cross(axis);
        let spin = axis.dot(w.reconstruct_inertia_matrix() * axis);
        (spin + w.mass() * arm.length_squared()) as f64
    };
    let carried = carried(spec, link);
    let (mut child, mut rest) = (0.0, 0.0);
    for i in 0..spec.links.len() {
        if carried.contains(&i) {
            child += about_axis(i);
        } else {
            rest += about_axis(i);
        }
    }
    if child + rest <= 0.0 {
        return 0.0;
    }
    child * rest / (child + rest)
}

/// The torque (Nm) about the joint of `link`, at rest, of the floor pushing up with
/// `weight_n` at the lowest point of what the joint carries (the centroid of its shapes' lowest
/// points within 1 cm of the lowest): what the joint's muscles must hold for the robot to stand.
pub fn support_moment_nm(spec: &RobotSpec, link: usize, weight_n: f64) -> f64 {
    let poses = rest_poses(spec);
    let Some(j) = spec.links[link].joint else {
        return 0.0;
    };
    let (p, r) = poses[link];
    let axis = r * v3(j.axis);
    let mut lows: Vec<Vec3> = Vec::new();
    for i in carried(spec, link) {
        let (t, q) = poses[i];
        for s in spec.links[i].shapes() {
            let c = placed(s, 1.0).builder().build();
            let aabb = c
                .shape()
                .compute_aabb(&(Pose::from_parts(t, q) * *c.position()));
            lows.push(Vec3::new(
                0.5 * (aabb.mins.x + aabb.maxs.x),
                0.5 * (aabb.mins.y + aabb.maxs.y),
                aabb.mins.z,
            ));
        }
    }
    let low = lows.iter().map(|v| v.z).fold(f32::INFINITY, f32::min);
    let feet: Vec<Vec3> = lows.into_iter().filter(|v| v.z < low + 0.01).collect();
    if feet.is_empty() {
        return 0.0;
    }
    let foot = feet.iter().copied().sum::<Vec3>() / feet.len() as f32;
    let force = Vec3::Z * weight_n as f32;
    ((foot - p).cross(force).dot(axis)).abs() as f64
}

/// A link's centre of mass and inertia tensor about it in its frame (the file's, or its shapes
/// filled uniformly).
pub fn link_inertia(spec: &RobotSpec, link: usize) -> super::spec::InertiaSpec {
    if let Some(i) = spec.links[link].inertia {
        return i;
    }
    let (_, c, t) = inertia_at(spec, link, 1.0);
    super::spec::InertiaSpec {
        com_m: [c.x as f64, c.y as f64, c.z as f64],
        inertia_kg_m2: [
            t.x_axis.x, t.y_axis.y, t.z_axis.z, t.y_axis.x, t.z_axis.x, t.z_axis.y,
        ]
        .map(|v| v as f64),
    }
}

/// How a robot stands in its zero pose on a flat floor: where it touches and where its weight
/// falls.
#[derive(Debug, Clone, PartialEq)]
pub struct Stance {
    /// The points (x, y; m) where its shapes touch the floor: within 1 mm of the lowest.
    pub contacts_m: Vec<[f64; 2]>,
    /// Its centre of mass over the floor (x, y; m).
    pub com_m: [f64; 2],
    /// How far the centre of mass lies inside the support polygon (the contacts' convex hull;
    /// m): negative outside it, or where the contacts span no area (a point, a line): such a
    /// pose tips over.
    pub margin_m: f64,
}

/// The stance of `spec` in its zero pose (joints at rest, the lowest point on the floor): its
/// shapes' floor contacts (each shape's extreme points toward the floor and 0.05 rad around it,
/// so a flat face gives its corners) and its centre of mass.
pub fn stance(spec: &RobotSpec) -> Stance {
    let poses = rest_poses(spec);
    let mut points: Vec<Vec3> = Vec::new();
    let (mut mass, mut moment) = (0.0f64, Vec3::ZERO);
    for (k, (l, &(t, r))) in spec.links.iter().zip(&poses).enumerate() {
        let mp = link_mass(spec, k);
        mass += mp.mass() as f64;
        moment += (t + r * mp.local_com) * mp.mass();
        for sh in l.shapes() {
            let c = placed(sh, 1.0).builder().build();
            let pose = Pose::from_parts(t, r) * *c.position();
            let Some(support) = c.shape().as_support_map() else {
                continue;
            };
            points.push(support.support_point(&pose, -Vec3::Z));
            for k in 0..8 {
                let a = k as f32 * std::f32::consts::FRAC_PI_4;
                let d = Vec3::new(0.05 * a.cos(), 0.05 * a.sin(), -1.0).normalize();
                points.push(support.support_point(&pose, d));
            }
        }
    }
    let low = points.iter().map(|p| p.z).fold(f32::INFINITY, f32::min);
    let contacts: Vec<[f64; 2]> = points
        .iter()
        .filter(|p| p.z <= low + 1e-3)
        .map(|p| [p.x as f64, p.y as f64])
        .collect();
    let com = if mass > 0.0 {
        moment / mass as f32
    } else {
        Vec3::ZERO
    };
    let com_m = [com.x as f64, com.y as f64];
    Stance {
        margin_m: polygon_margin(&contacts, com_m),
        contacts_m: contacts,
        com_m,
    }
}

/// How far `p` lies inside the convex hull of `points` (m; negative outside, and for a hull of
/// no area minus the distance to it).
fn polygon_margin(points: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let hull = convex_hull_2d(points);
    let dist_to_segment = |a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dx * dx + dy * dy;
        let s = if len2 > 0.0 {
            (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        ((p[0] - a[0] - s * dx).powi(2) + (p[1] - a[1] - s * dy).powi(2)).sqrt()
    };
    match hull.len() {
        0 => f64::NEG_INFINITY,
        1 => -dist_to_segment(hull[0], hull[0]),
        2 => -dist_to_segment(hull[0], hull[1]),
        n => {
            // Counter-clockwise: inside where every edge has p on its left.
            let mut inside = true;
            let mut nearest = f64::INFINITY;
            for i in 0..n {
                let (a, b) = (hull[i], hull[(i + 1) % n]);
                let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
                inside &= cross >= 0.0;
                nearest = nearest.min(dist_to_segment(a, b));
            }
            if inside {
                nearest
            } else {
                -nearest
            }
        }
    }
}

/// The convex hull of `points`, counter-clockwise, without collinear points (Andrew's
/// monotone chain); points closer than 0.1 mm count as one.
fn convex_hull_2d(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut pts: Vec<[f64; 2]> = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup_by(|a, b| (a[0] - b[0]).abs() < 1e-4 && (a[1] - b[1]).abs() < 1e-4);
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 1e-12
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// The robot's length along x at rest (m): the extent of its shapes' bounding boxes.
pub fn rest_extent_x_m(spec: &RobotSpec) -> f64 {
    let poses = rest_poses(spec);
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for (l, &(t, r)) in spec.links.iter().zip(&poses) {
        for s in l.shapes() {
            let c = placed(s, 1.0).builder().build();
            let pose = Pose::from_parts(t, r) * *c.position();
            let aabb = c.shape().compute_aabb(&pose);
            lo = lo.min(aabb.mins.x);
            hi = hi.max(aabb.maxs.x);
        }
    }
    (hi - lo).max(0.0) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box link's inertia is the box's on every axis, at full length and shortened: the
    /// paper's fin at 10 % of its length (0.02 × 0.01 × 0.2 m, 37.5 g) turns about its hinge
    /// axis z with I_zz = m(l_x² + l_y²)/12 = 1.5625e−6 kg·m², 80 times less than about x and y
    /// (an axis taken for another would move the swimmer's short fin 80 times too slowly), and
    /// the mass properties handed to rapier hold the same tensor.
    #[test]
    fn a_shortened_box_keeps_its_inertia_on_its_own_axes() {
        let spec = crate::sim::model::paper_robot("swimmer").expect("the paper's swimmer");
        let fin = spec.link_index("fin_4").expect("fin 4");
        for fraction in [1.0f64, 0.5, 0.1] {
            let (m, com, i) = inertia_at(&spec, fin, fraction);
            let (lx, ly, lz) = (0.2 * fraction, 0.01, 0.2);
            let mass = 0.375 * fraction;
            let want = [
                mass * (ly * ly + lz * lz) / 12.0,
                mass * (lx * lx + lz * lz) / 12.0,
                mass * (lx * lx + ly * ly) / 12.0,
            ];
            let got = [i.x_axis.x, i.y_axis.y, i.z_axis.z].map(f64::from);
            for (axis, (g, w)) in got.iter().zip(want).enumerate() {
                assert!(
                    (g / w - 1.0).abs() < 1e-5,
                    "fraction {fraction}, axis {axis}: {g} vs {w}"
                );
            }
            assert!((f64::from(m) / mass - 1.0).abs() < 1e-6);
            assert!((f64::from(com.x) - 0.5 * lx).abs() < 1e-6);
            let off = [i.x_axis.y, i.x_axis.z, i.y_axis.z].map(f32::abs);
            assert!(off.iter().all(|&v| v < 1e-9), "{off:?}");
            let r = mass_at(&spec, fin, fraction).reconstruct_inertia_matrix();
            for (g, w) in [r.x_axis.x, r.y_axis.y, r.z_axis.z].iter().zip(want) {
                assert!(
                    (f64::from(*g) / w - 1.0).abs() < 1e-4,
                    "rapier's: {g} vs {w}"
                );
            }
        }
    }

    /// Two shapes on one link: the tensor is each shape's about the common centre of mass
    /// (parallel axes), with the mass shared by volume.
    #[test]
    fn two_shapes_combine_about_their_common_centre_of_mass() {
        let text = crate::sim::model::spec::builtin_robot("quadruped").expect("shipped");
        let mut spec = crate::sim::model::spec::RobotSpec::parse(text, "q.toml").expect("valid");
        let cube = |x: f64| ShapeSpec::Box {
            half_extents_m: [0.01; 3],
            offset_m: [x, 0.0, 0.0],
            rpy_rad: [0.0; 3],
        };
        let torso = &mut spec.links[0];
        torso.shape = cube(-0.5);
        torso.more_shapes = vec![cube(0.5)];
        torso.mass_kg = 2.0;
        let (m, com, i) = inertia_at(&spec, 0, 1.0);
        assert_eq!(m, 2.0);
        assert!(com.length() < 1e-6, "{com:?}");
        // Two 1 kg cubes 0.5 m either side: about y and z 2·(1·0.5² + 1·0.02²/6).
        let own = 0.02f32 * 0.02 / 6.0;
        assert!((i.x_axis.x - 2.0 * own).abs() < 1e-7, "{}", i.x_axis.x);
        for v in [i.y_axis.y, i.z_axis.z] {
            assert!((v - 2.0 * (0.25 + own)).abs() < 1e-5, "{v}");
        }
    }
}
