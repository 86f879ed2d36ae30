//! GPS input: latitude/longitude/altitude to a local flat-earth NED frame, and a smoother for fixes at irregular
//! times built on the constant-acceleration model (seed §6 "smoothing noisy GPS positions", seed §7 future work).
//!
//! # Flat-earth error
//! [`GeodeticOrigin::to_ned`] maps a fix to north = (φ − φ₀)(M₀ + h₀), east = (λ − λ₀)(N(φ) + h₀) cos φ,
//! down = −(h − h₀), with the WGS-84 meridian radius M₀ = a(1 − e²)/(1 − e² sin²φ₀)^{3/2} and prime-vertical
//! radius N = a/√(1 − e² sin²φ). Against the exact tangent-plane NED frame (via ECEF) the error grows as d²/(2R)
//! with the distance d from the origin: the earth's surface drops below the tangent plane by d²/(2R) ≈ 7.8 cm at
//! 1 km and 7.8 m at 10 km (the down axis), and meridian convergence adds tan φ₀ · e²/(2R) to north for an east
//! offset e (as much again as the drop at 45°); taking the meridian radius at φ₀ for the whole area costs 0.8 mm at
//! 1 km and 7.5 cm at 10 km due north. The test `flat_earth_error_grows_as_d2_over_2r` measures these against an exact
//! ECEF transcription at 45° latitude: 0.8 mm at 100 m, 7.9 cm at 1 km, 7.87 m at 10 km, horizontal and vertical
//! alike, and checks the down error against d²/(2R) to 1 %. Within a few kilometres, well under the seed's ≈ 10 m
//! GPS error.

use nalgebra::{Matrix3, RealField, Vector2, Vector3};

use crate::ca::{CaConfig, PositionFilter, Vector6};
use crate::gate::{Confidence, Gate};
use crate::linear::{CovarianceUpdate, KalmanError};

/// WGS-84 semi-major axis a, m.
pub const WGS84_A: f64 = 6_378_137.0;
/// WGS-84 first eccentricity squared e².
pub const WGS84_E2: f64 = 6.694_379_990_141_33e-3;

fn lit<T: RealField + Copy>(v: f64) -> T {
    nalgebra::convert(v)
}

/// Origin of a local NED frame on the WGS-84 ellipsoid: latitude, longitude (degrees) and ellipsoidal altitude (m).
///
/// Use `f64`: in `f32` a latitude in degrees is quantised to ≈ 0.4 m, so fixes are too.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeodeticOrigin<T> {
    lat_deg: T,
    lon_deg: T,
    alt_m: T,
    /// (M₀ + h₀) · π/180: metres north per degree of latitude.
    north_per_deg: T,
}

impl<T: RealField + Copy> GeodeticOrigin<T> {
    /// An origin; `None` unless finite with |lat| < 90° and |lon| ≤ 360°.
    pub fn new(lat_deg: T, lon_deg: T, alt_m: T) -> Option<Self> {
        let finite = lat_deg.is_finite() && lon_deg.is_finite() && alt_m.is_finite();
        if !finite || lat_deg.abs() >= lit(90.0) || lon_deg.abs() > lit(360.0) {
            return None;
        }
        let phi = lat_deg * T::pi() / lit(180.0);
        let s = phi.sin();
        let w = T::one() - lit::<T>(WGS84_E2) * s * s;
        let meridian = lit::<T>(WGS84_A) * (T::one() - lit::<T>(WGS84_E2)) / (w * w.sqrt());
        let north_per_deg = (meridian + alt_m) * T::pi() / lit(180.0);
        north_per_deg.is_finite().then_some(Self {
            lat_deg,
            lon_deg,
            alt_m,
            north_per_deg,
        })
    }

    /// Latitude, longitude (degrees) and altitude (m) of the origin.
    pub fn lat_lon_alt(&self) -> (T, T, T) {
        (self.lat_deg, self.lon_deg, self.alt_m)
    }

    /// The fix's position in the local flat-earth NED frame, m (error: see the module docs). `None` for a
    /// non-finite fix, |lat| ≥ 90°, or a result that overflows. Longitude differences are wrapped to ±180°.
    pub fn to_ned(&self, lat_deg: T, lon_deg: T, alt_m: T) -> Option<Vector3<T>> {
        let finite = lat_deg.is_finite() && lon_deg.is_finite() && alt_m.is_finite();
        if !finite || lat_deg.abs() >= lit(90.0) {
            return None;
        }
        let deg = T::pi() / lit(180.0);
        let mut dlon = lon_deg - self.lon_deg;
        let full: T = lit(360.0);
        let half: T = lit(180.0);
        if dlon.abs() > full * lit(2.0) {
            return None;
        }
        while dlon > half {
            dlon -= full;
        }
        while dlon < -half {
            dlon += full;
        }
        let phi = lat_deg * deg;
        let (s, c) = phi.sin_cos();
        let prime_vertical = lit::<T>(WGS84_A) / (T::one() - lit::<T>(WGS84_E2) * s * s).sqrt();
        let north = (lat_deg - self.lat_deg) * self.north_per_deg;
        let east = dlon * deg * (prime_vertical + self.alt_m) * c;
        let ned = Vector3::new(north, east, self.alt_m - alt_m);
        // Finite inputs can still overflow (altitudes of ±10³⁰⁸ m): refused like a non-finite fix.
        ned.iter().all(|v| v.is_finite()).then_some(ned)
    }

    /// The inverse of [`GeodeticOrigin::to_ned`]: latitude, longitude (degrees, wrapped to ±180°) and altitude (m)
    /// of a point given in the local flat-earth NED frame, m. `None` for a non-finite point or one whose latitude
    /// would reach ±90°. `to_ned(from_ned(p)) = p` to rounding.
    pub fn from_ned(&self, ned: Vector3<T>) -> Option<(T, T, T)> {
        if !(ned.x.is_finite() && ned.y.is_finite() && ned.z.is_finite()) {
            return None;
        }
        let lat_deg = self.lat_deg + ned.x / self.north_per_deg;
        if !lat_deg.is_finite() || lat_deg.abs() >= lit(90.0) {
            return None;
        }
        let deg = T::pi() / lit(180.0);
        let (s, c) = (lat_deg * deg).sin_cos();
        let prime_vertical = lit::<T>(WGS84_A) / (T::one() - lit::<T>(WGS84_E2) * s * s).sqrt();
        let mut lon_deg = self.lon_deg + ned.y / (deg * (prime_vertical + self.alt_m) * c);
        let (full, half): (T, T) = (lit(360.0), lit(180.0));
        if !lon_deg.is_finite() {
            return None;
        }
        lon_deg -= full * ((lon_deg + half) / full).floor();
        Some((lat_deg, lon_deg, self.alt_m - ned.z))
    }
}

/// One GPS fix: receiver time (s, any epoch, increasing), latitude and longitude (degrees), altitude (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpsFix<T> {
    /// Time of the fix, s.
    pub t: T,
    /// Latitude, degrees north.
    pub lat_deg: T,
    /// Longitude, degrees east.
    pub lon_deg: T,
    /// Ellipsoidal altitude, m.
    pub alt_m: T,
}

/// Settings of the [`GpsSmoother`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpsConfig<T> {
    /// Jerk power spectral density per horizontal axis, m²/s⁵.
    pub jerk_psd: T,
    /// Horizontal position noise of a fix, 1σ per axis, m (the seed quotes ≈ 10 m GPS error).
    pub position_sigma: T,
    /// Initial velocity 1σ, m/s, and acceleration 1σ, m/s², at the first fix.
    pub initial_sigma: [T; 2],
    /// Gate on the NIS of each fix (`None`: accept all).
    pub gate: Option<Confidence>,
    /// A gap between fixes longer than this (s), forwards or backwards (a receiver clock jump, a bogus first
    /// time), restarts the filter at the new fix; a smaller step back, or a repeated time, is refused.
    pub max_gap: T,
    /// After this many consecutive gated fixes, restart at the next fix (the vehicle really moved).
    pub max_consecutive_rejects: u8,
}

impl<T: RealField + Copy> Default for GpsConfig<T> {
    fn default() -> Self {
        Self {
            jerk_psd: lit(0.1),
            position_sigma: lit(5.0),
            initial_sigma: [lit(20.0), lit(5.0)],
            gate: Some(Confidence::P99),
            max_gap: lit(30.0),
            max_consecutive_rejects: 5,
        }
    }
}

/// What the smoother reports after each accepted, gated or restarting fix (local NED, horizontal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpsEstimate<T> {
    /// Time of the fix, s.
    pub t: T,
    /// Filtered position [north, east], m.
    pub position: Vector2<T>,
    /// Filtered velocity [north, east], m/s.
    pub velocity: Vector2<T>,
    /// 1σ of position [north, east], m.
    pub position_sigma: Vector2<T>,
    /// 1σ of velocity [north, east], m/s.
    pub velocity_sigma: Vector2<T>,
    /// Down coordinate of the fix, m (not filtered: the seed's filter is planar).
    pub down: T,
    /// NIS of the fix (0 on a restart).
    pub nis: T,
    /// The fix was rejected by the gate; the estimate is the prediction to `t`.
    pub gated: bool,
    /// The filter (re)started at this fix.
    pub restarted: bool,
    /// The restart was caused by the time going back by more than [`GpsConfig::max_gap`] (a clock jump).
    pub time_jump: bool,
}

/// Smooths GPS fixes arriving at irregular times with the constant-acceleration model (north/east).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpsSmoother<T: RealField + Copy> {
    config: GpsConfig<T>,
    origin: Option<GeodeticOrigin<T>>,
    filter: PositionFilter<T>,
    last_t: Option<T>,
    rejects: u8,
}

impl<T: RealField + Copy> GpsSmoother<T> {
    /// A smoother whose NED origin is the first fix. `Err(InvalidParameter)` for non-positive or non-finite
    /// settings.
    pub fn new(config: GpsConfig<T>) -> Result<Self, KalmanError> {
        let positive = |v: T| v.is_finite() && v > T::zero();
        let ok = positive(config.jerk_psd)
            && positive(config.position_sigma)
            && positive(config.max_gap)
            && config.initial_sigma.iter().all(|s| positive(*s));
        if !ok {
            return Err(KalmanError::InvalidParameter);
        }
        let [sv, sa] = config.initial_sigma;
        let filter = PositionFilter::new(CaConfig {
            dt: T::one(),
            jerk_psd: config.jerk_psd,
            position_sigma: config.position_sigma,
            initial_sigma: [config.position_sigma, sv, sa],
            covariance_update: CovarianceUpdate::Joseph,
        })?;
        Ok(Self {
            config,
            origin: None,
            filter,
            last_t: None,
            rejects: 0,
        })
    }

    /// A smoother with a given NED origin.
    pub fn with_origin(config: GpsConfig<T>, origin: GeodeticOrigin<T>) -> Result<Self, KalmanError> {
        let mut s = Self::new(config)?;
        s.origin = Some(origin);
        Ok(s)
    }

    /// The NED origin (set by the first fix unless given).
    pub fn origin(&self) -> Option<GeodeticOrigin<T>> {
        self.origin
    }

    /// The filter (state `[n, e, vn, ve, an, ae]`).
    pub fn filter(&self) -> &PositionFilter<T> {
        &self.filter
    }

    /// Processes one fix. Refused, nothing changed: a non-finite fix or |lat| ≥ 90° (`NonFiniteInput`), a time not
    /// after the previous fix but within [`GpsConfig::max_gap`] of it (`InvalidTimeStep`: out of order or
    /// repeated), or a numerical failure of the filter. A time more than `max_gap` before the previous fix restarts
    /// the filter there ([`GpsEstimate::time_jump`]), so a clock jump or a bogus time costs one fix, not the rest.
    ///
    /// Times are used as differences of `T`: with `f32` pass times since the start of the session, not since an
    /// epoch (at t = 10⁹ s an f32 time is quantised to 64 s).
    pub fn push(&mut self, fix: GpsFix<T>) -> Result<GpsEstimate<T>, KalmanError> {
        if !fix.t.is_finite() {
            return Err(KalmanError::NonFiniteInput);
        }
        let origin = match self.origin {
            Some(o) => o,
            None => GeodeticOrigin::new(fix.lat_deg, fix.lon_deg, fix.alt_m).ok_or(KalmanError::NonFiniteInput)?,
        };
        let ned = origin
            .to_ned(fix.lat_deg, fix.lon_deg, fix.alt_m)
            .ok_or(KalmanError::NonFiniteInput)?;
        let z = Vector2::new(ned.x, ned.y);
        let sigma = self.config.position_sigma;
        let dt = match self.last_t {
            Some(t0) => {
                let dt = fix.t - t0;
                if !dt.is_finite() || (dt <= T::zero() && -dt <= self.config.max_gap) {
                    return Err(KalmanError::InvalidTimeStep);
                }
                Some(dt)
            }
            None => None,
        };
        let time_jump = dt.is_some_and(|dt| dt < T::zero());
        let restart = match dt {
            None => true,
            Some(dt) => time_jump || dt > self.config.max_gap || self.rejects >= self.config.max_consecutive_rejects,
        };
        let mut next = self.filter;
        let (nis, gated) = if restart {
            let [sv, sa] = self.config.initial_sigma;
            let x0 = Vector6::from([z.x, z.y, T::zero(), T::zero(), T::zero(), T::zero()]);
            next.set_estimate(
                x0,
                Matrix3::from_diagonal(&Vector3::new(sigma * sigma, sv * sv, sa * sa)),
            )?;
            (T::zero(), false)
        } else {
            let _ = next.predict_dt(dt.unwrap_or_else(T::one))?;
            let info = next.update(z, self.config.gate.and_then(|c| Gate::chi_square(2, c)))?;
            (info.nis, info.gated)
        };
        self.filter = next;
        self.origin = Some(origin);
        self.last_t = Some(fix.t);
        self.rejects = if gated { self.rejects.saturating_add(1) } else { 0 };
        let x = self.filter.state();
        let p = self.filter.axis_covariance();
        Ok(GpsEstimate {
            t: fix.t,
            position: Vector2::new(x[0], x[1]),
            velocity: Vector2::new(x[2], x[3]),
            position_sigma: Vector2::repeat(p[(0, 0)].sqrt()),
            velocity_sigma: Vector2::repeat(p[(1, 1)].sqrt()),
            down: ned.z,
            nis,
            gated,
            restarted: restart,
            time_jump,
        })
    }
}
