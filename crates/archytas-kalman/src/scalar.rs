//! The seed's scalar Kalman filter, used on each accelerometer axis (seed §6, ch. 7), and a 3-axis wrapper.

use archytas_math::{Real, Vector3};

/// The seed's experiment settings for the scalar filter (seed §6): r = 4 with q = 128, 4 or 0.125.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarPreset {
    /// q = 128, r = 4: the gain settles at ≈ 0.97, practically no smoothing.
    NoSmoothing,
    /// q = 4, r = 4: the gain settles at ≈ 0.618 (the golden ratio conjugate).
    Moderate,
    /// q = 0.125, r = 4: the gain settles at ≈ 0.162; clean output with a slight lag.
    Smooth,
}

impl ScalarPreset {
    /// (q, r) of the preset, in squared measurement units.
    pub fn q_r(self) -> (f64, f64) {
        match self {
            Self::NoSmoothing => (128.0, 4.0),
            Self::Moderate => (4.0, 4.0),
            Self::Smooth => (0.125, 4.0),
        }
    }
}

/// Initial error variance p of the presets: "initial p large" (seed §6); the first output is then almost the first
/// measurement (k ≈ 0.996 for r = 4).
pub const SEED_INITIAL_P: f64 = 1000.0;

/// The seed's scalar Kalman filter, exactly as written (seed §6), a random-walk model of one signal:
/// `p ← p + q; k ← p/(p + r); x ← x + k(z − x); p ← (1 − k)p`.
///
/// Units: `x` and `z` in the signal's units (m/s² for an accelerometer axis), `p`, `q`, `r` in their squares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalarKalman<T> {
    /// Estimate.
    pub x: T,
    /// Estimate error variance.
    pub p: T,
    /// Process noise variance per step.
    pub q: T,
    /// Measurement noise variance.
    pub r: T,
    /// Last gain.
    pub k: T,
}

impl<T: Real> ScalarKalman<T> {
    /// A filter with noise variances `q`, `r`, initial estimate `x0` and variance `p0`.
    ///
    /// `None` unless all are finite, `q`, `p0` ≥ 0 and `r` > 0 (so that p + r never vanishes), and the derived
    /// quantities are finite too: the first step's p0 + q + r and the steady-state gain
    /// ([`Self::steady_state_gain`]; q = f32::MAX overflows q² and gives NaN, and p + q would then overflow
    /// in every later step, so such a filter would refuse every sample).
    pub fn new(q: T, r: T, x0: T, p0: T) -> Option<Self> {
        let ok = q.is_finite() && r.is_finite() && x0.is_finite() && p0.is_finite();
        let filter = Self {
            x: x0,
            p: p0,
            q,
            r,
            k: T::ZERO,
        };
        let derived_ok = (p0 + q + r).is_finite() && (q + r).is_finite() && filter.steady_state_gain().is_finite();
        (ok && q >= T::ZERO && r > T::ZERO && p0 >= T::ZERO && derived_ok).then_some(filter)
    }

    /// One of the seed's presets, starting at `x0` with p = [`SEED_INITIAL_P`].
    pub fn preset(preset: ScalarPreset, x0: T) -> Self {
        let (q, r) = preset.q_r();
        Self {
            x: x0,
            p: T::lit(SEED_INITIAL_P),
            q: T::lit(q),
            r: T::lit(r),
            k: T::ZERO,
        }
    }

    /// One filter step with measurement `z`, returning the new estimate x.
    ///
    /// A non-finite `z` is refused (`None`) and changes nothing.
    pub fn update(&mut self, z: T) -> Option<T> {
        if !z.is_finite() {
            return None;
        }
        let p = self.p + self.q;
        let k = p / (p + self.r);
        let x = self.x + k * (z - self.x);
        if !x.is_finite() || !p.is_finite() {
            return None;
        }
        self.p = (T::ONE - k) * p;
        self.k = k;
        self.x = x;
        Some(x)
    }

    /// The steady-state gain k∞ = p⁻/(p⁻ + r), p⁻ = (q + √(q² + 4qr))/2, that the recursion converges to.
    pub fn steady_state_gain(&self) -> T {
        let pm = (self.q + (self.q * self.q + T::lit(4.0) * self.q * self.r).sqrt()) * T::HALF;
        pm / (pm + self.r)
    }
}

/// Three independent [`ScalarKalman`] filters, one per axis (the seed's per-axis accelerometer smoothing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis3<T> {
    /// Filter of the x component.
    pub x: ScalarKalman<T>,
    /// Filter of the y component.
    pub y: ScalarKalman<T>,
    /// Filter of the z component.
    pub z: ScalarKalman<T>,
}

impl<T: Real> Axis3<T> {
    /// The same filter on each axis.
    pub fn new(filter: ScalarKalman<T>) -> Self {
        Self {
            x: filter,
            y: filter,
            z: filter,
        }
    }

    /// A seed preset on each axis, starting at `v0` (e.g. the first accelerometer reading, m/s²).
    pub fn preset(preset: ScalarPreset, v0: Vector3<T>) -> Self {
        Self {
            x: ScalarKalman::preset(preset, v0.x),
            y: ScalarKalman::preset(preset, v0.y),
            z: ScalarKalman::preset(preset, v0.z),
        }
    }

    /// Filters one 3-vector sample; a sample with any non-finite component is refused (`None`) and changes no axis.
    pub fn update(&mut self, v: Vector3<T>) -> Option<Vector3<T>> {
        if !v.is_finite() {
            return None;
        }
        let (mut x, mut y, mut z) = (self.x, self.y, self.z);
        let out = Vector3::new(x.update(v.x)?, y.update(v.y)?, z.update(v.z)?);
        (self.x, self.y, self.z) = (x, y, z);
        Some(out)
    }

    /// Current estimate.
    pub fn estimate(&self) -> Vector3<T> {
        Vector3::new(self.x.x, self.y.x, self.z.x)
    }
}
