//! `Dcm::tuned()` and `Dcm::seed()` (f32) fed arbitrary sample sequences: no panic, and the
//! invariants of `common/filter.rs` after every sample.
#![no_main]

#[path = "common/filter.rs"]
mod filter;

use archytas_dcm::Dcm;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    filter::run(&mut Dcm::<f32>::tuned(), data);
    filter::run(&mut Dcm::<f32>::seed(), data);
});
