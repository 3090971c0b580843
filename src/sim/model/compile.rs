//! A robot file ([`RobotSpec`]) compiled into the engine's constant [`Model`]: one engine link
//! per link on the robot (a removed limb's links are left out), in file order (parents first);
//! each hinge about the file's axis with its zero at the file's rest rotation, a hard stop at
//! centre ± range (none where the range is 0), a passive spring where the file has one; each
//! link's mass properties (the file's inertia, or its shapes filled uniformly, both scaled with a
//! damaged link's length fraction) and its shapes as parry3d contact shapes. Damage recompiles:
//! the caller carries the state across by link ([`Compiled::link_of`]).

use glam::{DMat3, DQuat, DVec3, Quat, Vec3};

use super::geometry::{inertia_at, placed, rpy_quat, Geom};
use super::spec::{Environment, RobotSpec, ShapeSpec};
use crate::sim::engine::{
    ContactShape, EngineParams, FluidStrip, Hinge, Link, Model, PlacedShape, RootKind,
};
use crate::sim::hydro::{box_strips, HydroParams};

/// A compiled robot and the map between its links and the file's.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The engine's model.
    pub model: Model,
    /// Each file link's engine link (None for a link off the robot).
    pub link_of: Vec<Option<usize>>,
    /// Each engine link's file link.
    pub spec_of: Vec<usize>,
}

fn d3(v: Vec3) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64)
}

fn dq(q: Quat) -> DQuat {
    DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64).normalize()
}

/// The parry shape of a collider's shape as a contact shape (None for shapes the floor cannot
/// touch as a convex: none of the file's kinds).
fn contact_shape(shape: &rapier3d::geometry::SharedShape) -> Option<ContactShape> {
    if let Some(b) = shape.as_ball() {
        return Some(ContactShape::Ball {
            radius_m: b.radius as f64,
        });
    }
    if let Some(c) = shape.as_capsule() {
        return Some(ContactShape::Capsule {
            a_m: d3(c.segment.a),
            b_m: d3(c.segment.b),
            radius_m: c.radius as f64,
        });
    }
    if let Some(c) = shape.as_cuboid() {
        return Some(ContactShape::Cuboid(*c));
    }
    if let Some(c) = shape.as_cylinder() {
        return Some(ContactShape::Cylinder(*c));
    }
    shape
        .as_convex_polyhedron()
        .map(|h| ContactShape::Hull(h.clone()))
}

/// The fluid's strips on link `i`'s shapes at `fraction` of its length: every box's four side
/// faces (normals in the plane of motion) but a face whose centre sits on the link's joint (it
/// abuts the parent: the swimmer's arm and fin at their hinges), cut into the fluid's strips
/// ([`box_strips`]). A fluid robot's shapes are boxes turned about z only (checked).
pub(crate) fn strips(
    spec: &RobotSpec,
    i: usize,
    fraction: f64,
    hydro: &HydroParams,
) -> Result<Vec<FluidStrip>, String> {
    let l = &spec.links[i];
    let mut out = Vec::new();
    for s in l.shapes() {
        let ShapeSpec::Box { rpy_rad, .. } = s else {
            return Err(format!(
                "link `{}`: a fluid robot's shapes are boxes (the strip drag acts on box faces)",
                l.name
            ));
        };
        if rpy_rad[0] != 0.0 || rpy_rad[1] != 0.0 {
            return Err(format!(
                "link `{}`: a fluid robot's boxes turn about z only (their side faces stay upright)",
                l.name
            ));
        }
        let p = placed(s, fraction);
        let Geom::Cuboid { half } = p.geom else {
            continue;
        };
        let (c, r) = (d3(p.centre), dq(p.rotation));
        let on_joint = |local: DVec3| l.parent.is_some() && (c + r * local).length() < 1e-6;
        let hx = half.x as f64;
        let hy = half.y as f64;
        let mut faces = 0b1111u8;
        for (bit, local) in [
            (0, DVec3::new(-hx, 0.0, 0.0)),
            (1, DVec3::new(hx, 0.0, 0.0)),
            (2, DVec3::new(0.0, -hy, 0.0)),
            (3, DVec3::new(0.0, hy, 0.0)),
        ] {
            if on_joint(local) {
                faces &= !(1u8 << bit);
            }
        }
        for st in box_strips(-half.x, half.x, half.y, half.z, faces, hydro).iter() {
            out.push(FluidStrip {
                centre_m: c + r * d3(st.centre),
                normal: r * d3(st.normal),
                coeff_kg_m: st.coeff as f64,
            });
        }
    }
    Ok(out)
}

/// Compiles `spec` with each link's length fraction `scale` and the links `present`, for
/// `params`: a ground robot's root is free on the floor (welded where the file says
/// `fixed_root`); a fluid robot's is planar (x, y, yaw),
/// with no gravity and no floor, its hinges about z, the fluid's strips on its boxes.
pub fn compile(
    spec: &RobotSpec,
    scale: &[f64],
    present: &[bool],
    params: &EngineParams,
) -> Result<Compiled, String> {
    let (gravity_m_s2, friction, floor, root, hydro) = match spec.environment {
        Environment::Ground {
            gravity_m_s2,
            friction,
            fixed_root,
            ..
        } => {
            let root = if fixed_root {
                RootKind::Fixed
            } else {
                RootKind::Free
            };
            (gravity_m_s2, friction, true, root, None)
        }
        Environment::Fluid { hydro } => (0.0, 0.0, false, RootKind::Planar, Some(hydro)),
    };
    let mut link_of = vec![None; spec.links.len()];
    let mut spec_of = Vec::new();
    let mut links = Vec::new();
    for (i, l) in spec.links.iter().enumerate() {
        if !present.get(i).copied().unwrap_or(true) {
            continue;
        }
        let parent_spec = l.parent.as_ref().and_then(|p| spec.link_index(p));
        let (parent, anchor_m, axis, rest, hinge) = match (parent_spec, l.joint) {
            (None, _) if i == 0 => (0, DVec3::ZERO, DVec3::Z, DQuat::IDENTITY, Hinge::Continuous),
            (Some(p), Some(j)) => {
                let Some(parent) = link_of[p] else {
                    // A child of a removed link is removed too.
                    continue;
                };
                let rest = dq(rpy_quat(j.rpy_rad));
                let axis_j = DVec3::from_array(j.axis);
                let len = axis_j.length();
                if !(len.is_finite() && len > 0.0) {
                    return Err(format!(
                        "link `{}`: its joint axis has no direction",
                        l.name
                    ));
                }
                let axis_p = rest * (axis_j / len);
                if hydro.is_some() && axis_p.cross(DVec3::Z).length() > 1e-9 {
                    return Err(format!(
                        "link `{}`: a fluid robot moves in the horizontal plane, so its joints \
                         turn about z (this one's axis is {:?} in its parent's frame)",
                        l.name,
                        axis_p.to_array()
                    ));
                }
                let stops = j.stops();
                let hinge = match (j.spring, stops) {
                    (Some(sp), _) => Hinge::Sprung {
                        rest_rad: j.centre_rad,
                        stiffness_nm_per_rad: sp.stiffness_nm_per_rad,
                        cubic_nm_per_rad3: sp.cubic_nm_per_rad3,
                        damping_nms: sp.damping_nms,
                        stops_rad: stops,
                    },
                    (None, Some((lower_rad, upper_rad))) => Hinge::Limited {
                        lower_rad,
                        upper_rad,
                    },
                    (None, None) => Hinge::Continuous,
                };
                (parent, DVec3::from_array(j.anchor_m), axis_p, rest, hinge)
            }
            _ => return Err(format!("link `{}` has no parent or no joint", l.name)),
        };
        let fraction = scale.get(i).copied().unwrap_or(1.0);
        let (mass_kg, com, t) = inertia_at(spec, i, fraction);
        let inertia = DMat3::from_cols(d3(t.x_axis), d3(t.y_axis), d3(t.z_axis));
        // A fluid robot has no floor to touch.
        let shapes = l
            .shapes()
            .filter(|_| hydro.is_none())
            .filter_map(|s| {
                let c = placed(s, fraction).builder().build();
                let pos = c.position();
                Some(PlacedShape {
                    shape: contact_shape(c.shared_shape())?,
                    centre_m: d3(pos.translation),
                    rotation: dq(pos.rotation),
                })
            })
            .collect();
        let strips = match &hydro {
            Some(h) => strips(spec, i, fraction, h)?,
            None => Vec::new(),
        };
        link_of[i] = Some(links.len());
        spec_of.push(i);
        links.push(Link {
            parent,
            anchor_m,
            axis,
            rest,
            hinge,
            mass_kg: mass_kg as f64,
            com_m: d3(com),
            inertia_kg_m2: inertia,
            shapes,
            strips,
        });
    }
    let model = Model {
        links,
        root,
        gravity_m_s2,
        floor,
        friction,
        substeps: params.physics_substeps.max(1),
        contact_iterations: params.contact_iterations.max(1),
        contact_tolerance_m_s: params.contact_tolerance_m_s,
    };
    model.check()?;
    Ok(Compiled {
        model,
        link_of,
        spec_of,
    })
}
