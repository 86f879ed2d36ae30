//! Cases the fuzz targets found, kept as tests (their inputs are also in `fuzz/corpus/`).

use archytas_dcm::Dcm;
use archytas_math::testing::check_invariants;
use archytas_math::{Estimator, Vector3};

/// `filter_dcm`: the first sample's magnetometer parallel to its accelerometer (no horizontal
/// field) made the TRIAD alignment scale a cross product of rounding errors into a row that was
/// not orthogonal to gravity: ‖RᵀR − I‖ = 6.9e-2 after one sample. Now the heading falls back to
/// 0 and the DCM is orthonormal.
#[test]
fn alignment_with_the_field_along_gravity_stays_orthonormal() {
    for (acc, mag) in [
        (Vector3::new(5.0f32, -2.0, 9.0), Vector3::new(5.0, -2.0, 9.0)),
        (Vector3::new(5.0, -2.0, 9.0), Vector3::new(-5.0, 2.0, -9.000_001)),
        (Vector3::new(0.0, 0.0, -9.81), Vector3::new(1e-6, 0.0, 44.0)),
    ] {
        let mut f = Dcm::<f32>::tuned();
        f.update(Vector3::new(0.0, 3.46e-43, 1000.0), acc, Some(mag), 9.1477e-41);
        check_invariants(&f).unwrap();
        for _ in 0..100 {
            f.update(Vector3::zeros(), acc, Some(mag), 0.01);
            check_invariants(&f).unwrap();
        }
    }
}
