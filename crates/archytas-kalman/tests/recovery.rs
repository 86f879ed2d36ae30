//! Issue 11 item 7: states that never recovered. Each test fails on the code before its fix.

use archytas_kalman::{
    is_positive_semidefinite, GpsConfig, GpsFix, GpsSmoother, KalmanError, KalmanFilter, PositionFilter, ScalarKalman,
    ScalarPreset,
};
use nalgebra::{Cholesky, Matrix2, Matrix3, Vector2};

#[test]
fn position_filter_recovers_from_a_1e5_s_prediction_in_f32() {
    // Before the fix: predict_dt(1e5) returned Ok, the next update drove P's diagonal negative and 983 of the
    // next 1000 steps failed NotPositiveDefinite.
    let mut kf = PositionFilter::<f32>::default();
    let track = |t: f32| Vector2::new(100.0 + 3.0 * t, -50.0 + 2.0 * t);
    for k in 0..20 {
        kf.step(track(k as f32)).unwrap();
    }
    let pred = kf.predict_dt(1e5).unwrap();
    assert!(pred.variance_limited);
    let (p, c) = (kf.axis_covariance().diagonal(), kf.variance_ceiling());
    assert!(p[0] == c[0] && p[1] == c[1] && p[2] <= c[2], "{p} vs ceiling {c}");
    assert!(is_positive_semidefinite(kf.axis_covariance()));
    // The vehicle reappears somewhere else, moving again at 3, 2 m/s.
    let t0 = 2.0e4_f32;
    let (mut failures, mut worst_early, mut worst_late) = (0, 0.0_f32, 0.0_f32);
    for k in 0..1000 {
        let t = k as f32;
        if kf.step(track(t0 + t)).is_err() {
            failures += 1;
        }
        let p = kf.axis_covariance();
        assert!(p.diagonal().iter().all(|d| *d > 0.0), "step {k}: {p}");
        assert!(Cholesky::new(*p).is_some(), "step {k}: P not PD {p}");
        let err = (kf.output() - track(t0 + t)).norm();
        if [1, 2, 5, 10, 20, 50, 100, 200, 500, 999].contains(&k) {
            println!("step {k}: error {err} m, sigma {}", p[(0, 0)].sqrt());
        }
        if k < 50 {
            worst_early = worst_early.max(err);
        } else {
            worst_late = worst_late.max(err);
        }
    }
    assert_eq!(failures, 0);
    // Noise-free fixes: from the 50th fix on the estimate sits on the track (f32 at 6·10⁴ m: 4 mm resolution).
    // The transient (velocity and acceleration relearnt, the state extrapolated over 10⁵ s) peaks at ≈ 1.4 km.
    println!("worst error: first 50 fixes {worst_early} m, later {worst_late} m");
    assert!(worst_late < 0.1, "worst position error after recovery {worst_late} m");
    // A short prediction is not limited.
    assert!(!kf.predict_dt(1.0).unwrap().variance_limited);
}

#[test]
fn kalman_filter_refuses_a_process_noise_that_is_not_psd() {
    let mut kf = KalmanFilter::<f64, 2>::new(Vector2::new(1.0, 2.0), Matrix2::identity()).unwrap();
    let before = kf;
    let f = Matrix2::new(1.0, 0.1, 0.0, 1.0);
    assert_eq!(
        kf.predict(&f, &(Matrix2::identity() * -10.0)),
        Err(KalmanError::NotPositiveSemidefinite)
    );
    // Indefinite with a positive diagonal (eigenvalues 3 and −1).
    assert_eq!(
        kf.predict(&f, &Matrix2::new(1.0, 2.0, 2.0, 1.0)),
        Err(KalmanError::NotPositiveSemidefinite)
    );
    assert_eq!(kf, before);
    // Zero and rank-deficient Q are valid.
    kf.predict(&f, &Matrix2::zeros()).unwrap();
    kf.predict(&f, &Matrix2::new(1.0, 1.0, 1.0, 1.0)).unwrap();
    assert!(is_positive_semidefinite(kf.covariance()));
    // The same check guards the initial covariance.
    assert_eq!(
        KalmanFilter::<f64, 2>::new(Vector2::zeros(), Matrix2::new(1.0, 2.0, 2.0, 1.0)),
        Err(KalmanError::InvalidParameter)
    );
}

#[test]
fn psd_test_separates_by_the_smallest_eigenvalue() {
    // diag(4, 1, λ) rotated: PSD iff λ ≥ 0 (to rounding).
    let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
    let m = |l: f64| r * Matrix3::from_diagonal(&nalgebra::Vector3::new(4.0, 1.0, l)) * r.transpose();
    assert!(is_positive_semidefinite(&m(0.0)));
    assert!(is_positive_semidefinite(&m(1e-3)));
    assert!(!is_positive_semidefinite(&m(-1e-3)));
    assert!(!is_positive_semidefinite(&m(-1.0)));
    assert!(!is_positive_semidefinite(&(Matrix3::identity() * f64::NAN)));
}

#[test]
fn scalar_kalman_refuses_settings_with_a_non_finite_gain() {
    // Before: q = f32::MAX was accepted, with a NaN steady-state gain.
    assert!(ScalarKalman::new(f32::MAX, 4.0, 0.0, 1.0).is_none());
    assert!(ScalarKalman::new(1e20_f32, 4.0, 0.0, 1.0).is_none()); // q² overflows
    assert!(ScalarKalman::new(1.0_f32, f32::MAX, 0.0, f32::MAX).is_none()); // p0 + q + r overflows
    let k = ScalarKalman::new(1e18_f32, 4.0, 0.0, 1.0).unwrap();
    assert!(k.steady_state_gain().is_finite() && k.steady_state_gain() <= 1.0);
    for p in [ScalarPreset::NoSmoothing, ScalarPreset::Moderate, ScalarPreset::Smooth] {
        let (q, r) = p.q_r();
        assert!(ScalarKalman::new(q as f32, r as f32, 0.0, 1000.0).is_some());
    }
}

fn fix(t: f64, north_m: f64) -> GpsFix<f64> {
    GpsFix {
        t,
        lat_deg: 51.5 + north_m / 111_250.0,
        lon_deg: -0.1,
        alt_m: 10.0,
    }
}

#[test]
fn gps_smoother_recovers_from_a_bogus_first_time() {
    // Before: after one fix at t = 1e9 every later fix (t = 1, 2, …) was refused as InvalidTimeStep, forever.
    let mut s = GpsSmoother::new(GpsConfig::default()).unwrap();
    let first = s.push(fix(1e9, 0.0)).unwrap();
    assert!(first.restarted && !first.time_jump);
    let jump = s.push(fix(1.0, 5.0)).unwrap();
    assert!(jump.restarted && jump.time_jump);
    for k in 2..60 {
        let e = s.push(fix(k as f64, 5.0 * k as f64)).unwrap();
        assert!(!e.restarted && !e.time_jump, "fix {k}: {e:?}");
    }
    // A small step back (out of order) is still refused and changes nothing; the next fix is taken.
    let before = s;
    assert_eq!(s.push(fix(50.0, 250.0)), Err(KalmanError::InvalidTimeStep));
    assert_eq!(s, before);
    let e = s.push(fix(60.0, 300.0)).unwrap();
    assert!(!e.restarted && (e.velocity.x - 5.0).abs() < 0.5, "{e:?}");
}
