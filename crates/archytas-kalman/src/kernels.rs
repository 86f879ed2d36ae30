//! Small fixed-size matrix products on nalgebra's column-major storage, written as plain loops with compile-time
//! bounds so the compiler unrolls and vectorises them (nalgebra's generic products are slower at 6×6).

use nalgebra::{ArrayStorage, RealField, SMatrix};

/// A · B.
#[inline(always)]
pub(crate) fn mul<T: RealField + Copy, const R: usize, const K: usize, const C: usize>(
    a: &SMatrix<T, R, K>,
    b: &SMatrix<T, K, C>,
) -> SMatrix<T, R, C> {
    let mut c = [[T::zero(); R]; C];
    // Column j of A·B = Σ_k A[:, k] · B[k, j].
    for (cj, bj) in c.iter_mut().zip(b.data.0.iter()) {
        for (ak, s) in a.data.0.iter().zip(bj.iter()) {
            for (ci, ai) in cj.iter_mut().zip(ak.iter()) {
                *ci += *ai * *s;
            }
        }
    }
    SMatrix::from_array_storage(ArrayStorage(c))
}

/// A · Bᵀ.
#[inline(always)]
pub(crate) fn mul_nt<T: RealField + Copy, const R: usize, const K: usize, const C: usize>(
    a: &SMatrix<T, R, K>,
    b: &SMatrix<T, C, K>,
) -> SMatrix<T, R, C> {
    let mut c = [[T::zero(); R]; C];
    // Column j of A·Bᵀ = Σ_k A[:, k] · B[j, k].
    for (ak, bk) in a.data.0.iter().zip(b.data.0.iter()) {
        for (cj, s) in c.iter_mut().zip(bk.iter()) {
            for (ci, ai) in cj.iter_mut().zip(ak.iter()) {
                *ci += *ai * *s;
            }
        }
    }
    SMatrix::from_array_storage(ArrayStorage(c))
}

/// True when every entry is finite, without branching per entry: v·0 is 0 for finite v and NaN for ±∞ or NaN.
/// One accumulator per row keeps the additions independent (a single running sum would be a serial chain).
#[inline(always)]
pub(crate) fn all_finite<T: RealField + Copy, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> bool {
    let mut acc = [T::zero(); R];
    for col in m.data.0.iter() {
        for (a, v) in acc.iter_mut().zip(col.iter()) {
            *a += *v * T::zero();
        }
    }
    acc.iter().fold(T::zero(), |s, a| s + *a) == T::zero()
}

/// A + B, entry by entry.
#[inline(always)]
pub(crate) fn add<T: RealField + Copy, const R: usize, const C: usize>(
    a: &SMatrix<T, R, C>,
    b: &SMatrix<T, R, C>,
) -> SMatrix<T, R, C> {
    let mut c = a.data.0;
    for (cj, bj) in c.iter_mut().zip(b.data.0.iter()) {
        for (ci, bi) in cj.iter_mut().zip(bj.iter()) {
            *ci += *bi;
        }
    }
    SMatrix::from_array_storage(ArrayStorage(c))
}
