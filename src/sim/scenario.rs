//! Scenarios: which robot, controller parameters, toggles, timed damage, seed and duration,
//! read from TOML (`assets/*.toml`) with command-line overrides, and validated.
//!
//! A scenario file only lists what differs from the robot's defaults. Loading merges, in order,
//! the defaults, the file and each `--set key=value`, then deserialises with unknown keys refused
//! and checks every range. Every error names the source, the field and what is allowed. Parsing is
//! pure; reading files is the caller's.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::sim::engine::{EngineKind, EngineParams};
use crate::sim::error::ConfigError;
use crate::sim::model::quadruped::{quadruped_spec, QuadrupedParams, N_JOINTS, N_LEGS};
use crate::sim::model::swimmer::{swimmer_spec, SwimmerParams, N_ARMS};
use crate::sim::neural::ControllerParams;
use crate::sim::robot::{Body, RobotKind};

pub use crate::sim::robot::Damage;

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
    /// The robot file: a built-in robot's name (`swimmer`, `quadruped`: `assets/robots/`) or a
    /// path relative to the scenario file's folder, read by the caller (parsing stays pure) and
    /// attached with [`Scenario::with_robot`]. Its environment sets `robot` (fluid: the swimmer's
    /// controller form; ground: the quadruped's). A file with the swimmer's tree (or the
    /// quadruped's exact shape) is the paper's robot with the file's sizes as the base under
    /// this scenario's `swimmer.*` / `quadruped.*` keys; any other robot runs as the file says.
    /// Either way the one engine moves it ([`Scenario::engine`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_file: Option<String>,
    /// The engine that moves the robot (`engine.kind`: `reduced`, the one engine and the
    /// default, or `rapier`, the reference for ground robots) and its settings.
    #[serde(default)]
    pub engine: EngineParams,
    /// The robot file's contents, once attached.
    #[serde(skip)]
    pub robot_spec: Option<Box<crate::sim::model::spec::RobotSpec>>,
    /// Whether the attached robot file runs as it is (true), or is the paper's robot whose
    /// parameters it gave (false; decided when it is attached).
    #[serde(skip)]
    pub articulated: bool,
    /// The text and overrides this scenario was parsed from, so that a robot file attached
    /// later goes under the scenario's keys, as a built-in one does.
    #[serde(skip)]
    origin: Option<Box<Origin>>,
    /// Timed damage, sorted by cycle on load.
    pub events: Vec<DamageEvent>,
}

/// What a scenario was parsed from.
#[derive(Debug, Clone)]
struct Origin {
    text: String,
    source_name: String,
    overrides: Vec<String>,
}

/// Where a scenario came from is not part of what it is: two scenarios with the same contents
/// are equal whatever text they were read from.
impl PartialEq for Origin {
    fn eq(&self, _: &Self) -> bool {
        true
    }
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
    /// A `--set` that is not `key=value` with a scenario-shaped key.
    #[error("--set `{text}`: {reason}")]
    BadOverride {
        /// The override as given (cut to 80 characters).
        text: String,
        /// What is wrong.
        reason: String,
    },
}

pub use crate::sim::model::spec::{builtin_robot, BUILTIN_ROBOTS};

/// The scenarios shipped in `assets/`, built into the binary (so the web build has them too).
pub const BUILTIN: &[(&str, &str)] = &[
    ("swimmer", include_str!("../../assets/swimmer.toml")),
    (
        "swimmer-damaged-fin",
        include_str!("../../assets/swimmer-damaged-fin.toml"),
    ),
    (
        "swimmer-three-arms",
        include_str!("../../assets/swimmer-three-arms.toml"),
    ),
    ("quadruped", include_str!("../../assets/quadruped.toml")),
    (
        "quadruped-no-sam",
        include_str!("../../assets/quadruped-no-sam.toml"),
    ),
    (
        "quadruped-file",
        include_str!("../../assets/quadruped-file.toml"),
    ),
];

/// The parameter reference (README, "Every parameter"): the validation table of
/// [`crate::sim::limits`] with both robots' defaults, as Markdown.
pub fn parameter_reference() -> String {
    let value = |robot| serde_json::to_value(Scenario::defaults(robot)).unwrap_or_default();
    crate::sim::limits::markdown_table(&value(RobotKind::Swimmer), &value(RobotKind::Quadruped))
}

/// The text of a built-in scenario.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The most steps one run may take (10⁹: about 7 h at the swimmer's step rate).
pub const MAX_STEPS: u64 = 1_000_000_000;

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
            robot_file: None,
            engine: EngineParams::default(),
            robot_spec: None,
            articulated: false,
            origin: None,
            events: Vec::new(),
        }
    }

    /// Attaches a robot file's contents: the scenario is read again with the file's body as the
    /// base under its keys (see [`Scenario::robot_file`]) and checked with it; damage events
    /// must name the file's handles. A scenario built in code keeps its controller, seed,
    /// cycles and events, and takes its body from the file. A parsed scenario changed since it
    /// was parsed is refused (its changes would be lost): attach the robot first.
    pub fn with_robot(
        self,
        spec: crate::sim::model::spec::RobotSpec,
    ) -> Result<Self, ScenarioError> {
        let origin = match self.origin.clone() {
            Some(o) => {
                let again = Self::parse_with(&o.text, &o.source_name, &o.overrides, None)?;
                let unchanged = Self {
                    robot_spec: again.robot_spec.clone(),
                    articulated: again.articulated,
                    ..self.clone()
                } == again;
                if !unchanged {
                    return Err(ScenarioError::Field {
                        source_name: o.source_name.clone(),
                        field: "robot_file".into(),
                        message: "this scenario was changed after it was parsed; attach the \
                                  robot file first (its body goes under the scenario's keys)"
                            .into(),
                    });
                }
                *o
            }
            None => {
                let mut value =
                    toml::Value::try_from(&self).map_err(|e| ScenarioError::Syntax {
                        source_name: self.name.clone(),
                        message: e.to_string(),
                    })?;
                if let Some(t) = value.as_table_mut() {
                    for key in ["swimmer", "quadruped", "robot"] {
                        t.remove(key);
                    }
                }
                Origin {
                    text: toml::to_string(&value).unwrap_or_default(),
                    source_name: self.name.clone(),
                    overrides: Vec::new(),
                }
            }
        };
        Self::parse_with(
            &origin.text,
            &origin.source_name,
            &origin.overrides,
            Some(spec),
        )
    }

    /// Parses scenario TOML `text` from `source_name`, applies `overrides` (`key=value`, the value
    /// in TOML syntax, bare words taken as strings), and validates.
    pub fn parse(
        text: &str,
        source_name: &str,
        overrides: &[String],
    ) -> Result<Self, ScenarioError> {
        let scenario = Self::parse_with(text, source_name, overrides, None)?;
        // A built-in robot file is attached here (its text is part of the program); a path is
        // the caller's to read and attach with `with_robot`.
        let Some(name) = scenario.robot_file.as_deref() else {
            return Ok(scenario);
        };
        let Some(robot_text) = builtin_robot(name) else {
            return Ok(scenario);
        };
        let spec = crate::sim::model::spec::RobotSpec::parse(robot_text, name).map_err(|e| {
            ScenarioError::Field {
                source_name: source_name.to_string(),
                field: "robot_file".into(),
                message: e.to_string(),
            }
        })?;
        Self::parse_with(text, source_name, overrides, Some(spec))
    }

    /// [`Scenario::parse`] with a robot file's body as the base under the scenario's keys.
    fn parse_with(
        text: &str,
        source_name: &str,
        overrides: &[String],
        spec: Option<crate::sim::model::spec::RobotSpec>,
    ) -> Result<Self, ScenarioError> {
        let syntax = |e: toml::de::Error| ScenarioError::Syntax {
            source_name: source_name.to_string(),
            message: match e.span() {
                Some(span) => format!(
                    "{} ({})",
                    e.message().trim_end(),
                    position(text, span.start)
                ),
                None => e.message().trim_end().to_string(),
            },
        };
        let file: toml::Table = toml::from_str(text).map_err(syntax)?;
        if let Some(depth) = too_deep(&file) {
            return Err(ScenarioError::Field {
                source_name: source_name.to_string(),
                field: depth,
                message: format!(
                    "tables nest deeper than {MAX_KEY_PARTS} levels: no scenario key does"
                ),
            });
        }
        let mut overlay = toml::Value::Table(file);
        for o in overrides {
            let bad = |reason: &str| ScenarioError::BadOverride {
                text: o.chars().take(80).collect(),
                reason: reason.to_string(),
            };
            let (key, value) = o
                .split_once('=')
                .ok_or_else(|| bad("expected key=value, e.g. controller.mu_c=0.3"))?;
            let key = key.trim();
            if key.split('.').any(|part| part.trim().is_empty()) {
                return Err(bad(
                    "the key has an empty part: expected key=value, e.g. controller.mu_c=0.3",
                ));
            }
            if key.split('.').count() > MAX_KEY_PARTS {
                return Err(bad(&format!(
                    "the key has {} parts; scenario keys have at most {MAX_KEY_PARTS} (e.g. swimmer.hydro.drag_coefficient)",
                    key.split('.').count()
                )));
            }
            let value = parse_value(value.trim());
            set_path(&mut overlay, key, value);
        }
        let field_error = |field: &str, message: String| ScenarioError::Field {
            source_name: source_name.to_string(),
            field: field.to_string(),
            message,
        };
        let named = match overlay.get("robot") {
            None => None,
            Some(v) => Some(
                RobotKind::deserialize(v.clone())
                    .map_err(|e| field_error("robot", e.to_string()))?,
            ),
        };
        if let Some((key, instead)) = removed_key(&overlay) {
            return Err(field_error(
                &key,
                format!(
                    "was a setting of the hand-built engines, removed on 2026-12-22: every robot \
                     now runs on the one engine; {instead}"
                ),
            ));
        }
        let (mut base, articulated) = Self::base_for(spec.as_ref(), named)
            .map_err(|message| field_error("robot", message))?;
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
        let mut scenario: Scenario = serde_path_to_error::deserialize(merged).map_err(|e| {
            let field = e.path().to_string();
            let overridden = overrides
                .iter()
                .any(|o| o.split_once('=').is_some_and(|(k, _)| k.trim() == field));
            let at = match key_line(text, &field) {
                Some(line) if !overridden => format!(" (line {line})"),
                _ => String::new(),
            };
            ScenarioError::Field {
                source_name: format!("{source_name}{at}"),
                field,
                message: e.inner().to_string(),
            }
        })?;
        scenario
            .events
            .sort_by(|a, b| a.at_cycle.total_cmp(&b.at_cycle));
        if let Some((key, message)) = unused_robot_key(&scenario, &base, articulated) {
            return Err(field_error(&key, message));
        }
        scenario.robot_spec = spec.map(Box::new);
        scenario.articulated = articulated;
        scenario.origin = Some(Box::new(Origin {
            text: text.to_string(),
            source_name: source_name.to_string(),
            overrides: overrides.to_vec(),
        }));
        scenario.validate().map_err(|error| ScenarioError::Range {
            source_name: source_name.to_string(),
            error,
        })?;
        Ok(scenario)
    }

    /// The defaults a scenario's keys go over: the robot's (`named`, or the form a robot file's
    /// environment sets: a contradicting `robot` is the error), with a file of the paper's
    /// robot's tree giving that robot's parameters; and whether the file runs as it is (any other
    /// body).
    fn base_for(
        spec: Option<&crate::sim::model::spec::RobotSpec>,
        named: Option<RobotKind>,
    ) -> Result<(Self, bool), String> {
        let Some(spec) = spec else {
            return Ok((Self::defaults(named.unwrap_or(RobotKind::Swimmer)), false));
        };
        let fluid = spec.environment.is_fluid();
        let form = if fluid {
            RobotKind::Swimmer
        } else {
            RobotKind::Quadruped
        };
        if named.is_some_and(|n| n != form) {
            return Err(format!(
                "the robot file `{}` is a {} robot: its motor units take the {} form \
                 (leave `robot` out, or set robot = \"{}\")",
                spec.name,
                if fluid { "fluid" } else { "ground" },
                form.name(),
                form.name()
            ));
        }
        let mut base = Self::defaults(form);
        // A file with the swimmer's tree (the quadruped's shape) becomes the paper's robot with
        // the file's sizes under the scenario's keys; any other body runs as the file says.
        let articulated = if fluid {
            match base.swimmer.with_body_from(spec) {
                Ok(sw) => {
                    base.swimmer = sw;
                    false
                }
                Err(_) => true,
            }
        } else {
            match base.quadruped.with_body_from(spec) {
                Some(q) => {
                    base.quadruped = q;
                    false
                }
                None => true,
            }
        };
        Ok((base, articulated))
    }

    /// Checks every range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let value = serde_json::to_value(self).map_err(|e| ConfigError::Invalid {
            field: "scenario".into(),
            message: e.to_string(),
        })?;
        crate::sim::limits::check("", &value)?;
        self.controller.validate("controller.", self.robot.form())?;
        let steps = self.cycles * self.controller.cycle_s() / crate::sim::DT_S;
        in_range(
            "cycles",
            self.cycles,
            (1..=MAX_STEPS).contains(&self.total_steps()),
            &format!(
                "a run of 1 to {MAX_STEPS:e} steps: {steps:.3e} steps of dt = {} s at τ = {} s (one cycle is {:.0} steps)",
                crate::sim::DT_S,
                self.controller.tau_s,
                self.controller.cycle_s() / crate::sim::DT_S
            ),
        )?;
        let q = &self.quadruped;
        in_range(
            "quadruped.torso_length_m",
            q.torso_length_m,
            q.torso_length_m >= 2.0 * q.torso_radius_m,
            "2 × torso_radius_m ≤ torso_length_m (a capsule)",
        )?;
        in_range(
            "quadruped.hip_x_m",
            q.hip_x_m,
            q.hip_x_m <= 0.5 * q.torso_length_m,
            "0 ≤ hip_x_m ≤ torso_length_m / 2",
        )?;
        self.validate_body()?;
        if self.events.len() > MAX_EVENTS {
            return Err(ConfigError::Invalid {
                field: "events".into(),
                message: format!(
                    "{} events; at most {MAX_EVENTS} (a damage schedule, not a stream)",
                    self.events.len()
                ),
            });
        }
        for (i, ev) in self.events.iter().enumerate() {
            self.validate_event(i, ev)?;
        }
        Ok(())
    }

    /// The body's engine: the one engine must compile the robot, and rapier read its hinges.
    fn validate_body(&self) -> Result<(), ConfigError> {
        if self.articulated && self.robot_spec.is_none() {
            return Ok(());
        }
        let spec = self.body_spec();
        if self.engine.kind == EngineKind::Rapier {
            // rapier reads a hinge's angle from the bodies' rotations, so past ±π it wraps.
            let wide = spec.links.iter().find(|l| {
                l.joint.is_some_and(|j| {
                    j.stops().is_none_or(|(lo, hi)| {
                        lo <= -std::f64::consts::PI || hi >= std::f64::consts::PI
                    }) && j.motor
                })
            });
            if let Some(l) = wide {
                return Err(ConfigError::Invalid {
                    field: "engine.kind".into(),
                    message: format!(
                        "rapier reads hinge angles within ±π: link `{}`'s joint is continuous or \
                         its stops reach ±π; it runs on the reduced engine (engine.kind = \
                         \"reduced\")",
                        l.name
                    ),
                });
            }
        }
        if !self.articulated {
            // The paper's robot from its parameters: the spec its builder writes must hold.
            spec.validate(self.robot.name())
                .map_err(|e| ConfigError::Invalid {
                    field: self.robot.name().to_string(),
                    message: e.to_string(),
                })?;
        }
        if self.engine.kind == EngineKind::Reduced {
            let n = spec.links.len();
            crate::sim::model::compile::compile(&spec, &vec![1.0; n], &vec![true; n], &self.engine)
                .map_err(|message| ConfigError::Invalid {
                    field: if self.articulated {
                        "robot_file".into()
                    } else {
                        self.robot.name().to_string()
                    },
                    message: format!("{}: {message}", spec.name),
                })?;
        }
        Ok(())
    }

    /// Event `i`: its cycle within the run, and its damage one that this scenario's robot has.
    fn validate_event(&self, i: usize, ev: &DamageEvent) -> Result<(), ConfigError> {
        let robot = self.robot.name();
        let f = format!("events[{i}]");
        in_range(
            &format!("{f}.at_cycle"),
            ev.at_cycle,
            ev.at_cycle >= 0.0 && ev.at_cycle <= self.cycles,
            &format!(
                "0 ≤ at_cycle ≤ cycles ({}): a later event would never be applied",
                self.cycles
            ),
        )?;
        let fraction_ok = |fraction: f64| {
            in_range(
                &format!("{f}.damage.fraction"),
                fraction,
                fraction > 0.0 && fraction <= 1.0,
                "0 < fraction ≤ 1",
            )
        };
        let arm_ok = |arm: usize| {
            in_range(
                &format!("{f}.damage.arm"),
                arm as f64,
                (1..=N_ARMS).contains(&arm),
                "arm 1–4",
            )
        };
        let wrong_robot = |kind: &str, for_robot: &str| ConfigError::Invalid {
            field: format!("{f}.damage.kind"),
            message: format!(
                "`{kind}` applies to the {for_robot}, but this scenario's robot is the {robot}"
            ),
        };
        if let Damage::Handle { handle, .. } = ev.damage {
            match &self.robot_spec {
                Some(spec) => in_range(
                    &format!("{f}.damage.handle"),
                    handle as f64,
                    (1..=spec.damages.len()).contains(&handle),
                    &format!(
                        "handle 1–{} (`{}`'s damage handles)",
                        spec.damages.len(),
                        spec.name
                    ),
                )?,
                // Checked once the robot file is attached.
                None if self.robot_file.is_some() => {}
                None => {
                    return Err(ConfigError::Invalid {
                        field: format!("{f}.damage.kind"),
                        message: "`handle` applies to robots from files (`robot_file`)".into(),
                    })
                }
            }
            return Ok(());
        }
        if self.articulated {
            return Err(ConfigError::Invalid {
                field: format!("{f}.damage.kind"),
                message: format!(
                    "a robot from a file is damaged through its handles (kind = \"handle\"), not `{}`",
                    damage_kind(&ev.damage)
                ),
            });
        }
        match (self.robot, ev.damage) {
            (RobotKind::Swimmer, Damage::ShortenFin { arm, fraction }) => {
                fraction_ok(fraction)?;
                arm_ok(arm)?;
            }
            (RobotKind::Swimmer, Damage::RemoveArm { arm } | Damage::RestoreArm { arm }) => {
                arm_ok(arm)?;
            }
            (
                RobotKind::Quadruped,
                Damage::DisableJoint { joint } | Damage::EnableJoint { joint },
            ) => {
                in_range(
                    &format!("{f}.damage.joint"),
                    joint as f64,
                    (1..=N_JOINTS).contains(&joint),
                    "joint 1–8",
                )?;
            }
            (RobotKind::Quadruped, Damage::ShortenLowerLeg { leg, fraction }) => {
                fraction_ok(fraction)?;
                in_range(
                    &format!("{f}.damage.leg"),
                    leg as f64,
                    (1..=N_LEGS).contains(&leg),
                    "leg 1–4",
                )?;
            }
            (RobotKind::Swimmer, d) => return Err(wrong_robot(damage_kind(&d), "quadruped")),
            (RobotKind::Quadruped, d) => return Err(wrong_robot(damage_kind(&d), "swimmer")),
        }
        Ok(())
    }
}

impl Scenario {
    /// The robot this scenario runs, as a spec: the attached robot file as it is, or the
    /// paper's robot built from this scenario's `swimmer.*` / `quadruped.*` parameters
    /// ([`swimmer_spec`], [`quadruped_spec`]; a file with their tree gave those parameters).
    pub fn body_spec(&self) -> crate::sim::model::spec::RobotSpec {
        match (&self.robot_spec, self.articulated) {
            (Some(spec), true) => (**spec).clone(),
            _ => match self.robot {
                RobotKind::Swimmer => swimmer_spec(&self.swimmer),
                RobotKind::Quadruped => quadruped_spec(&self.quadruped),
            },
        }
    }

    /// The scenario's robot compiled onto its engine, at rest.
    pub fn body(&self) -> Body {
        Body::new(&self.body_spec(), &self.engine)
    }
}

/// The first `swimmer.*` or `quadruped.*` key that `scenario` sets away from `base` (its
/// defaults) where no body reads it: the other paper robot's keys, or either robot's for a
/// robot file that runs as it is. Such a key would be silently ignored, so it is refused.
fn unused_robot_key(
    scenario: &Scenario,
    base: &Scenario,
    articulated: bool,
) -> Option<(String, String)> {
    let sections: &[&str] = match (articulated, scenario.robot) {
        (true, _) => &["swimmer", "quadruped"],
        (false, RobotKind::Swimmer) => &["quadruped"],
        (false, RobotKind::Quadruped) => &["swimmer"],
    };
    for &section in sections {
        let value = |s: &Scenario| match section {
            "swimmer" => serde_json::to_value(&s.swimmer).ok(),
            _ => serde_json::to_value(&s.quadruped).ok(),
        };
        let (Some(now), Some(default)) = (value(scenario), value(base)) else {
            continue;
        };
        if let Some(key) = first_difference(&now, &default, section) {
            let runs = if articulated {
                "this scenario runs a robot file as the file says: change the file instead".into()
            } else {
                format!("this scenario runs the {}", scenario.robot.name())
            };
            return Some((
                key,
                format!("shapes the paper's {section}, and {runs} (the key would be ignored)"),
            ));
        }
    }
    None
}

/// The dotted path of the first leaf where `a` and `b` differ (`prefix.key.sub`).
fn first_difference(a: &serde_json::Value, b: &serde_json::Value, prefix: &str) -> Option<String> {
    match (a, b) {
        (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
            x.iter().find_map(|(k, v)| match y.get(k) {
                Some(w) => first_difference(v, w, &format!("{prefix}.{k}")),
                None => Some(format!("{prefix}.{k}")),
            })
        }
        _ => (a != b).then(|| prefix.to_string()),
    }
}

/// The first key of `overlay` that only the removed hand-built engines read, with what to use
/// instead.
fn removed_key(overlay: &toml::Value) -> Option<(String, &'static str)> {
    const ENGINE: &str = "the engines' settings are the engine.* keys (engine.kind, \
                          engine.physics_substeps, engine.contact_iterations, \
                          engine.contact_tolerance_m_s; rapier's in water: \
                          engine.rapier_iterations)";
    const LIMITS: &str = "the one engine's joints stop hard at their range";
    let sections: [(&str, &[(&str, &'static str)]); 3] = [
        ("", &[("robot_engine", "leave it out")]),
        (
            "swimmer",
            &[
                ("engine", ENGINE),
                ("physics_substeps", ENGINE),
                ("solver_iterations", ENGINE),
                ("pgs_iterations", ENGINE),
                ("stabilization_iterations", ENGINE),
                ("warmstart_joints", ENGINE),
                ("joint_natural_frequency_hz", ENGINE),
                ("joint_model", ENGINE),
                ("fin_spring_model", ENGINE),
                ("joint_limit_mode", LIMITS),
                ("soft_limit_stiffness_nm_per_rad", LIMITS),
                ("soft_limit_damping_nms", LIMITS),
            ],
        ),
        (
            "quadruped",
            &[
                ("engine", ENGINE),
                ("reduced_substeps", ENGINE),
                ("contact_iterations", ENGINE),
                ("contact_tolerance_m_s", ENGINE),
                ("pgs_iterations", ENGINE),
                ("warmstart_joints", ENGINE),
                ("joint_limit_mode", LIMITS),
                ("soft_limit_stiffness_nm_per_rad", LIMITS),
                ("soft_limit_damping_nms", LIMITS),
            ],
        ),
    ];
    for (section, keys) in sections {
        let table = if section.is_empty() {
            overlay.as_table()
        } else {
            overlay.get(section).and_then(|v| v.as_table())
        };
        let Some(table) = table else { continue };
        for (key, instead) in keys {
            if table.contains_key(*key) {
                let name = if section.is_empty() {
                    key.to_string()
                } else {
                    format!("{section}.{key}")
                };
                return Some((name, instead));
            }
        }
    }
    None
}

fn damage_kind(d: &Damage) -> &'static str {
    match d {
        Damage::ShortenFin { .. } => "shorten_fin",
        Damage::RemoveArm { .. } => "remove_arm",
        Damage::RestoreArm { .. } => "restore_arm",
        Damage::DisableJoint { .. } => "disable_joint",
        Damage::EnableJoint { .. } => "enable_joint",
        Damage::ShortenLowerLeg { .. } => "shorten_lower_leg",
        Damage::Handle { .. } => "handle",
    }
}

/// The most dotted parts a key can have (`swimmer.hydro.drag_coefficient` has 3); deeper keys are
/// refused before they are built into nested tables.
pub const MAX_KEY_PARTS: usize = 6;
/// Most damage events one scenario may schedule (each is checked and applied in order).
pub const MAX_EVENTS: usize = 10_000;

/// "line L, column C" of byte `offset` in `text` (both 1-based).
fn position(text: &str, offset: usize) -> String {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    let content: String = text
        .lines()
        .nth(line - 1)
        .unwrap_or("")
        .chars()
        .take(60)
        .collect();
    format!("line {line}, column {column}: `{}`", content.trim_end())
}

/// The line (1-based) where dotted `field` is set in `text`, if it is: a `key =` line in its
/// `[section]` (or a dotted key at the top), else the first line that sets its last part (an
/// inline table, an array of tables).
fn key_line(text: &str, field: &str) -> Option<usize> {
    let last = field.rsplit('.').next()?;
    let mut section = String::new();
    let mut fallback = None;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim_start();
        if let Some(header) = line.strip_prefix('[') {
            let name = header.trim_start_matches('[');
            section = name.split(']').next().unwrap_or("").trim().to_string();
            if section == field {
                return Some(i + 1);
            }
            continue;
        }
        let Some((key, _)) = line.split_once('=') else {
            continue;
        };
        let key = key.trim();
        let full = if section.is_empty() {
            key.to_string()
        } else {
            format!("{section}.{key}")
        };
        if full == field {
            return Some(i + 1);
        }
        if fallback.is_none() && (key == last || line.contains(&format!("{last} ="))) {
            fallback = Some(i + 1);
        }
    }
    fallback
}

/// The dotted path of a table nested more than [`MAX_KEY_PARTS`] deep, if any (walked without
/// recursion, so any depth is safe).
fn too_deep(root: &toml::Table) -> Option<String> {
    let mut stack: Vec<(String, &toml::Table, usize)> = vec![(String::new(), root, 0)];
    while let Some((path, table, depth)) = stack.pop() {
        // A table at depth d holds keys of d + 1 parts.
        if depth >= MAX_KEY_PARTS {
            return Some(path);
        }
        for (k, v) in table {
            let child = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            match v {
                toml::Value::Table(t) => stack.push((child, t, depth + 1)),
                toml::Value::Array(items) => {
                    for item in items {
                        if let toml::Value::Table(t) = item {
                            stack.push((child.clone(), t, depth + 1));
                        }
                    }
                }
                _ => {}
            }
        }
    }
    None
}

/// A `--set` value as the overrides read it: TOML, a bare word taken as a string.
pub(crate) fn parse_value(s: &str) -> toml::Value {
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

/// `Ok` when `ok` holds and `value` is finite, else the out-of-range error naming `field`.
fn in_range(field: &str, value: f64, ok: bool, allowed: &str) -> Result<(), ConfigError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange {
            field: field.to_string(),
            value,
            allowed: allowed.to_string(),
        })
    }
}
