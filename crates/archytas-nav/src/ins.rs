//! A loosely coupled position/velocity filter: the constant-acceleration Kalman model of
//! `archytas-kalman` (state `[n, e, v_n, v_e, a_n, a_e]`, white jerk), driven between GPS fixes
//! by the earth-frame linear acceleration an AHRS gives (its specific force rotated to NED, plus
//! gravity), and corrected by GPS position and, when the receiver gives it, ground velocity.
//!
//! Positions are kept in the local flat-earth NED frame of the first fix
//! ([`GeodeticOrigin`], whose error grows as d²/2R: 8 cm at 1 km, 7.9 m at 10 km); the estimate
//! is returned as a [`Waypoint`] for the [`Navigator`](crate::Navigator). Through a GPS outage the
//! acceleration keeps the velocity, so the position is dead-reckoned instead of frozen.

use archytas_kalman::ca::{ca_transition, position_h, white_noise_jerk_q};
use archytas_kalman::{GeodeticOrigin, KalmanError, KalmanFilter};
use archytas_math::Real;
use nalgebra::{Matrix2, Matrix2x6, RealField, SMatrix, SVector, Vector2, Vector3};

use crate::Waypoint;

/// Settings, with their defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InsParams<T> {
    /// Power spectral density of the jerk, m²/s⁵. Default 1 (a small aircraft's manoeuvres).
    pub jerk_psd: T,
    /// 1σ of the AHRS earth-frame acceleration, m/s²: accelerometer noise plus the tilt error
    /// times g (1° of tilt is 0.17 m/s²). Default 0.3 m/s².
    pub accel_sigma: T,
    /// 1σ of a GPS horizontal velocity, m/s. Default 0.2 m/s.
    pub velocity_sigma: T,
    /// Initial 1σ of the velocity and acceleration at the first fix. Default 10 m/s, 2 m/s².
    pub initial_velocity_sigma: T,
    /// See `initial_velocity_sigma`.
    pub initial_accel_sigma: T,
}

impl<T: Real> Default for InsParams<T> {
    fn default() -> Self {
        Self {
            jerk_psd: T::ONE,
            accel_sigma: T::lit(0.3),
            velocity_sigma: T::lit(0.2),
            initial_velocity_sigma: T::lit(10.0),
            initial_accel_sigma: T::TWO,
        }
    }
}

/// The filter. Before the first fix it has no position; [`NavFilter::position`] is `None`.
#[derive(Clone, Debug)]
pub struct NavFilter<T: RealField + Copy> {
    params: InsParams<T>,
    state: Option<(GeodeticOrigin<T>, KalmanFilter<T, 6>)>,
}

fn rows<T: RealField + Copy>(first: usize) -> Matrix2x6<T> {
    let mut h = Matrix2x6::zeros();
    h[(0, first)] = T::one();
    h[(1, first + 1)] = T::one();
    h
}

impl<T: Real + RealField + Copy> NavFilter<T> {
    /// A filter waiting for its first fix.
    pub fn new(params: InsParams<T>) -> Self {
        Self { params, state: None }
    }

    /// Propagates by `dt` (s). Nothing happens before the first fix.
    pub fn predict(&mut self, dt: T) -> Result<(), KalmanError> {
        let Some((_, kf)) = &mut self.state else { return Ok(()) };
        if !(Real::is_finite(dt) && dt > T::ZERO) {
            return Err(KalmanError::NonFiniteInput);
        }
        kf.predict(&ca_transition(dt), &white_noise_jerk_q(dt, self.params.jerk_psd))
    }

    /// Corrects with the AHRS's earth-frame linear acceleration (north, east; m/s²).
    pub fn update_acceleration(&mut self, accel_ne: (T, T)) -> Result<(), KalmanError> {
        let Some((_, kf)) = &mut self.state else { return Ok(()) };
        let r = Matrix2::identity() * self.params.accel_sigma * self.params.accel_sigma;
        kf.update(&Vector2::new(accel_ne.0, accel_ne.1), &rows(4), &r)
            .map(|_| ())
    }

    /// Corrects with a GPS fix (position with its horizontal 1σ in m, e.g. HDOP × the
    /// receiver's UERE, and the ground velocity when known). The first fix sets the origin and
    /// starts the filter there.
    pub fn update_fix(&mut self, fix: &Waypoint<T>, sigma: T, velocity_ne: Option<(T, T)>) -> Result<(), KalmanError> {
        if !(fix.is_valid() && Real::is_finite(sigma) && sigma > T::ZERO) {
            return Err(KalmanError::NonFiniteInput);
        }
        match &mut self.state {
            Some((origin, kf)) => {
                let ned = origin
                    .to_ned(fix.lat_deg, fix.lon_deg, fix.alt_m)
                    .ok_or(KalmanError::NonFiniteInput)?;
                kf.update(
                    &Vector2::new(ned.x, ned.y),
                    &position_h(),
                    &(Matrix2::identity() * sigma * sigma),
                )?;
            }
            None => {
                // The first fix is the origin: the filter starts there with the fix's variance.
                let origin =
                    GeodeticOrigin::new(fix.lat_deg, fix.lon_deg, fix.alt_m).ok_or(KalmanError::NonFiniteInput)?;
                let (sv, sa) = (self.params.initial_velocity_sigma, self.params.initial_accel_sigma);
                let p0 = SMatrix::<T, 6, 6>::from_diagonal(&SVector::<T, 6>::from([
                    sigma * sigma,
                    sigma * sigma,
                    sv * sv,
                    sv * sv,
                    sa * sa,
                    sa * sa,
                ]));
                self.state = Some((origin, KalmanFilter::new(SVector::zeros(), p0)?));
            }
        }
        let Some((_, kf)) = &mut self.state else { return Ok(()) };
        if let Some((vn, ve)) = velocity_ne {
            let s = self.params.velocity_sigma;
            kf.update(&Vector2::new(vn, ve), &rows(2), &(Matrix2::identity() * s * s))?;
        }
        Ok(())
    }

    /// The estimated position (the altitude is the origin's: the filter is horizontal).
    pub fn position(&self) -> Option<Waypoint<T>> {
        let (origin, kf) = self.state.as_ref()?;
        let x = kf.state();
        let (lat, lon, alt) = origin.from_ned(Vector3::new(x[0], x[1], T::zero()))?;
        Some(Waypoint::new(lat, lon, alt))
    }

    /// The estimated ground velocity (north, east), m/s.
    pub fn velocity(&self) -> Option<(T, T)> {
        let (_, kf) = self.state.as_ref()?;
        Some((kf.state()[2], kf.state()[3]))
    }

    /// The horizontal position 1σ, m (the root of the larger of the two variances).
    pub fn position_sigma(&self) -> Option<T> {
        let (_, kf) = self.state.as_ref()?;
        let p = kf.covariance();
        Some(Real::sqrt(RealField::max(p[(0, 0)], p[(1, 1)])))
    }
}
