//! `embedded-hal` I2C bus over simulated devices.

use core::cell::RefCell;

use embedded_hal::i2c::{ErrorKind, ErrorType, I2c, NoAcknowledgeSource, Operation};

use super::Targets;

/// Errors a [`SimBus`] transaction can end with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimBusError {
    /// No device ACKed the address (absent device or injected NACK).
    NoAcknowledgeAddress,
    /// The device NACKed a written byte (injected).
    NoAcknowledgeData,
    /// Injected arbitration loss.
    ArbitrationLoss,
    /// Injected bus error (misplaced START/STOP).
    Bus,
    /// The bus is stuck (a device holds SDA or SCL low, see [`SimBus::set_stuck`]): the transaction timed out,
    /// as the [`I2c`] contract of this crate's drivers requires of a real bus implementation.
    Timeout,
}

impl embedded_hal::i2c::Error for SimBusError {
    fn kind(&self) -> ErrorKind {
        match self {
            SimBusError::NoAcknowledgeAddress => ErrorKind::NoAcknowledge(NoAcknowledgeSource::Address),
            SimBusError::NoAcknowledgeData => ErrorKind::NoAcknowledge(NoAcknowledgeSource::Data),
            SimBusError::ArbitrationLoss => ErrorKind::ArbitrationLoss,
            SimBusError::Bus => ErrorKind::Bus,
            SimBusError::Timeout => ErrorKind::Other,
        }
    }
}

/// An I2C bus with simulated devices attached; implements [`embedded_hal::i2c::I2c`].
///
/// Each transaction is played byte by byte through the devices' [`TwiTarget`](super::TwiTarget) methods: a
/// START (and a repeated START whenever the direction changes), the address phase, the bytes, then a STOP.
/// Addresses no device answers are NACKed ([`SimBusError::NoAcknowledgeAddress`]).
#[derive(Clone, Debug)]
pub struct SimBus<D> {
    devices: D,
    fail_in: Option<(u32, SimBusError)>,
    stuck: bool,
    transactions: u32,
}

impl<D: Targets> SimBus<D> {
    /// A bus with `devices` attached.
    pub const fn new(devices: D) -> Self {
        Self {
            devices,
            fail_in: None,
            stuck: false,
            transactions: 0,
        }
    }

    /// A handle implementing `I2c` over a shared bus, so the test can reach the devices between transactions.
    pub fn shared(cell: &RefCell<Self>) -> SharedSimBus<'_, D> {
        SharedSimBus { cell }
    }

    /// The attached devices.
    pub fn devices(&self) -> &D {
        &self.devices
    }

    /// The attached devices, mutably (to change the stimulus or inject device faults).
    pub fn devices_mut(&mut self) -> &mut D {
        &mut self.devices
    }

    /// Gives the devices back.
    pub fn into_devices(self) -> D {
        self.devices
    }

    /// Makes the transaction `n` transactions from now (`0` = the next one) fail with `error` before any byte
    /// reaches a device. Replaces a previously injected, not yet triggered failure.
    pub fn fail_transaction(&mut self, n: u32, error: SimBusError) {
        self.fail_in = Some((n, error));
    }

    /// While `stuck`, every transaction fails with [`SimBusError::Timeout`] before any byte reaches a device (a
    /// line held low: a real bus implementation must time out rather than hang).
    pub fn set_stuck(&mut self, stuck: bool) {
        self.stuck = stuck;
    }

    /// Whether an injected transaction failure is still pending.
    pub fn failure_pending(&self) -> bool {
        self.fail_in.is_some()
    }

    /// Number of transactions started on this bus (including failed ones).
    pub fn transaction_count(&self) -> u32 {
        self.transactions
    }

    fn run(&mut self, address: u8, operations: &mut [Operation<'_>]) -> Result<(), SimBusError> {
        self.transactions = self.transactions.wrapping_add(1);
        if self.stuck {
            return Err(SimBusError::Timeout);
        }
        if let Some((n, error)) = self.fail_in {
            if n == 0 {
                self.fail_in = None;
                return Err(error);
            }
            self.fail_in = Some((n - 1, error));
        }
        let Some(device) = self.devices.target(address) else {
            return Err(SimBusError::NoAcknowledgeAddress);
        };
        let mut direction: Option<bool> = None;
        for op in operations.iter_mut() {
            let read = matches!(op, Operation::Read(_));
            if direction != Some(read) {
                if !device.on_start(read) {
                    device.on_stop();
                    return Err(SimBusError::NoAcknowledgeAddress);
                }
                direction = Some(read);
            }
            match op {
                Operation::Write(bytes) => {
                    for &b in bytes.iter() {
                        if !device.on_write(b) {
                            device.on_stop();
                            return Err(SimBusError::NoAcknowledgeData);
                        }
                    }
                }
                Operation::Read(buf) => {
                    for b in buf.iter_mut() {
                        *b = device.on_read();
                    }
                }
            }
        }
        if direction.is_some() {
            device.on_stop();
        }
        Ok(())
    }
}

impl<D> ErrorType for SimBus<D> {
    type Error = SimBusError;
}

impl<D: Targets> I2c for SimBus<D> {
    fn transaction(&mut self, address: u8, operations: &mut [Operation<'_>]) -> Result<(), Self::Error> {
        self.run(address, operations)
    }
}

#[cfg(feature = "async")]
impl<D: Targets> embedded_hal_async::i2c::I2c for SimBus<D> {
    async fn transaction(&mut self, address: u8, operations: &mut [Operation<'_>]) -> Result<(), Self::Error> {
        self.run(address, operations)
    }
}

/// An `I2c` handle over a `RefCell<SimBus>`: borrows the bus for each transaction only, so the test keeps
/// access to the devices (through the same `RefCell`) while a driver owns this handle.
#[derive(Debug)]
pub struct SharedSimBus<'a, D> {
    cell: &'a RefCell<SimBus<D>>,
}

impl<D> ErrorType for SharedSimBus<'_, D> {
    type Error = SimBusError;
}

impl<D: Targets> I2c for SharedSimBus<'_, D> {
    fn transaction(&mut self, address: u8, operations: &mut [Operation<'_>]) -> Result<(), Self::Error> {
        self.cell.borrow_mut().run(address, operations)
    }
}

#[cfg(feature = "async")]
impl<D: Targets> embedded_hal_async::i2c::I2c for SharedSimBus<'_, D> {
    async fn transaction(&mut self, address: u8, operations: &mut [Operation<'_>]) -> Result<(), Self::Error> {
        self.cell.borrow_mut().run(address, operations)
    }
}
