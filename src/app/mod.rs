//! The live lab window (eframe): a fixed-dt driver that steps the world independently of the
//! frame rate, the 3D view drawn by our renderer into a texture shown by egui, bounded history for
//! the plots, and the one place where UI commands are applied to the simulation.
//!
//! The UI (`crate::ui`) only reads state and returns [`UiCommand`]s; [`LabApp::apply`] applies them.

/// The page's links live in the lab layer; this is the path the app and page used.
pub use crate::lab::link;
pub use crate::lab::{
    fast_budget_s, parse_speed, Driver, FrameParts, Lab, LabCommand, Sample, FAST_SHARE,
    HISTORY_LEN, LABEL_WINDOW_CYCLES, MAX_FAST_SIM_WALL_PER_FRAME_S, MAX_FRAME_CREDIT_S,
    MAX_SENSORS, MAX_SIM_WALL_PER_FRAME_S, MAX_STEPS_PER_FRAME, SAMPLE_EVERY,
};
/// What the panels emit and read is defined by `ui`; these are the paths the app and tests use.
pub use crate::ui::{PhaseLines, UiCommand, UiState, PLOT_WINDOWS};

use eframe::egui;
use web_time::Instant;

use crate::analysis::classify::Behaviour;
use crate::render::{pick, OrbitCamera, Renderer};
use crate::scenario::{Damage, Scenario};
use crate::sim::scene::Part;
use crate::sim::world::Command;

/// The 3D view's resolution on a software rasteriser (a third fewer pixels to draw).
pub const SOFTWARE_VIEW_SCALE: f32 = 0.7;

/// The keyboard shortcuts, as the help overlay lists them (MuJoCo's viewer habits where they fit).
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Space", "pause / resume"),
    ("Right arrow", "one step (while paused)"),
    ("F", "follow the robot with the camera, or not"),
    ("P", "plots panel on / off"),
    (
        "F12 or Ctrl+P",
        "screenshot of the window (PNG under out/screenshots/)",
    ),
    ("F1 or ?", "this help"),
    ("left drag", "orbit the camera"),
    ("right / middle / Shift+left drag", "pan"),
    ("wheel", "zoom"),
    ("click a fin (lower leg)", "shorten it, or restore it"),
    (
        "Ctrl+left drag on a body",
        "push it toward the mouse (orange arrow: the force)",
    ),
];

/// Wall seconds a status message stays before it is cleared.
pub const MESSAGE_SHOW_S: f64 = 10.0;

/// The lab application state.
pub struct LabApp {
    /// The world, its driver, history, marks and tracker (no GUI in it).
    pub lab: Lab,
    /// The panels' own settings (follow, overlays, plot window, panels shown).
    pub ui_state: UiState,
    /// Camera.
    pub camera: OrbitCamera,
    /// Part under the mouse.
    pub hover: Option<Part>,
    /// When set, the driver's figures are printed once a second (time of the last print).
    pub perf_log: Option<Instant>,
    view: Option<View3d>,
    last_frame: Option<Instant>,
    /// Where the 3D view was drawn last frame (screen points).
    pub view_rect: Option<egui::Rect>,
    /// The scene and camera of the frame last shown: hover and clicks pick against what the user
    /// saw, not the state the simulation has moved on to since.
    pub shown: Option<(crate::sim::scene::Scene, OrbitCamera)>,
    /// A Ctrl+drag push in progress: the part, the point grabbed (m) and the normal of the plane
    /// through it, facing the camera, in which the mouse moves the target.
    grab: Option<(Part, glam::Vec3, glam::Vec3)>,
    /// The 3D view's render resolution relative to the screen (1: full; less on a software
    /// rasteriser, where its pixels are a large share of a frame).
    pub view_scale: f32,
    /// Screenshots saved so far (for their file names; the web page saves none).
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    screenshots: u32,
    /// Where screenshots go (default `out/screenshots`).
    pub screenshot_dir: std::path::PathBuf,
    /// How long a status message stays (wall seconds; README "The window").
    pub message_show_s: f64,
    /// The message shown and since when.
    message_since: Option<(String, Instant)>,
    /// A window image the integration has delivered and `save_screenshot` has not yet saved.
    screenshot_slot: std::sync::Arc<std::sync::Mutex<Option<std::sync::Arc<egui::ColorImage>>>>,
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
        let lab = Lab::new(&scenario);
        let camera = OrbitCamera::framing(&lab.world.scene());
        Self {
            lab,
            ui_state: UiState::default(),
            camera,
            hover: None,
            perf_log: None,
            view: None,
            last_frame: None,
            view_rect: None,
            shown: None,
            grab: None,
            view_scale: 1.0,
            message_show_s: MESSAGE_SHOW_S,
            message_since: None,
            screenshots: 0,
            screenshot_dir: std::path::Path::new("out").join("screenshots"),
            screenshot_slot: Default::default(),
        }
    }

    /// The scenario the world runs (the world's own: live parameter changes included).
    pub fn scenario(&self) -> &Scenario {
        self.lab.scenario()
    }

    /// The swimmer's behaviour class over the last [`LABEL_WINDOW_CYCLES`] cycles (`None` for
    /// the quadruped, whose classes the paper does not define).
    pub fn behaviour(&self) -> Option<Behaviour> {
        self.lab.behaviour()
    }

    /// Advances the simulation for one frame of `wall_dt_s` seconds (the lab's driver, on this
    /// platform's clock).
    pub fn advance(&mut self, wall_dt_s: f64) {
        let origin = Instant::now();
        self.lab
            .advance(wall_dt_s, &mut || origin.elapsed().as_secs_f64());
    }

    /// Applies UI commands: the one place the UI changes the simulation.
    pub fn apply(&mut self, commands: Vec<UiCommand>) {
        for cmd in commands {
            let lab_cmd = match cmd {
                UiCommand::Sim(c) => Some(LabCommand::Sim(c)),
                UiCommand::TogglePause => Some(LabCommand::TogglePause),
                UiCommand::Step => Some(LabCommand::Step),
                UiCommand::SetSpeed(s) => Some(LabCommand::SetSpeed(s)),
                UiCommand::Reset(seed) => Some(LabCommand::Reset(seed)),
                UiCommand::Load(name) => {
                    match crate::scenario::builtin(&name).map(|t| Scenario::parse(t, &name, &[])) {
                        Some(Ok(s)) => Some(LabCommand::Load(Box::new(s))),
                        Some(Err(e)) => {
                            self.lab.message = Some(e.to_string());
                            None
                        }
                        None => {
                            self.lab.message = Some(format!("no built-in scenario `{name}`"));
                            None
                        }
                    }
                }
                UiCommand::Open(s) => Some(LabCommand::Load(s)),
                UiCommand::Message(m) => {
                    self.lab.message = Some(m);
                    None
                }
                other => {
                    self.apply_view(other);
                    None
                }
            };
            if let Some(c) = lab_cmd {
                let loaded = matches!(c, LabCommand::Load(_));
                if self.lab.apply(c) && loaded {
                    self.camera = OrbitCamera::framing(&self.lab.world.scene());
                }
            }
        }
    }

    /// Applies a command of the window itself (camera, overlays, panels).
    fn apply_view(&mut self, cmd: UiCommand) {
        {
            match cmd {
                UiCommand::SetFollow(f) => self.ui_state.follow = f,
                UiCommand::SetOverlays(o) => self.ui_state.overlays = o,
                UiCommand::SetWindow(w) => self.ui_state.window_cycles = w,
                UiCommand::ShowPlots(v) => self.ui_state.show_plots = v,
                UiCommand::ToggleHelp => self.ui_state.show_help = !self.ui_state.show_help,
                UiCommand::SetCamera(c) => self.camera = c,
                UiCommand::SetHover(p) => self.hover = p,
                UiCommand::SetGrab(g) => self.grab = g,
                // Sent to the window by `ui` (it needs the egui context); the image arrives as an
                // event in a later frame and is saved by `save_screenshot`.
                UiCommand::Screenshot => {}
                // Handled by the lab in `apply`.
                UiCommand::Sim(_)
                | UiCommand::TogglePause
                | UiCommand::Step
                | UiCommand::SetSpeed(_)
                | UiCommand::Reset(_)
                | UiCommand::Load(_)
                | UiCommand::Open(_)
                | UiCommand::Message(_) => {}
            }
        }
    }

    /// Saves a window image the integration delivered (after [`UiCommand::Screenshot`]) as
    /// `<screenshot_dir>/<scenario>-seed<N>-cycle<C>-<k>.png` and says where in the status line.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn save_screenshot(&mut self, ctx: &egui::Context) {
        let image = match self.screenshot_slot.lock() {
            Ok(mut s) => s.take(),
            Err(_) => None,
        };
        let Some(image) = image else {
            return;
        };
        self.screenshots += 1;
        let name = crate::lab::folder_name(&self.scenario().name);
        let dir = self.screenshot_dir.clone();
        let path = dir.join(format!(
            "{name}-seed{}-cycle{:.0}-{}.png",
            self.scenario().seed,
            self.lab.world.cycle(),
            self.screenshots
        ));
        let rgba: Vec<u8> = image
            .pixels
            .iter()
            .flat_map(|c| c.to_srgba_unmultiplied())
            .collect();
        let [w, h] = image.size;
        let saved = std::fs::create_dir_all(&dir)
            .map_err(|e| e.to_string())
            .and_then(|()| {
                crate::render::write_png(&path, w as u32, h as u32, &rgba)
                    .map_err(|e| e.to_string())
            });
        self.lab.message = Some(match saved {
            Ok(()) => format!("screenshot saved: {}", path.display()),
            Err(e) => format!("screenshot not saved to `{}`: {e}", path.display()),
        });
        ctx.request_repaint();
    }

    /// Clears the status message once it has been shown for [`Self::message_show_s`]; a new
    /// message starts its own time.
    fn expire_message(&mut self, now: Instant) {
        match (&self.lab.message, &self.message_since) {
            (Some(m), Some((seen, since))) if seen == m => {
                if now.duration_since(*since).as_secs_f64() >= self.message_show_s {
                    self.lab.message = None;
                    self.message_since = None;
                }
            }
            (Some(m), _) => self.message_since = Some((m.clone(), now)),
            (None, _) => self.message_since = None,
        }
    }

    /// The damage (or repair) a click on `part` asks for: the switch of the part's limb that
    /// the body maps it to (a fin or lower leg toggles between shortened and whole).
    pub fn click_damage(&self, part: Part) -> Option<Damage> {
        self.lab.world.body().click_damage(part)
    }

    /// The 3D view's input this frame as commands, from the state it reads: hover and clicks
    /// picked against the frame shown, Ctrl+drag grabs and pushes, drags and the wheel move the
    /// camera (a pan stops following).
    fn view_input(&self, ui: &egui::Ui, response: &egui::Response) -> Vec<UiCommand> {
        let mut out = Vec::new();
        // Hover and click first, against the frame the user saw (the texture shown until now).
        let mut hover = None;
        if let (Some(pos), Some((shown_scene, shown_camera))) =
            (response.hover_pos(), self.shown.as_ref())
        {
            let (o, d) = view_ray(shown_camera, response.rect, pos);
            hover = pick::pick(shown_scene, o, d);
        }
        out.push(UiCommand::SetHover(hover));
        // Say what a click on the hovered part would do (the damage switch it toggles).
        if let Some(d) = hover.and_then(|p| self.click_damage(p)) {
            let body = self.lab.world.body();
            let what = body
                .damage_toggles()
                .iter()
                .find(|t| t.damage == d || t.repair == d)
                .map(|t| {
                    format!(
                        "click: {} of {} — {}",
                        t.label,
                        body.limb_name(t.limb),
                        if t.damage == d {
                            "damage it"
                        } else {
                            "undo the damage"
                        }
                    )
                });
            if let Some(what) = what {
                response.clone().on_hover_text(what);
            }
        }
        if response.clicked() {
            if let Some(damage) = hover.and_then(|p| self.click_damage(p)) {
                out.push(UiCommand::Sim(Command::Damage(damage)));
            }
        }
        // Ctrl+left drag on a body pushes it: a spring from the point grabbed to the mouse, in
        // the plane through that point facing the camera (MuJoCo's viewer perturbation).
        let ctrl = ui.input(|i| i.modifiers.command);
        let mut grab = self.grab;
        if response.drag_started_by(egui::PointerButton::Primary) && ctrl {
            if let (Some(pos), Some((shown_scene, shown_camera))) =
                (response.interact_pointer_pos(), self.shown.as_ref())
            {
                let (o, d) = view_ray(shown_camera, response.rect, pos);
                if let Some((part, t)) = pick::pick_at(shown_scene, o, d) {
                    let normal = (o - glam::Vec3::from(shown_camera.target)).normalize_or_zero();
                    grab = Some((part, o + d * t, normal));
                    out.push(UiCommand::SetGrab(grab));
                }
            }
        }
        let pushing = grab.is_some();
        if let Some((part, grab, normal)) = grab {
            // The mouse is over the frame shown: its camera makes the ray, as for the grab.
            let camera = self.shown.as_ref().map_or(self.camera, |(_, c)| *c);
            if let Some(pos) = response
                .interact_pointer_pos()
                .filter(|_| response.dragged())
            {
                let (o, d) = view_ray(&camera, response.rect, pos);
                let denom = d.dot(normal);
                if denom.abs() > 1e-4 {
                    let target = o + d * ((grab - o).dot(normal) / denom);
                    out.push(UiCommand::Sim(Command::Push(Some(
                        crate::sim::world::Push {
                            part,
                            grab_m: grab.to_array(),
                            target_m: target.to_array(),
                        },
                    ))));
                }
            }
            if response.drag_stopped() || !response.dragged() {
                out.push(UiCommand::SetGrab(None));
                out.push(UiCommand::Sim(Command::Push(None)));
            }
        }
        let mut camera = self.camera;
        let pan = !pushing
            && (response.dragged_by(egui::PointerButton::Secondary)
                || response.dragged_by(egui::PointerButton::Middle)
                || (response.dragged_by(egui::PointerButton::Primary)
                    && ui.input(|i| i.modifiers.shift)));
        if pan {
            // Move the target in the ground plane, as far as the mouse moved at that distance.
            let d = response.drag_delta();
            let scale = camera.distance_m * 0.0015;
            let (sy, cy) = camera.yaw_rad.sin_cos();
            let right = glam::Vec3::new(-sy, cy, 0.0);
            let toward = glam::Vec3::new(-cy, -sy, 0.0);
            let t = glam::Vec3::from(camera.target) - right * d.x * scale + toward * d.y * scale;
            camera.target = t.to_array();
            if self.ui_state.follow {
                out.push(UiCommand::SetFollow(false));
            }
        } else if response.dragged() && !pushing {
            let d = response.drag_delta();
            camera.yaw_rad -= d.x * 0.01;
            camera.pitch_rad = (camera.pitch_rad + d.y * 0.01).clamp(0.05, 1.5);
        }
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if response.hovered() && scroll != 0.0 {
            camera.distance_m = (camera.distance_m * (1.0 - scroll * 0.002)).clamp(0.3, 50.0);
        }
        if camera != self.camera {
            out.push(UiCommand::SetCamera(camera));
        }
        out
    }

    /// The 3D view: its texture, its input (as commands, applied at once) and the frame drawn.
    fn view_ui(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
        let Some(rs) = frame.wgpu_render_state() else {
            ui.label("no wgpu render state");
            return;
        };
        let avail = ui.available_size();
        let ppp = ui.ctx().pixels_per_point();
        let scale = self.view_scale;
        let size = [
            (avail.x * ppp * scale).max(16.0) as u32,
            (avail.y * ppp * scale).max(16.0) as u32,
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
        let Some(v) = self.view.as_ref() else {
            return;
        };
        let response = ui.add(
            egui::Image::new((
                v.id,
                egui::vec2(size[0] as f32 / ppp / scale, size[1] as f32 / ppp / scale),
            ))
            .sense(egui::Sense::click_and_drag()),
        );
        self.view_rect = Some(response.rect);
        // The view's input becomes commands (camera, hover, grab, damage, push), applied here by
        // the one `apply` before the frame is drawn with them.
        let commands = self.view_input(ui, &response);
        self.apply(commands);
        // Then draw the present state into the texture egui paints at the end of this frame.
        let scene = self.lab.world.scene();
        if self.ui_state.follow {
            self.camera.target = scene.com;
        }
        let Some(v) = self.view.as_mut() else {
            return;
        };
        v.renderer.highlight = self.hover;
        v.renderer.overlays = self.ui_state.overlays;
        v.renderer
            .render(&v.view, size[0], size[1], &scene, &self.camera);
        self.shown = Some((scene, self.camera));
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
        let mut commands = shortcut_commands(ui.ctx(), self);
        #[cfg(not(target_arch = "wasm32"))]
        commands.extend(dropped_commands(ui.ctx()));
        #[cfg(not(target_arch = "wasm32"))]
        self.save_screenshot(ui.ctx());
        if self.ui_state.show_help {
            let mut open = true;
            egui::Window::new("Keys and mouse")
                .open(&mut open)
                .collapsible(false)
                .resizable(false)
                .anchor(egui::Align2::CENTER_CENTER, egui::vec2(0.0, 0.0))
                .show(ui.ctx(), |ui| {
                    egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                        for (key, what) in SHORTCUTS {
                            ui.strong(*key);
                            ui.label(*what);
                            ui.end_row();
                        }
                    });
                });
            if !open {
                commands.push(UiCommand::ToggleHelp);
            }
        }
        let mut parts = FrameParts::default();
        let t = Instant::now();
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(270.0)
            .show(ui, |ui| {
                // Scrolls when the window is shorter than the panel (the page at 1280×713).
                egui::ScrollArea::vertical().show(ui, |ui| {
                    commands.extend(crate::ui::controls_ui(ui, &self.lab, &self.ui_state));
                });
            });
        parts.panel_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        if self.ui_state.show_plots {
            egui::Panel::bottom("plots")
                .resizable(true)
                .default_size(300.0)
                .min_size(180.0)
                .show(ui, |ui| {
                    commands.extend(crate::ui::plots_ui(ui, &self.lab, &self.ui_state));
                });
        }
        parts.plots_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        egui::CentralPanel::no_frame().show(ui, |ui| {
            self.view_ui(ui, frame);
        });
        parts.view_s = t.elapsed().as_secs_f64();
        self.lab.driver.parts_s.smooth(parts);
        if commands.contains(&UiCommand::Screenshot) {
            let slot = self.screenshot_slot.clone();
            ui.ctx().request_screenshot(move |image| {
                if let Ok(mut s) = slot.lock() {
                    *s = Some(image);
                }
            });
        }
        self.apply(commands);
        self.expire_message(now);
        if let Some(last) = self.perf_log {
            if now.duration_since(last).as_secs_f64() >= 1.0 {
                let d = &self.lab.driver;
                println!(
                    "lab: cycle {:.1} fps {:.1} steps_per_s {:.0} real_time {:.2} draw_ms {:.1} sim_ms {:.1} view_ms {:.1} panel_ms {:.1} plots_ms {:.1}",
                    self.lab.world.cycle(),
                    d.fps,
                    d.steps_per_s,
                    d.real_time_factor,
                    1e3 * d.draw_s,
                    1e3 * d.sim_s,
                    1e3 * d.parts_s.view_s,
                    1e3 * d.parts_s.panel_s,
                    1e3 * d.parts_s.plots_s
                );
                self.perf_log = Some(now);
            }
        }
        ui.ctx().request_repaint();
    }
}

/// The world ray (origin, unit direction) under screen point `pos` of the 3D view drawn at
/// `rect` by `camera`.
fn view_ray(camera: &OrbitCamera, rect: egui::Rect, pos: egui::Pos2) -> (glam::Vec3, glam::Vec3) {
    let local = pos - rect.min;
    camera.ray(
        local.x,
        local.y,
        rect.width().max(1.0),
        rect.height().max(1.0),
    )
}

/// The commands of this frame's shortcut keys ([`SHORTCUTS`]). The keys are consumed here, before
/// any panel is drawn, so a focused button or slider never takes them (Space would otherwise
/// click a focused button); a focused text field keeps its keys.
pub fn shortcut_commands(ctx: &egui::Context, app: &LabApp) -> Vec<UiCommand> {
    use egui::{Key, Modifiers};
    let mut out = Vec::new();
    if ctx.text_edit_focused() {
        return out;
    }
    ctx.input_mut(|i| {
        if i.consume_key(Modifiers::NONE, Key::Space) {
            out.push(UiCommand::TogglePause);
        }
        // Taken only when it acts: running, Right stays the focused slider's.
        if app.lab.driver.paused && i.consume_key(Modifiers::NONE, Key::ArrowRight) {
            out.push(UiCommand::Step);
        }
        if i.consume_key(Modifiers::NONE, Key::F) {
            out.push(UiCommand::SetFollow(!app.ui_state.follow));
        }
        if i.consume_key(Modifiers::NONE, Key::P) {
            out.push(UiCommand::ShowPlots(!app.ui_state.show_plots));
        }
        if i.consume_key(Modifiers::NONE, Key::F12) || i.consume_key(Modifiers::COMMAND, Key::P) {
            out.push(UiCommand::Screenshot);
        }
        // Escape only while the help is open: otherwise it stays egui's (closing popups).
        if i.consume_key(Modifiers::NONE, Key::F1)
            || i.consume_key(Modifiers::NONE, Key::Questionmark)
            || (app.ui_state.show_help && i.consume_key(Modifiers::NONE, Key::Escape))
        {
            out.push(UiCommand::ToggleHelp);
        }
    });
    out
}

/// Files dropped on the window this frame as commands: a robot file or a scenario file opens from
/// its start; one that cannot be read or loaded becomes a message naming the file and the field.
/// The file and what it names are read under [`crate::files`]' rules, like a file named on the
/// command line.
#[cfg(not(target_arch = "wasm32"))]
pub fn dropped_commands(ctx: &egui::Context) -> Vec<UiCommand> {
    let files = ctx.input(|i| i.raw.dropped_files.clone());
    files
        .iter()
        .flat_map(|f| {
            let path = f.path().to_path_buf();
            let access = crate::files::Access::for_file(&path);
            let read = |p: &std::path::Path| access.read(p);
            // Read under the file rule (a regular file of bounded size), not by egui's
            // unbounded `bytes()`: a dropped `/dev/zero` or FIFO must not hang the window.
            let opened = crate::files::read_named_text(&path)
                .map_err(|e| format!("`{}`: {e}", path.display()))
                .and_then(|text| crate::lab::scenario_from_text(&text, &path, &[], &read));
            opened_commands(opened, &path.display().to_string())
        })
        .collect()
}

/// The commands that open a loaded file: the scenario, then what its import noted (or why it
/// could not be opened).
pub fn opened_commands(opened: Result<crate::lab::Opened, String>, name: &str) -> Vec<UiCommand> {
    match opened {
        Ok(o) => {
            let mut cmds = vec![UiCommand::Open(Box::new(o.scenario))];
            if !o.notes.is_empty() {
                cmds.push(UiCommand::Message(format!(
                    "opened `{name}`: {}",
                    o.notes.join("; ")
                )));
            }
            cmds
        }
        Err(e) => vec![UiCommand::Message(format!("could not open `{name}`: {e}"))],
    }
}

/// How the lab window starts.
#[derive(Debug, Clone)]
pub struct LabStart {
    /// The scenario.
    pub scenario: Scenario,
    /// Initial speed (`None` = as fast as possible).
    pub speed: Option<f64>,
    /// Print the driver's figures once a second.
    pub perf_log: bool,
    /// Show the plots panel.
    pub plots: bool,
}

/// Opens the lab window. Fails with a clear message when there is no display.
#[cfg(not(target_arch = "wasm32"))]
pub fn run_window(start: LabStart) -> anyhow::Result<()> {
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
        Box::new(move |cc| {
            let software = cc.wgpu_render_state.as_ref().is_some_and(|rs| {
                rs.adapter.get_info().device_type == wgpu::DeviceType::Cpu
            });
            // The window's theme, the same on every system and in the page.
            cc.egui_ctx.set_theme(egui::Theme::Dark);
            let mut app = LabApp::new(start.scenario);
            if software {
                // On a software rasteriser (llvmpipe), measured: egui's anti-aliasing feathering
                // costs ≈ 8 % of a frame and the 3D view's pixels ≈ 15 ms; both are cut.
                cc.egui_ctx.tessellation_options_mut(|o| o.feathering = false);
                app.view_scale = SOFTWARE_VIEW_SCALE;
            }
            app.lab.driver.speed = start.speed;
            app.perf_log = start.perf_log.then(Instant::now);
            app.ui_state.show_plots = start.plots;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| {
        anyhow::anyhow!(
            "the lab window failed: {}\n(is the display reachable? headless, use `chaoslab run` or `chaoslab snapshot`)",
            without_source_paths(&e.to_string())
        )
    })
}

/// A dependency's error text without the source locations some put in it (`os error at
/// /…/winit-0.30/src/…/mod.rs:788: Failed to open …` → `os error: Failed to open …`): a user
/// message names no file of the build machine.
pub fn without_source_paths(message: &str) -> String {
    let mut out = String::new();
    let mut rest = message;
    while let Some(at) = rest.find(" at /").or_else(|| rest.find(" at C:\\")) {
        out.push_str(&rest[..at]);
        let tail = &rest[at + 4..];
        // Skip the path (up to the next whitespace) if it is a source location `….rs:line`.
        let token = tail.find(char::is_whitespace).unwrap_or(tail.len());
        match tail[..token].find(".rs:") {
            Some(rs) => {
                // `line` and an optional `:column`.
                let mut after = &tail[rs + 4..];
                for _ in 0..2 {
                    let digits = after
                        .find(|c: char| !c.is_ascii_digit())
                        .unwrap_or(after.len());
                    after = &after[digits..];
                    match after.strip_prefix(':') {
                        Some(a) if a.starts_with(|c: char| c.is_ascii_digit()) => after = a,
                        _ => break,
                    }
                }
                rest = after;
            }
            None => {
                out.push_str(" at ");
                rest = tail;
            }
        }
    }
    out.push_str(rest);
    out
}

/// Hands a window image to the app as the integration does after a screenshot request (for
/// tests, which have no integration).
impl LabApp {
    /// Delivers `image` as if the window had been captured.
    pub fn deliver_screenshot(&self, image: egui::ColorImage) {
        if let Ok(mut s) = self.screenshot_slot.lock() {
            *s = Some(std::sync::Arc::new(image));
        }
    }
}

#[cfg(test)]
mod message_tests {
    #[test]
    fn source_paths_are_cut_from_dependency_errors() {
        let e = "winit EventLoopError: os error at /root/.cargo/registry/src/index/winit-0.30.13/src/platform_impl/linux/mod.rs:788: Failed to open connection to X server";
        assert_eq!(
            super::without_source_paths(e),
            "winit EventLoopError: os error: Failed to open connection to X server"
        );
        assert_eq!(super::without_source_paths("plain"), "plain");
    }
}
