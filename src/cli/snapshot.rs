//! `chaoslab snapshot`: simulate a scenario for some cycles, then render the 3D view off-screen to
//! a PNG — no window, no display — through the same renderer the window uses; with `--frames N`,
//! N pictures `--every` cycles apart as an animated GIF (a gait to share as a picture that moves).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use crate::render::{write_png, OrbitCamera, Overlays, Renderer};
use crate::World;

/// Arguments of `snapshot`.
#[derive(Debug, Args)]
pub struct SnapshotArgs {
    /// Built-in scenario name, or a path to a scenario or robot file (.toml) or a URDF.
    pub scenario: String,
    /// RNG seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Cycles to simulate before the picture (0 = the initial pose).
    #[arg(long, default_value_t = 10.0)]
    pub cycles: f64,
    /// Image size, WxH.
    #[arg(long, default_value = "640x480")]
    pub size: String,
    /// Override scenario keys (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Overlays to draw, comma-separated: trail, forces, torques, or none.
    #[arg(long, value_delimiter = ',', default_value = "trail")]
    pub overlay: Vec<Overlay>,
    /// Output: a PNG, or with `--frames` above 1 an animated GIF (`.gif`).
    #[arg(long)]
    pub out: PathBuf,
    /// Pictures to take (1: one PNG; more: an animated GIF, the camera following the robot).
    #[arg(long, default_value_t = 1)]
    pub frames: u32,
    /// Cycles simulated between two frames of a GIF.
    #[arg(long, default_value_t = 0.25)]
    pub every: f64,
    /// Playback rate of a GIF (frames per second; GIF delays are in 1/100 s).
    #[arg(long, default_value_t = 10.0)]
    pub fps: f64,
}

/// The most frames one GIF may have.
pub const MAX_FRAMES: u32 = 5000;

/// An overlay of the 3D view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Overlay {
    /// The centre-of-mass trail.
    Trail,
    /// Fluid-force arrows.
    Forces,
    /// Muscle-torque arrows.
    Torques,
    /// Nothing.
    None,
}

/// The renderer's overlay switches for a list of overlays.
pub fn overlays(list: &[Overlay]) -> Overlays {
    Overlays {
        trail: list.contains(&Overlay::Trail),
        fluid_forces: list.contains(&Overlay::Forces),
        joint_torques: list.contains(&Overlay::Torques),
        ..Overlays::default()
    }
}

/// Parses `WxH`.
pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("--size `{s}`: expected WxH, e.g. 640x480"))?;
    let w: u32 = w
        .trim()
        .parse()
        .with_context(|| format!("--size `{s}`: width is not a number"))?;
    let h: u32 = h
        .trim()
        .parse()
        .with_context(|| format!("--size `{s}`: height is not a number"))?;
    anyhow::ensure!(
        (16..=8192).contains(&w) && (16..=8192).contains(&h),
        "--size `{s}` is out of range: allowed 16–8192 per side"
    );
    Ok((w, h))
}

/// Simulates `world` for `cycles` cycles.
pub fn advance(world: &mut World, cycles: f64) -> Result<()> {
    while world.cycle() < cycles {
        world.step()?;
    }
    Ok(())
}

/// Runs the command.
pub fn snapshot(args: &SnapshotArgs) -> Result<()> {
    let (w, h) = parse_size(&args.size)?;
    anyhow::ensure!(
        args.cycles >= 0.0 && args.cycles.is_finite(),
        "--cycles {} is out of range: allowed ≥ 0",
        args.cycles
    );
    let gif = args
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gif"));
    anyhow::ensure!(
        (1..=MAX_FRAMES).contains(&args.frames),
        "--frames {} is out of range: allowed 1–{MAX_FRAMES}",
        args.frames
    );
    anyhow::ensure!(
        args.frames == 1 || gif,
        "--frames {} makes an animation: give an --out ending in .gif (not `{}`)",
        args.frames,
        args.out.display()
    );
    anyhow::ensure!(
        args.every.is_finite() && args.every > 0.0 && args.every <= 1e4,
        "--every {} is out of range: allowed 0 < every ≤ 1e4 cycles",
        args.every
    );
    anyhow::ensure!(
        args.fps.is_finite() && (0.5..=50.0).contains(&args.fps),
        "--fps {} is out of range: allowed 0.5–50 (GIF delays are whole 1/100 s, and players \
         slow delays under 2/100 s down to 1/10 s)",
        args.fps
    );
    let scenario = super::load_scenario(&args.scenario, args.seed, None, &args.sets)?;
    let mut world = World::new(&scenario);
    advance(&mut world, args.cycles)?;
    let mut renderer = Renderer::headless()?;
    renderer.overlays = overlays(&args.overlay);
    if gif {
        return animate(args, &scenario.name, &mut world, &mut renderer, w, h);
    }
    let scene = world.scene();
    let rgba = renderer.render_to_rgba(&scene, &OrbitCamera::framing(&scene), w, h)?;
    write_png(&args.out, w, h, &rgba)
        .with_context(|| format!("cannot write `{}`", args.out.display()))?;
    println!(
        "{}: cycle {:.1}, {}×{} → {}",
        scenario.name,
        world.cycle(),
        w,
        h,
        args.out.display()
    );
    Ok(())
}

/// Renders `args.frames` frames `args.every` cycles apart into an animated GIF that loops.
fn animate(
    args: &SnapshotArgs,
    name: &str,
    world: &mut World,
    renderer: &mut Renderer,
    w: u32,
    h: u32,
) -> Result<()> {
    let (gw, gh) = (
        u16::try_from(w).context("--size: a GIF side is at most 65535")?,
        u16::try_from(h).context("--size: a GIF side is at most 65535")?,
    );
    // Written beside the target and renamed when complete: a blow-up or a kill mid-animation
    // leaves no truncated GIF under the asked name.
    let partial = args.out.with_extension("gif.partial");
    let cannot_write = || format!("cannot write `{}`", partial.display());
    let file = std::fs::File::create(&partial).with_context(cannot_write)?;
    let mut encoder =
        gif::Encoder::new(std::io::BufWriter::new(file), gw, gh, &[]).with_context(cannot_write)?;
    encoder
        .set_repeat(gif::Repeat::Infinite)
        .with_context(cannot_write)?;
    let delay = (100.0 / args.fps).round().max(1.0) as u16;
    let start = world.cycle();
    for k in 0..args.frames {
        if let Err(e) = advance(world, start + k as f64 * args.every) {
            drop(encoder);
            let _ = std::fs::remove_file(&partial);
            return Err(e);
        }
        let scene = world.scene();
        let mut rgba = renderer.render_to_rgba(&scene, &OrbitCamera::framing(&scene), w, h)?;
        // NeuQuant at speed 10: a good palette per frame in a few tens of ms.
        let mut frame = gif::Frame::from_rgba_speed(gw, gh, &mut rgba, 10);
        frame.delay = delay;
        encoder.write_frame(&frame).with_context(cannot_write)?;
    }
    encoder
        .into_inner()
        .and_then(|mut w| std::io::Write::flush(&mut w).map_err(Into::into))
        .with_context(cannot_write)?;
    std::fs::rename(&partial, &args.out).with_context(|| {
        format!(
            "cannot move `{}` to `{}`",
            partial.display(),
            args.out.display()
        )
    })?;
    println!(
        "{name}: {} frames, cycles {:.2}–{:.2} every {}, {}×{} at {:.1} fps ({}/100 s a frame) → {}",
        args.frames,
        start,
        world.cycle(),
        args.every,
        w,
        h,
        100.0 / delay as f64,
        delay,
        args.out.display()
    );
    Ok(())
}
