//! The lab without a window: the running world, the fixed-dt driver that steps it in step with a
//! wall clock it is given, the plots' bounded history, the damage and push marks, the run's
//! tracker, and [`LabCommand`]s with the one [`Lab::apply`] that changes them. The native window,
//! the web page and the tests all drive this; it names no GUI crate and reads no clock (the
//! caller passes one), so `cargo check --no-default-features` builds it.

pub mod link;

use std::collections::VecDeque;

use crate::analysis::classify::{classify, Behaviour, Thresholds};
use crate::analysis::summary::RunTracker;
use crate::scenario::Scenario;
use crate::sim::model::spec::RobotSpec;
use crate::sim::world::Command;
use crate::World;

/// Wall time spent simulating in one frame at a set speed (s), so the UI never freezes.
pub const MAX_SIM_WALL_PER_FRAME_S: f64 = 0.025;
/// At "as fast as possible" the simulation gets [`FAST_SHARE`] / (1 − share) times the frame's
/// drawing time, between [`MAX_SIM_WALL_PER_FRAME_S`] and this (s): the UI keeps ≥ ~5 fps.
pub const MAX_FAST_SIM_WALL_PER_FRAME_S: f64 = 0.1;
/// Longest wall time one frame is credited with (s): slow frames (a software rasteriser draws at
/// ~8 fps) still keep 1× in step with the clock; a stall longer than this is not made up.
pub const MAX_FRAME_CREDIT_S: f64 = 0.25;
/// Most steps one frame may take whatever the clock says (100 s of simulated time): a safety net
/// for clocks that do not advance while a frame runs (a browser's virtual time). Above what the
/// longest budget at "as fast as possible" ([`MAX_FAST_SIM_WALL_PER_FRAME_S`]) fits at today's
/// step rates (≈ 19 000 swimmer steps), so at "max" the wall-clock budget is what stops a frame.
pub const MAX_STEPS_PER_FRAME: u64 = 40_000;
/// Share of wall time the simulation aims for at "as fast as possible".
pub const FAST_SHARE: f64 = 0.8;
/// Time constant of the shown rates (fps, steps/s, real-time factor), in wall seconds: after a
/// change of speed they are within 2 % of the new rate in 4 × this (1 s).
pub const RATE_TAU_S: f64 = 0.25;
/// Cycles the live behaviour label looks back over.
pub const LABEL_WINDOW_CYCLES: usize = 20;
/// Sensors whose A(t), B(t) the history keeps (the quadruped has 16).
pub const MAX_SENSORS: usize = 16;

/// The most limbs the history keeps (and the plots show): the first eight.
pub const MAX_PLOT_LIMBS: usize = 8;
/// History length (samples); one sample every [`SAMPLE_EVERY`] steps.
pub const HISTORY_LEN: usize = 20_000;
/// Steps between history samples (0.1 s of simulated time).
pub const SAMPLE_EVERY: u64 = 40;

/// One history sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Cycle.
    pub cycle: f64,
    /// Performance E (m/s).
    pub e: f64,
    /// Desired performance E_d (m/s).
    pub e_d: f64,
    /// μ.
    pub mu: f64,
    /// η.
    pub eta: f64,
    /// Joint angles of the first [`MAX_PLOT_LIMBS`] limbs (rad; 0 past the robot's last).
    pub theta: [f64; MAX_PLOT_LIMBS],
    /// SAM gain A of each sensor (first [`MAX_SENSORS`]).
    pub sam_a: [f64; MAX_SENSORS],
    /// SAM bias B of each sensor.
    pub sam_b: [f64; MAX_SENSORS],
}

/// Frame-rate-independent stepping.
#[derive(Debug, Clone)]
pub struct Driver {
    /// Paused.
    pub paused: bool,
    /// Simulated seconds per wall second; `None` = as fast as possible.
    pub speed: Option<f64>,
    /// Simulated time owed to the clock (s).
    debt_s: f64,
    /// Measured steps per wall second.
    pub steps_per_s: f64,
    /// Measured real-time factor.
    pub real_time_factor: f64,
    /// The next frame's steps/s and real-time factor are taken as they are, not smoothed
    /// (after a change of speed or a pause: the old rate says nothing of the new one).
    pub rates_restart: bool,
    /// Measured frames per second.
    pub fps: f64,
    /// Wall time of the last frame not spent simulating: drawing, UI, plots (s, smoothed).
    pub draw_s: f64,
    /// Wall time spent simulating in the last frame (s).
    pub sim_s: f64,
    /// Where a frame's drawing time goes (s, smoothed): the 3D view (scene, our render pass),
    /// the left panel, the plots; the rest of `draw_s` is egui's tessellation, paint and present.
    pub parts_s: FrameParts,
}

/// A frame's drawing time by part (s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameParts {
    /// The 3D view: scene snapshot, picking, our render pass.
    pub view_s: f64,
    /// The left panel.
    pub panel_s: f64,
    /// The plots (phase analysis included).
    pub plots_s: f64,
}

impl FrameParts {
    /// Folds one frame's figures into the smoothed ones (10 % weight; the first frame as is).
    pub fn smooth(&mut self, now: FrameParts) {
        for (a, b) in [
            (&mut self.view_s, now.view_s),
            (&mut self.panel_s, now.panel_s),
            (&mut self.plots_s, now.plots_s),
        ] {
            *a = if *a == 0.0 { b } else { 0.9 * *a + 0.1 * b };
        }
    }
}

impl Default for Driver {
    fn default() -> Self {
        Self {
            paused: false,
            speed: Some(1.0),
            debt_s: 0.0,
            steps_per_s: 0.0,
            real_time_factor: 0.0,
            rates_restart: true,
            fps: 0.0,
            draw_s: 0.0,
            sim_s: 0.0,
            parts_s: FrameParts::default(),
        }
    }
}

/// Simulation wall time per frame at "as fast as possible", given the frame's drawing time: the
/// simulation's share of the frame is [`FAST_SHARE`], within the per-frame limits.
pub fn fast_budget_s(draw_s: f64) -> f64 {
    (draw_s * FAST_SHARE / (1.0 - FAST_SHARE))
        .clamp(MAX_SIM_WALL_PER_FRAME_S, MAX_FAST_SIM_WALL_PER_FRAME_S)
}

fn s_or_one(speed: Option<f64>) -> f64 {
    speed.unwrap_or(1.0)
}

/// Parses a speed: simulated seconds per wall second in 0.01–1000, or `max` (as fast as
/// possible, `None`).
pub fn parse_speed(text: &str) -> Result<Option<f64>, String> {
    let t = text.trim();
    if t.eq_ignore_ascii_case("max") {
        return Ok(None);
    }
    match t.parse::<f64>() {
        Ok(v) if (0.01..=1000.0).contains(&v) => Ok(Some(v)),
        Ok(_) => Err(format!(
            "speed `{text}` is out of range: give simulated seconds per wall second in 0.01–1000, or `max`"
        )),
        Err(_) => Err(format!(
            "speed `{text}` is not a number: give simulated seconds per wall second in 0.01–1000, or `max`"
        )),
    }
}

/// A request to the lab: to the simulation, or to how it runs.
#[derive(Debug, Clone, PartialEq)]
pub enum LabCommand {
    /// A change to the simulation (damage, parameters, E_d reset, push).
    Sim(Command),
    /// Pause or resume.
    TogglePause,
    /// One step while paused.
    Step,
    /// Simulated seconds per wall second; `None` = as fast as possible.
    SetSpeed(Option<f64>),
    /// Restart the current scenario with this seed.
    Reset(u64),
    /// Run another scenario from its start.
    Load(Box<Scenario>),
}

/// The lab: the world and what is kept about its run.
pub struct Lab {
    /// The simulation.
    pub world: World,
    /// The stepping policy.
    pub driver: Driver,
    /// Bounded history for the plots.
    pub history: VecDeque<Sample>,
    /// Cycles at which damage happened (for plot markers).
    pub damage_marks: Vec<f64>,
    /// Cycles at which a push started (for plot markers, like damage).
    pub push_marks: Vec<f64>,
    /// What the run did so far, for the live behaviour label.
    pub tracker: RunTracker,
    /// Last error to show.
    pub message: Option<String>,
}

impl Lab {
    /// A lab running `scenario` from its start.
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            world: World::new(scenario),
            driver: Driver::default(),
            history: VecDeque::with_capacity(HISTORY_LEN),
            damage_marks: Vec::new(),
            push_marks: Vec::new(),
            tracker: RunTracker::default(),
            message: None,
        }
    }

    /// The scenario the world runs (the world's own: live parameter changes included).
    pub fn scenario(&self) -> &Scenario {
        self.world.scenario()
    }

    /// Replaces the world with a fresh one of `scenario`; the history, marks and tracker start
    /// again.
    fn restart(&mut self, scenario: &Scenario) {
        self.world = World::new(scenario);
        self.tracker = RunTracker::default();
        self.history.clear();
        self.damage_marks.clear();
        self.push_marks.clear();
    }

    /// Appends the current state to the history (dropping the oldest past [`HISTORY_LEN`]).
    pub fn sample(&mut self) {
        let c = self.world.controller();
        let n_sensors = c.n_osc().min(MAX_SENSORS);
        let s = Sample {
            cycle: self.world.cycle(),
            e: c.e(),
            e_d: c.e_d(),
            mu: c.mu(),
            eta: c.eta(),
            theta: self.world.limb_angles_n(),
            sam_a: std::array::from_fn(|i| if i < n_sensors { c.sam_a(i) } else { 0.0 }),
            sam_b: std::array::from_fn(|i| if i < n_sensors { c.sam_b(i) } else { 0.0 }),
        };
        if self.history.len() == HISTORY_LEN {
            self.history.pop_front();
        }
        self.history.push_back(s);
    }

    fn track(&mut self) {
        self.tracker.observe(&self.world);
    }

    /// The swimmer's behaviour class over the last [`LABEL_WINDOW_CYCLES`] cycles (`None` for
    /// the quadruped, whose classes the paper does not define).
    pub fn behaviour(&self) -> Option<Behaviour> {
        if !self.world.body().has_behaviour_classes() {
            return None;
        }
        let f = self.tracker.features(
            LABEL_WINDOW_CYCLES,
            self.world.controller().params().cycle_s(),
            self.world.body().body_length_m(),
        );
        Some(classify(&f, &Thresholds::default()))
    }

    /// Advances the simulation for one frame of `wall_dt_s` seconds. `clock_s` reads a wall
    /// clock (seconds from any origin): stepping stops once the frame's budget is spent.
    pub fn advance(&mut self, wall_dt_s: f64, clock_s: &mut dyn FnMut() -> f64) {
        // The rates' smoothing weight for this frame: a time constant of RATE_TAU_S of wall
        // time, so they settle within a second at any frame rate.
        let w = if wall_dt_s > 0.0 {
            1.0 - (-wall_dt_s / RATE_TAU_S).exp()
        } else {
            0.0
        };
        if wall_dt_s > 0.0 {
            self.driver.fps += w * (1.0 / wall_dt_s - self.driver.fps);
            let draw = (wall_dt_s - self.driver.sim_s).max(0.0);
            self.driver.draw_s = if self.driver.draw_s == 0.0 {
                draw
            } else {
                0.9 * self.driver.draw_s + 0.1 * draw
            };
        }
        self.driver.sim_s = 0.0;
        if self.driver.paused {
            // Nothing is simulated while paused, and the rates say so at once.
            self.driver.debt_s = 0.0;
            self.driver.steps_per_s = 0.0;
            self.driver.real_time_factor = 0.0;
            return;
        }
        let dt = crate::sim::DT_S;
        let started = clock_s();
        let (target_steps, budget_s) = match self.driver.speed {
            Some(s) => {
                self.driver.debt_s += wall_dt_s.min(MAX_FRAME_CREDIT_S) * s;
                (
                    (self.driver.debt_s / dt).floor() as u64,
                    MAX_SIM_WALL_PER_FRAME_S,
                )
            }
            None => (u64::MAX, fast_budget_s(self.driver.draw_s)),
        };
        let mut done = 0u64;
        let target_steps = target_steps.min(MAX_STEPS_PER_FRAME);
        while done < target_steps {
            if let Err(e) = self.world.step() {
                self.message = Some(e.to_string());
                self.driver.paused = true;
                break;
            }
            done += 1;
            self.track();
            if self.world.step_index() % SAMPLE_EVERY == 0 {
                self.sample();
            }
            if done % 64 == 0 && (clock_s() - started) > budget_s {
                break;
            }
        }
        self.driver.sim_s = clock_s() - started;
        if self.driver.speed.is_some() {
            self.driver.debt_s = (self.driver.debt_s - done as f64 * dt).max(0.0);
            // Do not build up a backlog that the cap cannot pay.
            self.driver.debt_s = self
                .driver
                .debt_s
                .min(MAX_FRAME_CREDIT_S * s_or_one(self.driver.speed));
        }
        if wall_dt_s > 0.0 {
            let rate = done as f64 / wall_dt_s;
            let w = if self.driver.rates_restart { 1.0 } else { w };
            self.driver.rates_restart = false;
            self.driver.steps_per_s += w * (rate - self.driver.steps_per_s);
            self.driver.real_time_factor = self.driver.steps_per_s * dt;
        }
    }

    /// Applies one command: the one place the simulation is changed from outside. Returns true
    /// when the world was replaced (a reset or a load), so a view can reframe.
    pub fn apply(&mut self, cmd: LabCommand) -> bool {
        match cmd {
            LabCommand::Sim(c) => {
                if let Command::SetController(p) = &c {
                    if let Err(e) = p.validate("controller.", self.scenario().robot.form()) {
                        self.message = Some(e.to_string());
                        return false;
                    }
                }
                if matches!(c, Command::Damage(_)) {
                    self.damage_marks.push(self.world.cycle());
                }
                if matches!(c, Command::Push(Some(_))) && self.world.pushing().is_none() {
                    self.push_marks.push(self.world.cycle());
                }
                self.world.apply(&c);
            }
            LabCommand::TogglePause => {
                self.driver.paused = !self.driver.paused;
                self.driver.rates_restart = true;
            }
            LabCommand::Step => match self.world.step() {
                Ok(()) => self.track(),
                Err(e) => self.message = Some(e.to_string()),
            },
            LabCommand::SetSpeed(s) => {
                self.driver.speed = s;
                self.driver.rates_restart = true;
            }
            LabCommand::Reset(seed) => {
                let mut scenario = self.scenario().clone();
                scenario.seed = seed;
                self.restart(&scenario);
                return true;
            }
            LabCommand::Load(scenario) => {
                self.restart(&scenario);
                return true;
            }
        }
        false
    }
}

/// Reads a file's bytes for the loaders: the caller's file access (the lab does none;
/// `crate::files` makes the command line's and the window's). An error that starts with
/// `not found` says the file does not exist, so a URDF's mesh search tries its next place; any
/// other error is a refusal, reported at once.
pub type ReadFile<'a> = &'a dyn Fn(&std::path::Path) -> Result<Vec<u8>, String>;

/// A scenario opened from a file, and what the import said on the way (URDF elements ignored).
#[derive(Debug, Clone)]
pub struct Opened {
    /// The scenario, ready to run.
    pub scenario: Scenario,
    /// One line per note.
    pub notes: Vec<String>,
}

/// A robot from a file's text: a robot file (TOML) or a URDF, whose meshes are read through
/// `read`. A mesh named `package://PKG/REL` or `REL` is looked for at REL (and PKG/REL) beside
/// the URDF and one folder up (the ROS layout `urdf/` beside `meshes/`).
pub fn robot_from_text(
    text: &str,
    source: &std::path::Path,
    read: ReadFile,
) -> Result<(RobotSpec, Vec<String>), String> {
    robot_from_text_with(text, source, read, Default::default())
}

/// The override that turns a robot opened as is at the start: `start_rpy_rad=[r, p, y]`
/// ([`RobotSpec::start_rpy_rad`]). It is the robot's, not the scenario's: the URDF import
/// sizes the muscles for the pose the robot stands in.
pub const START_POSE_KEY: &str = "start_rpy_rad";

/// The root's start orientation the overrides give ([`START_POSE_KEY`]; the last one), and the
/// other overrides.
fn start_pose_override(overrides: &[String]) -> Result<(Option<[f64; 3]>, Vec<String>), String> {
    let key = START_POSE_KEY;
    let is_pose = |o: &String| o.split_once('=').is_some_and(|(k, _)| k.trim() == key);
    let rest: Vec<String> = overrides.iter().filter(|o| !is_pose(o)).cloned().collect();
    let Some(o) = overrides.iter().rev().find(|o| is_pose(o)) else {
        return Ok((None, rest));
    };
    let value = o.split_once('=').map_or("", |(_, v)| v.trim());
    // Read as every other override's value is, then as three numbers.
    let angles =
        <[f64; 3] as serde::Deserialize>::deserialize(crate::sim::scenario::parse_value(value))
            .map_err(|_| {
                format!("`{key}`: `{value}` is not three angles (rad), e.g. [1.5707963, 0, 0]")
            })?;
    Ok((Some(angles), rest))
}

/// [`robot_from_text`] with the URDF import's `options`.
pub fn robot_from_text_with(
    text: &str,
    source: &std::path::Path,
    read: ReadFile,
    options: crate::sim::model::urdf::ImportOptions,
) -> Result<(RobotSpec, Vec<String>), String> {
    use crate::sim::model::urdf;
    let name = source.display().to_string();
    if urdf::looks_like_urdf(text) {
        let dir = source.parent().unwrap_or(std::path::Path::new("."));
        let mesh = |file: &str| -> Result<Vec<u8>, String> {
            let (package, rel) = match file.strip_prefix("package://") {
                Some(rest) => match rest.split_once('/') {
                    Some((pkg, rel)) => (Some(pkg), rel),
                    None => (None, rest),
                },
                None => (None, file.strip_prefix("file://").unwrap_or(file)),
            };
            let mut tried = Vec::new();
            let ups = [Some(dir), dir.parent()];
            for base in ups.into_iter().flatten() {
                let mut candidates = vec![base.join(rel)];
                if let Some(pkg) = package {
                    candidates.push(base.join(pkg).join(rel));
                }
                for c in candidates {
                    match read(&c) {
                        Ok(bytes) => return Ok(bytes),
                        // Found but refused (outside the folders it may read, a folder, a
                        // device, too large): said at once, by the file's path.
                        Err(e) if !e.starts_with("not found") && !e.contains("os error 2") => {
                            return Err(format!("`{}`: {e}", c.display()))
                        }
                        Err(_) => tried.push(c.display().to_string()),
                    }
                }
            }
            Err(format!("not found (looked at {})", tried.join(", ")))
        };
        let import = urdf::import_with(text, &name, &mesh, options).map_err(|e| e.to_string())?;
        let mut notes = import.notes;
        notes.extend(stance_note(&import.spec));
        return Ok((import.spec, notes));
    }
    let mut spec = RobotSpec::parse(text, &name).map_err(|e| e.to_string())?;
    if options.start_rpy_rad != [0.0; 3] {
        spec.start_rpy_rad = options.start_rpy_rad;
        spec.validate(&name).map_err(|e| e.to_string())?;
    }
    let notes = stance_note(&spec).into_iter().collect();
    Ok((spec, notes))
}

/// What to say of a ground robot whose zero pose cannot stand (its centre of mass outside its
/// support polygon on the floor, [`crate::sim::model::geometry::stance`]): it will tip over
/// before its controller can act. None for a robot that stands, a fluid robot, or a fixed root.
pub fn stance_note(spec: &RobotSpec) -> Option<String> {
    use crate::sim::model::spec::Environment;
    if !matches!(
        spec.environment,
        Environment::Ground {
            fixed_root: false,
            ..
        }
    ) {
        return None;
    }
    let s = crate::sim::model::geometry::stance(spec);
    (s.margin_m < 0.0).then(|| {
        format!(
            "its zero pose cannot stand: the centre of mass lies {:.3} m outside what it \
             touches the floor with ({} contact points); it tips over at the start",
            -s.margin_m,
            s.contacts_m.len()
        )
    })
}

/// Refuses, by its content and whatever its name, a text that is neither a scenario, a robot
/// file nor a URDF: an empty file (which would otherwise be the default scenario), or XML whose
/// root is not `<robot>` (an SDF, an MJCF), named by that root.
fn foreign_or_empty(text: &str) -> Result<(), String> {
    let body = text.trim_start_matches('\u{feff}');
    let meaningful = body
        .lines()
        .map(str::trim)
        .any(|l| !l.is_empty() && !l.starts_with('#'));
    if !meaningful {
        return Err(
            "the file is empty (a scenario names at least one key; a robot file its \
                    links)"
                .into(),
        );
    }
    let t = body.trim_start();
    if t.starts_with('<') && !crate::sim::model::urdf::looks_like_urdf(text) {
        let root = crate::sim::model::urdf::parse_xml(text)
            .ok()
            .map(|d| d.root_element().tag_name().name().to_string());
        return Err(match root {
            Some(r) => format!(
                "an XML file whose root is <{r}>: chaoslab reads URDF (<robot>), scenario and \
                 robot files (TOML)"
            ),
            None => "XML that does not parse, and not a URDF: chaoslab reads URDF (<robot>), \
                     scenario and robot files (TOML)"
                .into(),
        });
    }
    Ok(())
}

/// Whether a text is a robot (a robot file or a URDF) rather than a scenario.
pub fn is_robot(text: &str) -> bool {
    RobotSpec::looks_like_robot_file(text) || crate::sim::model::urdf::looks_like_urdf(text)
}

/// The controller step (physics steps per RK4 step) of a ground robot file that runs as is
/// (EXPERIMENTS.md, Stage E9).
pub const GROUND_FILE_UPDATE_EVERY_STEPS: u32 = 2;

/// E_d's floor for a ground robot file that runs as is, in its body lengths per oscillator
/// cycle: a body length in 1000 cycles, a third of the half body length in 300 cycles that
/// counts as moving (issue 31), so any gait that counts as moving can settle (E ≥ E_d) while a
/// robot that stands still keeps E/E_d < 1 and searches (the floor's role, eq. 3.10 having
/// none). The paper's robots keep their 0.005 m/s: 0.036 (swimmer) and 0.018 (quadruped) body
/// lengths per cycle, which a slow body (the three-legged URDF of issue 31, 0.0005–0.0013 m/s)
/// never reaches.
pub const FILE_E_D_FLOOR_BL_PER_CYCLE: f64 = 0.001;

/// E_d(0) for a ground robot file that runs as is, in body lengths per cycle: the paper
/// quadruped's 0.05 m/s (0.18 body lengths per cycle) rounded, above what a robot reaches at
/// first so that the search starts.
pub const FILE_E_D_INITIAL_BL_PER_CYCLE: f64 = 0.2;

/// The start ramp of a ground robot file that runs as is (`controller.start_ramp_cycles`):
/// its muscles' drive rises from 0 to 1 over its first 2 oscillator cycles. Reasoned, not tuned
/// (issue 31, Stage G3): a robot file's oscillators start from random states (x', y' uniform in
/// ±1) and need about one cycle to reach their attractor, so at full drive their first swing is
/// a random jerk of every joint at once, which tipped four robots of Stage G1 in their first
/// cycle with the search off as much as on; a second cycle lets the drive rise slowly against
/// the body's own time to tip. The paper's robots keep their full drive from t = 0 (0).
pub const FILE_START_RAMP_CYCLES: f64 = 2.0;

/// Whether one of `overrides` (`key=value`) sets `key`.
fn names_key(overrides: &[String], key: &str) -> bool {
    overrides.iter().any(|o| o.trim_start().starts_with(key))
}

/// Sets a ground robot file's E_d floor and E_d(0) from its size and cycle
/// ([`FILE_E_D_FLOOR_BL_PER_CYCLE`], [`FILE_E_D_INITIAL_BL_PER_CYCLE`]), each unless `overrides`
/// name it.
fn body_relative_evaluation(scenario: &mut Scenario, overrides: &[String]) {
    let Some(robot) = scenario.robot_spec.as_ref() else {
        return;
    };
    if robot.environment.is_fluid() {
        return;
    }
    let named = |key: &str| names_key(overrides, key);
    let body_lengths_per_cycle_mps = robot.body_length_m / scenario.controller.cycle_s();
    if !named("controller.e_d_floor_mps") {
        scenario.controller.e_d_floor_mps =
            FILE_E_D_FLOOR_BL_PER_CYCLE * body_lengths_per_cycle_mps;
    }
    if !named("controller.e_d_initial_mps") {
        scenario.controller.e_d_initial_mps =
            FILE_E_D_INITIAL_BL_PER_CYCLE * body_lengths_per_cycle_mps;
    }
}

/// A scenario from a file's text, the one loader of the command line, the window (a dropped
/// file) and the page: a robot (robot file or URDF) runs in the built-in quadruped scenario
/// (its controller form); a scenario file is parsed, and a `robot_file` path in it is read
/// through `read`, relative to `source`'s folder. `overrides` are `--set` style `key=value`.
pub fn scenario_from_text(
    text: &str,
    source: &std::path::Path,
    overrides: &[String],
    read: ReadFile,
) -> Result<Opened, String> {
    let name = source.display().to_string();
    foreign_or_empty(text).map_err(|why| format!("{name}: {why}"))?;
    let (pose, rest) = start_pose_override(overrides).map_err(|e| format!("{name}: {e}"))?;
    if is_robot(text) {
        let overrides = rest.as_slice();
        let options = crate::sim::model::urdf::ImportOptions {
            start_rpy_rad: pose.unwrap_or_default(),
        };
        let (robot, notes) = robot_from_text_with(text, source, read, options)?;
        // The built-in scenario of the robot's controller form: a swimmer for a fluid robot.
        let form = if robot.environment.is_fluid() {
            "swimmer"
        } else {
            "quadruped"
        };
        let base = crate::scenario::builtin(form).ok_or("no built-in scenario for the robot")?;
        let s = Scenario::parse(base, &robot.name, overrides).map_err(|e| e.to_string())?;
        let description = robot.description.clone();
        let mut scenario = s.with_robot(robot).map_err(|e| format!("{name}: {e}"))?;
        // The controller step of a robot file on the one engine, unless the overrides name
        // one: a ground robot takes 2 physics steps (EXPERIMENTS.md, Stage E9: on 36 seeds of
        // the hexapod 4 steps missed the median criterion and 2 met it; Stages E2 and E8 had
        // the snake and quadruped.urdf converged at 2 and 4), where the paper's quadruped keeps
        // its scenario's 4; a fluid robot of another tree than the swimmer's takes the paper's
        // one step (the swimmer's 8 were chosen for its own body, Stage 0S1).
        let named = names_key(overrides, "controller.update_every_steps");
        let fluid = scenario
            .robot_spec
            .as_ref()
            .is_some_and(|r| r.environment.is_fluid());
        if scenario.articulated && !named {
            scenario.controller.update_every_steps = if fluid {
                1
            } else {
                GROUND_FILE_UPDATE_EVERY_STEPS
            };
        }
        if scenario.articulated {
            body_relative_evaluation(&mut scenario, overrides);
            if !fluid && !names_key(overrides, "controller.start_ramp_cycles") {
                scenario.controller.start_ramp_cycles = FILE_START_RAMP_CYCLES;
            }
        }
        scenario.description = description;
        scenario.robot_file = Some(name);
        return Ok(Opened { scenario, notes });
    }
    if pose.is_some() {
        return Err(format!(
            "{name}: `{START_POSE_KEY}` turns a robot opened as is (a URDF or robot file); a \
             scenario's robot file says its own `{START_POSE_KEY}`"
        ));
    }
    let s = Scenario::parse(text, &name, overrides).map_err(|e| e.to_string())?;
    let Some(file) = s.robot_file.clone().filter(|_| s.robot_spec.is_none()) else {
        return Ok(Opened {
            scenario: s,
            notes: Vec::new(),
        });
    };
    let path = source
        .parent()
        .unwrap_or(std::path::Path::new("."))
        .join(&file);
    let bytes = read(&path).map_err(|e| {
        format!(
            "{name}: robot_file `{file}`: cannot read `{}`: {e}",
            path.display()
        )
    })?;
    let robot_text = String::from_utf8(bytes)
        .map_err(|_| format!("{name}: robot_file `{file}` is not a UTF-8 text file"))?;
    let (robot, notes) = robot_from_text(&robot_text, &path, read)?;
    let scenario = s.with_robot(robot).map_err(|e| format!("{name}: {e}"))?;
    Ok(Opened { scenario, notes })
}

/// `name` as one folder name inside `out/`: letters, digits, `-`, `_` and inner dots kept, any
/// other character (a path separator, a leading dot) replaced by `_`, at most 64 characters; so
/// `name = "../../x"` or `"/elsewhere"` cannot write outside `out/`.
pub fn folder_name(name: &str) -> String {
    let kept: String = name
        .chars()
        .take(64)
        .enumerate()
        .map(|(i, c)| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' || (c == '.' && i > 0) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if kept.is_empty() || kept.chars().all(|c| c == '.' || c == '_') {
        "scenario".to_string()
    } else {
        kept
    }
}
