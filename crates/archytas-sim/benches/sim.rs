//! Simulation speed: flight at 1 kHz (RK4 and sensors every millisecond) with every error term
//! on (Table 1 plus quantisation and rate random walk), GPS and temperature drift.
//!
//! `cargo bench -p archytas-sim` measures 60 simulated seconds; with `ARCHYTAS_SIM_BENCH_HOUR=1`
//! it also times one whole simulated hour and prints the real-time factor.

use archytas_sim::scenario::Scenario;
use archytas_sim::Simulator;
use criterion::{criterion_group, Criterion, Throughput};
use std::hint::black_box;
use std::path::Path;

fn scenario(seconds: f64) -> Scenario {
    let text = format!(
        r#"
name = "bench"
mode = "flight"
rate_hz = 1000
dynamics_hz = 1000
[vehicle]
mass_kg = 1.5
inertia_kgm2 = [0.08, 0.12, 0.18, 0.0, 0.004, 0.0]
[sensors]
preset = "table1"
gyro = {{ lsb = 1e-5, random_walk = 1e-6 }}
accel = {{ lsb = 1e-3, random_walk = 1e-5 }}
mag = {{ lsb = 0.01, random_walk = 1e-4 }}
hard_iron_ut = [5.0, -3.0, 2.0]
[temperature]
start_c = 20
final_c = 45
tau_s = 900
[[disturbance]]
kind = "magnet_pass"
window = {{ start_s = 10, duration_s = 3 }}
closest_m = 1.0
moment_am2 = [0.0, 0.0, 5.0]
[[segment]]
kind = "turn"
duration = {half}
bank_deg = 45
[[segment]]
kind = "turn"
duration = {half}
bank_deg = -30
"#,
        half = seconds / 2.0
    );
    Scenario::parse(Path::new("bench.toml"), &text).unwrap()
}

fn run(sc: &Scenario) -> f64 {
    let mut sim = Simulator::new(sc.config(), 1);
    let mut acc = 0.0;
    while let Some(s) = sim.next_sample() {
        acc += s.gyro.x + s.accel.z + s.mag.y;
    }
    acc
}

fn bench(c: &mut Criterion) {
    let sc = scenario(60.0);
    let mut g = c.benchmark_group("sim");
    g.sample_size(10);
    g.throughput(Throughput::Elements(60_000));
    g.bench_function("flight_60s_1kHz_all_terms", |b| b.iter(|| black_box(run(&sc))));
    g.finish();
}

criterion_group!(benches, bench);

fn main() {
    benches();
    if std::env::var_os("ARCHYTAS_SIM_BENCH_HOUR").is_some() {
        let sc = scenario(3600.0);
        let t = std::time::Instant::now();
        black_box(run(&sc));
        let s = t.elapsed().as_secs_f64();
        println!(
            "sim/flight_1h_1kHz_all_terms: {s:.2} s wall for 3600 s simulated: {:.0}x real time",
            3600.0 / s
        );
    }
    Criterion::default().configure_from_args().final_summary();
}
