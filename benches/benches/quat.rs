//! ns per update of `archytas-quat` next to `imu-fusion` (Fusion v1.2 port), `ahrs` Madgwick and
//! `vqf-rs`, on the same 60 s / 100 Hz stream (`archytas_bench::stream`), 9D and 6D, f32 and f64.
//! Every filter's attitude is read after each update. Peers get their own units (imu-fusion: °/s
//! and g, converted before timing).

use std::hint::black_box;

use archytas_bench::{stream, Sample, RATE_HZ};
use archytas_math::{Estimator, Real, Vector3};
use archytas_quat::{Params, QuatAhrs};
use criterion::{criterion_group, BenchmarkId, Criterion, Throughput};
use nalgebra034 as na;

const SECONDS: f64 = 60.0;

fn ours<T: Real>(c: &mut Criterion, group: &str, data: &[Sample<T>], with_mag: bool) {
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(data.len() as u64));
    let mut f = QuatAhrs::<T>::new(Params::default(), T::lit(1.0 / RATE_HZ));
    g.bench_function(BenchmarkId::new("archytas-quat", ""), |b| {
        b.iter(|| {
            for s in data {
                let m = if with_mag { Some(s.mag) } else { None };
                black_box(f.update(black_box(s.gyro), black_box(s.accel), black_box(m), s.dt));
                black_box(f.quaternion());
            }
        })
    });
    g.finish();
}

fn peers_f32(c: &mut Criterion, group: &str, data: &[Sample<f32>], with_mag: bool) {
    use imu_fusion::{FusionAhrs, FusionAhrsSettings, FusionConvention, FusionVector};
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(data.len() as u64));
    // imu-fusion: °/s and g, NED, the settings of Fusion's own example.
    let fv: Vec<(FusionVector, FusionVector, FusionVector, f32)> = data
        .iter()
        .map(|s| {
            let w = s.gyro * (180.0 / core::f32::consts::PI);
            let a = s.accel / -9.80665; // Fusion wants "gravity" (−specific force) in g
            (
                FusionVector::new(w.x, w.y, w.z),
                FusionVector::new(a.x, a.y, a.z),
                FusionVector::new(s.mag.x, s.mag.y, s.mag.z),
                s.dt,
            )
        })
        .collect();
    let mut settings = FusionAhrsSettings::new();
    settings.convention = FusionConvention::NED;
    settings.gain = 0.5;
    settings.gyr_range = 2000.0;
    settings.acc_rejection = 10.0;
    settings.mag_rejection = 10.0;
    settings.recovery_trigger_period = 5 * RATE_HZ as i32;
    let mut ahrs = FusionAhrs::new();
    ahrs.update_settings(settings);
    g.bench_function(BenchmarkId::new("imu-fusion FusionAhrs", ""), |b| {
        b.iter(|| {
            for &(w, a, m, dt) in &fv {
                if with_mag {
                    ahrs.update(black_box(w), black_box(a), black_box(m), dt);
                } else {
                    ahrs.update_no_mag(black_box(w), black_box(a), dt);
                }
                black_box(ahrs.quaternion);
            }
        })
    });
    madgwick::<f32>(&mut g, data, with_mag);
    g.finish();
}

fn madgwick<T: Real + na::RealField + Copy>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    data: &[Sample<T>],
    with_mag: bool,
) {
    use ahrs::{Ahrs, Madgwick};
    let v = |x: Vector3<T>| na::Vector3::new(x.x, x.y, x.z);
    let nv: Vec<_> = data.iter().map(|s| (v(s.gyro), v(s.accel), v(s.mag))).collect();
    let mut m = Madgwick::new(T::lit(1.0 / RATE_HZ), T::lit(0.1));
    g.bench_function(BenchmarkId::new("ahrs Madgwick", ""), |b| {
        b.iter(|| {
            for (w, a, h) in &nv {
                let r = if with_mag {
                    m.update(black_box(w), black_box(a), black_box(h)).copied()
                } else {
                    m.update_imu(black_box(w), black_box(a)).copied()
                };
                let _ = black_box(r);
            }
        })
    });
}

fn peers_f64(c: &mut Criterion, group: &str, data: &[Sample<f64>], with_mag: bool) {
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(data.len() as u64));
    madgwick::<f64>(&mut g, data, with_mag);
    // vqf-rs (f64 build): rad/s, m/s², its own time steps.
    let arr: Vec<_> = data
        .iter()
        .map(|s| (s.gyro_array(), s.accel_array(), s.mag_array()))
        .collect();
    let mut v = vqf_rs::VQF::new(1.0 / RATE_HZ, None, None, None);
    g.bench_function(BenchmarkId::new("vqf-rs", ""), |b| {
        b.iter(|| {
            for &(w, a, m) in &arr {
                v.update(
                    black_box(w),
                    black_box(a),
                    if with_mag { Some(black_box(m)) } else { None },
                );
                black_box(if with_mag { v.quat_9d() } else { v.quat_6d() });
            }
        })
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    let d32 = stream::<f32>(SECONDS, 1);
    let d64 = stream::<f64>(SECONDS, 1);
    ours(c, "9D f32", &d32, true);
    peers_f32(c, "9D f32", &d32, true);
    ours(c, "9D f64", &d64, true);
    peers_f64(c, "9D f64", &d64, true);
    ours(c, "6D f32", &d32, false);
    peers_f32(c, "6D f32", &d32, false);
    ours(c, "6D f64", &d64, false);
    peers_f64(c, "6D f64", &d64, false);
}

/// Contention-robust check for a shared, loaded machine: every filter in turn, one pass over the
/// stream each, repeated; the minimum pass time per filter. Run with `QUAT_MIN_OF=200 cargo bench
/// -p archytas-bench --bench quat`.
fn min_of(reps: usize) {
    use std::time::Instant;
    type Pass<'a> = Box<dyn FnMut() + 'a>;
    let d32 = stream::<f32>(SECONDS, 1);
    let d64 = stream::<f64>(SECONDS, 1);
    let n = d32.len() as f64;
    let mut names = Vec::new();
    let mut passes: Vec<Pass> = Vec::new();
    for with_mag in [true, false] {
        let tag = if with_mag { "9D" } else { "6D" };
        let mut q32 = QuatAhrs::<f32>::new(Params::default(), 0.01);
        let d = &d32;
        names.push(format!("{tag} f32 archytas-quat"));
        passes.push(Box::new(move || {
            for s in d {
                black_box(q32.update(black_box(s.gyro), black_box(s.accel), with_mag.then_some(s.mag), s.dt));
                black_box(q32.quaternion());
            }
        }));
        let mut q64 = QuatAhrs::<f64>::new(Params::default(), 0.01);
        let d = &d64;
        names.push(format!("{tag} f64 archytas-quat"));
        passes.push(Box::new(move || {
            for s in d {
                black_box(q64.update(black_box(s.gyro), black_box(s.accel), with_mag.then_some(s.mag), s.dt));
                black_box(q64.quaternion());
            }
        }));
        use imu_fusion::{FusionAhrs, FusionAhrsSettings, FusionConvention, FusionVector};
        let fv: Vec<(FusionVector, FusionVector, FusionVector, f32)> = d32
            .iter()
            .map(|s| {
                let w = s.gyro * (180.0 / core::f32::consts::PI);
                let a = s.accel / -9.80665;
                (
                    FusionVector::new(w.x, w.y, w.z),
                    FusionVector::new(a.x, a.y, a.z),
                    FusionVector::new(s.mag.x, s.mag.y, s.mag.z),
                    s.dt,
                )
            })
            .collect();
        let mut settings = FusionAhrsSettings::new();
        settings.convention = FusionConvention::NED;
        settings.gain = 0.5;
        settings.gyr_range = 2000.0;
        settings.acc_rejection = 10.0;
        settings.mag_rejection = 10.0;
        settings.recovery_trigger_period = 5 * RATE_HZ as i32;
        let mut ahrs = FusionAhrs::new();
        ahrs.update_settings(settings);
        names.push(format!("{tag} f32 imu-fusion FusionAhrs"));
        passes.push(Box::new(move || {
            for &(w, a, m, dt) in &fv {
                if with_mag {
                    ahrs.update(black_box(w), black_box(a), black_box(m), dt);
                } else {
                    ahrs.update_no_mag(black_box(w), black_box(a), dt);
                }
                black_box(ahrs.quaternion);
            }
        }));
        let arr: Vec<_> = d64
            .iter()
            .map(|s| (s.gyro_array(), s.accel_array(), s.mag_array()))
            .collect();
        let mut v = vqf_rs::VQF::new(1.0 / RATE_HZ, None, None, None);
        names.push(format!("{tag} f64 vqf-rs"));
        passes.push(Box::new(move || {
            for &(w, a, m) in &arr {
                v.update(
                    black_box(w),
                    black_box(a),
                    if with_mag { Some(black_box(m)) } else { None },
                );
                black_box(if with_mag { v.quat_9d() } else { v.quat_6d() });
            }
        }));
    }
    let mut best = vec![f64::INFINITY; passes.len()];
    for _ in 0..reps {
        for (i, p) in passes.iter_mut().enumerate() {
            let t = Instant::now();
            p();
            best[i] = best[i].min(t.elapsed().as_nanos() as f64 / n);
        }
    }
    for (name, b) in names.iter().zip(best) {
        println!("{name:32} {b:7.1} ns/update (min of {reps})");
    }
}

criterion_group!(benches, bench);

fn main() {
    if let Some(reps) = std::env::var("QUAT_MIN_OF").ok().and_then(|v| v.parse().ok()) {
        min_of(reps);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
