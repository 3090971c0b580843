//! Quasi-steady hydrodynamics for bodies moving in a plane (SPEC §4 marks the model a [choice]).
//!
//! rapier has no fluid. Each box face whose normal lies in the plane of motion is split into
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

/// The in-plane faces of a box `[x0, x1] × [−hy, hy] × [−hz, hz]` (body frame), cut into strips.
///
/// `faces` selects which faces are wetted: bit 0 = −x, 1 = +x, 2 = −y, 3 = +y.
pub fn box_strips(
    x0: f32,
    x1: f32,
    hy: f32,
    hz: f32,
    faces: u8,
    params: &HydroParams,
) -> Vec<Strip> {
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
    strips
}

/// Total fluid force and torque (about `com_world`) on a body with world pose
/// (`translation`, `rotation`), linear velocity `linvel` at its centre of mass and angular
/// velocity `angvel`.
#[inline]
pub fn body_load(
    strips: &[Strip],
    translation: Vec3,
    rotation: glam::Quat,
    com_world: Vec3,
    linvel: Vec3,
    angvel: Vec3,
) -> (Vec3, Vec3) {
    let mut force = Vec3::ZERO;
    let mut torque = Vec3::ZERO;
    let m = glam::Mat3::from_quat(rotation);
    let origin = translation - com_world;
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
