//! The compact `SeedDcm` and `TunedGainsDcm` (f32, what runs on the ATmega) fed arbitrary sample
//! sequences: no panic, and the invariants of `common/filter.rs` after every sample.
#![no_main]

#[path = "common/filter.rs"]
mod filter;

use archytas_dcm::{SeedDcm, TunedGainsDcm};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    filter::run(&mut SeedDcm::<f32>::seed(), data);
    filter::run(&mut TunedGainsDcm::<f32>::tuned_gains(), data);
});
