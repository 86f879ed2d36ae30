//! `archytas`: replay filters over IMU logs, evaluate them against ground truth, calibrate.

use archytas_cli::filters::{self, FilterSpec};
use archytas_cli::log::{self, Log, LogError};
use archytas_cli::{metrics, run};
use archytas_math::Frame;
use clap::{Parser, Subcommand};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "archytas",
    version,
    about = "Archytas AHRS host tool: replay, eval, calibrate"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one filter over a log and write `t,qw,qx,qy,qz` per input row (sensor → the log's
    /// reference frame).
    Replay {
        /// The log (CSV or CSV.gz in the fixture format).
        log: PathBuf,
        /// The filter to run (see `archytas eval --help` for the list).
        #[arg(long)]
        filter: String,
        /// Withhold the magnetometer (6D).
        #[arg(long)]
        no_mag: bool,
        /// Reference frame of the output, overriding the log's metadata.
        #[arg(long, value_parser = parse_frame)]
        frame: Option<Frame>,
        /// Output CSV file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run filters over logs and print the BROAD metrics (RMSE in degrees over moving rows).
    /// With no LOG, evaluates the bundled fixtures.
    Eval {
        /// Log files or directories of logs.
        logs: Vec<PathBuf>,
        /// Filters to run (repeatable; default: all registered).
        #[arg(long = "filter")]
        filters: Vec<String>,
        /// Withhold the magnetometer (6D: the official metric is then the inclination).
        #[arg(long)]
        no_mag: bool,
        /// Reference frame of the logs' ground truth, overriding their metadata.
        #[arg(long, value_parser = parse_frame)]
        frame: Option<Frame>,
    },
    /// Fit a calibration profile from a log (gyro bias from still parts, magnetometer hard/soft
    /// iron from the whole log, accelerometer from still faces) and print residuals and coverage.
    Calibrate(archytas_cli::calibrate::CalibrateArgs),
    /// Ground station: the board's (or the simulated firmware's, --sim) attitude live in a local
    /// web page; records CSV; replays a log through filters next to its ground truth.
    Station(archytas_station::Args),
}

fn parse_frame(s: &str) -> Result<Frame, String> {
    Frame::parse(s).ok_or_else(|| format!("unknown frame `{s}` (expected ned, enu or nwu)"))
}

/// A failure the user must see: message on stderr, exit code 2.
struct Failure(String);

impl From<LogError> for Failure {
    fn from(e: LogError) -> Self {
        Failure(e.to_string())
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Replay {
            log,
            filter,
            no_mag,
            frame,
            out,
        } => replay(&log, &filter, no_mag, frame, &out),
        Command::Eval {
            logs,
            filters,
            no_mag,
            frame,
        } => eval(logs, &filters, no_mag, frame),
        Command::Calibrate(args) => archytas_cli::calibrate::command(&args).map_err(Failure),
        Command::Station(args) => match archytas_cli::station::command(&args) {
            Ok(()) => Ok(()),
            Err(e) => {
                eprintln!("archytas: error: {}", e.message);
                return ExitCode::from(e.code);
            }
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure(msg)) => {
            eprintln!("archytas: error: {msg}");
            ExitCode::from(2)
        }
    }
}

fn lookup(name: &str) -> Result<&'static FilterSpec, Failure> {
    filters::find(name).ok_or_else(|| Failure(format!("unknown filter `{name}` (known: {})", filters::names())))
}

fn replay(path: &Path, filter: &str, no_mag: bool, frame: Option<Frame>, out: &Path) -> Result<(), Failure> {
    let spec = lookup(filter)?;
    let log = log::read_log(path)?;
    let frame = log.frame_or(frame)?;
    let result = run::run_filter(spec, &log, frame, no_mag);
    archytas_cli::write_atomic(out, |w| {
        writeln!(w, "t,qw,qx,qy,qz")?;
        for (row, q) in log.rows.iter().zip(&result.estimates) {
            writeln!(w, "{},{:.9},{:.9},{:.9},{:.9}", row.t, q[0], q[1], q[2], q[3])?;
        }
        Ok(())
    })
    .map_err(Failure)?;
    eprintln!(
        "{}: {} rows, filter {} ({}), frame {}, written to {}",
        path.display(),
        log.rows.len(),
        spec.name,
        if no_mag { "6D" } else { "9D" },
        frame,
        out.display()
    );
    Ok(())
}

fn eval(logs: Vec<PathBuf>, names: &[String], no_mag: bool, frame: Option<Frame>) -> Result<(), Failure> {
    let inputs = if logs.is_empty() {
        vec![archytas_cli::fixtures_dir()]
    } else {
        logs
    };
    let specs: Vec<&FilterSpec> = if names.is_empty() {
        filters::FILTERS.iter().collect()
    } else {
        names.iter().map(|n| lookup(n)).collect::<Result<_, _>>()?
    };
    // Read and check everything before printing anything.
    let logs: Vec<(Log, Frame)> = log::read_logs(&inputs)?
        .into_iter()
        .map(|l| {
            let f = l.frame_or(frame)?;
            Ok((l, f))
        })
        .collect::<Result<_, LogError>>()?;
    let jobs: Vec<(usize, usize)> = (0..specs.len())
        .flat_map(|s| (0..logs.len()).map(move |l| (s, l)))
        .collect();
    let results: Vec<(metrics::Metrics, f64)> = jobs
        .par_iter()
        .map(|&(s, l)| {
            let (log, frame) = &logs[l];
            let r = run::run_filter(specs[s], log, *frame, no_mag);
            (metrics::evaluate(log, &r.estimates), r.updates_per_second)
        })
        .collect();
    let width = logs.iter().map(|(l, _)| l.name.len()).max().unwrap_or(4).max(16);
    let mut out = String::new();
    for (s, spec) in specs.iter().enumerate() {
        out += &format!(
            "filter {} ({}){}\n",
            spec.name,
            if no_mag { "6D" } else { "9D" },
            if no_mag {
                ": the official 6D metric is the inclination"
            } else {
                ""
            }
        );
        out += &format!(
            "{:<width$} {:>8} {:>8} {:>9} {:>9} {:>9} {:>12}\n",
            "log", "rows", "scored", "total°", "heading°", "incl°", "updates/s"
        );
        let mut sums = [0.0_f64; 4];
        for (l, (log, _)) in logs.iter().enumerate() {
            let (m, ups) = results[s * logs.len() + l];
            out += &format!(
                "{:<width$} {:>8} {:>8} {:>9.3} {:>9.3} {:>9.3} {:>12.0}\n",
                log.name,
                log.rows.len(),
                m.scored_rows,
                m.total_deg,
                m.heading_deg,
                m.inclination_deg,
                ups
            );
            for (acc, v) in sums
                .iter_mut()
                .zip([m.total_deg, m.heading_deg, m.inclination_deg, ups])
            {
                *acc += v;
            }
        }
        let n = logs.len() as f64;
        out += &format!(
            "{:<width$} {:>8} {:>8} {:>9.3} {:>9.3} {:>9.3} {:>12.0}\n\n",
            format!("mean of {} logs", logs.len()),
            "",
            "",
            sums[0] / n,
            sums[1] / n,
            sums[2] / n,
            sums[3] / n
        );
    }
    print!("{out}");
    Ok(())
}
