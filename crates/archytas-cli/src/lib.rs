//! The library behind the `archytas` host tool: reading IMU logs ([`log`]), the BROAD metrics
//! ([`metrics`]), the registry of filters ([`filters`]) and running them ([`run`]).
//!
//! Tuning programs and tests use these directly; the binary adds the command line.

pub mod calibrate;
pub mod filters;
pub mod log;
pub mod metrics;
pub mod run;

use std::path::PathBuf;

/// The directory of the bundled fixtures (`fixtures/` at the workspace root).
pub fn fixtures_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures"))
}
