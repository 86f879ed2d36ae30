//! Following a route: the active leg, waypoint switching, arrival, and the guidance command.

use archytas_math::Real;

use crate::geo::{distance, track_position, Waypoint};
use crate::guidance::{reference_point, steer_to, Params};
use crate::NavError;

/// What the navigator commands after one position fix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guidance<T> {
    /// Index in the route of the waypoint being flown to (the end of the active leg).
    pub target: usize,
    /// Cross-track error from the active leg, m, positive right of the path.
    pub cross_track: T,
    /// Distance flown along the active leg, m (to the foot of the perpendicular).
    pub along_track: T,
    /// Distance from the vehicle to the target waypoint, m.
    pub distance_to_go: T,
    /// Course command, rad from true north in [0, 2π): the line of sight to the L1 point.
    pub course: T,
    /// Lateral acceleration command, m/s², positive right.
    pub lateral_accel: T,
    /// Bank command of a coordinated turn, rad, positive right wing down, within ±`max_bank`.
    pub bank: T,
    /// Waypoints reached during this update (0, or more when the vehicle passed several).
    pub reached: usize,
    /// Whether the destination (the route's last waypoint) has been reached; the guidance then
    /// keeps steering toward it.
    pub arrived: bool,
    /// Whether the ground speed was too low to steer by (no lateral command).
    pub low_speed: bool,
}

/// Follows a route of waypoints, start first and destination last, stored by the caller.
///
/// Leg `i` runs from `route[i]` to `route[i + 1]`. A waypoint is reached within the acceptance
/// radius of it or on passing the perpendicular through it (along-track distance ≥ the leg's
/// length), so a vehicle blown wide of a waypoint still goes on to the next leg instead of
/// circling back. The last waypoint reached is the arrival.
#[derive(Clone, Copy, Debug)]
pub struct Navigator<'a, T> {
    route: &'a [Waypoint<T>],
    params: Params<T>,
    target: usize,
    arrived: bool,
}

impl<'a, T: Real> Navigator<'a, T> {
    /// A navigator at the start of `route`. Errors: fewer than two waypoints, an invalid
    /// waypoint or a zero-length leg (its index), invalid `params`.
    pub fn new(route: &'a [Waypoint<T>], params: Params<T>) -> Result<Self, NavError> {
        params.validate()?;
        if route.len() < 2 {
            return Err(NavError::RouteTooShort);
        }
        for (i, w) in route.iter().enumerate() {
            if !w.is_valid() {
                return Err(NavError::InvalidWaypoint(i));
            }
            if i > 0 && distance(&route[i - 1], w) <= T::ZERO {
                return Err(NavError::ZeroLengthLeg(i));
            }
        }
        Ok(Self {
            route,
            params,
            target: 1,
            arrived: false,
        })
    }

    /// The settings.
    pub fn params(&self) -> &Params<T> {
        &self.params
    }
    /// The route.
    pub fn route(&self) -> &'a [Waypoint<T>] {
        self.route
    }
    /// Index of the waypoint being flown to.
    pub fn target(&self) -> usize {
        self.target
    }
    /// Whether the destination has been reached.
    pub fn arrived(&self) -> bool {
        self.arrived
    }
    /// Starts over at the first leg.
    pub fn restart(&mut self) {
        self.target = 1;
        self.arrived = false;
    }

    /// One update from a position fix `p` and the ground velocity `velocity_ne` (north, east,
    /// m/s): switches waypoints as needed, then returns the guidance. A non-finite fix or
    /// velocity is refused (`Err(InvalidFix)`) and changes nothing.
    pub fn update(&mut self, p: &Waypoint<T>, velocity_ne: (T, T)) -> Result<Guidance<T>, NavError> {
        if !(p.is_valid() && velocity_ne.0.is_finite() && velocity_ne.1.is_finite()) {
            return Err(NavError::InvalidFix);
        }
        let (vn, ve) = velocity_ne;
        let l1 = self.params.l1_distance((vn * vn + ve * ve).sqrt());
        let mut reached = 0;
        loop {
            let (a, b) = (&self.route[self.target - 1], &self.route[self.target]);
            let track = track_position(a, b, p);
            let to_go = distance(p, b);
            if !self.arrived && (to_go <= self.params.acceptance_radius || track.along_track >= track.leg_length) {
                reached += 1;
                if self.target + 1 < self.route.len() {
                    self.target += 1;
                    continue;
                }
                self.arrived = true;
            }
            // After arrival, steer straight at the destination; before, at the L1 point.
            let aim = if self.arrived {
                *b
            } else {
                reference_point(a, &track, l1)
            };
            let cmd = steer_to(&self.params, p, velocity_ne, &aim, l1);
            return Ok(Guidance {
                target: self.target,
                cross_track: track.cross_track,
                along_track: track.along_track,
                distance_to_go: to_go,
                course: cmd.course,
                lateral_accel: cmd.accel,
                bank: cmd.bank,
                reached,
                arrived: self.arrived,
                low_speed: cmd.low_speed,
            });
        }
    }
}
