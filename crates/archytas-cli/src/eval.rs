//! `archytas eval [LOG|DIR]...`: filters over logs, the BROAD metrics as a table. Every log is
//! read and checked (including that it has rows to score) before anything is printed.

use crate::filters::{self, FilterSpec};
use crate::log::{self, Log};
use crate::replay::lookup;
use crate::{metrics, run};
use archytas_math::Frame;
use rayon::prelude::*;
use std::path::PathBuf;

/// Command-line arguments of `archytas eval`.
#[derive(clap::Args, Debug, Clone)]
pub struct EvalArgs {
    /// Log files or directories of logs.
    pub logs: Vec<PathBuf>,
    /// Filters to run (repeatable; default: all registered).
    #[arg(long = "filter")]
    pub filters: Vec<String>,
    /// Withhold the magnetometer (6D: the official metric is then the inclination).
    #[arg(long)]
    pub no_mag: bool,
    /// Reference frame of the logs' ground truth, overriding their metadata.
    #[arg(long, value_parser = crate::parse_frame_arg)]
    pub frame: Option<Frame>,
    /// Set a parameter of the filter, `NAME=VALUE` (repeatable; needs exactly one `--filter`
    /// with named parameters: see `archytas tune`). Default: the filter's defaults.
    #[arg(long = "param", value_parser = parse_setting)]
    pub params: Vec<(String, f64)>,
}

/// Parses `NAME=VALUE`.
fn parse_setting(s: &str) -> Result<(String, f64), String> {
    let r = crate::tune::parse_range(s)?;
    match r.values.as_slice() {
        [v] => Ok((r.name, *v)),
        _ => Err(format!("`{s}`: expected NAME=VALUE (one value)")),
    }
}

/// The number of rows of `log` the metrics score (moving, with ground truth).
pub fn scored_rows(log: &Log) -> usize {
    log.rows.iter().filter(|r| r.moving && r.truth.is_some()).count()
}

/// The logs to score: `paths` (files or directories; the bundled fixtures when empty), each read
/// and checked, its frame resolved (`frame` overrides the metadata), and refused when no row is
/// scored; `purpose` ends that message (e.g. "nothing to evaluate").
pub fn read_scored_logs(paths: &[PathBuf], frame: Option<Frame>, purpose: &str) -> Result<Vec<(Log, Frame)>, String> {
    let inputs = if paths.is_empty() {
        vec![crate::fixtures_dir()]
    } else {
        paths.to_vec()
    };
    log::read_logs(&inputs)
        .map_err(|e| e.to_string())?
        .into_iter()
        .map(|l| {
            let f = l.frame_or(frame).map_err(|e| e.to_string())?;
            if scored_rows(&l) == 0 {
                return Err(format!(
                    "{}: no scored samples (no row has moving = 1 and a ground-truth quaternion): {purpose}",
                    l.path.display()
                ));
            }
            Ok((l, f))
        })
        .collect()
}

/// The subcommand: the table on stdout, or the message for exit code 2 and nothing printed.
pub fn command(a: &EvalArgs) -> Result<(), String> {
    let specs: Vec<&FilterSpec> = if a.filters.is_empty() {
        filters::FILTERS.iter().collect()
    } else {
        a.filters.iter().map(|n| lookup(n)).collect::<Result<_, _>>()?
    };
    let tunable = match (a.params.is_empty(), specs.as_slice()) {
        (true, _) => None,
        (false, [spec]) => {
            let t = crate::params::find(spec.name)
                .ok_or_else(|| format!("filter `{}` has no named parameters (--param)", spec.name))?;
            t.build(&crate::filters::FilterContext::default(), &a.params)?;
            Some(t)
        }
        (false, _) => return Err("--param needs exactly one --filter".into()),
    };
    let logs = read_scored_logs(&a.logs, a.frame, "nothing to evaluate")?;
    let jobs: Vec<(usize, usize)> = (0..specs.len())
        .flat_map(|s| (0..logs.len()).map(move |l| (s, l)))
        .collect();
    let results: Vec<(metrics::Metrics, f64)> = jobs
        .par_iter()
        .map(|&(s, l)| {
            let (log, frame) = &logs[l];
            let r = match tunable {
                Some(t) => {
                    let mut f = t.build(&crate::filters::FilterContext::for_log(log, *frame), &a.params)?;
                    run::try_run_estimator(f.as_mut(), log, *frame, a.no_mag)?
                }
                None => run::try_run_filter(specs[s], log, *frame, a.no_mag)?,
            };
            Ok((metrics::evaluate(log, &r.estimates), r.updates_per_second))
        })
        .collect::<Result<_, String>>()?;
    print!("{}", table(&specs, &logs, &results, a.no_mag));
    Ok(())
}

fn table(specs: &[&FilterSpec], logs: &[(Log, Frame)], results: &[(metrics::Metrics, f64)], no_mag: bool) -> String {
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
    out
}
