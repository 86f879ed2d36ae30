//! Allan deviation of synthetic white noise plus rate random walk recovers the injected
//! parameters.

use archytas_calib::allan::{log_spaced_clusters, noise_parameters, overlapping_adev};
use rand::{rngs::StdRng, SeedableRng};
use rand_distr::{Distribution, Normal};

#[test]
fn white_noise_plus_random_walk() {
    // 100 Hz for 2 h; ARW N = 2e-3 rad/√s (0.0069 °/√h·60), RRW K = 1e-4 rad/s/√s, bias 0.01 rad/s.
    let (tau0, n_arw, k_rrw) = (0.01, 2e-3, 1e-4);
    let n = 720_000;
    let mut rng = StdRng::seed_from_u64(952);
    let white = Normal::new(0.0, n_arw / f64::sqrt(tau0)).unwrap();
    let step = Normal::new(0.0, k_rrw * f64::sqrt(tau0)).unwrap();
    let mut b = 0.01;
    let rate: Vec<f64> = (0..n)
        .map(|_| {
            b += step.sample(&mut rng);
            b + white.sample(&mut rng)
        })
        .collect();
    let curve = overlapping_adev(&rate, tau0, &log_spaced_clusters(n, 10));
    assert!(curve.len() > 40);
    // Pure white noise at small τ: σ(τ) = N/√τ; at τ = 0.1 s, 2e-3/√0.1.
    let p01 = curve.iter().find(|p| (p.tau - 0.1).abs() < 1e-9).unwrap();
    assert!((p01.adev / (n_arw / 0.1f64.sqrt()) - 1.0).abs() < 0.02, "{p01:?}");
    let np = noise_parameters(&curve).unwrap();
    eprintln!("recovered: {np:?}");
    assert!((np.angle_random_walk / n_arw - 1.0).abs() < 0.05, "{np:?}");
    assert!((np.rate_random_walk / k_rrw - 1.0).abs() < 0.25, "{np:?}");
    // No flicker injected: the minimum is where σ² = N²/τ + K²τ/3 is smallest, τ* = √3·N/K ≈ 34.6 s,
    // σ_min = √(2NK/√3) = 6.2e-4 rad/s·… → B = σ_min/0.664.
    let sigma_min = (2.0 * n_arw * k_rrw / 3f64.sqrt()).sqrt();
    assert!(
        (np.bias_instability * 0.664 / sigma_min - 1.0).abs() < 0.15,
        "{np:?} vs {sigma_min}"
    );
    assert!(np.tau_min > 10.0 && np.tau_min < 120.0);
}

#[test]
fn bad_input_gives_no_curve() {
    assert!(overlapping_adev(&[1.0, f64::NAN, 2.0], 0.01, &[1]).is_empty());
    assert!(overlapping_adev(&[1.0, 2.0, 3.0], 0.0, &[1]).is_empty());
    assert!(overlapping_adev(&[1.0, 2.0], 0.01, &[2, 5]).is_empty());
    assert!(noise_parameters(&[]).is_none());
    assert_eq!(log_spaced_clusters(2, 10), Vec::<usize>::new());
    assert_eq!(log_spaced_clusters(45, 3), vec![1, 2, 4, 10, 21]);
    // Constant signal: zero deviation up to rounding; an exactly zero curve gives no parameters.
    let c = overlapping_adev(&[1.0; 100], 0.01, &[1, 2, 4]);
    assert!(c.len() == 3 && c.iter().all(|p| p.adev < 1e-12));
    let zero = overlapping_adev(&[0.0; 100], 0.01, &[1, 2, 4]);
    assert!(noise_parameters(&zero).is_none());
}
