//! GPS flat-earth NED conversion against an exact ECEF transcription, the irregular-time GPS smoother, and the RTS
//! smoother against the batch least-squares solution.

use archytas_kalman::gps::{WGS84_A, WGS84_E2};
use archytas_kalman::{
    rts_smooth, Estimate, GeodeticOrigin, GpsConfig, GpsFix, GpsSmoother, KalmanError, KalmanFilter, RtsEntry,
};
use nalgebra::{Cholesky, Matrix1, Matrix1x2, Matrix2, SMatrix, SVector, Vector1, Vector2, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

fn ecef(lat_deg: f64, lon_deg: f64, h: f64) -> Vector3<f64> {
    let (phi, lam) = (lat_deg.to_radians(), lon_deg.to_radians());
    let n = WGS84_A / (1.0 - WGS84_E2 * phi.sin().powi(2)).sqrt();
    Vector3::new(
        (n + h) * phi.cos() * lam.cos(),
        (n + h) * phi.cos() * lam.sin(),
        (n * (1.0 - WGS84_E2) + h) * phi.sin(),
    )
}

/// Exact NED of a geodetic point in the tangent frame at the origin (through ECEF).
fn exact_ned(origin: (f64, f64, f64), p: (f64, f64, f64)) -> Vector3<f64> {
    let d = ecef(p.0, p.1, p.2) - ecef(origin.0, origin.1, origin.2);
    let (phi, lam) = (origin.0.to_radians(), origin.1.to_radians());
    let (sp, cp, sl, cl) = (phi.sin(), phi.cos(), lam.sin(), lam.cos());
    Vector3::new(
        -sp * cl * d.x - sp * sl * d.y + cp * d.z,
        -sl * d.x + cl * d.y,
        -cp * cl * d.x - cp * sl * d.y - sp * d.z,
    )
}

/// Geodetic point at roughly `north`, `east` metres from the origin (spherical inverse, for test placement only).
fn offset(origin: (f64, f64, f64), north: f64, east: f64) -> (f64, f64, f64) {
    let r = 6_371_000.0;
    let lat = origin.0 + (north / r).to_degrees();
    let lon = origin.1 + (east / (r * origin.0.to_radians().cos())).to_degrees();
    (lat, lon, origin.2)
}

#[test]
fn flat_earth_error_grows_as_d2_over_2r() {
    let o = (45.0, 7.0, 300.0);
    let origin = GeodeticOrigin::new(o.0, o.1, o.2).unwrap();
    for (d, bound_h, bound_v) in [(100.0, 1e-3, 1e-3), (1000.0, 0.1, 0.1), (10_000.0, 10.0, 10.0)] {
        let (mut worst_h, mut worst_v): (f64, f64) = (0.0, 0.0);
        for i in 0..16 {
            let a = i as f64 * core::f64::consts::TAU / 16.0;
            let p = offset(o, d * a.cos(), d * a.sin());
            let flat = origin.to_ned(p.0, p.1, p.2).unwrap();
            let exact = exact_ned(o, p);
            worst_h = worst_h.max(((flat - exact).xy()).norm());
            worst_v = worst_v.max((flat.z - exact.z).abs());
            // The down error is the drop of the surface below the tangent plane, d²/(2R), within 1 %.
            let dist = exact.xy().norm();
            let drop = dist * dist / (2.0 * 6_371_000.0);
            assert!(
                ((exact.z - flat.z) - drop).abs() < 0.01 * drop + 1e-6,
                "d {d}: {} vs {drop}",
                exact.z - flat.z
            );
        }
        let p = offset(o, d, 0.0);
        let north_only = (origin.to_ned(p.0, p.1, p.2).unwrap() - exact_ned(o, p)).xy().norm();
        println!("d = {d} m: horizontal error {worst_h:.4} m (due north {north_only:.4} m), vertical {worst_v:.4} m");
        assert!(worst_h < bound_h && worst_v < bound_v, "d {d}: {worst_h} {worst_v}");
    }
}

#[test]
fn ned_conversion_refuses_bad_fixes() {
    let origin = GeodeticOrigin::new(37.9_f64, 23.7, 50.0).unwrap();
    assert!(origin.to_ned(f64::NAN, 23.7, 50.0).is_none());
    assert!(origin.to_ned(37.9, f64::INFINITY, 50.0).is_none());
    assert!(origin.to_ned(90.0, 23.7, 50.0).is_none());
    assert!(GeodeticOrigin::new(-90.0, 0.0, 0.0).is_none());
    // Across the antimeridian the longitude difference wraps.
    let o = GeodeticOrigin::new(0.0_f64, 179.9999, 0.0).unwrap();
    let p = o.to_ned(0.0, -179.9999, 0.0).unwrap();
    assert!((p.y - 22.264).abs() < 0.01, "{p}");
    assert_eq!(origin.to_ned(37.9, 23.7, 50.0).unwrap(), Vector3::zeros());
}

fn fix_at(o: (f64, f64, f64), t: f64, north: f64, east: f64) -> GpsFix<f64> {
    // Exact inverse of the flat-earth map for placing fixes: use the origin's own conversion scale.
    let origin = GeodeticOrigin::new(o.0, o.1, o.2).unwrap();
    let unit_n = origin.to_ned(o.0 + 1e-3, o.1, o.2).unwrap().x / 1e-3;
    let lat = o.0 + north / unit_n;
    let unit_e = origin.to_ned(lat, o.1 + 1e-3, o.2).unwrap().y / 1e-3;
    GpsFix {
        t,
        lat_deg: lat,
        lon_deg: o.1 + east / unit_e,
        alt_m: o.2,
    }
}

#[test]
fn gps_smoother_tracks_irregular_fixes_with_honest_sigmas() {
    let o = (37.94, 23.65, 20.0);
    let mut rng = StdRng::seed_from_u64(99);
    let noise = Normal::new(0.0, 5.0).unwrap();
    let mut s = GpsSmoother::new(GpsConfig::default()).unwrap();
    let (vn, ve) = (12.0, -4.0);
    let mut t = 0.0;
    let (mut sq_raw, mut sq_filt, mut n) = (0.0, 0.0, 0.0);
    let mut last = None;
    for k in 0..400 {
        t += rng.random_range(0.3..2.0);
        let (tn, te) = (vn * t, ve * t);
        let (zn, ze) = (tn + noise.sample(&mut rng), te + noise.sample(&mut rng));
        let est = s.push(fix_at(o, t, zn, ze)).unwrap();
        if k == 0 {
            assert!(est.restarted);
            assert_eq!(s.origin().unwrap().lat_lon_alt().0, fix_at(o, t, zn, ze).lat_deg);
        }
        // NED relative to the first fix.
        let first = s.origin().unwrap().lat_lon_alt();
        let o_first = GeodeticOrigin::new(first.0, first.1, first.2).unwrap();
        let truth = o_first
            .to_ned(fix_at(o, t, tn, te).lat_deg, fix_at(o, t, tn, te).lon_deg, o.2)
            .unwrap();
        if k > 50 {
            sq_raw += (zn - tn).powi(2) + (ze - te).powi(2);
            sq_filt += (est.position - truth.xy()).norm_squared();
            n += 1.0;
            // Position within 4σ per axis.
            assert!(
                ((est.position - truth.xy()).abs() - est.position_sigma * 4.0).max() < 0.0,
                "{k}: {est:?}"
            );
            assert!(((est.velocity - Vector2::new(vn, ve)).abs() - est.velocity_sigma * 4.0).max() < 0.0);
        }
        last = Some(est);
    }
    let est = last.unwrap();
    let (rms_raw, rms_filt) = ((sq_raw / n).sqrt(), (sq_filt / n).sqrt());
    println!(
        "raw {rms_raw:.2} m, filtered {rms_filt:.2} m, σ {:?}, σv {:?}",
        est.position_sigma, est.velocity_sigma
    );
    assert!(rms_filt < 0.8 * rms_raw, "{rms_filt} vs {rms_raw}");
    // Honest: the per-axis RMS error matches the reported steady-state 1σ within 20 %.
    let per_axis = rms_filt / 2f64.sqrt();
    assert!(
        (per_axis / est.position_sigma.x - 1.0).abs() < 0.2,
        "{per_axis} vs σ {}",
        est.position_sigma.x
    );
    assert!(est.velocity_sigma.max() < 2.5 && est.position_sigma.max() < 5.0);
}

#[test]
fn gps_smoother_refuses_bad_fixes_and_gates_a_100_m_outlier() {
    let o = (51.5, -0.1, 10.0);
    let mut s = GpsSmoother::new(GpsConfig::default()).unwrap();
    for k in 0..30 {
        s.push(fix_at(o, k as f64, 10.0 * k as f64, 0.0)).unwrap();
    }
    let before = s;
    assert_eq!(s.push(fix_at(o, 29.0, 290.0, 0.0)), Err(KalmanError::InvalidTimeStep));
    assert_eq!(s.push(fix_at(o, 28.0, 290.0, 0.0)), Err(KalmanError::InvalidTimeStep));
    assert_eq!(
        s.push(GpsFix {
            t: 30.0,
            lat_deg: f64::NAN,
            lon_deg: 0.0,
            alt_m: 0.0
        }),
        Err(KalmanError::NonFiniteInput)
    );
    assert_eq!(
        s.push(GpsFix {
            t: f64::NAN,
            lat_deg: 51.5,
            lon_deg: 0.0,
            alt_m: 0.0
        }),
        Err(KalmanError::NonFiniteInput)
    );
    assert_eq!(s, before);
    let est = s.push(fix_at(o, 30.0, 300.0 + 100.0, 0.0)).unwrap();
    assert!(est.gated);
    assert!((est.position.x - 300.0).abs() < 2.0, "{est:?}");
    let est = s.push(fix_at(o, 31.0, 310.0, 0.0)).unwrap();
    assert!(!est.gated && (est.position.x - 310.0).abs() < 2.0);
    // A real jump (the vehicle was moved): after 5 rejected fixes the smoother restarts on the new track.
    let mut restarted = false;
    for k in 32..40 {
        let est = s.push(fix_at(o, k as f64, 10.0 * k as f64 + 500.0, 0.0)).unwrap();
        restarted |= est.restarted;
    }
    assert!(restarted);
    assert!((s.filter().state()[0] - (390.0 + 500.0)).abs() < 5.0);
}

/// 1-D constant-velocity model: the RTS smoother must equal the batch (full-information) solution.
#[test]
fn rts_equals_batch_least_squares() {
    const K: usize = 6;
    let dt: f64 = 0.5;
    let f = Matrix2::new(1.0, dt, 0.0, 1.0);
    let q = Matrix2::new(dt.powi(3) / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt) * 0.8;
    let h = Matrix1x2::new(1.0, 0.0);
    let r = Matrix1::new(0.25);
    let m0 = Vector2::new(0.5, 1.0);
    let p0 = Matrix2::new(4.0, 0.5, 0.5, 2.0);
    let zs = [0.3, 1.1, 1.2, f64::NAN, 2.9, 3.1]; // step 3 has no measurement

    let mut kf = KalmanFilter::new(m0, p0).unwrap();
    let mut entries = [RtsEntry {
        f,
        prior: kf.estimate(),
        filtered: kf.estimate(),
    }; K];
    for (k, z) in zs.iter().enumerate() {
        if k > 0 {
            kf.predict(&f, &q).unwrap();
        }
        entries[k].prior = kf.estimate();
        if z.is_finite() {
            kf.update(&Vector1::new(*z), &h, &r).unwrap();
        }
        entries[k].filtered = kf.estimate();
    }
    let mut smoothed = [Estimate {
        x: Vector2::zeros(),
        p: Matrix2::zeros(),
    }; K];
    rts_smooth(&entries, &mut smoothed).unwrap();

    // Batch: minimise |x0 − m0|²_P0⁻¹ + Σ |x_k − F x_{k−1}|²_Q⁻¹ + Σ |z_k − H x_k|²_R⁻¹ over all 12 unknowns.
    let mut info = SMatrix::<f64, 12, 12>::zeros();
    let mut eta = SVector::<f64, 12>::zeros();
    let p0i = p0.try_inverse().unwrap();
    let qi = q.try_inverse().unwrap();
    let ri = 1.0 / r[(0, 0)];
    let add = |info: &mut SMatrix<f64, 12, 12>, i: usize, j: usize, b: Matrix2<f64>| {
        let mut v = info.fixed_view_mut::<2, 2>(2 * i, 2 * j);
        v += b;
    };
    add(&mut info, 0, 0, p0i);
    eta.fixed_rows_mut::<2>(0).copy_from(&(p0i * m0));
    for k in 1..K {
        // (x_k − F x_{k−1})ᵀ Q⁻¹ (…): blocks [FᵀQ⁻¹F, −FᵀQ⁻¹; −Q⁻¹F, Q⁻¹].
        add(&mut info, k - 1, k - 1, f.transpose() * qi * f);
        add(&mut info, k - 1, k, -(f.transpose() * qi));
        add(&mut info, k, k - 1, -(qi * f));
        add(&mut info, k, k, qi);
    }
    for (k, z) in zs.iter().enumerate() {
        if z.is_finite() {
            add(&mut info, k, k, h.transpose() * h * ri);
            let mut e = eta.fixed_rows_mut::<2>(2 * k);
            e += h.transpose() * (z * ri);
        }
    }
    let chol = Cholesky::new(info).unwrap();
    let x_batch = chol.solve(&eta);
    let cov = chol.inverse();
    for (k, sm) in smoothed.iter().enumerate() {
        let xb = x_batch.fixed_rows::<2>(2 * k);
        let pb = cov.fixed_view::<2, 2>(2 * k, 2 * k);
        assert!((sm.x - xb).amax() < 1e-10, "x[{k}] {} vs {}", sm.x, xb);
        assert!((sm.p - pb).amax() < 1e-10, "P[{k}] {} vs {}", sm.p, pb);
    }
    // Smoothing changed the early estimates (the test is not comparing filtered with filtered).
    assert!((smoothed[0].x - entries[0].filtered.x).amax() > 0.05);
    assert_eq!(smoothed[K - 1], entries[K - 1].filtered);

    let mut short = [smoothed[0]; K - 1];
    assert_eq!(rts_smooth(&entries, &mut short), Err(KalmanError::LengthMismatch));
    assert_eq!(rts_smooth::<f64, 2>(&[], &mut []), Err(KalmanError::LengthMismatch));
}
