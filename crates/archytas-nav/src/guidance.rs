//! Lateral guidance: the L1 law of Park, Deyst and How (2004), on the great circle of a leg.
//!
//! The vehicle aims at a reference point on the path a distance L1 ahead of it and commands the
//! lateral acceleration that puts it on a circle through that point:
//! `a = 2 V² sin η / L1`, where V is the ground speed and η the angle from the ground velocity
//! to the line of sight to the reference point. With `L1 = ζ T V / π` the linearised cross-track
//! dynamics are a second-order system of damping ζ and period T, whatever the speed (the law's
//! main property, and why it holds in wind: it steers the ground track, not the heading). A
//! coordinated turn flies that acceleration at the bank angle `φ = atan(a / g)`.

use archytas_math::{wrap_pi, Real, STANDARD_GRAVITY};

use crate::geo::{bearing, destination, TrackPosition, Waypoint};
use crate::NavError;

/// Settings of the guidance and of the waypoint logic, with their defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params<T> {
    /// Period T of the cross-track response, s. Default 20 s (a small fixed-wing aircraft; a
    /// shorter period tracks tighter and needs more bank).
    pub l1_period: T,
    /// Damping ζ of the cross-track response. Default 0.75.
    pub l1_damping: T,
    /// The smallest L1 distance, m (the law's L1 = ζ T V / π shrinks with the speed). Default 10 m.
    pub l1_min: T,
    /// A waypoint is reached within this distance of it, m. Default 30 m. It is also reached when
    /// the vehicle passes the perpendicular through it, at any distance.
    pub acceptance_radius: T,
    /// The bank command's limit, rad. Default 45° (lateral acceleration ≤ 1 g).
    pub max_bank: T,
    /// Below this ground speed the course over ground is not used (no lateral command), m/s.
    /// Default 1 m/s.
    pub min_speed: T,
}

impl<T: Real> Default for Params<T> {
    fn default() -> Self {
        Self {
            l1_period: T::lit(20.0),
            l1_damping: T::lit(0.75),
            l1_min: T::lit(10.0),
            acceptance_radius: T::lit(30.0),
            max_bank: T::lit(45.0).to_radians(),
            min_speed: T::ONE,
        }
    }
}

impl<T: Real> Params<T> {
    /// Checks every field: finite, positive periods, distances and speeds, damping in (0, 2],
    /// bank limit in (0, 90°).
    pub fn validate(&self) -> Result<(), NavError> {
        let pos = |v: T| v.is_finite() && v > T::ZERO;
        let ok = pos(self.l1_period)
            && pos(self.l1_damping)
            && self.l1_damping <= T::TWO
            && pos(self.l1_min)
            && pos(self.acceptance_radius)
            && pos(self.max_bank)
            && self.max_bank < T::FRAC_PI_2
            && pos(self.min_speed);
        if ok {
            Ok(())
        } else {
            Err(NavError::InvalidParams)
        }
    }

    /// The L1 distance at ground speed `speed` (m/s): `max(ζ T V / π, l1_min)`, m.
    pub fn l1_distance(&self, speed: T) -> T {
        (self.l1_damping * self.l1_period * speed / T::PI).max(self.l1_min)
    }
}

/// The lateral command toward a reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LateralCommand<T> {
    /// The course to fly (the line of sight to the reference point), rad from true north, [0, 2π).
    pub course: T,
    /// Lateral acceleration, m/s², positive to the right (a right turn).
    pub accel: T,
    /// Bank angle of a coordinated turn with that acceleration, rad, positive right wing down,
    /// limited to ±`max_bank`.
    pub bank: T,
    /// Whether the ground speed was below `min_speed` (then `accel` and `bank` are 0).
    pub low_speed: bool,
}

/// The L1 command for a vehicle at `p` moving at `velocity_ne` (north, east ground velocity,
/// m/s) toward the point `target`, with `l1` the L1 distance used (m).
pub fn steer_to<T: Real>(
    params: &Params<T>,
    p: &Waypoint<T>,
    velocity_ne: (T, T),
    target: &Waypoint<T>,
    l1: T,
) -> LateralCommand<T> {
    let course = bearing(p, target);
    let (vn, ve) = velocity_ne;
    let speed = (vn * vn + ve * ve).sqrt();
    if speed.is_nan() || speed < params.min_speed {
        return LateralCommand {
            course,
            accel: T::ZERO,
            bank: T::ZERO,
            low_speed: true,
        };
    }
    // η beyond ±90° (flying away) commands the full turn toward the target.
    let eta = wrap_pi(course - ve.atan2(vn)).clamp(-T::FRAC_PI_2, T::FRAC_PI_2);
    let accel = T::TWO * speed * speed * eta.sin() / l1;
    let bank = (accel / T::lit(STANDARD_GRAVITY))
        .atan2(T::ONE)
        .clamp(-params.max_bank, params.max_bank);
    LateralCommand {
        course,
        accel,
        bank,
        low_speed: false,
    }
}

/// The L1 reference point on the leg from `a` (whose geometry relative to the vehicle is
/// `track`): `√(L1² − e²)` ahead of the foot of the perpendicular, or the foot itself when the
/// cross-track error e is larger than L1 (the vehicle then heads straight for the path).
pub fn reference_point<T: Real>(a: &Waypoint<T>, track: &TrackPosition<T>, l1: T) -> Waypoint<T> {
    let e = track.cross_track;
    let ahead = if e.abs() < l1 {
        (l1 * l1 - e * e).sqrt()
    } else {
        T::ZERO
    };
    destination(a, track.leg_bearing, track.along_track + ahead)
}
