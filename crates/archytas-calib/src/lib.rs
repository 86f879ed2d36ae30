//! Sensor calibration for Archytas: the seed's min/max and start-up offsets, hard/soft-iron ellipsoid fits, accelerometer and gyro calibration, Allan variance.

#![no_std]
