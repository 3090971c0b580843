//! Pure analysis of runs: settling, speed and displacement over whole periods, instantaneous
//! phases from the analytic signal, and the swimmer's behaviour classes.

pub mod classify;
pub mod convergence;
pub mod phase;
pub mod runner;
pub mod summary;
