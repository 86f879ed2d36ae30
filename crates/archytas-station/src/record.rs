//! `--record FILE`: what arrives, as CSV in the fixture format (see `archytas-cli`'s `log`
//! module), one flushed row per `!ANG:` line, time-stamped on arrival.
//!
//! Columns `t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,qw,qx,qy,qz,moving`: `t` is
//! the arrival time (s since the station started); gyro, accelerometer and magnetometer are the
//! AN-mode raw counts scaled to SI with the firmware's scale factors ([`GYRO_RAD_PER_COUNT`],
//! [`ACC_MS2_PER_COUNT`], [`MAG_UT_PER_COUNT`]; start-up offsets *not* removed, so
//! `archytas calibrate` sees the sensor), `nan` when the board is not in AN mode; `qw..qz` is
//! the **board's own estimate** (its `!ANG:` angles, body → NED; a `# truth:` comment says so,
//! it is not ground truth); `moving` is 1.

use archytas_math::EulerAngles;
use archytas_protocol::{Ang, Dec2};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Gyro, rad/s per count (L3GD20 at 2000 dps: 70 mdps per count; the firmware's
/// `GYRO_RAD_PER_COUNT`).
pub const GYRO_RAD_PER_COUNT: f64 = 0.07 * std::f64::consts::PI / 180.0;
/// Accelerometer, m/s² per count (LSM303DLHC ±8 g high resolution: 4 mg per count).
pub const ACC_MS2_PER_COUNT: f64 = 0.004 * 9.806_65;
/// Magnetometer, µT per count, x y z (LSM303DLHC at its reset gain ±1.3 gauss: 1100 LSB/gauss
/// x and y, 980 z; 1 gauss = 100 µT).
pub const MAG_UT_PER_COUNT: [f64; 3] = [100.0 / 1100.0, 100.0 / 1100.0, 100.0 / 980.0];

/// A CSV recording being written.
pub struct Recorder {
    path: PathBuf,
    out: csv::Writer<BufWriter<File>>,
    /// The last time written, s.
    last_t: f64,
}

impl Recorder {
    /// Creates `path` (refusing to overwrite an existing file) and writes the header.
    pub fn create(path: &Path, source: &str) -> io::Result<Recorder> {
        let f = File::options().write(true).create_new(true).open(path)?;
        let mut w = BufWriter::new(f);
        writeln!(w, "# frame: ned")?;
        writeln!(w, "# source: archytas station, {source}")?;
        writeln!(
            w,
            "# truth: the board's own !ANG estimate (body -> NED), not ground truth; raw counts scaled to SI, start-up offsets not removed"
        )?;
        let mut out = csv::WriterBuilder::new().from_writer(w);
        out.write_record([
            "t", "gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z", "mag_x", "mag_y", "mag_z", "qw", "qx", "qy",
            "qz", "moving",
        ])?;
        out.flush()?;
        Ok(Recorder {
            path: path.to_path_buf(),
            out,
            last_t: f64::NEG_INFINITY,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends (and flushes) the row of one `!ANG:` line that arrived at `t` s. Lines that arrive
    /// in one burst (a serial buffer read at once) get times at least 10 µs apart (the log reader
    /// needs 1 µs, with margin for the printed decimals), so the recording always reads back.
    pub fn write(&mut self, t: f64, a: &Ang) -> io::Result<()> {
        let t = t.max(self.last_t + 1e-5);
        self.last_t = t;
        let mut v = [f64::NAN; 15];
        v[0] = t;
        if let Some(r) = a.raw {
            for i in 0..3 {
                v[1 + i] = r.counts[i] as f64 * GYRO_RAD_PER_COUNT;
                v[4 + i] = r.counts[3 + i] as f64 * ACC_MS2_PER_COUNT;
                v[7 + i] = r.counts[6 + i] as f64 * MAG_UT_PER_COUNT[i];
            }
        }
        let deg = |d: Dec2| d.value().to_radians();
        let [r, p, y] = a.rpy.map(deg);
        if r.is_finite() && p.is_finite() && y.is_finite() {
            let q = EulerAngles::new(r, p, y).to_quaternion();
            v[10..14].copy_from_slice(&q.to_array());
        }
        v[14] = 1.0;
        let rec: Vec<String> = v
            .iter()
            .enumerate()
            .map(|(i, x)| if i == 14 { "1".into() } else { format!("{x}") })
            .collect();
        self.out.write_record(&rec)?;
        self.out.flush()
    }

    /// Flushes buffered rows to the file.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}
