//! A quaternion AHRS (seed eq. 3.26–3.28) with accelerometer, magnetometer and bias correction.
//!
//! Structure (frames: body FRD, earth NED, attitude `q` rotating body vectors into NED):
//!
//! - **Strapdown**: the bias-corrected gyro is integrated into `q_gyro` (body → an almost
//!   inertial frame S), by the exact exponential map or by the seed's eq. 3.26–3.27
//!   ([`Propagation`]).
//! - **Inclination**: the accelerometer is rotated into S and low-passed there (2nd-order
//!   Butterworth, `tau_acc`), so linear accelerations average out instead of tilting the
//!   estimate; the filtered vector is rotated into the 6D earth frame by `q_incl` and `q_incl`
//!   is corrected by the shortest rotation that makes it vertical.
//! - **Heading**: the magnetometer is brought into the 6D earth frame and its horizontal
//!   direction corrects an offset `δ` about the vertical only (`tau_mag`), never the tilt.
//!   Magnetic disturbances are detected by field norm and dip against a reference learned at
//!   start, rejected for a while, and a new homogeneous field is accepted after a sustained
//!   change.
//! - **Bias**: a 3-state Kalman filter (bias and covariance, rad/s) fed by the gyro at rest and by
//!   the inclination correction rate in motion.
//! - **Blocks**: the gyro and accelerometer are processed at every sample; the corrections run
//!   on block means every `correction_period` seconds (0: every sample).
//!
//! Output: `q = R_z(δ) ⊗ q_incl ⊗ q_gyro`; Euler angles by eq. 3.28 through the core
//! (gimbal lock defined there).

#![no_std]
#![deny(missing_docs)]
#![forbid(unsafe_code)]
// `!(x > 0)` is deliberate throughout: it is true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

#[cfg(test)]
extern crate std;

mod bias;
mod coeffs;
mod filter;
mod params;

pub use bias::BiasEstimator;
pub use coeffs::{exp_neg, first_order_gain, Coefficients, LowPass2Coeffs};
pub use filter::{Internals, LowPassVec, MagState, QuatAhrs, State};
pub use params::{Params, Propagation};
