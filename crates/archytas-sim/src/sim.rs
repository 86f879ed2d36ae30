//! The simulator: a trajectory, the sensors and the environment stepped together.

use crate::body::{RigidBody, State};
use crate::environment::{Disturbance, Gps, GpsFix, GpsParams, TemperatureProfile, Thermometer, Window};
use crate::rng::Rng;
use crate::sensor::{ErrorTerms, SensorModel, Terms};
use crate::trajectory::{kinematic_truth, FlightParams, Guidance, Mode, Segment, Truth};
use archytas_math::{Matrix3, UnitQuaternion, Vector3};

/// One sensor's configuration: its error terms and which are on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorConfig {
    /// Parameters.
    pub terms: ErrorTerms,
    /// Switches.
    pub on: Terms,
}

/// The IMU: gyro (rad/s), accelerometer (m/s²), magnetometer (µT) with its hard and soft iron,
/// and the thermometer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Imu {
    /// Gyro.
    pub gyro: SensorConfig,
    /// Accelerometer.
    pub accel: SensorConfig,
    /// Magnetometer.
    pub mag: SensorConfig,
    /// Hard iron, sensor axes, µT (added after the soft iron).
    pub hard_iron: Vector3<f64>,
    /// Soft iron `S`: the magnetometer sees `S B + h`.
    pub soft_iron: Matrix3<f64>,
    /// Thermometer.
    pub thermometer: Thermometer,
}

/// Everything one run needs (borrowed slices: allocation-free).
#[derive(Clone, Copy, Debug)]
pub struct Config<'a> {
    /// Kinematic or flight.
    pub mode: Mode,
    /// The segments, in order.
    pub segments: &'a [Segment],
    /// Per segment: whether its rows are scored (`moving`); `None`: [`Segment::moving`].
    pub scored: &'a [Option<bool>],
    /// The vehicle.
    pub body: RigidBody,
    /// Flight parameters (speed; heading also in kinematic mode).
    pub flight: FlightParams,
    /// Output (sensor) rate, Hz.
    pub rate_hz: f64,
    /// Dynamics steps per output sample (dynamics rate = `rate_hz · substeps`).
    pub substeps: u32,
    /// The IMU.
    pub imu: Imu,
    /// Earth field, NED, µT.
    pub field_ned: Vector3<f64>,
    /// Scripted magnetic disturbances.
    pub disturbances: &'a [Disturbance],
    /// Sensor temperature.
    pub temperature: TemperatureProfile,
    /// GPS.
    pub gps: GpsParams,
    /// GPS outages.
    pub gps_outages: &'a [Window],
}

/// One output sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The truth at the sample time.
    pub truth: Truth,
    /// Gyro, rad/s, body axes.
    pub gyro: Vector3<f64>,
    /// Accelerometer, m/s².
    pub accel: Vector3<f64>,
    /// Magnetometer, µT.
    pub mag: Vector3<f64>,
    /// The true magnetic field in body axes (earth field plus disturbances), µT.
    pub true_field: Vector3<f64>,
    /// Thermometer, °C.
    pub temp_c: f64,
    /// A GPS fix output at this sample.
    pub gps: Option<GpsFix>,
    /// Whether the row is scored.
    pub moving: bool,
}

/// A run in progress: call [`Simulator::next_sample`] until `None`.
#[derive(Clone, Debug)]
pub struct Simulator<'a> {
    cfg: Config<'a>,
    guidance: Guidance,
    seg: usize,
    seg_start: f64,
    seg_end: f64,
    k: u64,
    state: State,
    kin_q0: UnitQuaternion<f64>,
    kin_p0: Vector3<f64>,
    truth: Truth,
    gyro: SensorModel,
    accel: SensorModel,
    mag: SensorModel,
    gps: Gps,
    rng_temp: Rng,
    dist_origin: [Option<Vector3<f64>>; 8],
    total: f64,
}

impl<'a> Simulator<'a> {
    /// Starts a run with seed `seed`. The configuration is assumed checked (scenario loading
    /// does that); non-finite values give non-finite samples, never a panic.
    pub fn new(cfg: Config<'a>, seed: u64) -> Self {
        let guidance = Guidance {
            body: cfg.body,
            params: cfg.flight,
        };
        let state = guidance.initial_state();
        let total = cfg.segments.iter().map(|s| s.duration(&cfg.flight)).sum();
        let mut sim = Self {
            cfg,
            guidance,
            seg: 0,
            seg_start: 0.0,
            seg_end: cfg.segments.first().map_or(0.0, |s| s.duration(&cfg.flight)),
            k: 0,
            state,
            kin_q0: state.att,
            kin_p0: Vector3::zeros(),
            truth: Truth {
                t: 0.0,
                pos: Vector3::zeros(),
                vel: state.vel_ned(),
                att: state.att,
                omega: Vector3::zeros(),
                specific_force: Vector3::zeros(),
            },
            gyro: SensorModel::new(cfg.imu.gyro.terms, cfg.imu.gyro.on, Rng::new(seed, 1)),
            accel: SensorModel::new(cfg.imu.accel.terms, cfg.imu.accel.on, Rng::new(seed, 2)),
            mag: SensorModel::new(cfg.imu.mag.terms, cfg.imu.mag.on, Rng::new(seed, 3)),
            gps: Gps::new(cfg.gps, Rng::new(seed, 4)),
            rng_temp: Rng::new(seed, 5),
            dist_origin: [None; 8],
            total,
        };
        sim.truth = sim.truth_at(0.0);
        if cfg.mode == Mode::Flight {
            let l = guidance.loads(&state, Vector3::zeros());
            sim.truth.specific_force = guidance.specific_force(&l, state.att);
        }
        sim
    }

    /// Total duration, s.
    pub fn duration(&self) -> f64 {
        self.total
    }
    /// Number of samples the run gives.
    pub fn sample_count(&self) -> u64 {
        (self.total * self.cfg.rate_hz + 1e-6) as u64
    }
    /// The sensor models (for their turn-on draws).
    pub fn sensors(&self) -> [&SensorModel; 3] {
        [&self.gyro, &self.accel, &self.mag]
    }

    fn truth_at(&self, t: f64) -> Truth {
        match self.cfg.mode {
            Mode::Kinematic => {
                let seg = self
                    .cfg
                    .segments
                    .get(self.seg)
                    .copied()
                    .unwrap_or(Segment::Still { duration: 1.0 });
                let mut tr = kinematic_truth(&seg, t - self.seg_start, self.kin_q0, self.kin_p0);
                tr.t = t;
                tr
            }
            Mode::Flight => self.truth,
        }
    }

    fn advance_segment(&mut self, t: f64) {
        while self.seg < self.cfg.segments.len() && t >= self.seg_end - 1e-9 {
            if self.cfg.mode == Mode::Kinematic {
                let end = self.truth_at(self.seg_end);
                self.kin_q0 = end.att;
                self.kin_p0 = end.pos;
            }
            self.seg += 1;
            self.seg_start = self.seg_end;
            if let Some(s) = self.cfg.segments.get(self.seg) {
                self.seg_end += s.duration(&self.cfg.flight);
            }
        }
    }

    fn field_body(&mut self, tr: &Truth) -> Vector3<f64> {
        let mut b = self.cfg.field_ned;
        for (i, d) in self.cfg.disturbances.iter().enumerate() {
            let w = d.window();
            if w.contains(tr.t) {
                let o = match self.dist_origin.get_mut(i) {
                    Some(slot) => *slot.get_or_insert(tr.pos),
                    None => tr.pos,
                };
                b += d.field(tr.t, tr.pos - o);
            }
        }
        tr.att.inverse_rotate(b)
    }

    fn feed(&mut self, tr: &Truth, dt: f64) {
        let b = self.field_body(tr);
        self.gyro.filter(tr.omega, dt);
        self.accel.filter(tr.specific_force, dt);
        let m = self.cfg.imu.soft_iron * b + self.cfg.imu.hard_iron;
        self.mag.filter(m, dt);
    }

    /// The next sample, or `None` at the end.
    pub fn next_sample(&mut self) -> Option<Sample> {
        let rate = self.cfg.rate_hz;
        if self.k >= self.sample_count() {
            return None;
        }
        let t_out = self.k as f64 / rate;
        let n = self.cfg.substeps.max(1);
        let dt = 1.0 / (rate * n as f64);
        if self.k == 0 {
            let tr = self.truth;
            self.feed(&tr, dt);
        } else {
            let t0 = (self.k - 1) as f64 / rate;
            for j in 1..=n {
                let t = t0 + j as f64 * dt;
                let t_prev = t - dt;
                self.advance_segment(t_prev);
                let tr = match self.cfg.mode {
                    Mode::Kinematic => self.truth_at(t),
                    Mode::Flight => {
                        let seg = self
                            .cfg
                            .segments
                            .get(self.seg)
                            .copied()
                            .unwrap_or(Segment::Level { duration: 1.0 });
                        let (s, tr) = self.guidance.step(&seg, &self.state, t, dt);
                        self.state = s;
                        tr
                    }
                };
                self.truth = tr;
                self.feed(&tr, dt);
            }
        }
        self.advance_segment(t_out);
        let mut truth = self.truth;
        truth.t = t_out;
        let temp = self.cfg.temperature.at(t_out);
        let period = 1.0 / rate;
        let f = truth.specific_force;
        let gyro = self.gyro.sample(f, temp, period);
        let accel = self.accel.sample(f, temp, period);
        let mag = self.mag.sample(f, temp, period);
        let true_field = self.field_body(&truth);
        let outage = self.cfg.gps_outages.iter().any(|w| w.contains(t_out));
        let gps = self.gps.step(t_out, truth.pos, truth.vel, outage);
        let seg = self.seg.min(self.cfg.segments.len().saturating_sub(1));
        let moving = match self.cfg.scored.get(seg).copied().flatten() {
            Some(m) => m,
            None => self.cfg.segments.get(seg).is_some_and(|s| s.moving()),
        };
        self.k += 1;
        Some(Sample {
            truth,
            gyro,
            accel,
            mag,
            true_field,
            temp_c: self.cfg.imu.thermometer.read(temp, &mut self.rng_temp),
            gps,
            moving,
        })
    }
}
