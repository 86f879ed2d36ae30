//! Great-circle geometry on a spherical earth: distance, bearing, destination, cross-track and
//! along-track distance.
//!
//! Positions are [`Waypoint`]s (latitude and longitude in degrees, as a GPS gives them; altitude
//! in m). Distances are in m on a sphere of the mean earth radius [`EARTH_RADIUS`]; bearings are
//! in rad, clockwise from true north, in [0, 2π). Against the WGS-84 ellipsoid a spherical
//! distance errs by at most ≈ 0.5 % (Vincenty), which for guidance only scales the leg lengths:
//! cross-track errors of a vehicle on its leg are small, and there the error is far below a GPS's.
//! Use `f64` on the host: in `f32` a latitude in degrees is quantised to ≈ 0.4 m.

use archytas_math::{wrap_pi, wrap_two_pi, Real};

/// Mean earth radius R₁ = (2a + b)/3 of WGS-84, m.
pub const EARTH_RADIUS: f64 = 6_371_008.8;

/// A point of a route: latitude, longitude (degrees, WGS-84, north and east positive) and
/// altitude (m; only carried, the guidance is lateral).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Waypoint<T> {
    /// Latitude, degrees in [−90, 90].
    pub lat_deg: T,
    /// Longitude, degrees (any finite value; differences are wrapped).
    pub lon_deg: T,
    /// Altitude, m.
    pub alt_m: T,
}

impl<T: Real> Waypoint<T> {
    /// A waypoint from latitude, longitude (degrees) and altitude (m).
    pub const fn new(lat_deg: T, lon_deg: T, alt_m: T) -> Self {
        Self {
            lat_deg,
            lon_deg,
            alt_m,
        }
    }
    /// Whether the coordinates are finite with |latitude| ≤ 90°.
    pub fn is_valid(&self) -> bool {
        self.lat_deg.is_finite()
            && self.lon_deg.is_finite()
            && self.alt_m.is_finite()
            && self.lat_deg.abs() <= T::lit(90.0)
    }
    fn lat(&self) -> T {
        self.lat_deg.to_radians()
    }
    fn lon(&self) -> T {
        self.lon_deg.to_radians()
    }
}

fn radius<T: Real>() -> T {
    T::lit(EARTH_RADIUS)
}

/// The central angle between `a` and `b` (rad), by the haversine formula (accurate at every
/// distance, including a few metres).
pub fn central_angle<T: Real>(a: &Waypoint<T>, b: &Waypoint<T>) -> T {
    let (p1, p2) = (a.lat(), b.lat());
    let dp = p2 - p1;
    let dl = wrap_pi(b.lon() - a.lon());
    let s_p = (dp * T::HALF).sin();
    let s_l = (dl * T::HALF).sin();
    let h = (s_p * s_p + p1.cos() * p2.cos() * s_l * s_l).clamp(T::ZERO, T::ONE);
    T::TWO * h.sqrt().atan2((T::ONE - h).sqrt())
}

/// The great-circle distance from `a` to `b`, m.
pub fn distance<T: Real>(a: &Waypoint<T>, b: &Waypoint<T>) -> T {
    central_angle(a, b) * radius()
}

/// The initial bearing of the great circle from `a` to `b` (rad, clockwise from true north, in
/// [0, 2π)); 0 when the two points coincide.
pub fn bearing<T: Real>(a: &Waypoint<T>, b: &Waypoint<T>) -> T {
    let (p1, p2) = (a.lat(), b.lat());
    let dl = wrap_pi(b.lon() - a.lon());
    let y = dl.sin() * p2.cos();
    let x = p1.cos() * p2.sin() - p1.sin() * p2.cos() * dl.cos();
    if y == T::ZERO && x == T::ZERO {
        return T::ZERO;
    }
    wrap_two_pi(y.atan2(x))
}

/// The point reached from `a` along the great circle of initial bearing `bearing` (rad) after
/// `distance` (m); its altitude is `a`'s.
pub fn destination<T: Real>(a: &Waypoint<T>, bearing: T, distance: T) -> Waypoint<T> {
    let d = distance / radius();
    let p1 = a.lat();
    let (sp1, cp1) = (p1.sin(), p1.cos());
    let (sd, cd) = (d.sin(), d.cos());
    let sp2 = (sp1 * cd + cp1 * sd * bearing.cos()).clamp(-T::ONE, T::ONE);
    let p2 = sp2.asin();
    let dl = (bearing.sin() * sd * cp1).atan2(cd - sp1 * sp2);
    Waypoint::new(p2.to_degrees(), wrap_pi(a.lon() + dl).to_degrees(), a.alt_m)
}

/// Where `p` is relative to the great circle from `a` to `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackPosition<T> {
    /// Cross-track distance, m: positive when `p` is to the right of the path (seen travelling
    /// from `a` to `b`), negative to the left.
    pub cross_track: T,
    /// Along-track distance from `a` to the foot of the perpendicular from `p`, m: negative
    /// behind `a`.
    pub along_track: T,
    /// The leg length |ab|, m.
    pub leg_length: T,
    /// The initial bearing of the leg from `a` (rad, [0, 2π)).
    pub leg_bearing: T,
}

/// Cross-track and along-track distance of `p` from the great circle `a` → `b` (spherical
/// right triangle: sin δxt = sin δap sin(θap − θab), tan δat = tan δap cos(θap − θab)).
pub fn track_position<T: Real>(a: &Waypoint<T>, b: &Waypoint<T>, p: &Waypoint<T>) -> TrackPosition<T> {
    let d_ap = central_angle(a, p);
    let dtheta = bearing(a, p) - bearing(a, b);
    let xt = (d_ap.sin() * dtheta.sin()).clamp(-T::ONE, T::ONE).asin();
    let at = (d_ap.sin() * dtheta.cos()).atan2(d_ap.cos());
    TrackPosition {
        cross_track: xt * radius(),
        along_track: at * radius(),
        leg_length: distance(a, b),
        leg_bearing: bearing(a, b),
    }
}
