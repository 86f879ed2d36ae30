//! Does a magnetometer calibration fitted on a trial's own data change the 9D heading error?
//!
//! ```text
//! cargo run --release -p archytas-cli --example mag_calib_effect -- ../shared/broad
//! ```
//!
//! For every log, the magnetometer column is replaced by `M·(u − b)` for these variants:
//!
//! - `raw`: no calibration;
//! - `own`: `archytas_cli::calibrate::fit_mag` on all the log's rows (rest and motion): ellipsoid
//!   when well determined, else hard iron only; none when the field strength is implausible (a
//!   board that only translated);
//! - `robust`: `fit_mag_robust` (refits without the rows far off the fitted field strength);
//! - `hard`: the log's own hard iron only (sphere);
//! - `pooled`: one fit over every undisturbed rotation log (the same board: a "factory"
//!   calibration), applied to all logs.
//!
//! Every registered filter that uses the magnetometer (all but `gyro`) runs on each variant.
//! Prints the earth-frame field through the ground truth (its heading mean and RMS: the north
//! offset a calibration implies), then the official heading RMSE (degrees, `moving` rows) per
//! log, filter and variant, and the means.

use archytas_calib::{FitOptions, MagAccumulator, MagFit};
use archytas_cli::calibrate::{fit_mag, fit_mag_robust, EARTH_FIELD_UT};
use archytas_cli::filters::{FilterSpec, FILTERS};
use archytas_cli::log::{read_logs, Log};
use archytas_cli::metrics::evaluate;
use archytas_cli::run::run_filter;
use archytas_math::{Frame, Quaternion, UnitQuaternion, Vector3};
use rayon::prelude::*;
use std::path::PathBuf;

const VARIANTS: [&str; 5] = ["raw", "own", "robust", "hard", "pooled"];

fn calibrated(log: &Log, fit: Option<&MagFit>) -> Log {
    let mut l = log.clone();
    if let Some(fit) = fit {
        for r in &mut l.rows {
            r.mag = fit.calibration.apply(Vector3::from(r.mag)).to_array();
        }
    }
    l
}

fn fit_rows(log: &Log, opts: &FitOptions) -> Option<MagFit> {
    let mut acc = MagAccumulator::new();
    log.rows.iter().for_each(|r| {
        acc.push(Vector3::from(r.mag));
    });
    acc.fit_with(opts).ok()
}

fn heading(spec: &FilterSpec, log: &Log) -> f64 {
    let frame = log.frame_or(None).unwrap_or(Frame::Enu);
    evaluate(log, &run_filter(spec, log, frame, false).estimates).heading_deg
}

/// The corrected field rotated into the log's (magnetic-north ENU) frame by the ground truth on
/// every moving row: mean and RMS of its heading atan2(east, north), degrees. A correct
/// calibration makes the earth-frame field constant; the mean is the north offset it implies.
fn field_in_truth_frame(log: &Log) -> (f64, f64) {
    let (mut h1, mut h2, mut n) = (0.0, 0.0, 0.0);
    for r in log.rows.iter().filter(|r| r.moving) {
        let Some(q) = r.truth else { continue };
        let Some(q) = UnitQuaternion::try_new(Quaternion::new(q[0], q[1], q[2], q[3])) else {
            continue;
        };
        let m = q.rotate(Vector3::from(r.mag));
        let h = m.x.atan2(m.y);
        h1 += h;
        h2 += h * h;
        n += 1.0;
    }
    let n = f64::max(n, 1.0);
    ((h1 / n).to_degrees(), (h2 / n).sqrt().to_degrees())
}

fn main() {
    let args: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    let inputs = if args.is_empty() {
        vec![archytas_cli::broad_dir()]
    } else {
        args
    };
    let specs: Vec<&FilterSpec> = FILTERS.iter().filter(|f| f.name != "gyro").collect();
    let range = FitOptions {
        field_range: Some(EARTH_FIELD_UT),
        ..Default::default()
    };
    let hard_only = FitOptions {
        min_ratio_ellipsoid: f64::INFINITY,
        ..range
    };
    let logs: Vec<Log> = read_logs(&inputs).unwrap_or_else(|e| panic!("{e}"));
    let mut pool = MagAccumulator::new();
    for log in logs
        .iter()
        .filter(|l| l.name.contains("undisturbed") && l.name.contains("rotation"))
    {
        log.rows.iter().for_each(|r| {
            pool.push(Vector3::from(r.mag));
        });
    }
    let pooled = pool.fit_with(&range).ok();
    if let Some(p) = &pooled {
        let (b, m) = (p.calibration.offset, p.calibration.matrix);
        println!(
            "pooled fit over {} samples: {:?}, b = ({:.3}, {:.3}, {:.3}) µT, M diag ({:.4}, {:.4}, {:.4}), R = {:.3} \
             µT, residual {:.3} µT (hard iron only {:.3})",
            p.samples,
            p.kind,
            b.x,
            b.y,
            b.z,
            m.m[0][0],
            m.m[1][1],
            m.m[2][2],
            p.field_strength,
            p.residual_rms,
            p.sphere_residual_rms
        );
    }
    // fits[log][variant]
    let fits: Vec<[Option<MagFit>; 5]> = logs
        .par_iter()
        .map(|log| {
            [
                None,
                fit_mag(&log.rows).ok(),
                fit_mag_robust(&log.rows).ok(),
                fit_rows(log, &hard_only),
                pooled,
            ]
        })
        .collect();
    // results[log] = (field per variant, heading[filter][variant])
    type PerLog = ([(f64, f64); 5], Vec<[f64; 5]>);
    let results: Vec<PerLog> = logs
        .par_iter()
        .zip(&fits)
        .map(|(log, f)| {
            let cal: Vec<Log> = f.iter().map(|fit| calibrated(log, fit.as_ref())).collect();
            let field = [0, 1, 2, 3, 4].map(|v| field_in_truth_frame(&cal[v]));
            let h = specs
                .par_iter()
                .map(|s| [0, 1, 2, 3, 4].map(|v| heading(s, &cal[v])))
                .collect();
            (field, h)
        })
        .collect();

    println!("\nfits: own / robust (kind, |b| µT, samples used)");
    for (log, f) in logs.iter().zip(&fits) {
        let d = |f: &Option<MagFit>| {
            f.as_ref().map_or("none".to_string(), |f| {
                format!("{:?} {:.2} {}", f.kind, f.calibration.offset.norm(), f.samples)
            })
        };
        println!("{:<46} {:<28} {:<28}", log.name, d(&f[1]), d(&f[2]));
    }

    println!("\nearth-frame field through the ground truth (moving rows): heading mean / RMS, degrees");
    let mut line = format!("{:<46}", "log");
    for v in VARIANTS {
        line += &format!(" {v:>16}");
    }
    println!("{line}");
    let mut fsum = [(0.0, 0.0); 5];
    for (log, (field, _)) in logs.iter().zip(&results) {
        let mut line = format!("{:<46}", log.name);
        for (k, v) in field.iter().enumerate() {
            fsum[k].0 += v.0.abs();
            fsum[k].1 += v.1;
            line += &format!(" {:>7.3} / {:>6.3}", v.0, v.1);
        }
        println!("{line}");
    }
    let n = logs.len().max(1) as f64;
    let mut line = format!("{:<46}", "mean |mean| / mean RMS");
    for v in fsum {
        line += &format!(" {:>7.3} / {:>6.3}", v.0 / n, v.1 / n);
    }
    println!("{line}");

    for (k, s) in specs.iter().enumerate() {
        println!("\nfilter {}: heading RMSE, degrees", s.name);
        let mut line = format!("{:<46}", "log");
        for v in VARIANTS {
            line += &format!(" {v:>8}");
        }
        println!("{line}");
        let mut groups = [([0.0; 5], 0usize); 3];
        for (log, (_, h)) in logs.iter().zip(&results) {
            let mut line = format!("{:<46}", log.name);
            let disturbed = log.name.contains("disturbed") && !log.name.contains("undisturbed");
            for g in [0, 1 + usize::from(disturbed)] {
                groups[g].1 += 1;
                for (acc, v) in groups[g].0.iter_mut().zip(h[k]) {
                    *acc += v;
                }
            }
            for v in h[k] {
                line += &format!(" {v:>8.3}");
            }
            println!("{line}");
        }
        for (name, (sum, count)) in ["all", "undisturbed", "disturbed"].iter().zip(groups) {
            let mut line = format!("{:<46}", format!("mean of {count} {name}"));
            for v in sum {
                line += &format!(" {:>8.3}", v / count.max(1) as f64);
            }
            println!("{line}");
        }
    }
}
