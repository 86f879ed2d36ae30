//! # archytas-firmware-app
//!
//! The portable application logic of the Archytas AVR firmware (`crates/archytas-firmware`):
//! start-up calibration, the 50 Hz / 10 Hz schedule, the magnetometer calibration mode with its
//! EEPROM profile, and the seed's serial output (`!ANG:` …, seed §5), generic over
//! `embedded-hal` 1.0 traits and a few tiny traits of its own ([`fmt::Sink`], [`Clock`],
//! [`Storage`], [`Probe`]). The AVR crate only supplies register glue; the host tests run this
//! code against the simulated devices of `archytas-sensors`.
#![no_std]
#![cfg_attr(target_arch = "avr", feature(asm_experimental_arch))]
#![deny(missing_docs)]

pub mod app;
pub mod imu;
pub mod profile;

/// The output formatter, shared with the host (it lives in `archytas-protocol`).
pub use archytas_protocol::fmt;
/// Strings in program memory (from `archytas-protocol`).
pub use archytas_protocol::pgm;
pub use archytas_protocol::pstr;

pub use app::{App, Board, Clock, Probe, Serial};
pub use fmt::Sink;
pub use profile::{MagProfile, ProfileError, Storage};
