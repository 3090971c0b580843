//! The paper's 4-fin swimmer (Table 2) as a spec builder: [`SwimmerParams`] (the scenario's
//! `swimmer.*` keys) and [`swimmer_spec`], which writes them as a robot file: a cube torso, four
//! arms hinged to its side faces about the plane normal (z), and at each arm tip a fin on a
//! passive hinge with a damped cubic spring; a fluid environment, so the one engine moves it in
//! the x–y plane with the strip drag of [`crate::sim::hydro`].
//!
//! Link frames: an arm's and a fin's origin is the hinge at their root, with local +x pointing
//! outward. Arm k (1–4) points along yaw (k − 1)·π/2. Joint angle θ is the arm's yaw minus the
//! torso's, fin angle φ the fin's yaw minus the arm's, both about +z: the same rotational sense,
//! so that s_l = +φ gives full antagonistic strokes (FINDINGS trap 1).

use serde::{Deserialize, Serialize};

use crate::sim::hydro::HydroParams;
use crate::sim::muscle::MuscleParams;

/// Geometry, masses, passive dynamics, muscles and fluid of the swimmer: what [`swimmer_spec`]
/// builds the robot from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SwimmerParams {
    /// Torso cube edge (m). Table 2: 0.2.
    pub torso_size_m: f64,
    /// Torso mass (kg). Table 2: 1.6.
    pub torso_mass_kg: f64,
    /// Arm length, root to tip (m). Table 2: 0.15.
    pub arm_length_m: f64,
    /// Arm cross-section edge (m). Table 2: 0.075.
    pub arm_width_m: f64,
    /// Arm mass (kg). Table 2: 0.34.
    pub arm_mass_kg: f64,
    /// Fin length, radial (m). Table 2: 0.2.
    pub fin_length_m: f64,
    /// Fin depth, along the plane normal (m). Table 2: 0.2.
    pub fin_depth_m: f64,
    /// Fin thickness (m). [choice] 0.01 (not given).
    pub fin_thickness_m: f64,
    /// Fin mass (kg). Table 2: 0.375.
    pub fin_mass_kg: f64,
    /// Joint range ±this (rad). Table 2: 0.25π.
    pub joint_limit_rad: f64,
    /// Fin hinge spring, linear part (Nm/rad). Table 2: 0.1.
    pub fin_stiffness_nm_per_rad: f64,
    /// Fin hinge spring, cubic part (Nm/rad³). [choice] The paper says "nonlinear"; 1.0, the
    /// reading whose intact-fin SAM gain is the paper's A ≈ 2 (EXPERIMENTS.md, issue 12 Stage 2).
    pub fin_cubic_nm_per_rad3: f64,
    /// Fin hinge damping (Nms/rad). Table 2: 0.045.
    pub fin_damping_nms: f64,
    /// Muscle constants.
    pub muscle: MuscleParams,
    /// Fluid.
    pub hydro: HydroParams,
}

impl Default for SwimmerParams {
    fn default() -> Self {
        Self {
            torso_size_m: 0.2,
            torso_mass_kg: 1.6,
            arm_length_m: 0.15,
            arm_width_m: 0.075,
            arm_mass_kg: 0.34,
            fin_length_m: 0.2,
            fin_depth_m: 0.2,
            fin_thickness_m: 0.01,
            fin_mass_kg: 0.375,
            joint_limit_rad: 0.25 * std::f64::consts::PI,
            fin_stiffness_nm_per_rad: 0.1,
            fin_cubic_nm_per_rad3: 1.0,
            fin_damping_nms: 0.045,
            muscle: MuscleParams::swimmer(),
            hydro: HydroParams::default(),
        }
    }
}

/// Number of arms (motor units).
pub const N_ARMS: usize = 4;

/// The swimmer as a robot file: torso `torso`, arms `arm_1`…`arm_4` (arm k along yaw
/// (k − 1)·π/2, a motor joint about z at the torso's side face), fins `fin_1`…`fin_4` (a passive
/// joint about z at the arm's tip with the fin spring), each arm and fin limb k, and the
/// panel's two handles per arm (fin at 10 %, arm removed). `assets/robots/swimmer.toml` is this
/// at the defaults (`chaoslab export swimmer`).
pub fn swimmer_spec(p: &SwimmerParams) -> super::spec::RobotSpec {
    use super::spec::{
        DamageSpec, Environment, JointSpec, LinkSpec, RobotSpec, ShapeSpec, SpringSpec,
    };
    let h = 0.5 * p.torso_size_m;
    let clean = |v: f64| if v.abs() < 1e-12 { 0.0 } else { v };
    // A box from its root along local x: length, then the y and z edges.
    let bar = |length: f64, y: f64, z: f64| ShapeSpec::Box {
        half_extents_m: [0.5 * length, 0.5 * y, 0.5 * z],
        offset_m: [0.5 * length, 0.0, 0.0],
        rpy_rad: [0.0; 3],
    };
    let torso = ShapeSpec::Box {
        half_extents_m: [h; 3],
        offset_m: [0.0; 3],
        rpy_rad: [0.0; 3],
    };
    let mut links = vec![LinkSpec::root("torso", p.torso_mass_kg, torso)];
    let mut damages = Vec::new();
    for k in 0..N_ARMS {
        // Arm k's yaw (k − 1)·π/2, written in (−π, π] (arm 4 at −π/2).
        let quarter = if k == 3 { -1.0 } else { k as f64 };
        let psi = std::f64::consts::FRAC_PI_2 * quarter;
        let limb = k + 1;
        let (arm, fin) = (format!("arm_{limb}"), format!("fin_{limb}"));
        links.push(LinkSpec::new(
            arm.clone(),
            Some("torso".into()),
            p.arm_mass_kg,
            bar(p.arm_length_m, p.arm_width_m, p.arm_width_m),
            Some(limb),
            Some(JointSpec::motor(
                [clean(h * libm::cos(psi)), clean(h * libm::sin(psi)), 0.0],
                [0.0, 0.0, psi],
                [0.0, 0.0, 1.0],
                p.joint_limit_rad,
            )),
        ));
        let wrist = JointSpec {
            range_rad: 0.0,
            motor: false,
            spring: Some(SpringSpec {
                stiffness_nm_per_rad: p.fin_stiffness_nm_per_rad,
                cubic_nm_per_rad3: p.fin_cubic_nm_per_rad3,
                damping_nms: p.fin_damping_nms,
            }),
            ..JointSpec::motor([p.arm_length_m, 0.0, 0.0], [0.0; 3], [0.0, 0.0, 1.0], 0.0)
        };
        links.push(LinkSpec::new(
            fin.clone(),
            Some(arm.clone()),
            p.fin_mass_kg,
            bar(p.fin_length_m, p.fin_thickness_m, p.fin_depth_m),
            Some(limb),
            Some(wrist),
        ));
        damages.push(DamageSpec::ScaleLink {
            label: "fin 10 %".into(),
            link: fin,
            fraction: 0.1,
        });
        damages.push(DamageSpec::RemoveLimb {
            label: "removed".into(),
            link: arm,
        });
    }
    RobotSpec {
        name: "swimmer".into(),
        description: "The 4-fin swimmer of Table 2".into(),
        body_length_m: p.torso_size_m + 2.0 * (p.arm_length_m + p.fin_length_m),
        environment: Environment::Fluid { hydro: p.hydro },
        start_rpy_rad: [0.0; 3],
        muscle: p.muscle,
        links,
        damages,
    }
}

impl SwimmerParams {
    /// These parameters with the body of a fluid robot file that is the swimmer's tree (that of
    /// [`swimmer_spec`]): sizes, masses, the joint range, the fin spring, the muscles and the
    /// fluid read from `spec`, so the scenario's `swimmer.*` keys apply on top of the file. The
    /// error names the first field where the file is another tree, as (field, message); such a
    /// file runs as it is.
    pub fn with_body_from(
        &self,
        spec: &super::spec::RobotSpec,
    ) -> Result<SwimmerParams, (String, String)> {
        use super::spec::{Environment, ShapeSpec};
        let shape_note = "the swimmer's tree is link 1 a box torso, then \
                          for each of 4 arms an arm box on a motor joint and a fin box on a \
                          sprung passive joint (`chaoslab export swimmer` writes one)";
        let Environment::Fluid { hydro } = spec.environment else {
            return Err((
                "environment.kind".into(),
                "a swimmer lives in `fluid`".into(),
            ));
        };
        if spec.links.len() != 1 + 2 * N_ARMS {
            return Err((
                "link".into(),
                format!("has {} links: {shape_note}", spec.links.len()),
            ));
        }
        let half = |i: usize| match &spec.links[i].shape {
            ShapeSpec::Box { half_extents_m, .. } => Ok(*half_extents_m),
            _ => Err((
                format!("link[{}].shape", i + 1),
                format!("not a box: {shape_note}"),
            )),
        };
        let joint = |i: usize| {
            spec.links[i]
                .joint
                .ok_or_else(|| (format!("link[{}].joint", i + 1), shape_note.to_string()))
        };
        let (torso, arm, fin) = (half(0)?, half(1)?, half(2)?);
        let (shoulder, wrist) = (joint(1)?, joint(2)?);
        let spring = wrist
            .spring
            .ok_or_else(|| ("link[3].joint.spring".to_string(), shape_note.to_string()))?;
        let p = SwimmerParams {
            torso_size_m: 2.0 * torso[0],
            torso_mass_kg: spec.links[0].mass_kg,
            arm_length_m: 2.0 * arm[0],
            arm_width_m: 2.0 * arm[1],
            arm_mass_kg: spec.links[1].mass_kg,
            fin_length_m: 2.0 * fin[0],
            fin_depth_m: 2.0 * fin[2],
            fin_thickness_m: 2.0 * fin[1],
            fin_mass_kg: spec.links[2].mass_kg,
            joint_limit_rad: shoulder.range_rad,
            fin_stiffness_nm_per_rad: spring.stiffness_nm_per_rad,
            fin_cubic_nm_per_rad3: spring.cubic_nm_per_rad3,
            fin_damping_nms: spring.damping_nms,
            muscle: spec.muscle,
            hydro,
        };
        super::spec::body_from(spec, self, p, swimmer_spec)
            .map_err(|(field, what)| (field, format!("{what}: {shape_note}")))
    }
}
