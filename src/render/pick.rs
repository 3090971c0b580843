//! Ray picking against the scene snapshot's shapes: which part of the robot is under the mouse.
//! Pure geometry (no GPU): each shape is tested as its oriented bounding box.

use glam::{Quat, Vec3};

use crate::sim::scene::{Part, Scene, Shape};

/// Distance along the ray to the oriented box (`centre`, `rotation`, `half`), if it is hit.
fn ray_obb(origin: Vec3, dir: Vec3, centre: Vec3, rotation: Quat, half: Vec3) -> Option<f32> {
    let inv = rotation.inverse();
    let o = inv * (origin - centre);
    let d = inv * dir;
    let (mut t0, mut t1) = (0.0f32, f32::INFINITY);
    for k in 0..3 {
        let (ok, dk, hk) = (o[k], d[k], half[k]);
        if dk.abs() < 1e-9 {
            if ok.abs() > hk {
                return None;
            }
        } else {
            let (a, b) = ((-hk - ok) / dk, (hk - ok) / dk);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
            if t0 > t1 {
                return None;
            }
        }
    }
    Some(t0)
}

/// The nearest part hit by the ray (`origin`, unit `dir`), if any.
pub fn pick(scene: &Scene, origin: Vec3, dir: Vec3) -> Option<Part> {
    pick_at(scene, origin, dir).map(|(p, _)| p)
}

/// The nearest part hit by the ray and the distance along it to the hit (m).
pub fn pick_at(scene: &Scene, origin: Vec3, dir: Vec3) -> Option<(Part, f32)> {
    let mut best: Option<(f32, Part)> = None;
    for b in &scene.bodies {
        let half = match b.shape {
            // Thin plates are given a pickable thickness of at least 2 cm.
            Shape::Cuboid { half_extents } => Vec3::from(half_extents).max(Vec3::splat(0.01)),
            Shape::Capsule {
                half_height,
                radius,
            } => Vec3::new(half_height + radius, radius, radius),
            Shape::Sphere { radius } => Vec3::splat(radius),
            Shape::Hull { half_extents, .. } => Vec3::from(half_extents).max(Vec3::splat(0.01)),
            Shape::Cylinder {
                half_height,
                radius,
            } => Vec3::new(half_height, radius, radius),
        };
        if let Some(t) = ray_obb(
            origin,
            dir,
            Vec3::from(b.translation),
            Quat::from_array(b.rotation),
            half,
        ) {
            if best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, b.part));
            }
        }
    }
    best.map(|(t, p)| (p, t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scene::SceneBody;

    #[test]
    fn nearest_box_along_the_ray_is_picked() {
        let body = |part, x: f32| SceneBody {
            part,
            shape: Shape::Cuboid {
                half_extents: [0.1, 0.1, 0.1],
            },
            translation: [x, 0.0, 0.0],
            rotation: [0.0, 0.0, 0.0, 1.0],
            colour: [1.0; 4],
        };
        let scene = Scene {
            bodies: vec![body(Part::Torso, 0.0), body(Part::Tip(2), 1.0)],
            ..Default::default()
        };
        assert_eq!(
            pick(&scene, Vec3::new(5.0, 0.0, 0.0), -Vec3::X),
            Some(Part::Tip(2))
        );
        assert_eq!(
            pick(&scene, Vec3::new(-5.0, 0.0, 0.0), Vec3::X),
            Some(Part::Torso)
        );
        assert_eq!(pick(&scene, Vec3::new(5.0, 1.0, 0.0), -Vec3::X), None);
    }
}
