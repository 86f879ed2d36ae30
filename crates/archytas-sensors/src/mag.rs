//! LSM303DLHC / LSM303DLM / LSM303DLH magnetometer: chips, settings, register encoding and measurements (the
//! bus methods are on [`Lsm303Mag`](crate::Lsm303Mag)).

use archytas_math::Vector3;

/// Register addresses of the LSM303 magnetometers. The sub-address always auto-increments (no bit 7).
pub mod reg {
    /// CRA_REG_M: TEMP_EN (DLHC) DO\[4:2\] (MS\[1:0\] on the DLM/DLH).
    pub const CRA_REG_M: u8 = 0x00;
    /// CRB_REG_M: GN\[7:5\].
    pub const CRB_REG_M: u8 = 0x01;
    /// MR_REG_M: MD\[1:0\].
    pub const MR_REG_M: u8 = 0x02;
    /// OUT_X_H_M; six big-endian bytes: X, Z, Y (DLHC, DLM) or X, Y, Z (DLH).
    pub const OUT_X_H_M: u8 = 0x03;
    /// SR_REG_M: LOCK DRDY.
    pub const SR_REG_M: u8 = 0x09;
    /// IRA_REG_M: 'H'; IRB_REG_M '4' and IRC_REG_M '3' follow.
    pub const IRA_REG_M: u8 = 0x0A;
    /// WHO_AM_I_M: 0x3C on the DLM (and, undocumented, the DLHC); absent on the DLH.
    pub const WHO_AM_I_M: u8 = 0x0F;
    /// TEMP_OUT_H_M (DLHC): 12-bit temperature, left-justified over 0x31/0x32.
    pub const TEMP_OUT_H_M: u8 = 0x31;
}

/// The magnetometer's 7-bit address (all three chips).
pub const ADDRESS: u8 = 0x1E;

/// The identification bytes IRA, IRB, IRC.
pub const IDENTIFICATION: [u8; 3] = *b"H43";

/// The WHO_AM_I_M value of the DLM (and the DLHC).
pub const DLM_WHO_AM_I: u8 = 0x3C;

/// The value an axis reads when its measurement overflows.
pub const OVERFLOW: i16 = -4096;

/// Which LSM303 magnetometer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MagChip {
    /// LSM303DLHC (MinIMU-9 v2): X, Z, Y order; temperature sensor.
    Lsm303dlhc,
    /// LSM303DLM (MinIMU-9 v1): X, Z, Y order; DLHC gains.
    Lsm303dlm,
    /// LSM303DLH (MinIMU-9 v1, older): X, Y, Z order; its own gains.
    Lsm303dlh,
}

/// Output data rate (CRA_REG_M.DO).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MagOdr {
    /// 0.75 Hz.
    Hz0_75,
    /// 1.5 Hz.
    Hz1_5,
    /// 3 Hz.
    Hz3,
    /// 7.5 Hz.
    Hz7_5,
    /// 15 Hz (power-on default).
    Hz15,
    /// 30 Hz.
    Hz30,
    /// 75 Hz.
    Hz75,
    /// 220 Hz (DLHC only).
    Hz220,
}

impl MagOdr {
    /// The rate in mHz (integer, for timing without float math).
    pub const fn millihertz(self) -> u32 {
        match self {
            MagOdr::Hz0_75 => 750,
            MagOdr::Hz1_5 => 1_500,
            MagOdr::Hz3 => 3_000,
            MagOdr::Hz7_5 => 7_500,
            MagOdr::Hz15 => 15_000,
            MagOdr::Hz30 => 30_000,
            MagOdr::Hz75 => 75_000,
            MagOdr::Hz220 => 220_000,
        }
    }

    /// The rate in Hz.
    pub const fn hz(self) -> f32 {
        match self {
            MagOdr::Hz0_75 => 0.75,
            MagOdr::Hz1_5 => 1.5,
            MagOdr::Hz3 => 3.0,
            MagOdr::Hz7_5 => 7.5,
            MagOdr::Hz15 => 15.0,
            MagOdr::Hz30 => 30.0,
            MagOdr::Hz75 => 75.0,
            MagOdr::Hz220 => 220.0,
        }
    }

    const fn from_bits(b: u8) -> Self {
        match b & 7 {
            0 => MagOdr::Hz0_75,
            1 => MagOdr::Hz1_5,
            2 => MagOdr::Hz3,
            3 => MagOdr::Hz7_5,
            4 => MagOdr::Hz15,
            5 => MagOdr::Hz30,
            6 => MagOdr::Hz75,
            _ => MagOdr::Hz220,
        }
    }
}

/// Gain / range (CRB_REG_M.GN).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MagGain {
    /// ±1.3 gauss (power-on default).
    Gauss1_3,
    /// ±1.9 gauss.
    Gauss1_9,
    /// ±2.5 gauss.
    Gauss2_5,
    /// ±4.0 gauss.
    Gauss4_0,
    /// ±4.7 gauss.
    Gauss4_7,
    /// ±5.6 gauss.
    Gauss5_6,
    /// ±8.1 gauss.
    Gauss8_1,
}

/// LSB/gauss (XY, Z) for GN = 1..7 on the DLHC and DLM.
const GAINS_DLHC: [(u16, u16); 7] = [
    (1100, 980),
    (855, 760),
    (670, 600),
    (450, 400),
    (400, 355),
    (330, 295),
    (230, 205),
];
/// LSB/gauss (XY, Z) for GN = 1..7 on the DLH.
const GAINS_DLH: [(u16, u16); 7] = [
    (1055, 950),
    (795, 710),
    (635, 570),
    (430, 385),
    (375, 335),
    (320, 285),
    (230, 205),
];

impl MagGain {
    /// Sensitivity on `chip`, LSB per gauss, (X and Y, Z).
    pub const fn lsb_per_gauss(self, chip: MagChip) -> (u16, u16) {
        let i = self as usize;
        match chip {
            MagChip::Lsm303dlh => GAINS_DLH[i],
            _ => GAINS_DLHC[i],
        }
    }

    /// The range in gauss (1 gauss = 100 µT).
    pub const fn gauss(self) -> f32 {
        match self {
            MagGain::Gauss1_3 => 1.3,
            MagGain::Gauss1_9 => 1.9,
            MagGain::Gauss2_5 => 2.5,
            MagGain::Gauss4_0 => 4.0,
            MagGain::Gauss4_7 => 4.7,
            MagGain::Gauss5_6 => 5.6,
            MagGain::Gauss8_1 => 8.1,
        }
    }

    const fn bits(self) -> u8 {
        self as u8 + 1
    }

    const fn from_bits(b: u8) -> Self {
        match b & 7 {
            0 | 1 => MagGain::Gauss1_3,
            2 => MagGain::Gauss1_9,
            3 => MagGain::Gauss2_5,
            4 => MagGain::Gauss4_0,
            5 => MagGain::Gauss4_7,
            6 => MagGain::Gauss5_6,
            _ => MagGain::Gauss8_1,
        }
    }
}

/// Operating mode (MR_REG_M.MD).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MagMode {
    /// Continuous conversion (the seed's MR_REG_M = 0x00).
    Continuous,
    /// One conversion, then sleep.
    Single,
    /// Sleep (power-on default).
    Sleep,
}

/// Magnetometer settings; encodes to CRA_REG_M, CRB_REG_M and MR_REG_M.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MagConfig {
    /// Output data rate.
    pub odr: MagOdr,
    /// Gain.
    pub gain: MagGain,
    /// Operating mode.
    pub mode: MagMode,
    /// Enable the temperature sensor (DLHC only).
    pub temperature: bool,
}

impl MagConfig {
    /// The power-on state (CRA 0x10, CRB 0x20, MR 0x03).
    pub const POWER_ON: Self = Self {
        odr: MagOdr::Hz15,
        gain: MagGain::Gauss1_3,
        mode: MagMode::Sleep,
        temperature: false,
    };

    /// The seed's setting (seed §5): MR_REG_M = 0x00 (continuous); CRA and CRB left at their power-on values
    /// (15 Hz, ±1.3 gauss).
    pub const SEED: Self = Self {
        mode: MagMode::Continuous,
        ..Self::POWER_ON
    };

    /// (CRA_REG_M, CRB_REG_M, MR_REG_M) on `chip`; `None` if a setting does not exist there.
    pub const fn registers(&self, chip: MagChip) -> Option<(u8, u8, u8)> {
        let dlhc = matches!(chip, MagChip::Lsm303dlhc);
        if !dlhc && (self.temperature || matches!(self.odr, MagOdr::Hz220)) {
            return None;
        }
        let cra = ((self.temperature as u8) << 7) | ((self.odr as u8) << 2);
        let crb = self.gain.bits() << 5;
        let mr = match self.mode {
            MagMode::Continuous => 0,
            MagMode::Single => 1,
            MagMode::Sleep => 3,
        };
        Some((cra, crb, mr))
    }

    /// Settings from register values.
    pub const fn from_registers(cra: u8, crb: u8, mr: u8) -> Self {
        let mode = match mr & 3 {
            0 => MagMode::Continuous,
            1 => MagMode::Single,
            _ => MagMode::Sleep,
        };
        Self {
            odr: MagOdr::from_bits(cra >> 2),
            gain: MagGain::from_bits(crb >> 5),
            mode,
            temperature: cra & 0x80 != 0,
        }
    }
}

impl Default for MagConfig {
    /// The power-on state.
    fn default() -> Self {
        Self::POWER_ON
    }
}

/// One magnetometer measurement: counts (X, Y, Z, chip axes, already reordered) and the gain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MagneticField {
    raw: [i16; 3],
    lsb_per_gauss: (u16, u16),
}

impl MagneticField {
    /// A measurement from counts X, Y, Z and the gain (XY, Z) in LSB/gauss.
    pub const fn new(raw: [i16; 3], lsb_per_gauss: (u16, u16)) -> Self {
        Self { raw, lsb_per_gauss }
    }

    /// Decodes the six output bytes from OUT_X_H_M in `chip`'s register order (big-endian).
    pub const fn from_bytes(b: [u8; 6], chip: MagChip, lsb_per_gauss: (u16, u16)) -> Self {
        let x = i16::from_be_bytes([b[0], b[1]]);
        let second = i16::from_be_bytes([b[2], b[3]]);
        let third = i16::from_be_bytes([b[4], b[5]]);
        let raw = match chip {
            MagChip::Lsm303dlh => [x, second, third],
            _ => [x, third, second],
        };
        Self::new(raw, lsb_per_gauss)
    }

    /// Counts X, Y, Z.
    pub const fn raw(&self) -> [i16; 3] {
        self.raw
    }

    /// Whether any axis overflowed (reads −4096).
    pub fn is_overflow(&self) -> bool {
        self.raw.contains(&OVERFLOW)
    }

    /// Field in gauss, chip axes.
    pub fn gauss(&self) -> Vector3<f32> {
        let (xy, z) = self.lsb_per_gauss;
        Vector3::new(
            self.raw[0] as f32 / xy as f32,
            self.raw[1] as f32 / xy as f32,
            self.raw[2] as f32 / z as f32,
        )
    }

    /// Field in µT (1 gauss = 100 µT), chip axes.
    pub fn micro_tesla(&self) -> Vector3<f32> {
        self.gauss() * 100.0
    }
}

/// SR_REG_M.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MagStatus(pub u8);

impl MagStatus {
    /// DRDY: a new conversion is in the output registers.
    pub const fn data_ready(&self) -> bool {
        self.0 & 0x01 != 0
    }

    /// LOCK: the outputs are locked (partly read).
    pub const fn locked(&self) -> bool {
        self.0 & 0x02 != 0
    }
}

/// What the magnetometer's identification registers say.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MagIdentity {
    /// IRA, IRB, IRC (`b"H43"` on all three chips).
    pub ir: [u8; 3],
    /// WHO_AM_I_M (0x3C on the DLM and the DLHC; undefined on the DLH).
    pub who_am_i: u8,
}

impl MagIdentity {
    /// Whether IRA..IRC read "H43".
    pub fn is_lsm303(&self) -> bool {
        self.ir == IDENTIFICATION
    }

    /// Whether WHO_AM_I_M reads the DLM's 0x3C (DLM or DLHC, not DLH).
    pub fn answers_dlm_id(&self) -> bool {
        self.who_am_i == DLM_WHO_AM_I
    }
}

/// Converts a raw DLHC temperature reading (TEMP_OUT_H_M, TEMP_OUT_L_M) to 12-bit counts (8 per °C; the
/// datasheet gives no zero offset, so only differences are meaningful).
pub const fn temperature_counts(h: u8, l: u8) -> i16 {
    i16::from_be_bytes([h, l]) >> 4
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_and_power_on_registers() {
        assert_eq!(MagConfig::SEED.registers(MagChip::Lsm303dlhc), Some((0x10, 0x20, 0x00)));
        assert_eq!(MagConfig::SEED.registers(MagChip::Lsm303dlh), Some((0x10, 0x20, 0x00)));
        assert_eq!(
            MagConfig::POWER_ON.registers(MagChip::Lsm303dlm),
            Some((0x10, 0x20, 0x03))
        );
        let t = MagConfig {
            temperature: true,
            odr: MagOdr::Hz220,
            gain: MagGain::Gauss8_1,
            ..MagConfig::SEED
        };
        assert_eq!(t.registers(MagChip::Lsm303dlhc), Some((0x9C, 0xE0, 0x00)));
        assert_eq!(t.registers(MagChip::Lsm303dlm), None);
    }

    #[test]
    fn registers_round_trip() {
        for odr in 0..7u8 {
            for gn in 1..8u8 {
                for (md, mode) in [(0, MagMode::Continuous), (1, MagMode::Single), (3, MagMode::Sleep)] {
                    let c = MagConfig::from_registers(odr << 2, gn << 5, md);
                    assert_eq!(c.mode, mode);
                    assert_eq!(c.registers(MagChip::Lsm303dlh), Some((odr << 2, gn << 5, md)));
                }
            }
        }
    }

    #[test]
    fn gains_from_the_brief() {
        let xy = [1100, 855, 670, 450, 400, 330, 230];
        let z = [980, 760, 600, 400, 355, 295, 205];
        use MagGain::*;
        for (i, g) in [Gauss1_3, Gauss1_9, Gauss2_5, Gauss4_0, Gauss4_7, Gauss5_6, Gauss8_1]
            .into_iter()
            .enumerate()
        {
            assert_eq!(g.lsb_per_gauss(MagChip::Lsm303dlhc), (xy[i], z[i]));
        }
    }

    #[test]
    fn rates_in_hz_and_millihertz_agree() {
        for bits in 0..8 {
            let odr = MagOdr::from_bits(bits);
            assert_eq!((odr.hz() * 1000.0) as u32, odr.millihertz(), "{odr:?}");
        }
    }

    #[test]
    fn byte_order_and_units() {
        let b = [0x00, 110, 0x01, 0xEA, 0xFF, 0x92];
        let m = MagneticField::from_bytes(b, MagChip::Lsm303dlhc, (1100, 980));
        assert_eq!(m.raw(), [110, -110, 490]);
        let ut = m.micro_tesla();
        assert!((ut.x - 10.0).abs() < 1e-4 && (ut.y + 10.0).abs() < 1e-4 && (ut.z - 50.0).abs() < 1e-4);
        let m = MagneticField::from_bytes(b, MagChip::Lsm303dlh, (1055, 950));
        assert_eq!(m.raw(), [110, 490, -110]);
        assert!(MagneticField::new([0, OVERFLOW, 0], (1, 1)).is_overflow());
        assert_eq!(temperature_counts(0x01, 0x80), 0x18);
        assert_eq!(temperature_counts(0xFF, 0xF0), -1);
    }
}
