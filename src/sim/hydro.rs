//! Quasi-steady hydrodynamics for bodies moving in a plane (SPEC §4 marks the model a [choice]).
//!
//! rapier has no fluid of its own (the reference engine in water applies these strips to its
//! bodies: `robot::rapier_fluid`). Each box face whose normal lies in the plane of motion is split into
//! `samples_per_face` strips along its in-plane edge; a strip whose centre moves *into* the fluid
//! (v_n = v·n̂ > 0) feels a pressure drag F = −½ρ·C_d·A_strip·v_n²·n̂ at the strip centre. Only
//! leading faces are loaded, so a plate moving broadside feels ½ρC_dAv² once, not twice.
//! Distributing the load over strips (rather than one point per face centre) gives every box a
//! rotational drag about its own centre: a face-centre model leaves a spinning torso undamped.
//! Faces with normal ±z see no flow in planar motion and are skipped.

use glam::Vec3;
use serde::{Deserialize, Serialize};

/// Fluid parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HydroParams {
    /// Fluid density ρ (kg/m³). Paper: 1000.
    pub density_kg_m3: f64,
    /// Pressure-drag coefficient of a face (flat plate ≈ 1.0–1.3). [choice] 1.2.
    pub drag_coefficient: f64,
    /// Strips per face (≥ 1). [choice] 4.
    pub samples_per_face: usize,
}

impl Default for HydroParams {
    fn default() -> Self {
        Self {
            density_kg_m3: 1000.0,
            drag_coefficient: 1.2,
            samples_per_face: 4,
        }
    }
}

/// One strip of a face, in the body's local frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strip {
    /// Strip centre (m, body frame).
    pub centre: Vec3,
    /// Outward normal (body frame, unit).
    pub normal: Vec3,
    /// ½ρ·C_d·area (kg/m).
    pub coeff: f32,
}

/// A body's strips, with whether all of them lie in the plane of motion (checked once here, not
/// on every load).
#[derive(Debug, Clone, PartialEq)]
pub struct Strips {
    strips: Vec<Strip>,
    in_plane: bool,
}

impl Strips {
    /// Wraps `strips`.
    pub fn new(strips: Vec<Strip>) -> Self {
        let in_plane = strips
            .iter()
            .all(|s| s.centre.z == 0.0 && s.normal.z == 0.0);
        Self { strips, in_plane }
    }
}

impl std::ops::Deref for Strips {
    type Target = [Strip];
    fn deref(&self) -> &[Strip] {
        &self.strips
    }
}

/// The in-plane faces of a box `[x0, x1] × [−hy, hy] × [−hz, hz]` (body frame), cut into strips.
///
/// `faces` selects which faces are wetted: bit 0 = −x, 1 = +x, 2 = −y, 3 = +y.
pub fn box_strips(x0: f32, x1: f32, hy: f32, hz: f32, faces: u8, params: &HydroParams) -> Strips {
    let n = params.samples_per_face.max(1);
    let half_rho_cd = (0.5 * params.density_kg_m3 * params.drag_coefficient) as f32;
    let depth = 2.0 * hz;
    let mut strips = Vec::with_capacity(4 * n);
    let lx = x1 - x0;
    let ly = 2.0 * hy;
    // ±x faces: strips along y.
    for (bit, x, nx) in [(0u8, x0, -1.0f32), (1u8, x1, 1.0f32)] {
        if faces & (1 << bit) == 0 {
            continue;
        }
        for k in 0..n {
            let y = -hy + ly * (k as f32 + 0.5) / n as f32;
            strips.push(Strip {
                centre: Vec3::new(x, y, 0.0),
                normal: Vec3::new(nx, 0.0, 0.0),
                coeff: half_rho_cd * depth * ly / n as f32,
            });
        }
    }
    // ±y faces: strips along x.
    for (bit, y, ny) in [(2u8, -hy, -1.0f32), (3u8, hy, 1.0f32)] {
        if faces & (1 << bit) == 0 {
            continue;
        }
        for k in 0..n {
            let x = x0 + lx * (k as f32 + 0.5) / n as f32;
            strips.push(Strip {
                centre: Vec3::new(x, y, 0.0),
                normal: Vec3::new(0.0, ny, 0.0),
                coeff: half_rho_cd * depth * lx / n as f32,
            });
        }
    }
    Strips::new(strips)
}

/// Total fluid force and torque (about `com_world`) on a body with world pose
/// (`translation`, `rotation`), linear velocity `linvel` at its centre of mass and angular
/// velocity `angvel`.
#[inline]
pub fn body_load(
    strips: &Strips,
    translation: Vec3,
    rotation: glam::Quat,
    com_world: Vec3,
    linvel: Vec3,
    angvel: Vec3,
) -> (Vec3, Vec3) {
    let m = glam::Mat3::from_quat(rotation);
    let origin = translation - com_world;
    let in_plane = rotation.x == 0.0
        && rotation.y == 0.0
        && origin.z == 0.0
        && linvel.z == 0.0
        && angvel.x == 0.0
        && angvel.y == 0.0
        && strips.in_plane;
    if in_plane {
        planar_load(strips, &m, origin, linvel, angvel.z)
    } else {
        general_load(strips, &m, origin, linvel, angvel)
    }
}

/// [`body_load`]'s loop in 3D.
#[inline]
fn general_load(
    strips: &[Strip],
    m: &glam::Mat3,
    origin: Vec3,
    linvel: Vec3,
    angvel: Vec3,
) -> (Vec3, Vec3) {
    let m = *m;
    let mut force = Vec3::ZERO;
    let mut torque = Vec3::ZERO;
    for s in strips {
        let r = origin + m * s.centre;
        let v = linvel + angvel.cross(r);
        let n = m * s.normal;
        let vn = v.dot(n);
        if vn > 0.0 {
            let f = -s.coeff * vn * vn * n;
            force += f;
            torque += r.cross(f);
        }
    }
    (force, torque)
}

/// [`body_load`] for a body moving in the plane (no out-of-plane pose, velocity or strip): the
/// same products and sums in the same order with the terms that are exactly zero left out, so
/// every in-plane component is bit-identical to the general loop's (only the sign of a zero
/// could differ); the out-of-plane components are +0.
#[inline]
fn planar_load(
    strips: &[Strip],
    m: &glam::Mat3,
    origin: Vec3,
    linvel: Vec3,
    omega: f32,
) -> (Vec3, Vec3) {
    let (mxx, mxy, myx, myy) = (m.x_axis.x, m.x_axis.y, m.y_axis.x, m.y_axis.y);
    let (mut fx, mut fy, mut tz) = (0.0f32, 0.0f32, 0.0f32);
    for s in strips {
        let (cx, cy) = (s.centre.x, s.centre.y);
        let rx = origin.x + (mxx * cx + myx * cy);
        let ry = origin.y + (mxy * cx + myy * cy);
        let vx = linvel.x - ry * omega;
        let vy = linvel.y + omega * rx;
        let (nx0, ny0) = (s.normal.x, s.normal.y);
        let nx = mxx * nx0 + myx * ny0;
        let ny = mxy * nx0 + myy * ny0;
        let vn = vx * nx + vy * ny;
        if vn > 0.0 {
            let k = -s.coeff * vn * vn;
            let (ex, ey) = (k * nx, k * ny);
            fx += ex;
            fy += ey;
            tz += rx * ey - ex * ry;
        }
    }
    (Vec3::new(fx, fy, 0.0), Vec3::new(0.0, 0.0, tz))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    #[test]
    fn plate_broadside_feels_half_rho_cd_a_v2_once() {
        let p = HydroParams::default();
        let strips = box_strips(0.0, 0.2, 0.005, 0.1, 0b1111, &p);
        let (f, _) = body_load(
            &strips,
            Vec3::ZERO,
            Quat::IDENTITY,
            Vec3::new(0.1, 0.0, 0.0),
            Vec3::new(0.0, 0.5, 0.0),
            Vec3::ZERO,
        );
        let expect = 0.5 * 1000.0 * 1.2 * 0.04 * 0.25;
        assert!((f.y + expect as f32).abs() < 1e-4, "{f:?}");
        assert!(f.x.abs() < 1e-6);
    }

    #[test]
    fn the_planar_loop_gives_the_general_loops_in_plane_load_bit_for_bit() {
        // A small deterministic generator: poses, velocities and yaw rates of every sign.
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        let p = HydroParams::default();
        let strips = box_strips(0.0, 0.2, 0.005, 0.1, 0b1110, &p);
        let zero_sign = |v: f32| (v + 0.0).to_bits();
        for _ in 0..2000 {
            let half = 3.0 * next();
            let rot = Quat::from_xyzw(0.0, 0.0, libm::sinf(half), libm::cosf(half));
            let m = glam::Mat3::from_quat(rot);
            let origin = Vec3::new(next(), next(), 0.0);
            let linvel = Vec3::new(next(), next(), 0.0);
            let angvel = Vec3::new(0.0, 0.0, 5.0 * next());
            let (f, t) = general_load(&strips, &m, origin, linvel, angvel);
            let (fp, tp) = planar_load(&strips, &m, origin, linvel, angvel.z);
            assert_eq!(
                [zero_sign(f.x), zero_sign(f.y), zero_sign(t.z)],
                [zero_sign(fp.x), zero_sign(fp.y), zero_sign(tp.z)],
                "{f:?} {t:?} vs {fp:?} {tp:?}"
            );
            assert!(f.z == 0.0 && t.x == 0.0 && t.y == 0.0);
        }
    }

    #[test]
    fn spinning_box_is_damped_by_distributed_drag() {
        let p = HydroParams::default();
        let strips = box_strips(-0.1, 0.1, 0.1, 0.1, 0b1111, &p);
        let (f, t) = body_load(
            &strips,
            Vec3::ZERO,
            Quat::IDENTITY,
            Vec3::ZERO,
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, 2.0),
        );
        assert!(f.length() < 1e-5);
        assert!(t.z < 0.0, "drag opposes the spin: {t:?}");
    }
}
