//! embedded-hal 1.0 drivers for the Pololu MinIMU-9 chips (L3G gyros, LSM303 accelerometer/magnetometer), with
//! simulated devices.
//!
//! Drivers: in progress. Simulated devices: see [`sim`] (feature `sim`).

#![no_std]
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod mounting;
#[cfg(feature = "sim")]
pub mod sim;

pub use mounting::Mounting;
