//! `chaoslab snapshot`: simulate a scenario for some cycles, then render the 3D view off-screen to
//! a PNG — no window, no display — through the same renderer the window uses.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use crate::render::{write_png, OrbitCamera, Overlays, Renderer};
use crate::World;

/// Arguments of `snapshot`.
#[derive(Debug, Args)]
pub struct SnapshotArgs {
    /// Built-in scenario name or path to a .toml file.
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
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
}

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
    let scenario = super::load_scenario(&args.scenario, args.seed, None, &args.sets)?;
    let mut world = World::new(&scenario);
    advance(&mut world, args.cycles)?;
    let mut renderer = Renderer::headless()?;
    renderer.overlays = overlays(&args.overlay);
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
