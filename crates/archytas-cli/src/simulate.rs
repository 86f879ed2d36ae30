//! `archytas simulate SCENARIO --out LOG.csv[.gz] [--seed N]`: run an `archytas-sim` scenario
//! and write its log in the fixture format (truth body → NED), with a JSON sidecar
//! `LOG.json` (frame `ned`, sample period, source `archytas-sim`, seed) and an auxiliary
//! file `LOG.aux[.gz]` (CSV: thermometer and GPS fixes, see `archytas_sim::scenario::AUX_COLUMNS`).
//!
//! A bad scenario is reported with the file and the line:column or field, and nothing is
//! written; every output goes through [`crate::write_atomic`].

use archytas_sim::scenario::{self, Scenario};
use archytas_sim::Simulator;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Command-line arguments of `archytas simulate`.
#[derive(clap::Args, Debug, Clone)]
pub struct SimulateArgs {
    /// The scenario (`.toml` or `.json`).
    pub scenario: PathBuf,
    /// The log to write (`.csv` or `.csv.gz`); its sidecar `.json` and `.aux[.gz]` go beside it.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the random terms (default: the scenario's `seed`).
    #[arg(long)]
    pub seed: Option<u64>,
}

/// The sidecar and auxiliary paths of a log path.
pub fn companion_paths(out: &Path) -> (PathBuf, PathBuf) {
    let dir = out.parent().unwrap_or(Path::new(""));
    let name = crate::log::log_name(out);
    let gz = out.extension().is_some_and(|e| e == "gz");
    (
        dir.join(format!("{name}.json")),
        dir.join(format!("{name}.aux{}", if gz { ".gz" } else { "" })),
    )
}

/// Runs `f` on `w`, through a gzip encoder (level 6, no name, mtime 0: reproducible bytes)
/// that is finished with its errors checked when `gz`.
fn with_gz<T>(w: &mut dyn Write, gz: bool, f: impl FnOnce(&mut dyn Write) -> std::io::Result<T>) -> std::io::Result<T> {
    if gz {
        let mut e = flate2::write::GzEncoder::new(w, flate2::Compression::new(6));
        let r = f(&mut e)?;
        e.finish()?.flush()?;
        Ok(r)
    } else {
        let r = f(&mut *w)?;
        w.flush()?;
        Ok(r)
    }
}

/// Summary of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Written {
    /// Rows written.
    pub rows: u64,
    /// Rows with `moving = 1`.
    pub moving: u64,
    /// GPS fixes written.
    pub fixes: u64,
}

/// Runs `sc` with `seed`, writing the log to `log` and the auxiliary rows to `aux` (plain
/// text; wrap them for gzip).
pub fn simulate_into(sc: &Scenario, seed: u64, log: &mut dyn Write, aux: &mut dyn Write) -> std::io::Result<Written> {
    writeln!(log, "{}", crate::log::COLUMNS.join(","))?;
    writeln!(aux, "{}", scenario::AUX_COLUMNS)?;
    let mut sim = Simulator::new(sc.config(), seed);
    let mut n = Written {
        rows: 0,
        moving: 0,
        fixes: 0,
    };
    while let Some(s) = sim.next_sample() {
        scenario::write_row(log, &s)?;
        scenario::write_aux_row(aux, &s)?;
        n.rows += 1;
        n.moving += u64::from(s.moving);
        n.fixes += u64::from(s.gps.is_some());
    }
    Ok(n)
}

/// The command.
pub fn command(args: &SimulateArgs) -> Result<(), String> {
    let name = args
        .out
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    if !(name.ends_with(".csv") || name.ends_with(".csv.gz")) {
        return Err(format!("{}: --out must end in .csv or .csv.gz", args.out.display()));
    }
    let sc = Scenario::load(&args.scenario).map_err(|e| e.to_string())?;
    let (side, aux) = companion_paths(&args.out);
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    };
    for p in [&args.out, &side, &aux] {
        if same(p, &args.scenario) {
            return Err(format!("{}: refusing to overwrite the scenario", p.display()));
        }
    }
    let seed = args.seed.unwrap_or(sc.file.seed);
    let gz = name.ends_with(".gz");
    let mut written = None;
    let result = crate::write_atomic(&args.out, |w_log| {
        let inner = crate::write_atomic(&aux, |w_aux| {
            let n = with_gz(w_log, gz, |l| with_gz(w_aux, gz, |a| simulate_into(&sc, seed, l, a)))?;
            written = Some(n);
            Ok(())
        });
        inner.map_err(std::io::Error::other)
    })
    .and_then(|()| {
        let n = written.ok_or("no rows")?;
        let v = scenario::sidecar(&sc, seed, n.rows, n.moving);
        crate::write_atomic(&side, |w| {
            serde_json::to_writer_pretty(&mut *w, &v)?;
            writeln!(w)
        })
    });
    if let Err(e) = result {
        let _ = std::fs::remove_file(&aux);
        let _ = std::fs::remove_file(&side);
        let _ = std::fs::remove_file(&args.out);
        return Err(e);
    }
    let n = written.unwrap_or(Written {
        rows: 0,
        moving: 0,
        fixes: 0,
    });
    eprintln!(
        "{}: {} rows ({} scored), {} GPS fixes, seed {seed}, written to {} (+ {}, {})",
        args.scenario.display(),
        n.rows,
        n.moving,
        n.fixes,
        args.out.display(),
        side.display(),
        aux.display()
    );
    Ok(())
}
