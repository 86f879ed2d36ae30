//! The linear Kalman filter (3 states, 2-D measurements, f64) under arbitrary model matrices, measurements and
//! noise covariances: no panic; every accepted step leaves x and P finite, P exactly symmetric and positive
//! semidefinite (to rounding); every refused step changes nothing.
#![no_main]

use archytas_kalman::{is_positive_semidefinite, CovarianceUpdate, Gate, KalmanFilter};
use libfuzzer_sys::fuzz_target;
use nalgebra::{SMatrix, SVector};

/// f64s from 8-byte chunks; a byte beyond the data reads as 0.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn byte(&mut self) -> Option<u8> {
        let (b, rest) = self.0.split_first()?;
        self.0 = rest;
        Some(*b)
    }
    fn f64(&mut self) -> Option<f64> {
        if self.0.len() < 8 {
            return None;
        }
        let (c, rest) = self.0.split_at(8);
        self.0 = rest;
        Some(f64::from_le_bytes(c.try_into().ok()?))
    }
    fn matrix<const R: usize, const C: usize>(&mut self) -> Option<SMatrix<f64, R, C>> {
        let mut m = SMatrix::<f64, R, C>::zeros();
        for v in m.iter_mut() {
            *v = self.f64()?;
        }
        Some(m)
    }
}

fn check(kf: &KalmanFilter<f64, 3>) {
    let p = kf.covariance();
    assert!(kf.state().iter().all(|v| v.is_finite()), "x not finite: {}", kf.state());
    assert!(p.iter().all(|v| v.is_finite()), "P not finite: {p}");
    assert_eq!(*p, p.transpose(), "P not symmetric");
    assert!(is_positive_semidefinite(p), "P not PSD: {p}");
}

fuzz_target!(|data: &[u8]| {
    let mut r = Reader(data);
    let Some(form) = r.byte() else { return };
    let (Some(x0), Some(l0)) = (r.matrix::<3, 1>(), r.matrix::<3, 3>()) else {
        return;
    };
    // P₀ = L Lᵀ (any PSD matrix) when finite.
    let Ok(kf) = KalmanFilter::<f64, 3>::new(x0.column(0).into(), l0 * l0.transpose()) else {
        return;
    };
    let mut kf = kf.with_covariance_update(if form & 1 == 0 {
        CovarianceUpdate::Joseph
    } else {
        CovarianceUpdate::Short
    });
    check(&kf);
    for _ in 0..32 {
        let Some(op) = r.byte() else { return };
        let before = kf;
        let ok = match op % 3 {
            0 => {
                let (Some(f), Some(q)) = (r.matrix::<3, 3>(), r.matrix::<3, 3>()) else {
                    return;
                };
                // Half the time a PSD Q (L Lᵀ), else Q as given (often indefinite: must be refused).
                let q = if op & 8 == 0 { q * q.transpose() } else { q };
                kf.predict(&f, &q).is_ok()
            }
            1 => {
                let (Some(z), Some(h), Some(lr)) = (r.matrix::<2, 1>(), r.matrix::<2, 3>(), r.matrix::<2, 2>()) else {
                    return;
                };
                let z: SVector<f64, 2> = z.column(0).into();
                let rr = lr * lr.transpose();
                if op & 8 == 0 {
                    kf.update(&z, &h, &rr).is_ok()
                } else {
                    let gate = Gate::new(r.f64().unwrap_or(1.0).abs()).unwrap_or(Gate::new(9.21).unwrap());
                    kf.update_gated(&z, &h, &rr, gate).is_ok()
                }
            }
            _ => {
                let (Some(f), Some(b), Some(u), Some(q)) = (
                    r.matrix::<3, 3>(),
                    r.matrix::<3, 1>(),
                    r.matrix::<1, 1>(),
                    r.matrix::<3, 3>(),
                ) else {
                    return;
                };
                kf.predict_with_control(&f, &b, &u.column(0).into(), &(q * q.transpose()))
                    .is_ok()
            }
        };
        if ok {
            check(&kf);
        } else {
            assert_eq!(kf, before, "a refused step changed the filter");
        }
    }
});
