//! The library behind the `archytas` host tool: reading IMU logs ([`log`]), the BROAD metrics
//! ([`metrics`]), the registry of filters ([`filters`]) and running them ([`run`]).
//!
//! Tuning programs and tests use these directly; the binary adds the command line.

pub mod calibrate;
pub mod eval;
pub mod filters;
pub mod lines;
pub mod log;
pub mod metrics;
pub mod output;
pub mod replay;
pub mod run;
pub mod sidecar;

pub use output::write_atomic;
use std::path::PathBuf;

/// The directory of the bundled fixtures (`fixtures/` at the workspace root).
pub fn fixtures_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures"))
}

/// The BROAD conversion beside this workspace (`../shared/broad`), the default input of the
/// tuning and measurement examples.
pub fn broad_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/broad"))
}

/// A `--frame` argument: `ned`, `enu` or `nwu`.
pub fn parse_frame_arg(s: &str) -> Result<archytas_math::Frame, String> {
    archytas_math::Frame::parse(s).ok_or_else(|| format!("unknown frame `{s}` (expected ned, enu or nwu)"))
}
