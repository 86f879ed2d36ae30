//! The general linear Kalman filter (seed eq. 7.1–7.4) over compile-time dimensions.

use nalgebra::{Cholesky, Const, RealField, SMatrix, SVector};

use crate::gate::Gate;
use crate::kernels::{add, all_finite, mul, mul_nt};

/// Why a predict, update or smoothing step was refused. The filter state is never changed when one is returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum KalmanError {
    /// An input (state, covariance, model matrix, measurement or time step) holds a NaN or an infinity.
    NonFiniteInput,
    /// The innovation covariance S = H P⁻ Hᵀ + R (or, in the smoother, the predicted covariance P⁻) is not
    /// positive definite: its Cholesky factorisation failed.
    NotPositiveDefinite,
    /// The step overflowed: its result holds a NaN or an infinity.
    NonFiniteResult,
    /// A time step is not positive and finite.
    InvalidTimeStep,
    /// A model parameter (noise density, standard deviation, gate bound) is negative, zero where it must not be,
    /// or not finite.
    InvalidParameter,
    /// Slices given to the smoother have different lengths or are empty.
    LengthMismatch,
    /// A process noise covariance Q is not symmetric positive semidefinite (beyond rounding): it would remove
    /// uncertainty in a prediction and can drive P indefinite.
    NotPositiveSemidefinite,
}

impl core::fmt::Display for KalmanError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let s = match self {
            Self::NonFiniteInput => "non-finite input",
            Self::NotPositiveDefinite => "covariance not positive definite",
            Self::NonFiniteResult => "step overflowed (non-finite result)",
            Self::InvalidTimeStep => "time step not positive and finite",
            Self::InvalidParameter => "invalid model parameter",
            Self::LengthMismatch => "slice lengths differ or are empty",
            Self::NotPositiveSemidefinite => "process noise not positive semidefinite",
        };
        f.write_str(s)
    }
}

/// How the covariance is updated after a measurement (seed ch. 7, "covariance update").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CovarianceUpdate {
    /// Joseph form P = (I − KH) P⁻ (I − KH)ᵀ + K R Kᵀ: a sum of positive semidefinite terms, valid for any gain
    /// and robust to rounding. The default.
    #[default]
    Joseph,
    /// Short form P = P⁻ − K H P⁻, as the seed writes it: cheaper, exact only for the optimal gain, and it can lose
    /// positive definiteness when a measurement is much more precise than the prior.
    Short,
}

/// A state estimate: mean `x` and covariance `p` (units of the model's state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate<T: RealField + Copy, const N: usize> {
    /// State mean.
    pub x: SVector<T, N>,
    /// State covariance (symmetric positive semidefinite).
    pub p: SMatrix<T, N, N>,
}

/// What a measurement update computed: returned by [`KalmanFilter::update`] and [`KalmanFilter::update_gated`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateInfo<T: RealField + Copy, const N: usize, const M: usize> {
    /// Innovation y = z − H x⁻ (measurement units).
    pub innovation: SVector<T, M>,
    /// Innovation covariance S = H P⁻ Hᵀ + R.
    pub s: SMatrix<T, M, M>,
    /// Kalman gain K = P⁻ Hᵀ S⁻¹, an N×M matrix (the seed's "m×m" is a **typo**, seed §6).
    pub gain: SMatrix<T, N, M>,
    /// Normalised innovation squared yᵀ S⁻¹ y: χ²-distributed with M degrees of freedom for a consistent filter.
    pub nis: T,
    /// True when the gate rejected the measurement: the state and covariance were left unchanged.
    pub gated: bool,
}

/// Linear Kalman filter with an N-dimensional state (seed eq. 7.1–7.4).
///
/// Model: x_k = F x_{k−1} + B u_{k−1} + w, w ~ N(0, Q) (eq. 7.1, 7.3); z_k = H x_k + v, v ~ N(0, R) (eq. 7.2, 7.4).
/// The model matrices are passed to every step, so one filter can take measurements of several sizes M and time
/// steps of any length. Every step validates its inputs, works on copies and commits only a finite result; the
/// covariance is symmetrised after each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalmanFilter<T: RealField + Copy, const N: usize> {
    x: SVector<T, N>,
    p: SMatrix<T, N, N>,
    covariance_update: CovarianceUpdate,
}

/// `NonFiniteInput` when an input was not finite, else `otherwise`.
#[cold]
fn classify(inputs_finite: bool, otherwise: KalmanError) -> KalmanError {
    if inputs_finite {
        otherwise
    } else {
        KalmanError::NonFiniteInput
    }
}

/// (A + Aᵀ)/2.
#[inline(always)]
pub(crate) fn symmetrise<T: RealField + Copy, const N: usize>(a: &SMatrix<T, N, N>) -> SMatrix<T, N, N> {
    let half: T = nalgebra::convert(0.5);
    (a + a.transpose()) * half
}

/// Cholesky factorisation of a symmetric matrix that reports a non-positive-definite matrix as an error (including
/// a zero pivot, which nalgebra's `Cholesky::new` lets through as a division by zero).
pub(crate) fn cholesky<T: RealField + Copy, const M: usize>(
    s: SMatrix<T, M, M>,
) -> Result<Cholesky<T, Const<M>>, KalmanError> {
    let chol = Cholesky::new(s).ok_or(KalmanError::NotPositiveDefinite)?;
    let l = chol.l_dirty();
    if l.diagonal().iter().all(|d| d.is_finite() && *d > T::zero()) {
        Ok(chol)
    } else {
        Err(KalmanError::NotPositiveDefinite)
    }
}

/// True when the symmetric part of `m` is positive semidefinite up to rounding: its Cholesky factorisation
/// succeeds after adding δ·I, δ = N·√ε·max|mᵢᵢ| + ε³ (so that a zero matrix passes).
///
/// The one home of the semidefiniteness check (process noise Q, predicted covariance P⁻). A matrix with an
/// eigenvalue below −δ fails; rank-deficient PSD matrices (a zero row, a rank-1 Q) pass. Costs one N×N Cholesky.
pub fn is_positive_semidefinite<T: RealField + Copy, const N: usize>(m: &SMatrix<T, N, N>) -> bool {
    if !all_finite(m) {
        return false;
    }
    let max_diag = m.diagonal().iter().fold(T::zero(), |a, d| a.max(d.abs()));
    let n: T = nalgebra::convert(N as f64);
    let delta = n * T::default_epsilon().sqrt() * max_diag + tiny::<T>();
    let shifted = symmetrise(m) + SMatrix::<T, N, N>::identity() * delta;
    cholesky(shifted).is_ok()
}

/// ε³ (f32: 1.7e-21, f64: 1.1e-47): positive and normal in both, the floor of the PSD test's shift.
fn tiny<T: RealField + Copy>() -> T {
    let e = T::default_epsilon();
    e * e * e
}

impl<T: RealField + Copy, const N: usize> KalmanFilter<T, N> {
    /// A filter starting from mean `x0` and covariance `p0` (symmetrised), Joseph-form updates.
    ///
    /// Refused with [`KalmanError::NonFiniteInput`] if either holds a NaN or infinity, and with
    /// [`KalmanError::InvalidParameter`] if `p0` is not positive semidefinite ([`is_positive_semidefinite`]).
    pub fn new(x0: SVector<T, N>, p0: SMatrix<T, N, N>) -> Result<Self, KalmanError> {
        let mut kf = Self {
            x: SVector::zeros(),
            p: SMatrix::zeros(),
            covariance_update: CovarianceUpdate::Joseph,
        };
        kf.set_estimate(x0, p0)?;
        Ok(kf)
    }

    /// Constructor for inputs known to be valid (finite, symmetric, non-negative variances).
    pub(crate) fn from_raw(x: SVector<T, N>, p: SMatrix<T, N, N>, covariance_update: CovarianceUpdate) -> Self {
        Self {
            x,
            p,
            covariance_update,
        }
    }

    /// Selects the covariance update form (builder style).
    pub fn with_covariance_update(mut self, form: CovarianceUpdate) -> Self {
        self.covariance_update = form;
        self
    }

    /// The covariance update form in use.
    pub fn covariance_update(&self) -> CovarianceUpdate {
        self.covariance_update
    }

    /// Selects the covariance update form.
    pub fn set_covariance_update(&mut self, form: CovarianceUpdate) {
        self.covariance_update = form;
    }

    /// State mean x.
    pub fn state(&self) -> &SVector<T, N> {
        &self.x
    }

    /// State covariance P (symmetric).
    pub fn covariance(&self) -> &SMatrix<T, N, N> {
        &self.p
    }

    /// Mean and covariance together.
    pub fn estimate(&self) -> Estimate<T, N> {
        Estimate { x: self.x, p: self.p }
    }

    /// Replaces mean and covariance (covariance symmetrised); same checks as [`KalmanFilter::new`], nothing changes
    /// on error.
    pub fn set_estimate(&mut self, x: SVector<T, N>, p: SMatrix<T, N, N>) -> Result<(), KalmanError> {
        if !all_finite(&x) || !all_finite(&p) {
            return Err(KalmanError::NonFiniteInput);
        }
        if !is_positive_semidefinite(&p) {
            return Err(KalmanError::InvalidParameter);
        }
        self.x = x;
        self.p = symmetrise(&p);
        Ok(())
    }

    /// Time update without control input: x⁻ = F x, P⁻ = F P Fᵀ + Q (seed §6, "predict").
    ///
    /// `q` must be symmetric positive semidefinite (it is symmetrised with P⁻). Refused, state unchanged, if `f` or
    /// `q` is not finite ([`KalmanError::NonFiniteInput`]), the result overflows ([`KalmanError::NonFiniteResult`]),
    /// `q` is not positive semidefinite ([`KalmanError::NotPositiveSemidefinite`], e.g. Q = −10·I) or P⁻ is not
    /// ([`KalmanError::NotPositiveDefinite`]); see [`is_positive_semidefinite`].
    pub fn predict(&mut self, f: &SMatrix<T, N, N>, q: &SMatrix<T, N, N>) -> Result<(), KalmanError> {
        let x = mul(f, &self.x);
        let p = symmetrise(&add(&mul_nt(&mul(f, &self.p), f), q));
        // Every entry of F and Q reaches P⁻ through a product or a sum, and v·0 = NaN for v = ±∞, so a non-finite
        // input always shows in the result: inputs are only inspected to classify an error.
        self.commit_prediction(x, p, q, || all_finite(f) & all_finite(q))
    }

    /// Time update with a control input u (seed eq. 7.1): x⁻ = F x + B u, P⁻ = F P Fᵀ + Q.
    pub fn predict_with_control<const U: usize>(
        &mut self,
        f: &SMatrix<T, N, N>,
        b: &SMatrix<T, N, U>,
        u: &SVector<T, U>,
        q: &SMatrix<T, N, N>,
    ) -> Result<(), KalmanError> {
        let x = mul(f, &self.x) + mul(b, u);
        let p = symmetrise(&add(&mul_nt(&mul(f, &self.p), f), q));
        self.commit_prediction(x, p, q, || {
            all_finite(f) & all_finite(q) & all_finite(b) & all_finite(u)
        })
    }

    /// The guards of a time update, then [`Self::commit`]: Q must be positive semidefinite
    /// ([`KalmanError::NotPositiveSemidefinite`]) and so must P⁻ ([`KalmanError::NotPositiveDefinite`]: a long
    /// prediction whose covariance lost its definiteness to rounding). Nothing changes on error.
    #[inline(always)]
    fn commit_prediction(
        &mut self,
        x: SVector<T, N>,
        p: SMatrix<T, N, N>,
        q: &SMatrix<T, N, N>,
        inputs_finite: impl FnOnce() -> bool,
    ) -> Result<(), KalmanError> {
        if !(all_finite(&x) & all_finite(&p)) {
            return Err(classify(inputs_finite(), KalmanError::NonFiniteResult));
        }
        if !is_positive_semidefinite(q) {
            return Err(KalmanError::NotPositiveSemidefinite);
        }
        if !is_positive_semidefinite(&p) {
            return Err(KalmanError::NotPositiveDefinite);
        }
        self.commit(x, p, || true)
    }

    /// Limits every variance of P to at most `ceiling` (same units as P's diagonal) by the congruence
    /// P ← D P Dᵀ, D = diag(min(1, √(ceilingᵢ / Pᵢᵢ))): correlations are kept, so P stays positive semidefinite
    /// (should rounding say otherwise, the correlations are shrunk until [`is_positive_semidefinite`] holds).
    /// Returns true when a variance was limited. A long prediction cannot be less certain than a "know-nothing"
    /// prior, and a P far wider than the measurement noise loses its definiteness to rounding in the next update
    /// (f32, 10⁵ s: variances of 5·10²² m² against 25 m²). Non-positive or non-finite ceilings are ignored.
    pub fn limit_variances(&mut self, ceiling: &SVector<T, N>) -> bool {
        let mut d = SVector::<T, N>::repeat(T::one());
        let mut limited = false;
        for ((di, pii), ci) in d.iter_mut().zip(self.p.diagonal().iter()).zip(ceiling.iter()) {
            if ci.is_finite() && *ci > T::zero() && *pii > *ci {
                *di = (*ci / *pii).sqrt();
                limited = true;
            }
        }
        if limited {
            let mut p = SMatrix::from_fn(|i, j| self.p[(i, j)] * d[i] * d[j]);
            // Exactly the ceiling on the limited diagonal entries (√ rounding aside).
            for i in 0..N {
                if d[i] < T::one() {
                    p[(i, i)] = ceiling[i];
                }
            }
            let p: SMatrix<T, N, N> = symmetrise(&p);
            // Rescaling rows by very different factors can turn rounding-level indefiniteness into a visible
            // one: then shrink the correlations, (1 − κ) P + κ diag(P) for κ = 10⁻³, 10⁻², 10⁻¹, 1 (a convex
            // combination with a PSD diagonal; κ = 1 keeps the variances only).
            let diag = SMatrix::<T, N, N>::from_diagonal(&p.diagonal());
            let mut kappa: T = nalgebra::convert(1e-3);
            let ten: T = nalgebra::convert(10.0);
            let mut q = p;
            while !is_positive_semidefinite(&q) && kappa <= T::one() {
                q = p * (T::one() - kappa) + diag * kappa;
                kappa *= ten;
            }
            self.p = if is_positive_semidefinite(&q) { q } else { diag };
        }
        limited
    }

    /// Stores x and P if both are finite; otherwise reports whether an input (`inputs_finite` false) or the
    /// arithmetic was to blame, and changes nothing.
    #[inline(always)]
    fn commit(
        &mut self,
        x: SVector<T, N>,
        p: SMatrix<T, N, N>,
        inputs_finite: impl FnOnce() -> bool,
    ) -> Result<(), KalmanError> {
        if all_finite(&x) & all_finite(&p) {
            self.x = x;
            self.p = p;
            Ok(())
        } else {
            Err(classify(inputs_finite(), KalmanError::NonFiniteResult))
        }
    }

    /// Measurement update with measurement `z`, model `h` (z = H x + v) and noise covariance `r` (seed §6: gain,
    /// update, covariance update). Always applied (no gate).
    ///
    /// S is factorised by Cholesky; a non-positive-definite S is [`KalmanError::NotPositiveDefinite`], and so is an
    /// updated P that rounding left indefinite ([`is_positive_semidefinite`]). Any error leaves the state
    /// untouched.
    pub fn update<const M: usize>(
        &mut self,
        z: &SVector<T, M>,
        h: &SMatrix<T, M, N>,
        r: &SMatrix<T, M, M>,
    ) -> Result<UpdateInfo<T, N, M>, KalmanError> {
        self.update_inner(z, h, r, None)
    }

    /// Like [`KalmanFilter::update`], but a measurement whose NIS exceeds `gate`'s bound is not applied: the result
    /// is `Ok` with `gated == true` and the state and covariance unchanged.
    pub fn update_gated<const M: usize>(
        &mut self,
        z: &SVector<T, M>,
        h: &SMatrix<T, M, N>,
        r: &SMatrix<T, M, M>,
        gate: Gate<T>,
    ) -> Result<UpdateInfo<T, N, M>, KalmanError> {
        self.update_inner(z, h, r, Some(gate))
    }

    fn update_inner<const M: usize>(
        &mut self,
        z: &SVector<T, M>,
        h: &SMatrix<T, M, N>,
        r: &SMatrix<T, M, M>,
        gate: Option<Gate<T>>,
    ) -> Result<UpdateInfo<T, N, M>, KalmanError> {
        let inputs_finite = || all_finite(z) & all_finite(h) & all_finite(r);
        // P⁻Hᵀ (N×M) and S = H P⁻ Hᵀ + R (M×M), symmetrised. A non-finite z, H or R shows in S or in the NIS.
        let pht = mul_nt(&self.p, h);
        let s = symmetrise(&(mul(h, &pht) + r));
        let chol = cholesky(s).map_err(|e| classify(inputs_finite(), e))?;
        let innovation = z - mul(h, &self.x);
        let s_inv_y = chol.solve(&innovation);
        let nis = innovation.dot(&s_inv_y);
        // K = P⁻Hᵀ S⁻¹, i.e. Kᵀ = S⁻¹ (P⁻Hᵀ)ᵀ since S is symmetric. K is N×M (the seed's "m×m" is a typo).
        let gain: SMatrix<T, N, M> = chol.solve(&pht.transpose()).transpose();
        if !(nis.is_finite() & all_finite(&gain)) {
            return Err(classify(inputs_finite(), KalmanError::NonFiniteResult));
        }
        if let Some(g) = gate {
            if !g.accepts(nis) {
                return Ok(UpdateInfo {
                    innovation,
                    s,
                    gain,
                    nis,
                    gated: true,
                });
            }
        }
        let x = self.x + mul(&pht, &s_inv_y);
        let p = match self.covariance_update {
            // (I − KH) P⁻ (I − KH)ᵀ + K R Kᵀ, with the products expanded to exploit I − KH:
            // W = (I − KH) P⁻ = P⁻ − K (P⁻Hᵀ)ᵀ, then W (I − KH)ᵀ + K R Kᵀ = W − (W Hᵀ − K R) Kᵀ.
            // O(N²M) instead of O(N³); still valid for any gain K, unlike the short form.
            CovarianceUpdate::Joseph => {
                let w = self.p - mul_nt(&gain, &pht);
                w - mul_nt(&(mul_nt(&w, h) - mul(&gain, r)), &gain)
            }
            // P⁻ − K H P⁻ = P⁻ − K (P⁻Hᵀ)ᵀ since P⁻ is symmetric.
            CovarianceUpdate::Short => self.p - mul_nt(&gain, &pht),
        };
        let p = symmetrise(&p);
        // Rounding can leave P indefinite when the prior is far wider than R (or the short form is used):
        // refuse rather than keep a covariance every later step would trip on.
        if all_finite(&p) && !is_positive_semidefinite(&p) {
            return Err(KalmanError::NotPositiveDefinite);
        }
        self.commit(x, p, inputs_finite)?;
        Ok(UpdateInfo {
            innovation,
            s,
            gain,
            nis,
            gated: false,
        })
    }
}
