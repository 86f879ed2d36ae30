//! Scenario files (feature `std`): a vehicle, a sensor preset with overrides, a trajectory of
//! segments, the environment and the GPS, in TOML or JSON. Every table refuses unknown keys;
//! every value is checked, and an error names the file and the field.
//!
//! ```toml
//! name = "level flight with 45° banked turns"
//! mode = "flight"            # or "kinematic"
//! rate_hz = 100              # sensor output rate
//! dynamics_hz = 1000         # RK4 rate, ≥ 1000, a multiple of rate_hz (default 1000)
//! [vehicle]
//! mass_kg = 1.5
//! inertia_kgm2 = [0.08, 0.12, 0.18, 0.0, 0.004, 0.0]   # Ix, Iy, Iz, Ixy, Ixz, Iyz
//! [sensors]
//! preset = "table1"          # table1, l3gd20_lsm303dlhc, broad_like, ideal
//! disable = ["quantisation"] # term names of archytas_sim::sensor::Terms
//! gyro = { noise_density = 1e-4 }   # overrides of the preset's ErrorTerms
//! [[segment]]
//! kind = "turn"
//! duration = 60
//! bank_deg = 45
//! ```

use crate::body::RigidBody;
use crate::environment::{Disturbance, GpsParams, TemperatureProfile, Thermometer, Window, GPS_QUEUE};
use crate::presets::{preset, PRESETS};
use crate::sensor::{ErrorTerms, Terms};
use crate::sim::{Config, Imu, SensorConfig};
use crate::trajectory::{FlightParams, Mode, Segment, SegmentError};
use archytas_math::{Matrix3, Vector3};
use std::fmt;
use std::path::{Path, PathBuf};
use std::string::{String, ToString};
use std::vec::Vec;
use std::{format, vec};

/// A scenario that could not be loaded: the file, where (line:column from the parser, or the
/// field path) and what.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The file.
    pub path: PathBuf,
    /// `line:column` of a syntax/type error, if known.
    pub position: Option<(usize, usize)>,
    /// The field, e.g. `segment[2].bank_deg`, if known.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some((l, c)) = self.position {
            write!(f, ":{l}:{c}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": {field}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ScenarioError {}

/// The vehicle table.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// kg.
    pub mass_kg: f64,
    /// `[Ix, Iy, Iz, Ixy, Ixz, Iyz]`, kg·m² (tensor `[[Ix, −Ixy, −Ixz], …]`, seed ch. 2).
    pub inertia_kgm2: [f64; 6],
}

/// The sensors table.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// One of [`PRESETS`].
    pub preset: String,
    /// Terms to switch off on all three sensors.
    #[serde(default)]
    pub disable: Vec<String>,
    /// Overrides of the gyro's [`ErrorTerms`] (rad/s).
    #[serde(default)]
    pub gyro: Option<serde_json::Map<String, serde_json::Value>>,
    /// Overrides of the accelerometer's (m/s²).
    #[serde(default)]
    pub accel: Option<serde_json::Map<String, serde_json::Value>>,
    /// Overrides of the magnetometer's (µT).
    #[serde(default)]
    pub mag: Option<serde_json::Map<String, serde_json::Value>>,
    /// Hard iron, µT, sensor axes.
    #[serde(default)]
    pub hard_iron_ut: [f64; 3],
    /// Soft iron rows (identity if absent).
    #[serde(default)]
    pub soft_iron: Option<[[f64; 3]; 3]>,
    /// Thermometer.
    #[serde(default)]
    pub thermometer: Thermometer,
}

/// The WMM at a place and date.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wmm {
    /// WGS 84 latitude, degrees.
    pub latitude_deg: f64,
    /// WGS 84 longitude, degrees.
    pub longitude_deg: f64,
    /// Height above the ellipsoid, m.
    #[serde(default)]
    pub height_m: f64,
    /// Year.
    pub year: i32,
    /// Day of the year, 1-based.
    #[serde(default = "one")]
    pub day_of_year: u16,
}

fn one() -> u16 {
    1
}

/// The magnetic field: a constant NED vector or the WMM (exactly one).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Field {
    /// NED, µT.
    #[serde(default)]
    pub ned_ut: Option<[f64; 3]>,
    /// The WMM.
    #[serde(default)]
    pub wmm: Option<Wmm>,
}

/// A scenario file as written.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// A short title.
    pub name: String,
    /// What it shows.
    #[serde(default)]
    pub description: String,
    /// Kinematic or flight.
    pub mode: Mode,
    /// Sensor output rate, Hz.
    pub rate_hz: f64,
    /// RK4 rate, Hz (default 1000; ≥ 1000 and a whole multiple of `rate_hz`).
    #[serde(default = "default_dynamics")]
    pub dynamics_hz: f64,
    /// Default seed (`--seed` overrides).
    #[serde(default)]
    pub seed: u64,
    /// Score `still` segments too (`moving = 1`; e.g. a bench drift test).
    #[serde(default)]
    pub score_still: bool,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// Guidance parameters.
    #[serde(default)]
    pub flight: FlightParams,
    /// The IMU.
    pub sensors: Sensors,
    /// The earth field (default: constant 20 µT north, 45 µT down).
    #[serde(default)]
    pub field: Field,
    /// Scripted magnetic disturbances (at most 8).
    #[serde(default)]
    pub disturbance: Vec<Disturbance>,
    /// Sensor temperature.
    #[serde(default)]
    pub temperature: TemperatureProfile,
    /// GPS receiver.
    #[serde(default)]
    pub gps: GpsParams,
    /// GPS outages.
    #[serde(default)]
    pub gps_outage: Vec<Window>,
    /// The trajectory.
    pub segment: Vec<Segment>,
}

fn default_dynamics() -> f64 {
    1000.0
}

/// A checked scenario, ready to run ([`Scenario::config`]).
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Where it was read from.
    pub path: PathBuf,
    /// The file's content.
    pub file: ScenarioFile,
    /// The IMU after preset, overrides and switches.
    pub imu: Imu,
    /// The vehicle.
    pub body: RigidBody,
    /// The earth field used, NED, µT (the WMM's value when asked for).
    pub field_ned: Vector3<f64>,
    scored: Vec<Option<bool>>,
}

/// Most scripted disturbances.
pub const MAX_DISTURBANCES: usize = 8;
/// Most samples in one run (10⁸: 27 h at 1 kHz).
pub const MAX_SAMPLES: f64 = 1e8;

impl Scenario {
    /// Reads and checks a `.toml` or `.json` scenario.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| err(path, None, format!("cannot read: {e}")))?;
        Self::parse(path, &text)
    }

    /// Parses and checks scenario text; `path` names it in errors and picks the syntax (`.json`
    /// is JSON, anything else TOML).
    pub fn parse(path: &Path, text: &str) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = if path.extension().is_some_and(|e| e == "json") {
            serde_json::from_str(text).map_err(|e| ScenarioError {
                path: path.to_path_buf(),
                position: Some((e.line(), e.column())),
                field: None,
                message: e.to_string(),
            })?
        } else {
            toml::from_str(text).map_err(|e| {
                let position = e.span().map(|s| line_col(text, s.start));
                ScenarioError {
                    path: path.to_path_buf(),
                    position,
                    field: None,
                    message: e.message().trim().to_string(),
                }
            })?
        };
        Self::check(path, file)
    }

    /// Checks a parsed file.
    pub fn check(path: &Path, file: ScenarioFile) -> Result<Self, ScenarioError> {
        let e = |field: &str, m: &str| err(path, Some(field), m.to_string());
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !(pos(file.rate_hz) && file.rate_hz <= 10_000.0) {
            return Err(e("rate_hz", "must be a positive number of Hz, at most 10000"));
        }
        let ratio = file.dynamics_hz / file.rate_hz;
        if !(file.dynamics_hz.is_finite() && file.dynamics_hz >= 1000.0 && file.dynamics_hz <= 100_000.0) {
            return Err(e("dynamics_hz", "must be between 1000 and 100000 Hz"));
        }
        if (ratio - ratio.round()).abs() > 1e-9 * ratio || ratio.round() < 1.0 {
            return Err(e("dynamics_hz", "must be a whole multiple of rate_hz"));
        }
        let body = RigidBody::new(file.vehicle.mass_kg, file.vehicle.inertia_kgm2).map_err(|b| match b {
            crate::body::BodyError::Mass => e("vehicle.mass_kg", "must be a positive mass"),
            crate::body::BodyError::Inertia => e(
                "vehicle.inertia_kgm2",
                "the inertia tensor [[Ix, -Ixy, -Ixz], [-Ixy, Iy, -Iyz], [-Ixz, -Iyz, Iz]] must be finite and positive definite",
            ),
        })?;
        let fp = file.flight;
        for (name, v) in [
            ("flight.speed_mps", fp.speed_mps),
            ("flight.roll_rate_dps", fp.roll_rate_dps),
            ("flight.pitch_rate_dps", fp.pitch_rate_dps),
        ] {
            if !(pos(v) && v < 1e4) {
                return Err(e(name, "must be positive"));
            }
        }
        if !(fp.max_load.is_finite() && fp.max_load > 1.0) {
            return Err(e("flight.max_load", "must be above 1 g"));
        }
        if !fp.heading_deg.is_finite() {
            return Err(e("flight.heading_deg", "must be finite"));
        }
        let imu = build_imu(path, &file.sensors)?;
        let field_ned = field(path, &file.field)?;
        if file.segment.is_empty() {
            return Err(e("segment", "a scenario needs at least one [[segment]]"));
        }
        let mut total = 0.0;
        for (i, s) in file.segment.iter().enumerate() {
            s.check(file.mode, &fp).map_err(|x| {
                let mode = match file.mode {
                    Mode::Flight => "flight",
                    Mode::Kinematic => "kinematic",
                };
                let (f, m) = match x {
                    SegmentError::WrongMode => (
                        "kind".to_string(),
                        format!("this segment cannot be flown in {mode} mode"),
                    ),
                    SegmentError::BadValue(f) => (f.to_string(), "must be finite and positive".to_string()),
                    SegmentError::LoadFactor => (
                        "kind".to_string(),
                        format!(
                            "cannot be flown: the load factor would exceed flight.max_load = {} g",
                            fp.max_load
                        ),
                    ),
                    SegmentError::TooSteep(f) => (f.to_string(), "too steep to be flown".to_string()),
                };
                err(path, Some(&format!("segment[{i}].{f}")), m)
            })?;
            total += s.duration(&fp);
        }
        if total * file.rate_hz > MAX_SAMPLES {
            return Err(e("segment", "the run is longer than 1e8 samples"));
        }
        if file.disturbance.len() > MAX_DISTURBANCES {
            return Err(e("disturbance", "at most 8 disturbances"));
        }
        for (i, d) in file.disturbance.iter().enumerate() {
            let w = d.window();
            window(path, &format!("disturbance[{i}].window"), &w)?;
            match *d {
                Disturbance::MagnetPass {
                    closest_m, moment_am2, ..
                } => {
                    if !pos(closest_m) {
                        return Err(err(
                            path,
                            Some(&format!("disturbance[{i}].closest_m")),
                            "must be positive".into(),
                        ));
                    }
                    if !moment_am2.iter().all(|v| v.is_finite()) {
                        return Err(err(
                            path,
                            Some(&format!("disturbance[{i}].moment_am2")),
                            "must be finite".into(),
                        ));
                    }
                }
                Disturbance::Offset { offset_ut, .. } => {
                    if !offset_ut.iter().all(|v| v.is_finite()) {
                        return Err(err(
                            path,
                            Some(&format!("disturbance[{i}].offset_ut")),
                            "must be finite".into(),
                        ));
                    }
                }
            }
        }
        for (i, w) in file.gps_outage.iter().enumerate() {
            window(path, &format!("gps_outage[{i}]"), w)?;
        }
        let t = file.temperature;
        let finite = [t.start_c, t.final_c, t.ramp_c_per_s].iter().all(|v| v.is_finite());
        if !(finite && t.tau_s >= 0.0 && t.tau_s.is_finite()) {
            return Err(e("temperature", "values must be finite, tau_s ≥ 0"));
        }
        let g = file.gps;
        if g.enabled {
            if !(pos(g.rate_hz) && g.rate_hz <= file.rate_hz) {
                return Err(e("gps.rate_hz", "must be positive and at most rate_hz"));
            }
            for (n, v) in [
                ("gps.pos_sigma_m", g.pos_sigma_m),
                ("gps.alt_sigma_m", g.alt_sigma_m),
                ("gps.vel_sigma_mps", g.vel_sigma_mps),
                ("gps.latency_s", g.latency_s),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(e(n, "must be finite and ≥ 0"));
                }
            }
            if g.latency_s * g.rate_hz >= (GPS_QUEUE - 1) as f64 {
                return Err(e("gps.latency_s", "must be below 15 fix periods"));
            }
        }
        let th = imu.thermometer;
        if ![th.noise_c, th.lsb_c].iter().all(|v| v.is_finite() && *v >= 0.0) || !th.offset_c.is_finite() {
            return Err(e("sensors.thermometer", "values must be finite, noise and lsb ≥ 0"));
        }
        let scored = file
            .segment
            .iter()
            .map(|s| (file.score_still && matches!(s, Segment::Still { .. })).then_some(true))
            .collect();
        Ok(Self {
            path: path.to_path_buf(),
            file,
            imu,
            body,
            field_ned,
            scored,
        })
    }

    /// The simulator configuration.
    pub fn config(&self) -> Config<'_> {
        let f = &self.file;
        Config {
            mode: f.mode,
            segments: &f.segment,
            scored: &self.scored,
            body: self.body,
            flight: f.flight,
            rate_hz: f.rate_hz,
            substeps: (f.dynamics_hz / f.rate_hz).round() as u32,
            imu: self.imu,
            field_ned: self.field_ned,
            disturbances: &f.disturbance,
            temperature: f.temperature,
            gps: f.gps,
            gps_outages: &f.gps_outage,
        }
    }
}

fn err(path: &Path, field: Option<&str>, message: String) -> ScenarioError {
    ScenarioError {
        path: path.to_path_buf(),
        position: None,
        field: field.map(String::from),
        message,
    }
}

fn line_col(text: &str, byte: usize) -> (usize, usize) {
    let before = &text[..byte.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn window(path: &Path, field: &str, w: &Window) -> Result<(), ScenarioError> {
    if !(w.start_s.is_finite() && w.start_s >= 0.0 && w.duration_s.is_finite() && w.duration_s > 0.0) {
        return Err(err(
            path,
            Some(field),
            "start_s must be ≥ 0 and duration_s positive".into(),
        ));
    }
    Ok(())
}

fn build_imu(path: &Path, s: &Sensors) -> Result<Imu, ScenarioError> {
    let mut imu = preset(&s.preset).ok_or_else(|| {
        err(
            path,
            Some("sensors.preset"),
            format!("unknown preset `{}` (known: {})", s.preset, PRESETS.join(", ")),
        )
    })?;
    let mut off = Terms::empty();
    for (i, name) in s.disable.iter().enumerate() {
        off |= Terms::from_term_name(name).ok_or_else(|| {
            err(
                path,
                Some(&format!("sensors.disable[{i}]")),
                format!("unknown error term `{name}`"),
            )
        })?;
    }
    for (name, cfg, over) in [
        ("gyro", &mut imu.gyro, &s.gyro),
        ("accel", &mut imu.accel, &s.accel),
        ("mag", &mut imu.mag, &s.mag),
    ] {
        if let Some(over) = over {
            let mut v = serde_json::to_value(cfg.terms).map_err(|e| err(path, Some(name), e.to_string()))?;
            if let Some(obj) = v.as_object_mut() {
                for (k, x) in over {
                    obj.insert(k.clone(), x.clone());
                }
            }
            cfg.terms =
                serde_json::from_value(v).map_err(|e| err(path, Some(&format!("sensors.{name}")), e.to_string()))?;
        }
        check_terms(path, name, &cfg.terms)?;
        *cfg = SensorConfig {
            terms: cfg.terms,
            on: cfg.on - off,
        };
    }
    imu.hard_iron = Vector3::from(s.hard_iron_ut);
    if !imu.hard_iron.is_finite() {
        return Err(err(path, Some("sensors.hard_iron_ut"), "must be finite".into()));
    }
    if let Some(m) = s.soft_iron {
        let m = Matrix3::from_rows_array(m);
        if !m.is_finite() || !(m.determinant() > 1e-6) {
            return Err(err(
                path,
                Some("sensors.soft_iron"),
                "must be finite with a positive determinant".into(),
            ));
        }
        imu.soft_iron = m;
    }
    imu.thermometer = s.thermometer;
    Ok(imu)
}

fn check_terms(path: &Path, sensor: &str, t: &ErrorTerms) -> Result<(), ScenarioError> {
    let f = |field: &str, m: &str| err(path, Some(&format!("sensors.{sensor}.{field}")), m.to_string());
    let nonneg = [
        ("bias_sigma", t.bias_sigma),
        ("bias_instability", t.bias_instability),
        ("correlation_time_s", t.correlation_time_s),
        ("random_walk", t.random_walk),
        ("noise_density", t.noise_density),
        ("scale_sigma", t.scale_sigma),
        ("misalignment_sigma", t.misalignment_sigma),
        ("range", t.range),
        ("lsb", t.lsb),
        ("bandwidth_hz", t.bandwidth_hz),
    ];
    for (name, v) in nonneg {
        if !(v.is_finite() && v >= 0.0) {
            return Err(f(name, "must be finite and ≥ 0"));
        }
    }
    if t.bias_instability > 0.0 && !(t.correlation_time_s > 0.0) {
        return Err(f("correlation_time_s", "must be positive when bias_instability is set"));
    }
    let arrays: [(&str, &[f64]); 5] = [
        ("bias", &t.bias),
        ("scale", &t.scale),
        ("misalignment", &t.misalignment),
        ("bias_temp", &t.bias_temp),
        ("scale_temp", &t.scale_temp),
    ];
    for (name, a) in arrays {
        if !a.iter().all(|v| v.is_finite()) {
            return Err(f(name, "must be finite"));
        }
    }
    if ![t.g_sensitivity, t.g2_sensitivity, t.temp_ref_c]
        .iter()
        .all(|v| v.is_finite())
    {
        return Err(f("g_sensitivity", "g sensitivities and temp_ref_c must be finite"));
    }
    if t.scale.iter().any(|s| *s <= -0.5) {
        return Err(f("scale", "a scale error of −50 % or more is not a sensor"));
    }
    Ok(())
}

fn field(path: &Path, f: &Field) -> Result<Vector3<f64>, ScenarioError> {
    match (&f.ned_ut, &f.wmm) {
        (Some(_), Some(_)) => Err(err(path, Some("field"), "give either ned_ut or wmm, not both".into())),
        (Some(v), None) => {
            let v = Vector3::from(*v);
            if !v.is_finite() || v.norm() > 1e4 {
                return Err(err(path, Some("field.ned_ut"), "must be finite (µT)".into()));
            }
            Ok(v)
        }
        (None, Some(w)) => wmm(w).map_err(|m| err(path, Some("field.wmm"), m)),
        (None, None) => Ok(Vector3::new(20.0, 0.0, 45.0)),
    }
}

/// The WMM field (NED, µT) at a place and date.
pub fn wmm(w: &Wmm) -> Result<Vector3<f64>, String> {
    use world_magnetic_model::time::Date;
    use world_magnetic_model::uom::si::angle::degree;
    use world_magnetic_model::uom::si::f32::{Angle, Length};
    use world_magnetic_model::uom::si::length::meter;
    use world_magnetic_model::uom::si::magnetic_flux_density::microtesla;
    if !(w.latitude_deg.abs() <= 90.0 && w.longitude_deg.abs() <= 180.0 && w.height_m.is_finite()) {
        return Err("latitude, longitude or height out of range".into());
    }
    let date = Date::from_ordinal_date(w.year, w.day_of_year).map_err(|e| format!("bad date: {e}"))?;
    let g = world_magnetic_model::GeomagneticField::new(
        Length::new::<meter>(w.height_m as f32),
        Angle::new::<degree>(w.latitude_deg as f32),
        Angle::new::<degree>(w.longitude_deg as f32),
        date,
    )
    .map_err(|e| format!("the WMM refused: {e}"))?;
    Ok(Vector3::new(
        g.x().get::<microtesla>() as f64,
        g.y().get::<microtesla>() as f64,
        g.z().get::<microtesla>() as f64,
    ))
}

/// The columns of the auxiliary file written beside a log (`NAME.aux.csv[.gz]`): the
/// thermometer and the GPS fix output at that row (`nan` when none).
pub const AUX_COLUMNS: &str = "t,temp_c,gps_t_valid,gps_n,gps_e,gps_d,gps_vn,gps_ve,gps_vd";

/// Writes one log row in the fixture format (`t`, gyro, accel, mag, truth body → NED, moving).
pub fn write_row(w: &mut dyn std::io::Write, s: &crate::Sample) -> std::io::Result<()> {
    let q = s.truth.att.to_array();
    writeln!(
        w,
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        s.truth.t,
        s.gyro.x,
        s.gyro.y,
        s.gyro.z,
        s.accel.x,
        s.accel.y,
        s.accel.z,
        s.mag.x,
        s.mag.y,
        s.mag.z,
        q[0],
        q[1],
        q[2],
        q[3],
        u8::from(s.moving)
    )
}

/// Writes one auxiliary row (see [`AUX_COLUMNS`]).
pub fn write_aux_row(w: &mut dyn std::io::Write, s: &crate::Sample) -> std::io::Result<()> {
    let g = s.gps.map_or([f64::NAN; 7], |f| {
        [f.t_valid, f.pos.x, f.pos.y, f.pos.z, f.vel.x, f.vel.y, f.vel.z]
    });
    writeln!(
        w,
        "{},{},{},{},{},{},{},{},{}",
        s.truth.t, s.temp_c, g[0], g[1], g[2], g[3], g[4], g[5], g[6]
    )
}

/// The JSON sidecar of a simulated log.
pub fn sidecar(sc: &Scenario, seed: u64, rows: u64, moving: u64) -> serde_json::Value {
    serde_json::json!({
        "reference_frame": "ned",
        "sample_period_s": 1.0 / sc.file.rate_hz,
        "source": "archytas-sim",
        "license": "generated data, no licence restriction",
        "scenario": sc.path.file_name().map(|n| n.to_string_lossy().into_owned()),
        "name": sc.file.name,
        "description": sc.file.description,
        "seed": seed,
        "rate_hz": sc.file.rate_hz,
        "dynamics_hz": sc.file.dynamics_hz,
        "sensor_preset": sc.file.sensors.preset,
        "field_ned_ut": vec![sc.field_ned.x, sc.field_ned.y, sc.field_ned.z],
        "n_rows": rows,
        "moving_rows": moving,
    })
}
