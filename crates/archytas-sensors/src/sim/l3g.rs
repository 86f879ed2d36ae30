//! Register-map model of the L3G family of gyroscopes.

use archytas_math::Vector3;

use super::chip::{AxisStatus, ChipCore, RegisterMap, REGISTERS};
use super::{round_clamp, DeviceFaults, Increment};

/// Which L3G-family chip a [`L3gSim`] models (sets WHO_AM_I and the extra registers).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SimGyroChip {
    /// L3GD20, WHO_AM_I 0xD4 (MinIMU-9 v2), addresses 0x6A/0x6B.
    L3gd20,
    /// L3GD20H, WHO_AM_I 0xD7 (MinIMU-9 v3), addresses 0x6A/0x6B; has LOW_ODR (0x39).
    L3gd20h,
    /// L3G4200D, WHO_AM_I 0xD3 (MinIMU-9 v1), addresses 0x68/0x69.
    L3g4200d,
    /// I3G4250D, WHO_AM_I 0xD3 (newer STM32F3 Discovery boards), addresses 0x68/0x69.
    I3g4250d,
}

impl SimGyroChip {
    /// The WHO_AM_I (0x0F) value.
    pub const fn who_am_i(self) -> u8 {
        match self {
            SimGyroChip::L3gd20 => 0xD4,
            SimGyroChip::L3gd20h => 0xD7,
            SimGyroChip::L3g4200d | SimGyroChip::I3g4250d => 0xD3,
        }
    }
}

const WHO_AM_I: u8 = 0x0F;
const CTRL_REG1: u8 = 0x20;
const CTRL_REG4: u8 = 0x23;
const CTRL_REG5: u8 = 0x24;
const OUT_TEMP: u8 = 0x26;
const STATUS_REG: u8 = 0x27;
const LOW_ODR: u8 = 0x39;

/// Simulated L3G gyroscope: register map, sub-address auto-increment on bit 7, little-endian outputs
/// (big-endian when CTRL_REG4.BLE is set), sensitivity from CTRL_REG4.FS (8.75 / 17.5 / 70 mdps per digit),
/// STATUS_REG data-available and overrun bits, OUT_TEMP, power-down and per-axis enables from CTRL_REG1,
/// reboot via CTRL_REG5.BOOT.
///
/// A new sample is latched whenever the stimulus changes ([`set_angular_rate`](Self::set_angular_rate)),
/// on [`sample`](Self::sample), and when CTRL_REG1 is written with the chip powered; only in normal mode
/// (PD = 1) and only for enabled axes. Reading the second byte of an axis clears its data-available bit;
/// latching over unread data sets the overrun bits. Block data update is stored but has no effect (samples
/// never change in the middle of a read).
#[derive(Clone, Debug)]
pub struct L3gSim {
    chip: SimGyroChip,
    core: ChipCore,
    temperature: i8,
    status: AxisStatus,
}

/// Power-on register values: powered down, all axes enabled.
const POWER_ON: &[(u8, u8)] = &[(CTRL_REG1, 0x07)];

impl L3gSim {
    /// A chip at 7-bit `address`, with power-on register values (powered down, CTRL_REG1 = 0x07).
    pub fn new(chip: SimGyroChip, address: u8) -> Self {
        Self {
            chip,
            core: ChipCore::new(address, Increment::Bit7, POWER_ON),
            temperature: 0,
            status: AxisStatus::default(),
        }
    }

    /// An L3GD20 at 0x6B (SA0 high, as on the MinIMU-9 v2).
    pub fn l3gd20() -> Self {
        Self::new(SimGyroChip::L3gd20, 0x6B)
    }

    /// An L3G4200D at 0x69 (SA0 high, as on the MinIMU-9 v1).
    pub fn l3g4200d() -> Self {
        Self::new(SimGyroChip::L3g4200d, 0x69)
    }

    /// The modelled chip.
    pub fn chip(&self) -> SimGyroChip {
        self.chip
    }

    /// Sets the angular rate (rad/s, chip frame) and latches a new sample if the chip is measuring.
    pub fn set_angular_rate(&mut self, rate: Vector3<f32>) {
        self.core.set_stimulus(rate);
        self.sample();
    }

    /// Makes the outputs read exactly `counts` (X, Y, Z) from now on (until the next `set_angular_rate`),
    /// and latches a sample. For edge cases such as −32768.
    pub fn set_raw(&mut self, counts: [i16; 3]) {
        self.core.set_raw(counts);
        self.sample();
    }

    /// Sets the OUT_TEMP register (the chip reports −1 digit per °C around an unspecified offset).
    pub fn set_temperature_raw(&mut self, raw: i8) {
        self.temperature = raw;
    }

    /// Latches a new sample of the current stimulus (data-ready), if powered and enabled.
    pub fn sample(&mut self) {
        let ctrl1 = self.core.reg(CTRL_REG1);
        if ctrl1 & 0x08 == 0 {
            return; // power-down
        }
        let sens = self.sensitivity_mdps() * 1e-3;
        // Disabled axes keep their output (sleep mode when all three are).
        let axes = ctrl1 & 0x07;
        self.core.latch(axes, |_, rate| {
            let dps = rate * (180.0 / core::f32::consts::PI);
            round_clamp(dps / sens, i16::MIN as i32, i16::MAX as i32) as i16
        });
        self.status.latched(axes);
    }

    /// Number of samples latched so far.
    pub fn sample_count(&self) -> u32 {
        self.core.sample_count()
    }

    /// Sensitivity from CTRL_REG4.FS, mdps per digit.
    pub fn sensitivity_mdps(&self) -> f32 {
        match (self.core.reg(CTRL_REG4) >> 4) & 0x03 {
            0 => 8.75,
            1 => 17.5,
            _ => 70.0,
        }
    }

    /// The current output counts (X, Y, Z).
    pub fn output(&self) -> [i16; 3] {
        self.core.output()
    }

    /// A register's value as the master would read it, without read side effects.
    pub fn register(&self, reg: u8) -> u8 {
        let reg = reg & 0x7F;
        let big_endian = self.core.reg(CTRL_REG4) & 0x40 != 0;
        if let Some(byte) = AxisStatus::output_register(&self.core, reg, big_endian) {
            return byte;
        }
        match reg {
            WHO_AM_I => self.chip.who_am_i(),
            OUT_TEMP => self.temperature as u8,
            STATUS_REG => self.status.bits(),
            0x2F => 0x20, // FIFO_SRC: empty
            0x31 => 0,    // INT1_SRC
            LOW_ODR if self.chip != SimGyroChip::L3gd20h => 0,
            r if (r as usize) < REGISTERS => self.core.reg(r),
            _ => 0,
        }
    }

    fn writable(&self, reg: u8) -> bool {
        matches!(reg, 0x20..=0x25 | 0x2E | 0x30 | 0x32..=0x38) || (reg == LOW_ODR && self.chip == SimGyroChip::L3gd20h)
    }

    /// The chip loses power and comes back: registers at their power-on values (powered down / asleep), outputs
    /// and status cleared. The stimulus and the injected faults stay.
    pub fn power_cycle(&mut self) {
        self.core.power_cycle();
        self.status = AxisStatus::default();
    }

    /// Device faults to inject.
    pub fn faults_mut(&mut self) -> &mut DeviceFaults {
        self.core.faults_mut()
    }
}

impl RegisterMap for L3gSim {
    fn core(&self) -> &ChipCore {
        &self.core
    }

    fn core_mut(&mut self) -> &mut ChipCore {
        &mut self.core
    }

    fn write_register(&mut self, reg: u8, value: u8) {
        if !self.writable(reg) {
            return;
        }
        if reg == CTRL_REG5 && value & 0x80 != 0 {
            self.core.reset_registers();
            return;
        }
        self.core.regs[reg as usize] = value;
        if reg == CTRL_REG1 {
            self.sample();
        }
    }

    fn read_register(&mut self, reg: u8) -> u8 {
        let v = self.register(reg);
        self.status.on_read(reg);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::chip::test_bus::{read, write};

    #[test]
    fn who_am_i_per_chip() {
        for (chip, id) in [
            (SimGyroChip::L3gd20, 0xD4),
            (SimGyroChip::L3gd20h, 0xD7),
            (SimGyroChip::L3g4200d, 0xD3),
            (SimGyroChip::I3g4250d, 0xD3),
        ] {
            let mut d = L3gSim::new(chip, 0x6B);
            let mut b = [0];
            read(&mut d, 0x0F, &mut b);
            assert_eq!(b[0], id);
        }
    }

    #[test]
    fn seed_setting_scales_at_70_mdps() {
        let mut d = L3gSim::l3gd20();
        write(&mut d, &[0x20, 0x0F]);
        write(&mut d, &[0x23, 0x20]);
        // 7 dps on x = 100 digits, -0.7 dps on y = -10 digits, 70 dps on z = 1000 digits.
        let k = core::f32::consts::PI / 180.0;
        d.set_angular_rate(Vector3::new(7.0 * k, -0.7 * k, 70.0 * k));
        let mut b = [0u8; 7];
        read(&mut d, 0x27 | 0x80, &mut b);
        assert_eq!(b[0], 0xFF); // the CTRL_REG1 write latched a first sample nobody read: overrun
        assert_eq!(&b[1..], &[100, 0, 0xF6, 0xFF, 0xE8, 0x03]);
        let mut s = [0];
        read(&mut d, 0x27, &mut s);
        assert_eq!(s[0], 0);
    }

    #[test]
    fn no_increment_without_bit7_and_big_endian_option() {
        let mut d = L3gSim::l3gd20();
        write(&mut d, &[0xA0, 0x0F, 0, 0, 0x40]); // CTRL_REG1..4 in one auto-increment write, BLE on
        assert_eq!(d.register(0x23), 0x40);
        d.set_raw([0x1234, 0, 0]);
        let mut b = [0u8; 2];
        read(&mut d, 0x28, &mut b);
        assert_eq!(b, [0x12, 0x12]);
    }

    #[test]
    fn powered_down_does_not_latch_and_overrun_sets() {
        let mut d = L3gSim::l3gd20();
        d.set_raw([5, 6, 7]);
        assert_eq!(d.output(), [0, 0, 0]);
        write(&mut d, &[0x20, 0x0F]);
        assert_eq!(d.output(), [5, 6, 7]);
        d.sample();
        assert_eq!(d.register(0x27), 0xFF);
        write(&mut d, &[0x24, 0x80]); // reboot
        assert_eq!(d.register(0x20), 0x07);
    }
}
