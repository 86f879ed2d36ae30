//! The filter: strapdown integration, inclination and heading corrections, rest detection,
//! bias estimation, magnetic disturbance handling.

use crate::bias::BiasEstimator;
use crate::coeffs::{first_order_gain, Coefficients, LowPass2Coeffs};
use crate::params::{Params, Propagation};
use archytas_math::{
    clamp_gyro, dt_is_valid, Estimator, Matrix3, Quaternion, Real, UnitQuaternion, UpdateFlags, Vector3,
};

/// State of a 2nd-order low-pass on one vector (value `y`, scaled velocity `v = τ ẏ`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LowPassVec<T> {
    /// Filtered value.
    pub y: Vector3<T>,
    /// Scaled derivative `τ ẏ`.
    pub v: Vector3<T>,
}

impl<T: Real> LowPassVec<T> {
    #[inline]
    fn step(&mut self, u: Vector3<T>, k: &LowPass2Coeffs<T>) {
        let e = self.y - u;
        self.y = u + e * k.a + self.v * k.b;
        self.v = e * k.c + self.v * k.d;
    }
}

/// Magnetic disturbance detector state (norm in the input's unit, dip in rad, times in s).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MagState<T> {
    /// Low-passed current field norm.
    pub norm: T,
    /// Low-passed current dip angle (rad, positive down).
    pub dip: T,
    /// Reference (undisturbed) field norm; 0 until learned.
    pub ref_norm: T,
    /// Reference dip (rad).
    pub ref_dip: T,
    /// Candidate new field norm.
    pub cand_norm: T,
    /// Candidate new field dip (rad).
    pub cand_dip: T,
    /// Time (s, while moving) the candidate has been stable.
    pub cand_time: T,
    /// Time (s) since the field came back within the reference tolerances.
    pub undisturbed_time: T,
    /// Accumulated full-rejection time (s).
    pub reject_time: T,
    /// A disturbance is currently detected.
    pub disturbed: bool,
    /// Number of magnetometer corrections done (start-up gain and reference learning).
    pub count: u32,
}

/// The complete filter state: everything that evolves. Get it with [`QuatAhrs::state`], put it
/// back with [`QuatAhrs::set_state`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<T> {
    /// The attitude, body → NED: the bias-corrected gyro integrated at every sample, corrected
    /// (multiplied on the left) at the end of each block. Between corrections NED is an
    /// almost-inertial frame (only the gyro moves the estimate).
    pub q: Quaternion<T>,
    /// All heading corrections applied so far, `R_z(δ)` about the NED down axis (the 6D
    /// attitude is `R_z(δ)⁻¹ ⊗ q`).
    pub q_head: UnitQuaternion<T>,
    /// Accelerometer low-pass, NED; rotated with every correction so that it stays the same
    /// physical vector (equivalent to filtering in the strapdown frame).
    pub acc_lp: LowPassVec<T>,
    /// Low-pass of the body → NED rotation matrix (motion bias estimation), rows as vectors.
    pub r_lp: [LowPassVec<T>; 3],
    /// Low-pass of `R b̂`.
    pub rb_lp: LowPassVec<T>,
    /// Gyro bias estimator.
    pub bias: BiasEstimator<T>,
    /// Bias measurements accumulated since the last Kalman update: blocks, rest gyro sum
    /// (rad/s) and count, inclination correction angle sum (rad) and its duration (s).
    pub bias_blocks: u32,
    /// See `bias_blocks`.
    pub bias_rest_sum: Vector3<T>,
    /// See `bias_blocks`.
    pub bias_rest_n: u32,
    /// See `bias_blocks`.
    pub bias_corr_sum: Vector3<T>,
    /// See `bias_blocks`.
    pub bias_corr_time: T,
    /// Number of correction blocks done since reset (start-up).
    pub blocks: u32,
    /// Rest detection references (low-passed gyro, rad/s, and accelerometer, m/s²).
    pub rest_gyro_ref: Vector3<T>,
    /// See `rest_gyro_ref`.
    pub rest_acc_ref: Vector3<T>,
    /// Time (s) the rest conditions have held.
    pub rest_time: T,
    /// Rest detected.
    pub rest: bool,
    /// Magnetic disturbance detection.
    pub mag: MagState<T>,
    /// Latest magnetometer sample (body frame), awaiting the next correction.
    pub mag_body: Vector3<T>,
    /// The attitude when it arrived (to bring it into NED).
    pub mag_q: UnitQuaternion<T>,
    /// Whether `mag_body` is new.
    pub mag_fresh: bool,
    /// Time (s) since the last heading correction.
    pub mag_period: T,
    /// Roll and pitch aligned from a first accelerometer sample.
    aligned: bool,
    /// Heading aligned from a first magnetometer sample.
    yaw_aligned: bool,
    // Block accumulators.
    blk_n: u32,
    blk_time: T,
    gyro_n: u32,
    gyro_sum: Vector3<T>,
    gyro_dev_max: T,
    acc_n: u32,
    acc_sum_s: Vector3<T>,
    acc_sum_body: Vector3<T>,
    acc_dev_max: T,
    // Diagnostics of the last correction.
    last_acc_corr: UnitQuaternion<T>,
    last_mag_corr: T,
    last_acc_used: bool,
    last_mag_used: bool,
    mag_processed: bool,
    pending: UpdateFlags,
    status: UpdateFlags,
    mag_status: UpdateFlags,
}

impl<T: Real> State<T> {
    fn new(p0: T) -> Self {
        Self {
            q: Quaternion::identity(),
            q_head: UnitQuaternion::identity(),
            acc_lp: LowPassVec::default(),
            r_lp: [LowPassVec::default(); 3],
            rb_lp: LowPassVec::default(),
            bias: BiasEstimator::new(p0),
            bias_blocks: 0,
            bias_rest_sum: Vector3::zeros(),
            bias_rest_n: 0,
            bias_corr_sum: Vector3::zeros(),
            bias_corr_time: T::ZERO,
            blocks: 0,
            rest_gyro_ref: Vector3::zeros(),
            rest_acc_ref: Vector3::zeros(),
            rest_time: T::ZERO,
            rest: false,
            mag: MagState::default(),
            mag_body: Vector3::zeros(),
            mag_q: UnitQuaternion::identity(),
            mag_fresh: false,
            mag_period: T::ZERO,
            aligned: false,
            yaw_aligned: false,
            blk_n: 0,
            blk_time: T::ZERO,
            gyro_n: 0,
            gyro_sum: Vector3::zeros(),
            gyro_dev_max: T::ZERO,
            acc_n: 0,
            acc_sum_s: Vector3::zeros(),
            acc_sum_body: Vector3::zeros(),
            acc_dev_max: T::ZERO,
            last_acc_corr: UnitQuaternion::identity(),
            last_mag_corr: T::ZERO,
            last_acc_used: false,
            last_mag_used: false,
            mag_processed: false,
            pending: UpdateFlags::NONE,
            status: UpdateFlags::INITIALISING,
            mag_status: UpdateFlags::NONE,
        }
    }
}

/// What the filter is doing, for a user who wants to know why (all angles in degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Internals<T> {
    /// Rest detected.
    pub rest: bool,
    /// Still in the start-up (fast alignment) phase.
    pub initialising: bool,
    /// The last correction block had an accelerometer sample and used it.
    pub acc_used: bool,
    /// The last heading correction used the magnetometer (no disturbance rejection).
    pub mag_used: bool,
    /// A magnetic disturbance is detected.
    pub mag_disturbed: bool,
    /// Gyro bias estimate (rad/s, body frame).
    pub bias: Vector3<T>,
    /// Its 1σ uncertainty on the least certain axis (rad/s).
    pub bias_sigma: T,
    /// Angle of the last inclination correction (deg).
    pub acc_correction_deg: T,
    /// Angle of the last heading correction (deg, signed).
    pub mag_correction_deg: T,
    /// Heading offset between the 6D and 9D estimates (deg).
    pub heading_offset_deg: T,
    /// Current field norm (input unit) and dip (deg), low-passed.
    pub mag_norm: T,
    /// See `mag_norm`.
    pub mag_dip_deg: T,
    /// Reference field norm and dip (deg).
    pub mag_ref_norm: T,
    /// See `mag_ref_norm`.
    pub mag_ref_dip_deg: T,
}

/// The quaternion AHRS. See the crate documentation.
#[derive(Clone, Debug)]
pub struct QuatAhrs<T> {
    params: Params<T>,
    coeffs: Coefficients<T>,
    state: State<T>,
}

/// `exp([0, θ/2])` for a rotation vector θ (rad): Taylor polynomials for |θ| < 0.1 rad (error
/// below 3e-11, under f32 rounding and 1e-4 of a gyro's noise per step in f64), trigonometric
/// above.
#[inline]
fn exp_map<T: Real>(theta: Vector3<T>) -> Quaternion<T> {
    let a2 = theta.norm_squared();
    let (c, s) = if a2 < T::lit(0.01) {
        (
            T::ONE - a2 * (T::lit(1.0 / 8.0) - a2 * T::lit(1.0 / 384.0)),
            T::HALF - a2 * (T::lit(1.0 / 48.0) - a2 * T::lit(1.0 / 3840.0)),
        )
    } else {
        let a = a2.sqrt();
        let h = a * T::HALF;
        (h.cos(), h.sin() / a)
    };
    Quaternion::new(c, theta.x * s, theta.y * s, theta.z * s)
}

/// A magnetometer sample is usable if its squared norm is finite and not tiny (no square root
/// on the per-sample path). Fields beyond ~1e19 (f32) or ~1e154 (f64) in any unit are rejected.
#[inline]
fn usable_field<T: Real>(m: Vector3<T>) -> bool {
    let n2 = m.norm_squared();
    n2.is_finite() && n2 > T::EPSILON * T::EPSILON * T::EPSILON
}

/// `atan2(y, x)` without libm: octant reduction and an odd 11th-order minimax polynomial for
/// `atan` on [0, 1]. Absolute error below 2e-5 rad (0.001°), ample for a heading correction
/// that is low-passed over seconds and for a disturbance threshold. `(0, 0)` gives 0.
#[inline]
pub(crate) fn atan2_fast<T: Real>(y: T, x: T) -> T {
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ax < ay { (ax, ay) } else { (ay, ax) };
    if !(hi > T::ZERO) {
        return T::ZERO;
    }
    let a = lo / hi;
    let s = a * a;
    let mut r = a
        * (T::lit(0.999_977_26)
            + s * (T::lit(-0.332_623_47)
                + s * (T::lit(0.193_543_46)
                    + s * (T::lit(-0.116_432_87) + s * (T::lit(0.052_653_32) + s * T::lit(-0.011_721_20))))));
    if ay > ax {
        r = T::FRAC_PI_2 - r;
    }
    if x < T::ZERO {
        r = T::PI - r;
    }
    if y < T::ZERO {
        -r
    } else {
        r
    }
}

/// `q_head` turned by `step` (rad) about the NED down axis: exact for large steps, a
/// first-order step renormalised (error O(step³)) for small ones.
#[cfg(test)]
fn turn_heading<T: Real>(q: &UnitQuaternion<T>, step: T) -> UnitQuaternion<T> {
    renormalized(heading_turn(step) * q.quaternion()).unwrap_or(*q)
}

/// The turn by `step` (rad) about the NED down axis, not yet renormalised (the corrections
/// renormalise it and its product with `q_head` as `turn_heading` does).
#[inline]
fn heading_turn<T: Real>(step: T) -> Quaternion<T> {
    let h = step * T::HALF;
    if h.abs() < T::lit(0.01) {
        // cos h ≈ 1 − h²/2, sin h ≈ h − h³/6: error below 1e-11.
        Quaternion::new(
            T::ONE - h * h * T::HALF,
            T::ZERO,
            T::ZERO,
            h * (T::ONE - h * h / T::lit(6.0)),
        )
    } else {
        Quaternion::new(h.cos(), T::ZERO, T::ZERO, h.sin())
    }
}

/// `q` applied to `v`: to first order (`v + 2 u × v`, error O(|u|²)) when the rotation is below
/// 0.6°, exactly otherwise. For the per-block corrections, which are tiny after start-up.
#[inline]
fn rotate_small<T: Real>(q: &UnitQuaternion<T>, v: Vector3<T>) -> Vector3<T> {
    let u = q.quaternion().vector();
    if u.norm_squared() < T::lit(2.5e-5) && q.quaternion().w > T::ZERO {
        v + u.cross(v) * T::TWO
    } else {
        q.rotate(v)
    }
}

/// A product of unit quaternions brought back to unit norm by one Newton step (no square root;
/// exact to rounding when `|q|` is within 1e-3 of 1), or by a full normalisation otherwise.
#[inline]
fn renormalized<T: Real>(q: Quaternion<T>) -> Option<UnitQuaternion<T>> {
    let n2 = q.norm_squared();
    if (n2 - T::ONE).abs() < T::lit(1e-3) {
        Some(UnitQuaternion::new_unchecked(q.scale((T::lit(3.0) - n2) * T::HALF)))
    } else {
        UnitQuaternion::try_new(q)
    }
}

/// The gain of a first-order filter for `period`: the precomputed one when `period` is the
/// nominal block duration, else computed.
#[inline]
fn block_gain<T: Real>(period: T, nominal: T, precomputed: T, tau: T) -> T {
    if (period - nominal).abs() <= nominal * T::lit(1e-3) {
        precomputed
    } else {
        first_order_gain(period, tau)
    }
}

/// A count as a real, without going through f64 (no soft-float f64 on the f32 path on AVR).
/// Exact up to 2²⁴; the counts here are block lengths and start-up counters, far below.
#[inline(always)]
pub(crate) fn count<T: Real>(n: u32) -> T {
    T::from_f32(n as f32)
}

/// `1 / n`, from the coefficients for a full block (the usual case, no division).
#[inline(always)]
fn recip_count<T: Real>(n: u32, k: &Coefficients<T>) -> T {
    if n == k.block_len {
        k.inv_block_len
    } else {
        T::ONE / count::<T>(n)
    }
}

/// The rotation matrix of a unit quaternion as three row vectors.
#[inline]
fn rows<T: Real>(q: &UnitQuaternion<T>) -> [Vector3<T>; 3] {
    let m = q.to_rotation_matrix();
    [m.row(0), m.row(1), m.row(2)]
}

impl<T: Real> QuatAhrs<T> {
    /// A filter with parameters `params` for a nominal sample period `dt` (s). A non-positive or
    /// non-finite `dt` falls back to 0.01 s until the first valid update.
    pub fn new(params: Params<T>, dt: T) -> Self {
        let dt = if dt_is_valid(dt, params.max_dt) {
            dt
        } else {
            T::lit(0.01)
        };
        let coeffs = Coefficients::new(&params, dt);
        Self {
            params,
            coeffs,
            state: State::new(coeffs.bias_p0),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &Params<T> {
        &self.params
    }
    /// Replaces the parameters (state kept) and recomputes the coefficients.
    pub fn set_params(&mut self, params: Params<T>) {
        self.params = params;
        self.coeffs = Coefficients::new(&self.params, self.coeffs.dt);
    }
    /// The derived coefficients.
    pub fn coefficients(&self) -> &Coefficients<T> {
        &self.coeffs
    }
    /// The complete state.
    pub fn state(&self) -> &State<T> {
        &self.state
    }
    /// Replaces the state (e.g. one saved earlier with [`state`](Self::state)).
    pub fn set_state(&mut self, state: State<T>) {
        self.state = state;
    }

    /// Gyro bias estimate (rad/s, body frame) and its 1σ uncertainty (rad/s).
    pub fn bias(&self) -> (Vector3<T>, T) {
        (self.state.bias.bias, self.state.bias.sigma())
    }
    /// Sets the bias estimate (rad/s) and its 1σ uncertainty (rad/s).
    pub fn set_bias(&mut self, bias: Vector3<T>, sigma: T) {
        if bias.is_finite() && sigma.is_finite() {
            let v = sigma.squared();
            self.state.bias.bias = bias;
            self.state.bias.p = Matrix3::from_diagonal(Vector3::new(v, v, v));
        }
    }
    /// Whether rest is detected.
    pub fn rest_detected(&self) -> bool {
        self.state.rest
    }
    /// Whether a magnetic disturbance is detected.
    pub fn mag_disturbed(&self) -> bool {
        self.state.mag.disturbed
    }

    /// Diagnostics (angles in degrees).
    pub fn internals(&self) -> Internals<T> {
        let s = &self.state;
        Internals {
            rest: s.rest,
            initialising: s.blocks < self.coeffs.startup_blocks,
            acc_used: s.last_acc_used,
            mag_used: s.last_mag_used,
            mag_disturbed: s.mag.disturbed,
            bias: s.bias.bias,
            bias_sigma: s.bias.sigma(),
            acc_correction_deg: s.last_acc_corr.angle().to_degrees(),
            mag_correction_deg: s.last_mag_corr.to_degrees(),
            heading_offset_deg: (T::TWO * s.q_head.quaternion().z.atan2(s.q_head.quaternion().w)).to_degrees(),
            mag_norm: s.mag.norm,
            mag_dip_deg: s.mag.dip.to_degrees(),
            mag_ref_norm: s.mag.ref_norm,
            mag_ref_dip_deg: s.mag.ref_dip.to_degrees(),
        }
    }

    /// The attitude as a unit quaternion.
    #[inline]
    fn attitude(&self) -> UnitQuaternion<T> {
        match self.params.propagation {
            Propagation::Exact => UnitQuaternion::new_unchecked(self.state.q),
            Propagation::Seed => UnitQuaternion::try_new(self.state.q).unwrap_or_default(),
        }
    }

    /// The raw attitude quaternion's norm `|q|` (1 up to rounding in exact mode; kept near 1
    /// by the ε term of eq. 3.26–3.27 in seed mode).
    pub fn strapdown_norm(&self) -> T {
        self.state.q.norm()
    }

    /// The 6D attitude (body → NED up to heading): gyro and accelerometer only.
    pub fn quaternion_6d(&self) -> UnitQuaternion<T> {
        self.state.q_head.inverse() * self.attitude()
    }

    /// Gyroscope step: `gyro` body rate (rad/s), `dt` (s) since the previous sample. Runs the
    /// pending correction block first when it is complete. Call before
    /// [`update_acc`](Self::update_acc) and [`update_mag`](Self::update_mag) of the same sample.
    pub fn update_gyro(&mut self, gyro: Vector3<T>, dt: T) -> UpdateFlags {
        if !dt_is_valid(dt, self.params.max_dt) {
            return UpdateFlags::DT_REJECTED;
        }
        let mut flags = UpdateFlags::NONE;
        let rel = (dt - self.coeffs.dt).abs();
        if rel > self.coeffs.dt_tol {
            self.correct();
            self.coeffs = Coefficients::new(&self.params, dt);
            flags = core::mem::take(&mut self.state.pending);
        } else if self.state.blk_n >= self.coeffs.block_len {
            self.correct();
            flags = core::mem::take(&mut self.state.pending);
        }
        let s = &mut self.state;
        s.blk_n += 1;
        s.blk_time += dt;
        let Some((g, saturated)) = clamp_gyro(gyro, self.params.gyro_range) else {
            s.gyro_dev_max = T::MAX;
            flags.insert(UpdateFlags::GYRO_REJECTED);
            return flags;
        };
        if saturated {
            flags.insert(UpdateFlags::GYRO_SATURATED);
            s.gyro_dev_max = T::MAX;
        } else {
            let d = (g - s.rest_gyro_ref).norm_squared();
            if d > s.gyro_dev_max {
                s.gyro_dev_max = d;
            }
        }
        s.gyro_n += 1;
        s.gyro_sum += g;
        let w = g - s.bias.bias;
        match self.params.propagation {
            Propagation::Exact => {
                let mut q = s.q * exp_map(w * dt);
                // One Newton step towards |q| = 1 (no square root): q (3 − |q|²) / 2. In f32 every
                // 4th sample (a product of unit quaternions is off by ≤ 1e-7, so |q| stays within
                // 4e-7 of 1); in f64 rounding is 1e-16 per product and the step at the end of each
                // block suffices.
                if T::EPSILON > T::lit(1e-10) && s.blk_n % 4 == 0 {
                    q = q.scale((T::lit(3.0) - q.norm_squared()) * T::HALF);
                }
                // One test for all four components (a non-finite one makes the sum non-finite).
                if (q.w + q.x + q.y + q.z).is_finite() {
                    s.q = q;
                } else {
                    flags.insert(UpdateFlags::STATE_RECOVERED);
                }
            }
            Propagation::Seed => {
                let q = s.q.integrate_seed(w, dt);
                let n2 = q.norm_squared();
                if n2.is_finite() && n2 > T::lit(0.25) && n2 < T::lit(4.0) {
                    s.q = q;
                } else {
                    // A step far too large for a first-order scheme: fall back to the exact one.
                    let q = UnitQuaternion::try_new(s.q).unwrap_or_default().integrate(w, dt);
                    s.q = q.quaternion();
                    flags.insert(UpdateFlags::STATE_RECOVERED);
                }
            }
        }
        flags
    }

    /// Accelerometer step: specific force (m/s², body frame). May be skipped on some samples.
    pub fn update_acc(&mut self, acc: Vector3<T>) -> UpdateFlags {
        // One squared norm, no square root: NaN fails both comparisons.
        let n2 = acc.norm_squared();
        if !(n2 > T::EPSILON * T::EPSILON && n2 < self.coeffs.acc_max_sq) {
            return UpdateFlags::ACCEL_REJECTED;
        }
        if !self.state.aligned {
            self.align_tilt(acc, n2);
        }
        let q = self.attitude();
        let s = &mut self.state;
        let d = (acc - s.rest_acc_ref).norm_squared();
        if d > s.acc_dev_max {
            s.acc_dev_max = d;
        }
        s.acc_n += 1;
        s.acc_sum_body += acc;
        s.acc_sum_s += q.rotate(acc);
        UpdateFlags::NONE
    }

    /// Magnetometer step: field in the body frame (any unit). May arrive at a lower rate.
    pub fn update_mag(&mut self, mag: Vector3<T>) -> UpdateFlags {
        if !usable_field(mag) {
            return UpdateFlags::MAG_REJECTED;
        }
        if self.state.aligned && !self.state.yaw_aligned && self.state.mag.count == 0 {
            self.align_heading(mag);
        }
        // Only a copy here; normalisation and rotation run once per correction block.
        self.state.mag_q = self.attitude();
        let s = &mut self.state;
        s.mag_body = mag;
        s.mag_fresh = true;
        UpdateFlags::NONE
    }

    /// Initial alignment, roll and pitch, from the first valid accelerometer sample (squared
    /// norm `n2`): the shortest rotation taking the measured "up" to NED up, `(0, 0, −1)`. The
    /// first correction block then starts from it (the first output is aligned, not the
    /// identity).
    fn align_tilt(&mut self, acc: Vector3<T>, n2: T) {
        let a = acc * (T::ONE / n2.sqrt());
        let w = T::ONE - a.z;
        let dq = if w > T::lit(1e-6) {
            Quaternion::new(w, -a.y, a.x, T::ZERO)
        } else {
            Quaternion::new(T::ZERO, T::ONE, T::ZERO, T::ZERO)
        };
        if let Some(q) = UnitQuaternion::try_new(dq) {
            self.state.q = q.quaternion();
            self.state.aligned = true;
        }
    }

    /// Initial heading from the first magnetometer sample after the tilt alignment: the turn
    /// about NED down that points the horizontal field north (applied to `q_head` too, as a
    /// heading correction).
    fn align_heading(&mut self, mag: Vector3<T>) {
        let m = self.attitude().rotate(mag);
        if !(m.x != T::ZERO || m.y != T::ZERO) || !(m.x * m.x + m.y * m.y).is_finite() {
            return;
        }
        let d = heading_turn(-m.y.atan2(m.x));
        let (Some(t), Some(q)) = (UnitQuaternion::try_new(d), UnitQuaternion::try_new(self.state.q)) else {
            return;
        };
        let s = &mut self.state;
        s.q = (t * q).quaternion();
        s.q_head = t * s.q_head;
        s.yaw_aligned = true;
    }

    /// Runs the slow path on the accumulated block, if any.
    fn correct(&mut self) {
        if self.state.blk_n == 0 {
            return;
        }
        let p = &self.params;
        let k = &self.coeffs;
        let seed = self.params.propagation == Propagation::Seed;
        let s = &mut self.state;
        let block_time = s.blk_time;
        let startup = s.blocks < k.startup_blocks;
        let first = s.blocks == 0;

        // Rest detection on the block: every sample close to the references.
        let bias_max = p.bias_max;
        let mut gyro_mean = Vector3::zeros();
        if s.gyro_n > 0 {
            gyro_mean = s.gyro_sum * recip_count(s.gyro_n, k);
        }
        let have_acc = s.acc_n > 0;
        if s.gyro_n > 0 && have_acc {
            let acc_mean = s.acc_sum_body * recip_count(s.acc_n, k);
            let still = s.gyro_dev_max < k.rest_th_sq.0
                && s.acc_dev_max < k.rest_th_sq.1
                && s.rest_gyro_ref.amax() <= bias_max
                && !first;
            if still {
                s.rest_time += block_time;
            } else {
                s.rest_time = T::ZERO;
            }
            s.rest = p.rest_bias && s.rest_time >= p.rest_min_time;
            if first {
                s.rest_gyro_ref = gyro_mean;
                s.rest_acc_ref = acc_mean;
            } else {
                s.rest_gyro_ref += (gyro_mean - s.rest_gyro_ref) * k.rest_ref_gain;
                s.rest_acc_ref += (acc_mean - s.rest_acc_ref) * k.rest_ref_gain;
            }
        } else {
            s.rest_time = T::ZERO;
            s.rest = false;
        }

        // Inclination correction from the low-passed accelerometer (NED, almost inertial).
        s.last_acc_used = false;
        let mut corr_rate = None;
        let mut acc_dq = None;
        if have_acc {
            let a_s = s.acc_sum_s * recip_count(s.acc_n, k);
            if startup {
                let n = count::<T>(s.blocks + 1);
                s.acc_lp.y += (a_s - s.acc_lp.y) / n;
                s.acc_lp.v = Vector3::zeros();
            } else {
                s.acc_lp.step(a_s, &k.acc_lp);
            }
            let n2 = s.acc_lp.y.norm_squared();
            if n2.is_finite() && n2 > T::EPSILON * T::EPSILON * T::EPSILON {
                let norm = n2.sqrt();
                let a6 = s.acc_lp.y * (T::ONE / norm);
                // Shortest rotation taking a6 to "up" (0, 0, −1) in NED.
                let w = T::ONE - a6.z;
                let dq = if w > T::lit(1e-6) {
                    Quaternion::new(w, -a6.y, a6.x, T::ZERO)
                } else {
                    Quaternion::new(T::ZERO, T::ONE, T::ZERO, T::ZERO)
                };
                if let Some(dq) = UnitQuaternion::try_new(dq) {
                    let q = dq.quaternion() * s.q;
                    let q = if seed {
                        Some(q)
                    } else {
                        renormalized(q).map(|u| u.quaternion())
                    };
                    if let Some(q) = q {
                        s.q = q;
                        // By construction dq turns the filtered vector to "up" exactly.
                        s.acc_lp.y = Vector3::new(T::ZERO, T::ZERO, -norm);
                        s.acc_lp.v = rotate_small(&dq, s.acc_lp.v);
                        acc_dq = Some(dq);
                        s.last_acc_corr = dq;
                        s.last_acc_used = true;
                        // Correction rate (rad/s) about the horizontal axes, small-angle.
                        let dv = dq.quaternion();
                        corr_rate = Some(Vector3::new(dv.x, dv.y, T::ZERO) * (T::TWO / block_time));
                    }
                }
            }
        }

        // Bias estimation.
        if p.rest_bias || p.motion_bias {
            // `R` (body → NED) and `R b̂` low-passed like the accelerometer, at the rate of
            // the bias updates (the Kalman update needs them only then).
            if first || s.bias_blocks + 1 >= k.bias_blocks {
                let q_now = if seed {
                    UnitQuaternion::try_new(s.q).unwrap_or_default()
                } else {
                    UnitQuaternion::new_unchecked(s.q)
                };
                let r = rows(&q_now);
                let rb = Vector3::new(r[0].dot(s.bias.bias), r[1].dot(s.bias.bias), r[2].dot(s.bias.bias));
                if first {
                    for (lp, row) in s.r_lp.iter_mut().zip(r) {
                        lp.y = row;
                        lp.v = Vector3::zeros();
                    }
                    s.rb_lp.y = rb;
                    s.rb_lp.v = Vector3::zeros();
                } else {
                    for (lp, row) in s.r_lp.iter_mut().zip(r) {
                        lp.step(row, &k.bias_lp);
                    }
                    s.rb_lp.step(rb, &k.bias_lp);
                }
            }
            // Measurements are accumulated over `bias_blocks` blocks, then one Kalman update.
            if s.rest && p.rest_bias && s.gyro_n > 0 {
                s.bias_rest_sum += gyro_mean;
                s.bias_rest_n += 1;
            } else if p.motion_bias && !startup {
                if let Some(c) = corr_rate {
                    s.bias_corr_sum += c * block_time;
                    s.bias_corr_time += block_time;
                }
            }
            s.bias_blocks += 1;
            if s.bias_blocks >= k.bias_blocks {
                s.bias.predict(k.bias_v, k.bias_p0);
                if s.rest && s.bias_rest_n > 0 {
                    let n = count::<T>(s.bias_rest_n);
                    let w = k.bias_rest_w * count::<T>(k.bias_blocks) / n;
                    s.bias.update_direct(s.bias_rest_sum / n, w, bias_max);
                } else if s.bias_corr_time > T::ZERO {
                    let c = s.bias_corr_sum / s.bias_corr_time;
                    let scale = k.bias_dt / s.bias_corr_time;
                    let h = Matrix3::from_rows(s.r_lp[0].y, s.r_lp[1].y, s.r_lp[2].y);
                    let hb = h * s.bias.bias;
                    let e = Vector3::new(s.rb_lp.y.x - c.x - hb.x, s.rb_lp.y.y - c.y - hb.y, -hb.z);
                    let w = Vector3::new(k.bias_motion_w, k.bias_motion_w, k.bias_vertical_w) * scale;
                    s.bias.update(&h, e, w, bias_max);
                }
                s.bias_blocks = 0;
                s.bias_rest_n = 0;
                s.bias_rest_sum = Vector3::zeros();
                s.bias_corr_sum = Vector3::zeros();
                s.bias_corr_time = T::ZERO;
            }
        }

        // Heading correction from the magnetometer.
        s.mag_period += block_time;
        s.last_mag_used = false;
        // `update_mag` guarantees a finite, non-zero squared norm.
        let (mut dir, mut norm) = (Vector3::zeros(), T::ZERO);
        if s.mag_fresh {
            norm = s.mag_body.norm();
            dir = s.mag_body * (T::ONE / norm);
        }
        s.mag_processed = s.mag_fresh;
        if s.mag_fresh {
            s.mag_fresh = false;
            let period = s.mag_period;
            s.mag_period = T::ZERO;
            // Unit field direction in NED (with this block's inclination correction); dip
            // positive down.
            let mut m6 = s.mag_q.rotate(dir);
            if let Some(dq) = acc_dq {
                m6 = rotate_small(&dq, m6);
            }
            let dip = atan2_fast(m6.z, (m6.x * m6.x + m6.y * m6.y).sqrt());
            let m = &mut s.mag;
            let learning = m.count < k.startup_blocks.max(1);
            m.count = m.count.saturating_add(1);
            let cnt = count::<T>(m.count);
            if m.count == 1 {
                m.norm = norm;
                m.dip = dip;
            } else {
                let g = block_gain(period, k.block_dt, k.mag_current_gain, p.mag_current_tau);
                m.norm = m.norm + (norm - m.norm) * g;
                m.dip = m.dip + (dip - m.dip) * g;
            }
            let tau_mag = if s.rest && p.tau_mag_rest > T::ZERO {
                p.tau_mag_rest
            } else {
                p.tau_mag
            };
            let mut gain = if s.rest && p.tau_mag_rest > T::ZERO {
                block_gain(period, k.block_dt, k.mag_rest_gain, tau_mag)
            } else {
                block_gain(period, k.block_dt, k.mag_gain, tau_mag)
            };
            if p.mag_rejection {
                if learning {
                    // The reference is the mean field of the start-up phase.
                    m.ref_norm = m.ref_norm + (m.norm - m.ref_norm) / cnt;
                    m.ref_dip = m.ref_dip + (m.dip - m.ref_dip) / cnt;
                    m.cand_norm = m.ref_norm;
                    m.cand_dip = m.ref_dip;
                    m.disturbed = false;
                } else {
                    let ref_gain = block_gain(period, k.block_dt, k.mag_ref_gain, p.mag_ref_tau);
                    let near = |n: T, d: T| (m.norm - n).abs() < p.mag_norm_th * n && (m.dip - d).abs() < p.mag_dip_th;
                    if near(m.ref_norm, m.ref_dip) {
                        m.undisturbed_time += period;
                        if m.undisturbed_time >= p.mag_min_undisturbed_time {
                            m.disturbed = false;
                            m.ref_norm = m.ref_norm + (m.norm - m.ref_norm) * ref_gain;
                            m.ref_dip = m.ref_dip + (m.dip - m.ref_dip) * ref_gain;
                        }
                    } else {
                        m.undisturbed_time = T::ZERO;
                        m.disturbed = true;
                    }
                    // A new homogeneous field: stable for long enough while moving.
                    if near(m.cand_norm, m.cand_dip) {
                        if (s.rest_gyro_ref - s.bias.bias).norm() >= p.mag_new_min_gyro {
                            m.cand_time += period;
                        }
                        m.cand_norm = m.cand_norm + (m.norm - m.cand_norm) * ref_gain;
                        m.cand_dip = m.cand_dip + (m.dip - m.cand_dip) * ref_gain;
                        if m.disturbed && m.cand_time >= p.mag_new_time {
                            m.ref_norm = m.cand_norm;
                            m.ref_dip = m.cand_dip;
                            m.disturbed = false;
                            m.undisturbed_time = p.mag_min_undisturbed_time;
                        }
                    } else {
                        m.cand_time = T::ZERO;
                        m.cand_norm = m.norm;
                        m.cand_dip = m.dip;
                    }
                    // A single sample far off the reference is not used even before the
                    // low-passed detector has flagged the disturbance.
                    let raw_near = (norm - m.ref_norm).abs() < p.mag_norm_th * m.ref_norm
                        && (dip - m.ref_dip).abs() < p.mag_dip_th;
                    if p.mag_raw_gate && !m.disturbed && !raw_near && m.reject_time <= p.mag_max_rejection_time {
                        gain = T::ZERO;
                    }
                    if m.disturbed {
                        if m.reject_time <= p.mag_max_rejection_time {
                            m.reject_time += period;
                            gain = T::ZERO;
                        } else {
                            gain /= p.mag_rejection_factor.max(T::ONE);
                        }
                    } else {
                        m.reject_time = (m.reject_time - p.mag_rejection_factor * period).max(T::ZERO);
                    }
                }
            }
            if learning {
                // Fast initial alignment: at least the running-mean gain 1/N.
                gain = gain.max(T::ONE / cnt);
            }
            if m6.x != T::ZERO || m6.y != T::ZERO {
                // The horizontal field should point north.
                let err = -atan2_fast(m6.y, m6.x);
                let step = err * gain;
                if gain > T::ZERO {
                    // One turn for both: `d ⊗ 1 = d` exactly, so renormalising `d` itself is
                    // what turning the identity gave.
                    let d = heading_turn(step);
                    let t = renormalized(d).unwrap_or_default().quaternion();
                    s.q_head = renormalized(d * s.q_head.quaternion()).unwrap_or(s.q_head);
                    // (w, 0, 0, z) ⊗ q written out: half the products of a general one.
                    let q = Quaternion::new(
                        t.w * s.q.w - t.z * s.q.z,
                        t.w * s.q.x - t.z * s.q.y,
                        t.w * s.q.y + t.z * s.q.x,
                        t.w * s.q.z + t.z * s.q.w,
                    );
                    s.q = if seed {
                        q
                    } else {
                        renormalized(q).map(|u| u.quaternion()).unwrap_or(s.q)
                    };
                    let (c, sn) = (t.w * t.w - t.z * t.z, T::TWO * t.w * t.z);
                    let rz = |v: Vector3<T>| Vector3::new(c * v.x - sn * v.y, sn * v.x + c * v.y, v.z);
                    s.acc_lp.y = rz(s.acc_lp.y);
                    s.acc_lp.v = rz(s.acc_lp.v);
                }
                s.last_mag_corr = step;
                s.last_mag_used = gain > T::ZERO;
            }
        }

        s.blocks = s.blocks.saturating_add(1);
        if !seed {
            if let Some(q) = renormalized(s.q) {
                s.q = q.quaternion();
            }
        }

        // Never let a non-finite value survive.
        // `x · 0` is ±0 for every finite `x` and NaN otherwise: one branch-free sum tests them all.
        let (q, h, y, v, b) = (s.q, s.q_head.quaternion(), s.acc_lp.y, s.acc_lp.v, s.bias.bias);
        let ok = [
            q.w, q.x, q.y, q.z, h.w, h.x, h.y, h.z, y.x, y.y, y.z, v.x, v.y, v.z, b.x, b.y, b.z, s.mag.norm, s.mag.dip,
        ]
        .iter()
        .fold(T::ZERO, |acc, &x| acc + x * T::ZERO)
            == T::ZERO;
        if !ok {
            let keep = s.q;
            *s = State::new(k.bias_p0);
            if let Some(q) = UnitQuaternion::try_new(keep) {
                s.q = q.quaternion();
            }
            s.pending = UpdateFlags::STATE_RECOVERED;
        }

        s.blk_n = 0;
        s.blk_time = T::ZERO;
        s.gyro_n = 0;
        s.gyro_sum = Vector3::zeros();
        s.gyro_dev_max = T::ZERO;
        s.acc_n = 0;
        s.acc_sum_s = Vector3::zeros();
        s.acc_sum_body = Vector3::zeros();
        s.acc_dev_max = T::ZERO;
        self.set_status_flags();
    }

    /// Flags describing the state after a correction block (rest, disturbance, start-up), and
    /// those added to updates with a magnetometer sample (`MAG_IGNORED`).
    fn set_status_flags(&mut self) {
        let s = &mut self.state;
        let mut f = UpdateFlags::NONE;
        if s.rest {
            f.insert(UpdateFlags::REST);
        }
        if s.mag.disturbed {
            f.insert(UpdateFlags::MAG_DISTURBED);
        }
        if s.blocks < self.coeffs.startup_blocks {
            f.insert(UpdateFlags::INITIALISING);
        }
        s.status = f;
        s.mag_status = if s.mag.disturbed || (s.mag_processed && !s.last_mag_used) {
            UpdateFlags::MAG_IGNORED
        } else {
            UpdateFlags::NONE
        };
    }
}

impl<T: Real> Estimator<T> for QuatAhrs<T> {
    fn update(&mut self, gyro: Vector3<T>, accel: Vector3<T>, mag: Option<Vector3<T>>, dt: T) -> UpdateFlags {
        let flags = self.update_gyro(gyro, dt);
        if flags.contains(UpdateFlags::DT_REJECTED) {
            return flags | self.state.status;
        }
        let mut flags = flags | self.update_acc(accel) | self.state.status;
        if let Some(m) = mag {
            flags |= self.update_mag(m) | self.state.mag_status;
        }
        flags
    }

    fn quaternion(&self) -> UnitQuaternion<T> {
        self.attitude()
    }

    fn reset(&mut self) {
        self.state = State::new(self.coeffs.bias_p0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_atan2_is_within_2e5_rad_everywhere() {
        let mut worst: f64 = 0.0;
        for i in 0..20_000 {
            let a = -3.2 + 6.4 * i as f64 / 20_000.0;
            for r in [1e-3, 1.0, 1e3] {
                let (y, x) = (r * a.sin(), r * a.cos());
                worst = worst.max((atan2_fast(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 2e-5, "{worst}");
        assert_eq!(atan2_fast(0.0_f64, 0.0), 0.0);
        assert!((atan2_fast(0.0_f64, -1.0) - core::f64::consts::PI).abs() < 2e-5);
    }

    #[test]
    fn heading_turns_compose_exactly() {
        let mut q = UnitQuaternion::<f64>::identity();
        for _ in 0..1000 {
            q = turn_heading(&q, 0.001);
        }
        q = turn_heading(&q, 0.5);
        let want = UnitQuaternion::from_axis_angle(Vector3::z_axis(), 1.5).unwrap();
        assert!(q.angle_to(&want) < 1e-9);
    }
}
