//! The scalar trait and the float backend.
//!
//! Every type of the core is generic over a [`Real`]: `f32` everywhere, `f64` off AVR.
//! The transcendental functions come from a backend chosen by `cfg(target_arch = "avr")`:
//!
//! - on AVR, avr-libc's `sin`, `cos`, `asin`, `acos`, `atan2`, `sqrt` through `extern "C"`
//!   (avr-libc's `double` is 32 bits, so these *are* the `f32` functions). The firmware binary
//!   must expand [`link_avr_libc!`](crate::link_avr_libc) so that `-lm -lgcc -lc` come before
//!   compiler-builtins on the link line (see `docs/conventions.md` and `../shared/avr.md`);
//! - elsewhere, the `libm` crate.
//!
//! No feature flag changes this: host `cargo test` and the firmware build use the same source.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A floating-point scalar: `f32` (firmware) or `f64` (host).
///
/// The methods mirror the inherent float methods of `std`, which a `no_std` crate lacks.
pub trait Real:
    Copy
    + Clone
    + Debug
    + Default
    + PartialEq
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Send
    + Sync
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 2.
    const TWO: Self;
    /// 0.5.
    const HALF: Self;
    /// π.
    const PI: Self;
    /// π/2.
    const FRAC_PI_2: Self;
    /// 2π.
    const TAU: Self;
    /// Machine epsilon.
    const EPSILON: Self;
    /// The largest finite value.
    const MAX: Self;

    /// Converts an `f64` literal (exact for constants; rounded for `f32`).
    fn lit(v: f64) -> Self;
    /// Converts from `f32` (exact).
    fn from_f32(v: f32) -> Self;
    /// Converts to `f64` (exact).
    fn to_f64(self) -> f64;
    /// Converts to `f32` (rounded for `f64`).
    fn to_f32(self) -> f32;

    /// Square root; NaN for negative input.
    fn sqrt(self) -> Self;
    /// Sine (radians).
    fn sin(self) -> Self;
    /// Cosine (radians).
    fn cos(self) -> Self;
    /// Arc sine in [−π/2, π/2]; NaN outside [−1, 1] (use [`Real::asin_clamped`]).
    fn asin(self) -> Self;
    /// Arc cosine in [0, π]; NaN outside [−1, 1] (use [`Real::acos_clamped`]).
    fn acos(self) -> Self;
    /// Four-quadrant arc tangent of `self / x` in (−π, π].
    fn atan2(self, x: Self) -> Self;
    /// The largest integer not greater than `self`.
    fn floor(self) -> Self;
    /// Whether the value is neither NaN nor infinite.
    fn is_finite(self) -> bool;

    /// Whether the value is NaN.
    #[inline]
    fn is_nan(self) -> bool {
        #[allow(clippy::eq_op)]
        let nan = self != self;
        nan
    }
    /// Absolute value.
    #[inline]
    fn abs(self) -> Self {
        if self < Self::ZERO {
            -self
        } else {
            self
        }
    }
    /// The smaller of two values; the other one if `self` is NaN.
    #[inline]
    fn min(self, other: Self) -> Self {
        if self < other || other.is_nan() {
            self
        } else {
            other
        }
    }
    /// The larger of two values; the other one if `self` is NaN.
    #[inline]
    fn max(self, other: Self) -> Self {
        if self > other || other.is_nan() {
            self
        } else {
            other
        }
    }
    /// `self` limited to `[lo, hi]`; NaN stays NaN.
    #[inline]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        if self < lo {
            lo
        } else if self > hi {
            hi
        } else {
            self
        }
    }
    /// Arc sine of the argument clamped to [−1, 1] (rounding never produces NaN).
    #[inline]
    fn asin_clamped(self) -> Self {
        self.clamp(-Self::ONE, Self::ONE).asin()
    }
    /// Arc cosine of the argument clamped to [−1, 1].
    #[inline]
    fn acos_clamped(self) -> Self {
        self.clamp(-Self::ONE, Self::ONE).acos()
    }
    /// `x²`.
    #[inline]
    fn squared(self) -> Self {
        self * self
    }
    /// −1, 0 or 1 with the sign of `self` (0 for ±0 and NaN).
    #[inline]
    fn signum0(self) -> Self {
        if self > Self::ZERO {
            Self::ONE
        } else if self < Self::ZERO {
            -Self::ONE
        } else {
            Self::ZERO
        }
    }
    /// Degrees to radians.
    #[inline]
    fn to_radians(self) -> Self {
        self * (Self::PI / Self::lit(180.0))
    }
    /// Radians to degrees.
    #[inline]
    fn to_degrees(self) -> Self {
        self * (Self::lit(180.0) / Self::PI)
    }
}

macro_rules! real_consts {
    ($t:ident) => {
        const ZERO: Self = 0.0;
        const ONE: Self = 1.0;
        const TWO: Self = 2.0;
        const HALF: Self = 0.5;
        const PI: Self = core::$t::consts::PI;
        const FRAC_PI_2: Self = core::$t::consts::FRAC_PI_2;
        const TAU: Self = core::$t::consts::TAU;
        const EPSILON: Self = $t::EPSILON;
        const MAX: Self = $t::MAX;

        #[inline(always)]
        fn lit(v: f64) -> Self {
            v as $t
        }
        #[inline(always)]
        fn from_f32(v: f32) -> Self {
            v as $t
        }
        #[inline(always)]
        fn to_f64(self) -> f64 {
            self as f64
        }
        #[inline(always)]
        fn to_f32(self) -> f32 {
            self as f32
        }
        #[inline(always)]
        fn is_finite(self) -> bool {
            $t::is_finite(self)
        }
    };
}

#[cfg(not(target_arch = "avr"))]
impl Real for f32 {
    real_consts!(f32);
    #[inline]
    fn sqrt(self) -> Self {
        libm::sqrtf(self)
    }
    #[inline]
    fn sin(self) -> Self {
        libm::sinf(self)
    }
    #[inline]
    fn cos(self) -> Self {
        libm::cosf(self)
    }
    #[inline]
    fn asin(self) -> Self {
        libm::asinf(self)
    }
    #[inline]
    fn acos(self) -> Self {
        libm::acosf(self)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        libm::atan2f(self, x)
    }
    #[inline]
    fn floor(self) -> Self {
        libm::floorf(self)
    }
}

#[cfg(not(target_arch = "avr"))]
impl Real for f64 {
    real_consts!(f64);
    #[inline]
    fn sqrt(self) -> Self {
        libm::sqrt(self)
    }
    #[inline]
    fn sin(self) -> Self {
        libm::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        libm::cos(self)
    }
    #[inline]
    fn asin(self) -> Self {
        libm::asin(self)
    }
    #[inline]
    fn acos(self) -> Self {
        libm::acos(self)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        libm::atan2(self, x)
    }
    #[inline]
    fn floor(self) -> Self {
        libm::floor(self)
    }
}

/// avr-libc's math functions. `double` is 32 bits there, so these are the `f32` functions;
/// avr-libc 2.0 exports no `sinf` symbol.
#[cfg(target_arch = "avr")]
mod avr_libc {
    extern "C" {
        pub fn sqrt(x: f32) -> f32;
        pub fn sin(x: f32) -> f32;
        pub fn cos(x: f32) -> f32;
        pub fn asin(x: f32) -> f32;
        pub fn acos(x: f32) -> f32;
        pub fn atan2(y: f32, x: f32) -> f32;
        pub fn floor(x: f32) -> f32;
    }
}

#[cfg(target_arch = "avr")]
#[allow(unsafe_code)]
impl Real for f32 {
    real_consts!(f32);
    #[inline]
    fn sqrt(self) -> Self {
        // SAFETY: avr-libc's sqrt is a pure function of its argument.
        unsafe { avr_libc::sqrt(self) }
    }
    #[inline]
    fn sin(self) -> Self {
        // SAFETY: pure function.
        unsafe { avr_libc::sin(self) }
    }
    #[inline]
    fn cos(self) -> Self {
        // SAFETY: pure function.
        unsafe { avr_libc::cos(self) }
    }
    #[inline]
    fn asin(self) -> Self {
        // SAFETY: pure function.
        unsafe { avr_libc::asin(self) }
    }
    #[inline]
    fn acos(self) -> Self {
        // SAFETY: pure function.
        unsafe { avr_libc::acos(self) }
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        // SAFETY: pure function.
        unsafe { avr_libc::atan2(self, x) }
    }
    #[inline]
    fn floor(self) -> Self {
        // SAFETY: pure function.
        unsafe { avr_libc::floor(self) }
    }
}

/// Puts avr-libc's `libm`, `libgcc` and `libc` ahead of compiler-builtins on the link line.
///
/// Expand it once, at the top level of the **firmware binary crate** (not in a library: there
/// the `#[link]` attributes land after compiler-builtins under LTO and the soft-float and `sin`
/// symbols silently bind to the large, slow, and for `sin` wrong-precision builtins):
///
/// ```ignore
/// archytas_math::link_avr_libc!();
/// ```
///
/// Off AVR it expands to nothing.
#[macro_export]
macro_rules! link_avr_libc {
    () => {
        #[cfg(target_arch = "avr")]
        #[link(name = "m")]
        extern "C" {}
        #[cfg(target_arch = "avr")]
        #[link(name = "gcc")]
        extern "C" {}
        #[cfg(target_arch = "avr")]
        #[link(name = "c")]
        extern "C" {}
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamped_inverse_trig_never_nan_for_rounding_overshoot() {
        assert_eq!(1.000_000_1_f32.asin_clamped(), core::f32::consts::FRAC_PI_2);
        assert_eq!((-1.000_000_1_f64).acos_clamped(), core::f64::consts::PI);
        assert!(f64::NAN.asin_clamped().is_nan());
    }

    #[test]
    fn min_max_prefer_numbers_over_nan() {
        assert_eq!(Real::min(f64::NAN, 1.0), 1.0);
        assert_eq!(Real::max(2.0_f32, f32::NAN), 2.0);
        assert_eq!(Real::clamp(5.0_f64, 0.0, 1.0), 1.0);
    }

    #[test]
    fn degrees_radians() {
        assert!((180.0_f64.to_radians() - core::f64::consts::PI).abs() < 1e-15);
        assert!((Real::to_degrees(core::f32::consts::FRAC_PI_2) - 90.0).abs() < 1e-5);
        assert_eq!(Real::signum0(-3.0_f64), -1.0);
        assert_eq!(Real::signum0(0.0_f64), 0.0);
    }
}
