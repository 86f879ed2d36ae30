//! The application: start-up calibration, the 50 Hz loop with the magnetometer at 10 Hz, the
//! serial commands and the seed's output lines (seed §5).
//!
//! Serial protocol (115 200 baud, lines end with `\r\n`):
//! - `!ANG:roll,pitch,yaw` in degrees with two decimals; then `,AN:` nine raw values (gyro, accel,
//!   magnetometer counts, body axes) and `,DT:` (the loop's measured period, µs) when the AN mode is on, `,DCM:` nine matrix entries when the
//!   DCM mode is on, and `,ST:n` when something went wrong in this loop ([`status`] bits).
//! - Commands, one byte each: `a` toggles AN, `d` toggles DCM, `c` starts the magnetometer
//!   calibration and a second `c` ends it (profile stored in EEPROM), `x` aborts it.
//! - Messages: `!BOOT`, `!MAG:` (profile loaded / default / corrupt), `!CAL:` (start-up
//!   calibration), `!ERR:` (sensor absent, board moved during calibration), `!MAGCAL:`.

use crate::fmt::{write_f32_2, write_i32, Sink};
use crate::imu;
use crate::profile::{MagProfile, ProfileError, Storage};
use archytas_math::{Estimator, Vector3};
use embedded_hal::i2c::I2c;

/// A free-running microsecond clock (wraps at 2³²).
pub trait Clock {
    /// Microseconds since an arbitrary origin.
    fn now_us(&mut self) -> u32;
}

/// The serial port: output through [`Sink`], input one byte at a time.
pub trait Serial: Sink {
    /// A received byte, if any.
    fn read_byte(&mut self) -> Option<u8>;
}

/// Cycle markers for measurement (a GPIOR0 write on the AVR; nothing on the host).
pub trait Probe {
    /// Marks the point `id` (see [`marks`]).
    fn mark(&mut self, id: u8);
}

impl Probe for () {
    fn mark(&mut self, _id: u8) {}
}

/// Marker ids written to GPIOR0.
pub mod marks {
    /// A 50 Hz loop starts.
    pub const LOOP_START: u8 = 1;
    /// Gyro and accelerometer (and magnetometer) read.
    pub const READ_DONE: u8 = 2;
    /// Filter step starts.
    pub const FILTER_START: u8 = 3;
    /// Filter step (update + Euler angles) done.
    pub const FILTER_END: u8 = 4;
    /// Compass heading starts.
    pub const COMPASS_START: u8 = 5;
    /// Compass heading done.
    pub const COMPASS_END: u8 = 6;
    /// Output queued: the loop's busy time ends.
    pub const LOOP_END: u8 = 7;
}

/// Bits of the `,ST:` status field.
pub mod status {
    /// The gyro read failed (sample skipped).
    pub const GYRO_FAIL: u8 = 1;
    /// The accelerometer read failed (sample skipped).
    pub const ACCEL_FAIL: u8 = 2;
    /// The magnetometer read failed (heading not updated).
    pub const MAG_FAIL: u8 = 4;
    /// The filter rejected part of the sample (its `UpdateFlags::any_rejected`).
    pub const REJECTED: u8 = 8;
    /// The serial output overflowed or the loop overran (dt > 2 periods).
    pub const OVERRUN: u8 = 16;
}

/// Build-time settings.
#[derive(Clone, Copy, Debug)]
pub struct Config {
    /// Sign per channel (gyro xyz, accel xyz, mag xyz) mapping chip axes to body FRD axes, with
    /// the accelerometer giving specific force. The seed's `SENSOR_SIGN` {1,1,1,−1,−1,−1,1,1,1}
    /// negates the accelerometer to get gravity; ours keeps specific force, so it is all ones.
    pub sign: [i8; 9],
    /// Largest allowed spread (max − min, counts) of any gyro axis during start-up.
    pub still_gyro_span: i16,
    /// Largest allowed spread of any accelerometer axis during start-up, counts.
    pub still_accel_span: i16,
    /// Largest allowed |x|, |y| accelerometer mean during start-up (level check), counts.
    pub level_tolerance: i16,
    /// Smallest per-axis span accepted from a magnetometer calibration, counts.
    pub mag_min_span: i16,
}

impl Config {
    /// The MinIMU-9 mounted as in the seed (chips on the underside, x forward).
    pub const SEED: Config = Config {
        sign: [1, 1, 1, 1, 1, 1, 1, 1, 1],
        still_gyro_span: 40,
        still_accel_span: 20,
        level_tolerance: 25,
        mag_min_span: 100,
    };
}

/// Loop period, µs (50 Hz, seed §5).
pub const PERIOD_US: u32 = 20_000;
/// Magnetometer every this many loops (10 Hz).
pub const MAG_EVERY: u8 = 5;
/// Start-up samples (seed: 32 readings 20 ms apart).
pub const STARTUP_SAMPLES: i32 = 32;
/// Accelerometer counts per g (LSM303DLHC ±8 g high resolution: 4 mg per 12-bit count).
pub const ACC_COUNTS_PER_G: i16 = 250;
/// Gyro scale: 70 mdps per count (2000 dps full scale) in rad/s.
pub const GYRO_RAD_PER_COUNT: f32 = 0.07 * core::f32::consts::PI / 180.0;
/// Accelerometer scale, m/s² per count.
pub const ACC_MS2_PER_COUNT: f32 = 0.004 * 9.806_65;

const MODE_AN: u8 = 1;
const MODE_DCM: u8 = 2;

/// The board's peripherals as the application sees them.
pub struct Board<I, C, S, E, P> {
    /// The I2C bus with the MinIMU-9.
    pub i2c: I,
    /// The microsecond clock.
    pub clock: C,
    /// The serial port.
    pub serial: S,
    /// Non-volatile storage.
    pub storage: E,
    /// Cycle markers.
    pub probe: P,
}

/// The application state (start-up offsets, magnetometer profile, modes, the filter).
pub struct App<F> {
    /// The attitude filter (an `archytas-dcm` preset in the firmware).
    pub filter: F,
    cfg: Config,
    offset: [i16; 6],
    profile: MagProfile,
    calibrating: Option<MagProfile>,
    raw: [i16; 9],
    last_us: u32,
    dt_us: u32,
    counter: u8,
    modes: u8,
}

impl<F: Estimator<f32>> App<F> {
    /// A new application around `filter`.
    pub fn new(filter: F, cfg: Config) -> Self {
        App {
            filter,
            cfg,
            offset: [0; 6],
            profile: MagProfile::SEED,
            calibrating: None,
            raw: [0; 9],
            last_us: 0,
            dt_us: 0,
            counter: 0,
            modes: 0,
        }
    }

    /// The start-up gyro/accel offsets (counts, body axes).
    pub fn offsets(&self) -> [i16; 6] {
        self.offset
    }

    /// The magnetometer profile in use.
    pub fn profile(&self) -> MagProfile {
        self.profile
    }

    /// Boots: sensor set-up (retried every second until it answers), profile from storage,
    /// then the level-and-still start-up calibration (repeated until the board keeps still).
    #[inline(never)]
    pub fn boot<I: I2c, C: Clock, S: Serial, E: Storage, P: Probe>(&mut self, b: &mut Board<I, C, S, E, P>) {
        b.serial.write_bytes(b"!BOOT:archytas\r\n");
        while let Err(chip) = imu::init(&mut b.i2c) {
            b.serial.write_bytes(match chip {
                imu::Chip::Gyro => b"!ERR:gyro not found\r\n",
                imu::Chip::Accel => b"!ERR:accel not found\r\n",
                imu::Chip::Mag => b"!ERR:mag not found\r\n",
            });
            wait_us(&mut b.clock, 1_000_000);
        }
        match MagProfile::load(&mut b.storage) {
            Ok(p) if p.is_plausible(self.cfg.mag_min_span) => {
                self.profile = p;
                b.serial.write_bytes(b"!MAG:profile loaded\r\n");
            }
            Ok(_) | Err(ProfileError::Corrupt) => b.serial.write_bytes(b"!MAG:corrupt profile ignored\r\n"),
            Err(ProfileError::Empty) => b.serial.write_bytes(b"!MAG:no profile, seed defaults\r\n"),
        }
        while !self.startup_calibration(b) {}
        self.filter.reset();
        while let Some(c) = b.serial.read_byte() {
            self.command(c, b);
        }
        self.last_us = b.clock.now_us();
    }

    /// One attempt at the seed's start-up calibration: 32 readings 20 ms apart, averaged into
    /// the offsets, gravity removed from the z accelerometer (seed §5). Refuses (and says why on
    /// the serial port) when a read fails, the board moves, or it is not level.
    #[inline(never)]
    fn startup_calibration<I: I2c, C: Clock, S: Serial, E: Storage, P: Probe>(
        &mut self,
        b: &mut Board<I, C, S, E, P>,
    ) -> bool {
        b.serial.write_bytes(b"!CAL:keep level and still\r\n");
        let mut sum = [0i32; 6];
        let mut lo = [i16::MAX; 6];
        let mut hi = [i16::MIN; 6];
        for _ in 0..STARTUP_SAMPLES {
            wait_us(&mut b.clock, PERIOD_US);
            if !self.read_gyro_accel(&mut b.i2c) {
                b.serial.write_bytes(b"!ERR:read failed during calibration\r\n");
                return false;
            }
            for i in 0..6 {
                let v = self.raw[i];
                sum[i] += v as i32;
                lo[i] = lo[i].min(v);
                hi[i] = hi[i].max(v);
            }
        }
        let moved = (0..6).any(|i| {
            let span = hi[i] as i32 - lo[i] as i32;
            span > if i < 3 {
                self.cfg.still_gyro_span
            } else {
                self.cfg.still_accel_span
            } as i32
        });
        let mean = sum.map(|s| (s / STARTUP_SAMPLES) as i16);
        let tol = self.cfg.level_tolerance;
        let level = mean[3].abs() <= tol && mean[4].abs() <= tol && (mean[5] + ACC_COUNTS_PER_G).abs() <= 2 * tol;
        if moved || !level {
            b.serial.write_bytes(if moved {
                b"!ERR:board moved during calibration, retrying\r\n"
            } else {
                b"!ERR:board not level, retrying\r\n"
            });
            return false;
        }
        self.offset = mean;
        // Level and still, specific force reads (0, 0, −1 g): keep that part out of the offset.
        self.offset[5] = mean[5] + ACC_COUNTS_PER_G;
        b.serial.write_bytes(b"!CAL:ok");
        write_list(&mut b.serial, b",OFS:", &self.offset);
        b.serial.write_bytes(b"\r\n");
        true
    }

    #[inline(never)]
    fn read_gyro_accel<I: I2c>(&mut self, i2c: &mut I) -> bool {
        let (Ok(g), Ok(a)) = (imu::read_gyro(i2c), imu::read_accel(i2c)) else {
            return false;
        };
        for i in 0..3 {
            self.raw[i] = apply_sign(g[i], self.cfg.sign[i]);
            self.raw[3 + i] = apply_sign(a[i], self.cfg.sign[3 + i]);
        }
        true
    }

    /// Runs the loop when its 20 ms are due (call it continuously). Returns whether a loop ran.
    #[inline(never)]
    pub fn poll<I: I2c, C: Clock, S: Serial, E: Storage, P: Probe>(&mut self, b: &mut Board<I, C, S, E, P>) -> bool {
        let now = b.clock.now_us();
        let elapsed = now.wrapping_sub(self.last_us);
        if elapsed < PERIOD_US {
            return false;
        }
        b.probe.mark(marks::LOOP_START);
        self.last_us = now;
        self.dt_us = elapsed;
        let mut st = if elapsed > 2 * PERIOD_US { status::OVERRUN } else { 0 };
        let dt = elapsed as f32 * 1e-6;
        self.counter += 1;
        let mut mag = None;
        if self.counter >= MAG_EVERY {
            self.counter = 0;
            b.probe.mark(marks::COMPASS_START);
            match imu::read_mag(&mut b.i2c) {
                Ok(m) => {
                    for (i, v) in m.iter().enumerate() {
                        self.raw[6 + i] = apply_sign(*v, self.cfg.sign[6 + i]);
                    }
                    self.update_mag_calibration(&mut b.serial);
                    mag = Some(self.calibrated_mag());
                }
                Err(_) => st |= status::MAG_FAIL,
            }
            b.probe.mark(marks::COMPASS_END);
        }
        let g = imu::read_gyro(&mut b.i2c);
        let a = imu::read_accel(&mut b.i2c);
        b.probe.mark(marks::READ_DONE);
        match (g, a) {
            (Ok(g), Ok(a)) => {
                for i in 0..3 {
                    self.raw[i] = apply_sign(g[i], self.cfg.sign[i]);
                    self.raw[3 + i] = apply_sign(a[i], self.cfg.sign[3 + i]);
                }
                let gyro = self.scaled(0, GYRO_RAD_PER_COUNT);
                let accel = self.scaled(3, ACC_MS2_PER_COUNT);
                b.probe.mark(marks::FILTER_START);
                let flags = self.filter.update(gyro, accel, mag, dt);
                let e = self.filter.euler();
                b.probe.mark(marks::FILTER_END);
                if flags.any_rejected() {
                    st |= status::REJECTED;
                }
                self.print(&mut b.serial, [e.roll, e.pitch, e.yaw], st);
            }
            (g, _) => {
                st |= if g.is_err() {
                    status::GYRO_FAIL
                } else {
                    status::ACCEL_FAIL
                };
                let e = self.filter.euler();
                self.print(&mut b.serial, [e.roll, e.pitch, e.yaw], st);
            }
        }
        b.probe.mark(marks::LOOP_END);
        while let Some(c) = b.serial.read_byte() {
            self.command(c, b);
        }
        true
    }

    fn scaled(&self, base: usize, k: f32) -> Vector3<f32> {
        let r = &self.raw[base..base + 3];
        let o = &self.offset[base..base + 3];
        Vector3::new(
            counts_to_si(r[0], o[0], k),
            counts_to_si(r[1], o[1], k),
            counts_to_si(r[2], o[2], k),
        )
    }

    fn calibrated_mag(&self) -> Vector3<f32> {
        mag_normalized(&[self.raw[6], self.raw[7], self.raw[8]], &self.profile)
    }

    #[inline(never)]
    fn update_mag_calibration<S: Serial>(&mut self, _s: &mut S) {
        if let Some(c) = &mut self.calibrating {
            for i in 0..3 {
                c.min[i] = c.min[i].min(self.raw[6 + i]);
                c.max[i] = c.max[i].max(self.raw[6 + i]);
            }
        }
    }

    #[inline(never)]
    fn command<I: I2c, C: Clock, S: Serial, E: Storage, P: Probe>(&mut self, c: u8, b: &mut Board<I, C, S, E, P>) {
        match c {
            b'a' => self.modes ^= MODE_AN,
            b'd' => self.modes ^= MODE_DCM,
            b'x' => {
                if self.calibrating.take().is_some() {
                    b.serial.write_bytes(b"!MAGCAL:aborted\r\n");
                }
            }
            b'c' => match self.calibrating.take() {
                None => {
                    self.calibrating = Some(MagProfile {
                        min: [i16::MAX; 3],
                        max: [i16::MIN; 3],
                    });
                    b.serial
                        .write_bytes(b"!MAGCAL:start, turn the board in all directions, then send c\r\n");
                }
                Some(p) => {
                    if p.is_plausible(self.cfg.mag_min_span) {
                        p.store(&mut b.storage);
                        self.profile = p;
                        b.serial.write_bytes(b"!MAGCAL:saved");
                        write_list(&mut b.serial, b",MIN:", &p.min);
                        write_list(&mut b.serial, b",MAX:", &p.max);
                        b.serial.write_bytes(b"\r\n");
                    } else {
                        b.serial.write_bytes(b"!MAGCAL:rejected, too little rotation\r\n");
                    }
                }
            },
            _ => {}
        }
    }

    #[inline(never)]
    fn print<S: Sink>(&self, s: &mut S, e: [f32; 3], st: u8) {
        s.write_bytes(b"!ANG:");
        write_deg_list(s, &e);
        if self.modes & MODE_AN != 0 {
            write_list(s, b",AN:", &self.raw);
            s.write_bytes(b",DT:");
            write_i32(s, self.dt_us as i32);
        }
        if self.modes & MODE_DCM != 0 {
            let m = self.filter.dcm().m;
            s.write_bytes(b",DCM:");
            for (i, v) in m.iter().flatten().enumerate() {
                if i > 0 {
                    s.write_bytes(b",");
                }
                write_f32_2(s, *v);
            }
        }
        if st != 0 {
            s.write_bytes(b",ST:");
            write_i32(s, st as i32);
        }
        s.write_bytes(b"\r\n");
    }
}

fn apply_sign(v: i16, s: i8) -> i16 {
    if s < 0 {
        v.saturating_neg()
    } else {
        v
    }
}

fn write_list<S: Sink + ?Sized>(s: &mut S, tag: &[u8], v: &[i16]) {
    s.write_bytes(tag);
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.write_bytes(b",");
        }
        write_i32(s, *x as i32);
    }
}

fn write_deg_list<S: Sink + ?Sized>(s: &mut S, v: &[f32; 3]) {
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.write_bytes(b",");
        }
        write_f32_2(s, x.to_degrees());
    }
}

/// `(raw − offset)·k`: counts to SI as the firmware computes it (gyro: [`GYRO_RAD_PER_COUNT`],
/// accelerometer: [`ACC_MS2_PER_COUNT`]).
pub fn counts_to_si(raw: i16, offset: i16, k: f32) -> f32 {
    (raw as i32 - offset as i32) as f32 * k
}

/// Seed eq. 6.3: each magnetometer axis mapped to [−½, ½] by the profile's min/max.
#[inline(never)]
pub fn mag_normalized(raw: &[i16; 3], p: &MagProfile) -> Vector3<f32> {
    let c = |i: usize| (raw[i] as f32 - p.min[i] as f32) / (p.max[i] as f32 - p.min[i] as f32) - 0.5;
    Vector3::new(c(0), c(1), c(2))
}

/// Busy-waits `us` microseconds on `clock`.
pub fn wait_us<C: Clock>(clock: &mut C, us: u32) {
    let t0 = clock.now_us();
    while clock.now_us().wrapping_sub(t0) < us {}
}
