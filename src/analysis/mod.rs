//! Pure analysis of runs: settling, speed and displacement over whole periods, and instantaneous
//! phases from the analytic signal.

pub mod phase;
pub mod summary;
