//! Pure analysis of runs: settling, speed and displacement measured over whole periods.

pub mod summary;
