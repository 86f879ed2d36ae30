//! Tilt-compensated compass heading (seed §6.3) and angle wrapping.

use crate::{Real, Vector3};

/// The tilt-compensated magnetic heading (rad, in (−π, π], 0 = magnetic north, positive toward
/// east) from a body-frame (FRD) magnetometer vector `m` (any unit) and roll φ / pitch θ (rad),
/// seed §6.3:
/// `MAG_X = mx cosθ + my sinφ sinθ + mz cosφ sinθ`, `MAG_Y = my cosφ − mz sinφ`,
/// `heading = atan2(−MAG_Y, MAG_X)`.
///
/// Returns `None` when the inputs are not finite or the horizontal field is zero (heading
/// undefined: vertical field or zero vector).
pub fn tilt_compensated_heading<T: Real>(m: Vector3<T>, roll: T, pitch: T) -> Option<T> {
    if !(m.is_finite() && roll.is_finite() && pitch.is_finite()) {
        return None;
    }
    let (sf, cf) = (roll.sin(), roll.cos());
    let (st, ct) = (pitch.sin(), pitch.cos());
    let mag_x = m.x * ct + m.y * sf * st + m.z * cf * st;
    let mag_y = m.y * cf - m.z * sf;
    let h2 = mag_x * mag_x + mag_y * mag_y;
    let usable = h2.is_finite() && h2 > T::EPSILON * T::EPSILON * m.norm_squared();
    if !usable {
        return None;
    }
    Some((-mag_y).atan2(mag_x))
}

/// An angle wrapped to (−π, π]. Non-finite input is returned unchanged.
pub fn wrap_pi<T: Real>(a: T) -> T {
    if !a.is_finite() {
        return a;
    }
    let mut r = a;
    if r > T::PI || r <= -T::PI {
        // One division instead of a loop: r − 2π·round(r / 2π).
        let n = (r / T::TAU + T::HALF).floor();
        r -= T::TAU * n;
        // Rounding may leave r just outside the interval.
        if r <= -T::PI {
            r += T::TAU;
        } else if r > T::PI {
            r -= T::TAU;
        }
    }
    r
}

/// An angle wrapped to [0, 2π). Non-finite input is returned unchanged.
pub fn wrap_two_pi<T: Real>(a: T) -> T {
    let r = wrap_pi(a);
    if r < T::ZERO {
        r + T::TAU
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn level_heading_by_hand() {
        // Level, field pointing north and down (dip 60°): heading 0.
        let m = Vector3::new(0.5_f64, 0.0, 0.75_f64.sqrt());
        assert!(tilt_compensated_heading(m, 0.0, 0.0).unwrap().abs() < 1e-15);
        // Nose east (yaw +90°): the field seen in the body points to the left (−y).
        let m = Vector3::new(0.0_f64, -0.5, 0.75_f64.sqrt());
        assert!((tilt_compensated_heading(m, 0.0, 0.0).unwrap() - FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn tilt_is_compensated() {
        use crate::EulerAngles;
        let field = Vector3::new(0.4_f64, 0.0, 0.9);
        for (r, p, y) in [(20.0, 10.0, 30.0), (-40.0, 25.0, -150.0), (5.0, -60.0, 100.0)] {
            let e = EulerAngles::from_degrees(r, p, y);
            let body = e.to_rotation_matrix().transpose() * field;
            let h = tilt_compensated_heading(body, e.roll, e.pitch).unwrap();
            assert!((wrap_pi(h - e.yaw)).abs() < 1e-12, "{r} {p} {y}: {h}");
        }
    }

    #[test]
    fn undefined_heading_is_none() {
        assert_eq!(
            tilt_compensated_heading(Vector3::new(0.0_f64, 0.0, 1.0), 0.0, 0.0),
            None
        );
        assert_eq!(tilt_compensated_heading(Vector3::<f32>::zeros(), 0.0, 0.0), None);
        assert_eq!(
            tilt_compensated_heading(Vector3::new(f32::NAN, 0.0, 1.0), 0.0, 0.0),
            None
        );
        assert_eq!(
            tilt_compensated_heading(Vector3::new(1.0, 0.0, 0.0), f64::INFINITY, 0.0),
            None
        );
    }

    #[test]
    fn wrapping() {
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert_eq!(wrap_pi(-PI), PI);
        assert!((wrap_pi(-7.0_f64) - (-7.0 + 2.0 * PI)).abs() < 1e-12);
        assert!((wrap_pi(1e6_f64) - (1e6 - 2.0 * PI * (1e6 / (2.0 * PI)).round())).abs() < 1e-9);
        assert_eq!(wrap_pi(0.5_f32), 0.5);
        assert!(wrap_pi(f64::NAN).is_nan());
        assert!((wrap_two_pi(-FRAC_PI_2) - 1.5 * PI).abs() < 1e-15);
        for k in -50..50 {
            let a = k as f64 * 0.37;
            let w = wrap_pi(a);
            assert!(w > -PI && w <= PI);
            assert!((((a - w) / (2.0 * PI)).round() * 2.0 * PI - (a - w)).abs() < 1e-9);
        }
    }
}
