//! # archytas-dcm
//!
//! The seed's attitude filter (seed §5, from the Pololu MinIMU-9 AHRS, itself Premerlani &
//! Bizard's DCM): a direction cosine matrix propagated with the gyroscope and pulled toward the
//! accelerometer's gravity direction and a magnetic (or GPS) heading by a PI "drift
//! correction" whose integrator is a gyro-bias estimate.
//!
//! One filter, [`Dcm`], configured by [`DcmParams`]:
//!
//! - [`DcmParams::seed`] is the seed, exactly: `Matrix_update`, `Normalize`, `Drift_correction`
//!   (with its gains in its own units), `Accel_adjust` (when a ground speed is given),
//!   `Euler_angles`, and the tilt-compensated heading of §6.3 as yaw reference;
//! - [`DcmParams::tuned`] adds what measured better on BROAD (one parameter set for all 18
//!   trials: 9D 2.21°, 6D inclination 0.73°, against 27.4° / 13.9° for the seed): an
//!   earth-frame low-pass of the accelerometer (linear accelerations average out), a
//!   second-order propagation step, initial alignment, gains as time constants in seconds, a
//!   bounded integrator with anti-windup (its bias estimate in rad/s), magnetic-disturbance
//!   rejection, the yaw error from the horizontal projection of the magnetometer, and
//!   gyro-saturation recovery. The measurements are in `docs/seed-equations.md`.
//!
//! ## Frames, units and the seed's accelerometer convention
//! The DCM maps body (FRD) to earth (NED): `v_ned = R · v_body`; row 2 is "down" in body
//! coordinates. The API takes SI units: gyro rad/s, accelerometer **specific force** in m/s²
//! (level and still: `(0, 0, −9.81)`), magnetometer in any unit.
//!
//! The seed works with the accelerometer as a *gravity* vector in raw counts: its
//! `SENSOR_SIGN` for the accelerometer is −1 and its `GRAVITY` is 256 counts per g, so level
//! and still it holds `(0, 0, +256)`. In seed units the filter maps our input `f` (m/s²) onto
//! the seed's internal vector as `a = −f · 256 / 9.81` (9.81 m/s² per g is the seed's own
//! constant, in its `Accel_Scale` macro). With [`Gains::TimeConstants`] the internal vector is
//! `a = −f / 9.80665` (in g).
//!
//! ## Magnetometer at a lower rate
//! The seed reads the compass every fifth loop (10 Hz). [`Estimator::update`] accepts
//! `mag: None` on the steps in between: with [`YawSource::Heading`] the last heading is held
//! and the course error is recomputed from the current DCM every step (as the seed does); with
//! [`YawSource::Horizontal`] the last course error is held and decays as the correction acts.
//! Either is dropped after [`DcmParams::heading_hold`] seconds without a new sample.
//!
//! ## Cost
//! No trigonometry in the step (the seed's heading is computed without it too), no `f64` in
//! the `f32` path; one `sqrt` for the accelerometer norm; a magnetometer sample adds one `sqrt`
//! and one division (and one more `sqrt` with disturbance rejection). The step functions are
//! `#[inline(never)]` on AVR (smaller code there; inlined elsewhere). See
//! `docs/seed-equations.md` for the operation counts.

#![no_std]
#![deny(missing_docs)]
#![forbid(unsafe_code)]

#[cfg(test)]
extern crate std;

pub mod compact;
pub use compact::{SeedDcm, TunedGainsDcm};

use archytas_math::{
    clamp_gyro, dt_is_valid, Estimator, EulerAngles, Matrix3, Real, UnitQuaternion, UpdateFlags, Vector3,
};

/// The seed's counts per g (`GRAVITY`, seed §5).
pub const SEED_GRAVITY_COUNTS: f64 = 256.0;
/// The seed's m/s² per g (its `Accel_Scale` macro).
pub const SEED_G: f64 = 9.81;

/// Proportional / integral gains of the drift correction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gains<T> {
    /// The seed's gains in the seed's units (seed §5): the roll/pitch error is `a × row₂` with
    /// `a` in accelerometer counts (256 per g), so `kp_rp` is in rad/s per count; the
    /// integrator adds `ki · error` **per step** (so its effect depends on the sample rate);
    /// the yaw error is a dimensionless course error. Seed: `kp_rp 0.02, ki_rp 0.00002,
    /// kp_y 1.2, ki_y 0.00002`.
    Seed {
        /// Roll/pitch proportional gain, rad/s per accelerometer count (`Kp_ROLLPITCH`).
        kp_rp: T,
        /// Roll/pitch integral gain, rad/s per count per step (`Ki_ROLLPITCH`).
        ki_rp: T,
        /// Yaw proportional gain, 1/s (`Kp_YAW`).
        kp_y: T,
        /// Yaw integral gain, rad/s per step (`Ki_YAW`).
        ki_y: T,
    },
    /// Rate-independent gains as time constants, in seconds. The internal accelerometer vector
    /// is in g, so the roll/pitch error is ≈ the sine of the tilt error. `Kp = 1/τ` and the
    /// integrator `Ω_I += Kp/τ_bias · e · dt`: the loop's poles are ≈ −1/τ and −1/τ_bias.
    TimeConstants {
        /// Roll/pitch correction time constant, s.
        tau_rp: T,
        /// Yaw correction time constant, s.
        tau_yaw: T,
        /// Gyro-bias (integrator) time constant, s.
        tau_bias: T,
    },
}

/// Where the yaw error comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum YawSource {
    /// The seed: the tilt-compensated compass heading `h` of §6.3 (from the roll and pitch of
    /// the DCM before this step), and the course error `e_c = R₀₀ sin h − R₁₀ cos h` of
    /// `Drift_correction`. Computed without trigonometry: `cos h`, `sin h` from the
    /// tilt-compensated field scaled by `cos θ` (the same angle as `atan2(−MAG_Y, MAG_X)`).
    Heading,
    /// The magnetometer projected on the estimated horizontal plane: `h = R·m`,
    /// `e_c = −h_E / |(h_N, h_E)|` (the sine of the heading error), from the DCM after this
    /// step's propagation.
    Horizontal,
}

/// How the DCM is propagated over one step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integration {
    /// The seed's first-order `R ← R + R·[ω·dt]ₓ` then `Normalize`. About a body axis a step of
    /// angle `φ` becomes a rotation by `atan φ` (φ³/3 short); about other axes the row-wise
    /// `Normalize` is not the nearest rotation and the step errs by ≈ φ²/4 (a relative error
    /// ≈ φ/4 of the angle turned: 0.4 % at 1.8 rad/s and 100 Hz).
    Seed,
    /// Second order: `R ← R·(I + [v]ₓ + ½[v]ₓ²)`, `v = ω·dt` (row-wise `rᵢ + cᵢ + ½ cᵢ × v`
    /// with `cᵢ = rᵢ × v`), then `Normalize`. 27 multiplications more than the seed, no
    /// division, no transcendental. Such a step below 0.01 rad is orthonormal to
    /// `|v|⁴/4 < 3e-9`, so every other one skips `Normalize` (the worst-case step is unchanged).
    SecondOrder,
    /// The exact exponential map (Rodrigues: `sin`, `cos`, `sqrt`, one division).
    Exact,
}

/// Magnetic-disturbance detection: field norm and dip compared with a reference learned at
/// start; outside the band the yaw correction pauses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagRejection<T> {
    /// Time over which the reference norm and dip are averaged after the first magnetometer
    /// sample, s.
    pub learn_time: T,
    /// Accepted relative deviation of the field norm (e.g. 0.1 = ±10 %).
    pub norm_tolerance: T,
    /// Accepted deviation of the dip angle, rad.
    pub dip_tolerance: T,
    /// After this long (s) with every sample rejected, the reference is learned anew (a
    /// reference learned from a bad start, or a new homogeneous field, is not kept forever).
    pub relearn_after: T,
}

/// The filter's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DcmParams<T> {
    /// Drift-correction gains.
    pub gains: Gains<T>,
    /// The yaw reference computed from the magnetometer.
    pub yaw_source: YawSource,
    /// How the DCM is propagated.
    pub integration: Integration,
    /// `true`: propagate with `gyro + Ω_I + Ω_P` (the seed's OUTPUTMODE 1); `false`: the raw
    /// gyro (OUTPUTMODE 0, "uncorrected"; the correction terms are still computed).
    pub corrected: bool,
    /// The largest accepted time step, s (larger, ≤ 0 or not finite: sample rejected).
    pub max_dt: T,
    /// Gyro saturation limit per axis, rad/s (readings at or beyond it are clamped and flagged).
    pub gyro_limit: T,
    /// Align the DCM on the first accelerometer (and magnetometer) sample instead of starting
    /// level and heading north.
    pub align_on_start: bool,
    /// Start-up phase, s: gains multiplied by `boost`, integrator frozen.
    pub init_time: T,
    /// Proportional-gain factor during the start-up phase and the saturation recovery.
    pub boost: T,
    /// Recovery phase after a gyro saturation, s (gains boosted, integrator frozen).
    pub saturation_recovery: T,
    /// Bound on each integrator component (gyro-bias estimate), rad/s.
    pub bias_limit: T,
    /// Half-width of the accelerometer weight's band, in g: `w = clamp(1 − |1 − |a|/g| / band,
    /// 0, 1)` (the seed: 0.5, i.e. `1 − 2|1 − |a||`).
    pub accel_band: T,
    /// The accelerometer's range as a norm, m/s²: a reading at or beyond it is rejected
    /// (`ACCEL_REJECTED`) and feeds no state. Default 16 g (156.9 m/s²), the largest full
    /// scale of common MEMS accelerometers (the seed's LSM303DLHC at ±8 g per axis reads at
    /// most 13.9 g as a norm, so the seed preset is unchanged on anything it could see).
    pub accel_range: T,
    /// Time constant (s) of a low-pass of the accelerometer in the estimated earth frame
    /// (linear accelerations average out). The roll/pitch error is then
    /// `ā_E·row₀ − ā_N·row₁` (= `Rᵀ(ā × z)`, the seed's `a × row₂` for an unfiltered `ā`).
    /// `0`: off (the seed).
    pub accel_lowpass: T,
    /// Bound on each component of the roll/pitch error used for the correction (sine of an
    /// angle; the correction rate is then at most `Kp · bound`). `≥ 1`: no bound (the seed).
    pub max_tilt_error: T,
    /// Anti-windup: the error fed to the integrator is clamped to this, per component (sine of
    /// an angle; `≥ 1`: no clamp, the seed), so transients move the bias estimate at a bounded
    /// rate while a true bias is still learned.
    pub integrate_max_error: T,
    /// Magnetic-disturbance rejection, or `None` (the seed).
    pub mag_rejection: Option<MagRejection<T>>,
    /// How long a heading (or course error) is held on steps without a new magnetometer
    /// sample, s.
    pub heading_hold: T,
}

impl<T: Real> DcmParams<T> {
    /// The seed, exactly (seed §5): its gains in its units, the heading of §6.3, level start,
    /// no integrator bound beyond the gyro's full scale, no rejection. The bad-input guards
    /// (dt bound 0.5 s, the L3GD20's 2000 °/s full scale) only act on input the seed could not
    /// have seen.
    pub fn seed() -> Self {
        Self {
            gains: Gains::Seed {
                kp_rp: T::lit(0.02),
                ki_rp: T::lit(0.00002),
                kp_y: T::lit(1.2),
                ki_y: T::lit(0.00002),
            },
            yaw_source: YawSource::Heading,
            integration: Integration::Seed,
            corrected: true,
            max_dt: T::lit(0.5),
            gyro_limit: T::lit(2000.0 * core::f64::consts::PI / 180.0),
            align_on_start: false,
            init_time: T::ZERO,
            boost: T::ONE,
            saturation_recovery: T::ZERO,
            bias_limit: T::lit(2000.0 * core::f64::consts::PI / 180.0),
            accel_band: T::HALF,
            accel_range: T::lit(16.0 * archytas_math::STANDARD_GRAVITY),
            accel_lowpass: T::ZERO,
            max_tilt_error: T::lit(1e30),
            integrate_max_error: T::lit(1e30),
            mag_rejection: None,
            heading_hold: T::MAX,
        }
    }

    /// The preset chosen on BROAD (one parameter set for all trials; see the crate README /
    /// `docs/seed-equations.md` for the measurements).
    pub fn tuned() -> Self {
        Self {
            gains: Gains::TimeConstants {
                tau_rp: T::lit(2.0),
                tau_yaw: T::lit(10.0),
                tau_bias: T::lit(60.0),
            },
            yaw_source: YawSource::Horizontal,
            integration: Integration::SecondOrder,
            corrected: true,
            max_dt: T::lit(0.5),
            gyro_limit: T::lit(2000.0 * core::f64::consts::PI / 180.0),
            align_on_start: true,
            init_time: T::lit(3.0),
            boost: T::lit(10.0),
            saturation_recovery: T::lit(2.0),
            bias_limit: T::lit(0.1),
            accel_band: T::lit(2.0),
            accel_range: T::lit(16.0 * archytas_math::STANDARD_GRAVITY),
            accel_lowpass: T::lit(2.0),
            max_tilt_error: T::lit(1e30),
            integrate_max_error: T::lit(0.1),
            mag_rejection: Some(MagRejection {
                learn_time: T::lit(2.0),
                norm_tolerance: T::lit(0.1),
                dip_tolerance: T::lit(0.1),
                relearn_after: T::lit(60.0),
            }),
            heading_hold: T::lit(1.0),
        }
    }
}

/// Coefficients derived from the parameters once (so the step needs no division).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Coeffs<T> {
    /// Internal accelerometer units per m/s² (negative: specific force → gravity direction).
    accel_scale: T,
    /// 1 / (internal units per g).
    inv_gravity: T,
    /// 1 / accel_band.
    inv_band: T,
    /// accel_range², (m/s²)² (not finite or ≤ 0: no bound).
    accel_range2: T,
    /// max_tilt_error in internal units.
    max_tilt: T,
    /// integrate_max_error in internal accelerometer units.
    max_int: T,
    /// 1 / accel_lowpass (0: off).
    inv_tau_lp: T,
    kp_rp: T,
    ki_rp: T,
    kp_y: T,
    ki_y: T,
    /// Integral gains are per second (multiplied by dt) rather than per step.
    ki_per_second: bool,
    /// cos / sin of the dip tolerance.
    dip_tol_cos: T,
    dip_tol_sin: T,
}

impl<T: Real> Coeffs<T> {
    fn new(p: &DcmParams<T>) -> Self {
        let (dip_tol_cos, dip_tol_sin) = match p.mag_rejection {
            Some(r) => (r.dip_tolerance.cos(), r.dip_tolerance.sin()),
            None => (T::ONE, T::ZERO),
        };
        let positive = |t: T| if t > T::ZERO && t.is_finite() { t } else { T::MAX };
        let inv_band = T::ONE / positive(p.accel_band);
        let accel_range2 = {
            let r = positive(p.accel_range);
            if r < T::lit(1e15) {
                r * r
            } else {
                T::lit(f64::INFINITY)
            }
        };
        let inv_tau_lp = if p.accel_lowpass > T::ZERO && p.accel_lowpass.is_finite() {
            T::ONE / p.accel_lowpass
        } else {
            T::ZERO
        };
        match p.gains {
            Gains::Seed {
                kp_rp,
                ki_rp,
                kp_y,
                ki_y,
            } => Self {
                accel_scale: -(T::lit(SEED_GRAVITY_COUNTS / SEED_G)),
                inv_gravity: T::lit(1.0 / SEED_GRAVITY_COUNTS),
                inv_band,
                accel_range2,
                max_tilt: p.max_tilt_error * T::lit(SEED_GRAVITY_COUNTS),
                inv_tau_lp,
                max_int: p.integrate_max_error * T::lit(SEED_GRAVITY_COUNTS),
                kp_rp,
                ki_rp,
                kp_y,
                ki_y,
                ki_per_second: false,
                dip_tol_cos,
                dip_tol_sin,
            },
            Gains::TimeConstants {
                tau_rp,
                tau_yaw,
                tau_bias,
            } => {
                let kp_rp = T::ONE / positive(tau_rp);
                let kp_y = T::ONE / positive(tau_yaw);
                let tb = positive(tau_bias);
                Self {
                    accel_scale: -(T::ONE / T::lit(archytas_math::STANDARD_GRAVITY)),
                    inv_gravity: T::ONE,
                    inv_band,
                    accel_range2,
                    max_tilt: p.max_tilt_error,
                    inv_tau_lp,
                    max_int: p.integrate_max_error,
                    kp_rp,
                    ki_rp: kp_rp / tb,
                    kp_y,
                    ki_y: kp_y / tb,
                    ki_per_second: true,
                    dip_tol_cos,
                    dip_tol_sin,
                }
            }
        }
    }
}

/// Whether `v` is finite and not (nearly) zero, without a square root or division: the
/// squared norm is finite and above `ε³` (as [`Vector3::try_normalize`] requires).
#[inline]
fn usable<T: Real>(v: Vector3<T>) -> bool {
    usable_norm2(v).is_some()
}

/// [`usable`], returning the squared norm of a usable vector (so callers need not recompute it).
#[inline]
fn usable_norm2<T: Real>(v: Vector3<T>) -> Option<T> {
    let n2 = v.norm_squared();
    (v.is_finite() && n2.is_finite() && n2 > T::EPSILON * T::EPSILON * T::EPSILON).then_some(n2)
}

/// Per-step factors that depend only on `dt` (and the parameters): recomputed when `dt`
/// changes, not every step. Each is the very expression the step used to evaluate, so the
/// results are unchanged to the bit.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct StepCoeffs<T> {
    /// The `dt` these were computed for (0: none yet).
    dt: T,
    /// Integral gains of this step (`ki · dt`, or `ki` per step with seed gains).
    ki_rp: T,
    ki_y: T,
    /// Low-pass factor `min(dt/τ, 1)`, and with the boost `min(dt/τ · boost, 1)`.
    lp: T,
    lp_boosted: T,
    /// Decay of the held course error, `max(1 − kp_y·dt, 0)`, unboosted and boosted.
    decay: T,
    decay_boosted: T,
}

impl<T: Real> StepCoeffs<T> {
    fn new(k: &Coeffs<T>, boost: T, dt: T) -> Self {
        let (ki_rp, ki_y) = if k.ki_per_second {
            (k.ki_rp * dt, k.ki_y * dt)
        } else {
            (k.ki_rp, k.ki_y)
        };
        Self {
            dt,
            ki_rp,
            ki_y,
            lp: (dt * k.inv_tau_lp).min(T::ONE),
            lp_boosted: (dt * k.inv_tau_lp * boost).min(T::ONE),
            decay: (T::ONE - k.kp_y * dt).max(T::ZERO),
            decay_boosted: (T::ONE - k.kp_y * boost * dt).max(T::ZERO),
        }
    }
}

/// The learned magnetic reference (field norm and sine of the dip).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct MagReference<T> {
    /// Remaining learning time, s (< 0 once learned; the reference is unset before the first
    /// sample).
    learn_left: T,
    started: bool,
    learned: bool,
    sum_norm: T,
    sum_down: T,
    count: T,
    norm: T,
    sin_dip: T,
    /// Band on `sin(dip)`.
    sin_lo: T,
    sin_hi: T,
    /// Their squares (the accept test's `c²`, computed once).
    sin_lo2: T,
    sin_hi2: T,
    /// Time since the last accepted sample, s.
    rejected_for: T,
    /// Band on the squared norm.
    norm2_lo: T,
    norm2_hi: T,
}

/// The seed's DCM filter (seed §5) with optional improvements; see the crate docs.
#[derive(Clone, Debug)]
pub struct Dcm<T: Real> {
    params: DcmParams<T>,
    k: Coeffs<T>,
    dcm: Matrix3<T>,
    omega_i: Vector3<T>,
    omega_p: Vector3<T>,
    error_rp: Vector3<T>,
    error_course: T,
    accel_weight: T,
    /// Low-passed accelerometer in the estimated earth frame, north and east components (the
    /// only ones the error uses; internal units); `None` until the first sample.
    accel_earth: Option<(T, T)>,
    /// Held heading (cos h, sin h) for [`YawSource::Heading`].
    heading_cs: (T, T),
    /// Held course error for [`YawSource::Horizontal`].
    held_course: T,
    /// Remaining hold time of the heading / course error, s (≤ 0: none).
    hold_left: T,
    ground_speed: Option<T>,
    init_left: T,
    boost_left: T,
    aligned: bool,
    yaw_aligned: bool,
    mag_ref: MagReference<T>,
    flags: UpdateFlags,
    /// |ω·dt|² of the last propagation (second order only).
    last_step2: T,
    /// Whether the last step skipped `Normalize` (second order only).
    skipped_normalize: bool,
    /// Factors of the last `dt`.
    sk: StepCoeffs<T>,
}

impl<T: Real> Dcm<T> {
    /// A filter with these parameters, level and heading north until aligned.
    pub fn new(params: DcmParams<T>) -> Self {
        let mut f = Self {
            params,
            k: Coeffs::new(&params),
            dcm: Matrix3::identity(),
            omega_i: Vector3::zeros(),
            omega_p: Vector3::zeros(),
            error_rp: Vector3::zeros(),
            error_course: T::ZERO,
            accel_weight: T::ZERO,
            accel_earth: None,
            heading_cs: (T::ONE, T::ZERO),
            held_course: T::ZERO,
            hold_left: T::ZERO,
            ground_speed: None,
            init_left: T::ZERO,
            boost_left: T::ZERO,
            aligned: false,
            yaw_aligned: false,
            mag_ref: MagReference::default(),
            flags: UpdateFlags::NONE,
            last_step2: T::ZERO,
            skipped_normalize: false,
            sk: StepCoeffs::default(),
        };
        f.reset();
        f
    }
    /// The seed preset ([`DcmParams::seed`]).
    pub fn seed() -> Self {
        Self::new(DcmParams::seed())
    }
    /// The BROAD-tuned preset ([`DcmParams::tuned`]).
    pub fn tuned() -> Self {
        Self::new(DcmParams::tuned())
    }
    /// The parameters.
    pub fn params(&self) -> &DcmParams<T> {
        &self.params
    }
    /// Replaces the parameters (state kept).
    pub fn set_params(&mut self, params: DcmParams<T>) {
        self.params = params;
        self.k = Coeffs::new(&params);
        self.sk = StepCoeffs::default();
    }
    /// Sets the DCM (body → NED); re-orthonormalised. Ignored (returns `false`) if degenerate.
    pub fn set_dcm(&mut self, dcm: Matrix3<T>) -> bool {
        match dcm.orthonormalize() {
            Some(r) => {
                self.dcm = r;
                self.aligned = true;
                self.yaw_aligned = true;
                true
            }
            None => false,
        }
    }
    /// Ground speed along the body x axis, m/s (GPS), for the seed's `Accel_Adjust`
    /// centripetal compensation: `f_y −= v·ω_z`, `f_z += v·ω_y` (in the seed's gravity
    /// convention `a_y += v·ω_z`, `a_z −= v·ω_y`). `None` (default): no compensation.
    pub fn set_ground_speed(&mut self, speed: Option<T>) {
        self.ground_speed = speed.filter(|v| v.is_finite());
    }
    /// Supplies a course (rad, 0 = north, positive toward east), e.g. a GPS course over
    /// ground, as the yaw reference instead of the magnetometer. It is held like a compass
    /// heading ([`DcmParams::heading_hold`]). Non-finite input is ignored (returns `false`).
    pub fn set_course(&mut self, course: T) -> bool {
        if !course.is_finite() {
            return false;
        }
        let (c, s) = (course.cos(), course.sin());
        match self.params.yaw_source {
            YawSource::Heading => self.heading_cs = (c, s),
            YawSource::Horizontal => {
                // sin(course − ψ) from the heading of the body x axis, (R₀₀, R₁₀).
                let (r00, r10) = (self.dcm.m[0][0], self.dcm.m[1][0]);
                let n = (r00 * r00 + r10 * r10).sqrt();
                let defined = n > T::lit(1e-3);
                if !defined {
                    return false;
                }
                self.held_course = (r00 * s - r10 * c) / n;
            }
        }
        self.hold_left = self.params.heading_hold;
        true
    }

    /// The integrator `Ω_I` (rad/s, body frame), added to the gyro: the negated gyro-bias
    /// estimate.
    pub fn integrator(&self) -> Vector3<T> {
        self.omega_i
    }
    /// The gyro-bias estimate, rad/s (body frame): `−Ω_I`.
    pub fn gyro_bias(&self) -> Vector3<T> {
        -self.omega_i
    }
    /// The proportional correction `Ω_P` of the last update, rad/s (body frame).
    pub fn correction(&self) -> Vector3<T> {
        self.omega_p
    }
    /// The roll/pitch error `a × row₂` of the last update (internal accelerometer units: counts
    /// with seed gains, g otherwise).
    pub fn error_roll_pitch(&self) -> Vector3<T> {
        self.error_rp
    }
    /// The course error of the last update (≈ sine of the heading error; 0 without heading).
    pub fn error_course(&self) -> T {
        self.error_course
    }
    /// The yaw error vector `row₂ · e_c` of the last update (body frame).
    pub fn error_yaw(&self) -> Vector3<T> {
        self.dcm.row(2) * self.error_course
    }
    /// The accelerometer weight of the last update, `clamp(1 − 2|1 − |a|/g|, 0, 1)`.
    pub fn accel_weight(&self) -> T {
        self.accel_weight
    }
    /// The flags of the last update.
    pub fn last_flags(&self) -> UpdateFlags {
        self.flags
    }
    /// Whether the last update ignored the magnetometer (disturbance or undefined heading).
    pub fn mag_ignored(&self) -> bool {
        self.flags.contains(UpdateFlags::MAG_IGNORED)
    }
    /// Whether the last update ignored the accelerometer (weight 0 or rejected sample).
    pub fn accel_ignored(&self) -> bool {
        self.flags
            .intersects(UpdateFlags::ACCEL_IGNORED | UpdateFlags::ACCEL_REJECTED)
    }
    /// The held heading (rad, 0 = north, toward east) for [`YawSource::Heading`], if any.
    pub fn heading(&self) -> Option<T> {
        if self.params.yaw_source == YawSource::Heading && self.hold_left > T::ZERO {
            Some(self.heading_cs.1.atan2(self.heading_cs.0))
        } else {
            None
        }
    }
    /// The learned magnetic reference `(norm, dip in rad)`, once learned.
    pub fn mag_reference(&self) -> Option<(T, T)> {
        if self.mag_ref.learned {
            Some((self.mag_ref.norm, self.mag_ref.sin_dip.asin_clamped()))
        } else {
            None
        }
    }

    /// The TRIAD alignment: row 2 = gravity direction, row 1 = down × field, row 0 = east ×
    /// down; without a field, or with one within 0.06° of the vertical (no usable horizontal
    /// part: the heading would be rounding noise), heading 0 (body x projected on the horizontal
    /// is north).
    fn align(&mut self, down: Vector3<T>, mag: Option<Vector3<T>>) -> bool {
        let Some(d) = down.try_normalize() else {
            return false;
        };
        // d × v, unit and exactly ⊥ d, when v has a usable part across d (|d × v| ≥ 1e-3 |v|):
        // a nearly parallel v leaves a cross product of rounding errors, not ⊥ d once scaled up.
        let across = |v: Vector3<T>| {
            let c = d.cross(v);
            let (c2, limit) = (c.norm_squared(), T::lit(1e-6) * v.norm_squared());
            if c2.is_nan() || c2 < limit {
                return None;
            }
            let c = c - d * c.dot(d);
            c.try_normalize()
        };
        let from_mag = mag.and_then(across);
        let Some(east) = from_mag
            .or_else(|| across(Vector3::x_axis()))
            .or_else(|| across(Vector3::z_axis()))
        else {
            return false;
        };
        let north = east.cross(d);
        self.dcm = Matrix3::from_rows(north, east, d);
        self.aligned = true;
        self.yaw_aligned = from_mag.is_some();
        true
    }

    /// Magnetic-disturbance check; `true` if the sample may be used.
    fn mag_accepted(&mut self, m: Vector3<T>, n2: T, dt: T) -> bool {
        let Some(rej) = self.params.mag_rejection else {
            return true;
        };
        let r = &mut self.mag_ref;
        let down = m.dot(self.dcm.row(2));
        if !r.learned {
            let norm = n2.sqrt();
            if !r.started {
                r.started = true;
                r.learn_left = rej.learn_time;
            }
            r.sum_norm += norm;
            r.sum_down += down;
            r.count += T::ONE;
            r.learn_left -= dt;
            if r.learn_left <= T::ZERO {
                r.norm = r.sum_norm / r.count;
                let s = (r.sum_down / r.sum_norm).clamp(-T::ONE, T::ONE);
                let c = (T::ONE - s * s).max(T::ZERO).sqrt();
                r.sin_dip = s;
                let (tc, ts) = (self.k.dip_tol_cos, self.k.dip_tol_sin);
                // sin(dip ∓ tol), or no bound where dip ∓ tol passes ∓90° (cos < 0).
                r.sin_lo = if c * tc + s * ts < T::ZERO {
                    -T::TWO
                } else {
                    s * tc - c * ts
                };
                r.sin_hi = if c * tc - s * ts < T::ZERO {
                    T::TWO
                } else {
                    s * tc + c * ts
                };
                r.sin_lo2 = r.sin_lo * r.sin_lo;
                r.sin_hi2 = r.sin_hi * r.sin_hi;
                let lo = (r.norm * (T::ONE - rej.norm_tolerance)).max(T::ZERO);
                let hi = r.norm * (T::ONE + rej.norm_tolerance);
                r.norm2_lo = lo * lo;
                r.norm2_hi = hi * hi;
                r.learned = true;
            }
            return true;
        }
        // |m| within the band and sin_lo·|m| ≤ m·row₂ ≤ sin_hi·|m|, without the square root.
        let norm_ok = n2 >= r.norm2_lo && n2 <= r.norm2_hi;
        let d2 = down * down;
        let above = |c: T, c2: T| {
            if c >= T::ZERO {
                down >= T::ZERO && d2 >= c2 * n2
            } else {
                down >= T::ZERO || d2 <= c2 * n2
            }
        };
        let below = |c: T, c2: T| {
            if c >= T::ZERO {
                down <= T::ZERO || d2 <= c2 * n2
            } else {
                down <= T::ZERO && d2 >= c2 * n2
            }
        };
        let dip_ok = above(r.sin_lo, r.sin_lo2) && below(r.sin_hi, r.sin_hi2);
        if norm_ok && dip_ok {
            r.rejected_for = T::ZERO;
            true
        } else {
            r.rejected_for += dt;
            if r.rejected_for > rej.relearn_after {
                *r = MagReference::default();
            }
            false
        }
    }

    /// The compass step, before propagation (the seed computes the heading from the previous
    /// step's roll and pitch).
    /// Returns the sample when it is to be used after propagation ([`YawSource::Horizontal`]).
    #[cfg_attr(target_arch = "avr", inline(never))]
    fn compass(&mut self, m: Vector3<T>, dt: T, flags: &mut UpdateFlags) -> Option<(Vector3<T>, T)> {
        let Some(n2) = usable_norm2(m) else {
            flags.insert(UpdateFlags::MAG_REJECTED);
            return None;
        };
        if self.params.align_on_start && self.aligned && !self.yaw_aligned {
            let d = self.dcm.row(2);
            self.align(d, Some(m));
        }
        if !self.mag_accepted(m, n2, dt) {
            flags.insert(UpdateFlags::MAG_IGNORED | UpdateFlags::MAG_DISTURBED);
            return None;
        }
        let r = &self.dcm.m;
        match self.params.yaw_source {
            YawSource::Heading => {
                // Seed §6.3 with cos/sin of roll and pitch taken from row 2 (sin θ = −R₂₀,
                // cos θ sin φ = R₂₁, cos θ cos φ = R₂₂), both terms scaled by cos θ ≥ 0.
                let (r20, r21, r22) = (r[2][0], r[2][1], r[2][2]);
                let mag_x = m.x * (T::ONE - r20 * r20) - r20 * (m.y * r21 + m.z * r22);
                let mag_y = m.y * r22 - m.z * r21;
                let h2 = mag_x * mag_x + mag_y * mag_y;
                let defined = h2 > T::lit(1e-12) * n2 && h2.is_finite();
                if !defined {
                    flags.insert(UpdateFlags::MAG_IGNORED);
                    return None;
                }
                let inv = T::ONE / h2.sqrt();
                self.heading_cs = (mag_x * inv, -mag_y * inv);
                self.hold_left = self.params.heading_hold;
                None
            }
            // Computed after propagation, from the new DCM.
            YawSource::Horizontal => Some((m, n2)),
        }
    }

    /// The seed's `Matrix_update` (and `Accel_adjust` with a ground speed): `ω = gyro + Ω_I
    /// (+ Ω_P)`, `R ← R + R·[ω·dt]ₓ`, i.e. each row `rᵢ ← rᵢ + rᵢ × (ω·dt)`. Returns the
    /// accelerometer vector, centripetal-compensated when a ground speed is set.
    #[cfg_attr(target_arch = "avr", inline(never))]
    ///
    /// The propagated matrix is returned, not stored (`self.dcm` stays the previous one until
    /// `Normalize` accepts the new one). Its row 2 is only computed when this step may skip
    /// `Normalize`: otherwise `Normalize` rebuilds it as `row₀ × row₁` without reading it, and
    /// row 2 is left as it was.
    fn matrix_update(
        &mut self,
        gyro: Vector3<T>,
        dt: T,
        accel: Option<Vector3<T>>,
    ) -> (Matrix3<T>, Option<Vector3<T>>) {
        let omega = gyro + self.omega_i;
        let accel = match (accel, self.ground_speed) {
            (Some(mut a), Some(v)) => {
                // Accel_adjust: a_y += Accel_Scale(v·Ω_z), a_z −= Accel_Scale(v·Ω_y).
                let s = -self.k.accel_scale;
                a.y += v * omega.z * s;
                a.z -= v * omega.y * s;
                Some(a)
            }
            (a, _) => a,
        };
        let w = if self.params.corrected {
            omega + self.omega_p
        } else {
            gyro
        };
        let v = w * dt;
        let r0 = self.dcm.row(0);
        let r1 = self.dcm.row(1);
        let r2 = self.dcm.row(2);
        let dcm = match self.params.integration {
            // Row 2 is rebuilt by `Normalize` (never skipped with this integration).
            Integration::Seed => Matrix3::from_rows(r0 + r0.cross(v), r1 + r1.cross(v), r2),
            Integration::SecondOrder => {
                let s2 = v.norm_squared();
                self.last_step2 = s2;
                let half_v = v * T::HALF;
                let step = |r: Vector3<T>| {
                    let c = r.cross(v);
                    r + c + c.cross(half_v)
                };
                let r2 = if self.may_skip_normalize() { step(r2) } else { r2 };
                Matrix3::from_rows(step(r0), step(r1), r2)
            }
            Integration::Exact => self.dcm.integrate_exact(w, dt),
        };
        (dcm, accel)
    }

    /// The accelerometer weight `clamp(1 − |1 − |a|/g| / band, 0, 1)` of an internal vector `a`.
    #[inline]
    fn weight(&self, a: Vector3<T>) -> T {
        let magnitude = a.dot(a).sqrt() * self.k.inv_gravity;
        (T::ONE - self.k.inv_band * (T::ONE - magnitude).abs()).clamp(T::ZERO, T::ONE)
    }

    /// Whether the step just propagated may skip `Normalize` (second order only): a
    /// second-order step below 0.01 rad is orthonormal to |ω dt|⁴/4 < 3e-9, so every other such
    /// step skips it (if the matrix is finite).
    #[inline]
    fn may_skip_normalize(&self) -> bool {
        self.params.integration == Integration::SecondOrder && !self.skipped_normalize && self.last_step2 < T::lit(1e-4)
    }

    /// The seed's `Normalize` with its repair ([`Matrix3::renormalize_repaired`], the one
    /// shared with [`SeedDcm`]), keeping the previous DCM if the result is not finite. Reads
    /// rows 0 and 1 of `dcm` only.
    #[cfg_attr(target_arch = "avr", inline(never))]
    fn normalize(&self, dcm: &Matrix3<T>) -> (Matrix3<T>, UpdateFlags) {
        match dcm.renormalize_repaired() {
            Some(r) => (r, UpdateFlags::NONE),
            None => (self.dcm, UpdateFlags::STATE_RECOVERED),
        }
    }

    /// The seed's `Drift_correction`: roll/pitch error `a × row₂` weighted by
    /// `clamp(1 − 2|1 − |a|/g|, 0, 1)`, course error from the heading (or the horizontal field),
    /// `Ω_P` and `Ω_I` updated; then the integrator bound.
    #[cfg_attr(target_arch = "avr", inline(never))]
    fn drift_correction(
        &mut self,
        dcm: Matrix3<T>,
        accel: Option<Vector3<T>>,
        mag: Option<(Vector3<T>, T)>,
        dt: T,
        flags: &mut UpdateFlags,
    ) {
        let boosted = self.init_left > T::ZERO || self.boost_left > T::ZERO;
        // Effective gains of this step (multiplications only where they change something).
        let (kp_rp, kp_y) = if boosted {
            (self.k.kp_rp * self.params.boost, self.k.kp_y * self.params.boost)
        } else {
            (self.k.kp_rp, self.k.kp_y)
        };
        let integrate = !boosted;
        if self.sk.dt != dt {
            self.sk = StepCoeffs::new(&self.k, self.params.boost, dt);
        }
        let sk = self.sk;
        let (ki_rp, ki_y) = (sk.ki_rp, sk.ki_y);
        let max_err = self.params.integrate_max_error;
        let row2 = dcm.row(2);

        // Roll and pitch.
        let mut omega_p = Vector3::zeros();
        match accel {
            Some(a) => {
                let w = self.weight(a);
                // Every accepted sample feeds the low-pass, weight 0 included: linear
                // accelerations only average out if the low-pass sees all of them (dropping
                // the samples above 3 g doubled the error on BROAD's fast translations).
                // Impossible readings (beyond `accel_range`) were rejected before.
                let e = if self.k.inv_tau_lp > T::ZERO {
                    let (r0, r1) = (dcm.row(0), dcm.row(1));
                    let (an, ae) = (r0.dot(a), r1.dot(a));
                    let (ln, le) = match self.accel_earth {
                        Some((pn, pe)) => {
                            // The start-up / recovery boost speeds the low-pass up as well.
                            let k = if boosted { sk.lp_boosted } else { sk.lp };
                            (pn + (an - pn) * k, pe + (ae - pe) * k)
                        }
                        None => (an, ae),
                    };
                    self.accel_earth = Some((ln, le));
                    r0 * le - r1 * ln
                } else {
                    a.cross(row2)
                };
                self.error_rp = e;
                let e = e.clamp_components(self.k.max_tilt);
                self.accel_weight = w;
                if w > T::ZERO {
                    omega_p = e * (kp_rp * w);
                    if integrate {
                        let ei = e.clamp_components(self.k.max_int);
                        self.omega_i += ei * (ki_rp * w);
                    }
                } else {
                    flags.insert(UpdateFlags::ACCEL_IGNORED);
                }
            }
            None => {
                self.error_rp = Vector3::zeros();
                self.accel_weight = T::ZERO;
            }
        }

        // Yaw.
        let r = &dcm.m;
        let course = match self.params.yaw_source {
            YawSource::Heading => {
                let (c, s) = self.heading_cs;
                (self.hold_left > T::ZERO).then(|| r[0][0] * s - r[1][0] * c)
            }
            YawSource::Horizontal => {
                if let Some((m, n2)) = mag {
                    let hx = dcm.row(0).dot(m);
                    let hy = dcm.row(1).dot(m);
                    let h2 = hx * hx + hy * hy;
                    if h2 > T::lit(1e-12) * n2 && h2.is_finite() {
                        self.held_course = -hy / h2.sqrt();
                        self.hold_left = self.params.heading_hold;
                    } else {
                        flags.insert(UpdateFlags::MAG_IGNORED);
                    }
                }
                (self.hold_left > T::ZERO).then_some(self.held_course)
            }
        };
        match course {
            Some(ec) => {
                let e_y = row2 * ec;
                omega_p += e_y * kp_y;
                if integrate {
                    let ei = if ec.abs() <= max_err {
                        e_y
                    } else {
                        row2 * ec.clamp(-max_err, max_err)
                    };
                    self.omega_i += ei * ki_y;
                }
                self.error_course = ec;
                if self.params.yaw_source == YawSource::Horizontal {
                    // The held error shrinks as the correction acts on it.
                    self.held_course = ec * if boosted { sk.decay_boosted } else { sk.decay };
                }
            }
            None => self.error_course = T::ZERO,
        }
        self.hold_left -= dt;
        self.omega_p = omega_p;
        let lim = self.params.bias_limit;
        self.omega_i = self.omega_i.clamp_components(lim);
    }

    /// One update; see [`Estimator::update`].
    #[cfg_attr(target_arch = "avr", inline(never))]
    fn step(&mut self, gyro: Vector3<T>, accel: Vector3<T>, mag: Option<Vector3<T>>, dt: T) -> UpdateFlags {
        let mut flags = UpdateFlags::NONE;
        if !dt_is_valid(dt, self.params.max_dt) {
            flags.insert(UpdateFlags::DT_REJECTED);
            self.flags = flags;
            return flags;
        }
        let gyro = match clamp_gyro(gyro, self.params.gyro_limit) {
            Some((g, saturated)) => {
                if saturated {
                    flags.insert(UpdateFlags::GYRO_SATURATED);
                    self.boost_left = self.boost_left.max(self.params.saturation_recovery);
                }
                Some(g)
            }
            None => {
                flags.insert(UpdateFlags::GYRO_REJECTED);
                None
            }
        };
        // Finite, not zero, and below the sensor's range: a reading beyond it cannot come
        // from the sensor and must not reach any state (a spike of 1e4 m/s² through the
        // low-pass used to knock the attitude out for minutes).
        let accel = match usable_norm2(accel) {
            Some(n2) if n2 < self.k.accel_range2 => Some(accel * self.k.accel_scale).filter(|a| a.is_finite()),
            _ => None,
        };
        if accel.is_none() {
            flags.insert(UpdateFlags::ACCEL_REJECTED);
        }
        if self.params.align_on_start && !self.aligned {
            // Only from a sample the drift correction would trust (weight > 0), not a spike.
            if let Some(a) = accel.filter(|a| self.weight(*a) > T::ZERO) {
                self.align(a, mag.filter(|m| usable(*m)));
            }
        }
        let mag = match mag {
            Some(m) => self.compass(m, dt, &mut flags),
            None => None,
        };
        if self.init_left > T::ZERO {
            flags.insert(UpdateFlags::INITIALISING);
        }
        let accel = match gyro {
            Some(g) => {
                let (dcm, a) = self.matrix_update(g, dt, accel);
                let skip = self.may_skip_normalize() && dcm.is_finite();
                self.skipped_normalize = skip;
                if skip {
                    self.dcm = dcm;
                } else {
                    let (n, f) = self.normalize(&dcm);
                    if !f.is_empty() {
                        // The previous DCM is kept; restart the low-pass from the next sample so
                        // that nothing carried over can blow the next step up again.
                        self.accel_earth = None;
                    }
                    flags.insert(f);
                    self.dcm = n;
                }
                a
            }
            None => accel,
        };
        // `self.dcm`, passed by value (kept in registers rather than re-read).
        self.drift_correction(self.dcm, accel, mag, dt, &mut flags);
        self.init_left = (self.init_left - dt).max(T::ZERO);
        self.boost_left = (self.boost_left - dt).max(T::ZERO);
        self.flags = flags;
        flags
    }
}

impl<T: Real> Estimator<T> for Dcm<T> {
    /// One step in the seed's order: compass (if `mag` is `Some`), `Matrix_update`,
    /// `Normalize`, `Drift_correction`. `mag: None` keeps the last heading (see the crate
    /// docs).
    fn update(&mut self, gyro: Vector3<T>, accel: Vector3<T>, mag: Option<Vector3<T>>, dt: T) -> UpdateFlags {
        self.step(gyro, accel, mag, dt)
    }
    fn quaternion(&self) -> UnitQuaternion<T> {
        UnitQuaternion::from_rotation_matrix(&self.dcm).unwrap_or_default()
    }
    fn dcm(&self) -> Matrix3<T> {
        self.dcm
    }
    /// The seed's `Euler_angles`: pitch = −asin(R₂₀), roll = atan2(R₂₁, R₂₂),
    /// yaw = atan2(R₁₀, R₀₀) (gimbal lock defined).
    fn euler(&self) -> EulerAngles<T> {
        self.dcm.euler_angles()
    }
    fn reset(&mut self) {
        self.dcm = Matrix3::identity();
        self.omega_i = Vector3::zeros();
        self.omega_p = Vector3::zeros();
        self.error_rp = Vector3::zeros();
        self.error_course = T::ZERO;
        self.accel_weight = T::ZERO;
        self.accel_earth = None;
        self.heading_cs = (T::ONE, T::ZERO);
        self.held_course = T::ZERO;
        self.hold_left = T::ZERO;
        self.init_left = self.params.init_time.max(T::ZERO);
        self.boost_left = T::ZERO;
        self.aligned = false;
        self.yaw_aligned = false;
        self.mag_ref = MagReference::default();
        self.flags = UpdateFlags::NONE;
        self.skipped_normalize = false;
    }
}
