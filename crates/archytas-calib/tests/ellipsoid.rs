//! Hard/soft-iron fit on synthetic data with known truth, noise and partial coverage.

use archytas_calib::{CalibError, CoverageVerdict, FitKind, FitOptions, MagAccumulator, ResidualAccumulator};
use archytas_math::{UnitQuaternion, Vector3};
use nalgebra as na;
use rand::{rngs::StdRng, Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

/// Earth field in NED, µT: 48 µT, dip 69° (BROAD's lab).
fn earth_field() -> Vector3<f64> {
    let dip = 69f64.to_radians();
    Vector3::new(48.0 * dip.cos(), 0.0, 48.0 * dip.sin())
}

/// Soft iron W (symmetric, SPD) and hard iron b: raw = W·h + b + noise.
fn truth() -> (na::Matrix3<f64>, na::Vector3<f64>) {
    let w = na::Matrix3::new(1.12, 0.06, -0.03, 0.06, 0.91, 0.04, -0.03, 0.04, 1.03);
    (w, na::Vector3::new(25.0, -41.0, 13.5))
}

fn raw_sample(q: UnitQuaternion<f64>, noise: &mut impl FnMut() -> f64) -> Vector3<f64> {
    let (w, b) = truth();
    let h = q.inverse_rotate(earth_field());
    let r = w * na::Vector3::new(h.x, h.y, h.z) + b;
    Vector3::new(r[0] + noise(), r[1] + noise(), r[2] + noise())
}

fn random_attitude(rng: &mut StdRng) -> UnitQuaternion<f64> {
    // Uniform rotation from a normalised 4-D Gaussian.
    let n = Normal::new(0.0, 1.0).unwrap();
    let q = archytas_math::Quaternion::new(n.sample(rng), n.sample(rng), n.sample(rng), n.sample(rng));
    UnitQuaternion::try_new(q).unwrap()
}

/// The expected correction: M = det(W)^{1/3} W⁻¹, R = det(W)^{1/3}·48.
fn expected() -> (na::Matrix3<f64>, f64) {
    let (w, _) = truth();
    let c = w.determinant().cbrt();
    (w.try_inverse().unwrap() * c, 48.0 * c)
}

fn max_dm(got: &archytas_math::Matrix3<f64>, want: &na::Matrix3<f64>) -> f64 {
    (0..9)
        .map(|k| (got.m[k / 3][k % 3] - want[(k / 3, k % 3)]).abs())
        .fold(0.0, f64::max)
}

fn check_matrix(got: &archytas_math::Matrix3<f64>, want: &na::Matrix3<f64>, tol: f64) {
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (got.m[i][j] - want[(i, j)]).abs() < tol,
                "M[{i}][{j}] = {} vs {}",
                got.m[i][j],
                want[(i, j)]
            );
        }
    }
}

#[test]
fn full_coverage_recovers_hard_and_soft_iron() {
    let mut rng = StdRng::seed_from_u64(6);
    let noise_d = Normal::new(0.0, 0.3).unwrap();
    let mut acc = MagAccumulator::new();
    let mut samples = Vec::new();
    for _ in 0..3000 {
        let q = random_attitude(&mut rng);
        let mut rng2 = StdRng::seed_from_u64(rng.random());
        let u = raw_sample(q, &mut || noise_d.sample(&mut rng2));
        samples.push(u);
        assert!(acc.push(u));
    }
    let fit = acc.fit().unwrap();
    assert_eq!(fit.kind, FitKind::Ellipsoid);
    let (m, r) = expected();
    // Tolerances: hard iron 0.1 µT, soft iron 0.003 per entry, field 0.1 %, with 0.3 µT noise.
    let b = fit.calibration.offset;
    eprintln!(
        "full coverage: |Δb| = {:.4} µT, max |ΔM| = {:.5}, ΔR/R = {:.2e}, residual {:.3} µT",
        (b - Vector3::new(25.0, -41.0, 13.5)).norm(),
        max_dm(&fit.calibration.matrix, &m),
        fit.field_strength / r - 1.0,
        fit.residual_rms
    );
    assert!((b - Vector3::new(25.0, -41.0, 13.5)).norm() < 0.1, "b = {b:?}");
    check_matrix(&fit.calibration.matrix, &m, 0.003);
    assert!(
        (fit.field_strength / r - 1.0).abs() < 1e-3,
        "R = {} vs {r}",
        fit.field_strength
    );
    // Residual ≈ the radial noise (0.3 µT), from the sums and from the exact second pass.
    assert!(
        fit.residual_rms > 0.25 && fit.residual_rms < 0.35,
        "{}",
        fit.residual_rms
    );
    let mut res = ResidualAccumulator::new();
    samples.iter().for_each(|u| res.push(&fit, *u));
    assert!(
        (res.rms() - fit.residual_rms).abs() < 0.02,
        "{} vs {}",
        res.rms(),
        fit.residual_rms
    );
    // Full sphere of orientations: every direction-covariance eigenvalue ≈ 1/3.
    assert_eq!(fit.coverage.verdict, CoverageVerdict::Full);
    assert!(
        fit.coverage.eigenvalues.iter().all(|&e| (e - 1.0 / 3.0).abs() < 0.04),
        "{:?}",
        fit.coverage
    );
}

#[test]
fn noise_free_fit_is_exact() {
    let mut rng = StdRng::seed_from_u64(1);
    let mut acc = MagAccumulator::new();
    for _ in 0..50 {
        acc.push(raw_sample(random_attitude(&mut rng), &mut || 0.0));
    }
    let fit = acc.fit().unwrap();
    let (m, r) = expected();
    assert!((fit.calibration.offset - Vector3::new(25.0, -41.0, 13.5)).norm() < 1e-7);
    check_matrix(&fit.calibration.matrix, &m, 1e-9);
    assert!((fit.field_strength - r).abs() < 1e-7 && fit.residual_rms < 1e-7);
}

#[test]
fn partial_coverage_still_recovers_within_looser_tolerance() {
    // Full yaw, pitch and roll within ±35°: a board turned on a table and tipped.
    let mut rng = StdRng::seed_from_u64(7);
    let noise_d = Normal::new(0.0, 0.3).unwrap();
    let mut acc = MagAccumulator::new();
    for _ in 0..3000 {
        let yaw = rng.random_range(-180.0f64..180.0).to_radians();
        let pitch = rng.random_range(-35.0f64..35.0).to_radians();
        let roll = rng.random_range(-35.0f64..35.0).to_radians();
        let q = archytas_math::EulerAngles::new(roll, pitch, yaw).to_quaternion();
        let mut rng2 = StdRng::seed_from_u64(rng.random());
        acc.push(raw_sample(q, &mut || noise_d.sample(&mut rng2)));
    }
    let fit = acc.fit().unwrap();
    let (m, r) = expected();
    // Tolerances: hard iron 1 µT, soft iron 0.02 per entry, field 1 %.
    assert_eq!(fit.kind, FitKind::Ellipsoid, "{fit:?}");
    eprintln!(
        "±35° coverage: |Δb| = {:.4} µT, max |ΔM| = {:.5}, ΔR/R = {:.2e}, λmin {:.4}, gap {:.1}",
        (fit.calibration.offset - Vector3::new(25.0, -41.0, 13.5)).norm(),
        max_dm(&fit.calibration.matrix, &m),
        fit.field_strength / r - 1.0,
        fit.coverage.eigenvalues[0],
        fit.eigen_gap
    );
    assert!(
        (fit.calibration.offset - Vector3::new(25.0, -41.0, 13.5)).norm() < 1.0,
        "{fit:?}"
    );
    check_matrix(&fit.calibration.matrix, &m, 0.02);
    assert!((fit.field_strength / r - 1.0).abs() < 0.01);
    assert!(fit.residual_rms < 0.35);
    assert!(fit.eigen_gap >= 10.0 && fit.residual_rms < fit.sphere_residual_rms);
    // Less spread along the vertical (body z) than for a full sphere.
    assert!(
        fit.coverage.eigenvalues[0] < 0.05 && fit.coverage.weakest_axis[2].abs() > 0.9,
        "{:?}",
        fit.coverage
    );
}

#[test]
fn one_axis_turn_is_flagged_with_the_axis() {
    // Level board turned about the vertical only: body z never changes its angle to the field.
    let noise_d = Normal::new(0.0, 0.3).unwrap();
    let mut rng = StdRng::seed_from_u64(3);
    let mut acc = MagAccumulator::new();
    for i in 0..2000 {
        let yaw = (i as f64 * 0.36).to_radians();
        let q = UnitQuaternion::from_axis_angle(Vector3::z_axis(), yaw).unwrap();
        acc.push(raw_sample(q, &mut || noise_d.sample(&mut rng)));
    }
    let cov = acc.coverage(&Default::default()).unwrap();
    assert_eq!(cov.verdict, CoverageVerdict::Insufficient);
    // Weakest axis ≈ body z (tilted slightly by the soft iron), advice: turn about x or y.
    assert!(cov.weakest_axis[2].abs() > 0.95, "{cov:?}");
    assert!(cov.turn_about[2] == 0.0 && matches!(cov.turn_about_name(), "x" | "y"));
    match acc.fit() {
        Err(CalibError::InsufficientCoverage { weakest_axis, ratio }) => {
            assert!(
                weakest_axis[2].abs() > 0.95 && ratio < 0.001,
                "{weakest_axis:?} {ratio}"
            );
        }
        other => panic!("{other:?}"),
    }
    // Adding a turn about x fixes the coverage. Two circles do not determine a quadric (a pencil of
    // quadrics contains two conics), so the fit falls back to hard iron only, whose error here is
    // the unmodelled 12 % soft iron.
    for i in 0..2000 {
        let a = (i as f64 * 0.36).to_radians();
        let q = UnitQuaternion::from_axis_angle(Vector3::x_axis(), a).unwrap();
        acc.push(raw_sample(q, &mut || noise_d.sample(&mut rng)));
    }
    let fit = acc.fit().unwrap();
    assert_eq!(fit.kind, FitKind::Sphere);
    assert_ne!(fit.coverage.verdict, CoverageVerdict::Insufficient);
    assert!(
        (fit.calibration.offset - Vector3::new(25.0, -41.0, 13.5)).norm() < 5.0,
        "{fit:?}"
    );
}

#[test]
fn degenerate_input_gives_typed_errors() {
    let mut acc = MagAccumulator::new();
    assert_eq!(acc.fit(), Err(CalibError::TooFewSamples { have: 0, need: 4 }));
    assert!(!acc.push(Vector3::new(f64::NAN, 1.0, 2.0)));
    assert!(!acc.push(Vector3::new(1e300, 1.0, 2.0)));
    assert!(!acc.push(Vector3::new(f32::INFINITY, 1.0, 2.0)));
    assert_eq!(acc.rejected(), 3);
    for _ in 0..3 {
        acc.push(Vector3::new(1.0, 2.0, 3.0));
    }
    assert_eq!(acc.fit(), Err(CalibError::TooFewSamples { have: 3, need: 4 }));
    for _ in 0..1000 {
        acc.push(Vector3::new(1.0f32, 2.0, 3.0));
    }
    assert_eq!(acc.fit(), Err(CalibError::Degenerate));
    // Collinear samples: a line, not a sphere.
    let mut line = MagAccumulator::new();
    for i in 0..100 {
        line.push(Vector3::new(i as f64, 2.0 * i as f64, 0.0));
    }
    assert!(matches!(line.fit(), Err(CalibError::InsufficientCoverage { .. })));
    // Its coverage is reported too, along the line's normal plane.
    let cov = line.coverage(&Default::default()).unwrap();
    assert_eq!(cov.verdict, CoverageVerdict::Insufficient);
    // Six points on a sphere (fewer than the 9 unknowns of the ellipsoid): hard iron only.
    let mut six = MagAccumulator::new();
    for v in [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ] {
        six.push(Vector3::new(5.0 + 40.0 * v[0], -3.0 + 40.0 * v[1], 7.0 + 40.0 * v[2]));
    }
    let fit = six.fit().unwrap();
    assert_eq!(fit.kind, FitKind::Sphere);
    assert!((fit.calibration.offset - Vector3::new(5.0, -3.0, 7.0)).norm() < 1e-9);
    assert!((fit.field_strength - 40.0).abs() < 1e-9);
}

#[test]
fn translation_without_rotation_is_rejected_by_the_field_range() {
    // Fixed attitude, the field varying by a few µT with position (a lab floor): the samples form
    // a small blob that a small sphere fits; only the plausible field strength rejects it.
    let mut rng = StdRng::seed_from_u64(10);
    let mut acc = MagAccumulator::new();
    let q = UnitQuaternion::from_axis_angle(Vector3::new(0.3, -0.2, 1.0), 0.7).unwrap();
    for _ in 0..5000 {
        let d = Vector3::new(
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
        );
        acc.push(raw_sample(q, &mut || 0.0) + d);
    }
    let opts = FitOptions {
        field_range: Some((20.0, 70.0)),
        ..FitOptions::default()
    };
    match acc.fit_with(&opts) {
        Err(CalibError::FieldStrengthImplausible { got }) => assert!(got < 20.0, "{got}"),
        other => panic!("{other:?}"),
    }
    // Without the prior the fit goes through with a tiny field: the reason for the option.
    if let Ok(f) = acc.fit() {
        assert!(f.field_strength < 20.0);
    }
    // A real calibration passes the same range.
    let mut good = MagAccumulator::new();
    for _ in 0..500 {
        good.push(raw_sample(random_attitude(&mut rng), &mut || 0.0));
    }
    assert_eq!(good.fit_with(&opts).unwrap().kind, FitKind::Ellipsoid);
}

mod props {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn never_a_panic_nor_a_non_finite_profile(
            pts in prop::collection::vec(archytas_math::strategies::adversarial_vector::<f64>(), 0..40)
        ) {
            let mut acc = MagAccumulator::new();
            for p in &pts {
                acc.push(*p);
            }
            if let Ok(fit) = acc.fit() {
                prop_assert!(fit.calibration.is_finite());
                prop_assert!(fit.field_strength.is_finite() && fit.field_strength > 0.0);
                prop_assert!(fit.residual_rms.is_finite());
            }
            let _ = acc.coverage(&Default::default());
        }
    }
}
