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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_matches_closed_forms() {
        // 2 dof: the chi-square CDF is 1 − e^{−x/2}, so the p-quantile is −2 ln(1 − p).
        assert!((CHI_SQUARE_95[1] - (-2.0 * libm::log(0.05))).abs() < 1e-6);
        assert!((CHI_SQUARE_99[1] - (-2.0 * libm::log(0.01))).abs() < 1e-6);
        // 1 dof: the square of the two-sided normal quantile (1.959964, 2.575829).
        assert!((CHI_SQUARE_95[0] - 1.959_963_985 * 1.959_963_985).abs() < 1e-6);
        assert!((CHI_SQUARE_99[0] - 2.575_829_304 * 2.575_829_304).abs() < 1e-6);
        // 4 dof: CDF 1 − e^{−x/2}(1 + x/2).
        for (q, p) in [(CHI_SQUARE_95[3], 0.95), (CHI_SQUARE_99[3], 0.99)] {
            let cdf = 1.0 - libm::exp(-q / 2.0) * (1.0 + q / 2.0);
            assert!((cdf - p).abs() < 1e-7, "{q}: {cdf}");
        }
        // 6 dof: CDF 1 − e^{−x/2}(1 + x/2 + x²/8).
        for (q, p) in [(CHI_SQUARE_95[5], 0.95), (CHI_SQUARE_99[5], 0.99)] {
            let cdf = 1.0 - libm::exp(-q / 2.0) * (1.0 + q / 2.0 + q * q / 8.0);
            assert!((cdf - p).abs() < 1e-7, "{q}: {cdf}");
        }
        assert!(CHI_SQUARE_95.windows(2).all(|w| w[0] < w[1]));
        assert!(CHI_SQUARE_95.iter().zip(&CHI_SQUARE_99).all(|(a, b)| a < b));
    }

    #[test]
    fn gate_lookup_and_acceptance() {
        assert_eq!(chi_square_quantile(0, Confidence::P95), None);
        assert_eq!(chi_square_quantile(7, Confidence::P99), None);
        let g = Gate::<f32>::chi_square(2, Confidence::P95).unwrap();
        assert!(g.accepts(5.99) && !g.accepts(6.0) && !g.accepts(f32::NAN));
        assert!(Gate::new(0.0_f64).is_none() && Gate::new(f64::INFINITY).is_none() && Gate::new(-1.0_f64).is_none());
    }
}
