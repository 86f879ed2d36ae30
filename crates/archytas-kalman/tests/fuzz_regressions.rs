//! Cases the fuzz targets found, kept as tests (their inputs are also in `fuzz/corpus/`).

/// Found by `fuzz/kalman_position`: with a denormal measurement variance the variance ceiling
/// r/(100 ε) lay below the covariance, and the next prediction "limited" P down to it, leaving an
/// indefinite matrix. A prediction now never shrinks a variance.
#[test]
fn a_tiny_measurement_noise_never_makes_the_prediction_indefinite() {
    use archytas_kalman::{is_positive_semidefinite, PositionFilter};
    let mut kf = PositionFilter::<f32>::default();
    kf.predict_dt(8.0).unwrap();
    kf.set_measurement_noise(1.5434e-41).unwrap();
    kf.update(nalgebra::Vector2::new(1.5e-39, 5.4e-39), None).unwrap();
    let before = *kf.axis_covariance();
    kf.predict_dt(2.715_154_6e-6).unwrap();
    assert!(
        is_positive_semidefinite(kf.axis_covariance()),
        "{}",
        kf.axis_covariance()
    );
    for i in 0..3 {
        assert!(
            kf.axis_covariance()[(i, i)] >= before[(i, i)] * 0.999,
            "variance {i} shrank"
        );
    }
}
