//! Cost of the firmware-side accumulators (per sample) and of the host/MCU solve.
//!
//! ```text
//! cargo bench -p archytas-calib
//! ```

use archytas_calib::{MagAccumulator, MinMax, StillnessConfig, StillnessDetector};
use archytas_math::{UnitQuaternion, Vector3};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

/// 3000 magnetometer samples (µT, f32) of a board tumbling through every orientation, with a
/// hard iron of (25, −41, 13.5) µT and a mild soft iron.
fn samples() -> Vec<Vector3<f32>> {
    let field = Vector3::new(17.2, 0.0, 44.8);
    (0..3000)
        .map(|i| {
            let t = i as f64 * 0.01;
            let axis = Vector3::new(t.sin(), (0.7 * t).cos(), 0.4);
            let q = UnitQuaternion::from_axis_angle(axis, 2.3 * t).unwrap_or_default();
            let h = q.inverse_rotate(field);
            Vector3::new(
                1.1 * h.x + 0.05 * h.y + 25.0,
                0.05 * h.x + 0.92 * h.y - 41.0,
                1.03 * h.z + 13.5,
            )
            .cast()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let s = samples();
    let mut g = c.benchmark_group("calib");
    g.throughput(Throughput::Elements(s.len() as u64));
    g.bench_function("mag_accumulator_push_per_sample", |b| {
        b.iter(|| {
            let mut acc = MagAccumulator::new();
            for u in &s {
                acc.push(black_box(*u));
            }
            acc
        })
    });
    g.bench_function("min_max_push_per_sample", |b| {
        b.iter(|| {
            let mut mm = MinMax::<f32>::new();
            for u in &s {
                mm.push(black_box(*u));
            }
            mm
        })
    });
    g.bench_function("stillness_push_per_sample", |b| {
        b.iter(|| {
            let mut d = StillnessDetector::new(StillnessConfig::<f32>::si(50));
            let mut still = 0u32;
            for u in &s {
                if let Some(w) = d.push(black_box(*u), black_box(*u)) {
                    still += u32::from(w.still);
                }
            }
            still
        })
    });
    g.finish();
    let mut acc = MagAccumulator::new();
    s.iter().for_each(|u| {
        acc.push(*u);
    });
    c.bench_function("calib/mag_fit_solve", |b| b.iter(|| black_box(&acc).fit()));
}

criterion_group!(benches, bench);
criterion_main!(benches);
