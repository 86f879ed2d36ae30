//! Shared input for the Archytas benchmarks: a deterministic, realistic IMU stream.
//!
//! Benchmarks on random input measure the wrong branches. [`stream`] simulates 60 s of a
//! hand-held IMU at 100 Hz: a still start, rotations about each axis, a fast tumble, linear
//! acceleration bursts (which accelerometer-rejection logic must notice), a magnetic disturbance
//! (a magnet near the sensor for 8 s), and a few saturated gyro samples, with white noise and a
//! constant gyro bias. Units: rad/s, m/s² (specific force), µT; body frame FRD, earth NED.

use archytas_math::{Real, UnitQuaternion, Vector3};
use rand::{rngs::StdRng, SeedableRng};
use rand_distr::{Distribution, Normal};

/// One sample of the stream.
#[derive(Clone, Copy, Debug)]
pub struct Sample<T> {
    /// Angular rate, rad/s, body frame.
    pub gyro: Vector3<T>,
    /// Specific force, m/s², body frame.
    pub accel: Vector3<T>,
    /// Magnetic field, µT, body frame.
    pub mag: Vector3<T>,
    /// Time since the previous sample, s.
    pub dt: T,
}

impl<T: Real> Sample<T> {
    /// The gyro reading as an array.
    pub fn gyro_array(&self) -> [T; 3] {
        self.gyro.to_array()
    }
    /// The accelerometer reading as an array.
    pub fn accel_array(&self) -> [T; 3] {
        self.accel.to_array()
    }
    /// The magnetometer reading as an array.
    pub fn mag_array(&self) -> [T; 3] {
        self.mag.to_array()
    }
}

/// Sample rate of [`stream`], Hz.
pub const RATE_HZ: f64 = 100.0;

/// The earth magnetic field used, µT, NED (49 µT, dip 65°).
pub fn earth_field() -> Vector3<f64> {
    let (b, dip) = (49.0_f64, 65.0_f64.to_radians());
    Vector3::new(b * dip.cos(), 0.0, b * dip.sin())
}

/// Body angular rate (rad/s) and earth-frame linear acceleration (m/s²) at time `t`.
fn motion(t: f64) -> (Vector3<f64>, Vector3<f64>) {
    let s = |f: f64| (std::f64::consts::TAU * f * t).sin();
    let w = match t {
        t if t < 5.0 => Vector3::zeros(),
        t if t < 15.0 => Vector3::new(1.2 * s(0.25), 0.0, 0.0),
        t if t < 25.0 => Vector3::new(0.0, 1.0 * s(0.2), 0.0),
        t if t < 35.0 => Vector3::new(0.0, 0.0, 0.9 * s(0.1) + 0.3),
        t if t < 40.0 => Vector3::new(3.0 * s(0.7), -2.5 * s(0.5), 4.0 * s(0.3)),
        t if t < 50.0 => Vector3::new(0.2 * s(0.3), 0.3 * s(0.2), 0.5 * s(0.15)),
        _ => Vector3::zeros(),
    };
    // Linear acceleration bursts of up to 6 m/s² (a shaken hand).
    let a = if (41.0..44.0).contains(&t) || (52.0..53.0).contains(&t) {
        Vector3::new(6.0 * s(2.0), 4.0 * s(3.0), 3.0 * s(1.5))
    } else {
        Vector3::zeros()
    };
    (w, a)
}

/// `seconds` of the stream at [`RATE_HZ`], deterministic for a given `seed`.
pub fn stream<T: Real>(seconds: f64, seed: u64) -> Vec<Sample<T>> {
    let dt = 1.0 / RATE_HZ;
    let n = (seconds * RATE_HZ) as usize;
    let mut rng = StdRng::seed_from_u64(seed);
    let gyro_noise = Normal::new(0.0, 0.005).unwrap();
    let acc_noise = Normal::new(0.0, 0.05).unwrap();
    let mag_noise = Normal::new(0.0, 0.3).unwrap();
    let bias = Vector3::new(0.01, -0.02, 0.015);
    let gravity = Vector3::new(0.0, 0.0, 9.81);
    let field = earth_field();
    let mut q = UnitQuaternion::<f64>::from_axis_angle(Vector3::new(0.2, -0.1, 1.0), 0.7).unwrap();
    let mut out = Vec::with_capacity(n);
    let mut noise3 = |d: &Normal<f64>| Vector3::new(d.sample(&mut rng), d.sample(&mut rng), d.sample(&mut rng));
    for i in 0..n {
        let t = i as f64 * dt;
        let (w, a) = motion(t);
        q = q.integrate(w, dt);
        let mut gyro = w + bias + noise3(&gyro_noise);
        // A few samples beyond a ±2000 °/s (34.9 rad/s) range, as a dropped board would give.
        if (i % 1500) == 1499 {
            gyro = Vector3::new(40.0, -38.0, 36.0);
        }
        let accel = q.inverse_rotate(a - gravity) + noise3(&acc_noise);
        // A magnet near the sensor from 30 s to 38 s: a body-fixed offset of 30 µT.
        let disturbance = if (30.0..38.0).contains(&t) {
            Vector3::new(25.0, -12.0, 10.0)
        } else {
            Vector3::zeros()
        };
        let mag = q.inverse_rotate(field) + disturbance + noise3(&mag_noise);
        out.push(Sample {
            gyro: gyro.cast(),
            accel: accel.cast(),
            mag: mag.cast(),
            dt: T::lit(dt),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stream_is_deterministic_and_physical() {
        let a = stream::<f64>(60.0, 7);
        let b = stream::<f64>(60.0, 7);
        assert_eq!(a.len(), 6000);
        assert_eq!(a[1234].gyro, b[1234].gyro);
        // At rest at the start: |specific force| ≈ g, |field| ≈ 49 µT.
        assert!((a[10].accel.norm() - 9.81).abs() < 0.3);
        assert!((a[10].mag.norm() - 49.0).abs() < 2.0);
        // The disturbance and the saturated samples are there.
        assert!((a[3200].mag.norm() - 49.0).abs() > 5.0);
        assert!(a[1499].gyro.amax() > 34.9);
    }
}
