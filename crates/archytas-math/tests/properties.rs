//! Property tests of the math core's invariants, with the strategies it exports.

use archytas_math::strategies::*;
use archytas_math::*;
use proptest::prelude::*;

fn mat_close(a: &Matrix3<f64>, b: &Matrix3<f64>, tol: f64) -> bool {
    (0..3).all(|i| (a.row(i) - b.row(i)).norm() <= tol)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn unit_quaternions_stay_unit_after_products_and_integration(
        a in unit_quaternion::<f64>(), b in unit_quaternion::<f64>(), w in vector_in::<f64>(10.0), dt in 1e-4..0.1f64,
    ) {
        prop_assert!(((a * b).quaternion().norm() - 1.0).abs() < 1e-12);
        prop_assert!((a.integrate(w, dt).quaternion().norm() - 1.0).abs() < 1e-12);
        prop_assert!((a.integrate_seed(w, dt).quaternion().norm() - 1.0).abs() < 1e-12);
        // Composition matches sequential rotation.
        let v = Vector3::new(0.3, -0.8, 0.5);
        prop_assert!(((a * b).rotate(v) - a.rotate(b.rotate(v))).norm() < 1e-12);
    }

    #[test]
    fn rotation_matrices_are_orthonormal_with_unit_determinant(q in unit_quaternion::<f64>()) {
        let r = q.to_rotation_matrix();
        prop_assert!(r.orthonormality_error() < 1e-14);
        prop_assert!((r.determinant() - 1.0).abs() < 1e-14);
        let back = UnitQuaternion::from_rotation_matrix(&r).unwrap();
        prop_assert!(back.angle_to(&q) < 1e-7);
    }

    #[test]
    fn dcm_stays_orthonormal_under_seed_updates_and_normalize(
        r0 in rotation_matrix::<f64>(), rates in proptest::collection::vec(vector_in::<f64>(1.2), 1..200),
    ) {
        // The first-order step leaves RᵀR − I ≈ (|ω|dt)² (here ≤ 1.7e-3 at 50 Hz) and the seed's
        // Normalize squares that error away (≈ 3e-6): the bound holds for |ω|dt ≲ 0.05 rad.
        let mut r = r0;
        for w in rates {
            r = r.integrate_seed(w, 0.02).renormalize_seed();
        }
        prop_assert!(r.orthonormality_error() < 1e-5, "{}", r.orthonormality_error());
        prop_assert!((r.determinant() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn exact_dcm_and_quaternion_propagation_agree(
        q in unit_quaternion::<f64>(), w in vector_in::<f64>(5.0), dt in 1e-4..0.05f64,
    ) {
        let a = q.to_rotation_matrix().integrate_exact(w, dt);
        let b = q.integrate(w, dt).to_rotation_matrix();
        prop_assert!(mat_close(&a, &b, 1e-12));
    }

    #[test]
    fn euler_round_trips_through_dcm_and_quaternion(e in euler_angles_away_from_gimbal_lock::<f64>(1e-3)) {
        let from_r = EulerAngles::from_rotation_matrix(&e.to_rotation_matrix());
        let from_q = EulerAngles::from_quaternion(&e.to_quaternion());
        for got in [from_r, from_q] {
            prop_assert!((got.roll - e.roll).abs() < 1e-8, "{got:?} {e:?}");
            prop_assert!((got.pitch - e.pitch).abs() < 1e-8);
            prop_assert!((got.yaw - e.yaw).abs() < 1e-8);
        }
        prop_assert!(mat_close(&e.to_quaternion().to_rotation_matrix(), &e.to_rotation_matrix(), 1e-14));
    }

    #[test]
    fn any_attitude_survives_quaternion_euler_quaternion(q in unit_quaternion::<f64>()) {
        // Including attitudes near gimbal lock: the angles may change, the attitude may not.
        let back = q.euler_angles().to_quaternion();
        prop_assert!(back.angle_to(&q) < 1e-6, "{:?}", q.euler_angles());
    }

    #[test]
    fn rate_transform_then_inverse_is_identity(
        e in euler_angles_away_from_gimbal_lock::<f64>(0.05), rates in vector_in::<f64>(5.0),
    ) {
        let er = EulerAngles::new(rates.x, rates.y, rates.z);
        let w = e.body_rates_from_euler_rates(&er);
        let back = e.euler_rates_from_body_rates(w).unwrap();
        prop_assert!((back.roll - er.roll).abs() < 1e-9);
        prop_assert!((back.pitch - er.pitch).abs() < 1e-9);
        prop_assert!((back.yaw - er.yaw).abs() < 1e-9);
    }

    #[test]
    fn euler_rates_integrate_like_the_attitude(
        e in euler_angles_away_from_gimbal_lock::<f64>(0.2), rates in vector_in::<f64>(1.0),
    ) {
        // Moving the Euler angles by rate·h is, to first order, the body-rate propagation.
        let h = 1e-6;
        let er = EulerAngles::new(rates.x, rates.y, rates.z);
        let w = e.body_rates_from_euler_rates(&er);
        let moved = EulerAngles::new(e.roll + er.roll * h, e.pitch + er.pitch * h, e.yaw + er.yaw * h);
        let propagated = e.to_quaternion().integrate(w, h);
        // Relative rotation through the log map (acos loses precision for tiny angles): the
        // first-order terms (≈ h·|rates| = 1e-6) cancel, leaving O(h²).
        let rel = (moved.to_quaternion().inverse() * propagated).to_rotation_vector().norm();
        prop_assert!(rel < 1e-10, "{rel}");
    }

    #[test]
    fn frame_conversions_are_rotations(f in prop_oneof![Just(Frame::Ned), Just(Frame::Enu), Just(Frame::Nwu)],
                                       v in vector_in::<f64>(100.0), q in unit_quaternion::<f64>()) {
        let m = f.matrix_from_ned::<f64>();
        prop_assert!(m.orthonormality_error() == 0.0 && m.determinant() == 1.0);
        prop_assert!((f.vector_from_ned(v).norm() - v.norm()).abs() < 1e-12);
        prop_assert!(f.attitude_to_ned(f.attitude_from_ned(q)).angle_to(&q) < 1e-7);
    }

    #[test]
    fn heading_matches_yaw_for_any_tilt(e in euler_angles_away_from_gimbal_lock::<f64>(0.05), dip in -1.4..1.4f64) {
        let field = Vector3::new(dip.cos(), 0.0, dip.sin()) * 48.0;
        let body = e.to_rotation_matrix().transpose() * field;
        let h = tilt_compensated_heading(body, e.roll, e.pitch).unwrap();
        prop_assert!(wrap_pi(h - e.yaw).abs() < 1e-9);
    }

    #[test]
    fn adversarial_inputs_never_panic_and_give_defined_results(
        v in adversarial_vector::<f64>(), u in adversarial_vector::<f32>(), a in adversarial_float::<f64>(),
        dt in adversarial_dt::<f64>(), q in unit_quaternion::<f64>(),
    ) {
        // Normalisation: a unit vector or None.
        if let Some(n) = v.try_normalize() { prop_assert!((n.norm() - 1.0).abs() < 1e-12); }
        if let Some(n) = u.try_normalize() { prop_assert!((n.norm() - 1.0).abs() < 1e-5); }
        // Attitude construction: a unit quaternion or None.
        if let Some(r) = UnitQuaternion::from_axis_angle(v, a) { prop_assert!(r.quaternion().is_finite()); }
        if let Some(r) = UnitQuaternion::rotation_between(v, Vector3::x_axis()) {
            prop_assert!((r.quaternion().norm() - 1.0).abs() < 1e-9);
        }
        // Propagation with garbage keeps a unit quaternion (possibly unchanged).
        let p = q.integrate(v, dt);
        prop_assert!(p.quaternion().is_finite() && (p.quaternion().norm() - 1.0).abs() < 1e-9);
        let p = q.integrate_seed(v, dt);
        prop_assert!(p.quaternion().is_finite() && (p.quaternion().norm() - 1.0).abs() < 1e-9);
        // Euler angles of garbage matrices: no panic; finite input gives finite angles.
        let mut m = q.to_rotation_matrix();
        m.m[2][0] = a;
        let e = EulerAngles::from_rotation_matrix(&m);
        if a.is_finite() { prop_assert!(e.is_finite() || !m.is_finite()); }
        let _ = tilt_compensated_heading(v, a, a);
        let w = wrap_pi(a);
        if a.is_finite() { prop_assert!(w > -std::f64::consts::PI - 1e-9 && w <= std::f64::consts::PI + 1e-9); }
        let _ = EulerAngles::new(a, a, a).euler_rates_from_body_rates(v);
        let _ = m.orthonormalize();
        let _ = clamp_gyro(v, 35.0);
        prop_assert!(!dt_is_valid(dt, 0.5) || (dt > 0.0 && dt <= 0.5));
    }
}

#[test]
fn f32_seed_dcm_over_a_million_steps_stays_orthonormal() {
    // The firmware's precision: 10⁶ seed steps at 50 Hz (5.5 hours) with a rich rate signal.
    let mut r = Matrix3::<f32>::identity();
    for i in 0..1_000_000u32 {
        let t = i as f32 * 0.02;
        // |ω| ≤ 1.5 rad/s: |ω|dt ≤ 0.03 rad per step, the regime the seed's Normalize handles.
        let w = Vector3::new((t * 0.7).sin(), (t * 0.3).cos() * 0.8, 0.3 + 0.5 * (t * 0.11).sin());
        r = r.integrate_seed(w, 0.02).renormalize_seed();
    }
    assert!(r.orthonormality_error() < 1e-5, "{}", r.orthonormality_error());
    assert!((r.determinant() - 1.0).abs() < 1e-5);
}

proptest! {
    // The band just below the gimbal-lock threshold: sampled on purpose (uniform angles almost
    // never land in it), so that a threshold forced down to 89.74° fails on every seed.
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn euler_round_trips_just_below_gimbal_lock(e in euler_angles_near_gimbal_lock::<f64>(89.7, 89.94)) {
        for got in [
            EulerAngles::from_rotation_matrix(&e.to_rotation_matrix()),
            EulerAngles::from_quaternion(&e.to_quaternion()),
        ] {
            // cos θ ≥ 1e-3 here: roll and yaw are defined to ~1e-13 rad.
            prop_assert!((got.pitch - e.pitch).abs() < 1e-9, "{got:?} vs {e:?}");
            prop_assert!(wrap_pi(got.roll - e.roll).abs() < 1e-9, "{got:?} vs {e:?}");
            prop_assert!(wrap_pi(got.yaw - e.yaw).abs() < 1e-9, "{got:?} vs {e:?}");
        }
    }

    #[test]
    fn at_gimbal_lock_yaw_carries_the_observable_angle(
        r in -3.1..3.1f64, y in -3.1..3.1f64, up in any::<bool>(),
    ) {
        // θ = ±90°: only ψ − φ (θ > 0) or ψ + φ (θ < 0) is observable; roll is reported 0.
        let pitch = if up { core::f64::consts::FRAC_PI_2 } else { -core::f64::consts::FRAC_PI_2 };
        let e = EulerAngles::new(r, pitch, y);
        let want = if up { y - r } else { y + r };
        for got in [
            EulerAngles::from_rotation_matrix(&e.to_rotation_matrix()),
            EulerAngles::from_quaternion(&e.to_quaternion()),
        ] {
            prop_assert_eq!(got.roll, 0.0);
            prop_assert!((got.pitch - pitch).abs() < 1e-12);
            prop_assert!(wrap_pi(got.yaw - want).abs() < 1e-6, "{:?}: yaw {} want {}", got, got.yaw, want);
            prop_assert!(got.to_quaternion().angle_to(&e.to_quaternion()) < 1e-6);
        }
    }
}
