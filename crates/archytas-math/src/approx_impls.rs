//! `approx` traits (`AbsDiffEq`, `RelativeEq`, `UlpsEq`) for every type, component-wise.
//!
//! Quaternions compare component-wise: `q` and `−q` (the same attitude) are *not* equal here;
//! compare attitudes with [`UnitQuaternion::angle_to`](crate::UnitQuaternion::angle_to).

use crate::{EulerAngles, Matrix3, Quaternion, Real, UnitQuaternion, Vector3};
use approx::{AbsDiffEq, RelativeEq, UlpsEq};

macro_rules! impl_approx {
    ($ty:ident, |$s:ident| [$($e:expr),*]) => {
        impl<T: Real + AbsDiffEq<Epsilon = T>> AbsDiffEq for $ty<T> {
            type Epsilon = T;
            fn default_epsilon() -> T {
                T::default_epsilon()
            }
            fn abs_diff_eq(&self, other: &Self, eps: T) -> bool {
                let a = { let $s = self; [$($e),*] };
                let b = { let $s = other; [$($e),*] };
                a.iter().zip(b.iter()).all(|(x, y)| x.abs_diff_eq(y, eps))
            }
        }
        impl<T: Real + RelativeEq<Epsilon = T>> RelativeEq for $ty<T> {
            fn default_max_relative() -> T {
                T::default_max_relative()
            }
            fn relative_eq(&self, other: &Self, eps: T, max_rel: T) -> bool {
                let a = { let $s = self; [$($e),*] };
                let b = { let $s = other; [$($e),*] };
                a.iter().zip(b.iter()).all(|(x, y)| x.relative_eq(y, eps, max_rel))
            }
        }
        impl<T: Real + UlpsEq<Epsilon = T>> UlpsEq for $ty<T> {
            fn default_max_ulps() -> u32 {
                T::default_max_ulps()
            }
            fn ulps_eq(&self, other: &Self, eps: T, max_ulps: u32) -> bool {
                let a = { let $s = self; [$($e),*] };
                let b = { let $s = other; [$($e),*] };
                a.iter().zip(b.iter()).all(|(x, y)| x.ulps_eq(y, eps, max_ulps))
            }
        }
    };
}

impl_approx!(Vector3, |s| [s.x, s.y, s.z]);
impl_approx!(Quaternion, |s| [s.w, s.x, s.y, s.z]);
impl_approx!(UnitQuaternion, |s| [
    s.quaternion().w,
    s.quaternion().x,
    s.quaternion().y,
    s.quaternion().z
]);
impl_approx!(EulerAngles, |s| [s.roll, s.pitch, s.yaw]);
impl_approx!(Matrix3, |s| [
    s.m[0][0], s.m[0][1], s.m[0][2], s.m[1][0], s.m[1][1], s.m[1][2], s.m[2][0], s.m[2][1], s.m[2][2]
]);

#[cfg(test)]
mod tests {
    use super::*;
    use approx::{assert_abs_diff_eq, assert_abs_diff_ne, assert_relative_eq, assert_ulps_eq};

    #[test]
    fn traits_compare_component_wise() {
        let a = Vector3::new(1.0_f64, 2.0, 3.0);
        assert_abs_diff_eq!(a, Vector3::new(1.0, 2.0, 3.0 + 1e-12), epsilon = 1e-9);
        assert_abs_diff_ne!(a, Vector3::new(1.0, 2.0, 3.1), epsilon = 1e-9);
        assert_relative_eq!(Matrix3::<f32>::identity(), Matrix3::identity());
        assert_ulps_eq!(Quaternion::new(1.0_f32, 0.0, 0.0, 0.0), Quaternion::identity());
        assert_abs_diff_eq!(UnitQuaternion::<f64>::identity(), UnitQuaternion::identity());
        assert_abs_diff_eq!(
            EulerAngles::new(0.1_f64, 0.2, 0.3),
            EulerAngles::new(0.1, 0.2, 0.3 + 1e-10),
            epsilon = 1e-9
        );
        let mut m = Matrix3::<f64>::identity();
        m.m[2][1] = 1e-3;
        assert_abs_diff_ne!(m, Matrix3::identity(), epsilon = 1e-6);
    }
}
