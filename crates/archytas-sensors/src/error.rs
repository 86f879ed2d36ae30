//! Driver errors.

/// Which sensor of the board an error or a detection result is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sensor {
    /// The L3G gyroscope.
    Gyro,
    /// The LSM303 accelerometer.
    Accel,
    /// The LSM303 magnetometer.
    Mag,
}

/// Errors of every driver in this crate; `E` is the bus's error type.
///
/// A failed call leaves the driver usable: the cached registers are only updated after a write succeeded, so
/// retrying the call (or calling `init()` again) is always safe.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Error<E> {
    /// The bus reported an error (including a NACK).
    Bus(E),
    /// A device answered at `address` but its identification register read `who_am_i`, which is not a chip
    /// this driver knows (for the magnetometer: IRA, which should be `'H'` = 0x48).
    UnknownDevice {
        /// 7-bit address that answered.
        address: u8,
        /// The identification byte read.
        who_am_i: u8,
    },
    /// No device answered at any address this sensor can have.
    NotDetected(Sensor),
    /// The requested setting does not exist on this chip (e.g. ±16 g on an LSM303DLH).
    InvalidInput,
    /// [`MinImu9::read`](crate::MinImu9::read) found this chip's control register (the first one checked that
    /// differed) no longer holding the driver's setting: the chip lost power or rebooted, and its registers are
    /// back at their power-on values, so its outputs would read as valid zeros. The driver has written its
    /// cached settings to all three chips again; the sample was discarded. Reads succeed again from the next
    /// call; the gyro's outputs settle within its turn-on time
    /// ([`GYRO_TURN_ON_PERIODS`](crate::GYRO_TURN_ON_PERIODS) periods, ≈ 63 ms at 95 Hz).
    Reinitialised(Sensor),
}
