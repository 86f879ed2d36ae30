//! Property tests: P stays symmetric positive semidefinite; non-finite inputs are refused and change nothing.

use archytas_kalman::{CovarianceUpdate, KalmanError, KalmanFilter};
use nalgebra::{SMatrix, SVector, SymmetricEigen};
use proptest::prelude::*;

const N: usize = 4;
const M: usize = 2;

#[derive(Debug, Clone)]
enum Op {
    Predict {
        f: SMatrix<f64, N, N>,
        q: SMatrix<f64, N, N>,
    },
    Update {
        z: SVector<f64, M>,
        h: SMatrix<f64, M, N>,
        r: SMatrix<f64, M, M>,
    },
}

fn matrix<const R: usize, const C: usize>(lo: f64, hi: f64) -> impl Strategy<Value = SMatrix<f64, R, C>> {
    proptest::collection::vec(lo..hi, R * C).prop_map(|v| SMatrix::from_column_slice(&v))
}

/// L Lᵀ + ε I: symmetric positive definite.
fn spd<const D: usize>(scale: f64, eps: f64) -> impl Strategy<Value = SMatrix<f64, D, D>> {
    matrix::<D, D>(-scale, scale).prop_map(move |l| l * l.transpose() + SMatrix::identity() * eps)
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        (matrix::<N, N>(-0.5, 0.5), spd::<N>(1.0, 1e-6)).prop_map(|(d, q)| Op::Predict {
            f: SMatrix::identity() + d,
            q
        }),
        (
            matrix::<M, 1>(-100.0, 100.0),
            matrix::<M, N>(-2.0, 2.0),
            spd::<M>(3.0, 1e-2)
        )
            .prop_map(|(z, h, r)| Op::Update {
                z: z.column(0).into(),
                h,
                r
            }),
    ]
}

fn run(ops: &[Op], form: CovarianceUpdate) -> Result<KalmanFilter<f64, N>, TestCaseError> {
    let mut kf = KalmanFilter::new(SVector::zeros(), SMatrix::identity() * 10.0)
        .unwrap()
        .with_covariance_update(form);
    for op in ops {
        match op {
            Op::Predict { f, q } => prop_assert_eq!(kf.predict(f, q), Ok(())),
            Op::Update { z, h, r } => prop_assert!(kf.update(z, h, r).is_ok()),
        }
        let p = *kf.covariance();
        prop_assert_eq!(p, p.transpose(), "P not exactly symmetric");
        let eig = SymmetricEigen::new(p).eigenvalues;
        let scale = eig.amax().max(1.0);
        prop_assert!(eig.min() >= -1e-9 * scale, "P not PSD: eigenvalues {:?}", eig);
    }
    Ok(kf)
}

fn non_finite() -> impl Strategy<Value = f64> {
    prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn covariance_stays_symmetric_psd(ops in proptest::collection::vec(op(), 1..30)) {
        run(&ops, CovarianceUpdate::Joseph)?;
    }

    #[test]
    fn non_finite_measurement_is_refused_and_changes_nothing(
        ops in proptest::collection::vec(op(), 0..10),
        bad in non_finite(),
        index in 0..(M + M * N + M * M),
        good in op(),
    ) {
        let mut kf = run(&ops, CovarianceUpdate::Joseph)?;
        let before = kf;
        let Op::Update { mut z, mut h, mut r } = (match good {
            Op::Update { .. } => good,
            Op::Predict { .. } => Op::Update {
                z: SVector::zeros(), h: SMatrix::from_fn(|i, j| if i == j { 1.0 } else { 0.0 }), r: SMatrix::identity()
            },
        }) else { unreachable!() };
        if index < M {
            z[index] = bad;
        } else if index < M + M * N {
            h.as_mut_slice()[index - M] = bad;
        } else {
            r.as_mut_slice()[index - M - M * N] = bad;
        }
        prop_assert_eq!(kf.update(&z, &h, &r), Err(KalmanError::NonFiniteInput));
        prop_assert_eq!(kf.update_gated(&z, &h, &r, archytas_kalman::Gate::new(9.0).unwrap()),
            Err(KalmanError::NonFiniteInput));
        // Bit-for-bit unchanged (PartialEq on finite state).
        prop_assert_eq!(kf, before);
    }

    #[test]
    fn non_finite_model_in_predict_is_refused(ops in proptest::collection::vec(op(), 0..10),
        bad in non_finite(), index in 0..(2 * N * N)) {
        let mut kf = run(&ops, CovarianceUpdate::Joseph)?;
        let before = kf;
        let mut f = SMatrix::<f64, N, N>::identity();
        let mut q = SMatrix::<f64, N, N>::identity();
        if index < N * N { f.as_mut_slice()[index] = bad } else { q.as_mut_slice()[index - N * N] = bad }
        prop_assert_eq!(kf.predict(&f, &q), Err(KalmanError::NonFiniteInput));
        let b = SMatrix::<f64, N, 1>::from_element(bad);
        prop_assert_eq!(kf.predict_with_control(&SMatrix::identity(), &b, &SVector::<f64, 1>::new(1.0),
            &SMatrix::identity()), Err(KalmanError::NonFiniteInput));
        prop_assert_eq!(kf, before);
    }
}
