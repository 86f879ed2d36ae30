//! The sources: a serial port, recorded lines (file or stdin), the firmware under simavr, and
//! a log replayed through the host filters. Each runs on its own thread and feeds the [`Hub`].

use crate::hub::Hub;
use archytas_math::{Estimator, EulerAngles, UnitQuaternion, Vector3};
use serde_json::json;
use std::io::{BufRead, Read, Write};
use std::path::PathBuf;
use std::sync::mpsc::Receiver;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How long the serial source waits before reopening a vanished port.
pub const RETRY: Duration = Duration::from_millis(250);

/// Opens `path` at `baud` (exclusive access), with a short read timeout.
pub fn open_port(path: &str, baud: u32) -> serialport::Result<Box<dyn serialport::SerialPort>> {
    serialport::new(path, baud).timeout(Duration::from_millis(5)).open()
}

/// Reads the port until it vanishes, then retries every [`RETRY`] (for ever). Commands from the
/// page are written between reads.
pub fn serial(
    hub: Arc<Hub>,
    path: String,
    baud: u32,
    mut port: Option<Box<dyn serialport::SerialPort>>,
    cmds: Receiver<u8>,
) {
    let mut buf = [0u8; 4096];
    loop {
        let Some(mut p) = port.take().or_else(|| open_port(&path, baud).ok()) else {
            while cmds.try_recv().is_ok() {}
            std::thread::sleep(RETRY);
            continue;
        };
        hub.set_connected(true);
        'open: loop {
            while let Ok(c) = cmds.try_recv() {
                if p.write_all(&[c]).and_then(|_| p.flush()).is_err() {
                    break 'open;
                }
            }
            match p.read(&mut buf) {
                Ok(0) => break 'open,
                Ok(n) => hub.feed(&buf[..n]),
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(_) => break 'open,
            }
        }
        drop(p);
        hub.set_connected(false);
        std::thread::sleep(RETRY);
    }
}

/// Recorded lines from a file (paced at `rate` lines per second; 0: as fast as possible) or
/// from stdin (`None`: as they arrive). Commands are dropped (there is no board).
pub fn lines(hub: Arc<Hub>, file: Option<PathBuf>, rate: f64, cmds: Receiver<u8>) {
    hub.set_lenient();
    hub.set_connected(true);
    match file {
        None => {
            let mut stdin = std::io::stdin().lock();
            let mut buf = [0u8; 4096];
            while let Ok(n) = stdin.read(&mut buf) {
                if n == 0 {
                    break;
                }
                hub.feed(&buf[..n]);
                while cmds.try_recv().is_ok() {}
            }
        }
        Some(path) => {
            let Ok(f) = std::fs::File::open(&path) else {
                hub.set_connected(false);
                return;
            };
            let mut r = std::io::BufReader::new(f);
            let mut line = Vec::new();
            let start = Instant::now();
            let mut n = 0u64;
            loop {
                line.clear();
                match r.read_until(b'\n', &mut line) {
                    Ok(0) | Err(_) => break,
                    Ok(_) => {}
                }
                hub.feed(&line);
                while cmds.try_recv().is_ok() {}
                n += 1;
                if rate > 0.0 {
                    let due = start + Duration::from_secs_f64(n as f64 / rate);
                    if let Some(d) = due.checked_duration_since(Instant::now()) {
                        std::thread::sleep(d);
                    }
                }
            }
        }
    }
    hub.flush();
    hub.set_connected(false);
}

/// Earth field of the simulated site, NED, µT.
const SIM_FIELD_NED: [f64; 3] = [20.0, 0.0, 40.0];

/// Body rates (rad/s) of the simulated board: still for 3 s (start-up calibration), then a
/// slow yaw turn with a gentle roll/pitch rock.
fn sim_rate(t: f64) -> [f64; 3] {
    if t < 3.0 {
        return [0.0; 3];
    }
    let s = t - 3.0;
    let d = std::f64::consts::PI / 180.0;
    [
        20.0 * d * (0.5 * s).cos() * 0.5,
        15.0 * d * (0.31 * s).cos() * 0.31,
        20.0 * d,
    ]
}

/// The real firmware ELF under simavr with the simulated MinIMU-9, run in real time.
pub fn sim(hub: Arc<Hub>, mcu: archytas_firmware_sim::Mcu, cmds: Receiver<u8>) {
    use archytas_firmware_sim::{body_force_field, Sim, F_CPU};
    use archytas_sensors::sim::MinImu9Sim;
    use archytas_sensors::Mounting;
    let mut s = Sim::new(mcu, MinImu9Sim::v2(), None);
    hub.set_connected(true);
    let start = Instant::now();
    let mut q = UnitQuaternion::<f64>::identity();
    let mut sent = 0usize;
    loop {
        while let Ok(c) = cmds.try_recv() {
            s.send(&[c]);
        }
        let target = (start.elapsed().as_secs_f64() * F_CPU as f64) as u64;
        let until = target.min(s.cycle() + F_CPU / 100);
        if until > s.cycle() {
            s.run_until(until, |sh, t| {
                let w = Vector3::from_array(sim_rate(t));
                q = q.integrate(w, 1e-3);
                let (f, m) = body_force_field(&q, Vector3::from_array(SIM_FIELD_NED));
                sh.board.set_board_motion(Mounting::Underside, w.cast(), f, m);
            });
        } else {
            std::thread::sleep(Duration::from_millis(2));
        }
        if s.s.uart_out.len() > sent {
            hub.feed(&s.s.uart_out[sent..]);
            sent = s.s.uart_out.len();
        }
        if sent > 1 << 20 {
            s.s.uart_out.clear();
            sent = 0;
        }
    }
}

/// One row of a replayed log: SI units, body frame; truth body → NED.
#[derive(Clone, Copy, Debug)]
pub struct ReplayRow {
    /// Time, s.
    pub t: f64,
    /// Time step to the previous row, s.
    pub dt: f64,
    /// Angular rate, rad/s.
    pub gyr: [f64; 3],
    /// Specific force, m/s².
    pub acc: [f64; 3],
    /// Magnetic field, µT (`None`: withheld).
    pub mag: Option<[f64; 3]>,
    /// Ground truth body → NED, if any.
    pub truth: Option<UnitQuaternion<f64>>,
}

/// A log to replay and the filters to run over it (built by the CLI from its registry).
pub struct Replay {
    /// Log name.
    pub name: String,
    /// Its rows.
    pub rows: Vec<ReplayRow>,
    /// Filters by name (estimating body → NED).
    pub filters: Vec<(String, Box<dyn Estimator<f64> + Send>)>,
    /// Playback speed (1: real time).
    pub speed: f64,
}

fn rpy_deg(q: &UnitQuaternion<f64>) -> [f64; 3] {
    let e = EulerAngles::from_quaternion(q);
    [e.roll, e.pitch, e.yaw].map(f64::to_degrees)
}

/// Plays the log at `speed`× real time, sending one frame per displayed step (≤ 100 Hz) with
/// each filter's attitude, the truth, and each filter's error angle to the truth (now and
/// RMS so far, degrees).
pub fn replay(hub: Arc<Hub>, mut r: Replay, cmds: Receiver<u8>) {
    hub.set_connected(true);
    let n = r.filters.len();
    let mut sq = vec![0.0f64; n];
    let mut count = vec![0u64; n];
    let start = Instant::now();
    let t0 = r.rows.first().map(|x| x.t).unwrap_or(0.0);
    let mut last_frame = Instant::now() - Duration::from_secs(1);
    for (i, row) in r.rows.iter().enumerate() {
        while cmds.try_recv().is_ok() {}
        let mut errs = vec![None; n];
        for (k, (_, f)) in r.filters.iter_mut().enumerate() {
            f.update(
                Vector3::from_array(row.gyr),
                Vector3::from_array(row.acc),
                row.mag.map(Vector3::from_array),
                row.dt,
            );
            if let Some(tq) = &row.truth {
                let e = f.quaternion().angle_to(tq).to_degrees();
                if e.is_finite() {
                    sq[k] += e * e;
                    count[k] += 1;
                    errs[k] = Some(e);
                }
            }
        }
        let due = start + Duration::from_secs_f64(((row.t - t0) / r.speed).max(0.0));
        let now = Instant::now();
        let last = i + 1 == r.rows.len();
        if (due > now && now.duration_since(last_frame) >= Duration::from_millis(10)) || last {
            last_frame = now;
            hub.counters.lines.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let filters: Vec<_> = r
                .filters
                .iter()
                .enumerate()
                .map(|(k, (name, f))| {
                    json!({
                        "name": name,
                        "rpy": rpy_deg(&f.quaternion()),
                        "err": errs[k],
                        "rms": (count[k] > 0).then(|| (sq[k] / count[k] as f64).sqrt()),
                    })
                })
                .collect();
            hub.send_frame(json!({
                "t": "ang",
                "seq": i,
                "time": row.t - t0,
                "rpy": filters.first().map(|f| f["rpy"].clone()),
                "truth": row.truth.as_ref().map(rpy_deg),
                "filters": filters,
                "log": r.name,
                "st": 0,
            }));
        }
        if let Some(d) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(d);
        }
    }
    hub.set_connected(false);
}
