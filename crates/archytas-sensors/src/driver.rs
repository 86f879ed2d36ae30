//! The bus-facing drivers, written once and expanded twice: blocking (crate root) and async
//! ([`asynch`](crate::asynch), feature `async`).
//!
//! `define_drivers!` takes the I2C and delay traits, and the `async` / `await` keywords (or nothing). Inside,
//! `io!(expr)` is `expr` or `expr.await`. Everything that is not bus traffic (register encoding, scaling,
//! detection logic) lives outside the macro in plain functions shared by both flavours.

use crate::accel::{AccelChip, AccelConfig};
use crate::gyro::{GyroChip, GyroConfig};
use crate::mag::{MagChip, MagConfig};

/// Cached state of a gyroscope (what the chip's registers hold).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct GyroState {
    pub(crate) address: u8,
    pub(crate) chip: Option<GyroChip>,
    pub(crate) ctrl1: u8,
    pub(crate) ctrl4: u8,
}

impl GyroState {
    pub(crate) const fn new(address: u8) -> Self {
        Self {
            address,
            chip: None,
            ctrl1: GyroConfig::POWER_ON.ctrl_reg1(),
            ctrl4: GyroConfig::POWER_ON.ctrl_reg4(),
        }
    }

    pub(crate) const fn config(&self) -> GyroConfig {
        GyroConfig::from_registers(self.ctrl1, self.ctrl4)
    }

    /// Settling wait after leaving power-down: [`GYRO_TURN_ON_PERIODS`](crate::GYRO_TURN_ON_PERIODS) output
    /// periods at the configured rate, µs.
    pub(crate) fn turn_on_us(&self) -> u32 {
        let mhz = self.config().odr.millihertz(self.chip.unwrap_or(GyroChip::L3gd20));
        // Every gyro rate is a whole number of Hz.
        crate::GYRO_TURN_ON_PERIODS * 1_000_000 / (mhz / 1000) + 1
    }
}

/// Cached state of an accelerometer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct AccelState {
    pub(crate) address: u8,
    pub(crate) chip: AccelChip,
    pub(crate) ctrl1: u8,
    pub(crate) ctrl4: u8,
}

impl AccelState {
    pub(crate) const fn new(chip: AccelChip, address: u8) -> Self {
        Self {
            address,
            chip,
            ctrl1: 0x07,
            ctrl4: 0x00,
        }
    }

    pub(crate) const fn config(&self) -> Option<AccelConfig> {
        AccelConfig::from_registers(self.chip, self.ctrl1, self.ctrl4)
    }

    /// Sensitivity of the cached setting, mg per 12-bit digit.
    pub(crate) fn mg_per_digit(&self) -> f32 {
        match self.config() {
            Some(c) => c.full_scale.mg_per_digit(self.chip).unwrap_or(1.0),
            None => 1.0,
        }
    }

    /// Resolution of the cached setting, bits.
    pub(crate) fn resolution_bits(&self) -> u8 {
        match self.config() {
            Some(c) => crate::accel::resolution_bits(self.chip, c.mode),
            None => 12,
        }
    }

    /// Turn-on wait: one output period plus 1 ms, µs.
    pub(crate) fn turn_on_us(&self) -> u32 {
        match self.config().map(|c| c.odr.millihertz()) {
            Some(mhz) if mhz > 0 => 1_000_000_000 / mhz + 1000,
            _ => 1000,
        }
    }
}

/// Cached state of a magnetometer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct MagState {
    pub(crate) address: u8,
    pub(crate) chip: MagChip,
    pub(crate) cra: u8,
    pub(crate) crb: u8,
    pub(crate) mr: u8,
}

impl MagState {
    pub(crate) const fn new(chip: MagChip) -> Self {
        Self {
            address: crate::mag::ADDRESS,
            chip,
            cra: 0x10,
            crb: 0x20,
            mr: 0x03,
        }
    }

    pub(crate) const fn config(&self) -> MagConfig {
        MagConfig::from_registers(self.cra, self.crb, self.mr)
    }

    pub(crate) const fn lsb_per_gauss(&self) -> (u16, u16) {
        self.config().gain.lsb_per_gauss(self.chip)
    }

    /// Wait for the first conversion after entering continuous mode: one output period plus 1 ms, µs.
    pub(crate) fn turn_on_us(&self) -> u32 {
        1_000_000_000 / self.config().odr.millihertz() + 1000
    }
}

/// The scales of the cached settings of the three chips.
pub(crate) fn scales(gyro: &GyroState, accel: &AccelState, mag: &MagState) -> crate::Scales {
    crate::Scales {
        gyro: gyro.config().full_scale,
        accel_mg_per_digit: accel.mg_per_digit(),
        accel_bits: accel.resolution_bits(),
        mag_lsb_per_gauss: mag.lsb_per_gauss(),
    }
}

macro_rules! define_drivers {
    ($I2cTrait:path, $DelayTrait:path, [$($asy:tt)?] [$($aw:tt)?]) => {
        use embedded_hal::i2c::ErrorKind;

        use crate::accel::{reg as accel_reg, AccelChip, AccelConfig, Acceleration};
        use crate::board::{BoardInfo, BoardVersion, ImuSample, RawSample, Scales, Settings};
        use crate::driver::{AccelState, GyroState, MagState};
        use crate::gyro::{reg as gyro_reg, AngularRate, DataStatus, GyroChip, GyroConfig, GyroPower};
        use crate::mag::{reg as mag_reg, MagChip, MagConfig, MagIdentity, MagMode, MagStatus, MagneticField};
        use crate::{Error, Mounting, Sensor};

        macro_rules! io {
            ($e:expr) => {
                $e $(.$aw)?
            };
        }

        /// Whether an error means "nobody at this address" (an address NACK, or a NACK the bus cannot place).
        fn is_nack<E: embedded_hal::i2c::Error>(e: &E) -> bool {
            use embedded_hal::i2c::NoAcknowledgeSource as S;
            matches!(e.kind(), ErrorKind::NoAcknowledge(S::Address | S::Unknown))
        }

        // Register access shared by the three chip drivers and the board driver.

        /// Writes `value` to register `reg` of the chip at 7-bit `address`.
        #[inline(never)]
        $($asy)? fn write_reg<I2C: $I2cTrait>(
            i2c: &mut I2C,
            address: u8,
            reg: u8,
            value: u8,
        ) -> Result<(), Error<I2C::Error>> {
            io!(i2c.write(address, &[reg, value])).map_err(Error::Bus)
        }

        /// Reads `buf.len()` registers from sub-address `reg` of the chip at `address` (one write-read; `reg`
        /// carries the chip's auto-increment bit where it needs one).
        #[inline(never)]
        $($asy)? fn read_regs<I2C: $I2cTrait>(
            i2c: &mut I2C,
            address: u8,
            reg: u8,
            buf: &mut [u8],
        ) -> Result<(), Error<I2C::Error>> {
            io!(i2c.write_read(address, &[reg], buf)).map_err(Error::Bus)
        }

        /// Reads the one register `reg` of the chip at `address`.
        $($asy)? fn read_reg<I2C: $I2cTrait>(i2c: &mut I2C, address: u8, reg: u8) -> Result<u8, Error<I2C::Error>> {
            let mut b = [0u8];
            io!(read_regs(i2c, address, reg, &mut b))?;
            Ok(b[0])
        }

        /// Writes `value` to the cached register `reg` if `force` is set or `value` differs from `*cached`; the
        /// cache takes the new value only once the write succeeded. Returns whether it wrote.
        $($asy)? fn write_cached<I2C: $I2cTrait>(
            i2c: &mut I2C,
            address: u8,
            reg: u8,
            value: u8,
            cached: &mut u8,
            force: bool,
        ) -> Result<bool, Error<I2C::Error>> {
            if !force && value == *cached {
                return Ok(false);
            }
            io!(write_reg(i2c, address, reg, value))?;
            *cached = value;
            Ok(true)
        }

        /// Writes the gyro registers of `config` that differ from the cache `st` (all with `force`):
        /// CTRL_REG4, then CTRL_REG1.
        $($asy)? fn apply_gyro<I2C: $I2cTrait>(
            i2c: &mut I2C,
            st: &mut GyroState,
            config: GyroConfig,
            force: bool,
        ) -> Result<(), Error<I2C::Error>> {
            let (c1, c4) = (config.ctrl_reg1(), config.ctrl_reg4());
            io!(write_cached(i2c, st.address, gyro_reg::CTRL_REG4, c4, &mut st.ctrl4, force))?;
            io!(write_cached(i2c, st.address, gyro_reg::CTRL_REG1, c1, &mut st.ctrl1, force))?;
            Ok(())
        }

        /// Writes the accelerometer registers of `config` that differ from the cache `st` (all with `force`):
        /// CTRL_REG4_A, then CTRL_REG1_A. A setting the chip does not have is [`Error::InvalidInput`] (nothing
        /// is written).
        $($asy)? fn apply_accel<I2C: $I2cTrait>(
            i2c: &mut I2C,
            st: &mut AccelState,
            config: AccelConfig,
            force: bool,
        ) -> Result<(), Error<I2C::Error>> {
            let (c1, c4) = config.registers(st.chip).ok_or(Error::InvalidInput)?;
            io!(write_cached(i2c, st.address, accel_reg::CTRL_REG4_A, c4, &mut st.ctrl4, force))?;
            io!(write_cached(i2c, st.address, accel_reg::CTRL_REG1_A, c1, &mut st.ctrl1, force))?;
            Ok(())
        }

        /// Writes the magnetometer registers of `config` that differ from the cache `st` (all with `force`):
        /// CRA_REG_M, CRB_REG_M, then MR_REG_M. A setting the chip does not have is [`Error::InvalidInput`].
        $($asy)? fn apply_mag<I2C: $I2cTrait>(
            i2c: &mut I2C,
            st: &mut MagState,
            config: MagConfig,
            force: bool,
        ) -> Result<(), Error<I2C::Error>> {
            let (cra, crb, mr) = config.registers(st.chip).ok_or(Error::InvalidInput)?;
            io!(write_cached(i2c, st.address, mag_reg::CRA_REG_M, cra, &mut st.cra, force))?;
            io!(write_cached(i2c, st.address, mag_reg::CRB_REG_M, crb, &mut st.crb, force))?;
            if io!(write_cached(i2c, st.address, mag_reg::MR_REG_M, mr, &mut st.mr, force))?
                && config.mode == MagMode::Single
            {
                // After a single conversion the chip returns to sleep by itself: cache that, so the next
                // `set_mode(Single)` writes again and other setters do not start conversions.
                st.mr = 0x03;
            }
            Ok(())
        }

        /// Driver for an L3G-family gyroscope (L3GD20, L3GD20H, L3G4200D, I3G4250D) on I2C.
        ///
        /// Owns the bus; [`destroy`](Self::destroy) gives it back. The constructor does no I/O; [`init`](Self::init)
        /// identifies the chip and writes the cached settings. Settings are cached: a `set_*` call writes only
        /// the registers whose value changes, and the cache is updated only after the write succeeded.
        #[derive(Debug)]
        pub struct L3g<I2C> {
            i2c: I2C,
            st: GyroState,
        }

        impl<I2C> L3g<I2C> {
            /// A driver for the chip at 7-bit `address` (see [`gyro::address`](crate::gyro::address)), assuming
            /// the power-on register values.
            pub const fn new(i2c: I2C, address: u8) -> Self {
                Self { i2c, st: GyroState::new(address) }
            }

            /// Gives the bus back.
            pub fn destroy(self) -> I2C {
                self.i2c
            }

            /// The chip's 7-bit address.
            pub const fn address(&self) -> u8 {
                self.st.address
            }

            /// The chip identified by [`init`](Self::init) / [`identify`](Self::identify), if any.
            pub const fn chip(&self) -> Option<GyroChip> {
                self.st.chip
            }

            /// The cached settings.
            pub const fn config(&self) -> GyroConfig {
                self.st.config()
            }
        }

        impl<I2C: $I2cTrait> L3g<I2C> {
            /// Reads WHO_AM_I and records which chip answered. An unknown id is
            /// [`Error::UnknownDevice`] with the value read.
            pub $($asy)? fn identify(&mut self) -> Result<GyroChip, Error<I2C::Error>> {
                let id = io!(read_reg(&mut self.i2c, self.st.address, gyro_reg::WHO_AM_I))?;
                match GyroChip::from_who_am_i(id) {
                    Some(chip) => {
                        self.st.chip = Some(chip);
                        Ok(chip)
                    }
                    None => Err(Error::UnknownDevice { address: self.st.address, who_am_i: id }),
                }
            }

            /// Identifies the chip, then writes all cached settings (CTRL_REG4, then CTRL_REG1).
            pub $($asy)? fn init(&mut self) -> Result<GyroChip, Error<I2C::Error>> {
                let chip = io!(self.identify())?;
                let config = self.config();
                io!(self.apply(config, true))?;
                Ok(chip)
            }

            $($asy)? fn apply(&mut self, config: GyroConfig, force: bool) -> Result<(), Error<I2C::Error>> {
                io!(apply_gyro(&mut self.i2c, &mut self.st, config, force))
            }

            /// Applies `config`, writing only the registers that change (CTRL_REG4 first, then CTRL_REG1).
            pub $($asy)? fn set_config(&mut self, config: GyroConfig) -> Result<(), Error<I2C::Error>> {
                io!(self.apply(config, false))
            }

            /// Sets the output data rate and bandwidth.
            pub $($asy)? fn set_output_data_rate(
                &mut self,
                odr: crate::gyro::GyroOdr,
                bandwidth: crate::gyro::GyroBandwidth,
            ) -> Result<(), Error<I2C::Error>> {
                let c = GyroConfig { odr, bandwidth, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Sets the full scale.
            pub $($asy)? fn set_full_scale(
                &mut self,
                full_scale: crate::gyro::GyroFullScale,
            ) -> Result<(), Error<I2C::Error>> {
                let c = GyroConfig { full_scale, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Enables or disables block data update.
            pub $($asy)? fn set_block_data_update(&mut self, enabled: bool) -> Result<(), Error<I2C::Error>> {
                let c = GyroConfig { block_data_update: enabled, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Sets the power mode without waiting (see [`power_up`](Self::power_up)).
            pub $($asy)? fn set_power(&mut self, power: GyroPower) -> Result<(), Error<I2C::Error>> {
                let c = GyroConfig { power, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Enters normal mode and, if the chip was powered down, waits
            /// [`GYRO_TURN_ON_PERIODS`](crate::GYRO_TURN_ON_PERIODS) output periods for the outputs to settle.
            pub $($asy)? fn power_up<D: $DelayTrait>(&mut self, delay: &mut D) -> Result<(), Error<I2C::Error>> {
                let was_down = self.config().power == GyroPower::PowerDown;
                io!(self.set_power(GyroPower::Normal))?;
                if was_down {
                    io!(delay.delay_us(self.st.turn_on_us()));
                }
                Ok(())
            }

            /// Reads STATUS_REG (data available, overrun).
            pub $($asy)? fn status(&mut self) -> Result<DataStatus, Error<I2C::Error>> {
                Ok(DataStatus(io!(read_reg(&mut self.i2c, self.st.address, gyro_reg::STATUS_REG))?))
            }

            /// Reads the six output registers in one auto-increment read (chip axes).
            pub $($asy)? fn angular_rate(&mut self) -> Result<AngularRate, Error<I2C::Error>> {
                let mut b = [0u8; 6];
                let reg = gyro_reg::OUT_X_L | gyro_reg::AUTO_INCREMENT;
                io!(read_regs(&mut self.i2c, self.st.address, reg, &mut b))?;
                Ok(AngularRate::from_bytes(b, self.config().full_scale))
            }

            /// Reads OUT_TEMP: −1 digit per °C around an unspecified offset (differences only).
            pub $($asy)? fn temperature_raw(&mut self) -> Result<i8, Error<I2C::Error>> {
                Ok(io!(read_reg(&mut self.i2c, self.st.address, gyro_reg::OUT_TEMP))? as i8)
            }
        }

        /// Driver for an LSM303DLHC / LSM303DLM / LSM303DLH accelerometer on I2C.
        ///
        /// The chips have no identification register: [`init`](Self::init) checks that the address answers
        /// (reading CTRL_REG1_A) and writes the cached settings. Cached, write-on-change settings as for
        /// [`L3g`].
        #[derive(Debug)]
        pub struct Lsm303Accel<I2C> {
            i2c: I2C,
            st: AccelState,
        }

        impl<I2C> Lsm303Accel<I2C> {
            /// A driver for `chip` at its MinIMU-9 address ([`AccelChip::default_address`]).
            pub const fn new(i2c: I2C, chip: AccelChip) -> Self {
                Self::new_at(i2c, chip, chip.default_address())
            }

            /// A driver for `chip` at 7-bit `address` (see [`accel::address`](crate::accel::address)).
            pub const fn new_at(i2c: I2C, chip: AccelChip, address: u8) -> Self {
                Self { i2c, st: AccelState::new(chip, address) }
            }

            /// Gives the bus back.
            pub fn destroy(self) -> I2C {
                self.i2c
            }

            /// The chip's 7-bit address.
            pub const fn address(&self) -> u8 {
                self.st.address
            }

            /// The chip this driver talks to.
            pub const fn chip(&self) -> AccelChip {
                self.st.chip
            }

            /// The cached settings.
            pub const fn config(&self) -> AccelConfig {
                match self.st.config() {
                    Some(c) => c,
                    None => AccelConfig::POWER_ON,
                }
            }

            /// The cached (CTRL_REG1_A, CTRL_REG4_A).
            pub const fn registers(&self) -> (u8, u8) {
                (self.st.ctrl1, self.st.ctrl4)
            }
        }

        impl<I2C: $I2cTrait> Lsm303Accel<I2C> {
            /// Checks the chip answers (reads CTRL_REG1_A), then writes all cached settings (CTRL_REG4_A, then
            /// CTRL_REG1_A).
            pub $($asy)? fn init(&mut self) -> Result<(), Error<I2C::Error>> {
                io!(read_reg(&mut self.i2c, self.st.address, accel_reg::CTRL_REG1_A))?;
                let config = self.config();
                io!(self.apply(config, true))
            }

            $($asy)? fn apply(&mut self, config: AccelConfig, force: bool) -> Result<(), Error<I2C::Error>> {
                io!(apply_accel(&mut self.i2c, &mut self.st, config, force))
            }

            /// Applies `config`, writing only the registers that change. A setting the chip does not have is
            /// [`Error::InvalidInput`] (nothing is written).
            pub $($asy)? fn set_config(&mut self, config: AccelConfig) -> Result<(), Error<I2C::Error>> {
                io!(self.apply(config, false))
            }

            /// Sets the output data rate ([`AccelOdr::PowerDown`](crate::accel::AccelOdr::PowerDown) powers
            /// down).
            pub $($asy)? fn set_output_data_rate(
                &mut self,
                odr: crate::accel::AccelOdr,
            ) -> Result<(), Error<I2C::Error>> {
                let c = AccelConfig { odr, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Sets the full scale.
            pub $($asy)? fn set_full_scale(
                &mut self,
                full_scale: crate::accel::AccelFullScale,
            ) -> Result<(), Error<I2C::Error>> {
                let c = AccelConfig { full_scale, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Sets the resolution mode.
            pub $($asy)? fn set_mode(&mut self, mode: crate::accel::AccelMode) -> Result<(), Error<I2C::Error>> {
                let c = AccelConfig { mode, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Enables or disables block data update.
            pub $($asy)? fn set_block_data_update(&mut self, enabled: bool) -> Result<(), Error<I2C::Error>> {
                let c = AccelConfig { block_data_update: enabled, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Applies `config` and, if the chip was powered down and now is not, waits one output period plus
            /// 1 ms before the first sample.
            pub $($asy)? fn power_up<D: $DelayTrait>(
                &mut self,
                config: AccelConfig,
                delay: &mut D,
            ) -> Result<(), Error<I2C::Error>> {
                let was_down = self.config().odr == crate::accel::AccelOdr::PowerDown;
                io!(self.apply(config, false))?;
                if was_down && config.odr != crate::accel::AccelOdr::PowerDown {
                    io!(delay.delay_us(self.st.turn_on_us()));
                }
                Ok(())
            }

            /// Reads STATUS_REG_A.
            pub $($asy)? fn status(&mut self) -> Result<DataStatus, Error<I2C::Error>> {
                Ok(DataStatus(io!(read_reg(&mut self.i2c, self.st.address, accel_reg::STATUS_REG_A))?))
            }

            /// Reads the six output registers in one auto-increment read (chip axes).
            pub $($asy)? fn acceleration(&mut self) -> Result<Acceleration, Error<I2C::Error>> {
                let mut b = [0u8; 6];
                let reg = accel_reg::OUT_X_L_A | accel_reg::AUTO_INCREMENT;
                io!(read_regs(&mut self.i2c, self.st.address, reg, &mut b))?;
                Ok(Acceleration::from_bytes(b, self.st.mg_per_digit(), self.st.resolution_bits()))
            }
        }

        /// Driver for an LSM303DLHC / LSM303DLM / LSM303DLH magnetometer on I2C (address 0x1E).
        ///
        /// [`init`](Self::init) checks IRA..IRC = "H43", then writes the cached settings. Cached,
        /// write-on-change settings as for [`L3g`]; after [`MagMode::Single`] (one conversion) the cache says
        /// `Sleep`, as the chip does, so every `set_mode(Single)` starts a new conversion.
        #[derive(Debug)]
        pub struct Lsm303Mag<I2C> {
            i2c: I2C,
            st: MagState,
        }

        impl<I2C> Lsm303Mag<I2C> {
            /// A driver for `chip` at 0x1E, assuming the power-on register values.
            pub const fn new(i2c: I2C, chip: MagChip) -> Self {
                Self { i2c, st: MagState::new(chip) }
            }

            /// Gives the bus back.
            pub fn destroy(self) -> I2C {
                self.i2c
            }

            /// The chip this driver talks to.
            pub const fn chip(&self) -> MagChip {
                self.st.chip
            }

            /// The cached settings.
            pub const fn config(&self) -> MagConfig {
                self.st.config()
            }
        }

        impl<I2C: $I2cTrait> Lsm303Mag<I2C> {
            /// Reads IRA..IRC and WHO_AM_I_M.
            pub $($asy)? fn identify(&mut self) -> Result<MagIdentity, Error<I2C::Error>> {
                let mut ir = [0u8; 3];
                io!(read_regs(&mut self.i2c, self.st.address, mag_reg::IRA_REG_M, &mut ir))?;
                let who_am_i = io!(read_reg(&mut self.i2c, self.st.address, mag_reg::WHO_AM_I_M))?;
                Ok(MagIdentity { ir, who_am_i })
            }

            /// Checks IRA..IRC = "H43" ([`Error::UnknownDevice`] with IRA otherwise), then writes all cached
            /// settings (CRA_REG_M, CRB_REG_M, MR_REG_M).
            pub $($asy)? fn init(&mut self) -> Result<MagIdentity, Error<I2C::Error>> {
                let id = io!(self.identify())?;
                if !id.is_lsm303() {
                    return Err(Error::UnknownDevice { address: self.st.address, who_am_i: id.ir[0] });
                }
                let config = self.config();
                io!(self.apply(config, true))?;
                Ok(id)
            }

            $($asy)? fn apply(&mut self, config: MagConfig, force: bool) -> Result<(), Error<I2C::Error>> {
                io!(apply_mag(&mut self.i2c, &mut self.st, config, force))
            }

            /// Applies `config`, writing only the registers that change.
            pub $($asy)? fn set_config(&mut self, config: MagConfig) -> Result<(), Error<I2C::Error>> {
                io!(self.apply(config, false))
            }

            /// Sets the output data rate.
            pub $($asy)? fn set_output_data_rate(&mut self, odr: crate::mag::MagOdr) -> Result<(), Error<I2C::Error>> {
                let c = MagConfig { odr, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Sets the gain.
            pub $($asy)? fn set_gain(&mut self, gain: crate::mag::MagGain) -> Result<(), Error<I2C::Error>> {
                let c = MagConfig { gain, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Sets the mode; `Single` starts one conversion.
            pub $($asy)? fn set_mode(&mut self, mode: MagMode) -> Result<(), Error<I2C::Error>> {
                let c = MagConfig { mode, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Enables or disables the temperature sensor (DLHC only; [`Error::InvalidInput`] elsewhere).
            pub $($asy)? fn set_temperature_sensor(&mut self, enabled: bool) -> Result<(), Error<I2C::Error>> {
                let c = MagConfig { temperature: enabled, ..self.config() };
                io!(self.apply(c, false))
            }

            /// Enters continuous mode and, if it was not converting, waits one output period plus 1 ms.
            pub $($asy)? fn power_up<D: $DelayTrait>(&mut self, delay: &mut D) -> Result<(), Error<I2C::Error>> {
                let was_converting = self.config().mode == MagMode::Continuous;
                io!(self.set_mode(MagMode::Continuous))?;
                if !was_converting {
                    io!(delay.delay_us(self.st.turn_on_us()));
                }
                Ok(())
            }

            /// Reads SR_REG_M.
            pub $($asy)? fn status(&mut self) -> Result<MagStatus, Error<I2C::Error>> {
                Ok(MagStatus(io!(read_reg(&mut self.i2c, self.st.address, mag_reg::SR_REG_M))?))
            }

            /// Reads the six output registers (one read; the pointer auto-increments) and reorders them to
            /// X, Y, Z (chip axes).
            pub $($asy)? fn magnetic_field(&mut self) -> Result<MagneticField, Error<I2C::Error>> {
                let mut b = [0u8; 6];
                io!(read_regs(&mut self.i2c, self.st.address, mag_reg::OUT_X_H_M, &mut b))?;
                Ok(MagneticField::from_bytes(b, self.st.chip, self.st.lsb_per_gauss()))
            }

            /// Reads the DLHC temperature sensor: 12-bit counts, 8 per °C, no specified offset
            /// ([`Error::InvalidInput`] on the DLM/DLH, which have none).
            pub $($asy)? fn temperature_raw(&mut self) -> Result<i16, Error<I2C::Error>> {
                if self.st.chip != MagChip::Lsm303dlhc {
                    return Err(Error::InvalidInput);
                }
                let mut b = [0u8; 2];
                io!(read_regs(&mut self.i2c, self.st.address, mag_reg::TEMP_OUT_H_M, &mut b))?;
                Ok(crate::mag::temperature_counts(b[0], b[1]))
            }
        }

        /// A Pololu MinIMU-9 (v1: L3G4200D + LSM303DLM/DLH; v2: L3GD20 + LSM303DLHC) on one I2C bus.
        ///
        /// [`init`](Self::init) detects the board version and chips, applies the [`Settings`] (the seed's by
        /// default) and waits for the outputs to settle. [`read`](Self::read) returns one [`ImuSample`] in SI
        /// units in the body frame (FRD) of the given [`Mounting`]; [`read_raw`](Self::read_raw) the counts.
        #[derive(Debug)]
        pub struct MinImu9<I2C> {
            i2c: I2C,
            mounting: Mounting,
            settings: Settings,
            info: Option<BoardInfo>,
            gyro: GyroState,
            accel: AccelState,
            mag: MagState,
            scales: Scales,
        }

        impl<I2C> MinImu9<I2C> {
            /// A board mounted as `mounting`, to be configured with the seed's settings.
            pub const fn new(i2c: I2C, mounting: Mounting) -> Self {
                Self::with_settings(i2c, mounting, Settings::SEED)
            }

            /// A board mounted as `mounting`, to be configured with `settings`.
            pub const fn with_settings(i2c: I2C, mounting: Mounting, settings: Settings) -> Self {
                Self {
                    i2c,
                    mounting,
                    settings,
                    info: None,
                    gyro: GyroState::new(crate::gyro::address::L3GD20_SA0_HIGH),
                    accel: AccelState::new(AccelChip::Lsm303dlhc, crate::accel::address::SA0_HIGH),
                    mag: MagState::new(MagChip::Lsm303dlhc),
                    // The power-on scales (±250 dps, ±2 g at 10 bits, ±1.3 gauss); refreshed by `init`.
                    scales: Scales {
                        gyro: crate::gyro::GyroFullScale::Dps250,
                        accel_mg_per_digit: 1.0,
                        accel_bits: 10,
                        mag_lsb_per_gauss: (1100, 980),
                    },
                }
            }

            /// Gives the bus back.
            pub fn destroy(self) -> I2C {
                self.i2c
            }

            /// What [`init`](Self::init) / [`detect`](Self::detect) found.
            pub const fn info(&self) -> Option<BoardInfo> {
                self.info
            }

            /// The mounting.
            pub const fn mounting(&self) -> Mounting {
                self.mounting
            }

            /// The settings `init` applies.
            pub const fn settings(&self) -> Settings {
                self.settings
            }
        }

        impl<I2C: $I2cTrait> MinImu9<I2C> {
            /// Probes the bus and identifies the board: the gyro at 0x6B, 0x6A, 0x69, 0x68 (WHO_AM_I), the
            /// accelerometer at 0x19 then 0x18, the magnetometer at 0x1E (IRA..IRC, WHO_AM_I_M). A 0xD3 gyro
            /// means v1 (LSM303DLM if the magnetometer answers 0x3C, else DLH); 0xD4/0xD7 means v2 (DLHC).
            /// Writes nothing.
            pub $($asy)? fn detect(&mut self) -> Result<BoardInfo, Error<I2C::Error>> {
                let mut gyro = None;
                for address in crate::gyro::address::PROBE_ORDER {
                    let mut g = L3g { i2c: &mut self.i2c, st: GyroState::new(address) };
                    match io!(g.identify()) {
                        Ok(chip) => {
                            gyro = Some((chip, address));
                            break;
                        }
                        Err(Error::Bus(e)) if is_nack(&e) => continue,
                        Err(e) => return Err(e),
                    }
                }
                let (gyro_chip, gyro_address) = gyro.ok_or(Error::NotDetected(Sensor::Gyro))?;

                let mut accel_address = None;
                for address in [crate::accel::address::SA0_HIGH, crate::accel::address::SA0_LOW] {
                    match io!(read_reg(&mut self.i2c, address, accel_reg::CTRL_REG1_A)) {
                        Ok(_) => {
                            accel_address = Some(address);
                            break;
                        }
                        Err(Error::Bus(e)) if is_nack(&e) => continue,
                        Err(e) => return Err(e),
                    }
                }
                let accel_address = accel_address.ok_or(Error::NotDetected(Sensor::Accel))?;

                let mut m = Lsm303Mag { i2c: &mut self.i2c, st: MagState::new(MagChip::Lsm303dlhc) };
                let id = match io!(m.identify()) {
                    Ok(id) => id,
                    Err(Error::Bus(e)) if is_nack(&e) => return Err(Error::NotDetected(Sensor::Mag)),
                    Err(e) => return Err(e),
                };
                if !id.is_lsm303() {
                    return Err(Error::UnknownDevice { address: crate::mag::ADDRESS, who_am_i: id.ir[0] });
                }
                let info = BoardInfo::from_detection(gyro_chip, gyro_address, accel_address, id);
                self.adopt(info);
                Ok(info)
            }

            fn adopt(&mut self, info: BoardInfo) {
                if self.info != Some(info) {
                    self.gyro = GyroState::new(info.gyro_address);
                    self.gyro.chip = Some(info.gyro);
                    self.accel = AccelState::new(info.accel, info.accel_address);
                    self.mag = MagState::new(info.mag);
                    self.info = Some(info);
                    self.scales = crate::driver::scales(&self.gyro, &self.accel, &self.mag);
                }
            }

            /// Detects the board (see [`detect`](Self::detect)), writes the settings to all three chips and
            /// waits until their outputs are valid. Safe to call again after an error.
            pub $($asy)? fn init<D: $DelayTrait>(&mut self, delay: &mut D) -> Result<BoardInfo, Error<I2C::Error>> {
                let info = io!(self.detect())?;
                io!(self.configure(delay))?;
                Ok(info)
            }

            /// Like [`init`](Self::init) for a board known in advance (no probing): `info` says which chips are
            /// where.
            pub $($asy)? fn init_known<D: $DelayTrait>(
                &mut self,
                info: BoardInfo,
                delay: &mut D,
            ) -> Result<(), Error<I2C::Error>> {
                self.adopt(info);
                io!(self.configure(delay))
            }

            $($asy)? fn configure<D: $DelayTrait>(&mut self, delay: &mut D) -> Result<(), Error<I2C::Error>> {
                let r = io!(self.configure_chips(delay));
                // Whatever went through: the scales follow the cached registers.
                self.scales = crate::driver::scales(&self.gyro, &self.accel, &self.mag);
                r
            }

            /// Writes the settings to the three chips (all registers), without waiting.
            #[inline(never)]
            $($asy)? fn write_settings(&mut self) -> Result<(), Error<I2C::Error>> {
                let s = self.settings;
                // Validate everything before touching the bus.
                s.accel.registers(self.accel.chip).ok_or(Error::InvalidInput)?;
                s.mag.registers(self.mag.chip).ok_or(Error::InvalidInput)?;

                // The caches follow every write that went through, also when a later one fails.
                io!(apply_gyro(&mut self.i2c, &mut self.gyro, s.gyro, true))?;
                io!(apply_accel(&mut self.i2c, &mut self.accel, s.accel, true))?;
                io!(apply_mag(&mut self.i2c, &mut self.mag, s.mag, true))
            }

            $($asy)? fn configure_chips<D: $DelayTrait>(&mut self, delay: &mut D) -> Result<(), Error<I2C::Error>> {
                let s = self.settings;
                io!(self.write_settings())?;

                let mut wait = 0;
                if s.gyro.power != GyroPower::PowerDown {
                    wait = self.gyro.turn_on_us();
                }
                if s.accel.odr != crate::accel::AccelOdr::PowerDown {
                    wait = wait.max(self.accel.turn_on_us());
                }
                if s.mag.mode != MagMode::Sleep {
                    wait = wait.max(self.mag.turn_on_us());
                }
                io!(delay.delay_us(wait));
                Ok(())
            }

            /// Reads back the register of each chip that says it is measuring (gyro CTRL_REG1, accelerometer
            /// CTRL_REG1_A, magnetometer MR_REG_M: three one-byte reads) and compares it with the cache. A chip
            /// that lost power or rebooted has its power-on value there (powered down, asleep): then the
            /// settings are written to all three chips again and the answer is [`Error::Reinitialised`]. (A setting equal
            /// to the power-on value, i.e. a chip deliberately powered down, cannot be told apart.)
            #[inline(never)]
            $($asy)? fn verify(&mut self) -> Result<(), Error<I2C::Error>> {
                let (g, a, m) = (&self.gyro, &self.accel, &self.mag);
                let checks = [
                    (Sensor::Gyro, g.address, gyro_reg::CTRL_REG1, g.ctrl1),
                    (Sensor::Accel, a.address, accel_reg::CTRL_REG1_A, a.ctrl1),
                    (Sensor::Mag, m.address, mag_reg::MR_REG_M, m.mr),
                ];
                for (sensor, address, reg, expected) in checks {
                    if io!(read_reg(&mut self.i2c, address, reg))? != expected {
                        // The settings again, as `init` writes them (the turn-on wait is the caller's).
                        io!(self.write_settings())?;
                        return Err(Error::Reinitialised(sensor));
                    }
                }
                Ok(())
            }

            /// Checks that the chips still hold their settings (see [`Error::Reinitialised`]: three one-byte
            /// reads, about half the bus time of the data), then reads the three sensors back to back (gyro,
            /// accelerometer, magnetometer: three auto-increment reads of six bytes) and returns the counts as
            /// read, chip axes.
            ///
            /// The drivers have no timeout of their own: the bus implementation must time out a blocked bus
            /// (a line held low, a device stretching the clock forever) and return an error, which arrives
            /// here as [`Error::Bus`]; the next call tries again.
            pub $($asy)? fn read_raw(&mut self) -> Result<RawSample, Error<I2C::Error>> {
                if self.info.is_none() {
                    return Err(Error::NotDetected(Sensor::Gyro));
                }
                io!(self.verify())?;
                // Bytes only: the scales are applied by `read` from the cached `Scales`.
                let mut b = [0u8; 6];
                let reg = gyro_reg::OUT_X_L | gyro_reg::AUTO_INCREMENT;
                io!(read_regs(&mut self.i2c, self.gyro.address, reg, &mut b))?;
                let gyro = [
                    i16::from_le_bytes([b[0], b[1]]),
                    i16::from_le_bytes([b[2], b[3]]),
                    i16::from_le_bytes([b[4], b[5]]),
                ];
                let reg = accel_reg::OUT_X_L_A | accel_reg::AUTO_INCREMENT;
                io!(read_regs(&mut self.i2c, self.accel.address, reg, &mut b))?;
                let accel = [
                    i16::from_le_bytes([b[0], b[1]]) >> 4,
                    i16::from_le_bytes([b[2], b[3]]) >> 4,
                    i16::from_le_bytes([b[4], b[5]]) >> 4,
                ];
                io!(read_regs(&mut self.i2c, self.mag.address, mag_reg::OUT_X_H_M, &mut b))?;
                let mag = MagneticField::from_bytes(b, self.mag.chip, (1, 1)).raw();
                Ok(RawSample { gyro, accel, mag })
            }

            /// Reads one sample in SI units, body frame (FRD) of the mounting: rad/s, m/s² (specific force),
            /// µT. Saturated / overflowed axes are flagged in [`ImuSample::saturation`].
            pub $($asy)? fn read(&mut self) -> Result<ImuSample, Error<I2C::Error>> {
                let raw = io!(self.read_raw())?;
                Ok(ImuSample::from_raw(raw, self.scales, self.mounting))
            }

            /// The board version found, if detected.
            pub fn version(&self) -> Option<BoardVersion> {
                self.info.map(|i| i.version)
            }
        }
    };
}

pub(crate) use define_drivers;
