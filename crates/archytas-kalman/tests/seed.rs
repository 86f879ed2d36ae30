//! The seed's filters against independent transcriptions and hand-derived values (seed §6).
#![allow(clippy::needless_range_loop)] // the transcription indexes like the MATLAB it copies

use archytas_kalman::{
    ca_transition, position_h, seed_transition, white_noise_jerk_q, Axis3, CaConfig, CovarianceUpdate, KalmanFilter,
    PositionFilter, ScalarKalman, ScalarPreset,
};
use archytas_math::Vector3;
use nalgebra::{Matrix2, SMatrix, Vector2};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// The fixed noisy track of the seed test: a curving path with σ = 10 m noise (the seed's "≈ 10 m GPS error").
fn noisy_track(n: usize) -> Vec<[f64; 2]> {
    let mut rng = StdRng::seed_from_u64(7);
    let noise = Normal::new(0.0, 10.0).unwrap();
    (0..n)
        .map(|k| {
            let t = k as f64;
            [
                3.0 * t + 0.02 * t * t + noise.sample(&mut rng),
                100.0 * (t / 20.0).sin() + noise.sample(&mut rng),
            ]
        })
        .collect()
}

type M6 = [[f64; 6]; 6];

fn mat_mul<const A: usize, const B: usize, const C: usize>(x: &[[f64; B]; A], y: &[[f64; C]; B]) -> [[f64; C]; A] {
    let mut out = [[0.0; C]; A];
    for i in 0..A {
        for j in 0..C {
            for k in 0..B {
                out[i][j] += x[i][k] * y[k][j];
            }
        }
    }
    out
}

fn transpose<const A: usize, const B: usize>(x: &[[f64; B]; A]) -> [[f64; A]; B] {
    let mut out = [[0.0; A]; B];
    for i in 0..A {
        for j in 0..B {
            out[j][i] = x[i][j];
        }
    }
    out
}

/// The seed's MATLAB function, transcribed line by line in plain array arithmetic (seed §6):
/// x = A x; P = A P A' + Q; S = H P H' + R; K = P H' inv(S); x = x + K (z − H x); P = P − K H P; y = H x.
/// Returns (y, x, P) after every measurement.
fn matlab_transcription(zs: &[[f64; 2]]) -> Vec<([f64; 2], [f64; 6], M6)> {
    let dt = 1.0;
    let a: M6 = [
        [1.0, 0.0, dt, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, dt, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, dt, 0.0],
        [0.0, 0.0, 0.0, 1.0, 0.0, dt],
        [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    ];
    let h: [[f64; 6]; 2] = [[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]];
    let mut q: M6 = [[0.0; 6]; 6];
    for (i, row) in q.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    let r = [[1000.0, 0.0], [0.0, 1000.0]];
    let mut x = [[0.0]; 6];
    let mut p: M6 = [[0.0; 6]; 6];
    let mut out = Vec::new();
    for z in zs {
        x = mat_mul(&a, &x);
        let apat = mat_mul(&mat_mul(&a, &p), &transpose(&a));
        for i in 0..6 {
            for j in 0..6 {
                p[i][j] = apat[i][j] + q[i][j];
            }
        }
        let hph = mat_mul(&mat_mul(&h, &p), &transpose(&h));
        let s = [
            [hph[0][0] + r[0][0], hph[0][1] + r[0][1]],
            [hph[1][0] + r[1][0], hph[1][1] + r[1][1]],
        ];
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        let s_inv = [[s[1][1] / det, -s[0][1] / det], [-s[1][0] / det, s[0][0] / det]];
        let k: [[f64; 2]; 6] = mat_mul(&mat_mul(&p, &transpose(&h)), &s_inv);
        let hx = mat_mul(&h, &x);
        let innov = [[z[0] - hx[0][0]], [z[1] - hx[1][0]]];
        let kinnov = mat_mul(&k, &innov);
        for i in 0..6 {
            x[i][0] += kinnov[i][0];
        }
        let khp = mat_mul(&mat_mul(&k, &h), &p);
        for i in 0..6 {
            for j in 0..6 {
                p[i][j] -= khp[i][j];
            }
        }
        let y = mat_mul(&h, &x);
        out.push((
            [y[0][0], y[1][0]],
            [x[0][0], x[1][0], x[2][0], x[3][0], x[4][0], x[5][0]],
            p,
        ));
    }
    out
}

#[test]
fn seed_matches_matlab_transcription() {
    let zs = noisy_track(300);
    let expected = matlab_transcription(&zs);
    let mut kf = PositionFilter::<f64>::seed();
    let mut max_err: f64 = 0.0;
    for (z, (y, x, p)) in zs.iter().zip(&expected) {
        let info = kf.step(Vector2::new(z[0], z[1])).unwrap();
        assert!(!info.gated);
        let out = kf.output();
        max_err = max_err.max((out.x - y[0]).abs()).max((out.y - y[1]).abs());
        for i in 0..6 {
            max_err = max_err.max((kf.state()[i] - x[i]).abs());
            for j in 0..6 {
                max_err = max_err.max((kf.covariance()[(i, j)] - p[i][j]).abs());
            }
        }
    }
    assert!(max_err < 1e-5, "max deviation from the MATLAB transcription {max_err}");
    // The comparison is not vacuous: the output really moved along the track.
    let (y_last, _, _) = expected.last().unwrap();
    assert!(y_last[0] > 1000.0, "{y_last:?}");
}

#[test]
fn seed_matches_matlab_transcription_in_f32() {
    let zs = noisy_track(300);
    let expected = matlab_transcription(&zs);
    let mut kf = PositionFilter::<f32>::seed();
    for (z, (y, _, _)) in zs.iter().zip(&expected) {
        kf.step(Vector2::new(z[0] as f32, z[1] as f32)).unwrap();
        let out = kf.output();
        let scale = 1.0 + y[0].abs().max(y[1].abs());
        assert!(((out.x as f64 - y[0]).abs() / scale) < 1e-4 && ((out.y as f64 - y[1]).abs() / scale) < 1e-4);
    }
}

#[test]
fn gain_is_n_by_m_not_m_by_m() {
    // Seed typo: the thesis calls K m×m; it is n×m. The type says 6×2; the first gain of the seed filter is
    // P⁻Hᵀ S⁻¹ with P⁻ = Q = I, S = I + 1000 I: K = [I₂/1001; 0].
    let mut kf = PositionFilter::<f64>::seed();
    let info = kf.step(Vector2::new(10.0, -20.0)).unwrap();
    let k: SMatrix<f64, 6, 2> = info.gain;
    assert_eq!((k.nrows(), k.ncols()), (6, 2));
    let expected = 1.0 / 1001.0;
    for i in 0..6 {
        for j in 0..2 {
            let e = if i == j { expected } else { 0.0 };
            assert!((k[(i, j)] - e).abs() < 1e-15, "K[{i},{j}] = {}", k[(i, j)]);
        }
    }
    assert!((kf.output().x - 10.0 / 1001.0).abs() < 1e-12);
}

#[test]
fn seed_transition_lacks_half_dt_squared_and_ca_has_it() {
    let dt = 0.4;
    let a = seed_transition::<f64>(dt);
    let f = ca_transition::<f64>(dt);
    for i in 0..6 {
        for j in 0..6 {
            let differs = (i, j) == (0, 4) || (i, j) == (1, 5);
            if differs {
                assert_eq!(a[(i, j)], 0.0);
                assert!((f[(i, j)] - 0.08).abs() < 1e-15);
            } else {
                assert_eq!(a[(i, j)], f[(i, j)], "({i},{j})");
            }
        }
    }
    assert_eq!(f[(0, 2)], dt);
    assert_eq!(f[(3, 5)], dt);
}

#[test]
fn white_noise_jerk_q_is_the_integral_of_the_continuous_model() {
    // Q = ∫₀^dt F(s) G q Gᵀ F(s)ᵀ ds, G injecting jerk into both acceleration states; Simpson with 2000 panels.
    let (dt, psd) = (0.7_f64, 0.3);
    let q = white_noise_jerk_q(dt, psd);
    let mut g = SMatrix::<f64, 6, 2>::zeros();
    g[(4, 0)] = 1.0;
    g[(5, 1)] = 1.0;
    let n = 2000;
    let h = dt / n as f64;
    let mut integral = SMatrix::<f64, 6, 6>::zeros();
    for i in 0..=n {
        let s = i as f64 * h;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let fs = ca_transition(s);
        integral += (fs * g * g.transpose() * fs.transpose()) * (psd * w * h / 3.0);
    }
    let err = (q - integral).amax();
    assert!(err < 1e-12, "{err}\n{q}\n{integral}");
    // A hand value: Q[x][x] = q dt⁵/20.
    assert!((q[(0, 0)] - psd * dt.powi(5) / 20.0).abs() < 1e-15);
    assert_eq!(q[(0, 1)], 0.0);
}

#[test]
fn ca_model_estimates_velocity_where_the_seed_model_is_half_a_step_off() {
    // Noise-free track with constant acceleration a = 2 m/s² along x, sampled at dt = 1 s.
    // The seed's model (no ½dt²) fits it with v_k = a (k + ½): its velocity is the mean over the *next* step, off
    // by a dt/2 = 1 m/s; the constant-acceleration model converges to the true v = a k.
    let a = 2.0;
    let mut seed = PositionFilter::<f64>::seed();
    let mut ca = PositionFilter::<f64>::new(CaConfig {
        position_sigma: 1.0,
        ..CaConfig::default()
    })
    .unwrap();
    let n = 400;
    for k in 1..=n {
        let t = k as f64;
        let z = Vector2::new(0.5 * a * t * t, 0.0);
        seed.step(z).unwrap();
        ca.step(z).unwrap();
    }
    let v_true = a * n as f64;
    let seed_v = seed.state()[2];
    let ca_v = ca.state()[2];
    assert!((ca_v - v_true).abs() < 1e-3, "ca v {ca_v} vs {v_true}");
    assert!(
        (seed_v - (v_true + a / 2.0)).abs() < 1e-3,
        "seed v {seed_v} vs {v_true}"
    );
    assert!((ca.state()[4] - a).abs() < 1e-4);
}

#[test]
fn scalar_filter_first_steps_by_hand() {
    // q = 4, r = 4, p = 1000, x = 0; z = 10 then 12.
    let mut f = ScalarKalman::preset(ScalarPreset::Moderate, 0.0_f64);
    let x1 = f.update(10.0).unwrap();
    // p = 1004, k = 1004/1008, x = 10·k, p = 4·1004/1008.
    assert!((f.k - 0.996_031_746).abs() < 1e-9);
    assert!((x1 - 9.960_317_46).abs() < 1e-8);
    assert!((f.p - 3.984_126_98).abs() < 1e-8);
    let x2 = f.update(12.0).unwrap();
    // p = 7.98413, k = 7.98413/11.98413 = 0.666225, x = 9.96032 + 0.666225·2.03968 = 11.31921.
    assert!((f.k - 0.666_225).abs() < 1e-6, "{}", f.k);
    assert!((x2 - 11.319_21).abs() < 1e-5, "{x2}");
}

#[test]
fn scalar_presets_converge_to_hand_derived_steady_gains() {
    // k∞ = p⁻/(p⁻ + r), p⁻ = (q + √(q² + 4qr))/2: q = r = 4 gives (√5 − 1)/2.
    let cases = [
        (ScalarPreset::NoSmoothing, 0.970_563),
        (ScalarPreset::Moderate, 0.618_034),
        (ScalarPreset::Smooth, 0.161_841),
    ];
    for (preset, k_expected) in cases {
        let mut f = ScalarKalman::preset(preset, 0.0_f32);
        for i in 0..200 {
            f.update((i % 7) as f32).unwrap();
        }
        assert!((f.k - k_expected).abs() < 1e-5, "{preset:?}: {}", f.k);
        assert!((f.steady_state_gain() - k_expected).abs() < 1e-5);
    }
}

#[test]
fn smooth_preset_reduces_noise_variance_by_k_over_2_minus_k() {
    // In steady state the filter is x ← x + k(z − x); on white noise of variance σ² the output variance is
    // k/(2 − k)·σ² = 0.0880 σ² for the q = 0.125 preset.
    let mut rng = StdRng::seed_from_u64(11);
    let noise = Normal::new(0.0, 2.0).unwrap();
    let mut f = ScalarKalman::preset(ScalarPreset::Smooth, 9.81_f64);
    let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
    for i in 0..200_000 {
        let x = f.update(9.81 + noise.sample(&mut rng)).unwrap() - 9.81;
        if i > 1000 {
            sum += x;
            sum2 += x * x;
            n += 1.0;
        }
    }
    let var = sum2 / n - (sum / n) * (sum / n);
    let k = 0.161_841;
    let expected = k / (2.0 - k) * 4.0;
    assert!((var / expected - 1.0).abs() < 0.03, "{var} vs {expected}");
}

#[test]
fn scalar_filter_refuses_bad_data_and_bad_settings() {
    let mut f = ScalarKalman::preset(ScalarPreset::Smooth, 1.0_f64);
    f.update(2.0).unwrap();
    let before = f;
    assert_eq!(f.update(f64::NAN), None);
    assert_eq!(f.update(f64::INFINITY), None);
    assert_eq!(f, before);
    assert!(ScalarKalman::new(1.0, 0.0, 0.0, 1.0).is_none());
    assert!(ScalarKalman::new(-1.0, 1.0, 0.0, 1.0).is_none());
    assert!(ScalarKalman::new(1.0, 1.0, f64::NAN, 1.0).is_none());

    let mut a = Axis3::preset(ScalarPreset::Moderate, Vector3::new(0.0_f32, 0.0, -9.81));
    let out = a.update(Vector3::new(1.0, 2.0, -9.0)).unwrap();
    assert!(out.x > 0.99 && out.y > 1.99 && out.z < -9.0);
    let before = a;
    assert_eq!(a.update(Vector3::new(1.0, f32::NAN, 0.0)), None);
    assert_eq!(a, before);
}

#[test]
fn decoupled_position_filter_equals_the_6_state_filter() {
    // PositionFilter runs two 3-state filters; the generic 6-state filter with the 6×6 matrices must agree.
    let zs = noisy_track(200);
    for (mut pf, form) in [
        (PositionFilter::<f64>::seed(), CovarianceUpdate::Short),
        (
            PositionFilter::<f64>::new(CaConfig {
                dt: 0.3,
                position_sigma: 4.0,
                ..CaConfig::default()
            })
            .unwrap(),
            CovarianceUpdate::Joseph,
        ),
    ] {
        let (f, q) = (pf.transition(), pf.process_noise());
        let r = Matrix2::identity() * pf.measurement_noise();
        let h = position_h::<f64>();
        let mut kf = KalmanFilter::new(pf.state(), pf.covariance())
            .unwrap()
            .with_covariance_update(form);
        let mut worst: f64 = 0.0;
        for z in &zs {
            let z = Vector2::new(z[0], z[1]);
            let a = pf.step(z).unwrap();
            kf.predict(&f, &q).unwrap();
            let b = kf.update(&z, &h, &r).unwrap();
            let scale = 1.0 + kf.covariance().amax().max(kf.state().amax());
            worst = worst.max((pf.state() - kf.state()).amax() / scale);
            worst = worst.max((pf.covariance() - kf.covariance()).amax() / scale);
            worst = worst
                .max((a.gain - b.gain).amax())
                .max((a.nis - b.nis).abs())
                .max((a.s - b.s).amax() / scale);
            worst = worst.max((a.innovation - b.innovation).amax() / scale);
        }
        assert!(worst < 1e-10, "{:?}: {worst}", pf.model());
    }
}
