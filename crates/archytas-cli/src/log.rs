//! Reading IMU logs in the fixture format.
//!
//! A log is a CSV file, optionally gzip-compressed (`.gz`), with the header
//! `t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,qw,qx,qy,qz,moving` (the one of the
//! BROAD conversion): time in s, angular rate in rad/s, specific force in m/s², magnetic field
//! in µT (all in the sensor frame), the ground-truth quaternion sensor → reference frame, scalar
//! first (`nan` where there is none), and `moving` (0/1: only moving rows are scored).
//!
//! Its metadata (reference frame, sample period, source and licence) comes from, in order:
//! `# key: value` comment lines before the header (`# frame: enu`, `# sample_period_s: 0.0035`,
//! `# source: …`, `# license: …`), a JSON sidecar `NAME.json` beside `NAME.csv[.gz]` with keys
//! `reference_frame`, `sample_period_s`, `source`, `license`, or a BROAD `trials.json` in the
//! same directory that lists the file.

use archytas_math::Frame;
use std::fmt;
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

/// The columns of the fixture format, in order.
pub const COLUMNS: [&str; 15] = [
    "t", "gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z", "mag_x", "mag_y", "mag_z", "qw", "qx", "qy", "qz",
    "moving",
];

/// One sample of a log (sensor frame, SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Time, s.
    pub t: f64,
    /// Angular rate, rad/s.
    pub gyr: [f64; 3],
    /// Specific force, m/s².
    pub acc: [f64; 3],
    /// Magnetic field, µT.
    pub mag: [f64; 3],
    /// Ground truth `[w, x, y, z]`, sensor → reference frame, normalised; `None` where missing.
    pub truth: Option<[f64; 4]>,
    /// Whether the row is in a movement phase (scored).
    pub moving: bool,
}

/// Metadata of a log.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Meta {
    /// Reference frame of the ground truth, if known.
    pub frame: Option<Frame>,
    /// Sample period in s, if given (otherwise dt comes from the `t` column).
    pub sample_period: Option<f64>,
    /// Where the data came from.
    pub source: Option<String>,
    /// Its licence.
    pub license: Option<String>,
}

/// A whole log in memory.
#[derive(Clone, Debug)]
pub struct Log {
    /// The file it was read from.
    pub path: PathBuf,
    /// A short name (the file name without `.csv[.gz]`).
    pub name: String,
    /// Metadata.
    pub meta: Meta,
    /// The samples.
    pub rows: Vec<Row>,
}

impl Log {
    /// The time step before row `i`, s: the sample period when known, else the difference of
    /// the `t` column (for row 0, that of rows 0 and 1).
    pub fn dt(&self, i: usize) -> f64 {
        if let Some(p) = self.meta.sample_period {
            return p;
        }
        match (i, self.rows.len()) {
            (_, 0 | 1) => f64::NAN,
            (0, _) => self.rows[1].t - self.rows[0].t,
            _ => self.rows[i].t - self.rows[i - 1].t,
        }
    }

    /// The reference frame, from `over` if given, else the metadata; an error if neither.
    pub fn frame_or(&self, over: Option<Frame>) -> Result<Frame, LogError> {
        over.or(self.meta.frame).ok_or_else(|| LogError {
            path: self.path.clone(),
            line: None,
            column: None,
            message: "no reference frame: give it in a `# frame:` header line, a NAME.json sidecar \
                      (`reference_frame`), a trials.json beside the file, or with --frame"
                .into(),
        })
    }
}

/// A log that could not be read, with where.
#[derive(Clone, Debug, PartialEq)]
pub struct LogError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line, if the error is at one.
    pub line: Option<u64>,
    /// 1-based column (field index), if the error is at one.
    pub column: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if let Some(c) = self.column {
            write!(f, ":{c}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for LogError {}

fn err(path: &Path, line: Option<u64>, column: Option<usize>, message: impl Into<String>) -> LogError {
    LogError {
        path: path.to_path_buf(),
        line,
        column,
        message: message.into(),
    }
}

/// The short name of a log file: its file name without `.gz` and `.csv`.
pub fn log_name(path: &Path) -> String {
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = name.strip_suffix(".gz").unwrap_or(&name);
    name.strip_suffix(".csv").unwrap_or(name).to_string()
}

/// Whether a path looks like a log file (`.csv` or `.csv.gz`).
pub fn is_log_file(path: &Path) -> bool {
    let n = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    n.ends_with(".csv") || n.ends_with(".csv.gz")
}

fn open(path: &Path) -> Result<Box<dyn BufRead>, LogError> {
    let file = File::open(path).map_err(|e| err(path, None, None, format!("cannot open: {e}")))?;
    let reader: Box<dyn Read> = if path.extension().is_some_and(|e| e == "gz") {
        Box::new(flate2::read::MultiGzDecoder::new(file))
    } else {
        Box::new(file)
    };
    Ok(Box::new(BufReader::with_capacity(1 << 16, reader)))
}

/// Reads a whole log and its metadata.
pub fn read_log(path: &Path) -> Result<Log, LogError> {
    let mut input = open(path)?;
    // Leading `# key: value` comment lines.
    let mut meta = Meta::default();
    let mut line_no: u64 = 0;
    let mut first = String::new();
    loop {
        first.clear();
        let n = input
            .read_line(&mut first)
            .map_err(|e| err(path, Some(line_no + 1), None, format!("read error: {e}")))?;
        if n == 0 {
            return Err(err(path, Some(line_no + 1), None, "empty file: no header line"));
        }
        line_no += 1;
        let Some(c) = first.trim_end().strip_prefix('#') else {
            break;
        };
        if let Some((k, v)) = c.split_once(':') {
            apply_meta(&mut meta, k.trim(), v.trim()).map_err(|m| err(path, Some(line_no), None, m))?;
        }
    }
    let header: Vec<&str> = first.trim_end_matches(['\r', '\n']).split(',').map(str::trim).collect();
    if header != COLUMNS {
        return Err(err(
            path,
            Some(line_no),
            None,
            format!(
                "wrong header: expected `{}`, found `{}`",
                COLUMNS.join(","),
                header.join(",")
            ),
        ));
    }
    let header_line = line_no;

    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(input);
    let mut rows = Vec::new();
    let mut rec = csv::StringRecord::new();
    loop {
        let more = rdr.read_record(&mut rec).map_err(|e| {
            let line = e.position().map(|p| p.line() + header_line);
            err(path, line, None, format!("malformed CSV: {e}"))
        })?;
        if !more {
            break;
        }
        let line = rec.position().map(|p| p.line() + header_line);
        if rec.len() != COLUMNS.len() {
            return Err(err(
                path,
                line,
                None,
                format!("row has {} fields, expected {}", rec.len(), COLUMNS.len()),
            ));
        }
        let mut v = [0.0_f64; 15];
        for (j, field) in rec.iter().enumerate() {
            v[j] = field.trim().parse::<f64>().map_err(|_| {
                err(
                    path,
                    line,
                    Some(j + 1),
                    format!("column `{}`: `{}` is not a number", COLUMNS[j], field),
                )
            })?;
        }
        let moving = match v[14] {
            0.0 => false,
            1.0 => true,
            m => {
                return Err(err(
                    path,
                    line,
                    Some(15),
                    format!("column `moving`: `{m}` is neither 0 nor 1"),
                ))
            }
        };
        let q = [v[10], v[11], v[12], v[13]];
        let n = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        let truth = (n.is_finite() && n > 0.5).then(|| q.map(|c| c / n));
        rows.push(Row {
            t: v[0],
            gyr: [v[1], v[2], v[3]],
            acc: [v[4], v[5], v[6]],
            mag: [v[7], v[8], v[9]],
            truth,
            moving,
        });
    }
    if rows.is_empty() {
        return Err(err(path, Some(header_line + 1), None, "no data rows"));
    }
    let side = sidecar_meta(path)?;
    meta.frame = meta.frame.or(side.frame);
    meta.sample_period = meta.sample_period.or(side.sample_period);
    meta.source = meta.source.or(side.source);
    meta.license = meta.license.or(side.license);
    Ok(Log {
        path: path.to_path_buf(),
        name: log_name(path),
        meta,
        rows,
    })
}

fn apply_meta(meta: &mut Meta, key: &str, value: &str) -> Result<(), String> {
    match key {
        "frame" | "reference_frame" => {
            meta.frame = Some(parse_frame(value).ok_or_else(|| format!("unknown frame `{value}`"))?);
        }
        "sample_period_s" | "sample_period" => {
            let p: f64 = value
                .parse()
                .map_err(|_| format!("sample period `{value}` is not a number"))?;
            if !(p.is_finite() && p > 0.0) {
                return Err(format!("sample period `{value}` must be positive"));
            }
            meta.sample_period = Some(p);
        }
        "source" => meta.source = Some(value.to_string()),
        "license" | "licence" => meta.license = Some(value.to_string()),
        _ => {}
    }
    Ok(())
}

/// A frame from `ned`/`enu`/`nwu`, or from a description starting with one (`"ENU: x east…"`).
fn parse_frame(s: &str) -> Option<Frame> {
    let head: String = s.trim().chars().take_while(|c| c.is_ascii_alphabetic()).collect();
    Frame::parse(&head)
}

/// Metadata from `NAME.json` beside the log, or from a BROAD `trials.json` listing it.
fn sidecar_meta(path: &Path) -> Result<Meta, LogError> {
    let mut meta = Meta::default();
    let dir = path.parent().unwrap_or(Path::new("."));
    let side = dir.join(format!("{}.json", log_name(path)));
    if side.is_file() {
        let v = read_json(&side)?;
        for key in ["reference_frame", "sample_period_s", "source", "license"] {
            if let Some(x) = v.get(key) {
                let s = match x {
                    serde_json::Value::String(s) => s.clone(),
                    other => other.to_string(),
                };
                apply_meta(&mut meta, key, &s).map_err(|m| err(&side, None, None, m))?;
            }
        }
        return Ok(meta);
    }
    let trials = dir.join("trials.json");
    if trials.is_file() {
        let v = read_json(&trials)?;
        let file = path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let entry = v.get("trials").and_then(|t| t.as_array()).and_then(|a| {
            a.iter()
                .find(|t| t.get("file").and_then(|f| f.as_str()) == Some(file.as_str()))
        });
        if let Some(entry) = entry {
            meta.frame = v
                .get("frames")
                .and_then(|f| f.get("reference"))
                .and_then(|r| r.as_str())
                .and_then(parse_frame);
            meta.sample_period = entry
                .get("sample_period_s")
                .and_then(|p| p.as_f64())
                .filter(|p| *p > 0.0);
            meta.source = v.get("upstream").and_then(|s| s.as_str()).map(String::from);
            meta.license = v.get("license").and_then(|s| s.as_str()).map(String::from);
        }
    }
    Ok(meta)
}

fn read_json(path: &Path) -> Result<serde_json::Value, LogError> {
    let text = std::fs::read_to_string(path).map_err(|e| err(path, None, None, format!("cannot read: {e}")))?;
    serde_json::from_str(&text)
        .map_err(|e| err(path, Some(e.line() as u64), Some(e.column()), format!("bad JSON: {e}")))
}

/// Every log named by `inputs` (see [`expand_inputs`]), read in parallel, in input order; the
/// first error stops the whole read.
pub fn read_logs(inputs: &[PathBuf]) -> Result<Vec<Log>, LogError> {
    use rayon::prelude::*;
    expand_inputs(inputs)?.par_iter().map(|p| read_log(p)).collect()
}

/// The log files named by `args`: files as given, directories expanded to their `.csv` and
/// `.csv.gz` files in name order.
pub fn expand_inputs(args: &[PathBuf]) -> Result<Vec<PathBuf>, LogError> {
    let mut out = Vec::new();
    for a in args {
        if a.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(a)
                .map_err(|e| err(a, None, None, format!("cannot list directory: {e}")))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && is_log_file(p))
                .collect();
            files.sort();
            if files.is_empty() {
                return Err(err(a, None, None, "directory holds no .csv or .csv.gz log"));
            }
            out.extend(files);
        } else if a.is_file() {
            out.push(a.clone());
        } else {
            return Err(err(a, None, None, "no such file or directory"));
        }
    }
    Ok(out)
}
