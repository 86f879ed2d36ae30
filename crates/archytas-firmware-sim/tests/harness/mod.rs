//! The simavr harness is the crate's public API (`src/harness.rs`); the tests use it from there.
pub use archytas_firmware_sim::{Mcu, Sim, F_CPU};
