//! Evaluates parameter sets of `archytas-quat` over BROAD and runs a
//! small coordinate descent. (VQF's reference figures on the same 18 logs, 2.268° / 0.654°,
//! were measured with `vqf-rs` 0.3 defaults through the same metric.)
//!
//! ```text
//! cargo run --release -p archytas-cli --example tune_quat -- DIR eval [key=value ...]
//! cargo run --release -p archytas-cli --example tune_quat -- DIR descent key1,key2 [key=value ...]
//! ```

use archytas_cli::log::{read_logs, Log};
use archytas_cli::metrics::evaluate;
use archytas_math::{Estimator, Frame, Vector3};
use archytas_quat::{Params, Propagation, QuatAhrs};
use rayon::prelude::*;
use std::path::PathBuf;

fn set(p: &mut Params<f64>, key: &str, v: f64) -> bool {
    let d = v.to_radians();
    match key {
        "tau_acc" => p.tau_acc = v,
        "tau_mag" => p.tau_mag = v,
        "period" => p.correction_period = v,
        "bias_period" => p.bias_period = v,
        "startup" => p.startup_time = v,
        "rest_bias" => p.rest_bias = v != 0.0,
        "motion_bias" => p.motion_bias = v != 0.0,
        "mag_rejection" => p.mag_rejection = v != 0.0,
        "raw_gate" => p.mag_raw_gate = v != 0.0,
        "seed" => {
            p.propagation = if v != 0.0 {
                Propagation::Seed
            } else {
                Propagation::Exact
            }
        }
        "bias_sigma_init" => p.bias_sigma_init = d,
        "bias_rw" => p.bias_random_walk = d,
        "bias_max" => p.bias_max = d,
        "rest_noise" => p.rest_gyro_noise = d,
        "motion_noise" => p.motion_bias_noise = d,
        "vert" => p.vertical_bias_forgetting = v,
        "rest_gyro_th" => p.rest_gyro_th = d,
        "rest_acc_th" => p.rest_acc_th = v,
        "rest_min_time" => p.rest_min_time = v,
        "rest_tau" => p.rest_filter_tau = v,
        "tau_mag_rest" => p.tau_mag_rest = v,
        "mag_norm_th" => p.mag_norm_th = v,
        "mag_dip_th" => p.mag_dip_th = d,
        "mag_cur_tau" => p.mag_current_tau = v,
        "mag_ref_tau" => p.mag_ref_tau = v,
        "mag_new_time" => p.mag_new_time = v,
        "mag_new_min_gyro" => p.mag_new_min_gyro = d,
        "mag_min_undist" => p.mag_min_undisturbed_time = v,
        "mag_max_rej" => p.mag_max_rejection_time = v,
        "mag_rej_factor" => p.mag_rejection_factor = v,
        _ => return false,
    }
    true
}

fn get(p: &Params<f64>, key: &str) -> f64 {
    let mut q = *p;
    // Find the value by probing: set returns the field; read it back via a match.
    let r = |x: f64| x.to_degrees();
    match key {
        "tau_acc" => p.tau_acc,
        "tau_mag" => p.tau_mag,
        "period" => p.correction_period,
        "bias_period" => p.bias_period,
        "startup" => p.startup_time,
        "bias_sigma_init" => r(p.bias_sigma_init),
        "bias_rw" => r(p.bias_random_walk),
        "bias_max" => r(p.bias_max),
        "rest_noise" => r(p.rest_gyro_noise),
        "motion_noise" => r(p.motion_bias_noise),
        "vert" => p.vertical_bias_forgetting,
        "rest_gyro_th" => r(p.rest_gyro_th),
        "rest_acc_th" => p.rest_acc_th,
        "rest_min_time" => p.rest_min_time,
        "rest_tau" => p.rest_filter_tau,
        "tau_mag_rest" => p.tau_mag_rest,
        "mag_norm_th" => p.mag_norm_th,
        "mag_dip_th" => r(p.mag_dip_th),
        "mag_cur_tau" => p.mag_current_tau,
        "mag_ref_tau" => p.mag_ref_tau,
        "mag_new_time" => p.mag_new_time,
        "mag_new_min_gyro" => r(p.mag_new_min_gyro),
        "mag_min_undist" => p.mag_min_undisturbed_time,
        "mag_max_rej" => p.mag_max_rejection_time,
        "mag_rej_factor" => p.mag_rejection_factor,
        _ => {
            q.tau_acc = f64::NAN;
            q.tau_acc
        }
    }
}

#[derive(Clone, Copy, Default)]
struct Score {
    total: f64,
    heading: f64,
    incl: f64,
}

fn run_quat(log: &Log, p: &Params<f64>, no_mag: bool) -> Score {
    // DECIMATE=N (environment) keeps every N-th row (dt × N, the skipped rows scored with the
    // last estimate): the same parameters at a lower sample rate.
    let dec: usize = std::env::var("DECIMATE")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1)
        .max(1);
    let mut f = QuatAhrs::new(*p, log.dt(0) * dec as f64);
    let mut est = Vec::with_capacity(log.rows.len());
    let mut last = [1.0, 0.0, 0.0, 0.0];
    for (i, r) in log.rows.iter().enumerate() {
        if i % dec == 0 {
            let mag = (!no_mag).then(|| Vector3::from(r.mag));
            f.update(Vector3::from(r.gyr), Vector3::from(r.acc), mag, log.dt(i) * dec as f64);
            last = Frame::Enu.attitude_from_ned(f.quaternion()).to_array();
        }
        est.push(last);
    }
    let m = evaluate(log, &est);
    Score {
        total: m.total_deg,
        heading: m.heading_deg,
        incl: m.inclination_deg,
    }
}

fn mean(s: &[Score]) -> Score {
    let n = s.len() as f64;
    Score {
        total: s.iter().map(|x| x.total).sum::<f64>() / n,
        heading: s.iter().map(|x| x.heading).sum::<f64>() / n,
        incl: s.iter().map(|x| x.incl).sum::<f64>() / n,
    }
}

fn eval_all(logs: &[Log], p: &Params<f64>) -> Vec<Score> {
    logs.par_iter().map(|l| run_quat(l, p, false)).collect()
}

fn objective(m: &Score) -> f64 {
    m.total + 2.0 * m.incl
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = PathBuf::from(&args[0]);
    let mode = args[1].as_str();
    let logs: Vec<Log> = read_logs(&[dir]).expect("logs");
    let mut p = Params::<f64>::default();
    let rest_args = if mode == "descent" { &args[3..] } else { &args[2..] };
    for kv in rest_args {
        let (k, v) = kv.split_once('=').expect("key=value");
        assert!(set(&mut p, k, v.parse().expect("number")), "unknown key {k}");
    }
    match mode {
        "trace" => {
            // Per-second RMS inclination and heading error of the logs whose name contains the
            // first override-free argument after the mode (given as name=<substring>).
            for l in &logs {
                let mut f = QuatAhrs::new(p, l.dt(0));
                let (mut acc_i, mut acc_h, mut n) = (0.0, 0.0, 0);
                for (i, r) in l.rows.iter().enumerate() {
                    f.update(
                        Vector3::from(r.gyr),
                        Vector3::from(r.acc),
                        Some(Vector3::from(r.mag)),
                        l.dt(i),
                    );
                    if let (true, Some(t)) = (r.moving, r.truth) {
                        let e = Frame::Enu.attitude_from_ned(f.quaternion()).to_array();
                        let (_, h, inc) = archytas_cli::metrics::error_angles(e, t);
                        acc_i += inc * inc;
                        acc_h += h * h;
                        n += 1;
                    }
                    if i % 1429 == 1428 {
                        let it = f.internals();
                        println!(
                            "{} {:6.1}s incl {:6.2} head {:6.2} rest {} dist {} bias {:.3} {:.3} {:.3}",
                            l.name,
                            r.t,
                            if n > 0 {
                                (acc_i / n as f64).sqrt().to_degrees()
                            } else {
                                0.0
                            },
                            if n > 0 {
                                (acc_h / n as f64).sqrt().to_degrees()
                            } else {
                                0.0
                            },
                            it.rest as u8,
                            it.mag_disturbed as u8,
                            it.bias.x.to_degrees(),
                            it.bias.y.to_degrees(),
                            it.bias.z.to_degrees()
                        );
                        (acc_i, acc_h, n) = (0.0, 0.0, 0);
                    }
                }
            }
        }
        "eval" => {
            let r = eval_all(&logs, &p);
            for (l, s) in logs.iter().zip(&r) {
                println!("{:48} {:7.3} {:7.3} {:7.3}", l.name, s.total, s.heading, s.incl);
            }
            let m = mean(&r);
            let r6: Vec<Score> = logs.par_iter().map(|l| run_quat(l, &p, true)).collect();
            let m6 = mean(&r6);
            println!(
                "mean 9D total {:.3} heading {:.3} incl {:.3}; 6D incl {:.3}",
                m.total, m.heading, m.incl, m6.incl
            );
        }
        "descent" => {
            let keys: Vec<&str> = args[2].split(',').collect();
            let mut best = mean(&eval_all(&logs, &p));
            println!("start J {:.4} ({:.3}/{:.3})", objective(&best), best.total, best.incl);
            for round in 0..2 {
                for k in &keys {
                    for f in [0.5, 2.0, 0.75, 1.33] {
                        let mut q = p;
                        let v = get(&p, k) * f;
                        set(&mut q, k, v);
                        let m = mean(&eval_all(&logs, &q));
                        let better = objective(&m) < objective(&best) - 1e-4;
                        println!(
                            "r{round} {k}={v:.5}: J {:.4} ({:.3}/{:.3}/{:.3}){}",
                            objective(&m),
                            m.total,
                            m.heading,
                            m.incl,
                            if better { " *" } else { "" }
                        );
                        if better {
                            best = m;
                            p = q;
                        }
                    }
                }
            }
            let shown: Vec<String> = keys.iter().map(|k| format!("{k}={:.5}", get(&p, k))).collect();
            println!(
                "best J {:.4} ({:.3}/{:.3}/{:.3}) {}",
                objective(&best),
                best.total,
                best.heading,
                best.incl,
                shown.join(" ")
            );
        }
        _ => panic!("mode: eval | descent"),
    }
}
