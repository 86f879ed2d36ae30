//! Register-map model of the LSM303DLHC / LSM303DLM / LSM303DLH accelerometer.

use archytas_math::Vector3;

use super::chip::{AxisStatus, ChipCore, RegisterMap, REGISTERS};
use super::{round_clamp, DeviceFaults, Increment};

/// Which accelerometer a [`Lsm303AccelSim`] models.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SimAccelChip {
    /// LSM303DLHC (MinIMU-9 v2): address 0x19; ODR in CTRL_REG1_A\[7:4\]; ±2/4/8/16 g; HR bit.
    Lsm303dlhc,
    /// LSM303DLM (MinIMU-9 v1): address 0x18 (SA0 low) or 0x19; PM/DR in CTRL_REG1_A; ±2/4/8 g; 12 bits.
    Lsm303dlm,
    /// LSM303DLH (MinIMU-9 v1): like the DLM.
    Lsm303dlh,
}

const CTRL_REG1_A: u8 = 0x20;
const CTRL_REG4_A: u8 = 0x23;
const CTRL_REG5_A: u8 = 0x24;
const STATUS_REG_A: u8 = 0x27;

/// 1 g in m/s² (the chips' "mg" are standard gravity).
const G: f32 = archytas_math::STANDARD_GRAVITY as f32;

/// Simulated LSM303 accelerometer: sub-address auto-increment on bit 7, 12-bit left-justified little-endian
/// outputs (big-endian with CTRL_REG4_A.BLE), sensitivity from CTRL_REG4_A.FS (DLHC 1/2/4/12 mg per digit for
/// ±2/4/8/16 g; DLM/DLH 1/2/3.9 mg for ±2/4/8 g, FS = 11 for ±8 g), STATUS_REG_A data-available and overrun
/// bits, power-down and per-axis enables from CTRL_REG1_A, reboot via CTRL_REG5_A.BOOT (DLHC).
///
/// On the DLHC the resolution follows the mode: 12 bits with CTRL_REG4_A.HR, 10 bits in normal mode, 8 bits
/// in low-power mode (CTRL_REG1_A.LPen): the low bits of the left-justified value read zero. The DLM/DLH
/// always give 12 bits. Samples are latched as for [`L3gSim`](super::L3gSim).
#[derive(Clone, Debug)]
pub struct Lsm303AccelSim {
    chip: SimAccelChip,
    core: ChipCore,
    status: AxisStatus,
}

/// Power-on register values: powered down, all axes enabled.
const POWER_ON: &[(u8, u8)] = &[(CTRL_REG1_A, 0x07)];

impl Lsm303AccelSim {
    /// A chip at 7-bit `address`, with power-on register values (powered down, CTRL_REG1_A = 0x07).
    pub fn new(chip: SimAccelChip, address: u8) -> Self {
        Self {
            chip,
            core: ChipCore::new(address, Increment::Bit7, POWER_ON),
            status: AxisStatus::default(),
        }
    }

    /// An LSM303DLHC accelerometer at 0x19.
    pub fn lsm303dlhc() -> Self {
        Self::new(SimAccelChip::Lsm303dlhc, 0x19)
    }

    /// An LSM303DLM accelerometer at 0x18 (SA0 low, as Pololu's DLM boards are wired).
    pub fn lsm303dlm() -> Self {
        Self::new(SimAccelChip::Lsm303dlm, 0x18)
    }

    /// An LSM303DLH accelerometer at 0x18.
    pub fn lsm303dlh() -> Self {
        Self::new(SimAccelChip::Lsm303dlh, 0x18)
    }

    /// The modelled chip.
    pub fn chip(&self) -> SimAccelChip {
        self.chip
    }

    /// Sets the specific force (m/s², chip frame; level and still with z up it is (0, 0, +9.81)) and latches
    /// a new sample if the chip is measuring.
    pub fn set_specific_force(&mut self, force: Vector3<f32>) {
        self.core.set_stimulus(force);
        self.sample();
    }

    /// Makes the output registers read exactly `left_justified` (X, Y, Z, as 16-bit register pairs) and
    /// latches a sample.
    pub fn set_raw(&mut self, left_justified: [i16; 3]) {
        self.core.set_raw(left_justified);
        self.sample();
    }

    fn powered(&self) -> bool {
        let c1 = self.core.reg(CTRL_REG1_A);
        match self.chip {
            SimAccelChip::Lsm303dlhc => c1 >> 4 != 0,
            _ => c1 >> 5 != 0,
        }
    }

    /// Sensitivity from CTRL_REG4_A.FS, mg per digit of the 12-bit value.
    pub fn sensitivity_mg(&self) -> f32 {
        let fs = (self.core.reg(CTRL_REG4_A) >> 4) & 0x03;
        match (self.chip, fs) {
            (_, 0) => 1.0,
            (_, 1) => 2.0,
            (SimAccelChip::Lsm303dlhc, 2) => 4.0,
            (SimAccelChip::Lsm303dlhc, _) => 12.0,
            // FS = 10 is not a valid setting on the DLM/DLH; the model treats it like 11 (±8 g).
            _ => 3.9,
        }
    }

    /// Number of low bits of the 12-bit value that read zero in the current mode.
    fn dropped_bits(&self) -> u32 {
        if self.chip != SimAccelChip::Lsm303dlhc {
            return 0;
        }
        if self.core.reg(CTRL_REG1_A) & 0x08 != 0 {
            4
        } else if self.core.reg(CTRL_REG4_A) & 0x08 != 0 {
            0
        } else {
            2
        }
    }

    /// Latches a new sample of the current stimulus (data-ready), if powered and enabled.
    pub fn sample(&mut self) {
        if !self.powered() {
            return;
        }
        let axes = self.core.reg(CTRL_REG1_A) & 0x07;
        let sens = self.sensitivity_mg();
        let drop = self.dropped_bits();
        self.core.latch(axes, |_, force| {
            let mg = force / G * 1000.0;
            let counts = round_clamp(mg / sens, -2048, 2047);
            let counts = (counts >> drop) << drop;
            (counts << 4) as i16
        });
        self.status.latched(axes);
    }

    /// Number of samples latched so far.
    pub fn sample_count(&self) -> u32 {
        self.core.sample_count()
    }

    /// The current output registers (X, Y, Z; 16-bit left-justified).
    pub fn output(&self) -> [i16; 3] {
        self.core.output()
    }

    /// A register's value as the master would read it, without read side effects.
    pub fn register(&self, reg: u8) -> u8 {
        let reg = reg & 0x7F;
        let big_endian = self.core.reg(CTRL_REG4_A) & 0x40 != 0;
        if let Some(byte) = AxisStatus::output_register(&self.core, reg, big_endian) {
            return byte;
        }
        match reg {
            STATUS_REG_A => self.status.bits(),
            r if (r as usize) < REGISTERS => self.core.reg(r),
            _ => 0,
        }
    }

    fn writable(&self, reg: u8) -> bool {
        match self.chip {
            SimAccelChip::Lsm303dlhc => {
                matches!(reg, 0x20..=0x26 | 0x2E | 0x30 | 0x32..=0x34 | 0x36..=0x38 | 0x3A..=0x3D)
            }
            _ => matches!(reg, 0x20..=0x26 | 0x30 | 0x32 | 0x33 | 0x34 | 0x36 | 0x37),
        }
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

impl RegisterMap for Lsm303AccelSim {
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
        if reg == CTRL_REG5_A && value & 0x80 != 0 && self.chip == SimAccelChip::Lsm303dlhc {
            self.core.reset_registers();
            return;
        }
        self.core.regs[reg as usize] = value;
        if reg == CTRL_REG1_A {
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
    fn seed_dlhc_setting_one_g_on_z() {
        let mut d = Lsm303AccelSim::lsm303dlhc();
        write(&mut d, &[0x20, 0x47]);
        write(&mut d, &[0x23, 0x28]); // HR, ±8 g: 4 mg per digit
        d.set_specific_force(Vector3::new(0.0, -G * 0.5, G));
        let mut b = [0u8; 6];
        read(&mut d, 0xA8, &mut b);
        // 1000 mg / 4 = 250 -> 250 << 4 = 4000 = 0x0FA0; -125 << 4 = -2000 = 0xF830.
        assert_eq!(b, [0, 0, 0x30, 0xF8, 0xA0, 0x0F]);
    }

    #[test]
    fn dlhc_normal_mode_is_10_bit_and_dlm_fs_11_is_8g() {
        let mut d = Lsm303AccelSim::lsm303dlhc();
        write(&mut d, &[0x20, 0x47]);
        write(&mut d, &[0x23, 0x00]); // ±2 g, normal mode
        d.set_specific_force(Vector3::new(0.007 * G, 0.0, 0.0)); // 7 mg -> 7 counts -> 4 at 10 bits
        assert_eq!(d.output()[0], 4 << 4);
        let mut d = Lsm303AccelSim::lsm303dlm();
        write(&mut d, &[0x20, 0x27]);
        write(&mut d, &[0x23, 0x30]);
        d.set_specific_force(Vector3::new(0.0, 0.0, 9.0 * G)); // 9000 mg / 3.9 saturates at +2047
        assert_eq!(d.output(), [0, 0, 2047 << 4]);
    }
}
