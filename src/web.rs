//! The lab in a web page (wasm32 only): reads the URL parameters (`scenario`, `seed`, `speed`,
//! or `digest_cycles` for a headless digest, `bench_steps` for a headless speed figure), starts the same [`LabApp`] the native window runs
//! on the page's canvas through eframe's web runner (WebGPU where the browser has it, WebGL2
//! otherwise), and keeps a status line and an error box in the page up to date. Panics and start
//! failures are shown in the error box as readable text.

use wasm_bindgen::JsCast;

use crate::app::link::{parse_query, scenario_of};
use crate::app::LabApp;
use crate::{Scenario, World};

fn document() -> Option<web_sys::Document> {
    web_sys::window()?.document()
}

fn set_text(id: &str, text: &str) {
    if let Some(el) = document().and_then(|d| d.get_element_by_id(id)) {
        el.set_text_content(Some(text));
    }
}

fn set_hidden(id: &str, hidden: bool) {
    if let Some(el) = document().and_then(|d| d.get_element_by_id(id)) {
        if hidden {
            let _ = el.set_attribute("hidden", "");
        } else {
            let _ = el.remove_attribute("hidden");
        }
    }
}

/// Shows `message` in the page's error box (and the console).
pub fn show_error(message: &str) {
    web_sys::console::error_1(&message.into());
    set_text("status", "stopped: see the message above");
    set_hidden("loading", true);
    set_text("error", message);
    set_hidden("error", false);
}

/// Files dropped on the canvas (egui's web backend collects them): each is read asynchronously
/// (browsers read files no other way) and its text left in `#pending-file`, the same way the
/// page's file input hands a file to the lab, which opens it in a later frame.
fn read_dropped_files(ctx: &eframe::egui::Context) {
    let files = ctx.input(|i| i.raw.dropped_files.clone());
    // One file at a time: the first of several dropped together.
    for f in files.into_iter().take(1) {
        wasm_bindgen_futures::spawn_local(async move {
            let name = f.path().display().to_string();
            let text = f.bytes_async().await.and_then(|b| {
                String::from_utf8(b).map_err(|_| "not a UTF-8 text file".to_string())
            });
            match text {
                Ok(text) => {
                    if let Some(el) = document().and_then(|d| d.get_element_by_id("pending-file")) {
                        let _ = el.set_attribute("data-name", &name);
                        el.set_text_content(Some(&text));
                    }
                }
                Err(e) => show_error(&format!("could not read the dropped `{name}`: {e}")),
            }
        });
    }
}

/// The native [`LabApp`] plus the page's status line.
struct WebLab {
    app: LabApp,
    backend: String,
    frames: u64,
}

impl WebLab {
    /// A file chosen in the page's file input (its text left in `#pending-file` by the page's
    /// script): opens it in the lab from its start, or shows why not. A `robot_file` path in a
    /// scenario cannot be read in the browser; a built-in robot name can.
    fn open_pending_file(&mut self) {
        let Some(el) = document().and_then(|d| d.get_element_by_id("pending-file")) else {
            return;
        };
        let Some(text) = el.text_content().filter(|t| !t.is_empty()) else {
            return;
        };
        el.set_text_content(None);
        let name = el
            .get_attribute("data-name")
            .unwrap_or_else(|| "file".to_string());
        let no_files = |p: &std::path::Path| -> Result<Vec<u8>, String> {
            Err(format!(
                "`{}`: the page cannot read other files; name a built-in robot (robot_file = \"swimmer\" or \"quadruped\"), open the robot file itself, or open a URDF with meshes from the command line",
                p.display()
            ))
        };
        let opened =
            crate::lab::scenario_from_text(&text, std::path::Path::new(&name), &[], &no_files);
        if let Err(e) = &opened {
            show_error(&format!("could not open `{name}`: {e}"));
        }
        self.app.apply(crate::app::opened_commands(opened, &name));
    }
}

impl eframe::App for WebLab {
    fn ui(&mut self, ui: &mut eframe::egui::Ui, frame: &mut eframe::Frame) {
        if self.backend.is_empty() {
            self.backend = frame.wgpu_render_state().map_or("none".to_string(), |rs| {
                match rs.adapter.get_info().backend {
                    wgpu::Backend::BrowserWebGpu => "WebGPU".to_string(),
                    wgpu::Backend::Gl => "WebGL2".to_string(),
                    other => format!("{other:?}"),
                }
            });
        }
        read_dropped_files(ui.ctx());
        self.open_pending_file();
        self.app.ui(ui, frame);
        self.frames += 1;
        let w = &self.app.lab.world;
        let d = &self.app.lab.driver;
        set_text(
            "status",
            &format!(
                "running · {} · {} seed {} · step {} · cycle {:.2} · frame {} · {:.0} steps/s · {:.2}× real time",
                self.backend,
                self.app.scenario().name,
                self.app.scenario().seed,
                w.step_index(),
                w.cycle(),
                self.frames,
                d.steps_per_s,
                d.real_time_factor
            ),
        );
    }
}

/// Digest of a headless run of the scenario's `cycles`: the `digest` that the native
/// `chaoslab run` writes to summary.json for the same scenario, seed and cycles.
/// It steps through the same runner as `run` ([`crate::analysis::runner`]).
pub fn headless_digest(scenario: &Scenario) -> Result<(u64, String), String> {
    let mut world = World::new(scenario);
    let (_, blow_up) = crate::analysis::runner::simulate(&mut world, |_, _| Ok::<(), String>(()))?;
    if let Some(e) = blow_up {
        return Err(e.to_string());
    }
    Ok((world.step_index(), world.digest()))
}

/// `n` steps of `world`, stopping at the first blow-up with its message.
fn steps(world: &mut World, n: u64) -> Result<(), String> {
    (0..n).try_for_each(|_| world.step().map_err(|e| e.to_string()))
}

/// Steps per second of `n` headless steps of `scenario`, after a 2000-step warm-up.
fn bench(scenario: &Scenario, n: u64) -> Result<f64, String> {
    let mut world = World::new(scenario);
    steps(&mut world, 2000.min(n))?;
    let t0 = web_time::Instant::now();
    steps(&mut world, n)?;
    Ok(n as f64 / t0.elapsed().as_secs_f64().max(1e-9))
}

/// Starts the page: the lab on the canvas `#lab`, or the headless digest.
pub fn start() {
    std::panic::set_hook(Box::new(|info| {
        show_error(&format!(
            "The lab stopped with an internal error (a bug; please report it): {info}"
        ));
    }));
    let query = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .unwrap_or_default();
    let params = match parse_query(&query).and_then(|p| scenario_of(&p).map(|s| (p, s))) {
        Ok(v) => v,
        Err(e) => {
            show_error(&e);
            return;
        }
    };
    let (params, scenario) = params;
    if let Some(n) = params.bench_steps {
        match bench(&scenario, n) {
            Ok(rate) => {
                set_text(
                    "status",
                    &format!("bench · {} · {n} steps · {rate:.0} steps/s", scenario.name),
                );
                set_hidden("loading", true);
            }
            Err(e) => show_error(&e),
        }
        return;
    }
    if params.digest_cycles.is_some() {
        match headless_digest(&scenario) {
            Ok((steps, digest)) => {
                set_text(
                    "status",
                    &format!(
                        "digest · {} seed {} · step {steps}",
                        scenario.name, scenario.seed
                    ),
                );
                set_text("digest", &digest);
                set_hidden("loading", true);
            }
            Err(e) => show_error(&e),
        }
        return;
    }
    let Some(canvas) = document()
        .and_then(|d| d.get_element_by_id("lab"))
        .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
    else {
        show_error("the page has no <canvas id=\"lab\">");
        return;
    };
    let speed = params.speed;
    wasm_bindgen_futures::spawn_local(async move {
        let runner = eframe::WebRunner::new();
        let started = runner
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(move |cc| {
                    // The window's dark theme, not the browser's preference.
                    cc.egui_ctx.set_theme(eframe::egui::Theme::Dark);
                    let mut app = LabApp::new(scenario);
                    app.lab.driver.speed = speed;
                    Ok(Box::new(WebLab {
                        app,
                        backend: String::new(),
                        frames: 0,
                    }))
                }),
            )
            .await;
        match started {
            Ok(()) => set_hidden("loading", true),
            Err(e) => show_error(&format!(
                "The lab could not start: {}. It needs WebGPU or WebGL2; try a current Chrome, \
                 Edge or Firefox, or enable hardware acceleration.",
                e.as_string().unwrap_or_else(|| format!("{e:?}"))
            )),
        }
        // The runner must live as long as the page.
        std::mem::forget(runner);
    });
}
