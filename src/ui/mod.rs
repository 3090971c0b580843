//! egui panels of the lab. They read the lab ([`crate::lab::Lab`]) and their own [`UiState`] and
//! return [`UiCommand`]s, defined here; they never change anything themselves (the app applies
//! the commands in one place). `ui` knows nothing of the app.

use eframe::egui;
use egui_plot::{Legend, Line, Plot, VLine};

use crate::lab::{Lab, Sample, LABEL_WINDOW_CYCLES, MAX_SENSORS};
use crate::render::{OrbitCamera, Overlays};
use crate::scenario::BUILTIN;
use crate::sim::scene::Part;
use crate::sim::scene::ARM_COLOURS;
use crate::sim::world::Command;

/// Plot windows offered, in cycles (`None` = all the history).
pub const PLOT_WINDOWS: [Option<f64>; 5] =
    [Some(10.0), Some(50.0), Some(200.0), Some(1000.0), None];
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
    /// Which overlays the 3D view draws.
    SetOverlays(Overlays),
    /// Plot window in cycles (`None` = all the history).
    SetWindow(Option<f64>),
    /// Show or hide the plots panel.
    ShowPlots(bool),
    /// Show or hide the help overlay (keys and mouse).
    ToggleHelp,
    /// The 3D view's camera.
    SetCamera(OrbitCamera),
    /// The part under the mouse (highlighted), or none.
    SetHover(Option<Part>),
    /// A Ctrl+drag push starts (part, point grabbed, normal of the drag plane) or ends.
    SetGrab(Option<(Part, glam::Vec3, glam::Vec3)>),
    /// Save a PNG of the whole window (native: under `out/screenshots/`).
    Screenshot,
    /// Run this scenario from its start (a file dropped on the window).
    Open(Box<crate::scenario::Scenario>),
    /// Show this message (e.g. why a dropped file could not be loaded).
    Message(String),
}

/// The plots' phase-difference lines (limbs 1–2, 1–3, …, 1–n; points of cycle and π), shared
/// between the cache and the frame that draws them.
pub type PhaseLines = std::rc::Rc<Vec<Vec<[f64; 2]>>>;

/// The phase lines with the (window start, end, stride) they were computed for.
type PhaseCache = ((f64, f64, usize, usize), PhaseLines);

/// The panels' own settings, which the window holds and the panels read (they change them only
/// through [`UiCommand`]s), with the plots' phase-line cache.
#[derive(Debug)]
pub struct UiState {
    /// Camera follows the centre of mass.
    pub follow: bool,
    /// Overlays of the 3D view.
    pub overlays: Overlays,
    /// Plot window in cycles (`None` = all the history).
    pub window_cycles: Option<f64>,
    /// The plots panel is shown.
    pub show_plots: bool,
    /// The help overlay is open.
    pub show_help: bool,
    /// The phase-difference lines last computed for the plots: (window start, end, stride) and
    /// the three lines; reused until the window moves on by a hundredth of its length.
    phase_cache: std::cell::RefCell<Option<PhaseCache>>,
}

impl Default for UiState {
    fn default() -> Self {
        Self {
            follow: true,
            overlays: Overlays::default(),
            window_cycles: Some(200.0),
            show_plots: true,
            show_help: false,
            phase_cache: Default::default(),
        }
    }
}

impl UiState {
    /// The phase differences of limb 1 to each other limb (in π; as many as the robot has, up to
    /// [`crate::lab::MAX_PLOT_LIMBS`]) over the history from cycle `start` to `end`, every
    /// `stride`-th sample: the analytic signal of each limb's joint angle (rustfft), cached while
    /// the window has moved less than 1 % of its length (at least 0.5 cycle), so a frame does
    /// not redo an FFT per limb of up to 20 000 samples.
    pub fn phase_lines(&self, lab: &Lab, start: f64, end: f64, stride: usize) -> PhaseLines {
        let n = plot_limbs(lab);
        let span = if start.is_finite() { end - start } else { end };
        let tolerance = (0.01 * span).max(0.5);
        if let Some(((s0, e0, st0, n0), lines)) = self.phase_cache.borrow().as_ref() {
            let same_window =
                (s0.is_infinite() && start.is_infinite()) || (end - start - (e0 - s0)).abs() < 1e-9;
            if same_window && *st0 == stride && *n0 == n && end >= *e0 && end - e0 < tolerance {
                return lines.clone();
            }
        }
        let samples: Vec<&Sample> = lab.history.iter().filter(|s| s.cycle >= start).collect();
        let phases: Vec<Vec<f64>> = (0..n)
            .map(|k| {
                crate::analysis::phase::instantaneous_phase(
                    &samples.iter().map(|s| s.theta[k]).collect::<Vec<_>>(),
                )
            })
            .collect();
        let lines: Vec<Vec<[f64; 2]>> = (1..n)
            .map(|i| {
                let d = crate::analysis::phase::phase_difference(&phases[0], &phases[i]);
                samples
                    .iter()
                    .zip(d.iter())
                    .step_by(stride.max(1))
                    .map(|(s, v)| [s.cycle, v / std::f64::consts::PI])
                    .collect()
            })
            .collect();
        let lines = std::rc::Rc::new(lines);
        *self.phase_cache.borrow_mut() = Some(((start, end, stride, n), lines.clone()));
        lines
    }
}

/// How many limbs the plots show: the robot's, up to [`crate::lab::MAX_PLOT_LIMBS`].
fn plot_limbs(lab: &Lab) -> usize {
    lab.world
        .body()
        .limb_count()
        .clamp(1, crate::lab::MAX_PLOT_LIMBS)
}

fn arm_colour(k: usize) -> egui::Color32 {
    let c = ARM_COLOURS[k % ARM_COLOURS.len()];
    egui::Color32::from_rgb(
        (c[0] * 255.0) as u8,
        (c[1] * 255.0) as u8,
        (c[2] * 255.0) as u8,
    )
}

/// The control panel: clock, speed, scenario, controller parameters and toggles, damage.
pub fn controls_ui(ui: &mut egui::Ui, lab: &Lab, state: &UiState) -> Vec<UiCommand> {
    let mut out = Vec::new();
    status_ui(ui, lab);
    run_ui(ui, lab, state, &mut out);
    ui.separator();
    scenario_ui(ui, lab, &mut out);
    ui.separator();
    controller_ui(ui, lab, &mut out);
    ui.separator();
    damage_ui(ui, lab, &mut out);
    out
}

/// The clock, the frame rate and the controller's state.
fn status_ui(ui: &mut egui::Ui, lab: &Lab) {
    let w = &lab.world;
    let c = w.controller();
    ui.heading("chaoslab");
    ui.label(format!("t = {:.1} s, cycle {:.1}", w.time_s(), w.cycle()));
    ui.label(format!(
        "{:.0} fps, {:.0} steps/s, {:.1}× real time",
        lab.driver.fps, lab.driver.steps_per_s, lab.driver.real_time_factor
    ));
    ui.label(format!(
        "per frame: draw {:.1} ms, simulate {:.1} ms",
        1e3 * lab.driver.draw_s,
        1e3 * lab.driver.sim_s
    ));
    ui.label(format!(
        "E {:.4} m/s  E_d {:.4}  μ {:.2e}  η {:.2}",
        c.e(),
        c.e_d(),
        c.mu(),
        c.eta()
    ));
    if let Some(b) = lab.behaviour() {
        ui.label(format!(
            "behaviour (last {} cycles): {}",
            LABEL_WINDOW_CYCLES,
            b.label()
        ));
    }
    if let Some(m) = &lab.message {
        ui.colored_label(egui::Color32::LIGHT_RED, m);
    }
}

/// Pause and step, keys and screenshot, speed, and what the view shows.
fn run_ui(ui: &mut egui::Ui, lab: &Lab, state: &UiState, out: &mut Vec<UiCommand>) {
    let w = &lab.world;
    ui.horizontal(|ui| {
        if ui
            .button(if lab.driver.paused {
                "Resume (Space)"
            } else {
                "Pause (Space)"
            })
            .clicked()
        {
            out.push(UiCommand::TogglePause);
        }
        if ui
            .add_enabled(lab.driver.paused, egui::Button::new("Step (Right)"))
            .clicked()
        {
            out.push(UiCommand::Step);
        }
    });
    ui.horizontal(|ui| {
        if ui.button("Keys (F1)").clicked() {
            out.push(UiCommand::ToggleHelp);
        }
        #[cfg(not(target_arch = "wasm32"))]
        if ui
            .button("Screenshot (F12)")
            .on_hover_text("PNG of the window under out/screenshots/")
            .clicked()
        {
            out.push(UiCommand::Screenshot);
        }
    });
    ui.horizontal_wrapped(|ui| {
        ui.label("speed");
        for (label, s) in [
            ("0.1×", Some(0.1)),
            ("1×", Some(1.0)),
            ("10×", Some(10.0)),
            ("max", None),
        ] {
            if ui.selectable_label(lab.driver.speed == s, label).clicked() {
                out.push(UiCommand::SetSpeed(s));
            }
        }
    });
    let mut show = state.show_plots;
    if ui.checkbox(&mut show, "plots").changed() {
        out.push(UiCommand::ShowPlots(show));
    }
    let mut follow = state.follow;
    if ui.checkbox(&mut follow, "follow robot").changed() {
        out.push(UiCommand::SetFollow(follow));
    }
    let mut o = state.overlays;
    let mut changed = false;
    ui.horizontal_wrapped(|ui| {
        changed |= ui.checkbox(&mut o.trail, "COM trail").changed();
        if w.body().in_water() {
            changed |= ui.checkbox(&mut o.fluid_forces, "fluid forces").changed();
        }
        changed |= ui
            .checkbox(&mut o.joint_torques, "muscle torques")
            .changed();
    });
    if o.fluid_forces || o.joint_torques {
        changed |= ui
            .add(
                egui::Slider::new(&mut o.arrow_scale, 0.1..=10.0)
                    .logarithmic(true)
                    .text("arrow scale"),
            )
            .changed();
    }
    if changed {
        out.push(UiCommand::SetOverlays(o));
    }
}

/// The scenario picker and the seed.
fn scenario_ui(ui: &mut egui::Ui, lab: &Lab, out: &mut Vec<UiCommand>) {
    egui::ComboBox::from_label("scenario")
        .selected_text(lab.scenario().name.clone())
        .show_ui(ui, |ui| {
            for (name, _) in BUILTIN {
                if ui
                    .selectable_label(lab.scenario().name == *name, *name)
                    .clicked()
                {
                    out.push(UiCommand::Load(name.to_string()));
                }
            }
        });
    ui.horizontal(|ui| {
        ui.label(format!("seed {}", lab.scenario().seed));
        if ui.button("reset").clicked() {
            out.push(UiCommand::Reset(lab.scenario().seed));
        }
        if ui.button("new seed").clicked() {
            out.push(UiCommand::Reset(lab.scenario().seed.wrapping_add(1)));
        }
    });
}

/// The controller's parameters and switches.
fn controller_ui(ui: &mut egui::Ui, lab: &Lab, out: &mut Vec<UiCommand>) {
    let c = lab.world.controller();
    ui.label("controller");
    let mut p = c.params().clone();
    let mu_max = crate::sim::neural::bvp::mu_c_max(lab.scenario().robot.form());
    let mut changed = false;
    changed |= ui
        .add(egui::Slider::new(&mut p.mu_c, 0.0..=mu_max).text("μ_c"))
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut p.tau_s, 0.1..=2.0).text("τ (s)"))
        .changed();
    for (v, name) in [
        (&mut p.tau_e_cycles, "τ_E (cycles)"),
        (&mut p.tau_d_cycles, "τ_d (cycles)"),
        (&mut p.tau_mu_cycles, "τ_μ (cycles)"),
        (&mut p.tau_h_cycles, "τ_h (cycles)"),
        (&mut p.tau_eta_cycles, "τ_η (cycles)"),
    ] {
        changed |= ui
            .add(
                egui::Slider::new(v, 0.1..=100.0)
                    .logarithmic(true)
                    .text(name),
            )
            .changed();
    }
    // The controller's own step: k physics steps per RK4 step, at most what τ allows (a
    // shorter τ lowers it at once, so the command is always a valid setting).
    let k_max = p.max_update_every_steps();
    p.update_every_steps = p.update_every_steps.clamp(1, k_max);
    changed |= p.update_every_steps != c.params().update_every_steps;
    changed |= ui
        .add(egui::Slider::new(&mut p.update_every_steps, 1..=k_max).text("controller step (× dt)"))
        .on_hover_text(
            "physics steps per controller RK4 step (controller.update_every_steps); the \
             muscles act every step",
        )
        .changed();
    changed |= ui.checkbox(&mut p.search, "chaotic search").changed();
    if !p.search {
        changed |= ui
            .add(egui::Slider::new(&mut p.mu_fixed, 0.0..=mu_max).text("fixed μ"))
            .changed();
    }
    changed |= ui.checkbox(&mut p.sam, "sensor adaptation (SAM)").changed();
    changed |= ui
        .checkbox(&mut p.learning, "oscillator learning")
        .changed();
    if changed {
        out.push(UiCommand::Sim(Command::SetController(p)));
    }
    if ui.button("reset E_d").clicked() {
        out.push(UiCommand::Sim(Command::ResetEd));
    }
}

/// One row of damage switches per limb.
fn damage_ui(ui: &mut egui::Ui, lab: &Lab, out: &mut Vec<UiCommand>) {
    let w = &lab.world;
    ui.label("damage (or click a fin / lower leg in the view)");
    let body = w.body();
    let toggles = body.damage_toggles();
    for limb in 0..body.limb_count() {
        ui.horizontal(|ui| {
            ui.colored_label(arm_colour(limb), body.limb_name(limb));
            for t in toggles.iter().filter(|t| t.limb == limb) {
                let mut damaged = t.damaged;
                if ui.checkbox(&mut damaged, t.label.as_str()).changed() {
                    let d = if damaged { t.damage } else { t.repair };
                    out.push(UiCommand::Sim(Command::Damage(d)));
                }
            }
        });
    }
}

/// Most points drawn per plot line.
pub const MAX_PLOT_POINTS: usize = 1000;

fn window_label(w: Option<f64>) -> String {
    w.map_or("all".to_string(), |c| format!("{c:.0} cycles"))
}

/// The plots: E and E_d, μ and η, phase differences of limbs 1–2, 1–3, 1–4 (Hilbert), the joint
/// angles, and the SAM parameters A(t), B(t) per sensor, over a selectable window of cycles, each
/// damage marked. Returns the window the user picked, if changed.
pub fn plots_ui(ui: &mut egui::Ui, lab: &Lab, state: &UiState) -> Vec<UiCommand> {
    let mut out = Vec::new();
    ui.horizontal(|ui| {
        ui.label("plot window");
        for w in PLOT_WINDOWS {
            if ui
                .selectable_label(state.window_cycles == w, window_label(w))
                .clicked()
            {
                out.push(UiCommand::SetWindow(w));
            }
        }
        ui.label(format!("({} samples kept)", lab.history.len()));
    });
    let end = lab.history.back().map_or(0.0, |s| s.cycle);
    let start = state.window_cycles.map_or(f64::NEG_INFINITY, |w| end - w);
    // Lines are thinned to at most MAX_PLOT_POINTS points: more cannot be seen, and drawing
    // them is most of a frame's cost on a software rasteriser.
    let in_window = lab.history.iter().filter(|s| s.cycle >= start).count();
    let stride = in_window.div_ceil(MAX_PLOT_POINTS).max(1);
    let pts = |f: &dyn Fn(&Sample) -> f64| -> Vec<[f64; 2]> {
        lab.history
            .iter()
            .filter(|s| s.cycle >= start)
            .step_by(stride)
            .map(|s| [s.cycle, f(s)])
            .collect()
    };
    // Two plots per column fill the panel exactly, so the panel keeps the height the user gave it.
    let spacing = ui.spacing().item_spacing.y;
    let height = ((ui.available_height() - spacing) / 2.0).floor().max(60.0);
    let marks = |plot_ui: &mut egui_plot::PlotUi<'_>| {
        for &m in &lab.damage_marks {
            plot_ui.vline(VLine::new("damage", m).color(egui::Color32::LIGHT_RED));
        }
        for &m in &lab.push_marks {
            plot_ui.vline(VLine::new("push", m).color(egui::Color32::from_rgb(255, 140, 25)));
        }
    };
    let n_sensors = lab.world.controller().n_osc().min(MAX_SENSORS);
    // Sensor i belongs to unit i / 2, and that unit to a limb.
    let body = lab.world.body();
    let sensor_limb = |i: usize| body.unit_limb(i / 2);
    ui.columns(3, |cols| {
        Plot::new("performance")
            .height(height)
            .legend(Legend::default())
            .show(&mut cols[0], |p| {
                p.line(Line::new("E (m/s)", pts(&|s| s.e)));
                p.line(Line::new("E_d (m/s)", pts(&|s| s.e_d)));
                marks(p);
            });
        Plot::new("mu_eta")
            .height(height)
            .legend(Legend::default())
            .show(&mut cols[0], |p| {
                p.line(Line::new("μ", pts(&|s| s.mu)));
                p.line(Line::new("η × 0.1", pts(&|s| 0.1 * s.eta)));
                marks(p);
            });
        // Phase differences from the analytic signal of each limb's angle over the window,
        // recomputed only when the window has moved on by a hundredth of its length.
        let phase_lines = state.phase_lines(lab, start, end, stride);
        Plot::new("phases")
            .height(height)
            .legend(Legend::default())
            .show(&mut cols[1], |p| {
                for (k, pts) in phase_lines.iter().enumerate() {
                    p.line(
                        Line::new(format!("phase 1–{} (π)", k + 2), pts.clone())
                            .color(arm_colour(k + 1)),
                    );
                }
                marks(p);
            });
        Plot::new("joints")
            .height(height)
            .legend(Legend::default())
            .show(&mut cols[1], |p| {
                for k in 0..plot_limbs(lab) {
                    p.line(
                        Line::new(
                            format!("θ limb {}", k + 1),
                            pts(&|s| s.theta[k] + 2.0 * k as f64),
                        )
                        .color(arm_colour(k)),
                    );
                }
                marks(p);
            });
        // Lines of one limb's sensors share a name, so the legend has one entry per limb.
        type Param = fn(&Sample, usize) -> f64;
        let params: [(&str, &str, Param); 2] = [
            ("sam_a", "A", |s, i| s.sam_a[i]),
            ("sam_b", "B", |s, i| s.sam_b[i]),
        ];
        for (id, name, value) in params {
            Plot::new(id)
                .height(height)
                .legend(Legend::default())
                .show(&mut cols[2], |p| {
                    for i in 0..n_sensors {
                        let limb = sensor_limb(i);
                        p.line(
                            Line::new(
                                format!("SAM {name}, limb {}", limb + 1),
                                pts(&|s| value(s, i)),
                            )
                            .color(arm_colour(limb)),
                        );
                    }
                    marks(p);
                });
        }
    });
    out
}
