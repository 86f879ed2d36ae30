//! The seed's 6-state position filter (seed §6, the MATLAB function) and a correct constant-acceleration model.
//!
//! State order, as in the seed: `[x, y, vx, vy, ax, ay]` (m, m/s, m/s²); with GPS input x is north and y east.
//! Measurement: the position `[x, y]` (m), z = H x with H = [I₂ 0 0].

use nalgebra::{Matrix2, RealField, SMatrix, SVector, Vector2};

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

/// Planar position filter with state `[x, y, vx, vy, ax, ay]`: the seed's 6-state MATLAB filter ([`Self::seed`])
/// or a correct constant-acceleration model ([`Self::new`], [`Default`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionFilter<T: RealField + Copy> {
    filter: KalmanFilter<T, 6>,
    model: ProcessModel<T>,
    dt: T,
    f: Matrix6<T>,
    q: Matrix6<T>,
    h: Matrix2x6<T>,
    r: Matrix2<T>,
}

impl<T: RealField + Copy> PositionFilter<T> {
    /// The seed's MATLAB filter exactly (seed §6): dt = 1, A without ½dt², H = [I₂ 0], Q = I₆, R = 1000·I₂,
    /// x₀ = 0, P₀ = 0, and the short covariance update P = P⁻ − K H P⁻.
    pub fn seed() -> Self {
        let dt = T::one();
        Self {
            filter: KalmanFilter::from_raw(SVector::zeros(), SMatrix::zeros(), CovarianceUpdate::Short),
            model: ProcessModel::Seed,
            dt,
            f: seed_transition(dt),
            q: Matrix6::identity(),
            h: position_h(),
            r: Matrix2::identity() * lit::<T>(1000.0),
        }
    }

    /// The correct constant-acceleration model: exact F(dt) with ½dt², white-noise-jerk Q, R = σ²·I₂, x₀ = 0 and
    /// P₀ = diag(initial_sigma²). `Err(InvalidParameter)` / `Err(InvalidTimeStep)` for non-positive or non-finite
    /// settings.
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
        let p0 = Matrix6::from_diagonal(&Vector6::from([sp * sp, sp * sp, sv * sv, sv * sv, sa * sa, sa * sa]));
        let filter = KalmanFilter::from_raw(Vector6::zeros(), p0, covariance_update);
        Self {
            filter,
            model: ProcessModel::WhiteNoiseJerk { jerk_psd },
            dt,
            f: ca_transition(dt),
            q: white_noise_jerk_q(dt, jerk_psd),
            h: position_h(),
            r: Matrix2::identity() * (position_sigma * position_sigma),
        }
    }

    /// The process model.
    pub fn model(&self) -> ProcessModel<T> {
        self.model
    }

    /// The underlying linear filter (state `[x, y, vx, vy, ax, ay]`).
    pub fn filter(&self) -> &KalmanFilter<T, 6> {
        &self.filter
    }

    /// Mutable access to the underlying linear filter (e.g. to set the initial estimate).
    pub fn filter_mut(&mut self) -> &mut KalmanFilter<T, 6> {
        &mut self.filter
    }

    /// Transition matrix of the nominal step.
    pub fn transition(&self) -> &Matrix6<T> {
        &self.f
    }

    /// Process noise of the nominal step.
    pub fn process_noise(&self) -> &Matrix6<T> {
        &self.q
    }

    /// Measurement noise covariance R (m²).
    pub fn measurement_noise(&self) -> &Matrix2<T> {
        &self.r
    }

    /// Sets R (m²); refused unless finite.
    pub fn set_measurement_noise(&mut self, r: Matrix2<T>) -> Result<(), KalmanError> {
        if !r.iter().all(|v| v.is_finite()) {
            return Err(KalmanError::NonFiniteInput);
        }
        self.r = r;
        Ok(())
    }

    /// F(dt) and Q(dt) of the model for a step of `dt` seconds.
    pub fn model_matrices(&self, dt: T) -> Result<(Matrix6<T>, Matrix6<T>), KalmanError> {
        if !(dt.is_finite() && dt > T::zero()) {
            return Err(KalmanError::InvalidTimeStep);
        }
        Ok(match self.model {
            ProcessModel::Seed => (seed_transition(dt), Matrix6::identity()),
            ProcessModel::WhiteNoiseJerk { jerk_psd } => (ca_transition(dt), white_noise_jerk_q(dt, jerk_psd)),
        })
    }

    /// Prediction over the nominal step (precomputed F, Q).
    pub fn predict(&mut self) -> Result<(), KalmanError> {
        self.filter.predict(&self.f, &self.q)
    }

    /// Prediction over `dt` seconds.
    pub fn predict_dt(&mut self, dt: T) -> Result<(), KalmanError> {
        let (f, q) = self.model_matrices(dt)?;
        self.filter.predict(&f, &q)
    }

    /// Position update with measurement `z = [x, y]` (m), optionally gated.
    pub fn update(&mut self, z: Vector2<T>, gate: Option<Gate<T>>) -> Result<UpdateInfo<T, 6, 2>, KalmanError> {
        match gate {
            Some(g) => self.filter.update_gated(&z, &self.h, &self.r, g),
            None => self.filter.update(&z, &self.h, &self.r),
        }
    }

    /// One step of the seed's MATLAB function over the nominal step: predict, then update with `z`. On an update
    /// error the prediction is kept (it is the step's valid prior); the error is returned.
    pub fn step(&mut self, z: Vector2<T>) -> Result<UpdateInfo<T, 6, 2>, KalmanError> {
        if !z.iter().all(|v| v.is_finite()) {
            return Err(KalmanError::NonFiniteInput);
        }
        self.predict()?;
        self.update(z, None)
    }

    /// The filtered position y = H x (m), the seed's output.
    pub fn output(&self) -> Vector2<T> {
        self.h * self.filter.state()
    }
}

impl<T: RealField + Copy> Default for PositionFilter<T> {
    fn default() -> Self {
        Self::from_valid(CaConfig::default())
    }
}
