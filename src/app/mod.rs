//! The live lab window (eframe): a fixed-dt driver that steps the world independently of the
//! frame rate, the 3D view drawn by our renderer into a texture shown by egui, bounded history for
//! the plots, and the one place where UI commands are applied to the simulation.
//!
//! The UI (`crate::ui`) only reads state and returns [`UiCommand`]s; [`LabApp::apply`] applies them.

use std::collections::VecDeque;

use eframe::egui;
use std::time::Instant;

use crate::render::{pick, OrbitCamera, Renderer};
use crate::scenario::{Damage, Scenario};
use crate::sim::scene::Part;
use crate::sim::world::Command;
use crate::World;

/// Longest stretch of wall time spent simulating in one frame (s), so the UI never freezes.
pub const MAX_SIM_WALL_PER_FRAME_S: f64 = 0.025;
/// History length (samples); one sample every [`SAMPLE_EVERY`] steps.
pub const HISTORY_LEN: usize = 20_000;
/// Steps between history samples (0.1 s of simulated time).
pub const SAMPLE_EVERY: u64 = 40;

/// A request from the UI.
#[derive(Debug, Clone, PartialEq)]
pub enum UiCommand {
    /// A change to the simulation (damage, parameters, E_d reset).
    Sim(Command),
    /// Pause or resume.
    TogglePause,
    /// One step while paused.
    Step,
    /// Simulated seconds per wall second; `None` = as fast as possible.
    SetSpeed(Option<f64>),
    /// Restart the current scenario with this seed.
    Reset(u64),
    /// Load a built-in scenario.
    Load(String),
    /// Follow the robot with the camera, or not.
    SetFollow(bool),
}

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
    /// Joint angles of the first four limbs (rad).
    pub theta: [f64; 4],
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
    /// Measured frames per second.
    pub fps: f64,
}

impl Default for Driver {
    fn default() -> Self {
        Self {
            paused: false,
            speed: Some(1.0),
            debt_s: 0.0,
            steps_per_s: 0.0,
            real_time_factor: 0.0,
            fps: 0.0,
        }
    }
}

/// The lab application state.
pub struct LabApp {
    /// The simulation.
    pub world: World,
    /// The scenario it was built from.
    pub scenario: Scenario,
    /// The stepping policy.
    pub driver: Driver,
    /// Bounded history for the plots.
    pub history: VecDeque<Sample>,
    /// Cycles at which damage happened (for plot markers).
    pub damage_marks: Vec<f64>,
    /// Camera.
    pub camera: OrbitCamera,
    /// Camera follows the centre of mass.
    pub follow: bool,
    /// Part under the mouse.
    pub hover: Option<Part>,
    /// Last error to show.
    pub message: Option<String>,
    /// Plot window in cycles.
    pub window_cycles: f64,
    view: Option<View3d>,
    last_frame: Option<Instant>,
    /// Where the 3D view was drawn last frame (screen points).
    pub view_rect: Option<egui::Rect>,
}

struct View3d {
    renderer: Renderer,
    /// Kept alive for the view and the egui texture that sample it.
    _texture: wgpu::Texture,
    view: wgpu::TextureView,
    id: egui::TextureId,
    size: [u32; 2],
}

impl LabApp {
    /// A lab running `scenario`.
    pub fn new(scenario: Scenario) -> Self {
        let world = World::new(&scenario);
        let camera = OrbitCamera::framing(&world.scene());
        Self {
            world,
            scenario,
            driver: Driver::default(),
            history: VecDeque::with_capacity(HISTORY_LEN),
            damage_marks: Vec::new(),
            camera,
            follow: true,
            hover: None,
            message: None,
            window_cycles: 200.0,
            view: None,
            last_frame: None,
            view_rect: None,
        }
    }

    fn sample(&mut self) {
        let c = self.world.controller();
        let n_units = c.n_osc() / 2;
        let stride = (n_units / 4).max(1);
        let s = Sample {
            cycle: self.world.cycle(),
            e: c.e(),
            e_d: c.e_d(),
            mu: c.mu(),
            eta: c.eta(),
            theta: std::array::from_fn(|k| self.world.body().joint(k * stride).0),
        };
        if self.history.len() == HISTORY_LEN {
            self.history.pop_front();
        }
        self.history.push_back(s);
    }

    /// Advances the simulation for one frame of `wall_dt_s` seconds.
    pub fn advance(&mut self, wall_dt_s: f64) {
        if wall_dt_s > 0.0 {
            self.driver.fps = 0.9 * self.driver.fps + 0.1 / wall_dt_s;
        }
        if self.driver.paused {
            self.driver.debt_s = 0.0;
            return;
        }
        let dt = crate::sim::DT_S;
        let started = Instant::now();
        let target_steps = match self.driver.speed {
            Some(s) => {
                self.driver.debt_s += wall_dt_s.min(0.1) * s;
                (self.driver.debt_s / dt).floor() as u64
            }
            None => u64::MAX,
        };
        let mut done = 0u64;
        while done < target_steps {
            if let Err(e) = self.world.step() {
                self.message = Some(e.to_string());
                self.driver.paused = true;
                break;
            }
            done += 1;
            if self.world.step_index() % SAMPLE_EVERY == 0 {
                self.sample();
            }
            if done % 64 == 0 && started.elapsed().as_secs_f64() > MAX_SIM_WALL_PER_FRAME_S {
                break;
            }
        }
        if self.driver.speed.is_some() {
            self.driver.debt_s = (self.driver.debt_s - done as f64 * dt).max(0.0);
            // Do not build up a backlog that the cap cannot pay.
            self.driver.debt_s = self.driver.debt_s.min(0.1);
        }
        if wall_dt_s > 0.0 {
            let rate = done as f64 / wall_dt_s;
            self.driver.steps_per_s = 0.9 * self.driver.steps_per_s + 0.1 * rate;
            self.driver.real_time_factor = self.driver.steps_per_s * dt;
        }
    }

    /// Applies UI commands: the one place the UI changes the simulation.
    pub fn apply(&mut self, commands: Vec<UiCommand>) {
        for cmd in commands {
            match cmd {
                UiCommand::Sim(c) => {
                    if matches!(c, Command::Damage(_)) {
                        self.damage_marks.push(self.world.cycle());
                    }
                    if let Command::SetController(p) = &c {
                        if let Err(e) = p.validate("controller.") {
                            self.message = Some(e.to_string());
                            continue;
                        }
                        self.scenario.controller = p.clone();
                    }
                    self.world.apply(&c);
                }
                UiCommand::TogglePause => self.driver.paused = !self.driver.paused,
                UiCommand::Step => {
                    if let Err(e) = self.world.step() {
                        self.message = Some(e.to_string());
                    }
                }
                UiCommand::SetSpeed(s) => self.driver.speed = s,
                UiCommand::Reset(seed) => {
                    self.scenario.seed = seed;
                    self.world = World::new(&self.scenario);
                    self.history.clear();
                    self.damage_marks.clear();
                }
                UiCommand::Load(name) => {
                    match crate::scenario::builtin(&name).map(|t| Scenario::parse(t, &name, &[])) {
                        Some(Ok(s)) => {
                            self.scenario = s;
                            self.world = World::new(&self.scenario);
                            self.history.clear();
                            self.damage_marks.clear();
                            self.camera = OrbitCamera::framing(&self.world.scene());
                        }
                        Some(Err(e)) => self.message = Some(e.to_string()),
                        None => self.message = Some(format!("no built-in scenario `{name}`")),
                    }
                }
                UiCommand::SetFollow(f) => self.follow = f,
            }
        }
    }

    /// The damage (or repair) a click on `part` asks for: a fin or lower leg toggles between
    /// shortened and whole.
    pub fn click_damage(&self, part: Part) -> Option<Damage> {
        let body = self.world.body();
        match (part, body.as_swimmer(), body.as_quadruped()) {
            (Part::Fin(k), Some(s), _) => {
                let k = k as usize;
                let fraction = if s.fin_fraction(k) < 1.0 { 1.0 } else { 0.1 };
                Some(Damage::ShortenFin {
                    arm: k + 1,
                    fraction,
                })
            }
            (Part::Fin(k), _, Some(q)) => {
                let k = k as usize;
                let fraction = if q.lower_fraction(k) < 1.0 { 1.0 } else { 0.5 };
                Some(Damage::ShortenLowerLeg {
                    leg: k + 1,
                    fraction,
                })
            }
            _ => None,
        }
    }

    fn view_ui(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) -> Vec<UiCommand> {
        let mut out = Vec::new();
        let Some(rs) = frame.wgpu_render_state() else {
            ui.label("no wgpu render state");
            return out;
        };
        let avail = ui.available_size();
        let ppp = ui.ctx().pixels_per_point();
        let size = [
            (avail.x * ppp).max(16.0) as u32,
            (avail.y * ppp).max(16.0) as u32,
        ];
        if self.view.as_ref().is_none_or(|v| v.size != size) {
            let renderer = match self.view.take() {
                Some(v) => v.renderer,
                None => Renderer::new(
                    rs.device.clone(),
                    rs.queue.clone(),
                    crate::render::COLOR_FORMAT,
                ),
            };
            let texture = crate::render::create_target(
                &rs.device,
                "3d view",
                size[0],
                size[1],
                crate::render::COLOR_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            );
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let id = rs.renderer.write().register_native_texture(
                &rs.device,
                &view,
                wgpu::FilterMode::Linear,
            );
            self.view = Some(View3d {
                renderer,
                _texture: texture,
                view,
                id,
                size,
            });
        }
        let scene = self.world.scene();
        if self.follow {
            self.camera.target = scene.com;
        }
        let Some(v) = self.view.as_mut() else {
            return out;
        };
        v.renderer.highlight = self.hover;
        v.renderer
            .render(&v.view, size[0], size[1], &scene, &self.camera);
        let response = ui.add(
            egui::Image::new((v.id, egui::vec2(size[0] as f32 / ppp, size[1] as f32 / ppp)))
                .sense(egui::Sense::click_and_drag()),
        );
        self.view_rect = Some(response.rect);
        if response.dragged() {
            let d = response.drag_delta();
            self.camera.yaw_rad -= d.x * 0.01;
            self.camera.pitch_rad = (self.camera.pitch_rad + d.y * 0.01).clamp(0.05, 1.5);
        }
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if response.hovered() && scroll != 0.0 {
            self.camera.distance_m =
                (self.camera.distance_m * (1.0 - scroll * 0.002)).clamp(0.3, 50.0);
        }
        self.hover = None;
        if let Some(pos) = response.hover_pos() {
            let local = pos - response.rect.min;
            let (rw, rh) = (
                response.rect.width().max(1.0),
                response.rect.height().max(1.0),
            );
            let (o, d) = self.camera.ray(local.x, local.y, rw, rh);
            self.hover = pick::pick(&scene, o, d);
        }
        if response.clicked() {
            if let Some(damage) = self.hover.and_then(|p| self.click_damage(p)) {
                out.push(UiCommand::Sim(Command::Damage(damage)));
            }
        }
        out
    }
}

impl eframe::App for LabApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let now = Instant::now();
        let wall_dt = self
            .last_frame
            .map_or(0.0, |t| now.duration_since(t).as_secs_f64());
        self.last_frame = Some(now);
        self.advance(wall_dt);
        let mut commands = Vec::new();
        ui.input(|i| {
            if i.key_pressed(egui::Key::Space) {
                commands.push(UiCommand::TogglePause);
            }
            if i.key_pressed(egui::Key::ArrowRight) && self.driver.paused {
                commands.push(UiCommand::Step);
            }
        });
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(270.0)
            .show(ui, |ui| {
                commands.extend(crate::ui::controls_ui(ui, self));
            });
        egui::Panel::bottom("plots")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| {
                crate::ui::plots_ui(ui, self);
            });
        egui::CentralPanel::no_frame().show(ui, |ui| {
            commands.extend(self.view_ui(ui, frame));
        });
        self.apply(commands);
        ui.ctx().request_repaint();
    }
}

/// Opens the lab window on `scenario`. Fails with a clear message when there is no display.
pub fn run_window(scenario: Scenario) -> anyhow::Result<()> {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        anyhow::bail!(
            "no display: neither DISPLAY nor WAYLAND_DISPLAY is set, so the lab window cannot open.\n\
             Run headless instead:\n  chaoslab run swimmer --cycles 200 --out out/demo\n  \
             chaoslab snapshot swimmer --cycles 20 --out shot.png\n  chaoslab bench\n\
             (or start a virtual display: `Xvfb :99 & DISPLAY=:99 cargo run --release`)"
        );
    }
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1280.0, 820.0])
            .with_title("chaoslab"),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "chaoslab",
        options,
        Box::new(move |_cc| Ok(Box::new(LabApp::new(scenario)))),
    )
    .map_err(|e| anyhow::anyhow!("the lab window failed: {e}"))
}
