//! Property tests: unit norm under adversarial input, convergence from any attitude, bias
//! convergence, heading held through a detected magnetic disturbance.

mod common;
use archytas_math::strategies::{adversarial_dt, adversarial_vector, unit_quaternion};
use archytas_math::{Estimator, Real, UnitQuaternion, UpdateFlags, Vector3};
use archytas_quat::{Params, Propagation, QuatAhrs};
use common::*;
use proptest::prelude::*;

type Sample<T> = (Vector3<T>, Vector3<T>, Option<Vector3<T>>, T);

fn adversarial_samples<T: Real>() -> impl Strategy<Value = Vec<Sample<T>>> {
    prop::collection::vec(
        (
            adversarial_vector::<T>(),
            adversarial_vector::<T>(),
            prop::option::of(adversarial_vector::<T>()),
            adversarial_dt::<T>(),
        ),
        1000,
    )
}

/// 10⁶ updates but only 1000 distinct samples (the same 1000 replayed 1000 times: what repeats
/// is the long run on one state). The 10⁶ *distinct* hostile samples per filter are
/// `tests/adversarial.rs` with `ARCHYTAS_SOAK=1`.
fn hammer<T: Real>(p: Params<T>, samples: &[Sample<T>]) -> Result<(), TestCaseError> {
    let mut f = QuatAhrs::<T>::new(p, T::lit(0.01));
    for _ in 0..1000 {
        for &(g, a, m, dt) in samples {
            f.update(g, a, m, dt);
            let q = f.quaternion().quaternion();
            prop_assert!(q.is_finite());
            prop_assert!((q.norm().to_f64() - 1.0).abs() < 1e-6, "|q| = {}", q.norm().to_f64());
        }
    }
    let (b, s) = f.bias();
    prop_assert!(b.is_finite() && s.is_finite());
    prop_assert!(f.euler().is_finite());
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3, ..ProptestConfig::default() })]

    #[test]
    fn adversarial_input_never_breaks_the_state_f64(samples in adversarial_samples::<f64>()) {
        hammer(Params::default(), &samples)?;
    }

    #[test]
    fn adversarial_input_never_breaks_the_state_f32(samples in adversarial_samples::<f32>()) {
        hammer(Params::default(), &samples)?;
    }

    #[test]
    fn adversarial_input_never_breaks_the_seed_mode(samples in adversarial_samples::<f64>()) {
        hammer(Params { propagation: Propagation::Seed, ..Params::default() }, &samples)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn converges_from_any_attitude_on_a_still_body(a in unit_quaternion::<f64>(), b in unit_quaternion::<f64>()) {
        // Aligned on attitude `a`, the body is then found at an arbitrary `b` (the gyro saw
        // nothing): the corrections alone must bring the estimate to `b`.
        let dt = 0.01;
        let mut f = QuatAhrs::<f64>::new(Params::default(), dt);
        for _ in 0..300 {
            f.update(Vector3::zeros(), specific_force(&a), Some(mag(&a)), dt);
        }
        for _ in 0..(90.0 / dt) as usize {
            f.update(Vector3::zeros(), specific_force(&b), Some(mag(&b)), dt);
        }
        let e = err_deg(&f.quaternion(), &b);
        prop_assert!(e < 0.5, "error {e}° after 90 s");
    }

    #[test]
    fn bias_converges_on_a_biased_still_gyro(
        q in unit_quaternion::<f64>(),
        bx in -1.5..1.5f64, by in -1.5..1.5f64, bz in -1.5..1.5f64,
    ) {
        let b = Vector3::new(bx, by, bz) * (1.0_f64).to_radians();
        let dt = 0.005;
        let mut f = QuatAhrs::<f64>::new(Params::default(), dt);
        for _ in 0..(30.0 / dt) as usize {
            f.update(b, specific_force(&q), Some(mag(&q)), dt);
        }
        let (est, sigma) = f.bias();
        prop_assert!((est - b).norm() < 0.01_f64.to_radians(), "{est:?} vs {b:?}");
        prop_assert!(sigma < 0.05_f64.to_radians());
        prop_assert!(err_deg(&f.quaternion(), &q) < 0.2);
    }

    #[test]
    fn heading_is_unaffected_by_a_detected_disturbance(
        q in unit_quaternion::<f64>(),
        gain in 1.3..3.0f64,
        turn in -3.0..3.0f64,
        tilt in -0.6..0.6f64,
    ) {
        let dt = 0.01;
        let mut f = QuatAhrs::<f64>::new(Params::default(), dt);
        for _ in 0..2000 {
            f.update(Vector3::zeros(), specific_force(&q), Some(mag(&q)), dt);
        }
        let before = f.quaternion();
        // The disturbance: field scaled and rotated (in the earth frame) by an arbitrary amount.
        let r = UnitQuaternion::from_rotation_vector(Vector3::new(tilt, 0.0, turn));
        let bad = q.inverse_rotate(r.rotate(earth_field())) * gain;
        let mut flagged_all = true;
        for i in 0..3000 {
            let fl = f.update(Vector3::zeros(), specific_force(&q), Some(bad), dt);
            if i >= 10 {
                flagged_all &= fl.contains(UpdateFlags::MAG_DISTURBED);
            }
        }
        prop_assert!(flagged_all);
        let e = err_deg(&f.quaternion(), &before);
        prop_assert!(e < 0.02, "moved {e}° during a detected disturbance");
    }
}
