//! Off-screen rendering on whatever adapter wgpu finds (CI: the llvmpipe software adapter that
//! `.ci/run` installs): a fixed scenario, seed and cycle renders to the committed reference image
//! within a stated tolerance, and a damaged fin renders visibly shorter.
//!
//! Tolerance: at most 1 % of pixels may differ by more than 16/255 in any channel (software
//! rasterisers differ in the last bit of edge coverage). `UPDATE_SNAPSHOTS=1` rewrites the
//! reference; a failing comparison writes `*.new.png` beside it.
#![cfg(feature = "gui")]

use std::path::PathBuf;

use chaoslab::render::{write_png, OrbitCamera, Renderer};
use chaoslab::{Scenario, World};

const W: u32 = 240;
const H: u32 = 180;

/// The headless renderer, or `None` (one loud SKIPPED line) on a machine without an adapter;
/// CI sets `CHAOSLAB_REQUIRE_ADAPTER`, which turns that into a failure.
fn renderer(test: &str) -> Option<Renderer> {
    Renderer::headless_or_skip(&format!("tests/suite/render.rs {test}"))
}

fn world(name: &str, cycles: f64) -> World {
    let text = chaoslab::scenario::builtin(name).expect("built-in");
    let mut w = World::new(&Scenario::parse(text, name, &["seed=1".to_string()]).expect("valid"));
    while w.cycle() < cycles {
        w.step().expect("finite");
    }
    w
}

fn shot(r: &Renderer, w: &World) -> Vec<u8> {
    let scene = w.scene();
    // A fixed camera (not following), so that only the bodies decide the pixels.
    let mut cam = OrbitCamera::framing(&scene);
    cam.target = [0.0, 0.0, 0.0];
    r.render_to_rgba(&scene, &cam, W, H).expect("render")
}

fn read_png(path: &PathBuf) -> Option<Vec<u8>> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).ok()?));
    let mut reader = decoder.read_info().ok()?;
    let mut buf = vec![0; reader.output_buffer_size()?];
    let info = reader.next_frame(&mut buf).ok()?;
    buf.truncate(info.buffer_size());
    Some(buf)
}

fn check_snapshot(name: &str, rgba: &[u8]) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    let path = dir.join(format!("{name}.png"));
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        write_png(&path, W, H, rgba).expect("write reference");
        return;
    }
    let reference = read_png(&path)
        .unwrap_or_else(|| panic!("{} missing: run with UPDATE_SNAPSHOTS=1", path.display()));
    assert_eq!(reference.len(), rgba.len(), "size changed");
    let differing = reference
        .chunks(4)
        .zip(rgba.chunks(4))
        .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 16))
        .count();
    let frac = differing as f64 / (W * H) as f64;
    if frac > 0.01 {
        let _ = write_png(&dir.join(format!("{name}.new.png")), W, H, rgba);
        panic!(
            "{name}: {:.2} % of pixels differ from the reference (allowed 1 %)",
            100.0 * frac
        );
    }
}

/// Pixels whose colour is the lit, water-tinted yellow of arm/fin 4: green close to red, blue
/// well below both (the red arm has green ≈ 0.6 red; the grey torso and blue seabed fail r − b).
fn yellow_pixels(rgba: &[u8]) -> usize {
    rgba.chunks(4)
        .filter(|p| {
            let (r, g, b) = (p[0] as f32, p[1] as f32, p[2] as f32);
            r > 120.0 && g > 0.8 * r && g <= r && b < 0.75 * g && r - b > 50.0
        })
        .count()
}

#[test]
fn swimmer_matches_the_reference_image() {
    let Some(r) = renderer("swimmer_matches_the_reference_image") else {
        return;
    };
    let rgba = shot(&r, &world("swimmer", 2.0));
    // Not a blank frame: the torso, arms and fins cover part of the image.
    let distinct: std::collections::BTreeSet<[u8; 4]> =
        rgba.chunks(4).map(|p| [p[0], p[1], p[2], p[3]]).collect();
    assert!(distinct.len() > 50, "only {} colours", distinct.len());
    check_snapshot("swimmer-seed1-cycle2", &rgba);
}

#[test]
fn quadruped_matches_the_reference_image() {
    let Some(r) = renderer("quadruped_matches_the_reference_image") else {
        return;
    };
    check_snapshot(
        "quadruped-seed1-cycle2",
        &shot(&r, &world("quadruped", 2.0)),
    );
}

#[test]
fn damaged_fin_renders_shorter() {
    let Some(r) = renderer("damaged_fin_renders_shorter") else {
        return;
    };
    let whole = yellow_pixels(&shot(&r, &world("swimmer", 0.0)));
    let damaged = yellow_pixels(&shot(&r, &world("swimmer-damaged-fin", 0.0)));
    eprintln!("fin-4 colour pixels: whole {whole}, damaged {damaged}");
    assert!(whole > 200, "arm and fin 4 should be visible: {whole}");
    assert!(
        (damaged as f64) < 0.6 * whole as f64,
        "damaged {damaged} vs whole {whole}"
    );
}

/// Pixels with the hue of a saturated overlay colour, however brightly lit (no water tint on
/// land). The image is sRGB: under lighting, channel ratios go as the linear ratios^(1/2.2).
fn pixels_like(rgba: &[u8], colour: [f32; 4]) -> usize {
    let cmax = colour[..3].iter().cloned().fold(0.0f32, f32::max);
    let share: Vec<f32> = colour[..3]
        .iter()
        .map(|c| (c / cmax).powf(1.0 / 2.2))
        .collect();
    rgba.chunks(4)
        .filter(|p| {
            let px = [p[0] as f32, p[1] as f32, p[2] as f32];
            let bright = px.iter().cloned().fold(0.0f32, f32::max);
            if bright < 60.0 {
                return false;
            }
            // Same hue: each channel's share of the brightest matches the colour's within 0.12.
            (0..3).all(|i| (px[i] / bright - share[i]).abs() < 0.12)
        })
        .count()
}

#[test]
fn overlays_draw_the_loads_and_the_trail() {
    use chaoslab::render::{Overlays, TORQUE_COLOUR};
    let Some(mut r) = renderer("overlays_draw_the_loads_and_the_trail") else {
        return;
    };
    let w = world("quadruped", 3.0);
    r.overlays = Overlays {
        trail: false,
        fluid_forces: false,
        joint_torques: false,
        ..Overlays::default()
    };
    let bare = shot(&r, &w);
    r.overlays.joint_torques = true;
    let torques = shot(&r, &w);
    if std::env::var_os("KEEP_RENDERS").is_some() {
        let _ = write_png(
            &std::env::temp_dir().join("overlay-torques.png"),
            W,
            H,
            &torques,
        );
    }
    let (before, after) = (
        pixels_like(&bare, TORQUE_COLOUR),
        pixels_like(&torques, TORQUE_COLOUR),
    );
    eprintln!("torque-colour pixels: off {before}, on {after}");
    assert!(before < 5, "no magenta without the overlay: {before}");
    assert!(after > 40, "torque arrows drawn: {after}");
    // The trail of a walking quadruped is a light line on the grey ground (same hue as the
    // ground, so count changed pixels rather than a colour).
    r.overlays.joint_torques = false;
    r.overlays.trail = true;
    let trail = shot(&r, &w);
    let changed = bare
        .chunks(4)
        .zip(trail.chunks(4))
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        changed > 20,
        "the trail changes the image: {changed} pixels"
    );
}

#[test]
fn snapshot_frames_make_an_animated_gif_of_the_moving_robot() {
    if renderer("snapshot_frames_make_an_animated_gif_of_the_moving_robot").is_none() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run.gif");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_chaoslab"))
        .args([
            "snapshot", "swimmer", "--cycles", "3", "--frames", "4", "--every", "0.25",
        ])
        .args(["--size", "96x64", "--fps", "20", "--out"])
        .arg(&out)
        .output()
        .expect("run chaoslab");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&out).expect("gif written"))
        .expect("a GIF");
    assert_eq!((decoder.width(), decoder.height()), (96, 64));
    let mut frames = Vec::new();
    while let Some(f) = decoder.read_next_frame().expect("frame") {
        assert_eq!(f.delay, 5, "20 fps = 5/100 s per frame");
        frames.push(f.buffer.to_vec());
    }
    assert_eq!(frames.len(), 4);
    // The arms swing between frames a quarter cycle apart: the pictures differ.
    for pair in frames.windows(2) {
        let changed = pair[0]
            .chunks(4)
            .zip(pair[1].chunks(4))
            .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 24))
            .count();
        assert!(changed > 20, "only {changed} pixels changed between frames");
    }
    // A PNG cannot hold an animation: refused with the fix named.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_chaoslab"))
        .args(["snapshot", "swimmer", "--frames", "4", "--out"])
        .arg(dir.path().join("x.png"))
        .output()
        .expect("run chaoslab");
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains(".gif"));
}

#[test]
fn a_hull_draws_its_own_triangles_not_its_bounding_box() {
    use chaoslab::sim::scene::{Part, Scene, SceneBody, Shape};
    let Some(r) = renderer("a_hull_draws_its_own_triangles_not_its_bounding_box") else {
        return;
    };
    // A tetrahedron around its bounding box's centre: it fills a sixth of its box.
    let h = 0.15f32;
    let corners = [[h, h, h], [h, -h, -h], [-h, h, -h], [-h, -h, h]];
    let faces = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]]; // counter-clockwise from outside
    let tris: Vec<[f32; 3]> = faces.iter().flat_map(|f| f.map(|i| corners[i])).collect();
    let colour = [0.9, 0.1, 0.8, 1.0];
    let body = |shape| SceneBody {
        part: Part::Torso,
        shape,
        translation: [0.0, 0.0, 0.3],
        rotation: [0.0, 0.0, 0.0, 1.0],
        colour,
    };
    let scene = |shape| Scene {
        bodies: vec![body(shape)],
        meshes: vec![tris.clone().into()],
        com: [0.0, 0.0, 0.0],
        ..Default::default()
    };
    let half_extents = [h; 3];
    let hull = scene(Shape::Hull {
        mesh: 0,
        half_extents,
    });
    let cube = scene(Shape::Cuboid { half_extents });
    let mut cam = OrbitCamera::framing(&cube);
    cam.target = [0.0, 0.0, 0.3];
    let count = |s: &Scene| pixels_like(&r.render_to_rgba(s, &cam, W, H).expect("render"), colour);
    let (hull_px, cube_px) = (count(&hull), count(&cube));
    println!("hull {hull_px} px, its bounding box {cube_px} px");
    assert!(hull_px > 100, "the hull is drawn ({hull_px} px)");
    assert!(
        (hull_px as f64) < 0.8 * cube_px as f64,
        "the hull ({hull_px} px) is its triangles, not its box ({cube_px} px)"
    );
}

/// Pixels of the hover outline's unlit white (every channel ≥ 245).
fn white_pixels(rgba: &[u8], width: u32) -> Vec<(u32, u32)> {
    rgba.chunks(4)
        .enumerate()
        .filter(|(_, p)| p[..3].iter().all(|&c| c >= 245))
        .map(|(i, _)| (i as u32 % width, i as u32 / width))
        .collect()
}

#[test]
fn a_hovered_part_of_any_shape_gets_a_white_outline_around_it() {
    use chaoslab::sim::scene::{Part, Scene, SceneBody, Shape};
    let Some(mut r) = renderer("a_hovered_part_of_any_shape_gets_a_white_outline_around_it") else {
        return;
    };
    r.overlays.trail = false;
    let h = 0.15f32;
    let corners = [[h, h, h], [h, -h, -h], [-h, h, -h], [-h, -h, h]];
    let faces = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
    let tris: Vec<[f32; 3]> = faces.iter().flat_map(|f| f.map(|i| corners[i])).collect();
    let colour = [0.9, 0.1, 0.8, 1.0];
    let shapes = [
        Shape::Cuboid {
            half_extents: [h, 0.6 * h, 0.4 * h],
        },
        Shape::Capsule {
            half_height: h,
            radius: 0.4 * h,
        },
        Shape::Sphere { radius: h },
        Shape::Cylinder {
            half_height: h,
            radius: 0.5 * h,
        },
        Shape::Hull {
            mesh: 0,
            half_extents: [h; 3],
        },
    ];
    for shape in shapes {
        let scene = Scene {
            bodies: vec![SceneBody {
                part: Part::Tip(0),
                shape,
                translation: [0.0, 0.0, 0.3],
                rotation: [0.0, 0.0, 0.0, 1.0],
                colour,
            }],
            meshes: vec![tris.clone().into()],
            com: [0.0, 0.0, 0.3],
            ..Default::default()
        };
        let mut cam = OrbitCamera::framing(&scene);
        cam.target = [0.0, 0.0, 0.3];
        let mut shot = |highlight| {
            r.highlight = highlight;
            r.render_to_rgba(&scene, &cam, W, H).expect("render")
        };
        let (plain, hovered) = (shot(None), shot(Some(Part::Tip(0))));
        let body_px = pixels_like(&plain, colour);
        let white_plain = white_pixels(&plain, W).len();
        let white = white_pixels(&hovered, W);
        println!("{shape:?}: body {body_px} px, outline {} px", white.len());
        assert_eq!(white_plain, 0, "{shape:?}: no outline unless hovered");
        assert!(body_px > 150, "{shape:?}: drawn ({body_px} px)");
        // The outline is a rim: it covers little of the part (which stays visible, brighter)...
        assert!(
            pixels_like(&hovered, colour) as f64 > 0.85 * body_px as f64,
            "{shape:?}: the outline hides the part"
        );
        // ...of a width that shows (≥ 1/6 of the part's own pixels)...
        assert!(
            white.len() as f64 > body_px as f64 / 6.0,
            "{shape:?}: outline {} px for a part of {body_px}",
            white.len()
        );
        // ...on every side of it: left, right, above and below the part's centre on screen.
        let body: Vec<(u32, u32)> = plain
            .chunks(4)
            .enumerate()
            .filter(|(_, p)| pixels_like(p, colour) == 1)
            .map(|(i, _)| (i as u32 % W, i as u32 / W))
            .collect();
        let n = body.len() as f64;
        let cx = body.iter().map(|p| p.0 as f64).sum::<f64>() / n;
        let cy = body.iter().map(|p| p.1 as f64).sum::<f64>() / n;
        for (name, dx, dy) in [
            ("left", -1.0, 0.0),
            ("right", 1.0, 0.0),
            ("above", 0.0, -1.0),
            ("below", 0.0, 1.0),
        ] {
            // Outline pixels within 4 px of the line through the centre, on that side of it.
            let on_side = |p: &(u32, u32)| {
                let (x, y) = (p.0 as f64 - cx, p.1 as f64 - cy);
                x * dx + y * dy > 3.0 && (x * dy - y * dx).abs() < 4.0
            };
            assert!(
                white.iter().any(on_side),
                "{shape:?}: no outline {name} of the part"
            );
        }
    }
}

#[test]
fn hovering_the_swimmers_fin_outlines_that_fin_only() {
    let Some(mut r) = renderer("hovering_the_swimmers_fin_outlines_that_fin_only") else {
        return;
    };
    let w = world("swimmer", 0.0);
    let plain = shot(&r, &w);
    r.highlight = Some(chaoslab::sim::scene::Part::Tip(3));
    let hovered = shot(&r, &w);
    let white = white_pixels(&hovered, W);
    assert!(
        white_pixels(&plain, W).is_empty(),
        "no white without a hover"
    );
    assert!(
        white.len() > 20,
        "fin 4's outline shows: {} px",
        white.len()
    );
    // Every outline pixel lies by arm 4's yellow (within 6 px of its box).
    let yellow: Vec<(u32, u32)> = plain
        .chunks(4)
        .enumerate()
        .filter(|(_, p)| yellow_pixels(p) == 1)
        .map(|(i, _)| (i as u32 % W, i as u32 / W))
        .collect();
    let (x0, x1) = (
        yellow.iter().map(|p| p.0).min(),
        yellow.iter().map(|p| p.0).max(),
    );
    let (y0, y1) = (
        yellow.iter().map(|p| p.1).min(),
        yellow.iter().map(|p| p.1).max(),
    );
    let (x0, x1, y0, y1) = (
        x0.expect("yellow") as i64,
        x1.expect("") as i64,
        y0.expect("") as i64,
        y1.expect("") as i64,
    );
    for &(x, y) in &white {
        let (x, y) = (x as i64, y as i64);
        assert!(
            x >= x0 - 6 && x <= x1 + 6 && y >= y0 - 6 && y <= y1 + 6,
            "outline pixel ({x}, {y}) far from fin 4 ({x0}–{x1}, {y0}–{y1})"
        );
    }
}
