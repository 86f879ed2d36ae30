//! The machinery the three simulated chips share: a TWI target with a sub-address pointer and fault injection
//! over a 64-byte register file, a 3-axis stimulus latched into output counts, and the L3G / LSM303
//! accelerometer output block (OUT_X_L..OUT_Z_H with the BLE bit, STATUS_REG data-available / overrun).
//!
//! Each chip model owns a [`ChipCore`], configured with its address, auto-increment rule and power-on
//! registers, and implements [`RegisterMap`] (its register map and side effects); the [`TwiTarget`] protocol
//! (faults, pointer, register reads and writes) is written once, for every `RegisterMap`.

use archytas_math::Vector3;

use super::{DeviceFaults, Increment, Pointer, TwiTarget};

/// Size of every model's register file (sub-addresses 0x00..0x3F).
pub(crate) const REGISTERS: usize = 0x40;

/// State every simulated chip has: bus address, sub-address pointer, injected faults, register file,
/// stimulus (SI units, chip frame) and latched output counts.
#[derive(Clone, Debug)]
pub(crate) struct ChipCore {
    address: u8,
    pointer: Pointer,
    faults: DeviceFaults,
    /// Register values `(register, value)` after power-on or reboot; all others are 0.
    power_on: &'static [(u8, u8)],
    /// The register file (what the master wrote, or the power-on values).
    pub(crate) regs: [u8; REGISTERS],
    /// The physical stimulus per chip axis (X, Y, Z), in the chip's SI unit.
    stimulus: [f32; 3],
    /// The latched output counts (X, Y, Z).
    out: [i16; 3],
    raw_override: Option<[i16; 3]>,
    samples: u32,
}

impl ChipCore {
    /// A chip at 7-bit `address` whose pointer advances as `increment`, with the `power_on` register values.
    pub(crate) fn new(address: u8, increment: Increment, power_on: &'static [(u8, u8)]) -> Self {
        let mut core = Self {
            address,
            pointer: Pointer::new(increment),
            faults: DeviceFaults::default(),
            power_on,
            regs: [0; REGISTERS],
            stimulus: [0.0; 3],
            out: [0; 3],
            raw_override: None,
            samples: 0,
        };
        core.reset_registers();
        core
    }

    /// Puts the register file back to its power-on values (reboot).
    pub(crate) fn reset_registers(&mut self) {
        self.regs = [0; REGISTERS];
        for &(reg, value) in self.power_on {
            self.regs[reg as usize] = value;
        }
    }

    /// Power lost and back: registers at their power-on values, outputs 0, pointer reset (the stimulus and
    /// the injected faults stay: they are the world, not the chip).
    pub(crate) fn power_cycle(&mut self) {
        self.reset_registers();
        self.out = [0; 3];
        self.raw_override = None;
        self.pointer = Pointer::new(self.pointer.mode());
    }

    /// The value of register `reg` in the register file.
    pub(crate) fn reg(&self, reg: u8) -> u8 {
        self.regs[reg as usize]
    }

    /// Sets the stimulus (chip frame, SI units) and ends any raw override. The caller latches a sample.
    pub(crate) fn set_stimulus(&mut self, v: Vector3<f32>) {
        self.stimulus = [v.x, v.y, v.z];
        self.raw_override = None;
    }

    /// Makes the outputs latch exactly `counts` until the next [`set_stimulus`](Self::set_stimulus). The caller
    /// latches a sample.
    pub(crate) fn set_raw(&mut self, counts: [i16; 3]) {
        self.raw_override = Some(counts);
    }

    /// Latches a sample on the axes whose bit is set in `axes` (bit n = axis n): the raw override if there is
    /// one, else `encode(axis, stimulus)`; counts the sample.
    pub(crate) fn latch(&mut self, axes: u8, mut encode: impl FnMut(usize, f32) -> i16) {
        for axis in 0..3 {
            if axes & (1 << axis) == 0 {
                continue;
            }
            self.out[axis] = match self.raw_override {
                Some(c) => c[axis],
                None => encode(axis, self.stimulus[axis]),
            };
        }
        self.samples = self.samples.wrapping_add(1);
    }

    /// Number of samples latched so far.
    pub(crate) fn sample_count(&self) -> u32 {
        self.samples
    }

    /// The latched output counts (X, Y, Z).
    pub(crate) fn output(&self) -> [i16; 3] {
        self.out
    }

    /// One byte of an axis's output: the high byte if `high`, else the low byte.
    pub(crate) fn output_byte(&self, axis: usize, high: bool) -> u8 {
        let v = self.out[axis];
        if high {
            (v >> 8) as u8
        } else {
            v as u8
        }
    }

    /// The injected faults.
    pub(crate) fn faults_mut(&mut self) -> &mut DeviceFaults {
        &mut self.faults
    }
}

/// A chip's register map on top of its [`ChipCore`]. Every `RegisterMap` is a [`TwiTarget`]: faults are
/// applied first, the first written byte sets the sub-address, later written bytes go to
/// [`write_register`](Self::write_register) and reads come from [`read_register`](Self::read_register) at the
/// advancing pointer.
pub(crate) trait RegisterMap {
    /// The shared state.
    fn core(&self) -> &ChipCore;
    /// The shared state, mutably.
    fn core_mut(&mut self) -> &mut ChipCore;
    /// The master writes `value` to `reg` (ignored if the register is not writable).
    fn write_register(&mut self, reg: u8, value: u8);
    /// The master reads `reg` (with the chip's read side effects).
    fn read_register(&mut self, reg: u8) -> u8;
}

impl<M: RegisterMap> TwiTarget for M {
    fn address(&self) -> u8 {
        self.core().address
    }

    fn on_start(&mut self, read: bool) -> bool {
        let core = self.core_mut();
        if !core.faults.accept_address() {
            return false;
        }
        core.pointer.start(read);
        true
    }

    fn on_write(&mut self, byte: u8) -> bool {
        let core = self.core_mut();
        if !core.faults.accept_data() {
            return false;
        }
        if let Some(reg) = core.pointer.write(byte) {
            self.write_register(reg, byte);
        }
        true
    }

    fn on_read(&mut self) -> u8 {
        let reg = self.core_mut().pointer.next();
        let value = self.read_register(reg);
        self.core_mut().faults.filter_read(reg, value)
    }

    fn on_stop(&mut self) {}
}

/// First output register (OUT_X_L) of the L3G gyros and the LSM303 accelerometers.
pub(crate) const OUT_X_L: u8 = 0x28;
/// Last output register (OUT_Z_H).
pub(crate) const OUT_Z_H: u8 = 0x2D;

/// The output block of the L3G gyros and the LSM303 accelerometers: OUT_X_L..OUT_Z_H (0x28..0x2D) in axis
/// order, little-endian (big-endian with CTRL_REG4.BLE), and STATUS_REG: per-axis data available (bits 0..2,
/// set when the axis latches, cleared when its second byte is read), ZYXDA (bit 3, all three available),
/// per-axis overrun (bits 4..6, latched over unread data) and ZYXOR (bit 7, any overrun).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct AxisStatus(u8);

impl AxisStatus {
    /// The STATUS_REG value.
    pub(crate) fn bits(self) -> u8 {
        self.0
    }

    /// The axes in `axes` (bit n = axis n) latched a new sample.
    pub(crate) fn latched(&mut self, axes: u8) {
        for axis in 0..3 {
            if axes & (1 << axis) == 0 {
                continue;
            }
            if self.0 & (1 << axis) != 0 {
                self.0 |= 0x10 << axis; // overrun
            }
            self.0 |= 1 << axis;
        }
        self.update_summary_bits();
    }

    fn update_summary_bits(&mut self) {
        if self.0 & 0x07 == 0x07 {
            self.0 |= 0x08;
        } else {
            self.0 &= !0x08;
        }
        if self.0 & 0x70 != 0 {
            self.0 |= 0x80;
        } else {
            self.0 &= !0x80;
        }
    }

    /// The byte at output register `reg` (0x28..0x2D), `None` for any other register.
    pub(crate) fn output_register(core: &ChipCore, reg: u8, big_endian: bool) -> Option<u8> {
        if !(OUT_X_L..=OUT_Z_H).contains(&reg) {
            return None;
        }
        let i = (reg - OUT_X_L) as usize;
        let low = (i % 2 == 0) != big_endian;
        Some(core.output_byte(i / 2, !low))
    }

    /// The master read register `reg`: reading an axis's second output byte clears its data-available and
    /// overrun bits.
    pub(crate) fn on_read(&mut self, reg: u8) {
        if (OUT_X_L..=OUT_Z_H).contains(&reg) {
            let i = (reg - OUT_X_L) as usize;
            if i % 2 == 1 {
                let axis = i / 2;
                self.0 &= !((1 << axis) | (0x10 << axis));
                self.update_summary_bits();
            }
        }
    }
}

/// Byte-level transactions for the models' unit tests.
#[cfg(test)]
pub(crate) mod test_bus {
    use super::TwiTarget;

    /// One write transaction of `bytes` (sub-address first); every byte must be ACKed.
    pub(crate) fn write(d: &mut impl TwiTarget, bytes: &[u8]) {
        assert!(d.on_start(false));
        for &b in bytes {
            assert!(d.on_write(b));
        }
        d.on_stop();
    }

    /// Writes sub-address `sub`, then reads `out.len()` bytes after a repeated START.
    pub(crate) fn read(d: &mut impl TwiTarget, sub: u8, out: &mut [u8]) {
        assert!(d.on_start(false));
        assert!(d.on_write(sub));
        assert!(d.on_start(true));
        for b in out.iter_mut() {
            *b = d.on_read();
        }
        d.on_stop();
    }
}
