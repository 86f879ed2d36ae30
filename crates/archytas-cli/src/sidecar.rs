//! A log's JSON metadata: a sidecar `NAME.json` beside `NAME.csv[.gz]` (keys
//! `reference_frame`, `sample_period_s`, `source`, `license`; others ignored), or a BROAD
//! `trials.json` in the same directory that lists the file (`frames.reference`, `license`,
//! `upstream`, and per trial `file` and `sample_period_s`).
//!
//! Files are read up to [`MAX_JSON_BYTES`]; every error names the file and, where it can, the
//! line and column (of the JSON error, or of the offending key).

use crate::log::{err, log_name, LogError, Meta};
use serde::Deserialize;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The largest metadata file read, bytes (BROAD's `trials.json` is 28 KB).
pub const MAX_JSON_BYTES: u64 = 4 << 20;

/// The shortest and longest sample periods accepted, s (1 MHz to 0.1 Hz).
pub const SAMPLE_PERIOD_RANGE: (f64, f64) = (1e-6, 10.0);

#[derive(Deserialize)]
struct Sidecar {
    reference_frame: Option<String>,
    sample_period_s: Option<f64>,
    source: Option<String>,
    license: Option<String>,
}

#[derive(Deserialize)]
struct Trials {
    frames: Option<Frames>,
    license: Option<String>,
    upstream: Option<String>,
    #[serde(default)]
    trials: Vec<Trial>,
}

#[derive(Deserialize)]
struct Frames {
    reference: Option<String>,
}

#[derive(Deserialize)]
struct Trial {
    file: Option<String>,
    sample_period_s: Option<f64>,
}

/// The two metadata files a log at `path` may have: `NAME.json` and `trials.json` beside it.
pub fn sidecar_paths(path: &Path) -> [PathBuf; 2] {
    let dir = path.parent().unwrap_or(Path::new("."));
    [dir.join(format!("{}.json", log_name(path))), dir.join("trials.json")]
}

/// Checks a frame description (`ned`/`enu`/`nwu`, or a description starting with one, like
/// `"ENU: x east…"`) and a sample period, as in a `# key: value` header line. The message has no
/// position: the caller adds it.
pub fn apply_meta(meta: &mut Meta, key: &str, value: &str) -> Result<(), String> {
    match key {
        "frame" | "reference_frame" => {
            meta.frame = Some(
                parse_frame(value)
                    .ok_or_else(|| format!("unknown frame `{}`", crate::lines::shown(value.as_bytes())))?,
            );
        }
        "sample_period_s" | "sample_period" => {
            let p: f64 = value.trim().parse().map_err(|_| {
                format!(
                    "sample period `{}` is not a number",
                    crate::lines::shown(value.as_bytes())
                )
            })?;
            meta.sample_period = Some(check_period(p)?);
        }
        "source" => meta.source = Some(value.to_string()),
        "license" | "licence" => meta.license = Some(value.to_string()),
        _ => {}
    }
    Ok(())
}

/// `p` if it is a plausible sample period (within [`SAMPLE_PERIOD_RANGE`]).
pub fn check_period(p: f64) -> Result<f64, String> {
    let (lo, hi) = SAMPLE_PERIOD_RANGE;
    if p.is_finite() && (lo..=hi).contains(&p) {
        Ok(p)
    } else {
        Err(format!(
            "sample period {} s is outside [{lo:e}, {hi}] s",
            crate::lines::num(p)
        ))
    }
}

/// A frame from `ned`/`enu`/`nwu`, or from a description starting with one.
pub fn parse_frame(s: &str) -> Option<archytas_math::Frame> {
    let head: String = s
        .trim()
        .chars()
        .take(8)
        .take_while(|c| c.is_ascii_alphabetic())
        .collect();
    archytas_math::Frame::parse(&head)
}

/// The 1-based line of the first occurrence of `needle` in `text` (for errors about a value
/// serde accepted but the log format does not).
fn line_of(text: &str, needle: &str) -> Option<u64> {
    text.find(needle)
        .map(|i| text[..i].bytes().filter(|&b| b == b'\n').count() as u64 + 1)
}

fn json_error(path: &Path, e: serde_json::Error) -> LogError {
    let msg = e.to_string();
    // serde_json appends " at line L column C"; the position is already in the prefix.
    let msg = msg.split(" at line ").next().unwrap_or(&msg);
    err(
        path,
        Some(e.line() as u64),
        Some(e.column()),
        format!("bad JSON metadata: {}", crate::lines::shown(msg.as_bytes())),
    )
}

fn text_of<'a>(path: &Path, bytes: &'a [u8]) -> Result<&'a str, LogError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let before = &bytes[..e.valid_up_to()];
        let line = before.iter().filter(|&&b| b == b'\n').count() as u64 + 1;
        let col = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
        err(path, Some(line), Some(col), "JSON metadata is not valid UTF-8")
    })
}

/// The metadata in a `NAME.json` sidecar's bytes (`path` names it in errors).
pub fn parse_sidecar(bytes: &[u8], path: &Path) -> Result<Meta, LogError> {
    let text = text_of(path, bytes)?;
    let s: Sidecar = serde_json::from_str(text).map_err(|e| json_error(path, e))?;
    let mut meta = Meta::default();
    let at = |key: &str, m: String| err(path, line_of(text, &format!("\"{key}\"")), None, m);
    if let Some(f) = &s.reference_frame {
        apply_meta(&mut meta, "reference_frame", f).map_err(|m| at("reference_frame", m))?;
    }
    if let Some(p) = s.sample_period_s {
        meta.sample_period = Some(check_period(p).map_err(|m| at("sample_period_s", m))?);
    }
    meta.source = s.source;
    meta.license = s.license;
    Ok(meta)
}

/// The metadata a BROAD `trials.json` (its bytes; `path` names it in errors) gives the log file
/// `file` (a bare file name); the default if it does not list it.
pub fn parse_trials(bytes: &[u8], path: &Path, file: &str) -> Result<Meta, LogError> {
    let text = text_of(path, bytes)?;
    let t: Trials = serde_json::from_str(text).map_err(|e| json_error(path, e))?;
    let mut meta = Meta::default();
    let Some(entry) = t.trials.iter().find(|e| e.file.as_deref() == Some(file)) else {
        return Ok(meta);
    };
    if let Some(r) = t.frames.as_ref().and_then(|f| f.reference.as_deref()) {
        meta.frame = parse_frame(r);
    }
    if let Some(p) = entry.sample_period_s {
        meta.sample_period = Some(check_period(p).map_err(|m| {
            let line = line_of(text, &format!("\"{file}\""));
            err(
                path,
                line,
                None,
                format!("trial `{}`: {m}", crate::lines::shown(file.as_bytes())),
            )
        })?);
    }
    meta.source = t.upstream;
    meta.license = t.license;
    Ok(meta)
}

fn read_bounded(path: &Path) -> Result<Vec<u8>, LogError> {
    let f = std::fs::File::open(path).map_err(|e| err(path, None, None, format!("cannot open: {e}")))?;
    let mut bytes = Vec::new();
    f.take(MAX_JSON_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| err(path, None, None, format!("cannot read: {e}")))?;
    if bytes.len() as u64 > MAX_JSON_BYTES {
        return Err(err(
            path,
            None,
            None,
            format!("JSON metadata larger than {MAX_JSON_BYTES} bytes"),
        ));
    }
    Ok(bytes)
}

/// Metadata from `NAME.json` beside the log at `path`, or else from a `trials.json` listing it.
pub fn sidecar_meta(path: &Path) -> Result<Meta, LogError> {
    let [side, trials] = sidecar_paths(path);
    if side.is_file() {
        return parse_sidecar(&read_bounded(&side)?, &side);
    }
    if trials.is_file() {
        let file = path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        return parse_trials(&read_bounded(&trials)?, &trials, &file);
    }
    Ok(Meta::default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use archytas_math::Frame;

    #[test]
    fn sidecar_errors_name_line_and_column() {
        let p = Path::new("x.json");
        let e = parse_sidecar(b"{\n  \"sample_period_s\": \"abc\"\n}", p).unwrap_err();
        assert_eq!((e.line, e.column.is_some()), (Some(2), true), "{e}");
        let e = parse_sidecar(b"{\n\"reference_frame\": \"enu\",\n\"sample_period_s\": 1e300}", p).unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        assert!(e.to_string().starts_with("x.json:3: sample period 1e300 s"), "{e}");
        let e = parse_sidecar(b"{\"sample_period_s\": 1e400}", p).unwrap_err();
        assert_eq!(e.line, Some(1), "{e}");
        let e = parse_sidecar(b"{\n\n\"reference_frame\": \"up\"}", p).unwrap_err();
        assert_eq!(e.to_string(), "x.json:3: unknown frame `up`");
        let e = parse_sidecar(b"{\n\"a\": 1,\n\xff}", p).unwrap_err();
        assert_eq!((e.line, e.column), (Some(3), Some(1)));
        let m = parse_sidecar(
            br#"{"reference_frame": "ENU: x east", "sample_period_s": 0.01, "n": 3}"#,
            p,
        )
        .unwrap();
        assert_eq!((m.frame, m.sample_period), (Some(Frame::Enu), Some(0.01)));
    }

    #[test]
    fn trials_entry_is_found_by_file_name() {
        let p = Path::new("trials.json");
        let text = br#"{"frames": {"reference": "NWU"}, "trials": [{"file": "a.csv", "sample_period_s": 0.5},
            {"file": "b.csv", "sample_period_s": 0}]}"#;
        let m = parse_trials(text, p, "a.csv").unwrap();
        assert_eq!((m.frame, m.sample_period), (Some(Frame::Nwu), Some(0.5)));
        assert_eq!(parse_trials(text, p, "c.csv").unwrap(), Meta::default());
        let e = parse_trials(text, p, "b.csv").unwrap_err();
        assert!(
            e.to_string().starts_with("trials.json:2: trial `b.csv`: sample period"),
            "{e}"
        );
    }
}
