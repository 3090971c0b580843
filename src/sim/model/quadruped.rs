//! The paper's quadruped (Table 2, eq. A.13) as a spec builder: [`QuadrupedParams`] (the
//! scenario's `quadruped.*` keys) and [`quadruped_spec`], which writes them as a robot file: a
//! capsule torso along x and four legs of two capsule segments in a sprawled posture, on a flat
//! ground with Coulomb friction 1.0 and gravity along −z.
//!
//! Geometry ([choice], the paper gives only sizes, masses and ranges): the hips sit at the torso's
//! surface, ±`hip_x_m` fore and aft of its centre. Each upper leg points straight out sideways,
//! horizontal; its hip joint turns about the vertical (z), swinging the leg fore–aft. Each lower leg
//! hangs from the knee, tilted `lower_leg_splay_rad` outward from vertical (default 0: straight
//! down); its knee joint turns about the fore–aft axis, swinging the foot sideways and up. The
//! wide stance (feet 0.8 m apart across, 0.7 m along) keeps the centre of mass far inside the support
//! polygon, so the robot cannot overturn within the joint ranges (tested). Robot parts collide
//! only with the ground. Unit order: leg 1 front-left, 2 front-right, 3 rear-left, 4 rear-right;
//! unit 2·(leg − 1) is that leg's hip, the next its knee.

use serde::{Deserialize, Serialize};

use crate::sim::muscle::MuscleParams;

/// Number of legs.
pub const N_LEGS: usize = 4;
/// Number of joints (motor units).
pub const N_JOINTS: usize = 2 * N_LEGS;

/// Geometry, masses, ranges, friction and muscles of the quadruped: what [`quadruped_spec`]
/// builds the robot from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QuadrupedParams {
    /// Torso capsule radius (m). Table 2: 0.05.
    pub torso_radius_m: f64,
    /// Torso length, end to end (m). Table 2: 0.9.
    pub torso_length_m: f64,
    /// Torso mass (kg). Table 2: 7.6.
    pub torso_mass_kg: f64,
    /// Leg segment radius (m). Table 2: 0.05.
    pub segment_radius_m: f64,
    /// Leg segment length, joint to joint (m). Table 2: 0.3.
    pub segment_length_m: f64,
    /// Leg segment mass (kg). Table 2: 1.44.
    pub segment_mass_kg: f64,
    /// Hips at ±this along the torso from its centre (m). [choice] 0.35.
    pub hip_x_m: f64,
    /// Lower leg tilt outward from vertical at rest (rad). [choice] 0: the weight then puts no
    /// torque on the knees at rest (with 0.35 rad of splay rapier's knees overshot their stops
    /// by up to 0.3 rad).
    pub lower_leg_splay_rad: f64,
    /// Hip range ±this (rad). Table 2: 0.15π.
    pub hip_limit_rad: f64,
    /// Knee range ±this (rad). Table 2: 0.1π.
    pub knee_limit_rad: f64,
    /// Coulomb friction coefficient. Table 2: 1.0.
    pub friction: f64,
    /// Gravity (m/s²).
    pub gravity_m_s2: f64,
    /// Solver iterations of the reference engine (`engine.kind = "rapier"`), the robot file's
    /// `environment.solver_iterations`. [choice] 2: rapier's cheapest setting whose distribution
    /// of closed-loop speeds over 24 seeds matched 16 iterations' (EXPERIMENTS.md, Stage 0Q2).
    pub solver_iterations: usize,
    /// Muscle constants (Table 2).
    pub muscle: MuscleParams,
}

impl Default for QuadrupedParams {
    fn default() -> Self {
        Self {
            torso_radius_m: 0.05,
            torso_length_m: 0.9,
            torso_mass_kg: 7.6,
            segment_radius_m: 0.05,
            segment_length_m: 0.3,
            segment_mass_kg: 1.44,
            hip_x_m: 0.35,
            lower_leg_splay_rad: 0.0,
            hip_limit_rad: 0.15 * std::f64::consts::PI,
            knee_limit_rad: 0.1 * std::f64::consts::PI,
            friction: 1.0,
            gravity_m_s2: 9.81,
            solver_iterations: 2,
            muscle: MuscleParams::quadruped(),
        }
    }
}

/// The quadruped as a robot file: torso `torso` (a capsule along x), per leg k an upper leg
/// `upper_k` on the hip (a motor joint about the vertical at the torso's surface, ±`hip_x_m`
/// fore and aft) and a lower leg `lower_k` on the knee, and the panel's three handles per leg
/// (lower leg at 50 %, hip off, knee off). `assets/robots/quadruped.toml` is this at the
/// defaults (`chaoslab export quadruped`).
pub fn quadruped_spec(p: &QuadrupedParams) -> super::spec::RobotSpec {
    use super::spec::{DamageSpec, Environment, JointSpec, LinkSpec, RobotSpec, ShapeSpec};
    let half_seg = 0.5 * p.segment_length_m;
    let segment = ShapeSpec::Capsule {
        half_height_m: half_seg,
        radius_m: p.segment_radius_m,
        offset_m: [half_seg, 0.0, 0.0],
        rpy_rad: [0.0; 3],
    };
    let torso = ShapeSpec::Capsule {
        half_height_m: (0.5 * p.torso_length_m - p.torso_radius_m).max(0.0),
        radius_m: p.torso_radius_m,
        offset_m: [0.0; 3],
        rpy_rad: [0.0; 3],
    };
    let mut links = vec![LinkSpec::root("torso", p.torso_mass_kg, torso)];
    let mut damages = Vec::new();
    for leg in 0..N_LEGS {
        let (front, left) = (leg < 2, leg % 2 == 0);
        let k = leg + 1;
        let side = if left { 1.0 } else { -1.0 };
        let (upper, lower) = (format!("upper_{k}"), format!("lower_{k}"));
        let hip = JointSpec::motor(
            [
                if front { p.hip_x_m } else { -p.hip_x_m },
                side * p.torso_radius_m,
                0.0,
            ],
            [0.0, 0.0, side * std::f64::consts::FRAC_PI_2],
            [0.0, 0.0, 1.0],
            p.hip_limit_rad,
        );
        let knee = JointSpec::motor(
            [p.segment_length_m, 0.0, 0.0],
            [
                0.0,
                std::f64::consts::FRAC_PI_2 - p.lower_leg_splay_rad,
                0.0,
            ],
            [0.0, -1.0, 0.0],
            p.knee_limit_rad,
        );
        for (name, parent, joint) in [
            (upper.clone(), "torso".to_string(), hip),
            (lower.clone(), upper.clone(), knee),
        ] {
            links.push(LinkSpec::new(
                name,
                Some(parent),
                p.segment_mass_kg,
                segment.clone(),
                Some(k),
                Some(joint),
            ));
        }
        damages.push(DamageSpec::ScaleLink {
            label: "short".into(),
            link: lower.clone(),
            fraction: 0.5,
        });
        for (label, link) in [("hip off", upper), ("knee off", lower)] {
            damages.push(DamageSpec::DisableJoint {
                label: label.into(),
                link,
            });
        }
    }
    RobotSpec {
        name: "quadruped".into(),
        description: "The Table 2 quadruped".into(),
        body_length_m: p.torso_length_m,
        environment: Environment::Ground {
            gravity_m_s2: p.gravity_m_s2,
            friction: p.friction,
            solver_iterations: p.solver_iterations,
            fixed_root: false,
        },
        start_rpy_rad: [0.0; 3],
        muscle: p.muscle,
        links,
        damages,
    }
}

impl QuadrupedParams {
    /// These parameters with the body of a ground robot file that has the quadruped's exact
    /// shape (that of [`quadruped_spec`], to a relative 1e-9): sizes, masses, hip placement,
    /// splay, ranges, gravity, friction, solver iterations and muscles read from `spec`, the
    /// scenario's `quadruped.*` keys then apply on top. None where the file has another shape
    /// (it then runs as it is).
    pub fn with_body_from(&self, spec: &super::spec::RobotSpec) -> Option<QuadrupedParams> {
        use super::spec::{Environment, ShapeSpec};
        let Environment::Ground {
            gravity_m_s2,
            friction,
            solver_iterations,
            fixed_root: false,
        } = spec.environment
        else {
            return None;
        };
        if spec.links.len() != 1 + N_JOINTS {
            return None;
        }
        let capsule = |i: usize| match spec.links[i].shape {
            ShapeSpec::Capsule {
                half_height_m,
                radius_m,
                ..
            } => Some((half_height_m, radius_m)),
            _ => None,
        };
        let ((torso_half, torso_radius_m), (seg_half, segment_radius_m)) =
            (capsule(0)?, capsule(1)?);
        let (hip, knee) = (spec.links[1].joint?, spec.links[2].joint?);
        let p = QuadrupedParams {
            torso_radius_m,
            torso_length_m: 2.0 * (torso_half + torso_radius_m),
            torso_mass_kg: spec.links[0].mass_kg,
            segment_radius_m,
            segment_length_m: 2.0 * seg_half,
            segment_mass_kg: spec.links[1].mass_kg,
            hip_x_m: hip.anchor_m[0],
            lower_leg_splay_rad: std::f64::consts::FRAC_PI_2 - knee.rpy_rad[1],
            hip_limit_rad: hip.range_rad,
            knee_limit_rad: knee.range_rad,
            friction,
            gravity_m_s2,
            solver_iterations,
            muscle: spec.muscle,
        };
        super::spec::body_from(spec, self, p, quadruped_spec).ok()
    }
}
