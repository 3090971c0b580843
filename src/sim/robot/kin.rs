//! A rapier body's state as a reduced engine mirrors it: pose, velocities, centre of mass and the
//! loads queued on it, in f32 as rapier holds them. Under a reduced engine the mirror is the truth
//! between steps and the rapier bodies are written only when something needs rapier itself
//! (damage refreshing a body's mass): every update here follows rapier's own setters and load
//! accumulators operation for operation, so that once written into the rapier body every word
//! reads back bit for bit, and what reads the mirror sees what it read from rapier before.

use glam::{Quat, Vec3};
use rapier3d::dynamics::RigidBody;
use rapier3d::math::Pose;

/// One body's mirror (see the module's paragraph).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Kin {
    pub(super) pose: Pose,
    pub(super) linvel: Vec3,
    pub(super) angvel: Vec3,
    pub(super) local_com: Vec3,
    pub(super) com: Vec3,
    pub(super) force: Vec3,
    pub(super) torque: Vec3,
}

impl Kin {
    /// At the origin, at rest, unloaded.
    pub(super) const REST: Kin = Kin {
        pose: Pose::IDENTITY,
        linvel: Vec3::ZERO,
        angvel: Vec3::ZERO,
        local_com: Vec3::ZERO,
        com: Vec3::ZERO,
        force: Vec3::ZERO,
        torque: Vec3::ZERO,
    };

    /// Everything rapier holds for `b`.
    pub(super) fn of(b: &RigidBody) -> Kin {
        Kin {
            pose: *b.position(),
            linvel: b.linvel(),
            angvel: b.angvel(),
            local_com: b.local_center_of_mass(),
            com: b.center_of_mass(),
            force: b.user_force(),
            torque: b.user_torque(),
        }
    }

    /// Everything rapier holds for `b` but the queued loads, which stay (they are the next
    /// step's loads to set; after damage has refreshed `b`'s mass properties).
    pub(super) fn reread(&mut self, b: &RigidBody) {
        *self = Kin {
            force: self.force,
            torque: self.torque,
            ..Kin::of(b)
        };
    }

    /// The body frame's origin (m).
    pub(super) fn translation(&self) -> Vec3 {
        self.pose.translation
    }

    /// The body frame's rotation.
    pub(super) fn rotation(&self) -> Quat {
        self.pose.rotation
    }

    /// [`super::body_words`] of the mirror.
    pub(super) fn words(&self) -> [f32; 13] {
        super::pose_words(
            self.translation(),
            self.rotation(),
            self.linvel,
            self.angvel,
        )
    }

    /// rapier's `set_position`, `set_linvel` and `set_angvel` on a dynamic body: each skips a
    /// value equal to the one held, and a new pose moves the world centre of mass with it.
    pub(super) fn set_frame(&mut self, pose: Pose, linvel: Vec3, angvel: Vec3) {
        if self.pose != pose {
            self.pose = pose;
            self.com = pose * self.local_com;
        }
        if self.linvel != linvel {
            self.linvel = linvel;
        }
        if self.angvel != angvel {
            self.angvel = angvel;
        }
    }

    /// rapier's `reset_forces` and `reset_torques` (a load equal to zero, −0 included, is kept).
    pub(super) fn reset_loads(&mut self) {
        if self.force != Vec3::ZERO {
            self.force = Vec3::ZERO;
        }
        if self.torque != Vec3::ZERO {
            self.torque = Vec3::ZERO;
        }
    }

    /// rapier's `add_force` and `add_torque` on a dynamic body, in its arithmetic.
    pub(super) fn add_load(&mut self, force: Vec3, torque: Vec3) {
        if force != Vec3::ZERO {
            self.force += force;
        }
        if torque != Vec3::ZERO {
            self.torque += torque;
        }
    }

    /// rapier's `add_force_at_point` on a dynamic body: force `force_n` (N) at world point
    /// `point_m`, its moment about the centre of mass added to the torque.
    pub(super) fn add_force_at_point(&mut self, force_n: Vec3, point_m: Vec3) {
        if force_n != Vec3::ZERO {
            self.force += force_n;
            self.torque += (point_m - self.com).cross(force_n);
        }
    }

    /// rapier's `velocity_at_point`: the velocity (m/s) of world point `point_m` on the body.
    pub(super) fn velocity_at_point(&self, point_m: Vec3) -> Vec3 {
        self.linvel + self.angvel.cross(point_m - self.com)
    }

    /// Writes the pose and velocities into `b` (not the loads: the next step's are set anew).
    /// Through NaN first: each setter skips a value equal to the one it holds, and +0 equals −0,
    /// so a direct write could keep an older zero's sign; rapier then holds the mirror's bits
    /// exactly, as when it was written every step.
    pub(super) fn write_into(&self, b: &mut RigidBody) {
        let nan = Vec3::splat(f32::NAN);
        b.set_position(Pose::from_parts(nan, self.pose.rotation), false);
        b.set_position(self.pose, false);
        b.set_linvel(nan, false);
        b.set_linvel(self.linvel, false);
        b.set_angvel(nan, false);
        b.set_angvel(self.angvel, false);
    }
}

/// Writes every mirror into its rapier body ([`Kin::write_into`]), `handles[i]` for `mirror[i]`.
pub(super) fn write_all(
    mirror: &[Kin],
    handles: &[rapier3d::dynamics::RigidBodyHandle],
    bodies: &mut rapier3d::dynamics::RigidBodySet,
) {
    for (m, &h) in mirror.iter().zip(handles) {
        m.write_into(&mut bodies[h]);
    }
}

/// Whether every word of every mirror is finite: the sum of w·0 over all of them is zero exactly
/// then, in any order (a NaN or an infinity makes it NaN), and it needs no branch per word.
pub(super) fn all_finite(mirror: &[Kin]) -> bool {
    mirror
        .iter()
        .map(|m| m.words().iter().map(|w| w * 0.0).sum::<f32>())
        .sum::<f32>()
        == 0.0
}
