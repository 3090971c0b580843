//! The reference engine in water: a fluid robot moved by rapier instead of the one engine, so
//! that the swimmer's physics has an independent solver to be checked against (issue 35). The
//! bodies touch nothing and are held in the plane a fluid robot's hinges turn in (about z): after
//! every rapier step each is projected back into it ([`hold_in_plane`]). Each step of dt is cut into
//! `engine.physics_substeps` rapier steps of dt/n, and before each the loads are evaluated
//! afresh from rapier's state: the same quasi-steady strip drag as the one engine's (the same
//! strips, compiled by [`crate::sim::model::compile`]), each sprung passive hinge's
//! k·φ + k₃·φ³ + c·φ̇, and each muscle's torque linearised about the step's start, τ₀ − K(θ − θ₀)
//! − δ(θ̇ − θ̇₀) (what the one engine integrates implicitly; constant where the muscles are
//! explicit); a push's force is held over the step.

use glam::{Quat, Vec3};
use rapier3d::prelude::*;

use crate::sim::engine::FluidStrip;
use crate::sim::model::compile::strips;
use crate::sim::model::spec::{Environment, RobotSpec, SpringSpec};

/// A sprung passive hinge (a fin's joint).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SprungHinge {
    /// Its link.
    pub link: usize,
    /// The spring.
    pub spring: SpringSpec,
    /// The spring's rest angle (rad, the joint's centre).
    pub centre_rad: f64,
}

/// The fluid loads' state on rapier.
#[derive(Debug, Clone, Default)]
pub(crate) struct RapierFluid {
    /// Rapier steps per step of dt.
    pub substeps: usize,
    /// Each link's strips (link frame) at its present length.
    pub strips: Vec<Vec<FluidStrip>>,
    /// The sprung passive hinges.
    pub springs: Vec<SprungHinge>,
    /// Per unit, from the step's muscle loads: torque τ₀ (Nm), stiffness K (Nm/rad), damping
    /// δ (Nms/rad), and the joint's angle θ₀ and rate θ̇₀ when they were set.
    pub muscle: Vec<[f64; 5]>,
    /// Forces held over the step (a push): body, force (N), world point (m).
    pub held: Vec<(RigidBodyHandle, Vec3, Vec3)>,
    /// Each body's plane: its handle, its height (m) and its rotation at rest, to which
    /// [`hold_in_plane`] brings it back after every rapier step.
    pub plane: Vec<(RigidBodyHandle, f32, Quat)>,
}

impl RapierFluid {
    /// The loads' state of fluid robot `spec` (every link at full length) with `substeps`
    /// rapier steps per step and `n_units` motor units.
    pub(crate) fn new(spec: &RobotSpec, substeps: usize, n_units: usize) -> Self {
        let strips = match &spec.environment {
            Environment::Fluid { hydro } => (0..spec.links.len())
                .map(|i| strips(spec, i, 1.0, hydro).unwrap_or_default())
                .collect(),
            Environment::Ground { .. } => vec![Vec::new(); spec.links.len()],
        };
        let springs = spec
            .links
            .iter()
            .enumerate()
            .filter_map(|(link, l)| {
                let j = l.joint.filter(|j| !j.motor)?;
                Some(SprungHinge {
                    link,
                    spring: j.spring?,
                    centre_rad: j.centre_rad,
                })
            })
            .collect();
        Self {
            substeps: substeps.max(1),
            strips,
            springs,
            muscle: vec![[0.0; 5]; n_units],
            held: Vec::new(),
            plane: Vec::new(),
        }
    }
}

/// Adds the strip drag of `strips` on `body` (still water): a strip whose centre moves into the
/// fluid, v_n = v·n̂ > 0, feels −coeff·v_n²·n̂ at its centre.
pub(crate) fn add_strip_drag(body: &mut RigidBody, strips: &[FluidStrip]) {
    let (t, r) = (body.translation(), *body.rotation());
    for s in strips {
        let p = t + r * Vec3::new(
            s.centre_m.x as f32,
            s.centre_m.y as f32,
            s.centre_m.z as f32,
        );
        let n = r * Vec3::new(s.normal.x as f32, s.normal.y as f32, s.normal.z as f32);
        let v_n = body.velocity_at_point(p).dot(n);
        if v_n > 0.0 {
            body.add_force_at_point(-(s.coeff_kg_m as f32) * v_n * v_n * n, p, false);
        }
    }
}

/// Brings `body` back into its plane after a rapier step: its height to `z_m`, its rotation to
/// the part about z of its turn from `rest`, its velocity along z and its angular velocity about
/// x and y to 0. Every load of a fluid robot lies in the plane, but rapier's hinges, solved in
/// f32, let an out-of-plane mode grow: a damaged swimmer's bodies left the plane by 5e-5 at
/// cycle 50, 9e-3 at cycle 100 and had rolled over by cycle 150 (EXPERIMENTS.md, Stage T6's
/// diagnostic). The projection keeps the reference in the plane the one engine moves in, as
/// locking the axes (which made rapier's hinges diverge) did not.
pub(crate) fn hold_in_plane(body: &mut RigidBody, z_m: f32, rest: Quat) {
    let mut t = body.translation();
    t.z = z_m;
    let turn = *body.rotation() * rest.inverse();
    let about_z = Quat::from_xyzw(0.0, 0.0, turn.z, turn.w);
    let about_z = if about_z.length_squared() > 1e-12 {
        about_z.normalize()
    } else {
        Quat::IDENTITY
    };
    let mut v = body.linvel();
    v.z = 0.0;
    let mut w = body.angvel();
    w.x = 0.0;
    w.y = 0.0;
    body.set_position(Pose::from_parts(t, (about_z * rest).normalize()), false);
    body.set_linvel(v, false);
    body.set_angvel(w, false);
}

/// The torque of a sprung hinge at angle `phi_rad` from its rest and rate `phi_dot_rad_s` (Nm).
pub(crate) fn spring_torque_nm(s: &SpringSpec, phi_rad: f64, phi_dot_rad_s: f64) -> f64 {
    -(s.stiffness_nm_per_rad * phi_rad
        + s.cubic_nm_per_rad3 * phi_rad * phi_rad * phi_rad
        + s.damping_nms * phi_dot_rad_s)
}

/// A muscle's torque at (θ, θ̇) from its linearisation `[τ₀, K, δ, θ₀, θ̇₀]` (Nm).
pub(crate) fn muscle_torque_nm(m: &[f64; 5], theta_rad: f64, theta_dot_rad_s: f64) -> f64 {
    m[0] - m[1] * (theta_rad - m[3]) - m[2] * (theta_dot_rad_s - m[4])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spring_and_the_muscle_linearisation_have_the_signs_of_a_restoring_load() {
        let s = SpringSpec {
            stiffness_nm_per_rad: 0.1,
            cubic_nm_per_rad3: 1.0,
            damping_nms: 0.05,
        };
        assert!((spring_torque_nm(&s, 0.5, 0.0) - -(0.05 + 0.125)).abs() < 1e-12);
        assert!((spring_torque_nm(&s, 0.0, 2.0) - -0.1).abs() < 1e-12);
        let m = [0.3, 2.0, 0.1, 0.2, 1.0];
        assert_eq!(muscle_torque_nm(&m, 0.2, 1.0), 0.3);
        assert!((muscle_torque_nm(&m, 0.3, 1.0) - 0.1).abs() < 1e-12);
        assert!((muscle_torque_nm(&m, 0.2, 2.0) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn a_body_off_its_plane_is_brought_back_keeping_its_motion_in_it() {
        // At rest: height 0.3, turned 0.4 rad about x (a link whose frame is not the world's).
        let rest = Quat::from_rotation_x(0.4);
        let mut set = RigidBodySet::new();
        let h = set.insert(
            RigidBodyBuilder::dynamic()
                .linvel(Vec3::new(1.0, -2.0, 0.5))
                .angvel(Vec3::new(0.3, -0.2, 1.5)),
        );
        // Off the plane: raised, tilted about y and x, and turned 0.7 rad about z.
        let turned = Quat::from_rotation_z(0.7) * rest;
        let tilted = Quat::from_rotation_y(0.05) * Quat::from_rotation_x(0.02) * turned;
        set[h].set_position(Pose::from_parts(Vec3::new(0.5, 0.6, 0.31), tilted), false);
        hold_in_plane(&mut set[h], 0.3, rest);
        let b = &set[h];
        assert_eq!(b.translation(), Vec3::new(0.5, 0.6, 0.3));
        assert_eq!(b.linvel(), Vec3::new(1.0, -2.0, 0.0));
        assert_eq!(b.angvel(), Vec3::new(0.0, 0.0, 1.5));
        // What is left of its turn from rest is about z alone, within the tilt's second order.
        let left = *b.rotation() * rest.inverse();
        assert!(left.x.abs() < 1e-6 && left.y.abs() < 1e-6, "{left:?}");
        let (axis, angle) = left.to_axis_angle();
        assert!(
            axis.z > 0.999 && (angle - 0.7).abs() < 2e-3,
            "{axis:?} {angle}"
        );
        assert!(turned.angle_between(*b.rotation()) < 0.06);
    }

    #[test]
    fn only_a_leading_strip_feels_drag() {
        let mut set = RigidBodySet::new();
        let h = set.insert(RigidBodyBuilder::dynamic().linvel(Vec3::new(2.0, 0.0, 0.0)));
        let strip = |nx: f64| FluidStrip {
            centre_m: glam::DVec3::new(0.1 * nx, 0.0, 0.0),
            normal: glam::DVec3::new(nx, 0.0, 0.0),
            coeff_kg_m: 3.0,
        };
        add_strip_drag(&mut set[h], &[strip(1.0), strip(-1.0)]);
        let f = set[h].user_force();
        assert!((f.x - -12.0).abs() < 1e-5 && f.y == 0.0, "{f}");
    }
}
