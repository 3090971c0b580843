//! The world step: one call couples the neural controller and the body.
//!
//! Per step (SPEC §2): read the sensors → advance every controller ODE one RK4 step with the
//! sensors and the body velocity held → muscle torques from the new outputs → apply them with the
//! passive and fluid loads → one physics step. With `controller.update_every_steps` = k > 1 the
//! first two happen every k steps (one RK4 step of k·dt) and the muscles read the outputs
//! interpolated across it on the steps between. Time is the step counter × [`DT_S`]; the RNG lives
//! here; nothing reads a clock, spawns a thread or touches a file, so the same scenario and seed
//! give the same trajectory bit for bit.

use std::collections::VecDeque;

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use sha2::{Digest, Sha256};

use crate::sim::error::BlowUp;
use crate::sim::neural::{Controller, ControllerParams};
use crate::sim::robot::{Body, ControlTiming};
use crate::sim::scenario::{Damage, Scenario};
use crate::sim::scene::{Part, Scene};
use crate::sim::DT_S;

/// The plausibility guard's bound on a motor unit's joint rate (rad/s): the gaits swing ≈ ±0.8 rad
/// at 0.15–0.3 Hz, a few rad/s at most.
pub const MAX_JOINT_RATE_RAD_S: f64 = 100.0;
/// The plausibility guard's bound on the centre of mass's speed (m/s): the fastest gaits measured
/// swim 0.05 and walk 0.1 m/s.
pub const MAX_COM_SPEED_MPS: f64 = 20.0;
/// Steps between centre-of-mass trail points (0.25 s).
pub const TRAIL_EVERY_STEPS: u64 = 100;
/// Trail points kept (the oldest are dropped): 500 s of simulated time.
pub const TRAIL_LEN: usize = 2000;

/// A change to the running simulation, from a scenario event or the UI.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Apply a damage (or repair) now.
    Damage(Damage),
    /// Replace the controller parameters.
    SetController(ControllerParams),
    /// Set E_d to the current E.
    ResetEd,
    /// Push a body (the viewer's perturbation, as MuJoCo's): a spring-damper pulls the point
    /// grabbed toward a target until `Push(None)`. Repeating it with the same part moves the
    /// target and keeps the point.
    Push(Option<Push>),
}

/// A push: which part, the point grabbed and where it is pulled to (world frame, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// The body pushed.
    pub part: Part,
    /// The point grabbed, on the body (m).
    pub grab_m: [f32; 3],
    /// Where the spring pulls it (m).
    pub target_m: [f32; 3],
}

/// A push in progress: the point in the body's frame, and last step's force for drawing.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ActivePush {
    part: Part,
    local_point_m: glam::Vec3,
    target_m: glam::Vec3,
    point_m: glam::Vec3,
    force_n: glam::Vec3,
    /// The whole robot's mass, which sets the spring (kg).
    robot_mass_kg: f32,
}

/// The push spring's stiffness per kilogram of robot (N/m/kg): a point held 10 cm from its
/// target pulls the robot with 2 m/s² (critically damped on the whole robot's mass).
pub const PUSH_STIFFNESS_N_PER_M_PER_KG: f32 = 20.0;
/// The largest push per kilogram of robot (N/kg): 5 m/s².
pub const PUSH_MAX_N_PER_KG: f32 = 5.0;

/// The simulation: scenario, body, controller, RNG and clock.
///
/// ```
/// use chaoslab::{Scenario, World};
/// let text = chaoslab::scenario::builtin("swimmer").unwrap();
/// let scenario = Scenario::parse(text, "swimmer", &["seed=5".to_string()]).unwrap();
/// let mut world = World::new(&scenario);
/// for _ in 0..400 {
///     world.step().unwrap();
/// }
/// assert_eq!(world.step_index(), 400);
/// assert!((world.time_s() - 1.0).abs() < 1e-12);
/// // The same seed gives the same state, bit for bit.
/// let mut again = World::new(&scenario);
/// for _ in 0..400 {
///     again.step().unwrap();
/// }
/// assert_eq!(world.digest(), again.digest());
/// ```
pub struct World {
    scenario: Scenario,
    body: Body,
    controller: Controller,
    rng: ChaCha8Rng,
    step_index: u64,
    next_event: usize,
    sensors: Vec<f64>,
    torques_nm: Vec<f64>,
    /// Centre-of-mass trail for drawing (derived; not part of the digest).
    trail: VecDeque<[f32; 3]>,
    /// Trail points kept ([`TRAIL_LEN`] unless set).
    trail_len: usize,
    /// The viewer's push, while it acts (an input like a command, not part of the digest).
    push: Option<ActivePush>,
    /// The step of the controller's last update and the physics steps that update spans
    /// (`controller.update_every_steps` when it was taken).
    last_update: Option<(u64, u64)>,
    /// Whether the controller's state may have changed since its last finiteness check (it
    /// changes only when it steps or a command sets it).
    controller_changed: bool,
}

impl World {
    /// Builds the world of a (validated) scenario: body at rest, oscillators from the seed.
    pub fn new(scenario: &Scenario) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(scenario.seed);
        let mut body = scenario.body();
        let n_units = body.n_units();
        let controller = Controller::new(
            &scenario.controller,
            scenario.robot.form(),
            n_units,
            &mut rng,
        );
        let p = &scenario.controller;
        // Drawn only when asked, so every other run draws exactly what it drew before.
        if p.initial_joint_range_rad > 0.0 || p.initial_joint_rate_range_rad_s > 0.0 {
            // 53 random bits → uniform in [0, 1), as the controller draws its states.
            let mut uniform = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            body.perturb_joints(
                p.initial_joint_range_rad,
                p.initial_joint_rate_range_rad_s,
                &mut uniform,
            );
        }
        let mut w = Self {
            scenario: scenario.clone(),
            body,
            controller,
            rng,
            step_index: 0,
            next_event: 0,
            sensors: vec![0.0; 2 * n_units],
            torques_nm: vec![0.0; n_units],
            trail: VecDeque::with_capacity(TRAIL_LEN),
            trail_len: TRAIL_LEN,
            push: None,
            last_update: None,
            controller_changed: true,
        };
        w.record_trail();
        w.apply_due_events();
        w
    }

    /// The scenario it runs.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }
    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }
    /// The robot body.
    pub fn body(&self) -> &Body {
        &self.body
    }
    /// The robot body, to set a state directly (probes and tests, as MuJoCo's `mjData` is
    /// writable); the window and the page change a world only through [`World::apply`].
    pub fn body_mut(&mut self) -> &mut Body {
        &mut self.body
    }
    /// Steps taken.
    pub fn step_index(&self) -> u64 {
        self.step_index
    }
    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.step_index as f64 * DT_S
    }
    /// Oscillator cycles elapsed (T = 8.13 τ).
    pub fn cycle(&self) -> f64 {
        self.time_s() / self.controller.params().cycle_s()
    }
    /// Raw sensor values of the last step, one per oscillator.
    pub fn sensors(&self) -> &[f64] {
        &self.sensors
    }
    /// Joint angles of the four limbs whose phases are reported (rad): the swimmer's arms, the
    /// quadruped's hips (0 past the robot's last limb).
    pub fn limb_angles(&self) -> [f64; 4] {
        self.limb_angles_n()
    }

    /// Joint angles of the first `N` limbs (each limb's [`Body::limb_unit`]; 0 past the last).
    pub fn limb_angles_n<const N: usize>(&self) -> [f64; N] {
        let n = self.body.limb_count();
        std::array::from_fn(|k| {
            if k < n {
                self.body.joint(self.body.limb_unit(k)).0
            } else {
                0.0
            }
        })
    }
    /// Muscle torques of the last step (Nm), one per unit.
    pub fn torques_nm(&self) -> &[f64] {
        &self.torques_nm
    }

    /// Applies a command now.
    pub fn apply(&mut self, cmd: &Command) {
        match cmd {
            Command::Damage(d) => self.body.apply_damage(*d),
            Command::SetController(p) => {
                self.controller_changed = true;
                self.controller.set_params(p);
                // The scenario stays the one description of this world.
                self.scenario.controller = p.clone();
            }
            Command::ResetEd => {
                self.controller_changed = true;
                self.controller.reset_e_d();
            }
            Command::Push(None) => self.push = None,
            Command::Push(Some(p)) => {
                let target_m = glam::Vec3::from(p.target_m);
                match &mut self.push {
                    Some(a) if a.part == p.part => a.target_m = target_m,
                    _ => {
                        let Some((translation, rotation)) = self.body.part_pose(p.part) else {
                            return;
                        };
                        let robot_mass_kg = self.body.total_mass_kg();
                        let grab = glam::Vec3::from(p.grab_m);
                        self.push = Some(ActivePush {
                            part: p.part,
                            local_point_m: rotation.inverse() * (grab - translation),
                            target_m,
                            point_m: grab,
                            force_n: glam::Vec3::ZERO,
                            robot_mass_kg,
                        });
                    }
                }
            }
        }
    }

    /// Whether a push acts now, on which part.
    pub fn pushing(&self) -> Option<Part> {
        self.push.map(|a| a.part)
    }

    /// Adds the push's spring-damper force at its point (after the step's other loads).
    fn apply_push(&mut self) {
        let Some(mut a) = self.push else {
            return;
        };
        let Some((translation, rotation)) = self.body.part_pose(a.part) else {
            self.push = None;
            return;
        };
        let mass_kg = a.robot_mass_kg;
        let point = translation + rotation * a.local_point_m;
        let k = PUSH_STIFFNESS_N_PER_M_PER_KG * mass_kg;
        let c = 2.0 * (k * mass_kg).sqrt();
        let velocity = self.body.velocity_at(a.part, point).unwrap_or_default();
        let mut f = k * (a.target_m - point) - c * velocity;
        let max = PUSH_MAX_N_PER_KG * mass_kg;
        if f.length() > max {
            f = f.normalize() * max;
        }
        self.body.add_force_at(a.part, f, point);
        a.point_m = point;
        a.force_n = f;
        self.push = Some(a);
    }

    fn apply_due_events(&mut self) {
        let cycle = self.cycle();
        while let Some(ev) = self.scenario.events.get(self.next_event) {
            if ev.at_cycle > cycle {
                break;
            }
            let d = ev.damage;
            self.next_event += 1;
            self.apply(&Command::Damage(d));
        }
    }

    /// When the controller advances this step: every `update_every_steps` steps by that many
    /// dt (a change of the setting takes effect at the next update), the outputs read j / k of
    /// the way through the update on its j-th step.
    fn control_timing(&mut self) -> ControlTiming {
        let n = self.step_index;
        let drive = self.controller.params().drive_at(n as f64 * DT_S);
        match self.last_update {
            Some((at, span)) if n < at + span => ControlTiming {
                update_dt_s: None,
                output_fraction: (n - at + 1) as f64 / span as f64,
                drive,
            },
            _ => {
                let span = u64::from(self.controller.params().update_every_steps.max(1));
                self.last_update = Some((n, span));
                if span == 1 {
                    ControlTiming {
                        drive,
                        ..ControlTiming::EVERY_STEP
                    }
                } else {
                    ControlTiming {
                        update_dt_s: Some(span as f64 * DT_S),
                        output_fraction: 1.0 / span as f64,
                        drive,
                    }
                }
            }
        }
    }

    /// Everything before the rapier step: sensors, controller, muscles, loads.
    pub fn pre_physics(&mut self) {
        let timing = self.control_timing();
        self.controller_changed |= timing.update_dt_s.is_some();
        self.body.control(
            &mut self.controller,
            timing,
            &mut self.sensors,
            &mut self.torques_nm,
        );
        self.apply_push();
    }

    /// The rapier step alone (the bench times it separately).
    pub fn physics(&mut self) {
        self.body.step_physics();
    }

    /// After the rapier step: clock, blow-up check, timed events.
    pub fn post_physics(&mut self) -> Result<(), BlowUp> {
        self.step_index += 1;
        self.check_finite()?;
        self.check_plausible()?;
        if self.step_index % TRAIL_EVERY_STEPS == 0 {
            self.record_trail();
        }
        self.apply_due_events();
        Ok(())
    }

    /// One full step of [`DT_S`]. Stops with the first non-finite variable, named.
    pub fn step(&mut self) -> Result<(), BlowUp> {
        self.pre_physics();
        self.physics();
        self.post_physics()
    }

    fn check_finite(&mut self) -> Result<(), BlowUp> {
        let controller_changed = self.controller_changed;
        let blow = |variable: String, value: f64| BlowUp {
            variable,
            value,
            why: String::new(),
            time_s: self.time_s(),
            step: self.step_index,
        };
        if controller_changed {
            if let Some((name, v)) = self.controller.first_non_finite() {
                return Err(blow(name, v));
            }
        }
        for (k, t) in self.torques_nm.iter().enumerate() {
            if !t.is_finite() {
                return Err(blow(format!("torque[unit {}]", k + 1), *t));
            }
        }
        if let Some((body, var, v)) = self.body.first_non_finite() {
            return Err(blow(format!("body[{body}].{var}"), v));
        }
        // Checked and finite: the next check may skip it until it changes.
        self.controller_changed = false;
        Ok(())
    }

    /// The plausibility guard beside the NaN check: a joint beyond its range by more than the
    /// solver's measured tolerance, a joint or the centre of mass faster than any of these muscles
    /// could drive it. Each is a blow-up that has not reached NaN yet.
    fn check_plausible(&self) -> Result<(), BlowUp> {
        let blow = |variable: String, value: f64, why: String| BlowUp {
            variable,
            value,
            why,
            time_s: self.time_s(),
            step: self.step_index,
        };
        for k in 0..self.torques_nm.len() {
            let (angle_rad, rate_rad_s) = self.body.joint(k);
            if let Some(((lower, upper), tolerance_rad)) = self.body.joint_range_rad(k) {
                if angle_rad > upper + tolerance_rad || angle_rad < lower - tolerance_rad {
                    let range = if lower == -upper {
                        format!("±{upper:.3}")
                    } else {
                        format!("[{lower:.3}, {upper:.3}]")
                    };
                    return Err(blow(
                        format!("joint[unit {}].angle_rad", k + 1),
                        angle_rad,
                        format!(
                            " (beyond its range {range} rad by more than the solver's \
                             tolerance {tolerance_rad} rad)"
                        ),
                    ));
                }
            }
            if rate_rad_s.abs() > MAX_JOINT_RATE_RAD_S {
                return Err(blow(
                    format!("joint[unit {}].rate_rad_s", k + 1),
                    rate_rad_s,
                    format!(" (faster than {MAX_JOINT_RATE_RAD_S} rad/s)"),
                ));
            }
        }
        let (_, v) = self.body.com();
        let speed_mps = libm::hypot(v[0], v[1]);
        if speed_mps > MAX_COM_SPEED_MPS {
            return Err(blow(
                "com.speed_mps".into(),
                speed_mps,
                format!(" (faster than {MAX_COM_SPEED_MPS} m/s)"),
            ));
        }
        Ok(())
    }

    fn record_trail(&mut self) {
        let (c, _) = self.body.com();
        while self.trail.len() >= self.trail_len.max(1) {
            self.trail.pop_front();
        }
        self.trail.push_back([c[0] as f32, c[1] as f32, 0.0]);
    }

    /// How many trail points are kept (at least 1; the oldest beyond it are dropped now).
    pub fn set_trail_len(&mut self, len: usize) {
        self.trail_len = len.max(1);
        while self.trail.len() > self.trail_len {
            self.trail.pop_front();
        }
    }

    /// How many trail points are kept.
    pub fn trail_len(&self) -> usize {
        self.trail_len
    }

    /// The centre-of-mass trail, oldest first: one point every [`TRAIL_EVERY_STEPS`] steps, at
    /// most [`World::trail_len`] ([`TRAIL_LEN`] by default).
    pub fn trail(&self) -> impl ExactSizeIterator<Item = &[f32; 3]> {
        self.trail.iter()
    }

    /// A plain-data snapshot for renderers.
    pub fn scene(&self) -> Scene {
        let mut bodies = Vec::with_capacity(9);
        self.body.scene_bodies(&mut bodies);
        let (c, _) = self.body.com();
        let com = [c[0] as f32, c[1] as f32, 0.0];
        let mut trail: Vec<[f32; 3]> = self.trail.iter().copied().collect();
        trail.push(com);
        let mut loads = Vec::with_capacity(20);
        self.body.loads(&self.torques_nm, &mut loads);
        if let Some(a) = self.push {
            loads.push(crate::sim::scene::Load {
                kind: crate::sim::scene::LoadKind::Push,
                part: a.part,
                origin: a.point_m.to_array(),
                vector: a.force_n.to_array(),
            });
        }
        Scene {
            bodies,
            com,
            trail,
            loads,
            time_s: self.time_s(),
            cycle: self.cycle(),
            in_water: self.body.in_water(),
            meshes: self.body.scene_meshes().to_vec(),
        }
    }

    /// Hex SHA-256 of the full state: clock, RNG position, controller state, every body's pose
    /// and velocity, damage state.
    pub fn digest(&self) -> String {
        let mut h = Sha256::new();
        h.update(self.step_index.to_le_bytes());
        h.update(self.rng.get_word_pos().to_le_bytes());
        for v in self.controller.state() {
            h.update(v.to_bits().to_le_bytes());
        }
        let mut words = Vec::new();
        self.body.state_words(&mut words);
        for w in words {
            h.update(w.to_bits().to_le_bytes());
        }
        self.body.hash_damage(&mut h);
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }
}
