//! Does a magnetometer calibration fitted on a trial's own data change the 9D heading error?
//!
//! ```text
//! cargo run --release -p archytas-cli --example mag_calib_effect -- /work/shared/broad
//! ```
//!
//! For every log: fits the magnetometer on all its rows (rest and motion) with
//! `archytas_cli::calibrate::fit_mag` (ellipsoid when well determined, else hard iron only; no
//! fit when the field strength is implausible, e.g. a board that only translated), applies
//! `M·(u − b)` to the mag column, and runs every registered filter that uses the magnetometer
//! (all but `gyro`) on the raw and on the calibrated log. A second variant forces hard iron
//! only; a third applies one pooled fit over every undisturbed rotation log (the same board, a
//! "factory" calibration) to all logs. Prints the official heading RMSE (degrees, `moving`
//! rows) per log and filter, and the means.

use archytas_calib::{FitOptions, MagAccumulator, MagFit};
use archytas_cli::calibrate::{fit_mag, EARTH_FIELD_UT};
use archytas_cli::filters::{FilterSpec, FILTERS};
use archytas_cli::log::{expand_inputs, read_log, Log};
use archytas_cli::metrics::evaluate;
use archytas_cli::run::run_filter;
use archytas_math::{Frame, Quaternion, UnitQuaternion, Vector3};
use rayon::prelude::*;
use std::path::PathBuf;

/// Heading RMSE per variant: raw, own fit, own hard iron only, pooled fit.
type Headings = (f64, f64, f64, f64);

fn calibrated(log: &Log, fit: &MagFit) -> Log {
    let mut l = log.clone();
    for r in &mut l.rows {
        r.mag = fit.calibration.apply(Vector3::from(r.mag)).to_array();
    }
    l
}

fn sphere_only(log: &Log) -> Option<MagFit> {
    let mut acc = MagAccumulator::new();
    log.rows.iter().for_each(|r| {
        acc.push(Vector3::from(r.mag));
    });
    let opts = FitOptions {
        min_ratio_ellipsoid: f64::INFINITY,
        field_range: Some(EARTH_FIELD_UT),
        ..Default::default()
    };
    acc.fit_with(&opts).ok()
}

fn heading(spec: &FilterSpec, log: &Log) -> f64 {
    let frame = log.frame_or(None).unwrap_or(Frame::Enu);
    evaluate(log, &run_filter(spec, log, frame, false).estimates).heading_deg
}

/// The field seen through the ground truth: the corrected magnetometer rotated into the log's
/// (magnetic-north ENU) frame on every moving row with truth. Returns the mean and the RMS of
/// its heading (atan2(east, north), 0 = the frame's north), degrees. A correct calibration makes
/// the earth-frame field constant; the mean is the north offset the calibration implies.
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
        vec![PathBuf::from("/work/shared/broad")]
    } else {
        args
    };
    let files = expand_inputs(&inputs).unwrap_or_else(|e| panic!("{e}"));
    let specs: Vec<&FilterSpec> = FILTERS.iter().filter(|f| f.name != "gyro").collect();
    // (log, full fit, sphere fit)
    let logs: Vec<(Log, Option<MagFit>, Option<MagFit>)> = files
        .par_iter()
        .map(|p| {
            let log = read_log(p).unwrap_or_else(|e| panic!("{e}"));
            let full = fit_mag(&log.rows).ok();
            let sph = sphere_only(&log);
            (log, full, sph)
        })
        .collect();
    let mut pool = MagAccumulator::new();
    for (log, _, _) in logs
        .iter()
        .filter(|(l, _, _)| l.name.contains("undisturbed") && l.name.contains("rotation"))
    {
        log.rows.iter().for_each(|r| {
            pool.push(Vector3::from(r.mag));
        });
    }
    let pooled = pool
        .fit_with(&FitOptions {
            field_range: Some(EARTH_FIELD_UT),
            ..Default::default()
        })
        .ok();
    if let Some(p) = &pooled {
        let (b, m) = (p.calibration.offset, p.calibration.matrix);
        println!(
            "pooled fit over {} samples: {:?}, b = ({:.3}, {:.3}, {:.3}) µT, M diag ({:.4}, {:.4}, {:.4}), R = {:.3} µT, \
             residual {:.3} µT (hard iron only {:.3})",
            p.samples, p.kind, b.x, b.y, b.z, m.m[0][0], m.m[1][1], m.m[2][2], p.field_strength, p.residual_rms,
            p.sphere_residual_rms
        );
    }
    // results[log][filter] = (raw, full, sphere, pooled)
    let results: Vec<Vec<Headings>> = logs
        .par_iter()
        .map(|(log, full, sph)| {
            let cal_full = full.as_ref().map(|f| calibrated(log, f));
            let cal_sph = sph.as_ref().map(|f| calibrated(log, f));
            let cal_pool = pooled.as_ref().map(|f| calibrated(log, f));
            specs
                .par_iter()
                .map(|s| {
                    let raw = heading(s, log);
                    let f = cal_full.as_ref().map_or(raw, |l| heading(s, l));
                    let h = cal_sph.as_ref().map_or(raw, |l| heading(s, l));
                    let p = cal_pool.as_ref().map_or(raw, |l| heading(s, l));
                    (raw, f, h, p)
                })
                .collect()
        })
        .collect();
    println!("earth-frame field through the ground truth (moving rows): heading mean / RMS, degrees");
    println!(
        "{:<46} {:>16} {:>16} {:>16} {:>16}",
        "log", "raw", "own fit", "own hard iron", "pooled"
    );
    let mut fsum = [(0.0, 0.0); 4];
    for (log, full, sph) in &logs {
        let variants = [
            Some(field_in_truth_frame(log)),
            full.as_ref().map(|f| field_in_truth_frame(&calibrated(log, f))),
            sph.as_ref().map(|f| field_in_truth_frame(&calibrated(log, f))),
            pooled.as_ref().map(|f| field_in_truth_frame(&calibrated(log, f))),
        ];
        let mut line = format!("{:<46}", log.name);
        for (k, v) in variants.iter().enumerate() {
            let v = v.unwrap_or_else(|| field_in_truth_frame(log));
            fsum[k].0 += v.0.abs();
            fsum[k].1 += v.1;
            line += &format!(" {:>7.3} / {:>6.3}", v.0, v.1);
        }
        println!("{line}");
    }
    let mut line = format!("{:<46}", "mean of |mean| / mean of RMS");
    for v in fsum {
        line += &format!(" {:>7.3} / {:>6.3}", v.0 / logs.len() as f64, v.1 / logs.len() as f64);
    }
    println!("{line}\n");
    println!("heading RMSE, degrees: raw -> own fit (kind) / own hard-iron only / pooled fit");
    let mut header = format!("{:<46} {:<10}", "log", "fit");
    for s in &specs {
        header += &format!(" {:>36}", s.name);
    }
    println!("{header}");
    let n = logs.len() as f64;
    let z = (0.0, 0.0, 0.0, 0.0);
    let mut sums = vec![z; specs.len()];
    let mut groups: [(Vec<Headings>, usize); 2] = [(vec![z; specs.len()], 0), (vec![z; specs.len()], 0)];
    for ((log, full, _), res) in logs.iter().zip(&results) {
        let kind = full.as_ref().map_or("none".to_string(), |f| format!("{:?}", f.kind));
        let mut line = format!("{:<46} {:<10}", log.name, kind);
        let g = usize::from(log.name.contains("disturbed") && !log.name.contains("undisturbed"));
        groups[g].1 += 1;
        for (k, &(a, b, c, d)) in res.iter().enumerate() {
            line += &format!(" {a:>8.3} -> {b:>7.3} / {c:>7.3} / {d:>7.3}");
            for acc in [&mut sums[k], &mut groups[g].0[k]] {
                acc.0 += a;
                acc.1 += b;
                acc.2 += c;
                acc.3 += d;
            }
        }
        println!("{line}");
    }
    let mut line = format!("{:<46} {:<10}", format!("mean of {} logs", logs.len()), "");
    for s in &sums {
        line += &format!(
            " {:>8.3} -> {:>7.3} / {:>7.3} / {:>7.3}",
            s.0 / n,
            s.1 / n,
            s.2 / n,
            s.3 / n
        );
    }
    println!("{line}");
    for (name, (g, count)) in ["undisturbed", "disturbed"].iter().zip(&groups) {
        let c = (*count).max(1) as f64;
        let mut line = format!("{:<46} {:<10}", format!("mean of {count} {name}"), "");
        for s in g {
            line += &format!(
                " {:>8.3} -> {:>7.3} / {:>7.3} / {:>7.3}",
                s.0 / c,
                s.1 / c,
                s.2 / c,
                s.3 / c
            );
        }
        println!("{line}");
    }
}
