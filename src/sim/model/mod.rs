//! The robot as data, below every body and engine: a robot file's spec ([`spec`], the one
//! description a robot file, a URDF and the paper's two robots all become), URDF import and
//! export ([`urdf`]), the spec's geometry and mass ([`geometry`]), and its compilation into the
//! one engine's constant model ([`compile`]); the paper's two robots as spec builders from their
//! parameters ([`swimmer`], [`quadruped`]). Knows no world, controller or scenario.

pub mod compile;
pub mod geometry;
pub mod quadruped;
pub mod spec;
pub mod swimmer;
pub mod urdf;

/// The paper's two robots as robot files, generated from their default parameters:
/// `swimmer` ([`swimmer::swimmer_spec`]) and `quadruped` ([`quadruped::quadruped_spec`]). The
/// shipped `assets/robots/{swimmer,quadruped}.toml` are these (a test holds them equal).
pub fn paper_robot(name: &str) -> Option<spec::RobotSpec> {
    match name {
        "swimmer" => Some(swimmer::swimmer_spec(&swimmer::SwimmerParams::default())),
        "quadruped" => Some(quadruped::quadruped_spec(
            &quadruped::QuadrupedParams::default(),
        )),
        _ => None,
    }
}
