//! Register-map model of the LSM303DLHC / LSM303DLM / LSM303DLH magnetometer.

use archytas_math::Vector3;

use super::{round_clamp, DeviceFaults, Increment, Pointer, TwiTarget};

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
    address: u8,
    regs: [u8; 0x40],
    pointer: Pointer,
    field: [f32; 3],
    out: [i16; 3],
    raw_override: Option<[i16; 3]>,
    temperature: i16,
    drdy: bool,
    read_mask: u8,
    faults: DeviceFaults,
    samples: u32,
}

impl Lsm303MagSim {
    /// A chip at 7-bit `address` (0x1E on all three), with power-on register values.
    pub fn new(chip: SimMagChip, address: u8) -> Self {
        let mut regs = [0; 0x40];
        regs[CRA_REG_M as usize] = 0x10;
        regs[CRB_REG_M as usize] = 0x20;
        regs[MR_REG_M as usize] = 0x03;
        Self {
            chip,
            address,
            regs,
            pointer: Pointer::new(Increment::Always),
            field: [0.0; 3],
            out: [0; 3],
            raw_override: None,
            temperature: 0,
            drdy: false,
            read_mask: 0,
            faults: DeviceFaults::default(),
            samples: 0,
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
        self.field = [field.x, field.y, field.z];
        self.raw_override = None;
        self.sample();
    }

    /// Makes the outputs read exactly `counts` (X, Y, Z) and latches a sample.
    pub fn set_raw(&mut self, counts: [i16; 3]) {
        self.raw_override = Some(counts);
        self.sample();
    }

    /// Sets the temperature sensor's 12-bit value (8 digits per °C, unspecified offset; DLHC only).
    pub fn set_temperature_raw(&mut self, raw: i16) {
        self.temperature = raw.clamp(-2048, 2047);
    }

    /// Gain from CRB_REG_M.GN, (XY, Z) in LSB/gauss. GN = 0 is not a valid setting; the model uses GN = 1.
    pub fn gain(&self) -> (f32, f32) {
        let gn = (self.regs[CRB_REG_M as usize] >> 5) as usize;
        let table = match self.chip {
            SimMagChip::Lsm303dlh => &GAIN_DLH,
            _ => &GAIN_DLHC_DLM,
        };
        table[gn.max(1) - 1]
    }

    /// Latches a conversion of the current stimulus if in continuous or single mode.
    pub fn sample(&mut self) {
        let mode = self.regs[MR_REG_M as usize] & 0x03;
        if mode >= 2 {
            return; // sleep
        }
        let (xy, z) = self.gain();
        for axis in 0..3 {
            self.out[axis] = match self.raw_override {
                Some(c) => c[axis],
                None => {
                    let gain = if axis == 2 { z } else { xy };
                    let counts = round_clamp(self.field[axis] * 0.01 * gain, -4097, 4097);
                    if (-2048..=2047).contains(&counts) {
                        counts as i16
                    } else {
                        MAG_OVERFLOW
                    }
                }
            };
        }
        self.drdy = true;
        self.read_mask = 0;
        self.samples = self.samples.wrapping_add(1);
        if mode == 1 {
            self.regs[MR_REG_M as usize] = (self.regs[MR_REG_M as usize] & !0x03) | 0x03;
        }
    }

    /// Number of conversions latched so far.
    pub fn sample_count(&self) -> u32 {
        self.samples
    }

    /// The current output counts (X, Y, Z).
    pub fn output(&self) -> [i16; 3] {
        self.out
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
                let v = self.out[self.axis_at(i / 2)];
                if i % 2 == 0 {
                    (v >> 8) as u8
                } else {
                    v as u8
                }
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
            CRA_REG_M | CRB_REG_M | MR_REG_M => self.regs[reg as usize],
            _ => 0,
        }
    }

    fn write_register(&mut self, reg: u8, value: u8) {
        match reg {
            CRA_REG_M | CRB_REG_M => self.regs[reg as usize] = value,
            MR_REG_M => {
                self.regs[reg as usize] = value;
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

    /// Device faults to inject.
    pub fn faults_mut(&mut self) -> &mut DeviceFaults {
        &mut self.faults
    }
}

impl TwiTarget for Lsm303MagSim {
    fn address(&self) -> u8 {
        self.address
    }

    fn on_start(&mut self, read: bool) -> bool {
        if !self.faults.accept_address() {
            return false;
        }
        self.pointer.start(read);
        true
    }

    fn on_write(&mut self, byte: u8) -> bool {
        if !self.faults.accept_data() {
            return false;
        }
        if let Some(reg) = self.pointer.write(byte) {
            self.write_register(reg, byte);
        }
        true
    }

    fn on_read(&mut self) -> u8 {
        let reg = self.pointer.next();
        self.read_register(reg)
    }

    fn on_stop(&mut self) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(d: &mut Lsm303MagSim, bytes: &[u8]) {
        assert!(d.on_start(false));
        for &b in bytes {
            assert!(d.on_write(b));
        }
        d.on_stop();
    }

    fn read(d: &mut Lsm303MagSim, sub: u8, out: &mut [u8]) {
        assert!(d.on_start(false));
        assert!(d.on_write(sub));
        assert!(d.on_start(true));
        for b in out.iter_mut() {
            *b = d.on_read();
        }
        d.on_stop();
    }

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
