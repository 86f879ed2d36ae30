//! Arbitrary text as an archytas-sim scenario (TOML): parsing and checking never panic, and a
//! scenario that is accepted runs (its first 2000 samples) without panicking.
#![no_main]

use archytas_sim::scenario::Scenario;
use archytas_sim::Simulator;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(sc) = Scenario::parse(Path::new("fuzz.toml"), text) {
        let mut sim = Simulator::new(sc.config(), 1);
        for _ in 0..2000 {
            if sim.next_sample().is_none() {
                break;
            }
        }
    }
});
