//! A simulated MinIMU-9 board: gyro, accelerometer and magnetometer on one bus.

use archytas_math::Vector3;

use super::{L3gSim, Lsm303AccelSim, Lsm303MagSim, SimGyroChip, SimMagChip, Targets, TwiTarget};
use crate::Mounting;

/// A simulated Pololu MinIMU-9: the three chips at their board addresses. Implements [`Targets`], so it can be
/// put on a [`SimBus`](super::SimBus) or behind an AVR simulator's TWI callback as a whole.
#[derive(Clone, Debug)]
pub struct MinImu9Sim {
    /// The gyroscope.
    pub gyro: L3gSim,
    /// The accelerometer.
    pub accel: Lsm303AccelSim,
    /// The magnetometer.
    pub mag: Lsm303MagSim,
}

impl MinImu9Sim {
    /// MinIMU-9 v2: L3GD20 at 0x6B, LSM303DLHC accelerometer at 0x19 and magnetometer at 0x1E.
    pub fn v2() -> Self {
        Self {
            gyro: L3gSim::l3gd20(),
            accel: Lsm303AccelSim::lsm303dlhc(),
            mag: Lsm303MagSim::lsm303dlhc(),
        }
    }

    /// MinIMU-9 v1: L3G4200D at 0x69, LSM303DLM (or DLH, per `mag`) accelerometer at 0x18 and magnetometer at
    /// 0x1E. `SimMagChip::Lsm303dlhc` is taken as DLM.
    pub fn v1(mag: SimMagChip) -> Self {
        match mag {
            SimMagChip::Lsm303dlh => Self {
                gyro: L3gSim::l3g4200d(),
                accel: Lsm303AccelSim::lsm303dlh(),
                mag: Lsm303MagSim::lsm303dlh(),
            },
            _ => Self {
                gyro: L3gSim::l3g4200d(),
                accel: Lsm303AccelSim::lsm303dlm(),
                mag: Lsm303MagSim::lsm303dlm(),
            },
        }
    }

    /// Any combination: a gyro of `gyro` kind at `gyro_address` with the given accelerometer and magnetometer.
    pub fn custom(gyro: SimGyroChip, gyro_address: u8, accel: Lsm303AccelSim, mag: Lsm303MagSim) -> Self {
        Self {
            gyro: L3gSim::new(gyro, gyro_address),
            accel,
            mag,
        }
    }

    /// Sets the motion in the **body frame** (FRD) of a board mounted as `mounting`: angular rate (rad/s),
    /// specific force (m/s²; level and still it is (0, 0, −9.81)) and magnetic field (µT). Each chip receives
    /// it in its own axes and latches a sample.
    pub fn set_board_motion(
        &mut self,
        mounting: Mounting,
        rate: Vector3<f32>,
        force: Vector3<f32>,
        field: Vector3<f32>,
    ) {
        self.gyro.set_angular_rate(mounting.apply(rate));
        self.accel.set_specific_force(mounting.apply(force));
        self.mag.set_field(mounting.apply(field));
    }
}

impl MinImu9Sim {
    /// The board loses power and comes back: each chip [`power_cycle`](L3gSim::power_cycle)s (registers at their
    /// power-on values, outputs 0), as after a brown-out or a loose supply wire.
    pub fn power_cycle(&mut self) {
        self.gyro.power_cycle();
        self.accel.power_cycle();
        self.mag.power_cycle();
    }
}

impl Targets for MinImu9Sim {
    fn target(&mut self, address: u8) -> Option<&mut dyn TwiTarget> {
        if self.gyro.address() == address {
            Some(&mut self.gyro)
        } else if self.accel.address() == address {
            Some(&mut self.accel)
        } else if self.mag.address() == address {
            Some(&mut self.mag)
        } else {
            None
        }
    }
}
