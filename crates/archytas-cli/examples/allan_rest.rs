//! Gyro noise of a real IMU from the rest phases of BROAD-format logs: overlapping Allan
//! deviation of the longest still stretch of each log (`moving == 0` at the start), and the
//! Table 1 quantities it supports (seed §4).
//!
//! ```text
//! cargo run --release -p archytas-cli --example allan_rest -- ../shared/broad
//! ```
//!
//! BROAD's rest phases last 26–48 s, so the curve reaches τ ≈ 10 s: the angle random walk is
//! well determined, the bias instability only as an upper bound (the minimum may lie beyond),
//! and the rate random walk not at all (reported as `-`).

use archytas_calib::allan::{log_spaced_clusters, noise_parameters, overlapping_adev};
use archytas_cli::log::{expand_inputs, read_log};
use std::path::PathBuf;

fn main() {
    let args: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    let inputs = if args.is_empty() {
        vec![archytas_cli::broad_dir()]
    } else {
        args
    };
    let files = expand_inputs(&inputs).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "{:<46} {:>7} {:>30} {:>30}",
        "log", "rest s", "ARW x,y,z (°/√h)", "B upper bound x,y,z (°/h)"
    );
    let mut cols: [Vec<f64>; 6] = Default::default();
    for p in &files {
        let log = read_log(p).unwrap_or_else(|e| panic!("{e}"));
        let dt = log.dt(0);
        let rest: Vec<_> = log.rows.iter().take_while(|r| !r.moving).collect();
        // Leave 1 s before the movement starts.
        let n = rest.len().saturating_sub((1.0 / dt) as usize);
        let mut arw = [f64::NAN; 3];
        let mut b = [f64::NAN; 3];
        for (k, (a, bb)) in arw.iter_mut().zip(b.iter_mut()).enumerate() {
            let rate: Vec<f64> = rest[..n].iter().map(|r| r.gyr[k]).collect();
            let curve = overlapping_adev(&rate, dt, &log_spaced_clusters(rate.len(), 10));
            // Only τ up to n·dt/4 (enough clusters for a stable estimate).
            let curve: Vec<_> = curve.into_iter().filter(|c| c.tau <= n as f64 * dt / 4.0).collect();
            if let Some(np) = noise_parameters(&curve) {
                // rad/√s → °/√h: ×180/π×60.
                *a = np.angle_random_walk.to_degrees() * 60.0;
                // rad/s → °/h.
                *bb = np.bias_instability.to_degrees() * 3600.0;
            }
        }
        for k in 0..3 {
            cols[k].push(arw[k]);
            cols[3 + k].push(b[k]);
        }
        println!(
            "{:<46} {:>7.1} {:>9.3} {:>9.3} {:>9.3}    {:>9.2} {:>9.2} {:>9.2}",
            log.name,
            n as f64 * dt,
            arw[0],
            arw[1],
            arw[2],
            b[0],
            b[1],
            b[2]
        );
    }
    // Median: a few rest phases are not quiet (someone near the board in the magnet trials).
    let med = cols.map(|mut c| {
        c.retain(|v| v.is_finite());
        c.sort_by(f64::total_cmp);
        c.get(c.len() / 2).copied().unwrap_or(f64::NAN)
    });
    println!(
        "{:<46} {:>7} {:>9.3} {:>9.3} {:>9.3}    {:>9.2} {:>9.2} {:>9.2}",
        "median", "", med[0], med[1], med[2], med[3], med[4], med[5]
    );
    println!("Table 1 of the seed: noise PSD (0.1/60)² (°/s)²/Hz = ARW 0.1 °/√h; short-term bias stability 5 °/h");
}
