//! Arbitrary bytes (plain CSV, or gzip when they start with its magic) through the log parser:
//! it must never panic, and whatever it accepts must hold the format's promises (finite values
//! within their bounds, `t` increasing, unit truth quaternions); whatever it refuses must be
//! named with a line and a short message.
#![no_main]

use archytas_cli::log::{read_log_bytes, MIN_STEP_S, T_MAX, VALUE_BOUNDS};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    match read_log_bytes(data, Path::new("fuzz.csv")) {
        Ok(log) => {
            assert!(!log.rows.is_empty());
            assert!(log.rows.len() > 1 || log.meta.sample_period.is_some());
            let mut prev: Option<f64> = None;
            for r in &log.rows {
                assert!(r.t.is_finite() && r.t.abs() <= T_MAX);
                if let Some(p) = prev {
                    assert!(r.t - p >= MIN_STEP_S);
                }
                prev = Some(r.t);
                for (v, (_, bound)) in [r.gyr, r.acc, r.mag].iter().zip(VALUE_BOUNDS) {
                    assert!(v.iter().all(|x| x.is_finite() && x.abs() <= bound));
                }
                if let Some(q) = r.truth {
                    let n = q.iter().map(|c| c * c).sum::<f64>().sqrt();
                    assert!((n - 1.0).abs() < 1e-9);
                }
            }
            if let Some(p) = log.meta.sample_period {
                assert!(p.is_finite() && p > 0.0);
            }
        }
        Err(e) => {
            assert!(e.line.is_some(), "{e}");
            assert!(e.to_string().len() < 1024, "{} bytes", e.to_string().len());
        }
    }
});
