//! Innovation gating by a chi-square bound on the normalised innovation squared (NIS).

use nalgebra::RealField;

/// Upper 95 % quantiles of the chi-square distribution, 1 to 6 degrees of freedom (index = dof − 1).
pub const CHI_SQUARE_95: [f64; 6] = [3.841459, 5.991465, 7.814728, 9.487729, 11.070498, 12.591587];
/// Upper 99 % quantiles of the chi-square distribution, 1 to 6 degrees of freedom (index = dof − 1).
pub const CHI_SQUARE_99: [f64; 6] = [6.634897, 9.210340, 11.344867, 13.276704, 15.086272, 16.811894];

/// Confidence level of a tabulated chi-square bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Confidence {
    /// 95 %: a consistent filter rejects 5 % of good measurements.
    P95,
    /// 99 %: a consistent filter rejects 1 % of good measurements.
    P99,
}

/// The chi-square quantile for `dof` degrees of freedom (1–6) at `confidence`, or `None` outside the table.
pub fn chi_square_quantile(dof: usize, confidence: Confidence) -> Option<f64> {
    let table = match confidence {
        Confidence::P95 => &CHI_SQUARE_95,
        Confidence::P99 => &CHI_SQUARE_99,
    };
    table.get(dof.checked_sub(1)?).copied()
}

/// A measurement gate: accepts a measurement whose NIS yᵀ S⁻¹ y is at most `bound` (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gate<T> {
    bound: T,
}

impl<T: RealField + Copy> Gate<T> {
    /// A gate with an explicit NIS bound; `None` unless the bound is positive and finite.
    pub fn new(bound: T) -> Option<Self> {
        (bound.is_finite() && bound > T::zero()).then_some(Self { bound })
    }

    /// The chi-square gate for an M-dimensional measurement at `confidence`; `None` unless 1 ≤ `dof` ≤ 6.
    pub fn chi_square(dof: usize, confidence: Confidence) -> Option<Self> {
        chi_square_quantile(dof, confidence).map(|b| Self {
            bound: nalgebra::convert(b),
        })
    }

    /// The NIS bound.
    pub fn bound(&self) -> T {
        self.bound
    }

    /// True when `nis` is within the bound (a NaN NIS is rejected).
    pub fn accepts(&self, nis: T) -> bool {
        nis <= self.bound
    }
}
