//! Runs the filter over a synthetic 100 Hz stream for profiling (`perf stat`, `perf record`):
//! `spin REPS PERIOD FLAGS` with FLAGS a subset of "nobias", "nomag", "norest".
use archytas_math::{Estimator, UnitQuaternion, Vector3};
use archytas_quat::{Params, QuatAhrs};
use std::hint::black_box;

fn main() {
    let dt = 0.01_f32;
    let mut q = UnitQuaternion::<f32>::identity();
    let mut data = Vec::new();
    for i in 0..6000 {
        let t = i as f32 * dt;
        let w = Vector3::new(0.5 * (0.3 * t).sin(), 0.4 * (0.2 * t).cos(), 0.3);
        q = q.integrate(w, dt);
        let a = q.inverse_rotate(Vector3::new(0.0, 0.0, -9.81));
        let m = q.inverse_rotate(Vector3::new(20.0, 0.0, 44.0));
        data.push((w + Vector3::new(0.01, -0.02, 0.015), a, m));
    }
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(500);
    let period: f32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.1);
    let flags = args.get(3).cloned().unwrap_or_default();
    let p = Params {
        correction_period: period,
        motion_bias: !flags.contains("nobias"),
        rest_bias: !flags.contains("norest"),
        ..Params::default()
    };
    let with_mag = !flags.contains("nomag");
    let mut f = QuatAhrs::<f32>::new(p, dt);
    let t0 = std::time::Instant::now();
    for _ in 0..n {
        for &(w, a, m) in &data {
            black_box(f.update(w, a, with_mag.then_some(m), dt));
            black_box(f.quaternion());
        }
    }
    let ns = t0.elapsed().as_nanos() as f64 / (n * data.len()) as f64;
    println!("{ns:.1} ns/update");
}
