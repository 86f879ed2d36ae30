//! A compact `f32` implementation of the seed's DCM filter for the 8-bit target.
//!
//! It computes exactly what `archytas_dcm::Dcm::seed()` computes (seed §5: the compass heading
//! of §6.3 taken trigonometry-free from row 2, `Matrix_update`, `Normalize`, `Drift_correction`,
//! `Euler_angles`), in the same operation order, but over `[f32; 3]` rows with small shared
//! helpers instead of unrolled generic vector code, and without the run-time options of the full
//! filter (alignment, disturbance rejection, boosts) that the seed preset leaves off. On the
//! ATmega168 that is the difference between ~14 KB and ~3 KB of flash. The host tests check it
//! against `archytas-dcm` sample by sample.
//!
//! Gains: [`SeedDcm::seed`] (the seed's, in its units: accelerometer counts at 256 per g, integral
//! per step) or [`SeedDcm::tuned_gains`] (the time constants of `archytas-dcm`'s tuned preset,
//! τ_rp 2 s, τ_yaw 5 s, τ_bias 20 s, with the rest of the seed's structure).

use archytas_math::{Estimator, EulerAngles, Matrix3, Real, UnitQuaternion, UpdateFlags, Vector3};

type V = [f32; 3];

/// Largest accepted time step, s (as `archytas-dcm`'s presets).
pub const MAX_DT: f32 = 0.5;
/// Gyro saturation limit, rad/s (the L3GD20's 2000 °/s), also the integrator bound.
pub const GYRO_LIMIT: f32 = 2000.0 * core::f32::consts::PI / 180.0;

/// The seed's DCM filter, compact; see the module docs.
#[derive(Clone, Debug)]
pub struct SeedDcm<const TUNED: bool = false> {
    r: [V; 3],
    omega_i: V,
    omega_p: V,
    /// Held heading (cos h, sin h); valid once `has_heading`.
    heading: (f32, f32),
    has_heading: bool,
}

/// The filter with `archytas-dcm`'s tuned time constants.
pub type TunedGainsDcm = SeedDcm<true>;

/// Drift-correction coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// Internal accelerometer units per m/s² (negative: specific force → gravity vector).
    pub accel_scale: f32,
    /// 1 / internal units per g.
    pub inv_gravity: f32,
    /// Roll/pitch proportional gain.
    pub kp_rp: f32,
    /// Roll/pitch integral gain.
    pub ki_rp: f32,
    /// Yaw proportional gain.
    pub kp_y: f32,
    /// Yaw integral gain.
    pub ki_y: f32,
    /// Integral gains per second (× dt) instead of per step.
    pub ki_per_second: bool,
}

impl Gains {
    /// The seed's gains (seed §5: Kp_rp 0.02, Ki_rp 0.00002, Kp_y 1.2, Ki_y 0.00002; 256 counts
    /// per g, 9.81 m/s² per g).
    pub const SEED: Gains = Gains {
        accel_scale: -(256.0 / 9.81),
        inv_gravity: 1.0 / 256.0,
        kp_rp: 0.02,
        ki_rp: 0.00002,
        kp_y: 1.2,
        ki_y: 0.00002,
        ki_per_second: false,
    };
    /// `archytas-dcm`'s tuned time constants (τ_rp 2 s, τ_yaw 5 s, τ_bias 20 s; accelerometer
    /// in g).
    pub const TUNED: Gains = Gains {
        accel_scale: -(1.0 / 9.806_65),
        inv_gravity: 1.0,
        kp_rp: 1.0 / 2.0,
        ki_rp: (1.0 / 2.0) / 20.0,
        kp_y: 1.0 / 5.0,
        ki_y: (1.0 / 5.0) / 20.0,
        ki_per_second: true,
    };
}

#[inline(never)]
fn dot(a: &V, b: &V) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(never)]
fn cross(a: &V, b: &V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `y += a·x`, each component as `y + x·a` (the order `archytas-dcm` uses).
#[inline(never)]
fn axpy(y: &mut V, a: f32, x: &V) {
    for i in 0..3 {
        y[i] += x[i] * a;
    }
}

/// `y += x`.
#[inline(never)]
fn add(y: &mut V, x: &V) {
    for i in 0..3 {
        y[i] += x[i];
    }
}

#[inline(never)]
fn scaled(x: &V, a: f32) -> V {
    [x[0] * a, x[1] * a, x[2] * a]
}

#[inline(never)]
fn finite(v: &V) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// `archytas_math`'s usable-direction test: finite and |v|² > ε³.
fn usable(v: &V) -> bool {
    let n2 = dot(v, v);
    n2.is_finite() && n2 > f32::EPSILON * f32::EPSILON * f32::EPSILON
}

impl SeedDcm<false> {
    /// The seed's gains.
    pub const fn seed() -> Self {
        Self::new()
    }
}

impl SeedDcm<true> {
    /// The tuned time constants.
    pub const fn tuned_gains() -> Self {
        Self::new()
    }
}

impl<const TUNED: bool> SeedDcm<TUNED> {
    /// The gains (compile-time constants).
    pub const K: Gains = if TUNED { Gains::TUNED } else { Gains::SEED };

    /// A filter level and heading north.
    pub const fn new() -> Self {
        SeedDcm {
            r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            omega_i: [0.0; 3],
            omega_p: [0.0; 3],
            heading: (1.0, 0.0),
            has_heading: false,
        }
    }
    /// The integrator `Ω_I`, rad/s (negated gyro-bias estimate).
    pub fn integrator(&self) -> Vector3<f32> {
        Vector3::from_array(self.omega_i)
    }

    /// Seed §6.3 heading from row 2 without trigonometry (as `archytas-dcm`'s
    /// `YawSource::Heading`).
    #[inline(never)]
    fn compass(&mut self, m: &V) -> UpdateFlags {
        if !usable(m) {
            return UpdateFlags::MAG_REJECTED;
        }
        let [r20, r21, r22] = self.r[2];
        let mag_x = m[0] * (1.0 - r20 * r20) - r20 * (m[1] * r21 + m[2] * r22);
        let mag_y = m[1] * r22 - m[2] * r21;
        let h2 = mag_x * mag_x + mag_y * mag_y;
        if !(h2 > 1e-12 * dot(m, m) && h2.is_finite()) {
            return UpdateFlags::MAG_IGNORED;
        }
        let inv = 1.0 / Real::sqrt(h2);
        self.heading = (mag_x * inv, -mag_y * inv);
        self.has_heading = true;
        UpdateFlags::NONE
    }

    /// `Matrix_update`: each row `rᵢ ← rᵢ + rᵢ × ((gyro + Ω_I + Ω_P)·dt)`.
    #[inline(never)]
    fn matrix_update(&mut self, gyro: &V, dt: f32) {
        let mut w = *gyro;
        add(&mut w, &self.omega_i);
        add(&mut w, &self.omega_p);
        let v = scaled(&w, dt);
        for row in self.r.iter_mut() {
            let c = cross(row, &v);
            add(row, &c);
        }
    }

    /// `Normalize`, in place. A non-finite result (impossible with the validated, bounded
    /// inputs of [`Estimator::update`], but cheap to guard) resets the attitude to level/north and
    /// is flagged; `archytas-dcm` restores the previous matrix instead, which costs 36 bytes of
    /// stack here.
    #[inline(never)]
    fn normalize(&mut self) -> UpdateFlags {
        let err = -dot(&self.r[0], &self.r[1]) * 0.5;
        let r0 = self.r[0];
        let [row0, row1, _] = &mut self.r;
        axpy(row0, err, row1);
        axpy(row1, err, &r0);
        self.r[2] = cross(&self.r[0], &self.r[1]);
        for row in self.r.iter_mut() {
            let k = 0.5 * (3.0 - dot(row, row));
            for x in row.iter_mut() {
                *x *= k;
            }
        }
        if self.r.iter().all(finite) {
            UpdateFlags::NONE
        } else {
            self.reset_state();
            UpdateFlags::STATE_RECOVERED
        }
    }

    /// `Drift_correction` (seed §5).
    #[inline(never)]
    /// `a_norm`: |a| in g (from the input's norm, computed once in `step`).
    fn drift_correction(&mut self, a: Option<&V>, a_norm: f32, dt: f32) -> UpdateFlags {
        let k = Self::K;
        let dt_i = if k.ki_per_second { dt } else { 1.0 };
        let row2 = self.r[2];
        let mut flags = UpdateFlags::NONE;
        let mut omega_p = [0.0; 3];
        if let Some(a) = a {
            let w = (1.0 - 2.0 * (1.0 - a_norm).abs()).clamp(0.0, 1.0);
            let e = cross(a, &row2);
            if w > 0.0 {
                omega_p = scaled(&e, k.kp_rp * w);
                axpy(&mut self.omega_i, k.ki_rp * dt_i * w, &e);
            } else {
                flags = UpdateFlags::ACCEL_IGNORED;
            }
        }
        if self.has_heading {
            let (c, s) = self.heading;
            let ec = self.r[0][0] * s - self.r[1][0] * c;
            let e_y = scaled(&row2, ec);
            axpy(&mut omega_p, k.kp_y, &e_y);
            axpy(&mut self.omega_i, k.ki_y * dt_i, &e_y);
        }
        self.omega_p = omega_p;
        for x in self.omega_i.iter_mut() {
            *x = x.clamp(-GYRO_LIMIT, GYRO_LIMIT);
        }
        flags
    }

    #[inline(never)]
    fn step(&mut self, gyro: V, accel: V, mag: Option<V>, dt: f32) -> UpdateFlags {
        if !(dt.is_finite() && dt > 0.0 && dt <= MAX_DT) {
            return UpdateFlags::DT_REJECTED;
        }
        let mut flags = UpdateFlags::NONE;
        let gyro = if finite(&gyro) {
            let mut g = gyro;
            if g.iter().any(|x| x.abs() >= GYRO_LIMIT) {
                flags.insert(UpdateFlags::GYRO_SATURATED);
                for x in g.iter_mut() {
                    *x = x.clamp(-GYRO_LIMIT, GYRO_LIMIT);
                }
            }
            Some(g)
        } else {
            flags.insert(UpdateFlags::GYRO_REJECTED);
            None
        };
        // |f|² once: the usability test and the accelerometer weight's |a| (in g) share it.
        let n2 = dot(&accel, &accel);
        let usable = n2.is_finite() && n2 > f32::EPSILON * f32::EPSILON * f32::EPSILON;
        let accel = if usable {
            Some(scaled(&accel, Self::K.accel_scale)).filter(finite)
        } else {
            None
        };
        let a_norm = Real::sqrt(n2) * (-Self::K.accel_scale * Self::K.inv_gravity);
        if accel.is_none() {
            flags.insert(UpdateFlags::ACCEL_REJECTED);
        }
        if let Some(m) = mag {
            flags.insert(self.compass(&m));
        }
        if let Some(g) = gyro {
            self.matrix_update(&g, dt);
            flags.insert(self.normalize());
        }
        flags.insert(self.drift_correction(accel.as_ref(), a_norm, dt));
        flags
    }
}

impl<const TUNED: bool> SeedDcm<TUNED> {
    /// Level, heading north, integrator cleared (in place: no temporary on the AVR's stack).
    #[inline(never)]
    fn reset_state(&mut self) {
        for (i, row) in self.r.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = if i == j { 1.0 } else { 0.0 };
            }
        }
        self.omega_i = [0.0; 3];
        self.omega_p = [0.0; 3];
        self.heading = (1.0, 0.0);
        self.has_heading = false;
    }
}

impl<const TUNED: bool> Default for SeedDcm<TUNED> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const TUNED: bool> Estimator<f32> for SeedDcm<TUNED> {
    fn update(&mut self, gyro: Vector3<f32>, accel: Vector3<f32>, mag: Option<Vector3<f32>>, dt: f32) -> UpdateFlags {
        self.step(gyro.to_array(), accel.to_array(), mag.map(|m| m.to_array()), dt)
    }
    fn quaternion(&self) -> UnitQuaternion<f32> {
        UnitQuaternion::from_rotation_matrix(&self.dcm()).unwrap_or_default()
    }
    fn dcm(&self) -> Matrix3<f32> {
        Matrix3 { m: self.r }
    }
    /// The seed's `Euler_angles` (pitch = −asin R₂₀, roll = atan2(R₂₁, R₂₂), yaw = atan2(R₁₀, R₀₀)).
    fn euler(&self) -> EulerAngles<f32> {
        EulerAngles::from_rotation_matrix(&self.dcm())
    }
    fn reset(&mut self) {
        self.reset_state();
    }
}
