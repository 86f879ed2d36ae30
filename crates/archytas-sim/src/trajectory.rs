//! Trajectories: segments flown by the rigid body under a simple guidance law (flight mode) or
//! prescribed analytically (kinematic mode), and the truth they produce.

use crate::body::{rk4_step, Loads, RigidBody, State};
use archytas_math::{EulerAngles, UnitQuaternion, Vector3};

/// Gravity used by the simulator, m/s² (NED +z).
pub const G: f64 = archytas_math::STANDARD_GRAVITY;

/// One piece of a trajectory. Angles in degrees and rates in °/s (scenario-file units).
#[derive(Clone, Copy, Debug, PartialEq)]
// Internally tagged enums need serde's `alloc`: scenario files only (feature `std`).
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields))]
pub enum Segment {
    /// Kinematic: at rest.
    Still {
        /// s.
        duration: f64,
    },
    /// Kinematic: turn by `angle_deg` about a body axis with a smooth (quintic) rate profile.
    Rotate {
        /// s.
        duration: f64,
        /// Body axis (normalised).
        axis: [f64; 3],
        /// Total angle, degrees.
        angle_deg: f64,
    },
    /// Kinematic: a hand-held figure-eight (lemniscate in the horizontal plane, with roll and
    /// pitch swinging along).
    FigureEight {
        /// s.
        duration: f64,
        /// Half-width of the eight, m.
        size_m: f64,
        /// Period of one eight, s.
        period_s: f64,
        /// Amplitude of the roll swing, degrees.
        tilt_deg: f64,
    },
    /// Kinematic: BROAD-like hand-held motion: sums of sines in roll, pitch, yaw and position.
    Handheld {
        /// s.
        duration: f64,
        /// Angle amplitude, degrees.
        amplitude_deg: f64,
        /// Base frequency, Hz.
        frequency_hz: f64,
        /// Translation amplitude, m.
        translation_m: f64,
    },
    /// Flight: straight, wings level.
    Level {
        /// s.
        duration: f64,
    },
    /// Flight: coordinated level turn at a bank angle (ψ̇ = g tan φ / V).
    Turn {
        /// s.
        duration: f64,
        /// Bank angle, degrees (positive: right turn).
        bank_deg: f64,
    },
    /// Flight: straight climb (or descent) at a path angle.
    Climb {
        /// s.
        duration: f64,
        /// Path angle, degrees.
        angle_deg: f64,
    },
    /// Flight: an inside loop of radius `radius_m` (pitch rate V/R for 2πR/V s).
    Loop {
        /// m.
        radius_m: f64,
    },
    /// Flight: aileron rolls at `rate_dps` (path held straight).
    Roll {
        /// Number of full rolls.
        turns: f64,
        /// °/s.
        rate_dps: f64,
    },
}

/// How a trajectory is produced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Analytic attitude and position (test motions).
    Kinematic,
    /// The rigid body under forces and moments.
    Flight,
}

/// Why a segment cannot be flown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentError {
    /// A flight segment in kinematic mode or a kinematic one in flight mode.
    WrongMode,
    /// Duration, size or rate not finite and positive.
    BadValue(&'static str),
    /// The load factor would exceed the vehicle's limit.
    LoadFactor,
    /// Bank or climb angle too steep for this guidance (|bank| < 80°, |climb| < 60°).
    TooSteep(&'static str),
}

/// Flight parameters of the guidance law.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlightParams {
    /// True airspeed, m/s (default 25).
    pub speed_mps: f64,
    /// Largest roll rate of the guidance, °/s (default 60).
    pub roll_rate_dps: f64,
    /// Largest pitch rate of the guidance, °/s (default 20).
    pub pitch_rate_dps: f64,
    /// Largest load factor, g (default 8).
    pub max_load: f64,
    /// Initial heading, degrees (default 0: north).
    pub heading_deg: f64,
}

impl Default for FlightParams {
    fn default() -> Self {
        Self {
            speed_mps: 25.0,
            roll_rate_dps: 60.0,
            pitch_rate_dps: 20.0,
            max_load: 8.0,
            heading_deg: 0.0,
        }
    }
}

fn positive(x: f64, what: &'static str) -> Result<(), SegmentError> {
    if x.is_finite() && x > 0.0 && x < 1e7 {
        Ok(())
    } else {
        Err(SegmentError::BadValue(what))
    }
}

impl Segment {
    /// Whether it is a flight segment.
    pub fn is_flight(&self) -> bool {
        matches!(
            self,
            Self::Level { .. } | Self::Turn { .. } | Self::Climb { .. } | Self::Loop { .. } | Self::Roll { .. }
        )
    }
    /// Whether its rows are scored by default (all but `still`).
    pub fn moving(&self) -> bool {
        !matches!(self, Self::Still { .. })
    }
    /// Its duration, s (loops and rolls from speed and rate).
    pub fn duration(&self, fp: &FlightParams) -> f64 {
        match *self {
            Self::Still { duration }
            | Self::Rotate { duration, .. }
            | Self::FigureEight { duration, .. }
            | Self::Handheld { duration, .. }
            | Self::Level { duration }
            | Self::Turn { duration, .. }
            | Self::Climb { duration, .. } => duration,
            Self::Loop { radius_m } => core::f64::consts::TAU * radius_m / fp.speed_mps,
            Self::Roll { turns, rate_dps } => 360.0 * turns / rate_dps,
        }
    }
    /// Checks it can be flown in `mode`.
    pub fn check(&self, mode: Mode, fp: &FlightParams) -> Result<(), SegmentError> {
        if self.is_flight() != (mode == Mode::Flight) {
            return Err(SegmentError::WrongMode);
        }
        let n_of = |a: f64| 1.0 / libm::cos(a.to_radians());
        match *self {
            Self::Still { duration } | Self::Level { duration } => positive(duration, "duration"),
            Self::Rotate {
                duration,
                axis,
                angle_deg,
            } => {
                positive(duration, "duration")?;
                let n = Vector3::from(axis).norm();
                if !(n.is_finite() && n > 1e-9) {
                    return Err(SegmentError::BadValue("axis"));
                }
                if !angle_deg.is_finite() {
                    return Err(SegmentError::BadValue("angle_deg"));
                }
                Ok(())
            }
            Self::FigureEight {
                duration,
                size_m,
                period_s,
                tilt_deg,
            } => {
                positive(duration, "duration")?;
                positive(size_m, "size_m")?;
                positive(period_s, "period_s")?;
                if !(tilt_deg.is_finite() && tilt_deg.abs() < 80.0) {
                    return Err(SegmentError::TooSteep("tilt_deg"));
                }
                Ok(())
            }
            Self::Handheld {
                duration,
                amplitude_deg,
                frequency_hz,
                translation_m,
            } => {
                positive(duration, "duration")?;
                positive(frequency_hz, "frequency_hz")?;
                if !(translation_m.is_finite() && translation_m >= 0.0) {
                    return Err(SegmentError::BadValue("translation_m"));
                }
                // The amplitude of pitch (sum of two sines) stays below 90°.
                if !(0.0..45.0).contains(&amplitude_deg) {
                    return Err(SegmentError::TooSteep("amplitude_deg"));
                }
                Ok(())
            }
            Self::Turn { duration, bank_deg } => {
                positive(duration, "duration")?;
                if !(bank_deg.is_finite() && bank_deg.abs() < 80.0) {
                    return Err(SegmentError::TooSteep("bank_deg"));
                }
                if n_of(bank_deg) > fp.max_load {
                    return Err(SegmentError::LoadFactor);
                }
                Ok(())
            }
            Self::Climb { duration, angle_deg } => {
                positive(duration, "duration")?;
                if !(angle_deg.is_finite() && angle_deg.abs() < 60.0) {
                    return Err(SegmentError::TooSteep("angle_deg"));
                }
                Ok(())
            }
            Self::Loop { radius_m } => {
                positive(radius_m, "radius_m")?;
                if 1.0 + fp.speed_mps * fp.speed_mps / (G * radius_m) > fp.max_load {
                    return Err(SegmentError::LoadFactor);
                }
                Ok(())
            }
            Self::Roll { turns, rate_dps } => {
                positive(turns, "turns")?;
                positive(rate_dps, "rate_dps")?;
                if rate_dps > 720.0 {
                    return Err(SegmentError::BadValue("rate_dps"));
                }
                Ok(())
            }
        }
    }
}

/// The truth at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth {
    /// Time, s.
    pub t: f64,
    /// Position, NED, m.
    pub pos: Vector3<f64>,
    /// Velocity, NED, m/s.
    pub vel: Vector3<f64>,
    /// Attitude body → NED.
    pub att: UnitQuaternion<f64>,
    /// Body rates, rad/s.
    pub omega: Vector3<f64>,
    /// Specific force (non-gravitational force per mass), body axes, m/s².
    pub specific_force: Vector3<f64>,
}

/// Smooth 0 → 1 ramp on [0, 1] (quintic smoothstep) with its first two derivatives.
fn smoothstep(u: f64) -> (f64, f64, f64) {
    if u <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if u >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let (u2, u3) = (u * u, u * u * u);
    (
        u3 * (10.0 - 15.0 * u + 6.0 * u2),
        30.0 * u2 * (1.0 - u) * (1.0 - u),
        60.0 * u * (1.0 - u) * (1.0 - 2.0 * u),
    )
}

/// `w(t) a sin(2π f t + φ)` and its two time derivatives, with `w` a 1 s smoothstep in and out
/// of [0, dur] (shorter for short segments), so every motion starts and ends at rest.
fn wave(t: f64, dur: f64, a: f64, f: f64, ph: f64) -> (f64, f64, f64) {
    let ramp = (0.25 * dur).min(1.0);
    let (wi, wi1, wi2) = smoothstep(t / ramp);
    let (wo, wo1, wo2) = smoothstep((dur - t) / ramp);
    let (w, w1, w2) = (
        wi * wo,
        (wi1 * wo - wi * wo1) / ramp,
        (wi2 * wo - 2.0 * wi1 * wo1 + wi * wo2) / (ramp * ramp),
    );
    let om = core::f64::consts::TAU * f;
    let (s, c) = (libm::sin(om * t + ph), libm::cos(om * t + ph));
    let (x, x1, x2) = (a * s, a * om * c, -a * om * om * s);
    (w * x, w1 * x + w * x1, w2 * x + 2.0 * w1 * x1 + w * x2)
}

/// Euler-angle deltas `(angle, rate)` for roll, pitch, yaw and position deltas (NED)
/// `(x, ẋ, ẍ)`.
type WaveMotion = ([(f64, f64); 3], [(f64, f64, f64); 3]);

/// The attitude delta (Euler angles and their rates) and position delta (NED, with velocity
/// and acceleration) of a wave segment at time `t` into it.
fn wave_motion(seg: &Segment, t: f64) -> WaveMotion {
    let zero = [(0.0, 0.0, 0.0); 3];
    match *seg {
        Segment::FigureEight {
            duration,
            size_m,
            period_s,
            tilt_deg,
        } => {
            let f = 1.0 / period_s;
            let a = tilt_deg.to_radians();
            let r = wave(t, duration, a, f, 0.0);
            let p = wave(t, duration, 0.5 * a, 2.0 * f, 0.0);
            let y = wave(t, duration, 0.5 * a, f, 0.5);
            let x = wave(t, duration, size_m, f, 0.0);
            let yy = wave(t, duration, 0.5 * size_m, 2.0 * f, 0.0);
            ([(r.0, r.1), (p.0, p.1), (y.0, y.1)], [x, yy, (0.0, 0.0, 0.0)])
        }
        Segment::Handheld {
            duration,
            amplitude_deg,
            frequency_hz,
            translation_m,
        } => {
            let (a, f, d) = (amplitude_deg.to_radians(), frequency_hz, translation_m);
            let sum = |a1: f64, f1: f64, p1: f64, f2: f64, p2: f64| {
                let u = wave(t, duration, a1, f * f1, p1);
                let v = wave(t, duration, 0.5 * a1, f * f2, p2);
                (u.0 + v.0, u.1 + v.1, u.2 + v.2)
            };
            let r = sum(a, 1.0, 0.0, 2.3, 1.1);
            let p = sum(0.8 * a, 0.7, 0.4, 1.9, 2.0);
            let y = sum(1.2 * a, 0.45, 1.3, 1.3, 0.2);
            let x = sum(d, 0.6, 0.0, 1.7, 0.9);
            let yy = sum(d, 0.8, 1.5, 1.4, 0.3);
            let z = sum(0.5 * d, 1.1, 0.7, 2.1, 1.7);
            ([(r.0, r.1), (p.0, p.1), (y.0, y.1)], [x, yy, z])
        }
        _ => ([(0.0, 0.0); 3], zero),
    }
}

/// The truth of a kinematic segment `seg` at `t` s into it, starting at attitude `q0` and
/// position `p0`. Body rates from the Euler-angle rates by eq. 2.19–2.22 (archytas-math).
pub fn kinematic_truth(seg: &Segment, t: f64, q0: UnitQuaternion<f64>, p0: Vector3<f64>) -> Truth {
    let gravity = Vector3::new(0.0, 0.0, G);
    let (att, omega, pos, vel, acc) = match *seg {
        Segment::Rotate {
            duration,
            axis,
            angle_deg,
        } => {
            let axis = Vector3::from(axis).try_normalize().unwrap_or(Vector3::z_axis());
            let (s, s1, _) = smoothstep(t / duration);
            let a = angle_deg.to_radians();
            let dq = UnitQuaternion::from_rotation_vector(axis * (a * s));
            (
                q0 * dq,
                axis * (a * s1 / duration),
                p0,
                Vector3::zeros(),
                Vector3::zeros(),
            )
        }
        Segment::FigureEight { .. } | Segment::Handheld { .. } => {
            let (e, p) = wave_motion(seg, t);
            let angles = EulerAngles::new(e[0].0, e[1].0, e[2].0);
            let rates = EulerAngles::new(e[0].1, e[1].1, e[2].1);
            let omega = angles.body_rates_from_euler_rates(&rates);
            (
                q0 * angles.to_quaternion(),
                omega,
                p0 + Vector3::new(p[0].0, p[1].0, p[2].0),
                Vector3::new(p[0].1, p[1].1, p[2].1),
                Vector3::new(p[0].2, p[1].2, p[2].2),
            )
        }
        _ => (q0, Vector3::zeros(), p0, Vector3::zeros(), Vector3::zeros()),
    };
    Truth {
        t,
        pos,
        vel,
        att,
        omega,
        specific_force: att.inverse_rotate(acc - gravity),
    }
}

/// The guidance law of flight mode: body-rate command from the segment, then the loads that
/// make the rate loop (20 /s) and the velocity loop (2 /s; holds `(V, 0, 0)` in body axes) follow.
#[derive(Clone, Copy, Debug)]
pub struct Guidance {
    /// The vehicle.
    pub body: RigidBody,
    /// Its flight parameters.
    pub params: FlightParams,
}

impl Guidance {
    /// The commanded body rates (rad/s) in `seg` at `t` s into it.
    pub fn rate_command(&self, seg: &Segment, s: &State) -> Vector3<f64> {
        let fp = &self.params;
        let v = fp.speed_mps;
        match *seg {
            Segment::Loop { radius_m } => Vector3::new(0.0, v / radius_m, 0.0),
            Segment::Roll { rate_dps, .. } => Vector3::new(rate_dps.to_radians(), 0.0, 0.0),
            _ => {
                let (bank, climb) = match *seg {
                    Segment::Turn { bank_deg, .. } => (bank_deg.to_radians(), 0.0),
                    Segment::Climb { angle_deg, .. } => (0.0, angle_deg.to_radians()),
                    _ => (0.0, 0.0),
                };
                let e = s.att.euler_angles();
                let lim = |x: f64, l: f64| x.clamp(-l, l);
                let roll = archytas_math::wrap_pi(bank - e.roll);
                let phi_dot = lim(2.0 * roll, fp.roll_rate_dps.to_radians());
                let theta_dot = lim(2.0 * (climb - e.pitch), fp.pitch_rate_dps.to_radians());
                let psi_dot = G * libm::tan(e.roll) / v.max(1.0);
                // eq. 2.19-2.22.
                e.body_rates_from_euler_rates(&EulerAngles::new(phi_dot, theta_dot, psi_dot))
            }
        }
    }

    /// The loads (total force with gravity, moment) at state `s` for rate command `w_cmd`.
    pub fn loads(&self, s: &State, w_cmd: Vector3<f64>) -> Loads {
        let m = self.body.mass;
        let wdot = (w_cmd - s.omega) * 20.0;
        let v_cmd = Vector3::new(self.params.speed_mps, 0.0, 0.0);
        // m(v̇ + ω × v) = F (eq. 2.12) with v̇ = 2 (v_cmd − v).
        let force = crate::body::body_acceleration((v_cmd - s.vel) * 2.0, s.omega, s.vel) * m;
        Loads {
            force,
            moment: self.body.moments(s.omega, wdot),
        }
    }

    /// The specific force (body, m/s²) of loads `l` at attitude `att`: `(F − m g)/m`.
    pub fn specific_force(&self, l: &Loads, att: UnitQuaternion<f64>) -> Vector3<f64> {
        l.force * (1.0 / self.body.mass) - att.inverse_rotate(Vector3::new(0.0, 0.0, G))
    }

    /// One RK4 step of `dt` in `seg`; returns the new state and the truth at its end.
    pub fn step(&self, seg: &Segment, s: &State, t_end: f64, dt: f64) -> (State, Truth) {
        let w_cmd = self.rate_command(seg, s);
        let next = rk4_step(&self.body, s, dt, |x| self.loads(x, w_cmd));
        let l = self.loads(&next, w_cmd);
        let truth = Truth {
            t: t_end,
            pos: next.pos,
            vel: next.vel_ned(),
            att: next.att,
            omega: next.omega,
            specific_force: self.specific_force(&l, next.att),
        };
        (next, truth)
    }

    /// The trimmed initial state: level at the commanded speed and heading.
    pub fn initial_state(&self) -> State {
        State {
            pos: Vector3::zeros(),
            vel: Vector3::new(self.params.speed_mps, 0.0, 0.0),
            omega: Vector3::zeros(),
            att: EulerAngles::new(0.0, 0.0, self.params.heading_deg.to_radians()).to_quaternion(),
        }
    }
}
