//! A tiny noise-free IMU simulator (body FRD, earth NED).
#![allow(dead_code)]

use archytas_math::{Real, UnitQuaternion, Vector3};

/// Gravity as measured (specific force): "up" in NED, m/s².
pub fn specific_force<T: Real>(q: &UnitQuaternion<T>) -> Vector3<T> {
    q.inverse_rotate(Vector3::new(T::ZERO, T::ZERO, T::lit(-9.81)))
}

/// Earth field: 48 µT, dip 67° (north and down in NED).
pub fn earth_field<T: Real>() -> Vector3<T> {
    let dip = 67.0_f64.to_radians();
    Vector3::new(T::lit(48.0 * dip.cos()), T::ZERO, T::lit(48.0 * dip.sin()))
}

/// The field measured at attitude `q`.
pub fn mag<T: Real>(q: &UnitQuaternion<T>) -> Vector3<T> {
    q.inverse_rotate(earth_field())
}

/// Angle between two attitudes, degrees.
pub fn err_deg(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    a.angle_to(b).to_degrees()
}

/// Inclination error (deg): angle between the estimated and true "down" in the body frame.
pub fn incl_err_deg(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let d = Vector3::new(0.0, 0.0, 1.0);
    let u = a.inverse_rotate(d);
    let v = b.inverse_rotate(d);
    u.dot(v).clamp(-1.0, 1.0).acos().to_degrees()
}
