//! Arbitrary bytes as a log's JSON metadata (a `NAME.json` sidecar and a BROAD `trials.json`):
//! the parsers must never panic, accept only plausible sample periods, and refuse with a short
//! message naming the file.
#![no_main]

use archytas_cli::sidecar::{parse_sidecar, parse_trials, SAMPLE_PERIOD_RANGE};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let (lo, hi) = SAMPLE_PERIOD_RANGE;
    let results = [
        parse_sidecar(data, Path::new("x.json")),
        parse_trials(data, Path::new("trials.json"), "x.csv"),
    ];
    for r in results {
        match r {
            Ok(meta) => {
                if let Some(p) = meta.sample_period {
                    assert!((lo..=hi).contains(&p));
                }
            }
            Err(e) => {
                let msg = e.to_string();
                assert!(msg.starts_with("x.json") || msg.starts_with("trials.json"), "{msg}");
                assert!(msg.len() < 1024, "{} bytes", msg.len());
            }
        }
    }
});
