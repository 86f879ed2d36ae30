//! The environment: magnetic field with scripted disturbances, temperature profile,
//! thermometer and GPS.

use crate::rng::Rng;
use archytas_math::Vector3;

/// A time window `[start_s, start_s + duration_s)`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Window {
    /// Start, s.
    pub start_s: f64,
    /// Length, s.
    pub duration_s: f64,
}

impl Window {
    /// Whether `t` is inside.
    #[inline]
    pub fn contains(&self, t: f64) -> bool {
        t >= self.start_s && t < self.start_s + self.duration_s
    }
}

/// A scripted magnetic disturbance.
#[derive(Clone, Copy, Debug, PartialEq)]
// Internally tagged enums need serde's `alloc`: scenario files only (feature `std`).
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields))]
pub enum Disturbance {
    /// A magnet (point dipole) passing the sensor along a straight line parallel to north at
    /// `closest_m` (east of it), from 5 `closest_m` south to 5 `closest_m` north during the
    /// window. Field `B = μ₀/4π (3 (m·r̂) r̂ − m)/r³`.
    MagnetPass {
        /// When.
        window: Window,
        /// Closest distance, m.
        closest_m: f64,
        /// Dipole moment, NED, A·m².
        moment_am2: [f64; 3],
    },
    /// A constant field offset (NED, µT) during the window.
    Offset {
        /// When.
        window: Window,
        /// µT, NED.
        offset_ut: [f64; 3],
    },
}

/// μ₀/4π in µT·m³/(A·m²).
const MU0_4PI_UT: f64 = 0.1;

/// The field of dipole `m` (A·m²) at offset `r` (m) from it, µT.
pub fn dipole_field(m: Vector3<f64>, r: Vector3<f64>) -> Vector3<f64> {
    let d = r.norm();
    if !(d > 1e-6) {
        return Vector3::zeros();
    }
    let u = r * (1.0 / d);
    (u * (3.0 * m.dot(u)) - m) * (MU0_4PI_UT / (d * d * d))
}

impl Disturbance {
    /// Its field (NED, µT) at time `t` for a sensor that is `moved` m (NED) away from where it
    /// was when the window opened.
    pub fn field(&self, t: f64, moved: Vector3<f64>) -> Vector3<f64> {
        match *self {
            Self::MagnetPass {
                window,
                closest_m,
                moment_am2,
            } if window.contains(t) => {
                let u = (t - window.start_s) / window.duration_s;
                let magnet = Vector3::new(closest_m * (10.0 * u - 5.0), closest_m, 0.0);
                dipole_field(Vector3::from(moment_am2), moved - magnet)
            }
            Self::Offset { window, offset_ut } if window.contains(t) => Vector3::from(offset_ut),
            _ => Vector3::zeros(),
        }
    }
    /// Its window.
    pub fn window(&self) -> Window {
        match *self {
            Self::MagnetPass { window, .. } | Self::Offset { window, .. } => window,
        }
    }
}

/// Temperature of the sensors: `T(t) = final + (start − final) e^{−t/τ} + ramp·t`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TemperatureProfile {
    /// °C at t = 0 (default 25).
    pub start_c: f64,
    /// °C approached exponentially (default 25).
    pub final_c: f64,
    /// Time constant, s (0: jump to `final_c` at once).
    pub tau_s: f64,
    /// Linear drift, °C/s (default 0).
    pub ramp_c_per_s: f64,
}

impl Default for TemperatureProfile {
    fn default() -> Self {
        Self {
            start_c: 25.0,
            final_c: 25.0,
            tau_s: 0.0,
            ramp_c_per_s: 0.0,
        }
    }
}

impl TemperatureProfile {
    /// °C at `t` s.
    pub fn at(&self, t: f64) -> f64 {
        let e = if self.tau_s > 0.0 {
            libm::exp(-t / self.tau_s)
        } else {
            0.0
        };
        self.final_c + (self.start_c - self.final_c) * e + self.ramp_c_per_s * t
    }
}

/// The thermometer: white noise, then quantisation.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Thermometer {
    /// Noise σ, °C (default 0.1).
    pub noise_c: f64,
    /// Resolution, °C (default 1: the L3GD20's OUT_TEMP).
    pub lsb_c: f64,
    /// Offset, °C.
    pub offset_c: f64,
}

impl Default for Thermometer {
    fn default() -> Self {
        Self {
            noise_c: 0.1,
            lsb_c: 1.0,
            offset_c: 0.0,
        }
    }
}

impl Thermometer {
    /// A reading of true temperature `t_c`.
    pub fn read(&self, t_c: f64, rng: &mut Rng) -> f64 {
        let y = t_c + self.offset_c + self.noise_c * rng.normal();
        if self.lsb_c > 0.0 {
            libm::round(y / self.lsb_c) * self.lsb_c
        } else {
            y
        }
    }
}

/// GPS receiver parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GpsParams {
    /// Whether there is a receiver (default true).
    pub enabled: bool,
    /// Fix rate, Hz (default 5).
    pub rate_hz: f64,
    /// Horizontal position noise σ, m (default 2.5).
    pub pos_sigma_m: f64,
    /// Vertical position noise σ, m (default 5).
    pub alt_sigma_m: f64,
    /// Velocity noise σ per axis, m/s (default 0.1).
    pub vel_sigma_mps: f64,
    /// Latency from the fix's validity time to its output, s (default 0.1; < 15 fix periods).
    pub latency_s: f64,
}

impl Default for GpsParams {
    fn default() -> Self {
        Self {
            enabled: true,
            rate_hz: 5.0,
            pos_sigma_m: 2.5,
            alt_sigma_m: 5.0,
            vel_sigma_mps: 0.1,
            latency_s: 0.1,
        }
    }
}

/// One GPS fix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpsFix {
    /// The time it is valid at, s (its output time minus the latency).
    pub t_valid: f64,
    /// Position, NED from the origin, m.
    pub pos: Vector3<f64>,
    /// Velocity, NED, m/s.
    pub vel: Vector3<f64>,
}

impl GpsFix {
    /// Horizontal ground speed, m/s.
    pub fn ground_speed(&self) -> f64 {
        libm::hypot(self.vel.x, self.vel.y)
    }
}

/// Most fixes in flight (taken but not yet output): latency is below this many fix periods.
pub const GPS_QUEUE: usize = 16;

/// The receiver: takes fixes on its own clock, delays them by the latency, drops them in
/// outages (judged at the output time). Allocation-free.
#[derive(Clone, Debug)]
pub struct Gps {
    p: GpsParams,
    next_fix: f64,
    queue: [Option<(f64, GpsFix)>; GPS_QUEUE],
    rng: Rng,
}

impl Gps {
    /// A receiver.
    pub fn new(p: GpsParams, rng: Rng) -> Self {
        Self {
            p,
            next_fix: 0.0,
            queue: [None; GPS_QUEUE],
            rng,
        }
    }
    /// Offers the truth at `t`; takes a fix if one is due. Returns the fix output at `t`, if
    /// any (the oldest due one), unless `t` is in an outage.
    pub fn step(&mut self, t: f64, pos: Vector3<f64>, vel: Vector3<f64>, outage: bool) -> Option<GpsFix> {
        if !self.p.enabled || !(self.p.rate_hz > 0.0) {
            return None;
        }
        if t + 1e-9 >= self.next_fix {
            self.next_fix += 1.0 / self.p.rate_hz;
            let n = |r: &mut Rng, s: f64| r.normal() * s;
            let r = &mut self.rng;
            let fix = GpsFix {
                t_valid: t,
                pos: pos
                    + Vector3::new(
                        n(r, self.p.pos_sigma_m),
                        n(r, self.p.pos_sigma_m),
                        n(r, self.p.alt_sigma_m),
                    ),
                vel: vel + Vector3::from(r.normal3(self.p.vel_sigma_mps)),
            };
            if let Some(slot) = self.queue.iter_mut().find(|s| s.is_none()) {
                *slot = Some((t + self.p.latency_s, fix));
            }
        }
        let due = (0..GPS_QUEUE)
            .filter(|&i| self.queue[i].is_some_and(|(at, _)| at <= t + 1e-9))
            .min_by(|&a, &b| {
                let ta = self.queue[a].map_or(0.0, |x| x.0);
                let tb = self.queue[b].map_or(0.0, |x| x.0);
                ta.total_cmp(&tb)
            })?;
        let (_, fix) = self.queue[due].take()?;
        (!outage).then_some(fix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dipole_on_axis_and_equator() {
        // 1 A·m² along north, 0.1 m north of it: 2·0.1·1/0.001 = 200 µT along north.
        let m = Vector3::new(1.0, 0.0, 0.0);
        let b = dipole_field(m, Vector3::new(0.1, 0.0, 0.0));
        assert!((b.x - 200.0).abs() < 1e-9 && b.y.abs() < 1e-12);
        // On the equator (east): −100 µT.
        let b = dipole_field(m, Vector3::new(0.0, 0.1, 0.0));
        assert!((b.x + 100.0).abs() < 1e-9);
    }

    #[test]
    fn gps_latency_rate_and_outage() {
        let p = GpsParams {
            rate_hz: 10.0,
            latency_s: 0.25,
            pos_sigma_m: 0.0,
            alt_sigma_m: 0.0,
            vel_sigma_mps: 0.0,
            ..Default::default()
        };
        let mut g = Gps::new(p, Rng::new(1, 9));
        let mut got = std::vec::Vec::new();
        for k in 0..200 {
            let t = k as f64 * 0.01;
            let outage = (1.0..1.5).contains(&t);
            if let Some(f) = g.step(t, Vector3::new(t, 0.0, 0.0), Vector3::zeros(), outage) {
                // Output 0.25 s after its validity, position = truth then.
                assert!((t - f.t_valid - 0.25).abs() < 0.011, "{t} {}", f.t_valid);
                assert!((f.pos.x - f.t_valid).abs() < 1e-12);
                got.push(t);
            }
        }
        // Fixes at 0.0, 0.1, … 1.9 output 0.25 s later, up to t = 1.99; 5 dropped in the outage.
        assert_eq!(got.len(), 18 - 5, "{got:?}");
    }

    #[test]
    fn temperature_profile_shape() {
        let p = TemperatureProfile {
            start_c: 20.0,
            final_c: 40.0,
            tau_s: 100.0,
            ramp_c_per_s: 0.0,
        };
        assert_eq!(p.at(0.0), 20.0);
        assert!((p.at(100.0) - (40.0 - 20.0 / core::f64::consts::E)).abs() < 1e-12);
    }
}
