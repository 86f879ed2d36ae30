//! ns per update of `archytas-dcm` (f32 and f64, 9D and 6D) next to `ahrs` Mahony and
//! `imu-fusion` (Fusion's AHRS) on the same realistic stream (`archytas_bench::stream`: 60 s at
//! 100 Hz with rest, rotations, linear-acceleration bursts, a magnetic disturbance, saturated
//! gyro samples). Each iteration runs a fresh filter over the whole stream; the throughput is
//! per sample, so criterion's time per element is the time per update. Inputs are converted to
//! each crate's units and types before timing (Fusion: °/s and g; `ahrs`: nalgebra vectors).

use std::hint::black_box;

use ahrs::{Ahrs, Mahony};
use archytas_bench::{stream, Sample, RATE_HZ};
use archytas_dcm::Dcm;
use archytas_math::{Estimator, Real};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use imu_fusion::{FusionAhrs, FusionAhrsSettings, FusionConvention, FusionVector};

const SECONDS: f64 = 60.0;
const SEED: u64 = 42;

fn dcm_pass<T: Real>(s: &[Sample<T>], nine_d: bool) -> [T; 4] {
    let mut f = Dcm::<T>::tuned();
    for x in s {
        f.update(x.gyro, x.accel, nine_d.then_some(x.mag), x.dt);
    }
    f.quaternion().to_array()
}

fn bench(c: &mut Criterion) {
    let s32 = stream::<f32>(SECONDS, SEED);
    let s64 = stream::<f64>(SECONDS, SEED);
    let n = s32.len() as u64;
    let dt = (1.0 / RATE_HZ) as f32;

    // `ahrs` takes nalgebra (0.34) vectors; the element type is inferred from the call.
    let nal: Vec<_> = s32
        .iter()
        .map(|x| (x.gyro_array().into(), x.accel_array().into(), x.mag_array().into()))
        .collect();
    // Fusion takes °/s and g.
    let deg = 180.0 / core::f32::consts::PI;
    let g = 1.0 / 9.80665f32;
    let fus: Vec<(FusionVector, FusionVector, FusionVector)> = s32
        .iter()
        .map(|x| {
            (
                FusionVector::new(x.gyro.x * deg, x.gyro.y * deg, x.gyro.z * deg),
                FusionVector::new(x.accel.x * g, x.accel.y * g, x.accel.z * g),
                FusionVector::new(x.mag.x, x.mag.y, x.mag.z),
            )
        })
        .collect();
    let fusion = || {
        let mut a = FusionAhrs::new();
        a.update_settings(FusionAhrsSettings {
            convention: FusionConvention::NED,
            gain: 0.5,
            gyr_range: 2000.0,
            acc_rejection: 10.0,
            mag_rejection: 10.0,
            recovery_trigger_period: (5.0 * RATE_HZ) as i32,
        });
        a
    };

    for nine_d in [true, false] {
        let mut grp = c.benchmark_group(if nine_d { "ahrs_9d" } else { "ahrs_6d" });
        grp.throughput(Throughput::Elements(n));
        grp.bench_function(BenchmarkId::new("archytas-dcm", "f32"), |b| {
            b.iter(|| dcm_pass(black_box(&s32), nine_d))
        });
        grp.bench_function(BenchmarkId::new("archytas-dcm", "f64"), |b| {
            b.iter(|| dcm_pass(black_box(&s64), nine_d))
        });
        grp.bench_function(BenchmarkId::new("ahrs-mahony", "f32"), |b| {
            b.iter(|| {
                let mut m = Mahony::new(dt, 0.5f32, 0.1f32);
                for (gy, ac, ma) in black_box(&nal) {
                    if nine_d {
                        let _ = black_box(m.update(gy, ac, ma));
                    } else {
                        let _ = black_box(m.update_imu(gy, ac));
                    }
                }
                m.quat
            })
        });
        grp.bench_function(BenchmarkId::new("imu-fusion", "f32"), |b| {
            b.iter(|| {
                let mut a = fusion();
                for (gy, ac, ma) in black_box(&fus) {
                    if nine_d {
                        a.update(*gy, *ac, *ma, dt);
                    } else {
                        a.update_no_mag(*gy, *ac, dt);
                    }
                }
                a.quaternion.w
            })
        });
        grp.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
