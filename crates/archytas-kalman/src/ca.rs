//! The seed's 6-state position filter (seed §6, the MATLAB function) and a correct constant-acceleration model.
//!
//! State order, as in the seed: `[x, y, vx, vy, ax, ay]` (m, m/s, m/s²); with GPS input x is north and y east.
//! Measurement: the position `[x, y]` (m), z = H x with H = [I₂ 0 0].

use nalgebra::{Matrix1, Matrix2, Matrix3, RealField, SMatrix, SVector, Vector2, Vector3};

use crate::gate::Gate;
use crate::linear::{CovarianceUpdate, KalmanError, KalmanFilter, UpdateInfo};

/// 6×6 matrix of the planar model.
pub type Matrix6<T> = SMatrix<T, 6, 6>;
/// 6-vector state `[x, y, vx, vy, ax, ay]`.
pub type Vector6<T> = SVector<T, 6>;
/// Position measurement matrix H (2×6).
pub type Matrix2x6<T> = SMatrix<T, 2, 6>;

fn lit<T: RealField + Copy>(v: f64) -> T {
    nalgebra::convert(v)
}

/// The seed's transition matrix A(dt) (seed §6): position += dt·velocity, velocity += dt·acceleration, and **no**
/// ½dt² term from acceleration into position.
pub fn seed_transition<T: RealField + Copy>(dt: T) -> Matrix6<T> {
    let mut a = Matrix6::identity();
    for i in 0..4 {
        a[(i, i + 2)] = dt;
    }
    a
}

/// The exact constant-acceleration transition F(dt): p += dt·v + ½dt²·a, v += dt·a.
pub fn ca_transition<T: RealField + Copy>(dt: T) -> Matrix6<T> {
    let mut f = seed_transition(dt);
    let half_dt2 = dt * dt * lit(0.5);
    f[(0, 4)] = half_dt2;
    f[(1, 5)] = half_dt2;
    f
}

/// Process noise of the white-noise-jerk model over `dt` (s) for a jerk power spectral density `jerk_psd`
/// (m²/s⁵, per axis): per axis, Q = q·[[dt⁵/20, dt⁴/8, dt³/6], [dt⁴/8, dt³/3, dt²/2], [dt³/6, dt²/2, dt]] over
/// (p, v, a), the exact integral ∫₀^dt F(s) G q Gᵀ F(s)ᵀ ds with G = (0, 0, 1).
pub fn white_noise_jerk_q<T: RealField + Copy>(dt: T, jerk_psd: T) -> Matrix6<T> {
    let dt2 = dt * dt;
    let dt3 = dt2 * dt;
    let block = [
        [dt3 * dt2 / lit(20.0), dt2 * dt2 / lit(8.0), dt3 / lit(6.0)],
        [dt2 * dt2 / lit(8.0), dt3 / lit(3.0), dt2 / lit(2.0)],
        [dt3 / lit(6.0), dt2 / lit(2.0), dt],
    ];
    let mut q = Matrix6::zeros();
    for axis in 0..2 {
        for (i, row) in block.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                q[(2 * i + axis, 2 * j + axis)] = *v * jerk_psd;
            }
        }
    }
    q
}

/// The position measurement matrix H = `[[1,0,0,0,0,0],[0,1,0,0,0,0]]` (seed §6).
pub fn position_h<T: RealField + Copy>() -> Matrix2x6<T> {
    let mut h = Matrix2x6::zeros();
    h[(0, 0)] = T::one();
    h[(1, 1)] = T::one();
    h
}

/// What a [`PositionFilter`] prediction did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Prediction {
    /// A predicted variance exceeded [`PositionFilter::variance_ceiling`] and was limited to it (correlations
    /// kept, so P stays positive semidefinite): a long prediction, after which the next fixes effectively
    /// re-initialise the state.
    pub variance_limited: bool,
}

/// Which process model a [`PositionFilter`] uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProcessModel<T> {
    /// The seed's MATLAB model: [`seed_transition`] (no ½dt²) and Q = I₆ whatever dt is.
    Seed,
    /// Constant acceleration driven by white jerk of this PSD (m²/s⁵): [`ca_transition`] and
    /// [`white_noise_jerk_q`].
    WhiteNoiseJerk {
        /// Jerk power spectral density per axis, m²/s⁵.
        jerk_psd: T,
    },
}

/// Settings of the correct constant-acceleration filter ([`PositionFilter::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaConfig<T> {
    /// Nominal time step of [`PositionFilter::step`], s.
    pub dt: T,
    /// Jerk power spectral density per axis, m²/s⁵ (0.1 suits a road vehicle or a small aircraft).
    pub jerk_psd: T,
    /// Standard deviation of one position measurement per axis, m.
    pub position_sigma: T,
    /// Initial 1σ of position (m), velocity (m/s) and acceleration (m/s²) about a zero state.
    pub initial_sigma: [T; 3],
    /// Covariance update form.
    pub covariance_update: CovarianceUpdate,
}

impl<T: RealField + Copy> Default for CaConfig<T> {
    fn default() -> Self {
        Self {
            dt: T::one(),
            jerk_psd: lit(0.1),
            position_sigma: lit(5.0),
            initial_sigma: [lit(1000.0), lit(100.0), lit(10.0)],
            covariance_update: CovarianceUpdate::Joseph,
        }
    }
}

/// Per-axis (position, velocity, acceleration) transition; `half_dt2` selects the ½dt² term the seed omits.
fn axis_transition<T: RealField + Copy>(dt: T, half_dt2: bool) -> Matrix3<T> {
    let c = if half_dt2 { dt * dt * lit(0.5) } else { T::zero() };
    Matrix3::new(T::one(), dt, c, T::zero(), T::one(), dt, T::zero(), T::zero(), T::one())
}

/// Per-axis process noise: the seed's I₃, or the white-noise-jerk block of [`white_noise_jerk_q`].
fn axis_q<T: RealField + Copy>(model: ProcessModel<T>, dt: T) -> Matrix3<T> {
    match model {
        ProcessModel::Seed => Matrix3::identity(),
        ProcessModel::WhiteNoiseJerk { jerk_psd } => {
            let q6 = white_noise_jerk_q(dt, jerk_psd);
            Matrix3::from_fn(|i, j| q6[(2 * i, 2 * j)])
        }
    }
}

/// Planar position filter with state `[x, y, vx, vy, ax, ay]`: the seed's 6-state MATLAB filter ([`Self::seed`])
/// or a correct constant-acceleration model ([`Self::new`], [`Default`]).
///
/// Both models treat the two axes alike and independently: Q and R = r·I₂ are block-diagonal by axis with equal
/// blocks, and P₀ is too, so the covariance of (y, vy, ay) always equals that of (x, vx, ax) and their
/// cross-covariance stays zero. The filter therefore runs one 3-state [`KalmanFilter`] for (x, vx, ax), whose
/// covariance and gain also serve (y, vy, ay): exactly the numbers of the 6×6 form (test
/// `decoupled_position_filter_equals_the_6_state_filter`) at a fraction of the cost. [`Self::state`],
/// [`Self::covariance`] and [`UpdateInfo`] are given in the 6-state layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionFilter<T: RealField + Copy> {
    /// (x, vx, ax) and the per-axis covariance shared by both axes.
    x_axis: KalmanFilter<T, 3>,
    /// (y, vy, ay).
    y_axis: Vector3<T>,
    model: ProcessModel<T>,
    f: Matrix3<T>,
    q: Matrix3<T>,
    r: T,
}

impl<T: RealField + Copy> PositionFilter<T> {
    /// The seed's MATLAB filter exactly (seed §6): dt = 1, A without ½dt², H = [I₂ 0], Q = I₆, R = 1000·I₂,
    /// x₀ = 0, P₀ = 0, and the short covariance update P = P⁻ − K H P⁻.
    pub fn seed() -> Self {
        Self {
            x_axis: KalmanFilter::from_raw(SVector::zeros(), SMatrix::zeros(), CovarianceUpdate::Short),
            y_axis: Vector3::zeros(),
            model: ProcessModel::Seed,
            f: axis_transition(T::one(), false),
            q: Matrix3::identity(),
            r: lit(1000.0),
        }
    }

    /// The correct constant-acceleration model: exact F(dt) with ½dt², white-noise-jerk Q, R = σ²·I₂, x₀ = 0 and
    /// P₀ = diag(initial_sigma²) per axis. `Err(InvalidParameter)` / `Err(InvalidTimeStep)` for non-positive or
    /// non-finite settings.
    pub fn new(config: CaConfig<T>) -> Result<Self, KalmanError> {
        let CaConfig {
            dt,
            jerk_psd,
            position_sigma,
            initial_sigma,
            ..
        } = config;
        if !(dt.is_finite() && dt > T::zero()) {
            return Err(KalmanError::InvalidTimeStep);
        }
        let positive = |v: T| v.is_finite() && v > T::zero();
        if !positive(jerk_psd) || !positive(position_sigma) || !initial_sigma.iter().all(|s| positive(*s)) {
            return Err(KalmanError::InvalidParameter);
        }
        Ok(Self::from_valid(config))
    }

    fn from_valid(config: CaConfig<T>) -> Self {
        let CaConfig {
            dt,
            jerk_psd,
            position_sigma,
            initial_sigma,
            covariance_update,
        } = config;
        let [sp, sv, sa] = initial_sigma;
        let p0 = Matrix3::from_diagonal(&Vector3::new(sp * sp, sv * sv, sa * sa));
        let model = ProcessModel::WhiteNoiseJerk { jerk_psd };
        Self {
            x_axis: KalmanFilter::from_raw(Vector3::zeros(), p0, covariance_update),
            y_axis: Vector3::zeros(),
            model,
            f: axis_transition(dt, true),
            q: axis_q(model, dt),
            r: position_sigma * position_sigma,
        }
    }

    /// The process model.
    pub fn model(&self) -> ProcessModel<T> {
        self.model
    }

    /// State `[x, y, vx, vy, ax, ay]` (m, m/s, m/s²).
    pub fn state(&self) -> Vector6<T> {
        let (a, b) = (self.x_axis.state(), self.y_axis);
        Vector6::from([a.x, b.x, a.y, b.y, a.z, b.z])
    }

    /// Covariance of [`Self::state`]: block-diagonal by axis, the same 3×3 block on each.
    pub fn covariance(&self) -> Matrix6<T> {
        expand(self.x_axis.covariance())
    }

    /// Covariance of one axis's (position, velocity, acceleration), the same for both axes.
    pub fn axis_covariance(&self) -> &Matrix3<T> {
        self.x_axis.covariance()
    }

    /// Sets the state `[x, y, vx, vy, ax, ay]` and the per-axis covariance of (position, velocity, acceleration),
    /// shared by both axes.
    pub fn set_estimate(&mut self, x: Vector6<T>, axis_covariance: Matrix3<T>) -> Result<(), KalmanError> {
        let y = Vector3::new(x[1], x[3], x[5]);
        if !y.iter().all(|v| v.is_finite()) {
            return Err(KalmanError::NonFiniteInput);
        }
        self.x_axis
            .set_estimate(Vector3::new(x[0], x[2], x[4]), axis_covariance)?;
        self.y_axis = y;
        Ok(())
    }

    /// Transition matrix F of the nominal step (6×6 layout).
    pub fn transition(&self) -> Matrix6<T> {
        expand(&self.f)
    }

    /// Process noise Q of the nominal step (6×6 layout).
    pub fn process_noise(&self) -> Matrix6<T> {
        expand(&self.q)
    }

    /// Measurement noise variance r per axis (m²); R = r·I₂.
    pub fn measurement_noise(&self) -> T {
        self.r
    }

    /// Sets R = `variance`·I₂ (m²); refused unless positive and finite.
    pub fn set_measurement_noise(&mut self, variance: T) -> Result<(), KalmanError> {
        if !(variance.is_finite() && variance > T::zero()) {
            return Err(KalmanError::InvalidParameter);
        }
        self.r = variance;
        Ok(())
    }

    /// F(dt) and Q(dt) of the model for a step of `dt` seconds (6×6 layout).
    pub fn model_matrices(&self, dt: T) -> Result<(Matrix6<T>, Matrix6<T>), KalmanError> {
        let (f, q) = self.axis_matrices(dt)?;
        Ok((expand(&f), expand(&q)))
    }

    fn axis_matrices(&self, dt: T) -> Result<(Matrix3<T>, Matrix3<T>), KalmanError> {
        if !(dt.is_finite() && dt > T::zero()) {
            return Err(KalmanError::InvalidTimeStep);
        }
        let half_dt2 = matches!(self.model, ProcessModel::WhiteNoiseJerk { .. });
        Ok((axis_transition(dt, half_dt2), axis_q(self.model, dt)))
    }

    fn predict_with(&mut self, f: &Matrix3<T>, q: &Matrix3<T>) -> Result<Prediction, KalmanError> {
        let y = f * self.y_axis;
        if !y.iter().all(|v| v.is_finite()) {
            return Err(KalmanError::NonFiniteResult);
        }
        let mut x_axis = self.x_axis;
        // The ceiling bounds growth only: a prediction never makes a variance smaller than it was
        // (with a tiny r the ceiling r/(100 ε) can lie below the current variances, and limiting
        // to it would shrink P without a measurement and break its definiteness).
        let prior = x_axis.covariance().diagonal();
        let ceiling = self.variance_ceiling().zip_map(&prior, |c, p| c.max(p));
        x_axis.predict(f, q)?;
        let variance_limited = x_axis.limit_variances(&ceiling);
        self.x_axis = x_axis;
        self.y_axis = y;
        Ok(Prediction { variance_limited })
    }

    /// The largest variances of (position, velocity, acceleration) a prediction keeps: c = r / (100 ε) m² (ε of
    /// `T`), c/τ² and c/τ⁴ for the nominal step τ (f32, σ = 5 m, τ = 1 s: 2.1·10⁶ in each unit, σ ≈ 1.4 km,
    /// 1.4 km/s, 1.4 km/s²; f64: 1.1·10¹⁵). Beyond c the prior's weight in the next update, r / (P + r) < 100 ε,
    /// is below `T`'s resolution, so limiting it changes the estimate by less than rounding, while a covariance
    /// wider than that loses its definiteness to rounding in the update (f32 after a 10⁵ s prediction: P of
    /// 5·10²² m² and 3·10¹³ m²/s², a negative variance, and every later update refused as not positive definite).
    /// Never reached in normal use (a 30 s gap with the defaults: 2·10⁴ m²/s²).
    pub fn variance_ceiling(&self) -> Vector3<T> {
        let c = self.r / (lit::<T>(100.0) * T::default_epsilon());
        let tau2 = self.f[(0, 1)] * self.f[(0, 1)];
        Vector3::new(c, c / tau2, c / (tau2 * tau2))
    }

    /// Prediction over the nominal step; see [`Self::predict_dt`].
    pub fn predict(&mut self) -> Result<Prediction, KalmanError> {
        let (f, q) = (self.f, self.q);
        self.predict_with(&f, &q)
    }

    /// Prediction over `dt` seconds (any length: a long one is guarded, see [`Prediction::variance_limited`]).
    /// Refused, nothing changed, for a non-positive or non-finite `dt` or when the step overflows.
    pub fn predict_dt(&mut self, dt: T) -> Result<Prediction, KalmanError> {
        let (f, q) = self.axis_matrices(dt)?;
        self.predict_with(&f, &q)
    }

    /// Position update with measurement `z = [x, y]` (m), optionally gated on the 2-dof NIS of both axes together.
    pub fn update(&mut self, z: Vector2<T>, gate: Option<Gate<T>>) -> Result<UpdateInfo<T, 6, 2>, KalmanError> {
        if !z.y.is_finite() {
            return Err(KalmanError::NonFiniteInput);
        }
        let h = SMatrix::<T, 1, 3>::new(T::one(), T::zero(), T::zero());
        let mut x_axis = self.x_axis;
        let ix = x_axis.update(&SVector::<T, 1>::new(z.x), &h, &Matrix1::new(self.r))?;
        // The y axis has the same prior covariance, so the same S and gain.
        let s = ix.s.x;
        let innovation_y = z.y - self.y_axis.x;
        let nis = ix.nis + innovation_y * innovation_y / s;
        let y_axis = self.y_axis + ix.gain * innovation_y;
        if !(nis.is_finite() && y_axis.iter().all(|v| v.is_finite())) {
            return Err(KalmanError::NonFiniteResult);
        }
        let gated = gate.is_some_and(|g| !g.accepts(nis));
        if !gated {
            self.x_axis = x_axis;
            self.y_axis = y_axis;
        }
        let mut gain = SMatrix::<T, 6, 2>::zeros();
        for (i, k) in ix.gain.iter().enumerate() {
            gain[(2 * i, 0)] = *k;
            gain[(2 * i + 1, 1)] = *k;
        }
        Ok(UpdateInfo {
            innovation: Vector2::new(ix.innovation.x, innovation_y),
            s: Matrix2::new(s, T::zero(), T::zero(), s),
            gain,
            nis,
            gated,
        })
    }

    /// One step of the seed's MATLAB function over the nominal step: predict, then update with `z`. A non-finite
    /// `z` is refused before the prediction; on another update error the prediction is kept (it is the step's
    /// valid prior) and the error returned.
    pub fn step(&mut self, z: Vector2<T>) -> Result<UpdateInfo<T, 6, 2>, KalmanError> {
        if !(z.x.is_finite() && z.y.is_finite()) {
            return Err(KalmanError::NonFiniteInput);
        }
        let _ = self.predict()?;
        self.update(z, None)
    }

    /// The filtered position y = H x (m), the seed's output.
    pub fn output(&self) -> Vector2<T> {
        Vector2::new(self.x_axis.state().x, self.y_axis.x)
    }
}

/// The 6×6 interleaved-axis matrix with the same 3×3 block on each axis.
fn expand<T: RealField + Copy>(m: &Matrix3<T>) -> Matrix6<T> {
    Matrix6::from_fn(|i, j| if i % 2 == j % 2 { m[(i / 2, j / 2)] } else { T::zero() })
}

impl<T: RealField + Copy> Default for PositionFilter<T> {
    fn default() -> Self {
        Self::from_valid(CaConfig::default())
    }
}
