//! LSM303DLHC / LSM303DLM / LSM303DLH accelerometer: chips, settings, register encoding and measurements (the
//! bus methods are on [`Lsm303Accel`](crate::Lsm303Accel)).

use archytas_math::Vector3;

/// Standard gravity, m/s² (the datasheets' "mg").
const G: f32 = archytas_math::STANDARD_GRAVITY as f32;

/// Register addresses of the LSM303 accelerometers.
pub mod reg {
    /// CTRL_REG1_A: DLHC ODR\[7:4\] LPen Zen Yen Xen; DLM/DLH PM\[7:5\] DR\[4:3\] Zen Yen Xen.
    pub const CTRL_REG1_A: u8 = 0x20;
    /// CTRL_REG4_A: BDU BLE FS\[5:4\] HR (DLHC) … SIM.
    pub const CTRL_REG4_A: u8 = 0x23;
    /// STATUS_REG_A: ZYXOR ZOR YOR XOR ZYXDA ZDA YDA XDA.
    pub const STATUS_REG_A: u8 = 0x27;
    /// OUT_X_L_A; six bytes X, Y, Z little-endian, 12-bit left-justified.
    pub const OUT_X_L_A: u8 = 0x28;
    /// Sub-address bit 7: auto-increment.
    pub const AUTO_INCREMENT: u8 = 0x80;
}

/// 7-bit addresses of the LSM303 accelerometers.
pub mod address {
    /// LSM303DLHC (fixed), and LSM303DLM/DLH with SA0 high.
    pub const SA0_HIGH: u8 = 0x19;
    /// LSM303DLM/DLH with SA0 low (Pololu's DLM boards, MinIMU-9 v1).
    pub const SA0_LOW: u8 = 0x18;
}

/// Which LSM303 accelerometer (it has no identification register: the board detection decides).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AccelChip {
    /// LSM303DLHC (MinIMU-9 v2).
    Lsm303dlhc,
    /// LSM303DLM (MinIMU-9 v1).
    Lsm303dlm,
    /// LSM303DLH (MinIMU-9 v1, older).
    Lsm303dlh,
}

impl AccelChip {
    /// The address the chip has on a MinIMU-9 (0x19 for the DLHC, 0x18 for the DLM/DLH).
    pub const fn default_address(self) -> u8 {
        match self {
            AccelChip::Lsm303dlhc => address::SA0_HIGH,
            _ => address::SA0_LOW,
        }
    }

    const fn is_dlhc(self) -> bool {
        matches!(self, AccelChip::Lsm303dlhc)
    }
}

/// Output data rate. Which rates exist depends on the chip and the mode (see [`AccelConfig::registers`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AccelOdr {
    /// Powered down (the power-on state).
    PowerDown,
    /// 0.5 Hz (DLM/DLH low-power).
    Hz0_5,
    /// 1 Hz (DLHC; DLM/DLH low-power).
    Hz1,
    /// 2 Hz (DLM/DLH low-power).
    Hz2,
    /// 5 Hz (DLM/DLH low-power).
    Hz5,
    /// 10 Hz (DLHC; DLM/DLH low-power).
    Hz10,
    /// 25 Hz (DLHC).
    Hz25,
    /// 50 Hz (both; the seed's rate).
    Hz50,
    /// 100 Hz (both).
    Hz100,
    /// 200 Hz (DLHC).
    Hz200,
    /// 400 Hz (both).
    Hz400,
    /// 1000 Hz (DLM/DLH).
    Hz1000,
    /// 1344 Hz (DLHC normal / high-resolution mode).
    Hz1344,
    /// 1620 Hz (DLHC low-power mode).
    Hz1620,
    /// 5376 Hz (DLHC low-power mode).
    Hz5376,
}

impl AccelOdr {
    /// Every rate, for tests and tables.
    pub const ALL: [AccelOdr; 15] = [
        AccelOdr::PowerDown,
        AccelOdr::Hz0_5,
        AccelOdr::Hz1,
        AccelOdr::Hz2,
        AccelOdr::Hz5,
        AccelOdr::Hz10,
        AccelOdr::Hz25,
        AccelOdr::Hz50,
        AccelOdr::Hz100,
        AccelOdr::Hz200,
        AccelOdr::Hz400,
        AccelOdr::Hz1000,
        AccelOdr::Hz1344,
        AccelOdr::Hz1620,
        AccelOdr::Hz5376,
    ];

    /// The rate in mHz (integer, for timing without float math; 0 when powered down).
    pub const fn millihertz(self) -> u32 {
        match self {
            AccelOdr::PowerDown => 0,
            AccelOdr::Hz0_5 => 500,
            AccelOdr::Hz1 => 1_000,
            AccelOdr::Hz2 => 2_000,
            AccelOdr::Hz5 => 5_000,
            AccelOdr::Hz10 => 10_000,
            AccelOdr::Hz25 => 25_000,
            AccelOdr::Hz50 => 50_000,
            AccelOdr::Hz100 => 100_000,
            AccelOdr::Hz200 => 200_000,
            AccelOdr::Hz400 => 400_000,
            AccelOdr::Hz1000 => 1_000_000,
            AccelOdr::Hz1344 => 1_344_000,
            AccelOdr::Hz1620 => 1_620_000,
            AccelOdr::Hz5376 => 5_376_000,
        }
    }

    /// The rate in Hz (0 when powered down).
    pub const fn hz(self) -> f32 {
        match self {
            AccelOdr::PowerDown => 0.0,
            AccelOdr::Hz0_5 => 0.5,
            AccelOdr::Hz1 => 1.0,
            AccelOdr::Hz2 => 2.0,
            AccelOdr::Hz5 => 5.0,
            AccelOdr::Hz10 => 10.0,
            AccelOdr::Hz25 => 25.0,
            AccelOdr::Hz50 => 50.0,
            AccelOdr::Hz100 => 100.0,
            AccelOdr::Hz200 => 200.0,
            AccelOdr::Hz400 => 400.0,
            AccelOdr::Hz1000 => 1000.0,
            AccelOdr::Hz1344 => 1344.0,
            AccelOdr::Hz1620 => 1620.0,
            AccelOdr::Hz5376 => 5376.0,
        }
    }
}

/// Resolution mode (DLHC: CTRL_REG1_A.LPen and CTRL_REG4_A.HR).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AccelMode {
    /// DLHC low-power, 8-bit (DLM/DLH: not available as a mode; pick a low-power rate instead).
    LowPower,
    /// Normal, 10-bit on the DLHC (12-bit on the DLM/DLH).
    Normal,
    /// High resolution, 12-bit (the seed's mode; the DLM/DLH are always 12-bit).
    HighResolution,
}

/// Full scale (CTRL_REG4_A.FS) and its sensitivity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AccelFullScale {
    /// ±2 g: 1 mg per digit.
    G2,
    /// ±4 g: 2 mg per digit.
    G4,
    /// ±8 g: 4 mg per digit on the DLHC, 3.9 mg on the DLM/DLH (the seed's range).
    G8,
    /// ±16 g: 12 mg per digit (DLHC only).
    G16,
}

impl AccelFullScale {
    /// Sensitivity on `chip` in mg per digit of the 12-bit (right-justified) value; `None` if the range does not
    /// exist on the chip.
    pub const fn mg_per_digit(self, chip: AccelChip) -> Option<f32> {
        match (self, chip.is_dlhc()) {
            (AccelFullScale::G2, _) => Some(1.0),
            (AccelFullScale::G4, _) => Some(2.0),
            (AccelFullScale::G8, true) => Some(4.0),
            (AccelFullScale::G8, false) => Some(3.9),
            (AccelFullScale::G16, true) => Some(12.0),
            (AccelFullScale::G16, false) => None,
        }
    }

    /// The range in g.
    pub const fn g(self) -> f32 {
        match self {
            AccelFullScale::G2 => 2.0,
            AccelFullScale::G4 => 4.0,
            AccelFullScale::G8 => 8.0,
            AccelFullScale::G16 => 16.0,
        }
    }
}

/// Accelerometer settings; encodes to CTRL_REG1_A and CTRL_REG4_A for a given chip.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct AccelConfig {
    /// Output data rate.
    pub odr: AccelOdr,
    /// Full scale.
    pub full_scale: AccelFullScale,
    /// Resolution mode (DLHC; on the DLM/DLH `Normal` and `HighResolution` are the same).
    pub mode: AccelMode,
    /// Block data update.
    pub block_data_update: bool,
}

impl AccelConfig {
    /// The power-on state (CTRL_REG1_A = 0x07, CTRL_REG4_A = 0x00).
    pub const POWER_ON: Self = Self {
        odr: AccelOdr::PowerDown,
        full_scale: AccelFullScale::G2,
        mode: AccelMode::Normal,
        block_data_update: false,
    };

    /// The seed's setting (seed §5): 50 Hz, x/y/z on, ±8 g, high resolution. Encodes to CTRL_REG1_A = 0x47,
    /// CTRL_REG4_A = 0x28 on the DLHC (the thesis prints 0x08 then 0x20: a typo) and 0x27 / 0x30 on the
    /// DLM/DLH.
    pub const SEED: Self = Self {
        odr: AccelOdr::Hz50,
        full_scale: AccelFullScale::G8,
        mode: AccelMode::HighResolution,
        block_data_update: false,
    };

    /// (CTRL_REG1_A, CTRL_REG4_A) on `chip`, all axes enabled; `None` if a setting does not exist there.
    pub const fn registers(&self, chip: AccelChip) -> Option<(u8, u8)> {
        let bdu = (self.block_data_update as u8) << 7;
        if chip.is_dlhc() {
            let lp = matches!(self.mode, AccelMode::LowPower);
            let odr = match (self.odr, lp) {
                (AccelOdr::PowerDown, _) => 0,
                (AccelOdr::Hz1, _) => 1,
                (AccelOdr::Hz10, _) => 2,
                (AccelOdr::Hz25, _) => 3,
                (AccelOdr::Hz50, _) => 4,
                (AccelOdr::Hz100, _) => 5,
                (AccelOdr::Hz200, _) => 6,
                (AccelOdr::Hz400, _) => 7,
                (AccelOdr::Hz1620, true) => 8,
                (AccelOdr::Hz5376, true) | (AccelOdr::Hz1344, false) => 9,
                _ => return None,
            };
            let fs = match self.full_scale {
                AccelFullScale::G2 => 0,
                AccelFullScale::G4 => 1,
                AccelFullScale::G8 => 2,
                AccelFullScale::G16 => 3,
            };
            let hr = matches!(self.mode, AccelMode::HighResolution) as u8;
            Some(((odr << 4) | ((lp as u8) << 3) | 0x07, bdu | (fs << 4) | (hr << 3)))
        } else {
            if matches!(self.mode, AccelMode::LowPower) {
                return None;
            }
            // PM\[7:5\], DR\[4:3\]
            let (pm, dr) = match self.odr {
                AccelOdr::PowerDown => (0, 0),
                AccelOdr::Hz50 => (1, 0),
                AccelOdr::Hz100 => (1, 1),
                AccelOdr::Hz400 => (1, 2),
                AccelOdr::Hz1000 => (1, 3),
                AccelOdr::Hz0_5 => (2, 0),
                AccelOdr::Hz1 => (3, 0),
                AccelOdr::Hz2 => (4, 0),
                AccelOdr::Hz5 => (5, 0),
                AccelOdr::Hz10 => (6, 0),
                _ => return None,
            };
            let fs = match self.full_scale {
                AccelFullScale::G2 => 0,
                AccelFullScale::G4 => 1,
                AccelFullScale::G8 => 3,
                AccelFullScale::G16 => return None,
            };
            Some(((pm << 5) | (dr << 3) | 0x07, bdu | (fs << 4)))
        }
    }

    /// Settings from register values on `chip` (axis enables ignored); `None` for bit patterns that are not a
    /// valid setting (e.g. FS = 10 on the DLM/DLH).
    pub const fn from_registers(chip: AccelChip, ctrl_reg1: u8, ctrl_reg4: u8) -> Option<Self> {
        let block_data_update = ctrl_reg4 & 0x80 != 0;
        let fs = (ctrl_reg4 >> 4) & 3;
        if chip.is_dlhc() {
            let lp = ctrl_reg1 & 0x08 != 0;
            let odr = match (ctrl_reg1 >> 4, lp) {
                (0, _) => AccelOdr::PowerDown,
                (1, _) => AccelOdr::Hz1,
                (2, _) => AccelOdr::Hz10,
                (3, _) => AccelOdr::Hz25,
                (4, _) => AccelOdr::Hz50,
                (5, _) => AccelOdr::Hz100,
                (6, _) => AccelOdr::Hz200,
                (7, _) => AccelOdr::Hz400,
                (8, true) => AccelOdr::Hz1620,
                (9, true) => AccelOdr::Hz5376,
                (9, false) => AccelOdr::Hz1344,
                _ => return None,
            };
            let mode = if lp {
                AccelMode::LowPower
            } else if ctrl_reg4 & 0x08 != 0 {
                AccelMode::HighResolution
            } else {
                AccelMode::Normal
            };
            let full_scale = match fs {
                0 => AccelFullScale::G2,
                1 => AccelFullScale::G4,
                2 => AccelFullScale::G8,
                _ => AccelFullScale::G16,
            };
            Some(Self {
                odr,
                full_scale,
                mode,
                block_data_update,
            })
        } else {
            let odr = match (ctrl_reg1 >> 5, (ctrl_reg1 >> 3) & 3) {
                (0, _) => AccelOdr::PowerDown,
                (1, 0) => AccelOdr::Hz50,
                (1, 1) => AccelOdr::Hz100,
                (1, 2) => AccelOdr::Hz400,
                (1, _) => AccelOdr::Hz1000,
                (2, _) => AccelOdr::Hz0_5,
                (3, _) => AccelOdr::Hz1,
                (4, _) => AccelOdr::Hz2,
                (5, _) => AccelOdr::Hz5,
                _ => AccelOdr::Hz10,
            };
            let full_scale = match fs {
                0 => AccelFullScale::G2,
                1 => AccelFullScale::G4,
                3 => AccelFullScale::G8,
                _ => return None,
            };
            // The DLM/DLH are always 12-bit: report it as high resolution.
            Some(Self {
                odr,
                full_scale,
                mode: AccelMode::HighResolution,
                block_data_update,
            })
        }
    }

    /// Sensitivity of this setting on `chip`, mg per 12-bit digit.
    pub const fn mg_per_digit(&self, chip: AccelChip) -> Option<f32> {
        self.full_scale.mg_per_digit(chip)
    }
}

impl Default for AccelConfig {
    /// The power-on state.
    fn default() -> Self {
        Self::POWER_ON
    }
}

/// One accelerometer measurement: the output registers (16-bit left-justified, chip axes) and the scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Acceleration {
    raw: [i16; 3],
    mg_per_digit: f32,
    bits: u8,
}

impl Acceleration {
    /// A measurement from the 16-bit output registers, the sensitivity (mg per 12-bit digit) and the
    /// resolution in bits (12, or 10 / 8 in the DLHC's normal / low-power modes; clamped to 1..=12).
    pub const fn new(left_justified: [i16; 3], mg_per_digit: f32, bits: u8) -> Self {
        let bits = if bits == 0 {
            1
        } else if bits > 12 {
            12
        } else {
            bits
        };
        Self {
            raw: left_justified,
            mg_per_digit,
            bits,
        }
    }

    /// Decodes the six output bytes (OUT_X_L_A..OUT_Z_H_A, little-endian).
    pub const fn from_bytes(b: [u8; 6], mg_per_digit: f32, bits: u8) -> Self {
        Self::new(
            [
                i16::from_le_bytes([b[0], b[1]]),
                i16::from_le_bytes([b[2], b[3]]),
                i16::from_le_bytes([b[4], b[5]]),
            ],
            mg_per_digit,
            bits,
        )
    }

    /// Resolution of the measurement, bits.
    pub const fn resolution_bits(&self) -> u8 {
        self.bits
    }

    /// The 16-bit output registers X, Y, Z as read (12-bit value in the top bits).
    pub const fn left_justified(&self) -> [i16; 3] {
        self.raw
    }

    /// 12-bit counts X, Y, Z (the output registers shifted right by 4, as the seed does).
    pub const fn counts(&self) -> [i16; 3] {
        [self.raw[0] >> 4, self.raw[1] >> 4, self.raw[2] >> 4]
    }

    /// Sensitivity, mg per 12-bit digit.
    pub const fn mg_per_digit(&self) -> f32 {
        self.mg_per_digit
    }

    /// Specific force in m/s², chip axes (level and still with z up: (0, 0, +9.81)).
    pub fn m_per_s2(&self) -> Vector3<f32> {
        let c = self.counts();
        let k = self.mg_per_digit * 1e-3 * G;
        Vector3::new(c[0] as f32 * k, c[1] as f32 * k, c[2] as f32 * k)
    }

    /// Specific force in mg, chip axes.
    pub fn mg(&self) -> Vector3<f32> {
        let c = self.counts();
        let k = self.mg_per_digit;
        Vector3::new(c[0] as f32 * k, c[1] as f32 * k, c[2] as f32 * k)
    }

    /// Whether any axis is at the end of the range at this resolution (12-bit counts −2048, or 2047, 2044,
    /// 2032 at 12, 10, 8 bits).
    pub fn is_saturated(&self) -> bool {
        let max = saturation_count(self.bits);
        self.counts().iter().any(|&c| c <= -2048 || c >= max)
    }
}

/// The largest 12-bit count an `bits`-bit output can give (2047 at 12 bits, 2044 at 10, 2032 at 8).
pub const fn saturation_count(bits: u8) -> i16 {
    let shift = 12 - bits as u32;
    (2047 >> shift) << shift
}

/// Resolution in bits of a setting on `chip`: 12, except the DLHC's normal (10) and low-power (8) modes.
pub const fn resolution_bits(chip: AccelChip, mode: AccelMode) -> u8 {
    match (chip, mode) {
        (AccelChip::Lsm303dlhc, AccelMode::LowPower) => 8,
        (AccelChip::Lsm303dlhc, AccelMode::Normal) => 10,
        _ => 12,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_registers_on_each_chip() {
        assert_eq!(AccelConfig::SEED.registers(AccelChip::Lsm303dlhc), Some((0x47, 0x28)));
        assert_eq!(AccelConfig::SEED.registers(AccelChip::Lsm303dlm), Some((0x27, 0x30)));
        assert_eq!(AccelConfig::SEED.registers(AccelChip::Lsm303dlh), Some((0x27, 0x30)));
        assert_eq!(
            AccelConfig::POWER_ON.registers(AccelChip::Lsm303dlhc),
            Some((0x07, 0x00))
        );
        assert_eq!(
            AccelConfig::POWER_ON.registers(AccelChip::Lsm303dlh),
            Some((0x07, 0x00))
        );
    }

    #[test]
    fn chip_specific_settings() {
        let c = AccelConfig {
            full_scale: AccelFullScale::G16,
            ..AccelConfig::SEED
        };
        assert_eq!(c.registers(AccelChip::Lsm303dlhc), Some((0x47, 0x38)));
        assert_eq!(c.registers(AccelChip::Lsm303dlm), None);
        let lp = AccelConfig {
            odr: AccelOdr::Hz5376,
            mode: AccelMode::LowPower,
            ..AccelConfig::SEED
        };
        assert_eq!(lp.registers(AccelChip::Lsm303dlhc), Some((0x9F, 0x20)));
        assert_eq!(
            AccelConfig {
                mode: AccelMode::Normal,
                ..lp
            }
            .registers(AccelChip::Lsm303dlhc),
            None
        );
        let fast = AccelConfig {
            odr: AccelOdr::Hz1344,
            mode: AccelMode::Normal,
            ..AccelConfig::SEED
        };
        assert_eq!(fast.registers(AccelChip::Lsm303dlhc), Some((0x97, 0x20)));
        let dlh = AccelConfig {
            odr: AccelOdr::Hz1000,
            block_data_update: true,
            ..AccelConfig::SEED
        };
        assert_eq!(dlh.registers(AccelChip::Lsm303dlh), Some((0x3F, 0xB0)));
        let dlh_lp = AccelConfig {
            odr: AccelOdr::Hz10,
            ..AccelConfig::SEED
        };
        assert_eq!(dlh_lp.registers(AccelChip::Lsm303dlh), Some((0xC7, 0x30)));
        assert_eq!(
            AccelConfig {
                odr: AccelOdr::Hz25,
                ..AccelConfig::SEED
            }
            .registers(AccelChip::Lsm303dlm),
            None
        );
    }

    #[test]
    fn registers_round_trip() {
        use AccelOdr::*;
        let odrs = [
            PowerDown, Hz0_5, Hz1, Hz2, Hz5, Hz10, Hz25, Hz50, Hz100, Hz200, Hz400, Hz1000, Hz1344, Hz1620, Hz5376,
        ];
        let scales = [
            AccelFullScale::G2,
            AccelFullScale::G4,
            AccelFullScale::G8,
            AccelFullScale::G16,
        ];
        let modes = [AccelMode::LowPower, AccelMode::Normal, AccelMode::HighResolution];
        let mut valid = [0usize; 2];
        for (k, chip) in [AccelChip::Lsm303dlhc, AccelChip::Lsm303dlh].into_iter().enumerate() {
            for odr in odrs {
                for full_scale in scales {
                    for mode in modes {
                        for block_data_update in [false, true] {
                            let c = AccelConfig {
                                odr,
                                full_scale,
                                mode,
                                block_data_update,
                            };
                            if let Some((r1, r4)) = c.registers(chip) {
                                valid[k] += 1;
                                let back = AccelConfig::from_registers(chip, r1, r4).unwrap();
                                if chip == AccelChip::Lsm303dlhc {
                                    assert_eq!(back, c);
                                } else {
                                    assert_eq!(AccelConfig { mode: c.mode, ..back }, c);
                                }
                            }
                        }
                    }
                }
            }
        }
        // DLHC: 8 rates in all three modes + 1344 (two modes) + 1620, 5376 (low power), × 4 scales × BDU.
        assert_eq!(valid[0], (8 * 3 + 2 + 2) * 4 * 2);
        // DLH: 10 rates × 2 modes (normal, high resolution) × 3 scales × BDU.
        assert_eq!(valid[1], 10 * 2 * 3 * 2);
    }

    #[test]
    fn rates_in_hz_and_millihertz_agree() {
        for odr in AccelOdr::ALL {
            assert_eq!((odr.hz() * 1000.0) as u32, odr.millihertz(), "{odr:?}");
        }
    }

    #[test]
    fn conversion() {
        // 250 digits at 4 mg = 1 g.
        let a = Acceleration::from_bytes([0, 0, 0x30, 0xF8, 0xA0, 0x0F], 4.0, 12);
        assert_eq!(a.counts(), [0, -125, 250]);
        let f = a.m_per_s2();
        assert!((f.z - 9.80665).abs() < 1e-5);
        assert!((f.y + 0.5 * 9.80665).abs() < 1e-5);
        assert!(Acceleration::new([i16::MIN, 0, 0], 1.0, 12).is_saturated());
        assert!(!a.is_saturated());
        assert_eq!(
            [saturation_count(12), saturation_count(10), saturation_count(8)],
            [2047, 2044, 2032]
        );
        assert!(Acceleration::new([2044 << 4, 0, 0], 1.0, 10).is_saturated());
        assert!(!Acceleration::new([2044 << 4, 0, 0], 1.0, 12).is_saturated());
        assert_eq!(resolution_bits(AccelChip::Lsm303dlh, AccelMode::Normal), 12);
    }
}
