//! proptest strategies (feature `proptest`) for property tests in this and downstream crates.
//!
//! All strategies produce `f64` values converted into the requested scalar, so the same
//! strategy drives `f32` and `f64` tests.

use crate::{EulerAngles, Matrix3, Quaternion, Real, UnitQuaternion, Vector3};
use proptest::prelude::*;

/// Uniformly distributed unit quaternions (normalised 4D Gaussian-like samples).
pub fn unit_quaternion<T: Real>() -> impl Strategy<Value = UnitQuaternion<T>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("inside the unit ball, away from 0", |(w, x, y, z)| {
            let n = w * w + x * x + y * y + z * z;
            (0.01..=1.0).contains(&n)
        })
        .prop_map(|(w, x, y, z)| {
            UnitQuaternion::try_new(Quaternion::new(T::lit(w), T::lit(x), T::lit(y), T::lit(z))).unwrap_or_default()
        })
}

/// Rotation matrices (DCMs) of uniformly distributed attitudes.
pub fn rotation_matrix<T: Real>() -> impl Strategy<Value = Matrix3<T>> {
    unit_quaternion::<T>().prop_map(|q| q.to_rotation_matrix())
}

/// Unit vectors, uniform on the sphere.
pub fn unit_vector<T: Real>() -> impl Strategy<Value = Vector3<T>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("inside the unit ball, away from 0", |(x, y, z)| {
            let n = x * x + y * y + z * z;
            (0.01..=1.0).contains(&n)
        })
        .prop_map(|(x, y, z)| {
            let n = (x * x + y * y + z * z).sqrt();
            Vector3::new(T::lit(x / n), T::lit(y / n), T::lit(z / n))
        })
}

/// Vectors with components in `[-limit, limit]`.
pub fn vector_in<T: Real>(limit: f64) -> impl Strategy<Value = Vector3<T>> {
    (-limit..=limit, -limit..=limit, -limit..=limit).prop_map(|(x, y, z)| Vector3::new(T::lit(x), T::lit(y), T::lit(z)))
}

/// ZYX Euler angles with |pitch| at least `margin` (rad) away from ±90°, roll and yaw in
/// (−π, π).
pub fn euler_angles_away_from_gimbal_lock<T: Real>(margin: f64) -> impl Strategy<Value = EulerAngles<T>> {
    let p = core::f64::consts::FRAC_PI_2 - margin.abs();
    let pi = core::f64::consts::PI - 1e-9;
    (-pi..pi, -p..p, -pi..pi).prop_map(|(r, p, y)| EulerAngles::new(T::lit(r), T::lit(p), T::lit(y)))
}

/// ZYX Euler angles with |pitch| in `[lo_deg, hi_deg]` (degrees; either sign, equally often),
/// roll and yaw in (−π, π). With `(89.7, 89.94)` this is the band just below the gimbal-lock
/// threshold (`|sin θ| ≥ 1 − 16ε`, i.e. ~89.99999990° in f64) where a threshold set too low
/// (e.g. 89.74°) would zero the roll of a perfectly defined attitude.
pub fn euler_angles_near_gimbal_lock<T: Real>(lo_deg: f64, hi_deg: f64) -> impl Strategy<Value = EulerAngles<T>> {
    let pi = core::f64::consts::PI - 1e-9;
    (
        -pi..pi,
        lo_deg.to_radians()..=hi_deg.to_radians(),
        any::<bool>(),
        -pi..pi,
    )
        .prop_map(|(r, p, neg, y)| {
            let p = if neg { -p } else { p };
            EulerAngles::new(T::lit(r), T::lit(p), T::lit(y))
        })
}

/// Floats that break naive code: NaN, ±∞, ±0, subnormals, huge and tiny values, plus
/// ordinary values in `[-1e3, 1e3]`.
pub fn adversarial_float<T: Real>() -> impl Strategy<Value = T> {
    prop_oneof![
        3 => (-1e3..1e3f64).prop_map(T::lit),
        1 => Just(T::lit(f64::NAN)),
        1 => Just(T::lit(f64::INFINITY)),
        1 => Just(T::lit(f64::NEG_INFINITY)),
        1 => Just(T::ZERO),
        1 => Just(-T::ZERO),
        1 => Just(T::MAX),
        1 => Just(-T::MAX),
        1 => Just(T::EPSILON * T::EPSILON * T::EPSILON),
        1 => prop_oneof![Just(1e-40f64), Just(1e30), Just(-1e30), Just(1e300)].prop_map(T::lit),
    ]
}

/// 3-vectors of adversarial components (see [`adversarial_float`]), including the zero vector.
pub fn adversarial_vector<T: Real>() -> impl Strategy<Value = Vector3<T>> {
    prop_oneof![
        4 => (adversarial_float::<T>(), adversarial_float::<T>(), adversarial_float::<T>())
            .prop_map(|(x, y, z)| Vector3::new(x, y, z)),
        1 => Just(Vector3::zeros()),
    ]
}

/// Time steps that break naive code: valid ones (1e-4..0.1 s) mixed with 0, negatives, NaN,
/// ∞ and huge steps.
pub fn adversarial_dt<T: Real>() -> impl Strategy<Value = T> {
    prop_oneof![
        4 => (1e-4..0.1f64).prop_map(T::lit),
        1 => adversarial_float::<T>(),
        1 => (0.5..1e6f64).prop_map(T::lit),
    ]
}
