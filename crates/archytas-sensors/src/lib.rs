//! embedded-hal 1.0 drivers for the Pololu MinIMU-9 chips (L3G gyros, LSM303 accelerometer/magnetometer), with simulated devices.

#![no_std]
