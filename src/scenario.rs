//! Scenarios: which robot, controller parameters, toggles, timed damage, seed and duration,
//! read from TOML (`assets/*.toml`) with command-line overrides, and validated.
//!
//! A scenario file only lists what differs from the robot's defaults. Loading merges, in order,
//! the defaults, the file and each `--set key=value`, then deserialises with unknown keys refused
//! and checks every range. Every error names the source, the field and what is allowed. Parsing is
//! pure; reading files is the caller's.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::sim::error::ConfigError;
use crate::sim::neural::ControllerParams;
use crate::sim::robot::quadruped::{QuadrupedParams, N_JOINTS, N_LEGS};
use crate::sim::robot::swimmer::{SwimmerParams, N_ARMS};
use crate::sim::robot::RobotKind;

/// A damage (or repair) to the body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Damage {
    /// Set the fin of `arm` (1–4) to `fraction` of its length (paper: 0.1).
    ShortenFin {
        /// Arm number, 1–4.
        arm: usize,
        /// New length as a fraction of the full length, in (0, 1].
        fraction: f64,
    },
    /// Remove `arm` (1–4) and its fin.
    RemoveArm {
        /// Arm number, 1–4.
        arm: usize,
    },
    /// Re-attach a removed `arm` (1–4).
    RestoreArm {
        /// Arm number, 1–4.
        arm: usize,
    },
    /// Quadruped: switch off both muscles of `joint` (1–8; 2·leg − 1 is a hip, 2·leg its knee).
    DisableJoint {
        /// Joint number, 1–8.
        joint: usize,
    },
    /// Quadruped: switch a joint's muscles back on.
    EnableJoint {
        /// Joint number, 1–8.
        joint: usize,
    },
    /// Quadruped: set lower leg `leg` (1–4) to `fraction` of its length.
    ShortenLowerLeg {
        /// Leg number, 1–4 (front-left, front-right, rear-left, rear-right).
        leg: usize,
        /// New length as a fraction of the full length, in (0, 1].
        fraction: f64,
    },
}

/// A damage at a given cycle (0 = at the start).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamageEvent {
    /// When, in oscillator cycles from the start.
    pub at_cycle: f64,
    /// What.
    pub damage: Damage,
}

/// A complete, validated description of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name (the file stem for files in `assets/`).
    pub name: String,
    /// One line for people.
    pub description: String,
    /// Which robot.
    pub robot: RobotKind,
    /// RNG seed of the initial neural state.
    pub seed: u64,
    /// Run length in oscillator cycles.
    pub cycles: f64,
    /// Controller parameters and toggles.
    pub controller: ControllerParams,
    /// Swimmer body (used when `robot = "swimmer"`).
    pub swimmer: SwimmerParams,
    /// Quadruped body (used when `robot = "quadruped"`).
    pub quadruped: QuadrupedParams,
    /// Timed damage, sorted by cycle on load.
    pub events: Vec<DamageEvent>,
}

/// Why a scenario could not be loaded.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// Not valid TOML.
    #[error("{source_name}: not valid TOML: {message}")]
    Syntax {
        /// File or scenario name.
        source_name: String,
        /// Parser message.
        message: String,
    },
    /// Unknown key or wrong type.
    #[error("{source_name}: field `{field}`: {message}")]
    Field {
        /// File or scenario name.
        source_name: String,
        /// Dotted field path.
        field: String,
        /// What is wrong and, for unknown keys, what is allowed.
        message: String,
    },
    /// A value outside its range.
    #[error("{source_name}: {error}")]
    Range {
        /// File or scenario name.
        source_name: String,
        /// Which field and range.
        error: ConfigError,
    },
    /// A `--set` that is not `key=value`.
    #[error("--set `{0}`: expected key=value, e.g. controller.mu_c=0.3")]
    BadOverride(String),
}

/// The scenarios shipped in `assets/`, built into the binary (so the web build has them too).
pub const BUILTIN: &[(&str, &str)] = &[
    ("swimmer", include_str!("../assets/swimmer.toml")),
    (
        "swimmer-damaged-fin",
        include_str!("../assets/swimmer-damaged-fin.toml"),
    ),
    (
        "swimmer-three-arms",
        include_str!("../assets/swimmer-three-arms.toml"),
    ),
    ("quadruped", include_str!("../assets/quadruped.toml")),
    (
        "quadruped-no-sam",
        include_str!("../assets/quadruped-no-sam.toml"),
    ),
];

/// The text of a built-in scenario.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

impl Scenario {
    /// Steps a whole run takes: `cycles` oscillator cycles at the controller's τ, rounded.
    pub fn total_steps(&self) -> u64 {
        (self.cycles * self.controller.cycle_s() / crate::sim::DT_S).round() as u64
    }

    /// The robot's defaults: 2000 cycles, seed 1, no damage.
    pub fn defaults(robot: RobotKind) -> Self {
        Self {
            name: robot.name().to_string(),
            description: String::new(),
            robot,
            seed: 1,
            cycles: 2000.0,
            controller: match robot {
                RobotKind::Swimmer => ControllerParams::swimmer(),
                RobotKind::Quadruped => ControllerParams::quadruped(),
            },
            swimmer: SwimmerParams::default(),
            quadruped: QuadrupedParams::default(),
            events: Vec::new(),
        }
    }

    /// Parses scenario TOML `text` from `source_name`, applies `overrides` (`key=value`, the value
    /// in TOML syntax, bare words taken as strings), and validates.
    pub fn parse(
        text: &str,
        source_name: &str,
        overrides: &[String],
    ) -> Result<Self, ScenarioError> {
        let syntax = |e: toml::de::Error| ScenarioError::Syntax {
            source_name: source_name.to_string(),
            message: e.message().to_string(),
        };
        let file: toml::Table = toml::from_str(text).map_err(syntax)?;
        let mut overlay = toml::Value::Table(file);
        for o in overrides {
            let (key, value) = o
                .split_once('=')
                .ok_or_else(|| ScenarioError::BadOverride(o.clone()))?;
            let key = key.trim();
            if key.is_empty() {
                return Err(ScenarioError::BadOverride(o.clone()));
            }
            let value = parse_value(value.trim());
            set_path(&mut overlay, key, value);
        }
        let robot = match overlay.get("robot") {
            None => RobotKind::Swimmer,
            Some(v) => RobotKind::deserialize(v.clone()).map_err(|e| ScenarioError::Field {
                source_name: source_name.to_string(),
                field: "robot".to_string(),
                message: e.to_string(),
            })?,
        };
        let mut base = Self::defaults(robot);
        if let Some(stem) = std::path::Path::new(source_name)
            .file_stem()
            .and_then(|s| s.to_str())
        {
            base.name = stem.to_string();
        }
        let mut merged = toml::Value::try_from(&base).map_err(|e| ScenarioError::Syntax {
            source_name: source_name.to_string(),
            message: e.to_string(),
        })?;
        merge(&mut merged, overlay);
        let mut scenario: Scenario =
            serde_path_to_error::deserialize(merged).map_err(|e| ScenarioError::Field {
                source_name: source_name.to_string(),
                field: e.path().to_string(),
                message: e.inner().to_string(),
            })?;
        scenario
            .events
            .sort_by(|a, b| a.at_cycle.total_cmp(&b.at_cycle));
        scenario.validate().map_err(|error| ScenarioError::Range {
            source_name: source_name.to_string(),
            error,
        })?;
        Ok(scenario)
    }

    /// Checks every range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field: &str, value: f64, ok: bool, allowed: &str| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(ConfigError::OutOfRange {
                    field: field.to_string(),
                    value,
                    allowed: allowed.to_string(),
                })
            }
        };
        range(
            "cycles",
            self.cycles,
            self.cycles > 0.0 && self.cycles <= 1e6,
            "0 < cycles ≤ 1e6",
        )?;
        self.controller.validate("controller.", self.robot.form())?;
        let s = &self.swimmer;
        for (name, v) in [
            ("torso_size_m", s.torso_size_m),
            ("torso_mass_kg", s.torso_mass_kg),
            ("arm_length_m", s.arm_length_m),
            ("arm_width_m", s.arm_width_m),
            ("arm_mass_kg", s.arm_mass_kg),
            ("fin_length_m", s.fin_length_m),
            ("fin_depth_m", s.fin_depth_m),
            ("fin_thickness_m", s.fin_thickness_m),
            ("fin_mass_kg", s.fin_mass_kg),
            ("hydro.density_kg_m3", s.hydro.density_kg_m3),
        ] {
            range(
                &format!("swimmer.{name}"),
                v,
                v > 0.0 && v < 1e4,
                "0 < value < 1e4",
            )?;
        }
        for (name, v) in [
            ("fin_stiffness_nm_per_rad", s.fin_stiffness_nm_per_rad),
            ("fin_cubic_nm_per_rad3", s.fin_cubic_nm_per_rad3),
            ("fin_damping_nms", s.fin_damping_nms),
            (
                "soft_limit_stiffness_nm_per_rad",
                s.soft_limit_stiffness_nm_per_rad,
            ),
            ("soft_limit_damping_nms", s.soft_limit_damping_nms),
            ("hydro.drag_coefficient", s.hydro.drag_coefficient),
        ] {
            range(
                &format!("swimmer.{name}"),
                v,
                (0.0..1e4).contains(&v),
                "0 ≤ value < 1e4",
            )?;
        }
        range(
            "swimmer.joint_limit_rad",
            s.joint_limit_rad,
            s.joint_limit_rad > 0.0 && s.joint_limit_rad < 3.1,
            "0 < joint_limit_rad < 3.1",
        )?;
        let iters = s.solver_iterations as f64;
        range(
            "swimmer.solver_iterations",
            iters,
            (1..=64).contains(&s.solver_iterations),
            "1 ≤ solver_iterations ≤ 64",
        )?;
        for (name, n) in [
            ("pgs_iterations", s.pgs_iterations),
            ("stabilization_iterations", s.stabilization_iterations),
            ("physics_substeps", s.physics_substeps),
        ] {
            range(
                &format!("swimmer.{name}"),
                n as f64,
                (1..=64).contains(&n),
                "1 ≤ value ≤ 64",
            )?;
        }
        range(
            "swimmer.joint_natural_frequency_hz",
            s.joint_natural_frequency_hz,
            s.joint_natural_frequency_hz >= 1.0 && s.joint_natural_frequency_hz <= 1e7,
            "1 ≤ joint_natural_frequency_hz ≤ 1e7",
        )?;
        let samples = s.hydro.samples_per_face as f64;
        range(
            "swimmer.hydro.samples_per_face",
            samples,
            (1..=32).contains(&s.hydro.samples_per_face),
            "1 ≤ samples_per_face ≤ 32",
        )?;
        let q = &self.quadruped;
        for (name, v) in [
            ("torso_radius_m", q.torso_radius_m),
            ("torso_mass_kg", q.torso_mass_kg),
            ("segment_radius_m", q.segment_radius_m),
            ("segment_length_m", q.segment_length_m),
            ("segment_mass_kg", q.segment_mass_kg),
            ("hip_limit_rad", q.hip_limit_rad),
            ("knee_limit_rad", q.knee_limit_rad),
        ] {
            range(
                &format!("quadruped.{name}"),
                v,
                v > 0.0 && v < 1e4,
                "0 < value < 1e4",
            )?;
        }
        range(
            "quadruped.torso_length_m",
            q.torso_length_m,
            q.torso_length_m >= 2.0 * q.torso_radius_m && q.torso_length_m < 1e4,
            "2 × torso_radius_m ≤ torso_length_m < 1e4",
        )?;
        range(
            "quadruped.hip_x_m",
            q.hip_x_m,
            q.hip_x_m >= 0.0 && q.hip_x_m <= 0.5 * q.torso_length_m,
            "0 ≤ hip_x_m ≤ torso_length_m / 2",
        )?;
        range(
            "quadruped.lower_leg_splay_rad",
            q.lower_leg_splay_rad,
            (0.0..1.4).contains(&q.lower_leg_splay_rad),
            "0 ≤ lower_leg_splay_rad < 1.4",
        )?;
        range(
            "quadruped.friction",
            q.friction,
            (0.0..100.0).contains(&q.friction),
            "0 ≤ friction < 100",
        )?;
        range(
            "quadruped.gravity_m_s2",
            q.gravity_m_s2,
            (0.0..1000.0).contains(&q.gravity_m_s2),
            "0 ≤ gravity_m_s2 < 1000",
        )?;
        let qi = q.solver_iterations as f64;
        range(
            "quadruped.solver_iterations",
            qi,
            (1..=64).contains(&q.solver_iterations),
            "1 ≤ solver_iterations ≤ 64",
        )?;
        let robot = self.robot.name();
        for (i, ev) in self.events.iter().enumerate() {
            let f = format!("events[{i}]");
            range(
                &format!("{f}.at_cycle"),
                ev.at_cycle,
                ev.at_cycle >= 0.0,
                "at_cycle ≥ 0",
            )?;
            let fraction_ok = |fraction: f64| {
                range(
                    &format!("{f}.damage.fraction"),
                    fraction,
                    fraction > 0.0 && fraction <= 1.0,
                    "0 < fraction ≤ 1",
                )
            };
            let wrong_robot = |kind: &str, for_robot: &str| ConfigError::Invalid {
                field: format!("{f}.damage.kind"),
                message: format!(
                    "`{kind}` applies to the {for_robot}, but this scenario's robot is the {robot}"
                ),
            };
            match (self.robot, ev.damage) {
                (RobotKind::Swimmer, Damage::ShortenFin { arm, fraction }) => {
                    fraction_ok(fraction)?;
                    range(
                        &format!("{f}.damage.arm"),
                        arm as f64,
                        (1..=N_ARMS).contains(&arm),
                        "arm 1–4",
                    )?;
                }
                (RobotKind::Swimmer, Damage::RemoveArm { arm } | Damage::RestoreArm { arm }) => {
                    range(
                        &format!("{f}.damage.arm"),
                        arm as f64,
                        (1..=N_ARMS).contains(&arm),
                        "arm 1–4",
                    )?;
                }
                (
                    RobotKind::Quadruped,
                    Damage::DisableJoint { joint } | Damage::EnableJoint { joint },
                ) => {
                    range(
                        &format!("{f}.damage.joint"),
                        joint as f64,
                        (1..=N_JOINTS).contains(&joint),
                        "joint 1–8",
                    )?;
                }
                (RobotKind::Quadruped, Damage::ShortenLowerLeg { leg, fraction }) => {
                    fraction_ok(fraction)?;
                    range(
                        &format!("{f}.damage.leg"),
                        leg as f64,
                        (1..=N_LEGS).contains(&leg),
                        "leg 1–4",
                    )?;
                }
                (RobotKind::Swimmer, d) => return Err(wrong_robot(damage_kind(&d), "quadruped")),
                (RobotKind::Quadruped, d) => return Err(wrong_robot(damage_kind(&d), "swimmer")),
            }
        }
        Ok(())
    }
}

fn damage_kind(d: &Damage) -> &'static str {
    match d {
        Damage::ShortenFin { .. } => "shorten_fin",
        Damage::RemoveArm { .. } => "remove_arm",
        Damage::RestoreArm { .. } => "restore_arm",
        Damage::DisableJoint { .. } => "disable_joint",
        Damage::EnableJoint { .. } => "enable_joint",
        Damage::ShortenLowerLeg { .. } => "shorten_lower_leg",
    }
}

fn parse_value(s: &str) -> toml::Value {
    let doc = format!("v = {s}");
    match toml::from_str::<toml::Table>(&doc) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(s.to_string())),
        Err(_) => toml::Value::String(s.to_string()),
    }
}

fn set_path(root: &mut toml::Value, key: &str, value: toml::Value) {
    let mut cur = root;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        if !cur.is_table() {
            *cur = toml::Value::Table(toml::Table::new());
        }
        let Some(table) = cur.as_table_mut() else {
            return;
        };
        if i + 1 == parts.len() {
            table.insert((*part).to_string(), value);
            return;
        }
        cur = table
            .entry((*part).to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    }
}

fn merge(base: &mut toml::Value, overlay: toml::Value) {
    match (base, overlay) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(bv) if bv.is_table() && v.is_table() => merge(bv, v),
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}
