//! A quaternion AHRS (seed eq. 3.26-3.28) with accelerometer, magnetometer and bias correction.

#![no_std]
