//! Register-map model of the LSM303DLHC / LSM303DLM / LSM303DLH magnetometer.

use archytas_math::Vector3;

use super::chip::{ChipCore, RegisterMap};
use super::{round_clamp, DeviceFaults, Increment};

/// Which magnetometer a [`Lsm303MagSim`] models.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SimMagChip {
    /// LSM303DLHC: outputs X, Z, Y; WHO_AM_I_M (undocumented) 0x3C; temperature sensor at 0x31/0x32.
    Lsm303dlhc,
    /// LSM303DLM: outputs X, Z, Y; WHO_AM_I_M 0x3C; same gains as the DLHC.
    Lsm303dlm,
    /// LSM303DLH: outputs X, Y, Z; no WHO_AM_I_M (reads 0x00); its own gains.
    Lsm303dlh,
}

const CRA_REG_M: u8 = 0x00;
const CRB_REG_M: u8 = 0x01;
const MR_REG_M: u8 = 0x02;
const SR_REG_M: u8 = 0x09;
const WHO_AM_I_M: u8 = 0x0F;
const TEMP_OUT_H_M: u8 = 0x31;
const TEMP_OUT_L_M: u8 = 0x32;

/// Gains in LSB/gauss, XY then Z, for GN = 1..7 (independent transcription of the datasheets' tables).
const GAIN_DLHC_DLM: [(f32, f32); 7] = [
    (1100.0, 980.0),
    (855.0, 760.0),
    (670.0, 600.0),
    (450.0, 400.0),
    (400.0, 355.0),
    (330.0, 295.0),
    (230.0, 205.0),
];
const GAIN_DLH: [(f32, f32); 7] = [
    (1055.0, 950.0),
    (795.0, 710.0),
    (635.0, 570.0),
    (430.0, 385.0),
    (375.0, 335.0),
    (320.0, 285.0),
    (230.0, 205.0),
];

/// The value an axis reads when its measurement overflows.
pub const MAG_OVERFLOW: i16 = -4096;

/// Simulated LSM303 magnetometer: the sub-address **always** auto-increments (bit 7 is not special), outputs
/// big-endian in register order X, Z, Y (DLHC, DLM) or X, Y, Z (DLH), gain from CRB_REG_M.GN with separate XY
/// and Z sensitivities, −4096 on overflow (outside −2048..2047), IRA/IRB/IRC = 'H', '4', '3', WHO_AM_I_M,
/// SR_REG_M.DRDY (cleared once all six output bytes were read; LOCK while partly read), continuous / single /
/// sleep modes from MR_REG_M (a single conversion returns the mode to sleep), DLHC temperature sensor
/// (12 bits, left-justified in TEMP_OUT_H/L_M).
///
/// Power-on state: CRA 0x10 (15 Hz), CRB 0x20 (±1.3 gauss), MR 0x03 (sleep).
#[derive(Clone, Debug)]
pub struct Lsm303MagSim {
    chip: SimMagChip,
    core: ChipCore,
    temperature: i16,
    drdy: bool,
    read_mask: u8,
}

/// Power-on register values: 15 Hz, ±1.3 gauss, sleep.
const POWER_ON: &[(u8, u8)] = &[(CRA_REG_M, 0x10), (CRB_REG_M, 0x20), (MR_REG_M, 0x03)];

impl Lsm303MagSim {
    /// A chip at 7-bit `address` (0x1E on all three), with power-on register values.
    pub fn new(chip: SimMagChip, address: u8) -> Self {
        Self {
            chip,
            core: ChipCore::new(address, Increment::Always, POWER_ON),
            temperature: 0,
            drdy: false,
            read_mask: 0,
        }
    }

    /// An LSM303DLHC magnetometer at 0x1E.
    pub fn lsm303dlhc() -> Self {
        Self::new(SimMagChip::Lsm303dlhc, 0x1E)
    }

    /// An LSM303DLM magnetometer at 0x1E.
    pub fn lsm303dlm() -> Self {
        Self::new(SimMagChip::Lsm303dlm, 0x1E)
    }

    /// An LSM303DLH magnetometer at 0x1E.
    pub fn lsm303dlh() -> Self {
        Self::new(SimMagChip::Lsm303dlh, 0x1E)
    }

    /// The modelled chip.
    pub fn chip(&self) -> SimMagChip {
        self.chip
    }

    /// Sets the magnetic field (µT, chip frame) and latches a new sample if converting.
    pub fn set_field(&mut self, field: Vector3<f32>) {
        self.core.set_stimulus(field);
        self.sample();
    }

    /// Makes the outputs read exactly `counts` (X, Y, Z) and latches a sample.
    pub fn set_raw(&mut self, counts: [i16; 3]) {
        self.core.set_raw(counts);
        self.sample();
    }

    /// Sets the temperature sensor's 12-bit value (8 digits per °C, unspecified offset; DLHC only).
    pub fn set_temperature_raw(&mut self, raw: i16) {
        self.temperature = raw.clamp(-2048, 2047);
    }

    /// Gain from CRB_REG_M.GN, (XY, Z) in LSB/gauss. GN = 0 is not a valid setting; the model uses GN = 1.
    pub fn gain(&self) -> (f32, f32) {
        let gn = (self.core.reg(CRB_REG_M) >> 5) as usize;
        let table = match self.chip {
            SimMagChip::Lsm303dlh => &GAIN_DLH,
            _ => &GAIN_DLHC_DLM,
        };
        table[gn.max(1) - 1]
    }

    /// Latches a conversion of the current stimulus if in continuous or single mode.
    pub fn sample(&mut self) {
        let mode = self.core.reg(MR_REG_M) & 0x03;
        if mode >= 2 {
            return; // sleep
        }
        let (xy, z) = self.gain();
        self.core.latch(0x07, |axis, field| {
            let gain = if axis == 2 { z } else { xy };
            let counts = round_clamp(field * 0.01 * gain, -4097, 4097);
            if (-2048..=2047).contains(&counts) {
                counts as i16
            } else {
                MAG_OVERFLOW
            }
        });
        self.drdy = true;
        self.read_mask = 0;
        if mode == 1 {
            self.core.regs[MR_REG_M as usize] = (self.core.reg(MR_REG_M) & !0x03) | 0x03;
        }
    }

    /// Number of conversions latched so far.
    pub fn sample_count(&self) -> u32 {
        self.core.sample_count()
    }

    /// The current output counts (X, Y, Z).
    pub fn output(&self) -> [i16; 3] {
        self.core.output()
    }

    /// Which axis (0 = X, 1 = Y, 2 = Z) the output register pair at `reg` (0x03, 0x05, 0x07) holds.
    fn axis_at(&self, pair: u8) -> usize {
        match (self.chip, pair) {
            (_, 0) => 0,
            (SimMagChip::Lsm303dlh, 1) => 1,
            (SimMagChip::Lsm303dlh, _) => 2,
            (_, 1) => 2,
            _ => 1,
        }
    }

    /// A register's value as the master would read it, without read side effects.
    pub fn register(&self, reg: u8) -> u8 {
        match reg {
            0x03..=0x08 => {
                let i = reg - 0x03;
                self.core.output_byte(self.axis_at(i / 2), i % 2 == 0)
            }
            SR_REG_M => (self.drdy as u8) | (((self.read_mask != 0 && self.drdy) as u8) << 1),
            0x0A => b'H',
            0x0B => b'4',
            0x0C => b'3',
            WHO_AM_I_M => match self.chip {
                SimMagChip::Lsm303dlh => 0x00,
                _ => 0x3C,
            },
            TEMP_OUT_H_M if self.chip == SimMagChip::Lsm303dlhc => (self.temperature >> 4) as u8,
            TEMP_OUT_L_M if self.chip == SimMagChip::Lsm303dlhc => ((self.temperature & 0x0F) << 4) as u8,
            CRA_REG_M | CRB_REG_M | MR_REG_M => self.core.reg(reg),
            _ => 0,
        }
    }

    /// The chip loses power and comes back: registers at their power-on values (powered down / asleep), outputs
    /// and status cleared. The stimulus and the injected faults stay.
    pub fn power_cycle(&mut self) {
        self.core.power_cycle();
        self.drdy = false;
    }

    /// Device faults to inject.
    pub fn faults_mut(&mut self) -> &mut DeviceFaults {
        self.core.faults_mut()
    }
}

impl RegisterMap for Lsm303MagSim {
    fn core(&self) -> &ChipCore {
        &self.core
    }

    fn core_mut(&mut self) -> &mut ChipCore {
        &mut self.core
    }

    fn write_register(&mut self, reg: u8, value: u8) {
        match reg {
            CRA_REG_M | CRB_REG_M => self.core.regs[reg as usize] = value,
            MR_REG_M => {
                self.core.regs[reg as usize] = value;
                self.sample();
            }
            _ => {}
        }
    }

    fn read_register(&mut self, reg: u8) -> u8 {
        let v = self.register(reg);
        if let 0x03..=0x08 = reg {
            self.read_mask |= 1 << (reg - 0x03);
            if self.read_mask == 0x3F {
                self.drdy = false;
                self.read_mask = 0;
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::chip::test_bus::{read, write};

    #[test]
    fn dlhc_order_x_z_y_big_endian_at_1_3_gauss() {
        let mut d = Lsm303MagSim::lsm303dlhc();
        write(&mut d, &[0x02, 0x00]);
        // 10 µT = 0.1 gauss: X 110, Y -110, Z 0.5 gauss = 490 digits.
        d.set_field(Vector3::new(10.0, -10.0, 50.0));
        let mut b = [0u8; 7];
        read(&mut d, 0x03, &mut b);
        assert_eq!(b, [0x00, 110, 0x01, 0xEA, 0xFF, 0x92, 0x00]);
        let mut id = [0u8; 3];
        read(&mut d, 0x0A, &mut id);
        assert_eq!(&id, b"H43");
    }

    #[test]
    fn dlh_order_and_gain_and_overflow() {
        let mut d = Lsm303MagSim::lsm303dlh();
        write(&mut d, &[0x01, 0xE0]); // ±8.1 gauss: 230 / 205
        write(&mut d, &[0x02, 0x00]);
        d.set_field(Vector3::new(100.0, 200.0, 2000.0)); // 1 gauss -> 230; 2 -> 460; 20 gauss overflows
        let mut b = [0u8; 6];
        read(&mut d, 0x03, &mut b);
        assert_eq!(b, [0x00, 230, 0x01, 0xCC, 0xF0, 0x00]);
    }

    #[test]
    fn single_mode_returns_to_sleep_and_drdy_clears() {
        let mut d = Lsm303MagSim::lsm303dlm();
        write(&mut d, &[0x02, 0x01]);
        assert_eq!(d.register(0x02), 0x03);
        assert_eq!(d.register(0x09), 0x01);
        let mut b = [0u8; 3];
        read(&mut d, 0x03, &mut b);
        assert_eq!(d.register(0x09), 0x03); // locked while partly read
        let mut b = [0u8; 3];
        read(&mut d, 0x06, &mut b);
        assert_eq!(d.register(0x09), 0x00);
        d.set_field(Vector3::new(1.0, 1.0, 1.0));
        assert_eq!(d.sample_count(), 1);
    }
}
