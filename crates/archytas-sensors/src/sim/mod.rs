//! Simulated devices: register-map models of the MinIMU-9 chips (feature `sim`).
//!
//! Each model ([`L3gSim`], [`Lsm303AccelSim`], [`Lsm303MagSim`]) is a `no_std`, allocation-free state machine
//! that sees the bus **byte by byte, as an I2C/TWI target does** ([`TwiTarget`]): START + address, written bytes,
//! read bytes, STOP. The first byte written after a START-for-write is the register sub-address; later bytes are
//! register writes. The sub-address increments after each byte when bit 7 of the sub-address is set (L3G gyros,
//! LSM303 accelerometers) or always (LSM303 magnetometers). Outputs are produced from a physical stimulus given
//! in SI units in the **chip's own frame** (angular rate in rad/s, specific force in m/s², magnetic field in µT),
//! scaled by the full scale / gain the master configured, with the chip's byte order and status bits.
//!
//! Two ways to drive them:
//! - [`SimBus`] implements [`embedded_hal::i2c::I2c`] (and `embedded_hal_async::i2c::I2c` with the `async`
//!   feature) over a set of devices ([`Targets`]: one device, a tuple, an array, or a [`MinImu9Sim`] board).
//!   Addresses nobody answers are NACKed. [`SharedSimBus`] is a handle over a `RefCell<SimBus>` so a test can
//!   change the stimulus while a driver owns the bus.
//! - The byte-level [`TwiTarget`] methods, for an AVR simulator's TWI slave callback; [`simavr::respond`] maps a
//!   simavr/`avr-tester` TWI packet onto them.
//!
//! Faults: [`DeviceFaults`] (absent device, NACK the next *n* addresses or data bytes) on every device, and
//! [`SimBus::fail_transaction`] (bus error / arbitration loss on the *n*-th next transaction).
//!
//! # Example: a driver over a simulated bus
//! ```
//! use archytas_sensors::sim::{L3gSim, SimBus};
//! use archytas_math::Vector3;
//! let mut gyro = L3gSim::l3gd20();
//! gyro.set_angular_rate(Vector3::new(0.5, -1.0, 2.0)); // rad/s, chip frame
//! let mut bus = SimBus::new(gyro);
//! use embedded_hal::i2c::I2c;
//! let mut id = [0u8];
//! bus.write_read(0x6B, &[0x0F], &mut id).unwrap();
//! assert_eq!(id[0], 0xD4);
//! ```
//!
//! # Example: changing the stimulus while a driver owns the bus
//! ```
//! use archytas_sensors::sim::{MinImu9Sim, SimBus};
//! use archytas_sensors::{MinImu9, Mounting};
//! use archytas_math::Vector3;
//! use core::cell::RefCell;
//! # struct NoDelay;
//! # impl embedded_hal::delay::DelayNs for NoDelay { fn delay_ns(&mut self, _: u32) {} }
//! let world = RefCell::new(SimBus::new(MinImu9Sim::v2()));
//! let mut imu = MinImu9::new(SimBus::shared(&world), Mounting::Underside); // borrows per transaction
//! imu.init(&mut NoDelay).unwrap();
//! world.borrow_mut().devices_mut().gyro.set_angular_rate(Vector3::new(0.0, 0.0, 1.0)); // chip frame
//! assert!((imu.read().unwrap().gyro.z - 1.0).abs() < 1e-3);
//! world.borrow_mut().fail_transaction(0, archytas_sensors::sim::SimBusError::Bus); // next transaction fails
//! assert!(imu.read().is_err());
//! assert!(imu.read().is_ok());
//! ```
//!
//! # What is modelled, and what is not
//! Modelled: sub-address pointer and auto-increment, WHO_AM_I / IRA..IRC / WHO_AM_I_M, power-down and axis
//! enables, full scale / gain scaling with rounding and saturation (gyro ±32767, accelerometer 12-bit
//! left-justified with the DLHC's 10/8-bit modes, magnetometer −4096 on overflow), byte order (including the
//! BLE bit of the L3G and accelerometer), data-ready and overrun bits, magnetometer single / continuous /
//! sleep, temperature registers, reboot (BOOT). Not modelled: noise, bias, timing / output data rate (samples
//! change only when told), FIFO, interrupts, high-pass filters, self-test, SPI.
//!
//! # Example: an AVR simulator's TWI slave (`avr-tester`)
//! ```ignore
//! // In a host test of the firmware (std, avr-tester as a dev-dependency).
//! use archytas_sensors::{sim::{simavr, MinImu9Sim}, Mounting};
//! use archytas_math::Vector3;
//! use std::{cell::RefCell, rc::Rc};
//! let board = Rc::new(RefCell::new(MinImu9Sim::v2()));
//! let b = board.clone();
//! avr.twi0().attach_slave_fn(move |p| match simavr::respond(&mut *b.borrow_mut(), p.msg, p.addr, p.data)? {
//!     simavr::TwiResponse::Ack => Some(p.respond_ack()),
//!     simavr::TwiResponse::Data(byte) => Some(p.respond_data(byte)),
//! });
//! // Between `avr.run_for_ms(..)` calls: body-frame (FRD) rate (rad/s), specific force (m/s²), field (µT).
//! board.borrow_mut().set_board_motion(
//!     Mounting::Underside,
//!     Vector3::new(0.0, 0.0, 0.5),
//!     Vector3::new(0.0, 0.0, -9.80665),
//!     Vector3::new(20.0, 0.0, 45.0),
//! );
//! ```
//! The chips latch a new sample whenever the stimulus is set (or on `sample()`), not on a clock: call
//! `set_board_motion` (or `board.borrow_mut().gyro.sample()`, …) as often as the firmware should see fresh data.
//!
//! Without the helper, the mapping is: START/repeated START with `addr >> 1 == address()` →
//! `on_start(addr & 1 == 1)` (ACK if it returns true, else no answer = NACK); WRITE → `on_write(data)` (ACK if
//! true); READ → `respond_data(on_read())`; STOP → `on_stop()`.

mod board;
mod bus;
mod chip;
mod l3g;
mod lsm303_accel;
mod lsm303_mag;
pub mod simavr;

pub use board::MinImu9Sim;
pub use bus::{SharedSimBus, SimBus, SimBusError};
pub use l3g::{L3gSim, SimGyroChip};
pub use lsm303_accel::{Lsm303AccelSim, SimAccelChip};
pub use lsm303_mag::{Lsm303MagSim, SimMagChip};

/// A device on an I2C/TWI bus, seen byte by byte as the target (slave) sees it.
///
/// This is the interface an AVR simulator's TWI slave callback drives (see the module docs), and what
/// [`SimBus`] uses to run `embedded-hal` transactions.
pub trait TwiTarget {
    /// The 7-bit I2C address this device answers to.
    fn address(&self) -> u8;
    /// A START or repeated START followed by this device's address; `read` is the R/W bit (true: the master
    /// reads). Returns `true` to ACK the address, `false` to NACK it (absent device or injected fault).
    fn on_start(&mut self, read: bool) -> bool;
    /// The master wrote one data byte. Returns `true` to ACK it.
    fn on_write(&mut self, byte: u8) -> bool;
    /// The master reads one data byte.
    fn on_read(&mut self) -> u8;
    /// A STOP condition.
    fn on_stop(&mut self);
}

/// A set of [`TwiTarget`]s on one bus, looked up by 7-bit address.
///
/// Implemented for every single `TwiTarget`, for tuples of up to four, for arrays, and for [`MinImu9Sim`].
pub trait Targets {
    /// The device answering to `address`, if any is attached.
    fn target(&mut self, address: u8) -> Option<&mut dyn TwiTarget>;
}

impl<T: TwiTarget> Targets for T {
    fn target(&mut self, address: u8) -> Option<&mut dyn TwiTarget> {
        if self.address() == address {
            Some(self)
        } else {
            None
        }
    }
}

impl<T: TwiTarget, const N: usize> Targets for [T; N] {
    fn target(&mut self, address: u8) -> Option<&mut dyn TwiTarget> {
        self.iter_mut()
            .find(|d| d.address() == address)
            .map(|d| d as &mut dyn TwiTarget)
    }
}

macro_rules! impl_targets_for_tuple {
    ($($name:ident . $idx:tt),+) => {
        impl<$($name: TwiTarget),+> Targets for ($($name,)+) {
            fn target(&mut self, address: u8) -> Option<&mut dyn TwiTarget> {
                $(
                    if self.$idx.address() == address {
                        return Some(&mut self.$idx);
                    }
                )+
                None
            }
        }
    };
}
impl_targets_for_tuple!(A.0, B.1);
impl_targets_for_tuple!(A.0, B.1, C.2);
impl_targets_for_tuple!(A.0, B.1, C.2, D.3);

/// Faults a simulated device can be told to produce.
///
/// Counters count down: `nack_address = 2` NACKs the next two address phases, then the device answers again.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DeviceFaults {
    /// The device is not on the bus: it NACKs every address phase (until set back to `false`).
    pub absent: bool,
    /// NACK this many upcoming address phases.
    pub nack_address: u8,
    /// NACK this many upcoming written bytes (sub-address or data); a NACKed byte has no effect.
    pub nack_data: u8,
    /// ACK this many written bytes normally before the `nack_data` counter starts to apply.
    pub nack_data_after: u8,
    /// Answer this many upcoming read bytes with garbage (a fixed pseudo-random sequence) instead of the
    /// register's value (a glitching line, a device out of sync).
    pub garbage_reads: u8,
    /// While set, register 0x0F (the gyro's WHO_AM_I, the magnetometer's WHO_AM_I_M) reads this value: a
    /// different chip at the address.
    pub who_am_i: Option<u8>,
}

impl DeviceFaults {
    /// Whether the next address phase is ACKed (consumes one `nack_address` count if not).
    pub(crate) fn accept_address(&mut self) -> bool {
        if self.absent {
            return false;
        }
        if self.nack_address > 0 {
            self.nack_address -= 1;
            return false;
        }
        true
    }

    /// What a read of register `reg` returns instead of `value` (consumes one garbage count if any).
    pub(crate) fn filter_read(&mut self, reg: u8, value: u8) -> u8 {
        if self.garbage_reads > 0 {
            self.garbage_reads -= 1;
            return self.garbage_reads.wrapping_mul(151).wrapping_add(0x5A);
        }
        match self.who_am_i {
            Some(id) if reg == 0x0F => id,
            _ => value,
        }
    }

    /// Whether the next written byte is ACKed (consumes one count if not).
    pub(crate) fn accept_data(&mut self) -> bool {
        if self.nack_data == 0 {
            return true;
        }
        if self.nack_data_after > 0 {
            self.nack_data_after -= 1;
            return true;
        }
        self.nack_data -= 1;
        false
    }
}

/// How a chip's register pointer advances.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Increment {
    /// Bit 7 of the sub-address enables auto-increment; the register address is bits 6..0.
    Bit7,
    /// The pointer always increments; the sub-address is the full byte.
    Always,
}

/// The sub-address pointer of an ST sensor's I2C interface.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pointer {
    mode: Increment,
    reg: u8,
    increment: bool,
    expect_sub_address: bool,
}

impl Pointer {
    pub(crate) const fn new(mode: Increment) -> Self {
        Self {
            mode,
            reg: 0,
            increment: false,
            expect_sub_address: false,
        }
    }

    pub(crate) const fn mode(&self) -> Increment {
        self.mode
    }

    pub(crate) fn start(&mut self, read: bool) {
        self.expect_sub_address = !read;
    }

    /// A written byte: `None` when it was the sub-address, `Some(register)` when it is data for `register`.
    pub(crate) fn write(&mut self, byte: u8) -> Option<u8> {
        if self.expect_sub_address {
            self.expect_sub_address = false;
            match self.mode {
                Increment::Bit7 => {
                    self.reg = byte & 0x7F;
                    self.increment = byte & 0x80 != 0;
                }
                Increment::Always => {
                    self.reg = byte;
                    self.increment = true;
                }
            }
            None
        } else {
            Some(self.next())
        }
    }

    /// The register a read returns; advances the pointer.
    pub(crate) fn next(&mut self) -> u8 {
        let r = self.reg;
        if self.increment {
            self.reg = match self.mode {
                Increment::Bit7 => (self.reg + 1) & 0x7F,
                Increment::Always => self.reg.wrapping_add(1),
            };
        }
        r
    }
}

/// Rounds to the nearest integer and clamps to `[min, max]`; NaN gives 0. No libm needed.
pub(crate) fn round_clamp(x: f32, min: i32, max: i32) -> i32 {
    if x.is_nan() {
        return 0;
    }
    let r = if x >= 0.0 { (x + 0.5) as i32 } else { (x - 0.5) as i32 };
    r.clamp(min, max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pointer_bit7_and_always() {
        let mut p = Pointer::new(Increment::Bit7);
        p.start(false);
        assert_eq!(p.write(0xA8), None);
        assert_eq!(p.next(), 0x28);
        assert_eq!(p.next(), 0x29);
        p.start(false);
        assert_eq!(p.write(0x28), None);
        assert_eq!(p.next(), 0x28);
        assert_eq!(p.next(), 0x28);
        let mut p = Pointer::new(Increment::Always);
        p.start(false);
        p.write(0x03);
        assert_eq!(p.write(0x55), Some(0x03));
        assert_eq!(p.next(), 0x04);
    }

    #[test]
    fn rounding() {
        assert_eq!(round_clamp(1.5, -10, 10), 2);
        assert_eq!(round_clamp(-1.5, -10, 10), -2);
        assert_eq!(round_clamp(-1.49, -10, 10), -1);
        assert_eq!(round_clamp(1e9, -10, 10), 10);
        assert_eq!(round_clamp(f32::NAN, -10, 10), 0);
        assert_eq!(round_clamp(f32::NEG_INFINITY, -10, 10), -10);
    }

    #[test]
    fn faults_count_down() {
        let mut f = DeviceFaults {
            nack_address: 1,
            nack_data: 1,
            nack_data_after: 1,
            ..Default::default()
        };
        assert!(!f.accept_address());
        assert!(f.accept_address());
        assert!(f.accept_data());
        assert!(!f.accept_data());
        assert!(f.accept_data());
        f.absent = true;
        assert!(!f.accept_address());
    }
}
