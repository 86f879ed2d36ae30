//! The sensor error model against archytas-calib: Allan deviation recovers the configured noise
//! terms, the calibration fits recover the configured hard/soft iron and accelerometer errors.

use archytas_calib::allan::{log_spaced_clusters, noise_parameters, overlapping_adev};
use archytas_calib::{MagAccumulator, SixFace};
use archytas_math::{Matrix3, Vector3};
use archytas_sim::body::RigidBody;
use archytas_sim::environment::{GpsParams, TemperatureProfile};
use archytas_sim::presets;
use archytas_sim::sensor::{gauss_markov_avar, ErrorTerms, Terms};
use archytas_sim::trajectory::{FlightParams, Mode, Segment};
use archytas_sim::{Config, Imu, Sample, Simulator};

fn config<'a>(segments: &'a [Segment], imu: Imu, rate_hz: f64) -> Config<'a> {
    Config {
        mode: Mode::Kinematic,
        segments,
        scored: &[],
        body: RigidBody::new(0.5, [0.01, 0.01, 0.02, 0.0, 0.0, 0.0]).unwrap(),
        flight: FlightParams::default(),
        rate_hz,
        substeps: 1,
        imu,
        field_ned: Vector3::new(18.0, 1.0, 46.0),
        disturbances: &[],
        temperature: TemperatureProfile::default(),
        gps: GpsParams::default(),
        gps_outages: &[],
    }
}

fn run(cfg: Config<'_>, seed: u64) -> Vec<Sample> {
    let mut sim = Simulator::new(cfg, seed);
    std::iter::from_fn(|| sim.next_sample()).collect()
}

fn gyro_only(terms: ErrorTerms) -> Imu {
    let mut imu = presets::ideal();
    imu.gyro.terms = terms;
    imu
}

fn gyro_x_adev(samples: &[Sample], rate: f64) -> Vec<archytas_calib::allan::AllanPoint> {
    let x: Vec<f64> = samples.iter().map(|s| s.gyro.x).collect();
    overlapping_adev(&x, 1.0 / rate, &log_spaced_clusters(x.len(), 10))
}

#[test]
fn allan_recovers_table1_noise_density_and_bias_instability() {
    // Table 1 gyro, noise terms only (white noise and the Gauss–Markov short-term stability,
    // σ 5°/h, τ_c 300 s), still for 2 h at 50 Hz.
    let mut t = presets::table1().gyro.terms;
    t.bandwidth_hz = 0.0;
    let mut imu = gyro_only(t);
    imu.gyro.on = Terms::WHITE_NOISE | Terms::BIAS_INSTABILITY;
    let rate = 50.0;
    let seg = [Segment::Still { duration: 7200.0 }];
    let s = run(config(&seg, imu, rate), 11);
    // Only τ with at least 30 independent clusters (the long-τ tail is too noisy to read).
    let curve: Vec<_> = gyro_x_adev(&s, rate)
        .into_iter()
        .filter(|p| p.tau < 7200.0 / 30.0)
        .collect();
    let np = noise_parameters(&curve).unwrap();
    let n = t.noise_density;
    assert!(
        (np.angle_random_walk / n - 1.0).abs() < 0.10,
        "N {} vs {n}",
        np.angle_random_walk
    );
    // The model's own curve: white N²/τ plus the Gauss–Markov Allan variance; its minimum over
    // the same τ grid, divided by 0.664 as archytas-calib does, is the configured B.
    let model = |tau: f64| (n * n / tau + gauss_markov_avar(t.bias_instability, t.correlation_time_s, tau)).sqrt();
    let b_model = curve.iter().map(|p| model(p.tau)).fold(f64::INFINITY, f64::min) / 0.664;
    assert!(
        (np.bias_instability / b_model - 1.0).abs() < 0.10,
        "B {} vs {b_model}",
        np.bias_instability
    );
    // And the curve follows the model within 3 standard errors of an Allan deviation
    // estimate, ≈ 3/√(T/τ) (T/τ independent clusters).
    for p in &curve {
        let tol = 3.0 / (7200.0 / p.tau).sqrt();
        assert!(
            (p.adev / model(p.tau) - 1.0).abs() < tol,
            "τ {} {} vs {}",
            p.tau,
            p.adev,
            model(p.tau)
        );
    }
}

#[test]
fn allan_recovers_white_noise_and_rate_random_walk() {
    let (n, k) = (1e-3, 1e-4);
    let t = ErrorTerms {
        noise_density: n,
        random_walk: k,
        ..Default::default()
    };
    let rate = 50.0;
    let seg = [Segment::Still { duration: 20_000.0 }];
    let s = run(config(&seg, gyro_only(t), rate), 5);
    let np = noise_parameters(&gyro_x_adev(&s, rate)).unwrap();
    assert!(
        (np.angle_random_walk / n - 1.0).abs() < 0.10,
        "N {}",
        np.angle_random_walk
    );
    assert!(
        (np.rate_random_walk / k - 1.0).abs() < 0.10,
        "K {} slopes {:?}",
        np.rate_random_walk,
        np.slopes
    );
}

#[test]
fn allan_peak_recovers_gauss_markov_sigma() {
    // σ = 1e-3, τ_c = 20 s: the Allan deviation peaks at max_τ √(GM avar(τ)) ≈ 0.62 σ.
    let (sigma, tc) = (1e-3, 20.0);
    let t = ErrorTerms {
        bias_instability: sigma,
        correlation_time_s: tc,
        noise_density: 1e-5,
        ..Default::default()
    };
    let rate = 10.0;
    let seg = [Segment::Still { duration: 40_000.0 }];
    let s = run(config(&seg, gyro_only(t), rate), 8);
    let curve = gyro_x_adev(&s, rate);
    let peak = curve.iter().filter(|p| p.tau > 2.0).map(|p| p.adev).fold(0.0, f64::max);
    let unit_peak = (1..2000)
        .map(|i| gauss_markov_avar(1.0, tc, i as f64 * 0.1).sqrt())
        .fold(0.0, f64::max);
    let recovered = peak / unit_peak;
    assert!((unit_peak - 0.62).abs() < 0.01, "{unit_peak}");
    assert!((recovered / sigma - 1.0).abs() < 0.10, "σ {recovered}");
}

/// Segments that turn the sensor about many axes (for the magnetometer fit).
fn tumble() -> Vec<Segment> {
    let axes = [
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, -1.0, 1.0],
    ];
    axes.iter()
        .map(|&axis| Segment::Rotate {
            duration: 8.0,
            axis,
            angle_deg: 360.0,
        })
        .chain([Segment::Handheld {
            duration: 30.0,
            amplitude_deg: 40.0,
            frequency_hz: 0.3,
            translation_m: 0.0,
        }])
        .collect()
}

#[test]
fn ellipsoid_fit_recovers_hard_and_soft_iron() {
    let mut imu = presets::ideal();
    imu.hard_iron = Vector3::new(12.0, -30.0, 7.5);
    // Symmetric soft iron.
    let s = Matrix3::from_rows_array([[1.10, 0.04, -0.02], [0.04, 0.92, 0.03], [-0.02, 0.03, 1.00]]);
    imu.soft_iron = s;
    imu.mag.terms.noise_density = 0.02;
    let seg = tumble();
    let out = run(config(&seg, imu, 50.0), 3);
    let mut acc = MagAccumulator::new();
    for x in &out {
        acc.push(x.mag);
    }
    let fit = acc.fit().unwrap();
    let b = fit.calibration.offset;
    assert!((b - imu.hard_iron).norm() < 0.05, "hard iron {b:?}");
    // M S ∝ I (M has det 1): compare after scaling by the mean diagonal.
    let ms = fit.calibration.matrix * s;
    let k = ms.trace() / 3.0;
    let e = ms.scale(1.0 / k) - Matrix3::identity();
    let worst = e.m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(worst < 2e-3, "soft iron residual {worst:.2e}: {e:?}");
}

#[test]
fn six_face_fit_recovers_accelerometer_bias_scale_and_misalignment() {
    let mut imu = presets::ideal();
    imu.accel.terms = ErrorTerms {
        bias: [0.15, -0.08, 0.22],
        scale: [0.02, -0.015, 0.01],
        misalignment: [0.004, -0.003, 0.002, 0.005, -0.001, 0.003],
        noise_density: 0.002,
        ..Default::default()
    };
    // Six faces: z down, then 90° steps about x (y up, z up, y down), then about y (x up/down).
    let still = Segment::Still { duration: 4.0 };
    let rot = |axis: [f64; 3], a: f64| Segment::Rotate {
        duration: 2.0,
        axis,
        angle_deg: a,
    };
    let x = [1.0, 0.0, 0.0];
    let y = [0.0, 1.0, 0.0];
    let seg = [
        still,
        rot(x, 90.0),
        still,
        rot(x, 90.0),
        still,
        rot(x, 90.0),
        still,
        rot(x, 90.0),
        rot(y, 90.0),
        still,
        rot(y, 180.0),
        still,
    ];
    let out = run(config(&seg, imu, 50.0), 4);
    let mut six = SixFace::new();
    // One mean per still segment.
    let mut t0 = 0.0;
    for s in &seg {
        let d = s.duration(&FlightParams::default());
        if matches!(s, Segment::Still { .. }) {
            let rows: Vec<_> = out
                .iter()
                .filter(|r| r.truth.t > t0 + 0.5 && r.truth.t < t0 + d - 0.5)
                .collect();
            let mean = rows.iter().fold(Vector3::zeros(), |a, r| a + r.accel) * (1.0 / rows.len() as f64);
            six.push(mean);
        }
        t0 += d;
    }
    let fit = six.fit(archytas_math::STANDARD_GRAVITY).unwrap();
    assert_eq!(fit.faces, 0b11_1111);
    let b = fit.calibration.offset;
    assert!((b - Vector3::from(imu.accel.terms.bias)).norm() < 2e-3, "bias {b:?}");
    // C = diag(1 + s) T; the fit's M should be C⁻¹.
    let t = imu.accel.terms;
    let m = t.misalignment;
    let tm = Matrix3::from_rows_array([[1.0, m[0], m[1]], [m[2], 1.0, m[3]], [m[4], m[5], 1.0]]);
    let c = Matrix3::from_diagonal(Vector3::new(1.0 + t.scale[0], 1.0 + t.scale[1], 1.0 + t.scale[2])) * tm;
    let e = fit.calibration.matrix * c - Matrix3::identity();
    let worst = e.m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(worst < 2e-4, "M C − I: {worst:.2e} {e:?}");
}

#[test]
fn same_seed_same_samples_other_seed_differs() {
    let seg = [Segment::Handheld {
        duration: 5.0,
        amplitude_deg: 30.0,
        frequency_hz: 0.5,
        translation_m: 0.1,
    }];
    let cfg = config(&seg, presets::table1(), 100.0);
    let a = run(cfg, 9);
    let b = run(cfg, 9);
    let c = run(cfg, 10);
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(a.len(), 500);
}
