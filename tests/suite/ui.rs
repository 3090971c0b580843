//! The lab window's UI, driven headless with egui_kittest on the software adapter: clicking a
//! damage toggle and clicking the fin in the 3D view change the simulated body; moving the μ_c
//! slider changes the controller's μ_c; the plot window and the overlays are selectable. All
//! changes go through the app's one command queue.
#![cfg(feature = "gui")]

use chaoslab::app::LabApp;
use chaoslab::Scenario;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;

/// The lab app in a kittest harness on the wgpu adapter, or `None` (one loud SKIPPED line) on a
/// machine without one; CI sets `CHAOSLAB_REQUIRE_ADAPTER`, which turns that into a failure.
fn harness(test: &str) -> Option<Harness<'static, LabApp>> {
    chaoslab::render::Renderer::headless_or_skip(&format!("tests/suite/ui.rs {test}"))?;
    let text = chaoslab::scenario::builtin("swimmer").expect("built-in");
    let scenario = Scenario::parse(text, "swimmer", &[]).expect("valid");
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 820.0))
        .wgpu()
        .build_eframe(move |_cc| LabApp::new(scenario));
    h.state_mut().lab.driver.paused = true;
    h.run_steps(3);
    Some(h)
}

/// Where world point `p` appears on screen in the 3D view drawn at `rect` by `camera`.
fn on_screen(rect: egui::Rect, camera: &chaoslab::render::OrbitCamera, p: [f32; 3]) -> egui::Pos2 {
    let ndc = camera
        .view_proj(rect.width() / rect.height())
        .project_point3(glam::Vec3::from(p));
    egui::pos2(
        rect.min.x + (ndc.x + 1.0) * 0.5 * rect.width(),
        rect.min.y + (1.0 - ndc.y) * 0.5 * rect.height(),
    )
}

fn fin4(h: &Harness<'_, LabApp>) -> f64 {
    let a = h.state().lab.world.body().articulated();
    a.link_fraction(a.spec().link_index("fin_4").expect("fin 4"))
}

#[test]
fn damage_toggle_shortens_the_fin() {
    let Some(mut h) = harness("damage_toggle_shortens_the_fin") else {
        return;
    };
    assert_eq!(fin4(&h), 1.0);
    h.query_all_by_label("fin 10 %")
        .nth(3)
        .expect("four fin toggles")
        .click();
    h.run_steps(3);
    assert_eq!(fin4(&h), 0.1);
    assert_eq!(
        h.state().lab.damage_marks.len(),
        1,
        "the plots mark the damage"
    );
}

#[test]
fn clicking_the_fin_in_the_view_damages_it() {
    let Some(mut h) = harness("clicking_the_fin_in_the_view_damages_it") else {
        return;
    };
    let rect = h.state().view_rect.expect("the 3D view was drawn");
    // Project fin 4's centre to the screen with the app's own camera.
    let scene = h.state().lab.world.scene();
    let fin = scene
        .bodies
        .iter()
        .find(|b| b.part == chaoslab::sim::scene::Part::Tip(3))
        .expect("fin 4");
    let pos = on_screen(rect, &h.state().camera, fin.translation);
    h.hover_at(pos);
    h.run_steps(2);
    assert_eq!(
        h.state().hover,
        Some(chaoslab::sim::scene::Part::Tip(3)),
        "hover highlights the fin"
    );
    h.drag_at(pos);
    h.run_steps(1);
    h.event(egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.run_steps(3);
    assert_eq!(fin4(&h), 0.1, "the click shortened fin 4");
}

#[test]
fn mu_c_slider_changes_the_controller() {
    let Some(mut h) = harness("mu_c_slider_changes_the_controller") else {
        return;
    };
    let before = h.state().lab.world.controller().params().mu_c;
    // The slider and its value box share the label: the slider is the wider of the two.
    let rect = h
        .query_all_by_label("μ_c")
        .map(|n| n.rect())
        .max_by(|a, b| a.width().total_cmp(&b.width()))
        .expect("μ_c slider");
    // Click near the left end of the slider's track.
    let pos = egui::pos2(rect.left() + 3.0, rect.center().y);
    h.drag_at(pos);
    h.run_steps(1);
    h.drop_at(pos);
    h.run_steps(3);
    let after = h.state().lab.world.controller().params().mu_c;
    assert!(after < before - 0.1, "μ_c {before} → {after}");
    // One description of the run: the world's scenario follows the change, and a reset keeps it.
    assert_eq!(h.state().scenario().controller.mu_c, after);
    h.state_mut()
        .apply(vec![chaoslab::app::UiCommand::Reset(7)]);
    assert_eq!(h.state().lab.world.controller().params().mu_c, after);
    assert_eq!(h.state().scenario().seed, 7);
}

#[test]
fn plot_window_and_overlays_are_selectable() {
    let Some(mut h) = harness("plot_window_and_overlays_are_selectable") else {
        return;
    };
    assert_eq!(h.state().ui_state.window_cycles, Some(200.0));
    h.get_by_label("50 cycles").click();
    h.run_steps(2);
    assert_eq!(h.state().ui_state.window_cycles, Some(50.0));
    h.get_by_label("all").click();
    h.run_steps(2);
    assert_eq!(h.state().ui_state.window_cycles, None);
    assert!(!h.state().ui_state.overlays.fluid_forces);
    h.get_by_label("fluid forces").click();
    h.run_steps(2);
    assert!(
        h.state().ui_state.overlays.fluid_forces,
        "the overlay switch reaches the app"
    );
    assert!(
        h.state().ui_state.overlays.trail,
        "other overlays unchanged"
    );
}

#[test]
fn right_drag_pans_the_camera_and_stops_following() {
    let Some(mut h) = harness("right_drag_pans_the_camera_and_stops_following") else {
        return;
    };
    let rect = h.state().view_rect.expect("the 3D view was drawn");
    let before = h.state().camera.target;
    assert!(h.state().ui_state.follow);
    let start = rect.center();
    let end = start + egui::vec2(120.0, 40.0);
    let button = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Secondary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    h.hover_at(start);
    h.event(button(start, true));
    h.run_steps(1);
    for k in 1..=6 {
        h.event(egui::Event::PointerMoved(
            start + (end - start) * (k as f32 / 6.0),
        ));
        h.run_steps(1);
    }
    h.event(button(end, false));
    h.run_steps(2);
    let after = h.state().camera.target;
    assert!(
        !h.state().ui_state.follow,
        "panning stops following the robot"
    );
    let moved = ((after[0] - before[0]).powi(2) + (after[1] - before[1]).powi(2)).sqrt();
    assert!(moved > 0.05, "the target moved {moved} m");
    assert_eq!(after[2], before[2], "panning stays in the ground plane");
}

#[test]
fn shortcuts_work_from_the_start_and_after_a_button_took_focus() {
    let Some(mut h) = harness("shortcuts_work_from_the_start_and_after_a_button_took_focus") else {
        return;
    };
    assert!(h.state().lab.driver.paused);
    h.key_press(egui::Key::Space);
    h.run_steps(2);
    assert!(!h.state().lab.driver.paused, "Space resumes at once");
    h.key_press(egui::Key::Space);
    h.run_steps(2);
    assert!(h.state().lab.driver.paused, "and pauses");
    // A clicked button keeps keyboard focus, and egui clicks a focused button on Space: the
    // shortcut must act once, not also click the Resume/Pause button (which would undo it).
    h.get_by_label("Resume (Space)").click();
    h.run_steps(2);
    assert!(!h.state().lab.driver.paused);
    h.get_by_label("Pause (Space)").focus();
    h.run_steps(2);
    assert!(h.get_by_label("Pause (Space)").is_focused());
    h.key_press(egui::Key::Space);
    h.run_steps(2);
    assert!(
        h.state().lab.driver.paused,
        "Space pauses with the Pause button focused"
    );
    // F1 opens the help overlay, which lists the keys; Escape closes it.
    assert!(h.query_by_label("Keys and mouse").is_none());
    h.key_press(egui::Key::F1);
    h.run_steps(2);
    assert!(h.state().ui_state.show_help);
    assert!(
        h.query_by_label("Keys and mouse").is_some(),
        "the overlay is drawn"
    );
    assert!(
        h.query_by_label("pause / resume").is_some(),
        "it lists Space"
    );
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    assert!(!h.state().ui_state.show_help);
    // F toggles following, P the plots.
    let follow = h.state().ui_state.follow;
    h.key_press(egui::Key::F);
    h.run_steps(1);
    assert_eq!(h.state().ui_state.follow, !follow);
    h.key_press(egui::Key::P);
    h.run_steps(1);
    assert!(!h.state().ui_state.show_plots);
}

#[test]
fn hover_picks_against_the_frame_that_was_shown() {
    let Some(mut h) = harness("hover_picks_against_the_frame_that_was_shown") else {
        return;
    };
    let rect = h.state().view_rect.expect("the 3D view was drawn");
    // The frame shown had fin 4 moved 0.6 m from where the simulation now has it (as a fast
    // run moves on between frames); the mouse is on it in that frame.
    let (mut scene, camera) = h.state().shown.clone().expect("a frame was shown");
    let fin = scene
        .bodies
        .iter_mut()
        .find(|b| b.part == chaoslab::sim::scene::Part::Tip(3))
        .expect("fin 4");
    fin.translation[0] += 0.6;
    let pos = on_screen(rect, &camera, fin.translation);
    h.state_mut().shown = Some((scene, camera));
    h.hover_at(pos);
    h.run_steps(1);
    assert_eq!(
        h.state().hover,
        Some(chaoslab::sim::scene::Part::Tip(3)),
        "the fin under the cursor in the frame shown"
    );
}

#[test]
fn a_delivered_screenshot_is_saved_as_a_png() {
    let Some(mut h) = harness("a_delivered_screenshot_is_saved_as_a_png") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    h.state_mut().screenshot_dir = dir.path().join("shots");
    // The integration's capture is what egui hands back after `request_screenshot`; here one
    // is delivered directly, as kittest has no window to read.
    let mut image = egui::ColorImage::filled([8, 4], egui::Color32::from_rgb(200, 10, 30));
    image.pixels[0] = egui::Color32::from_rgb(1, 2, 3);
    h.state().deliver_screenshot(image);
    h.run_steps(2);
    let files: Vec<_> = std::fs::read_dir(dir.path().join("shots"))
        .expect("folder made")
        .flatten()
        .collect();
    assert_eq!(files.len(), 1);
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(files[0].path()).expect("open"),
    ));
    let mut reader = decoder.read_info().expect("png");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("frame");
    assert_eq!((info.width, info.height), (8, 4));
    assert_eq!(&buf[..4], &[1, 2, 3, 255]);
    assert_eq!(&buf[4..8], &[200, 10, 30, 255]);
    let message = h.state().lab.message.clone().unwrap_or_default();
    assert!(message.contains("screenshot saved"), "{message}");
}

#[test]
fn ctrl_drag_on_the_torso_pushes_it_through_the_command_queue() {
    let Some(mut h) = harness("ctrl_drag_on_the_torso_pushes_it_through_the_command_queue") else {
        return;
    };
    let rect = h.state().view_rect.expect("the 3D view was drawn");
    let (scene, camera) = h.state().shown.clone().expect("a frame was shown");
    let torso = scene
        .bodies
        .iter()
        .find(|b| b.part == chaoslab::sim::scene::Part::Torso)
        .expect("torso");
    let start = on_screen(rect, &camera, torso.translation);
    let yaw = h.state().camera.yaw_rad;
    let button = |pos, pressed, modifiers| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers,
    };
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::COMMAND));
    h.hover_at(start);
    h.event(button(start, true, egui::Modifiers::COMMAND));
    h.run_steps(1);
    for k in 1..=6 {
        h.event(egui::Event::PointerMoved(
            start + egui::vec2(12.0 * k as f32, 0.0),
        ));
        h.run_steps(1);
    }
    assert_eq!(
        h.state().lab.world.pushing(),
        Some(chaoslab::sim::scene::Part::Torso),
        "the drag holds a push on the torso"
    );
    assert_eq!(
        h.state().camera.yaw_rad,
        yaw,
        "a push does not orbit the camera"
    );
    assert_eq!(
        h.state().lab.push_marks.len(),
        1,
        "the plots mark the push once"
    );
    h.event(button(
        start + egui::vec2(72.0, 0.0),
        false,
        egui::Modifiers::COMMAND,
    ));
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    h.run_steps(2);
    assert_eq!(h.state().lab.world.pushing(), None, "released");
}

/// A file dropped on the window, as the integration hands it over: a path. The window reads it
/// under the file rule, never through egui's unbounded `bytes()`, so this one refuses to read.
#[derive(Debug)]
struct Dropped {
    path: std::path::PathBuf,
}

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.path
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        panic!("the window read a dropped file without the file rule")
    }
}

#[test]
fn dropping_a_robot_file_loads_it_and_a_bad_one_says_why() {
    let Some(mut h) = harness("dropping_a_robot_file_loads_it_and_a_bad_one_says_why") else {
        return;
    };
    let robot = chaoslab::scenario::builtin_robot("quadruped").expect("built-in robot");
    let dir = tempfile::tempdir().expect("temp dir");
    let drop = |h: &mut Harness<'static, LabApp>, path: std::path::PathBuf| {
        h.input_mut()
            .dropped_files
            .push(std::sync::Arc::new(Dropped { path }));
        h.run_steps(2);
    };
    let write = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).expect("write robot file");
        path
    };
    // The quadruped's file with a heavier torso: it has the quadruped's shape, so it runs as
    // the paper's quadruped with the file's mass.
    drop(
        &mut h,
        write(
            "bot.toml",
            &robot.replacen("mass_kg = 7.6", "mass_kg = 8.5", 1),
        ),
    );
    let torso_kg = h.state().lab.world.scenario().quadruped.torso_mass_kg;
    assert_eq!(
        torso_kg,
        8.5,
        "the dropped robot file runs: {:?}",
        h.state().lab.message
    );
    let running = h.state().lab.world.scenario().robot_file.clone();
    assert!(
        running.as_deref().is_some_and(|f| f.ends_with("bot.toml")),
        "{running:?}"
    );
    assert_eq!(
        h.state().lab.world.step_index(),
        0,
        "from its start (paused)"
    );
    // Its damage panel lists the file's handles.
    assert_eq!(h.get_all_by_label("knee off").count(), 4, "one per leg");
    drop(
        &mut h,
        write(
            "broken.toml",
            &robot.replacen("mass_kg = 7.6", "mass_kg = 0.0", 1),
        ),
    );
    let msg = h.state().lab.message.clone().unwrap_or_default();
    assert!(
        msg.contains("broken.toml") && msg.contains("mass_kg"),
        "a bad file is named with its field: {msg}"
    );
    assert_eq!(
        h.state().lab.world.scenario().robot_file,
        running,
        "the robot running stays"
    );
    // A device dropped on the window is refused by the file rule at once (egui's own read of
    // `/dev/zero` would never end).
    if std::path::Path::new("/dev/zero").exists() {
        drop(&mut h, std::path::PathBuf::from("/dev/zero"));
        let msg = h.state().lab.message.clone().unwrap_or_default();
        assert!(
            msg.contains("/dev/zero") && msg.contains("not a regular file"),
            "{msg}"
        );
        assert_eq!(h.state().lab.world.scenario().robot_file, running);
    }
}

/// Issue 34: the panel never jumps — a status message, unticking chaotic search and ticking an
/// arrow overlay leave every control below where it was — and a message goes after its time.
#[test]
fn the_panel_keeps_its_layout_and_messages_expire() {
    let Some(mut h) = harness("the_panel_keeps_its_layout_and_messages_expire") else {
        return;
    };
    let y = |h: &Harness<'static, LabApp>, label: &str| h.get_by_label(label).rect().min.y;
    let before = (y(&h, "new seed"), y(&h, "reset E_d"));
    h.state_mut().lab.message = Some(
        "a long message about a file that could not be opened, long enough to wrap twice or \
         three times in the panel if it were allowed to wrap at all, which it is not"
            .to_string(),
    );
    h.run_steps(2);
    h.get_by_label("chaotic search").click();
    h.run_steps(2);
    h.get_by_label("muscle torques").click();
    h.run_steps(2);
    assert!(
        !h.state().lab.world.controller().params().search,
        "search unticked"
    );
    assert!(h.state().ui_state.overlays.joint_torques, "torques ticked");
    let after = (y(&h, "new seed"), y(&h, "reset E_d"));
    assert_eq!(before, after, "controls stayed put");
    // The message goes once it has been shown for its time (shortened here to 1 s; a new
    // message starts its own time).
    h.state_mut().message_show_s = 1.0;
    h.state_mut().lab.message = Some("a new message".to_string());
    h.run_steps(1);
    assert!(h.state().lab.message.is_some(), "shown");
    std::thread::sleep(std::time::Duration::from_millis(1100));
    h.run_steps(1);
    assert_eq!(h.state().lab.message, None, "expired");
    assert_eq!((y(&h, "new seed"), y(&h, "reset E_d")), before);
}
