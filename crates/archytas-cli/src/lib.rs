//! The library behind the `archytas` host tool: reading IMU logs ([`log`]), the BROAD metrics
//! ([`metrics`]), the registry of filters ([`filters`]) and running them ([`run`]).
//!
//! Tuning programs and tests use these directly; the binary adds the command line.

pub mod calibrate;
pub mod filters;
pub mod log;
pub mod metrics;
pub mod run;
pub mod station;

use std::io::Write;
use std::path::{Path, PathBuf};

/// The directory of the bundled fixtures (`fixtures/` at the workspace root).
pub fn fixtures_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures"))
}

/// The BROAD conversion beside this workspace (`../shared/broad`), the default input of the
/// tuning and measurement examples.
pub fn broad_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/broad"))
}

/// Writes `out` through a temporary file beside it and a rename: `out` ends up holding either
/// everything `fill` wrote or what it held before, never a partial file. The error names `out`.
pub fn write_atomic(out: &Path, fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<(), String> {
    let dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        out.file_name().map(|s| s.to_string_lossy()).unwrap_or_default(),
        std::process::id()
    ));
    let write = || -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        fill(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, out)
    };
    write().map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: cannot write: {e}", out.display())
    })
}
