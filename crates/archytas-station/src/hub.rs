//! The hub between a source and the web clients: parses what arrives, counts lines and errors,
//! records, and broadcasts JSON frames.

use crate::record::Recorder;
use archytas_protocol::{parse, Ang, Cal, Dec2, Fault, Line, MagCal, MagProfile, ParseError, Splitter, MAX_LINE};
use serde_json::{json, Value};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Instant;
use tokio::sync::broadcast;

/// Counters shown on the page (line rate, parse errors).
#[derive(Debug, Default)]
pub struct Counters {
    /// Lines parsed.
    pub lines: AtomicU64,
    /// Lines counted and skipped (any [`ParseError`]).
    pub errors: AtomicU64,
    /// Bytes received.
    pub bytes: AtomicU64,
}

/// Shared state of a running station.
pub struct Hub {
    /// JSON frames to every client (newest wins: a slow client skips).
    pub frames: broadcast::Sender<Arc<str>>,
    /// Counters.
    pub counters: Counters,
    /// Whether the source is connected (the serial port is open, the file not finished…).
    pub connected: AtomicBool,
    /// What the source is (`/dev/ttyUSB0 @ 115200`, `simavr atmega328p`, a log name).
    pub source: String,
    /// Kind of source: `serial`, `file`, `sim`, `replay`.
    pub kind: &'static str,
    /// Commands from the page to the board (bytes, validated).
    pub commands: Mutex<mpsc::Sender<u8>>,
    start: Instant,
    inner: Mutex<Inner>,
}

struct Inner {
    splitter: Splitter<MAX_LINE>,
    recorder: Option<Recorder>,
    last_error: Option<String>,
    latest: Option<Arc<str>>,
    messages: Vec<Arc<str>>,
}

impl Hub {
    /// A hub for a source described by `kind` / `source`; returns it and the command receiver.
    pub fn new(kind: &'static str, source: String, recorder: Option<Recorder>) -> (Arc<Hub>, mpsc::Receiver<u8>) {
        let (tx, rx) = mpsc::channel();
        let (frames, _) = broadcast::channel(4096);
        let hub = Hub {
            frames,
            counters: Counters::default(),
            connected: AtomicBool::new(false),
            source,
            kind,
            commands: Mutex::new(tx),
            start: Instant::now(),
            inner: Mutex::new(Inner {
                splitter: Splitter::new(),
                recorder,
                last_error: None,
                latest: None,
                messages: Vec::new(),
            }),
        };
        (Arc::new(hub), rx)
    }

    /// Seconds since the station started.
    pub fn now(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Lenient line ends (`\n` alone) for recorded files.
    pub fn set_lenient(&self) {
        self.inner.lock().unwrap().splitter.strict_cr = false;
    }

    /// Feeds bytes as they arrive from the board.
    pub fn feed(&self, bytes: &[u8]) {
        let t = self.now();
        self.counters.bytes.fetch_add(bytes.len() as u64, Ordering::Relaxed);
        let mut g = self.inner.lock().unwrap();
        let inner = &mut *g;
        let mut out: Vec<Result<Line, ParseError>> = Vec::new();
        inner.splitter.push(bytes, |p| out.push(p.and_then(parse)));
        for r in out {
            match r {
                Ok(line) => {
                    let seq = self.counters.lines.fetch_add(1, Ordering::Relaxed) + 1;
                    if let (Line::Ang(a), Some(rec)) = (&line, inner.recorder.as_mut()) {
                        if let Err(e) = rec.write(t, a) {
                            inner.last_error = Some(format!("recording: {e}"));
                        }
                    }
                    let frame: Arc<str> = line_json(&line, seq, t).to_string().into();
                    if matches!(line, Line::Ang(_)) {
                        inner.latest = Some(frame.clone());
                    } else {
                        inner.messages.push(frame.clone());
                        if inner.messages.len() > 50 {
                            inner.messages.remove(0);
                        }
                    }
                    let _ = self.frames.send(frame);
                }
                Err(e) => {
                    self.counters.errors.fetch_add(1, Ordering::Relaxed);
                    inner.last_error = Some(e.to_string());
                }
            }
        }
    }

    /// Sends an already-built frame (replay).
    pub fn send_frame(&self, v: Value) {
        let frame: Arc<str> = v.to_string().into();
        self.inner.lock().unwrap().latest = Some(frame.clone());
        let _ = self.frames.send(frame);
    }

    /// Marks the source connected or not; on a disconnect the unfinished line is dropped and
    /// counted, and the recording flushed.
    pub fn set_connected(&self, c: bool) {
        let was = self.connected.swap(c, Ordering::SeqCst);
        if was != c {
            let mut g = self.inner.lock().unwrap();
            if !c {
                if g.splitter.reset() {
                    self.counters.errors.fetch_add(1, Ordering::Relaxed);
                    g.last_error = Some("line cut by the disconnect".into());
                }
                if let Some(r) = g.recorder.as_mut() {
                    let _ = r.flush();
                }
            }
            drop(g);
            let _ = self.frames.send(self.stats().to_string().into());
        }
    }

    /// Flushes the recording.
    pub fn flush(&self) {
        if let Some(r) = self.inner.lock().unwrap().recorder.as_mut() {
            let _ = r.flush();
        }
    }

    /// The status frame.
    pub fn stats(&self) -> Value {
        let g = self.inner.lock().unwrap();
        json!({
            "t": "stats",
            "kind": self.kind,
            "source": self.source,
            "connected": self.connected.load(Ordering::SeqCst),
            "lines": self.counters.lines.load(Ordering::Relaxed),
            "errors": self.counters.errors.load(Ordering::Relaxed),
            "bytes": self.counters.bytes.load(Ordering::Relaxed),
            "last_error": g.last_error,
            "recording": g.recorder.as_ref().map(|r| r.path().display().to_string()),
            "time": self.now(),
        })
    }

    /// What a newly connected page needs: the stats, recent messages, the newest sample.
    pub fn snapshot(&self) -> Vec<Arc<str>> {
        let mut v: Vec<Arc<str>> = vec![self.stats().to_string().into()];
        let g = self.inner.lock().unwrap();
        v.extend(g.messages.iter().cloned());
        v.extend(g.latest.iter().cloned());
        v
    }
}

fn dec(d: Dec2) -> Value {
    match d {
        Dec2::Hundredths(h) => json!(h as f64 / 100.0),
        _ => Value::Null,
    }
}

/// The JSON frame of a parsed line (angles in degrees, `null` for `nan`/`ovf`).
pub fn line_json(line: &Line, seq: u64, t: f64) -> Value {
    match line {
        Line::Ang(a) => ang_json(a, seq, t),
        other => {
            let (kind, detail) = match other {
                Line::Boot => ("boot", json!(null)),
                Line::Mag(p) => (
                    "mag",
                    json!(match p {
                        MagProfile::Loaded => "loaded",
                        MagProfile::None => "none",
                        MagProfile::Corrupt => "corrupt",
                    }),
                ),
                Line::Cal(Cal::Start) => ("cal", json!("start")),
                Line::Cal(Cal::Ok(o)) => ("cal", json!({ "ok": o })),
                Line::Err(f) => (
                    "err",
                    json!(match f {
                        Fault::NoAnswer(a) => format!("no answer from I2C address {a}"),
                        Fault::ReadFailed => "read failed during calibration".into(),
                        Fault::Moved => "board moved during calibration".into(),
                        Fault::NotLevel => "board not level".into(),
                    }),
                ),
                Line::MagCal(MagCal::Start) => ("magcal", json!("start")),
                Line::MagCal(MagCal::Aborted) => ("magcal", json!("aborted")),
                Line::MagCal(MagCal::Rejected) => ("magcal", json!("rejected")),
                Line::MagCal(MagCal::Saved { min, max }) => ("magcal", json!({ "saved": { "min": min, "max": max } })),
                Line::Ang(_) => unreachable!(),
            };
            let mut b = archytas_protocol::LineBuf::<{ MAX_LINE }>::default();
            archytas_protocol::write_line(&mut b, other);
            let text = String::from_utf8_lossy(archytas_protocol::text::body(b.as_bytes())).into_owned();
            json!({ "t": "msg", "seq": seq, "time": t, "kind": kind, "detail": detail, "text": text })
        }
    }
}

fn ang_json(a: &Ang, seq: u64, t: f64) -> Value {
    json!({
        "t": "ang",
        "seq": seq,
        "time": t,
        "rpy": a.rpy.map(dec),
        "raw": a.raw.map(|r| r.counts),
        "dt": a.raw.map(|r| r.dt_us),
        "dcm": a.dcm.map(|m| m.map(dec)),
        "st": a.status.map(|s| s.0).unwrap_or(0),
    })
}
