//! Fixed-interval Rauch–Tung–Striebel smoother over a log of filter steps, in caller-supplied storage.

use nalgebra::{RealField, SMatrix};

use crate::linear::{cholesky, symmetrise, Estimate, KalmanError};

/// One recorded filter step k, as the smoother needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RtsEntry<T: RealField + Copy, const N: usize> {
    /// Transition F_k used by the prediction *into* step k (ignored for the first entry).
    pub f: SMatrix<T, N, N>,
    /// Prediction x⁻_k, P⁻_k (after predict, before the update of step k).
    pub prior: Estimate<T, N>,
    /// Filtered estimate x_k, P_k (after the update of step k; equal to `prior` when step k had no measurement).
    pub filtered: Estimate<T, N>,
}

/// Runs the RTS backward pass over `entries` (oldest first) and writes the smoothed estimates into `smoothed`
/// (same length):
///
/// C_k = P_k F_{k+1}ᵀ (P⁻_{k+1})⁻¹, x^s_k = x_k + C_k (x^s_{k+1} − x⁻_{k+1}),
/// P^s_k = P_k + C_k (P^s_{k+1} − P⁻_{k+1}) C_kᵀ, starting from x^s_n = x_n.
///
/// Errors: [`KalmanError::LengthMismatch`] (empty or different lengths), [`KalmanError::NotPositiveDefinite`]
/// when a predicted covariance cannot be factorised (Q must be positive definite, or the prior must be), and
/// [`KalmanError::NonFiniteResult`]. On error, the contents of `smoothed` are unspecified.
pub fn rts_smooth<T: RealField + Copy, const N: usize>(
    entries: &[RtsEntry<T, N>],
    smoothed: &mut [Estimate<T, N>],
) -> Result<(), KalmanError> {
    if entries.is_empty() || entries.len() != smoothed.len() {
        return Err(KalmanError::LengthMismatch);
    }
    let mut next_smoothed: Option<Estimate<T, N>> = None;
    let mut next_entry: Option<&RtsEntry<T, N>> = None;
    for (entry, out) in entries.iter().zip(smoothed.iter_mut()).rev() {
        let est = match (next_entry, next_smoothed) {
            (Some(next), Some(ns)) => {
                let chol = cholesky(next.prior.p)?;
                // C = P F̃ᵀ (P⁻)⁻¹  ⇔  Cᵀ = (P⁻)⁻¹ F P (P⁻ and P symmetric).
                let c = chol.solve(&(next.f * entry.filtered.p)).transpose();
                let x = entry.filtered.x + c * (ns.x - next.prior.x);
                let p = symmetrise(&(entry.filtered.p + c * (ns.p - next.prior.p) * c.transpose()));
                if !x.iter().chain(p.iter()).all(|v| v.is_finite()) {
                    return Err(KalmanError::NonFiniteResult);
                }
                Estimate { x, p }
            }
            _ => entry.filtered,
        };
        *out = est;
        next_smoothed = Some(est);
        next_entry = Some(entry);
    }
    Ok(())
}
