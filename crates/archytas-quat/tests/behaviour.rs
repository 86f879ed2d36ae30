//! End-to-end behaviour on simulated motion: convergence, bias, disturbance handling,
//! multi-rate, rate independence, propagation modes.

mod common;
use archytas_math::{Estimator, EulerAngles, Quaternion, UnitQuaternion, UpdateFlags, Vector3};
use archytas_quat::{Params, Propagation, QuatAhrs};
use common::*;

fn deg(d: f64) -> f64 {
    d.to_radians()
}

#[test]
fn seed_mode_epsilon_keeps_the_norm_at_one_without_normalising() {
    // eq. 3.26–3.27 integrated by forward Euler with no explicit normalisation: the ε term holds
    // |q|² at its fixed point 1 + dt|ω|²/8 (derivation in archytas-math), here 1 + 0.01·14/8.
    let p = Params {
        propagation: Propagation::Seed,
        ..Params::default()
    };
    let mut f = QuatAhrs::<f64>::new(p, 0.01);
    let w = Vector3::new(2.0, -1.0, 3.0);
    for _ in 0..100_000 {
        f.update_gyro(w, 0.01);
    }
    let n2 = f.strapdown_norm().powi(2);
    assert!((n2 - (1.0 + 0.01 * 14.0 / 8.0)).abs() < 1e-4, "|q|² = {n2}");
    // The same first-order step without ε grows without bound: |q|² gains a factor
    // (1 + dt²|ω|²/4) per step, e^{1.75} in |q| after 10⁴ steps.
    let mut raw = Quaternion::<f64>::identity();
    for _ in 0..10_000 {
        let d = (raw * Quaternion::from_vector(w)).scale(0.5);
        raw = raw + d.scale(0.01);
    }
    assert!((raw.norm() - 1.75_f64.exp()).abs() < 0.05, "{}", raw.norm());
    // The published attitude is always unit.
    assert!((f.quaternion().quaternion().norm() - 1.0).abs() < 1e-12);
}

#[test]
fn exact_mode_matches_the_exponential_map_and_keeps_unit_norm() {
    let p = Params {
        rest_bias: false,
        motion_bias: false,
        ..Params::default()
    };
    let mut f = QuatAhrs::<f64>::new(p, 0.001);
    let w = Vector3::new(0.3, -0.2, 1.0);
    for _ in 0..1_000_000 {
        f.update_gyro(w, 0.001);
    }
    assert!((f.strapdown_norm() - 1.0).abs() < 1e-12);
    // 1000 s of a constant rate: the exact rotation by |ω|·1000 about ω.
    let want = UnitQuaternion::from_rotation_vector(w * 1000.0);
    let got = f.quaternion_6d();
    // Rounding only: 10⁶ f64 products, about 1e-7 rad after 1000 s.
    assert!(got.angle_to(&want) < 5e-7, "{}", got.angle_to(&want));
}

#[test]
fn aligns_immediately_from_the_first_samples() {
    let truth = EulerAngles::from_degrees(20.0, -35.0, 130.0).to_quaternion();
    let mut f = QuatAhrs::<f64>::new(Params::default(), 0.01);
    let flags = f.update(Vector3::zeros(), specific_force(&truth), Some(mag(&truth)), 0.01);
    assert!(flags.contains(UpdateFlags::INITIALISING));
    for _ in 0..10 {
        f.update(Vector3::zeros(), specific_force(&truth), Some(mag(&truth)), 0.01);
    }
    assert!(
        err_deg(&f.quaternion(), &truth) < 0.05,
        "{}",
        err_deg(&f.quaternion(), &truth)
    );
}

#[test]
fn linear_acceleration_does_not_tilt_the_estimate() {
    // Level, still attitude, but a 1 Hz ±3 m/s² horizontal shake: a raw-accelerometer tilt would
    // swing by ±17°. The inertial-frame low-pass averages it out.
    let mut f = QuatAhrs::<f64>::new(Params::default(), 0.01);
    let q = UnitQuaternion::identity();
    let mut worst: f64 = 0.0;
    for i in 0..6000 {
        let t = i as f64 * 0.01;
        let a = specific_force(&q) + Vector3::new(3.0 * (std::f64::consts::TAU * t).sin(), 0.0, 0.0);
        f.update(Vector3::zeros(), a, Some(mag(&q)), 0.01);
        if t > 10.0 {
            worst = worst.max(incl_err_deg(&f.quaternion(), &q));
        }
    }
    assert!(worst < 0.6, "worst inclination error {worst}°");
}

#[test]
fn bias_is_estimated_at_rest_with_shrinking_uncertainty() {
    let b = Vector3::new(deg(0.8), deg(-0.5), deg(0.3));
    let truth = EulerAngles::from_degrees(5.0, 10.0, 40.0).to_quaternion();
    let mut f = QuatAhrs::<f64>::new(Params::default(), 0.005);
    let (_, sigma0) = f.bias();
    let mut rest_seen = false;
    for _ in 0..(60.0 / 0.005) as usize {
        let fl = f.update(b, specific_force(&truth), Some(mag(&truth)), 0.005);
        rest_seen |= fl.contains(UpdateFlags::REST);
    }
    let (est, sigma) = f.bias();
    assert!(rest_seen && f.rest_detected());
    assert!((est - b).norm() < deg(0.01), "bias {est:?} vs {b:?}");
    assert!(sigma < sigma0 / 10.0, "σ {sigma} vs {sigma0}");
    let e = err_deg(&f.quaternion(), &truth);
    assert!(e < 0.1, "{e}");
}

#[test]
fn bias_is_estimated_in_motion_from_the_inclination_correction() {
    // A body tumbling slowly about changing axes, never at rest; the gyro reads ω + b.
    let b = Vector3::new(deg(0.6), deg(-0.4), deg(0.2));
    let p = Params {
        rest_bias: false,
        ..Params::default()
    };
    let dt = 0.01;
    let mut f = QuatAhrs::<f64>::new(p, dt);
    let mut q = UnitQuaternion::identity();
    for i in 0..(300.0 / dt) as usize {
        let t = i as f64 * dt;
        let w = Vector3::new(0.5 * (0.31 * t).sin(), 0.4 * (0.17 * t).cos(), 0.3 * (0.23 * t).sin());
        q = q.integrate(w, dt);
        f.update(w + b, specific_force(&q), Some(mag(&q)), dt);
    }
    let (est, _) = f.bias();
    assert!((est - b).norm() < deg(0.1), "bias {est:?} vs {b:?}");
    assert!(incl_err_deg(&f.quaternion(), &q) < 0.3);
}

#[test]
fn heading_is_held_through_a_detected_magnetic_disturbance() {
    let truth = EulerAngles::from_degrees(0.0, 0.0, 30.0).to_quaternion();
    let mut f = QuatAhrs::<f64>::new(Params::default(), 0.01);
    for _ in 0..3000 {
        f.update(Vector3::zeros(), specific_force(&truth), Some(mag(&truth)), 0.01);
    }
    let yaw0 = f.euler().yaw;
    assert!((yaw0 - deg(30.0)).abs() < deg(0.05));
    // A nearby magnet: field 1.6× stronger and pointing 60° off.
    let dist = UnitQuaternion::from_axis_angle(Vector3::z_axis(), deg(60.0)).unwrap();
    let mut detected = true;
    for i in 0..3000 {
        let m = dist.rotate(mag(&truth)) * 1.6;
        let fl = f.update(Vector3::zeros(), specific_force(&truth), Some(m), 0.01);
        // Corrections run on 0.1 s blocks: flagged from the first block end on (and the
        // heading is gated on the raw field from that same block).
        if i >= 10 {
            detected &= fl.contains(UpdateFlags::MAG_DISTURBED) && fl.contains(UpdateFlags::MAG_IGNORED);
        }
    }
    assert!(detected && f.internals().mag_disturbed);
    assert!(
        (f.euler().yaw - yaw0).abs() < deg(0.01),
        "{}",
        (f.euler().yaw - yaw0).to_degrees()
    );
    // Disturbance gone: undisturbed again, heading still right.
    for _ in 0..500 {
        f.update(Vector3::zeros(), specific_force(&truth), Some(mag(&truth)), 0.01);
    }
    assert!(!f.mag_disturbed());
    assert!((f.euler().yaw - deg(30.0)).abs() < deg(0.05));
}

#[test]
fn a_new_homogeneous_field_is_accepted_after_a_sustained_change_while_moving() {
    let dt = 0.01;
    let mut f = QuatAhrs::<f64>::new(Params::default(), dt);
    let mut q = UnitQuaternion::identity();
    for _ in 0..1000 {
        f.update(Vector3::zeros(), specific_force(&q), Some(mag(&q)), dt);
    }
    // A new room: 30 % weaker field (same direction). Rotate about the vertical at 40 °/s.
    let w = Vector3::new(0.0, 0.0, deg(40.0));
    let mut accepted_at = None;
    for i in 0..6000 {
        q = q.integrate(w, dt);
        f.update(w, specific_force(&q), Some(mag(&q) * 0.7), dt);
        if accepted_at.is_none() && i > 10 && !f.mag_disturbed() {
            accepted_at = Some(i as f64 * dt);
        }
    }
    let t = accepted_at.expect("new field never accepted");
    assert!((19.0..=25.0).contains(&t), "accepted after {t} s");
    assert!((f.internals().mag_ref_norm - 48.0 * 0.7).abs() < 0.5);
    assert!(err_deg(&f.quaternion(), &q) < 0.5);
}

#[test]
fn multi_rate_magnetometer_and_missing_accelerometer_samples() {
    // Gyro at 200 Hz, accelerometer on 3 samples out of 4, magnetometer at 10 Hz.
    let truth = EulerAngles::from_degrees(-40.0, 25.0, -100.0).to_quaternion();
    let p = Params {
        startup_time: 0.0,
        ..Params::default()
    };
    let dt = 0.005;
    let mut f = QuatAhrs::<f64>::new(p, dt);
    for i in 0..(60.0 / dt) as usize {
        f.update_gyro(Vector3::zeros(), dt);
        if i % 4 != 3 {
            f.update_acc(specific_force(&truth));
        }
        if i % 20 == 0 {
            f.update_mag(mag(&truth));
        }
    }
    assert!(
        err_deg(&f.quaternion(), &truth) < 0.2,
        "{}",
        err_deg(&f.quaternion(), &truth)
    );
}

#[test]
fn time_constants_do_not_depend_on_the_sample_rate() {
    // From a 20° heading error (no start-up), the heading converges with τ_mag: after τ_mag the
    // error is e^{-1} of the start, at 50 Hz and at 800 Hz alike.
    let truth = EulerAngles::from_degrees(0.0, 0.0, 20.0).to_quaternion();
    let run = |dt: f64| {
        let p = Params {
            startup_time: 0.0,
            tau_mag: 9.0,
            // The body is still: without this the rest time constant would apply.
            tau_mag_rest: -1.0,
            ..Params::default()
        };
        let mut f = QuatAhrs::<f64>::new(p, dt);
        // Align on a north-facing body first, then turn the body without telling the gyro.
        let north = UnitQuaternion::identity();
        for _ in 0..(2.0 / dt) as usize {
            f.update(Vector3::zeros(), specific_force(&north), Some(mag(&north)), dt);
        }
        for _ in 0..(9.0 / dt).round() as usize {
            f.update(Vector3::zeros(), specific_force(&truth), Some(mag(&truth)), dt);
        }
        f.euler().yaw.to_degrees()
    };
    let (slow, fast) = (run(0.02), run(0.00125));
    assert!((slow - fast).abs() < 0.2, "{slow} vs {fast}");
    // After one τ the remaining error is about 20°·e⁻¹ = 7.4° (the rest-time gate of the
    // disturbance detector does not apply: norm and dip are unchanged).
    assert!((20.0 - slow - 7.36).abs() < 0.5, "{slow}");
}

#[test]
fn euler_output_is_defined_at_gimbal_lock() {
    // Roll 0, pitch 90°, yaw 40°: at the lock yaw carries ψ − φ = 40°.
    let truth = EulerAngles::from_degrees(0.0, 90.0, 40.0).to_quaternion();
    let mut f = QuatAhrs::<f64>::new(Params::default(), 0.01);
    for _ in 0..500 {
        f.update(Vector3::zeros(), specific_force(&truth), Some(mag(&truth)), 0.01);
    }
    let e = f.euler();
    assert!(e.is_finite());
    assert!((e.pitch - deg(90.0)).abs() < deg(0.2), "{e:?}");
    // Yaw too, not only finiteness: near the lock only ψ − φ is defined.
    let yaw_minus_roll = archytas_math::wrap_pi(e.yaw - e.roll);
    assert!((yaw_minus_roll - deg(40.0)).abs() < deg(0.5), "{e:?}");
}

#[test]
fn f32_filter_tracks_like_f64() {
    let truth32 = EulerAngles::<f32>::from_degrees(10.0, -20.0, 75.0).to_quaternion();
    let truth64 = EulerAngles::<f64>::from_degrees(10.0, -20.0, 75.0).to_quaternion();
    let mut f = QuatAhrs::<f32>::new(Params::default(), 0.01);
    let mut g = QuatAhrs::<f64>::new(Params::default(), 0.01);
    let w32 = Vector3::new(0.01_f32, -0.02, 0.015);
    for _ in 0..20_000 {
        f.update(w32, specific_force(&truth32), Some(mag(&truth32)), 0.01);
        g.update(w32.cast(), specific_force(&truth64), Some(mag(&truth64)), 0.01);
    }
    let a = f.quaternion().cast::<f64>();
    assert!(err_deg(&a, &truth64) < 0.1, "{}", err_deg(&a, &truth64));
    assert!(err_deg(&a, &g.quaternion()) < 0.05);
    assert!((f.bias().0.cast::<f64>() - w32.cast()).norm() < deg(0.01));
}

#[test]
fn bad_samples_are_flagged_and_do_not_touch_the_state() {
    let truth = EulerAngles::from_degrees(10.0, 5.0, 60.0).to_quaternion();
    let mut f = QuatAhrs::<f64>::new(Params::default(), 0.01);
    for _ in 0..2000 {
        f.update(Vector3::zeros(), specific_force(&truth), Some(mag(&truth)), 0.01);
    }
    let before = f.quaternion();
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    assert!(f
        .update(Vector3::zeros(), specific_force(&truth), None, -1.0)
        .contains(UpdateFlags::DT_REJECTED));
    assert!(f
        .update(Vector3::zeros(), specific_force(&truth), None, 1e9)
        .contains(UpdateFlags::DT_REJECTED));
    assert!(f
        .update(nan, specific_force(&truth), None, 0.01)
        .contains(UpdateFlags::GYRO_REJECTED));
    let fl = f.update(Vector3::zeros(), Vector3::zeros(), Some(Vector3::zeros()), 0.01);
    assert!(fl.contains(UpdateFlags::ACCEL_REJECTED) && fl.contains(UpdateFlags::MAG_REJECTED));
    let fl = f.update(Vector3::new(1e6, 0.0, 0.0), specific_force(&truth), None, 0.001);
    assert!(fl.contains(UpdateFlags::GYRO_SATURATED));
    assert!(f.quaternion().quaternion().is_finite());
    // The saturated step turned the body by the clamped 35 rad/s · 1 ms; nothing else moved it.
    let back = f.quaternion().angle_to(&before).to_degrees();
    assert!((back - 2.0).abs() < 0.1, "{back}");
}
