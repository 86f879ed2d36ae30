//! `QuatAhrs` (f32, exact and seed propagation) fed arbitrary sample sequences: no panic, and the
//! invariants of `common/filter.rs` after every sample.
#![no_main]

#[path = "common/filter.rs"]
mod filter;

use archytas_quat::{Params, Propagation, QuatAhrs};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    filter::run(&mut QuatAhrs::<f32>::new(Params::default(), 0.01), data);
    let seed = Params { propagation: Propagation::Seed, ..Params::default() };
    filter::run(&mut QuatAhrs::<f32>::new(seed, 0.01), data);
});
