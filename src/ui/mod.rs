//! egui panels of the lab. They read the lab ([`crate::lab::Lab`]) and their own [`UiState`] and
//! return [`UiCommand`]s, defined here; they never change anything themselves (the app applies
//! the commands in one place). `ui` knows nothing of the app.

use eframe::egui;
use egui_plot::{Line, Plot, VLine};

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

/// The phase lines with the (window start, end, buckets, limbs) they were computed for.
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
    /// The phase-difference lines last computed for the plots: (window start, end, buckets,
    /// limbs) and the lines; reused until the window moves on by a hundredth of its length.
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
    /// [`crate::lab::MAX_PLOT_LIMBS`]) over the history from cycle `start` to `end`, thinned to
    /// `buckets` ([`envelope`]): the analytic signal (rustfft) of each limb's joint angle at up
    /// to [`MAX_PHASE_SAMPLES`] samples of the window, cached while the window has moved less
    /// than 1 % of its length (at least 0.5 cycle).
    pub fn phase_lines(&self, lab: &Lab, start: f64, end: f64, buckets: usize) -> PhaseLines {
        let n = plot_limbs(lab);
        let span = if start.is_finite() { end - start } else { end };
        let tolerance = (0.01 * span).max(0.5);
        if let Some(((s0, e0, st0, n0), lines)) = self.phase_cache.borrow().as_ref() {
            let same_window =
                (s0.is_infinite() && start.is_infinite()) || (end - start - (e0 - s0)).abs() < 1e-9;
            if same_window && *st0 == buckets && *n0 == n && end >= *e0 && end - e0 < tolerance {
                return lines.clone();
            }
        }
        // At most MAX_PHASE_SAMPLES samples, evenly spaced and ending at the newest: the angles
        // still have ≥ 13 samples per cycle, and the FFTs cost the same at any history length.
        let first = lab.history.partition_point(|s| s.cycle < start);
        let n_window = lab.history.len() - first;
        let every = n_window.div_ceil(MAX_PHASE_SAMPLES).max(1);
        let mut samples: Vec<&Sample> = (first..lab.history.len())
            .rev()
            .step_by(every)
            .map(|i| &lab.history[i])
            .collect();
        samples.reverse();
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
                envelope(d.len(), buckets, |j| {
                    [samples[j].cycle, d[j] / std::f64::consts::PI]
                })
            })
            .collect();
        let lines = std::rc::Rc::new(lines);
        *self.phase_cache.borrow_mut() = Some(((start, end, buckets, n), lines.clone()));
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
    ui.label(format!(
        "t = {:.1} s, cycle {:.1}, step {}",
        w.time_s(),
        w.cycle(),
        w.step_index()
    ));
    ui.label(if lab.driver.paused {
        format!("{:.0} fps, paused: 0 steps/s", lab.driver.fps)
    } else {
        format!(
            "{:.0} fps, {:.0} steps/s, {:.1}× real time",
            lab.driver.fps, lab.driver.steps_per_s, lab.driver.real_time_factor
        )
    });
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
    // One row, always there (empty without a message), so the panel never moves; a long
    // message is cut to the row and shown whole on hover.
    let m = lab.message.as_deref().unwrap_or(" ");
    ui.add(egui::Label::new(egui::RichText::new(m).color(egui::Color32::LIGHT_RED)).truncate());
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
    // Always there (greyed without arrows), so the rows below never move.
    changed |= ui
        .add_enabled(
            o.fluid_forces || o.joint_torques,
            egui::Slider::new(&mut o.arrow_scale, 0.1..=10.0)
                .logarithmic(true)
                .text("arrow scale"),
        )
        .changed();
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
    // Always there (greyed while the search sets μ), so the rows below never move.
    changed |= ui
        .add_enabled(
            !p.search,
            egui::Slider::new(&mut p.mu_fixed, 0.0..=mu_max).text("fixed μ"),
        )
        .changed();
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
    ui.label("damage (or click a part in the view: hovering it says what a click does)");
    let body = w.body();
    let toggles = body.damage_toggles();
    for limb in 0..body.limb_count() {
        ui.horizontal(|ui| {
            ui.colored_label(arm_colour(limb), short(&body.limb_name(limb), 12))
                .on_hover_text(body.limb_name(limb).to_string());
            for t in toggles.iter().filter(|t| t.limb == limb) {
                let mut damaged = t.damaged;
                if ui
                    .checkbox(&mut damaged, short(&t.label, 14))
                    .on_hover_text(t.label.as_str())
                    .changed()
                {
                    let d = if damaged { t.damage } else { t.repair };
                    out.push(UiCommand::Sim(Command::Damage(d)));
                }
            }
        });
    }
}

/// `text` cut to `n` characters with an ellipsis (long link names would widen the panel).
fn short(text: &str, n: usize) -> String {
    if text.chars().count() <= n {
        text.to_string()
    } else {
        let mut s: String = text.chars().take(n.saturating_sub(1)).collect();
        s.push('…');
        s
    }
}

/// Screen points of a plot's width per envelope bucket ([`envelope`]): each bucket draws at
/// most two points, so a line has at most one point per 3 screen points whatever the history.
pub const PLOT_BUCKET_PX: f32 = 6.0;

/// The most buckets a plot line is cut into (a plot 12 000 screen points wide).
pub const MAX_PLOT_BUCKETS: usize = 2000;

/// Most samples of the window the phase plot's Hilbert transforms take (every k-th sample).
pub const MAX_PHASE_SAMPLES: usize = 4096;

/// Width of the plots' data lines (screen points): one pixel, as thin as reads, because each
/// line's pixels are a frame's cost on a software rasteriser.
pub const PLOT_LINE_WIDTH: f32 = 1.0;

/// A data line of the plots: its points, colour and [`PLOT_LINE_WIDTH`].
fn data_line(
    name: impl Into<String>,
    points: Vec<[f64; 2]>,
    colour: egui::Color32,
) -> Line<'static> {
    Line::new(name, points).color(colour).width(PLOT_LINE_WIDTH)
}

/// The `n` samples `at(0..n)` (in time order) thinned for drawing to `buckets` runs of equal
/// length, each drawn as its lowest and its highest sample: the line's extremes all survive (a
/// fast oscillation is drawn as the band it spans, not aliased into a slow wave) and a line
/// costs the same at any history length. The first bucket is drawn in time order; each later
/// one starts at its extreme on the side where the line arrives (its highest after a highest),
/// so one segment per bucket crosses the band, not two (half a band's drawn pixels). With
/// `n ≤ 2·buckets` every sample is kept.
pub fn envelope(n: usize, buckets: usize, at: impl Fn(usize) -> [f64; 2]) -> Vec<[f64; 2]> {
    let buckets = buckets.max(1);
    if n <= 2 * buckets {
        return (0..n).map(at).collect();
    }
    let mut out = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let (lo, hi) = (b * n / buckets, (b + 1) * n / buckets);
        let (mut min, mut max) = (at(lo), at(lo));
        let (mut i_min, mut i_max) = (lo, lo);
        for i in lo + 1..hi {
            let p = at(i);
            if p[1] < min[1] {
                (min, i_min) = (p, i);
            }
            if p[1] > max[1] {
                (max, i_max) = (p, i);
            }
        }
        if i_min == i_max {
            out.push(min);
            continue;
        }
        // Arriving from the previous bucket's last point: start at the extreme on its side.
        let max_first = match out.last() {
            Some(p) => (max[1] - p[1]).abs() < (min[1] - p[1]).abs(),
            None => i_max < i_min,
        };
        out.extend(if max_first { [max, min] } else { [min, max] });
    }
    out
}

fn window_label(w: Option<f64>) -> String {
    w.map_or("all".to_string(), |c| format!("{c:.0} cycles"))
}

/// Colours of the plots' own lines (limbs use [`ARM_COLOURS`]); the marks' are none of them.
const E_COLOUR: egui::Color32 = egui::Color32::from_rgb(120, 200, 255);
const E_D_COLOUR: egui::Color32 = egui::Color32::from_rgb(255, 190, 80);
const MU_COLOUR: egui::Color32 = egui::Color32::from_rgb(255, 120, 200);
const ETA_COLOUR: egui::Color32 = egui::Color32::from_rgb(150, 230, 150);
/// A damage mark: white, dashed.
pub const DAMAGE_MARK_COLOUR: egui::Color32 = egui::Color32::WHITE;
/// A push mark: grey, dotted.
pub const PUSH_MARK_COLOUR: egui::Color32 = egui::Color32::from_rgb(150, 150, 150);

/// egui_plot's smallest grid spacing in points (its default), which relates a [`GridInput`]'s
/// `base_step_size` to the axis' pixels.
const GRID_SPACING_MIN_PX: f32 = 8.0;

/// The smallest of 1, 2, 5 × 10ᵏ that is at least `want` (> 0).
pub fn nice_step(want: f64) -> f64 {
    let p = 10f64.powf(want.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= want * (1.0 - 1e-9))
        .unwrap_or(10.0 * p)
}

/// The largest of 1, 2, 5 × 10ᵏ that is at most `most` (> 0).
fn nice_floor(most: f64) -> f64 {
    let p = 10f64.powf(most.log10().floor());
    [10.0, 5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s <= most * (1.0 + 1e-9))
        .unwrap_or(p)
}

/// Grid marks for an axis: labelled marks at the largest 1–2–5 step that gives at least three
/// labels across the axis, unless labels would then stand closer than `label_px` points (a very
/// short axis: then the smallest step that keeps them apart); at least `min_step` apart (1 for
/// a log axis: whole decades); unlabelled minor marks at a fifth of the step between.
pub fn axis_marks(
    input: egui_plot::GridInput,
    label_px: f64,
    min_step: f64,
) -> Vec<egui_plot::GridMark> {
    let (lo, hi) = input.bounds;
    let usable = hi > lo && input.base_step_size > 0.0 && lo.is_finite() && hi.is_finite();
    if !usable {
        return Vec::new();
    }
    let per_px = input.base_step_size / f64::from(GRID_SPACING_MIN_PX);
    let three = nice_floor((hi - lo) / 3.0);
    let apart = nice_step(label_px * per_px);
    let step = three.max(apart).max(min_step);
    let minor = step / 5.0;
    let first = (lo / minor).ceil() as i64;
    let last = (hi / minor).floor() as i64;
    if last - first > 2000 {
        return Vec::new();
    }
    (first..=last)
        .map(|k| egui_plot::GridMark {
            value: k as f64 * minor,
            step_size: if k % 5 == 0 { step } else { minor },
        })
        .collect()
}

/// Least points between tick labels (egui_plot fades labels in over `.._SPACING`): x labels
/// are wide, y labels one line high.
const X_LABEL_PX: f64 = 50.0;
const Y_LABEL_PX: f64 = 18.0;
const X_LABEL_SPACING: std::ops::RangeInclusive<f32> = 40.0..=50.0;
const Y_LABEL_SPACING: std::ops::RangeInclusive<f32> = 14.0..=18.0;

/// A tick label with as many decimals as the mark's step needs.
fn tick_label(mark: egui_plot::GridMark) -> String {
    let d = (-mark.step_size.log10()).ceil().clamp(0.0, 8.0) as usize;
    let v = if mark.value.abs() < 1e-9 * mark.step_size {
        0.0
    } else {
        mark.value
    };
    format!("{v:.d$}")
}

/// A y tick formatter of the plots.
type YFormat<'a> = Box<dyn Fn(egui_plot::GridMark, &std::ops::RangeInclusive<f64>) -> String + 'a>;

/// A plot of the panel: cycles on x, `y_unit` on y, each axis with at least three labels
/// ([`axis_marks`]), tick labels from `y_format` (default: the value), no legend inside (the
/// title row above names the lines).
fn panel_plot<'a>(id: &str, height: f32, y_unit: &str, y_format: Option<YFormat<'a>>) -> Plot<'a> {
    let y_axis = egui_plot::AxisHints::new_y()
        .label(y_unit.to_string())
        .label_spacing(Y_LABEL_SPACING)
        .min_thickness(40.0);
    let y_axis = match y_format {
        Some(f) => y_axis.formatter(f),
        None => y_axis.formatter(|m, _| tick_label(m)),
    };
    Plot::new(id)
        .height(height)
        .grid_spacing(egui::Rangef::new(GRID_SPACING_MIN_PX, 300.0))
        .x_grid_spacer(|g| axis_marks(g, X_LABEL_PX, 0.0))
        .y_grid_spacer(|g| axis_marks(g, Y_LABEL_PX, 0.0))
        .custom_x_axes(vec![egui_plot::AxisHints::new_x()
            .label("cycle")
            .label_spacing(X_LABEL_SPACING)
            .formatter(|m, _| tick_label(m))])
        .custom_y_axes(vec![y_axis])
}

/// A plot's title row: its lines' names in their colours (the legend, kept off the data).
fn title_row(ui: &mut egui::Ui, parts: &[(String, Option<egui::Color32>)]) {
    ui.horizontal(|ui| {
        ui.spacing_mut().item_spacing.x = 6.0;
        for (text, colour) in parts {
            match colour {
                Some(c) => ui.colored_label(*c, egui::RichText::new(text).strong()),
                None => ui.label(text),
            };
        }
    });
}

/// The plots' header row: the window picker, the samples kept, the limbs' colours and the
/// marks' legend.
fn plots_header(ui: &mut egui::Ui, lab: &Lab, state: &UiState, n_limbs: usize) -> Vec<UiCommand> {
    let mut out = Vec::new();
    ui.horizontal_wrapped(|ui| {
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
        ui.separator();
        ui.label("limbs");
        for k in 0..n_limbs {
            ui.colored_label(
                arm_colour(k),
                egui::RichText::new(format!("{}", k + 1)).strong(),
            );
        }
        ui.separator();
        ui.colored_label(DAMAGE_MARK_COLOUR, "damage (dashed)");
        ui.colored_label(PUSH_MARK_COLOUR, "push (dotted)");
    });
    out
}

/// Each damage and push as a vertical line in its mark's colour and style; the one under the
/// pointer (within 5 points) says what it is and when.
fn draw_marks(plot_ui: &mut egui_plot::PlotUi<'_>, lab: &Lab) {
    let kinds = [
        (
            &lab.damage_marks,
            "damage",
            DAMAGE_MARK_COLOUR,
            egui_plot::LineStyle::dashed_loose(),
        ),
        (
            &lab.push_marks,
            "push",
            PUSH_MARK_COLOUR,
            egui_plot::LineStyle::dotted_dense(),
        ),
    ];
    let pointer = plot_ui.pointer_coordinate();
    for (list, name, colour, style) in kinds {
        for &m in list.iter() {
            plot_ui.vline(VLine::new(name, m).color(colour).style(style).width(1.5));
            // Hovered (within 5 points): say what the mark is.
            if let Some(p) = pointer {
                let dx = (plot_ui
                    .screen_from_plot(egui_plot::PlotPoint::new(m, p.y))
                    .x
                    - plot_ui.screen_from_plot(p).x)
                    .abs();
                if dx < 5.0 {
                    plot_ui.text(
                        egui_plot::Text::new(
                            "mark",
                            egui_plot::PlotPoint::new(m, p.y),
                            if name == "push" {
                            format!("push at cycle {m:.1}: the shove counts in E, so the search may calm")
                        } else {
                            format!("{name} at cycle {m:.1}")
                        },
                        )
                        .color(colour)
                        .anchor(egui::Align2::LEFT_BOTTOM),
                    );
                }
            }
        }
    }
}

/// A log axis' label: `1eN` at whole decades, nothing between.
fn decade_label(m: egui_plot::GridMark, _: &std::ops::RangeInclusive<f64>) -> String {
    if (m.value - m.value.round()).abs() < 1e-9 {
        format!("1e{}", m.value.round() as i64)
    } else {
        String::new()
    }
}

/// The θ plot's labels: `limb k` on each limb's line (θ = 0 drawn at 2(k − 1)).
fn limb_line_label(m: egui_plot::GridMark, _: &std::ops::RangeInclusive<f64>) -> String {
    let k = m.value / 2.0;
    if m.step_size >= 2.0 && (k - k.round()).abs() < 1e-9 && k >= -0.5 {
        format!("limb {}", k.round() as i64 + 1)
    } else {
        String::new()
    }
}

/// The θ plot's grid: every 0.5 rad, the limbs' lines (every 2 rad) the labelled ones.
fn limb_marks(g: egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    let (lo, hi) = g.bounds;
    let first = (2.0 * lo).ceil() as i64;
    let last = (2.0 * hi).floor() as i64;
    if last - first > 400 {
        return Vec::new();
    }
    (first..=last)
        .map(|k| egui_plot::GridMark {
            value: 0.5 * k as f64,
            step_size: if k % 4 == 0 { 2.0 } else { 0.5 },
        })
        .collect()
}

/// μ and η are drawn as log₁₀ of this floor or more (μ spans decades down to 0).
pub const LOG_FLOOR: f64 = 1e-6;

/// The plots: E and E_d, μ and η (log scale), phase differences of limb 1 to the others
/// (Hilbert; points, so a difference near 0 ≡ 2 drawn as points at both edges makes no band),
/// the joint angles, and the SAM parameters A(t), B(t) per sensor, over a selectable window of
/// cycles, each damage and push marked (hover a mark for what it was). Returns the window the
/// user picked, if changed.
pub fn plots_ui(ui: &mut egui::Ui, lab: &Lab, state: &UiState) -> Vec<UiCommand> {
    let n_limbs = plot_limbs(lab);
    let out = plots_header(ui, lab, state, n_limbs);
    let end = lab.history.back().map_or(0.0, |s| s.cycle);
    let start = state.window_cycles.map_or(f64::NEG_INFINITY, |w| end - w);
    // The window's samples by index (the history is in time order), each line thinned to its
    // envelope at about one point per screen point of the plot's width: more cannot be seen,
    // and each drawn segment is a cost of the frame (most of it on a software rasteriser), so
    // a frame costs the same at any history length.
    let first = lab.history.partition_point(|s| s.cycle < start);
    let in_window = lab.history.len() - first;
    let plot_width = ui.available_width() / 3.0;
    let buckets = ((plot_width / PLOT_BUCKET_PX) as usize).clamp(16, MAX_PLOT_BUCKETS);
    let pts = |f: &dyn Fn(&Sample) -> f64| -> Vec<[f64; 2]> {
        envelope(in_window, buckets, |i| {
            let s = &lab.history[first + i];
            [s.cycle, f(s)]
        })
    };
    let log = |v: f64| v.max(LOG_FLOOR).log10();
    // Two plots per column with their title rows fill the panel exactly, so the panel keeps
    // the height the user gave it.
    let spacing = ui.spacing().item_spacing.y;
    let title_h = ui.text_style_height(&egui::TextStyle::Body) + spacing;
    let height = ((ui.available_height() - 3.0 * spacing - 2.0 * title_h) / 2.0)
        .floor()
        .max(60.0);
    let marks = |plot_ui: &mut egui_plot::PlotUi<'_>| draw_marks(plot_ui, lab);
    let n_sensors = lab.world.controller().n_osc().min(MAX_SENSORS);
    // Sensor i belongs to unit i / 2, and that unit to a limb.
    let body = lab.world.body();
    let sensor_limb = |i: usize| body.unit_limb(i / 2);
    ui.columns(3, |cols| {
        title_row(
            &mut cols[0],
            &[
                ("E".into(), Some(E_COLOUR)),
                ("E_d".into(), Some(E_D_COLOUR)),
                ("performance (m/s)".into(), None),
            ],
        );
        panel_plot("performance", height, "m/s", None).show(&mut cols[0], |p| {
            p.line(data_line("E", pts(&|s| s.e), E_COLOUR));
            p.line(data_line("E_d", pts(&|s| s.e_d), E_D_COLOUR));
            marks(p);
        });
        title_row(
            &mut cols[0],
            &[
                ("μ".into(), Some(MU_COLOUR)),
                ("η".into(), Some(ETA_COLOUR)),
                ("log scale (below 1e-6 drawn at 1e-6)".into(), None),
            ],
        );
        let decade: YFormat = Box::new(decade_label);
        panel_plot("mu_eta", height, "log10", Some(decade))
            .y_grid_spacer(|g| axis_marks(g, Y_LABEL_PX, 1.0))
            .show(&mut cols[0], |p| {
                p.line(data_line("μ", pts(&|s| log(s.mu)), MU_COLOUR));
                p.line(data_line("η", pts(&|s| log(s.eta)), ETA_COLOUR));
                marks(p);
            });
        // Phase differences from the analytic signal of each limb's angle over the window,
        // recomputed only when the window has moved on by a hundredth of its length.
        let phase_lines = state.phase_lines(lab, start, end, buckets);
        let phase_title = if phase_lines.iter().all(|l| l.is_empty()) {
            "phase of limb 1 − limb k (π), in limb k's colour: from 2 cycles of history"
        } else {
            "phase of limb 1 − limb k (π), in limb k's colour"
        };
        title_row(&mut cols[1], &[(phase_title.into(), None)]);
        panel_plot("phases", height, "π", None)
            .include_y(0.0)
            .include_y(2.0)
            .show(&mut cols[1], |p| {
                for (k, pts) in phase_lines.iter().enumerate() {
                    p.points(
                        egui_plot::Points::new(format!("1–{}", k + 2), pts.clone())
                            .color(arm_colour(k + 1))
                            .radius(1.2),
                    );
                }
                marks(p);
            });
        title_row(
            &mut cols[1],
            &[(
                "θ of each limb about its own line (grid 0.5 rad)".into(),
                None,
            )],
        );
        let limb_lines: YFormat = Box::new(limb_line_label);
        panel_plot("joints", height, "rad", Some(limb_lines))
            .y_grid_spacer(limb_marks)
            .show(&mut cols[1], |p| {
                for k in 0..n_limbs {
                    p.line(data_line(
                        format!("θ limb {}", k + 1),
                        pts(&|s| s.theta[k] + 2.0 * k as f64),
                        arm_colour(k),
                    ));
                }
                marks(p);
            });
        type Param = fn(&Sample, usize) -> f64;
        let params: [(&str, &str, Param); 2] = [
            ("sam_a", "A", |s, i| s.sam_a[i]),
            ("sam_b", "B", |s, i| s.sam_b[i]),
        ];
        for (id, name, value) in params {
            title_row(
                &mut cols[2],
                &[(
                    format!("SAM {name}(t) of every sensor, in its limb's colour"),
                    None,
                )],
            );
            panel_plot(id, height, name, None).show(&mut cols[2], |p| {
                for i in 0..n_sensors {
                    let limb = sensor_limb(i);
                    p.line(data_line(
                        format!("SAM {name}, limb {}", limb + 1),
                        pts(&|s| value(s, i)),
                        arm_colour(limb),
                    ));
                }
                marks(p);
            });
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The labelled marks [`axis_marks`] gives an axis of `px` points over `bounds`.
    fn labelled(bounds: (f64, f64), px: f64, label_px: f64, min_step: f64) -> Vec<f64> {
        let input = egui_plot::GridInput {
            bounds,
            base_step_size: (bounds.1 - bounds.0) / px * f64::from(GRID_SPACING_MIN_PX),
        };
        let marks = axis_marks(input, label_px, min_step);
        let top = marks.iter().map(|m| m.step_size).fold(0.0, f64::max);
        marks
            .iter()
            .filter(|m| m.step_size == top)
            .map(|m| m.value)
            .collect()
    }

    #[test]
    fn every_plot_axis_carries_at_least_three_labels_kept_apart() {
        // The window's plots: y axes of 110–160 points, x axes of 260–420; the ranges the
        // issue found with one label or none (E near 0.04 m/s, A 1.9–2.7, a 4–10 cycle x).
        for (bounds, px, label_px) in [
            ((0.0, 0.043), 110.0, Y_LABEL_PX),
            ((1.9, 2.7), 110.0, Y_LABEL_PX),
            ((-0.45, 0.45), 160.0, Y_LABEL_PX),
            ((-1e-4, 3e-4), 110.0, Y_LABEL_PX),
            ((4.0, 10.0), 260.0, X_LABEL_PX),
            ((0.0, 2.1), 260.0, X_LABEL_PX),
            ((100.0, 300.0), 420.0, X_LABEL_PX),
            ((12_000.0, 13_000.0), 260.0, X_LABEL_PX),
        ] {
            let v = labelled(bounds, px, label_px, 0.0);
            assert!(v.len() >= 3, "{bounds:?} over {px} points: {v:?}");
            let gap_px = (v[1] - v[0]) / (bounds.1 - bounds.0) * px;
            assert!(
                gap_px >= label_px - 1e-6,
                "{bounds:?}: labels {gap_px} points apart"
            );
            assert!(v.iter().all(|x| (bounds.0..=bounds.1).contains(x)));
            // 1–2–5 steps: the labels read as round numbers.
            let step = v[1] - v[0];
            let m = step / 10f64.powf(step.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|n| (m - n).abs() < 1e-6),
                "{bounds:?}: step {step}"
            );
        }
        // The log axis of μ and η: whole decades only.
        let v = labelled((-6.2, 0.1), 110.0, Y_LABEL_PX, 1.0);
        assert!(
            v.len() >= 3 && v.iter().all(|x| (x - x.round()).abs() < 1e-9),
            "{v:?}"
        );
    }

    #[test]
    fn a_line_envelope_keeps_every_extreme_and_crosses_each_band_once_within_its_budget() {
        // A fast oscillation (period 7 samples) under a slow drift, 20 000 samples.
        let y = |i: usize| (i as f64 * 2.0 * std::f64::consts::PI / 7.0).sin() + 1e-4 * i as f64;
        let at = |i: usize| [i as f64 * 0.1, y(i)];
        let n = 20_000;
        for buckets in [16, 165, 500] {
            let e = envelope(n, buckets, at);
            assert!(e.len() <= 2 * buckets, "{} points for {buckets}", e.len());
            // Buckets follow in time; within one, the two extremes in either order.
            let span = at(n / buckets + 1)[0] - at(0)[0];
            assert!(
                e.windows(2).all(|w| w[1][0] > w[0][0] - span),
                "bucket order"
            );
            // One crossing of the band per bucket: the line's vertical travel is the buckets'
            // ranges plus the small steps between like extremes (a time-ordered zigzag would
            // travel about twice the ranges).
            let travel: f64 = e.windows(2).map(|w| (w[1][1] - w[0][1]).abs()).sum();
            let ranges: f64 = (0..buckets)
                .map(|b| {
                    let (lo, hi) = (b * n / buckets, (b + 1) * n / buckets);
                    let ys = (lo..hi).map(y);
                    ys.clone().fold(f64::MIN, f64::max) - ys.fold(f64::MAX, f64::min)
                })
                .sum();
            assert!(
                travel < 1.1 * ranges,
                "travel {travel} over ranges {ranges}, buckets {buckets}"
            );
            // Each bucket's own lowest and highest sample are drawn.
            for b in 0..buckets {
                let (lo, hi) = (b * n / buckets, (b + 1) * n / buckets);
                let in_b: Vec<f64> = e
                    .iter()
                    .filter(|p| p[0] >= at(lo)[0] && p[0] < at(hi)[0])
                    .map(|p| p[1])
                    .collect();
                let want_max = (lo..hi).map(y).fold(f64::MIN, f64::max);
                let want_min = (lo..hi).map(y).fold(f64::MAX, f64::min);
                assert!(
                    in_b.contains(&want_max) && in_b.contains(&want_min),
                    "bucket {b}"
                );
            }
        }
        // Short lines are drawn whole; a constant line draws one point per bucket.
        assert_eq!(envelope(300, 165, at), (0..300).map(at).collect::<Vec<_>>());
        assert_eq!(envelope(n, 100, |i| [i as f64, 1.0]).len(), 100);
        assert!(envelope(0, 100, at).is_empty());
    }

    #[test]
    fn tick_labels_have_the_decimals_of_their_step() {
        let mark = |value, step_size| egui_plot::GridMark { value, step_size };
        assert_eq!(tick_label(mark(0.02, 0.01)), "0.02");
        assert_eq!(tick_label(mark(250.0, 50.0)), "250");
        assert_eq!(tick_label(mark(-0.4, 0.2)), "-0.4");
        assert_eq!(tick_label(mark(1e-17, 0.2)), "0.0");
    }
}
