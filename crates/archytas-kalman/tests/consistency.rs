//! Statistical consistency (NEES/NIS), Joseph vs short covariance forms, and outlier gating.

use archytas_kalman::{
    ca_transition, position_h, white_noise_jerk_q, CaConfig, Confidence, CovarianceUpdate, Gate, KalmanError,
    KalmanFilter, PositionFilter,
};
use nalgebra::{Cholesky, Matrix1, Matrix1x2, Matrix2, SMatrix, SVector, Vector1, Vector2};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// Wilson–Hilferty approximation of the chi-square quantile with `k` degrees of freedom at standard-normal `z`.
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

fn normal_vec<const N: usize>(rng: &mut StdRng) -> SVector<f64, N> {
    SVector::from_fn(|_, _| StandardNormal.sample(rng))
}

#[test]
fn wilson_hilferty_matches_the_gate_table() {
    // Sanity of the test helper against the tabulated quantiles (WH is accurate to ~1 % at low dof).
    for dof in 1..=6 {
        let wh = chi2_quantile(dof as f64, 1.644_854);
        let table = archytas_kalman::chi_square_quantile(dof, Confidence::P95).unwrap();
        assert!((wh / table - 1.0).abs() < 0.03, "dof {dof}: {wh} vs {table}");
    }
}

/// Standard-normal quantile z with P(Z > z) = `p`, by bisection on the complementary error function (libm).
fn normal_upper_quantile(p: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, 40.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if 0.5 * libm::erfc(mid / 2f64.sqrt()) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Probability that a consistent filter fails [`monte_carlo_check`] (all runs, steps and both statistics).
const FALSE_ALARM: f64 = 1e-6;

/// Monte Carlo NEES/NIS check of the 6-state constant-acceleration filter with one seed.
///
/// Constant-acceleration tracks are simulated from the filter's own model: x₀ ~ N(x̂₀, P₀), w ~ N(0, Q),
/// v ~ N(0, R). At each step k the run average of the NEES times `runs` is χ²(runs·6) for a consistent filter
/// (the runs are independent), and that of the NIS χ²(runs·2). Every one of the 2·steps per-step averages must lie in
/// its two-sided interval at level α = FALSE_ALARM / (2·steps): by the union bound (which needs no independence
/// between steps, whose errors are correlated) a consistent filter fails with probability at most FALSE_ALARM.
/// The quantiles are Wilson–Hilferty's (relative error ≈ 10⁻³ at 600 dof, well inside the interval's width).
/// The filter is given `r_belief`·R (1: the true model). Returns the per-step averages' extremes, or what failed.
fn monte_carlo_check(seed: u64, r_belief: f64) -> Result<[(f64, f64); 2], String> {
    let (dt, psd, sigma) = (0.5, 0.5, 3.0);
    let f = ca_transition::<f64>(dt);
    let q = white_noise_jerk_q::<f64>(dt, psd);
    let h = position_h::<f64>();
    let r = Matrix2::identity() * (sigma * sigma * r_belief);
    let p0 = SMatrix::<f64, 6, 6>::from_diagonal(&SVector::from([100.0, 100.0, 4.0, 4.0, 1.0, 1.0]));
    let lq = Cholesky::new(q).unwrap().l();
    let lp0 = Cholesky::new(p0).unwrap().l();
    let (runs, steps) = (100, 80);
    let mut nees = vec![0.0; steps];
    let mut nis = vec![0.0; steps];
    let mut rng = StdRng::seed_from_u64(seed);
    for _ in 0..runs {
        let x_hat0 = SVector::<f64, 6>::from([10.0, -5.0, 1.0, 2.0, 0.0, 0.1]);
        let mut truth = x_hat0 + lp0 * normal_vec::<6>(&mut rng);
        let mut kf = KalmanFilter::new(x_hat0, p0).unwrap();
        for k in 0..steps {
            truth = f * truth + lq * normal_vec::<6>(&mut rng);
            let z = h * truth + normal_vec::<2>(&mut rng) * sigma;
            kf.predict(&f, &q).unwrap();
            let info = kf.update(&z, &h, &r).unwrap();
            let e = truth - kf.state();
            nees[k] += e.dot(&(kf.covariance().try_inverse().unwrap() * e)) / runs as f64;
            nis[k] += info.nis / runs as f64;
        }
    }
    let alpha = FALSE_ALARM / (2 * steps) as f64;
    let z = normal_upper_quantile(alpha / 2.0);
    let mut extremes = [(0.0, 0.0); 2];
    for (i, (name, avg, n)) in [("NEES", &nees, 6.0), ("NIS", &nis, 2.0)].into_iter().enumerate() {
        let dof = runs as f64 * n;
        let lo = chi2_quantile(dof, -z) / runs as f64;
        let hi = chi2_quantile(dof, z) / runs as f64;
        let min = avg.iter().copied().fold(f64::INFINITY, f64::min);
        let max = avg.iter().copied().fold(0.0, f64::max);
        if min < lo || max > hi {
            return Err(format!(
                "seed {seed}: {name} per-step averages span [{min:.3}, {max:.3}], bound [{lo:.3}, {hi:.3}]"
            ));
        }
        extremes[i] = (min, max);
    }
    Ok(extremes)
}

#[test]
fn monte_carlo_nees_and_nis_are_consistent() {
    // Seeds: ARCHYTAS_MC_SEEDS=K checks seeds 0..K (e.g. 100), else one fixed seed.
    let seeds: Vec<u64> = match std::env::var("ARCHYTAS_MC_SEEDS") {
        Ok(k) => (0..k.parse::<u64>().expect("ARCHYTAS_MC_SEEDS is a count")).collect(),
        Err(_) => vec![2013],
    };
    for seed in seeds {
        let [(nees_lo, nees_hi), (nis_lo, nis_hi)] = monte_carlo_check(seed, 1.0).unwrap();
        println!("seed {seed}: NEES in [{nees_lo:.3}, {nees_hi:.3}] (6), NIS in [{nis_lo:.3}, {nis_hi:.3}] (2)");
    }
}

#[test]
fn monte_carlo_check_rejects_a_filter_that_believes_r_is_halved() {
    // The check's power: with the filter's R at half the true R (σ 2.1 m instead of 3 m) it fails on every seed
    // tried, although its false-alarm probability is 10⁻⁶. z for α = 10⁻⁶/160/2 is 5.81.
    let z = normal_upper_quantile(FALSE_ALARM / 160.0 / 2.0);
    assert!((z - 5.81).abs() < 0.01, "z = {z}");
    for seed in [2013, 1, 2] {
        let err = monte_carlo_check(seed, 0.5).unwrap_err();
        println!("{err}");
    }
}

#[test]
fn monte_carlo_detects_a_mis_tuned_filter() {
    // The same check fails when the filter believes R is 10× too small: the check can fail.
    let (dt, psd, sigma) = (0.5, 0.5, 3.0);
    let f = ca_transition::<f64>(dt);
    let q = white_noise_jerk_q::<f64>(dt, psd);
    let h = position_h::<f64>();
    let r_wrong = Matrix2::identity() * (sigma * sigma / 10.0);
    let lq = Cholesky::new(q).unwrap().l();
    let mut rng = StdRng::seed_from_u64(5);
    let mut nis = 0.0;
    let (runs, steps) = (50, 60);
    for _ in 0..runs {
        let mut truth = SVector::<f64, 6>::zeros();
        let mut kf = KalmanFilter::new(SVector::zeros(), SMatrix::identity() * 1e-9).unwrap();
        for _ in 0..steps {
            truth = f * truth + lq * normal_vec::<6>(&mut rng);
            let z = h * truth + normal_vec::<2>(&mut rng) * sigma;
            kf.predict(&f, &q).unwrap();
            nis += kf.update(&z, &h, &r_wrong).unwrap().nis / (runs * steps) as f64;
        }
    }
    let hi = chi2_quantile(runs as f64 * 2.0, 1.959_964) / runs as f64;
    assert!(nis > 2.0 * hi, "NIS {nis} should be far above {hi}");
}

fn random_run(form: CovarianceUpdate, seed: u64) -> Vec<(SVector<f64, 6>, SMatrix<f64, 6, 6>)> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut kf = PositionFilter::<f64>::new(CaConfig {
        dt: 0.2,
        covariance_update: form,
        ..CaConfig::default()
    })
    .unwrap();
    (0..200)
        .map(|k| {
            let t = k as f64 * 0.2;
            let z = Vector2::new(5.0 * t, 2.0 * t * t) + normal_vec::<2>(&mut rng) * 5.0;
            kf.step(z).unwrap();
            (kf.state(), kf.covariance())
        })
        .collect()
}

#[test]
fn joseph_and_short_forms_agree_when_well_conditioned() {
    let joseph = random_run(CovarianceUpdate::Joseph, 3);
    let short = random_run(CovarianceUpdate::Short, 3);
    let mut worst: f64 = 0.0;
    for ((xj, pj), (xs, ps)) in joseph.iter().zip(&short) {
        worst = worst.max((xj - xs).amax() / (1.0 + xj.amax()));
        worst = worst.max((pj - ps).amax() / pj.amax());
    }
    assert!(worst < 1e-9, "relative difference {worst}");
}

/// 2-state constant-velocity model in f32, huge prior (10⁶ m²), very precise position measurements (R = 10⁻⁶ m²).
fn ill_conditioned(form: CovarianceUpdate) -> (Result<(), KalmanError>, bool, Matrix2<f32>) {
    let mut kf = KalmanFilter::<f32, 2>::new(Vector2::zeros(), Matrix2::identity() * 1e6)
        .unwrap()
        .with_covariance_update(form);
    let f = Matrix2::new(1.0, 1.0, 0.0, 1.0);
    let qv = 1e-6;
    let q = Matrix2::new(qv / 3.0, qv / 2.0, qv / 2.0, qv);
    let h = Matrix1x2::new(1.0, 0.0);
    let r = Matrix1::new(1e-6);
    let mut diag_positive = true;
    for k in 0..200 {
        let step = kf
            .predict(&f, &q)
            .and_then(|_| kf.update(&Vector1::new(0.5 * k as f32), &h, &r).map(|_| ()));
        if step.is_err() {
            return (step, diag_positive, *kf.covariance());
        }
        diag_positive &= kf.covariance()[(0, 0)] > 0.0 && kf.covariance()[(1, 1)] > 0.0;
    }
    (Ok(()), diag_positive, *kf.covariance())
}

#[test]
fn joseph_form_stays_positive_definite_where_the_short_form_breaks() {
    let (result, diag_positive, p) = ill_conditioned(CovarianceUpdate::Joseph);
    assert_eq!(result, Ok(()));
    assert!(diag_positive);
    assert!(Cholesky::new(p).is_some(), "Joseph P not PD: {p}");
    let (result, diag_positive, p) = ill_conditioned(CovarianceUpdate::Short);
    assert!(
        result == Err(KalmanError::NotPositiveDefinite) || !diag_positive,
        "short form survived: {p}"
    );
}

#[test]
fn gate_rejects_a_100_m_gps_outlier_without_a_jump() {
    let gate = Gate::chi_square(2, Confidence::P99).unwrap();
    let run = |use_gate: bool| {
        let mut rng = StdRng::seed_from_u64(17);
        let mut kf = PositionFilter::<f64>::new(CaConfig {
            position_sigma: 3.0,
            ..CaConfig::default()
        })
        .unwrap();
        let mut jump: f64 = 0.0;
        let mut gated_steps = Vec::new();
        for k in 0..120 {
            let t = k as f64;
            let mut z = Vector2::new(8.0 * t, 3.0 * t) + normal_vec::<2>(&mut rng) * 3.0;
            if k == 80 {
                z.x += 100.0;
            }
            kf.predict().unwrap();
            let predicted = kf.output();
            let info = kf.update(z, use_gate.then_some(gate)).unwrap();
            if info.gated {
                gated_steps.push(k);
                assert_eq!(kf.output(), predicted);
            }
            if k == 80 {
                jump = (kf.output() - Vector2::new(8.0 * t, 3.0 * t)).norm();
            }
        }
        (jump, gated_steps)
    };
    let (jump, gated) = run(true);
    assert_eq!(gated, vec![80]);
    assert!(jump < 5.0, "estimate error at the outlier {jump} m");
    let (jump_ungated, _) = run(false);
    assert!(
        jump_ungated > 20.0,
        "without the gate the outlier pulls {jump_ungated} m"
    );
}

#[test]
fn failed_update_leaves_the_state_untouched() {
    let mut kf = KalmanFilter::<f64, 2>::new(Vector2::new(1.0, 2.0), Matrix2::zeros()).unwrap();
    let before = kf;
    // S = H 0 Hᵀ + 0 = 0: not positive definite.
    let err = kf.update(&Vector1::new(3.0), &Matrix1x2::new(1.0, 0.0), &Matrix1::new(0.0));
    assert_eq!(err, Err(KalmanError::NotPositiveDefinite));
    let err = kf.update(&Vector1::new(3.0), &Matrix1x2::new(1.0, 0.0), &Matrix1::new(-1.0));
    assert_eq!(err, Err(KalmanError::NotPositiveDefinite));
    assert_eq!(kf, before);
    // F P Fᵀ overflows.
    let mut kf = KalmanFilter::<f64, 2>::new(Vector2::new(1.0, 2.0), Matrix2::identity()).unwrap();
    let before = kf;
    let err = kf.predict(&(Matrix2::identity() * 1e200), &Matrix2::identity());
    assert_eq!(err, Err(KalmanError::NonFiniteResult));
    assert_eq!(kf, before);
}

#[test]
fn position_filter_refuses_non_finite_fixes_and_bad_settings() {
    let mut kf = PositionFilter::<f32>::default();
    kf.step(Vector2::new(1.0, 2.0)).unwrap();
    let before = kf;
    for z in [
        Vector2::new(f32::NAN, 0.0),
        Vector2::new(0.0, f32::INFINITY),
        Vector2::new(f32::NEG_INFINITY, 0.0),
    ] {
        assert_eq!(kf.step(z), Err(KalmanError::NonFiniteInput));
        assert_eq!(kf.update(z, None), Err(KalmanError::NonFiniteInput));
        assert_eq!(kf, before);
    }
    assert_eq!(kf.predict_dt(0.0), Err(KalmanError::InvalidTimeStep));
    assert_eq!(kf.predict_dt(f32::NAN), Err(KalmanError::InvalidTimeStep));
    assert_eq!(kf.set_measurement_noise(-1.0), Err(KalmanError::InvalidParameter));
    assert_eq!(kf, before);
    assert!(PositionFilter::<f64>::new(CaConfig {
        jerk_psd: 0.0,
        ..CaConfig::default()
    })
    .is_err());
    assert!(PositionFilter::<f64>::new(CaConfig {
        dt: -1.0,
        ..CaConfig::default()
    })
    .is_err());
}
