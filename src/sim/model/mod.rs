//! The robot as data, below every body and engine: a robot file's spec ([`spec`], the one
//! description a robot file, a URDF and the paper's two robots all become), URDF import and
//! export ([`urdf`]), the spec's geometry and mass ([`geometry`]), and its compilation into the
//! one engine's constant model ([`compile`]). Knows no world, controller or scenario.

pub mod compile;
pub mod geometry;
pub mod spec;
pub mod urdf;
