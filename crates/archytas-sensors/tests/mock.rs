//! Transaction-level tests: every register write and read the drivers do, checked with embedded-hal-mock.

use archytas_sensors::{
    AccelChip, AccelConfig, AccelFullScale, AccelMode, AccelOdr, BoardInfo, Error, GyroBandwidth, GyroChip, GyroConfig,
    GyroFullScale, GyroOdr, GyroPower, L3g, Lsm303Accel, Lsm303Mag, MagChip, MagConfig, MagGain, MagMode, MagOdr,
    MinImu9, Mounting, Sensor,
};
use embedded_hal::i2c::{ErrorKind, NoAcknowledgeSource};
use embedded_hal_mock::eh1::delay::{CheckedDelay, NoopDelay, Transaction as D};
use embedded_hal_mock::eh1::i2c::{Mock, Transaction as T};

mod common;

const GYRO: u8 = 0x6B;
const ACC: u8 = 0x19;
const MAG: u8 = 0x1E;
const NACK: ErrorKind = ErrorKind::NoAcknowledge(NoAcknowledgeSource::Address);

fn gyro(expect: &[T]) -> L3g<Mock> {
    L3g::new(Mock::new(expect), GYRO)
}

// ---------------------------------------------------------------- L3G

#[test]
fn gyro_constructor_and_destroy_do_no_io() {
    let g = gyro(&[]);
    assert_eq!(g.address(), GYRO);
    assert_eq!(g.chip(), None);
    assert_eq!(g.config(), GyroConfig::POWER_ON);
    g.destroy().done();
}

#[test]
fn gyro_identifies_each_chip() {
    for (id, chip) in [
        (0xD4, GyroChip::L3gd20),
        (0xD7, GyroChip::L3gd20h),
        (0xD3, GyroChip::L3g4200d),
    ] {
        let mut g = gyro(&[T::write_read(GYRO, vec![0x0F], vec![id])]);
        assert_eq!(g.identify(), Ok(chip));
        assert_eq!(g.chip(), Some(chip));
        g.destroy().done();
    }
}

#[test]
fn gyro_unknown_id_says_what_was_read() {
    let mut g = gyro(&[T::write_read(GYRO, vec![0x0F], vec![0x33])]);
    assert_eq!(
        g.init(),
        Err(Error::UnknownDevice {
            address: GYRO,
            who_am_i: 0x33
        })
    );
    assert_eq!(g.chip(), None);
    g.destroy().done();
}

#[test]
fn gyro_init_writes_cached_registers_ctrl4_then_ctrl1() {
    let mut g = gyro(&[
        T::write_read(GYRO, vec![0x0F], vec![0xD4]),
        T::write(GYRO, vec![0x23, 0x00]),
        T::write(GYRO, vec![0x20, 0x07]),
    ]);
    assert_eq!(g.init(), Ok(GyroChip::L3gd20));
    g.destroy().done();
}

#[test]
fn gyro_seed_preset_writes_0x0f_and_0x20() {
    let mut g = gyro(&[T::write(GYRO, vec![0x23, 0x20]), T::write(GYRO, vec![0x20, 0x0F])]);
    g.set_config(GyroConfig::SEED).unwrap();
    // Cached: applying it again writes nothing.
    g.set_config(GyroConfig::SEED).unwrap();
    assert_eq!(g.config(), GyroConfig::SEED);
    g.destroy().done();
}

#[test]
fn gyro_setters_write_one_register_each() {
    let mut g = gyro(&[
        T::write(GYRO, vec![0x23, 0x10]), // 500 dps
        T::write(GYRO, vec![0x23, 0x90]), // + BDU
        T::write(GYRO, vec![0x20, 0xB7]), // DR 10, BW 11, powered down
        T::write(GYRO, vec![0x20, 0xB8]), // sleep
        T::write(GYRO, vec![0x20, 0xBF]), // normal
        T::write(GYRO, vec![0x20, 0xB7]), // power down
    ]);
    g.set_full_scale(GyroFullScale::Dps500).unwrap();
    g.set_block_data_update(true).unwrap();
    g.set_output_data_rate(GyroOdr::Hz400, GyroBandwidth::Bw3).unwrap();
    g.set_power(GyroPower::Sleep).unwrap();
    g.set_power(GyroPower::Normal).unwrap();
    g.set_power(GyroPower::Normal).unwrap(); // no write
    g.set_power(GyroPower::PowerDown).unwrap();
    g.destroy().done();
}

#[test]
fn gyro_power_up_waits_six_periods_only_from_power_down() {
    let mut g = gyro(&[
        T::write_read(GYRO, vec![0x0F], vec![0xD4]),
        T::write(GYRO, vec![0x23, 0x00]),
        T::write(GYRO, vec![0x20, 0x07]),
        T::write(GYRO, vec![0x20, 0x0F]),
    ]);
    g.init().unwrap();
    // 6 periods at 95 Hz (L3GD20, DR = 00) = 63 157.9 µs, rounded down + 1.
    let mut delay = CheckedDelay::new(&[D::delay_us(63_158)]);
    g.power_up(&mut delay).unwrap();
    g.power_up(&mut delay).unwrap(); // already on: no write, no wait
    delay.done();
    g.destroy().done();
}

#[test]
fn gyro_reads_status_rate_and_temperature() {
    let mut g = gyro(&[
        T::write(GYRO, vec![0x23, 0x20]),
        T::write(GYRO, vec![0x20, 0x0F]),
        T::write_read(GYRO, vec![0x27], vec![0x8F]),
        T::write_read(GYRO, vec![0xA8], vec![100, 0, 0xF6, 0xFF, 0xE8, 0x03]),
        T::write_read(GYRO, vec![0x26], vec![0xF0]),
    ]);
    g.set_config(GyroConfig::SEED).unwrap();
    let s = g.status().unwrap();
    assert!(s.xyz_new_data() && s.xyz_overrun());
    assert_eq!(s.new_data(), [true, true, true]);
    assert_eq!(s.overrun(), [false, false, false]);
    let r = g.angular_rate().unwrap();
    assert_eq!(r.raw(), [100, -10, 1000]);
    let w = r.rad_per_s();
    assert!((w.x - 7f32.to_radians()).abs() < 1e-6);
    assert!((w.z - 70f32.to_radians()).abs() < 1e-5);
    assert_eq!(g.temperature_raw(), Ok(-16));
    g.destroy().done();
}

#[test]
fn gyro_failed_write_keeps_cache_and_retries() {
    let mut g = gyro(&[
        T::write(GYRO, vec![0x23, 0x20]),
        T::write(GYRO, vec![0x20, 0x0F]).with_error(NACK),
        T::write(GYRO, vec![0x20, 0x0F]),
    ]);
    assert_eq!(g.set_config(GyroConfig::SEED), Err(Error::Bus(NACK)));
    // CTRL_REG4 went through, CTRL_REG1 did not: the cache says exactly that.
    assert_eq!(g.config().full_scale, GyroFullScale::Dps2000);
    assert_eq!(g.config().power, GyroPower::PowerDown);
    g.set_config(GyroConfig::SEED).unwrap();
    g.destroy().done();
}

#[test]
fn gyro_read_errors_are_typed() {
    let mut g = gyro(&[
        T::write_read(GYRO, vec![0x0F], vec![0]).with_error(ErrorKind::Bus),
        T::write_read(GYRO, vec![0xA8], vec![0; 6]).with_error(ErrorKind::ArbitrationLoss),
        T::write_read(GYRO, vec![0x27], vec![0]).with_error(NACK),
        T::write_read(GYRO, vec![0xA8], vec![1, 0, 2, 0, 3, 0]),
    ]);
    assert_eq!(g.identify(), Err(Error::Bus(ErrorKind::Bus)));
    assert_eq!(g.angular_rate(), Err(Error::Bus(ErrorKind::ArbitrationLoss)));
    assert_eq!(g.status(), Err(Error::Bus(NACK)));
    assert_eq!(g.angular_rate().unwrap().raw(), [1, 2, 3]);
    g.destroy().done();
}

// ---------------------------------------------------------------- accelerometer

#[test]
fn accel_init_probes_ctrl1_then_writes_ctrl4_ctrl1() {
    let mut a = Lsm303Accel::new(
        Mock::new(&[
            T::write_read(ACC, vec![0x20], vec![0x07]),
            T::write(ACC, vec![0x23, 0x00]),
            T::write(ACC, vec![0x20, 0x07]),
        ]),
        AccelChip::Lsm303dlhc,
    );
    assert_eq!(a.address(), ACC);
    a.init().unwrap();
    a.destroy().done();
}

#[test]
fn accel_seed_preset_on_dlhc_and_dlm() {
    let mut a = Lsm303Accel::new(
        Mock::new(&[T::write(ACC, vec![0x23, 0x28]), T::write(ACC, vec![0x20, 0x47])]),
        AccelChip::Lsm303dlhc,
    );
    a.set_config(AccelConfig::SEED).unwrap();
    assert_eq!(a.registers(), (0x47, 0x28));
    assert_eq!(a.config(), AccelConfig::SEED);
    a.destroy().done();
    let mut a = Lsm303Accel::new(
        Mock::new(&[T::write(0x18, vec![0x23, 0x30]), T::write(0x18, vec![0x20, 0x27])]),
        AccelChip::Lsm303dlm,
    );
    a.set_config(AccelConfig::SEED).unwrap();
    a.destroy().done();
}

#[test]
fn accel_setters_and_invalid_settings() {
    let mut a = Lsm303Accel::new_at(
        Mock::new(&[
            T::write(ACC, vec![0x20, 0x57]), // 100 Hz
            T::write(ACC, vec![0x23, 0x30]), // ±16 g
            T::write(ACC, vec![0x23, 0x38]), // HR
            T::write(ACC, vec![0x23, 0xB8]), // BDU
            T::write(ACC, vec![0x23, 0xB0]), // low power: HR cleared first...
            T::write(ACC, vec![0x20, 0x5F]), // ...then LPen set
        ]),
        AccelChip::Lsm303dlhc,
        ACC,
    );
    a.set_output_data_rate(AccelOdr::Hz100).unwrap();
    a.set_full_scale(AccelFullScale::G16).unwrap();
    a.set_mode(AccelMode::HighResolution).unwrap();
    a.set_block_data_update(true).unwrap();
    a.set_mode(AccelMode::LowPower).unwrap();
    // A rate the DLHC does not have: nothing written.
    assert_eq!(a.set_output_data_rate(AccelOdr::Hz1000), Err(Error::InvalidInput));
    a.destroy().done();

    let mut a = Lsm303Accel::new(Mock::new(&[]), AccelChip::Lsm303dlh);
    assert_eq!(a.set_full_scale(AccelFullScale::G16), Err(Error::InvalidInput));
    assert_eq!(a.set_mode(AccelMode::LowPower), Err(Error::InvalidInput));
    a.destroy().done();
}

#[test]
fn accel_power_up_waits_one_period_plus_1_ms() {
    let mut a = Lsm303Accel::new(
        Mock::new(&[T::write(ACC, vec![0x23, 0x28]), T::write(ACC, vec![0x20, 0x47])]),
        AccelChip::Lsm303dlhc,
    );
    let mut delay = CheckedDelay::new(&[D::delay_us(21_000)]);
    a.power_up(AccelConfig::SEED, &mut delay).unwrap();
    a.power_up(AccelConfig::SEED, &mut delay).unwrap();
    delay.done();
    a.destroy().done();
}

#[test]
fn accel_reads_status_and_acceleration() {
    let mut a = Lsm303Accel::new(
        Mock::new(&[
            T::write(ACC, vec![0x23, 0x28]),
            T::write(ACC, vec![0x20, 0x47]),
            T::write_read(ACC, vec![0x27], vec![0x08]),
            T::write_read(ACC, vec![0xA8], vec![0, 0, 0x30, 0xF8, 0xA0, 0x0F]),
            T::write_read(ACC, vec![0xA8], vec![0; 6]).with_error(NACK),
        ]),
        AccelChip::Lsm303dlhc,
    );
    a.set_config(AccelConfig::SEED).unwrap();
    assert!(a.status().unwrap().xyz_new_data());
    let acc = a.acceleration().unwrap();
    assert_eq!(acc.counts(), [0, -125, 250]);
    assert!((acc.m_per_s2().z - 9.80665).abs() < 1e-5);
    assert_eq!(acc.mg_per_digit(), 4.0);
    assert_eq!(a.acceleration(), Err(Error::Bus(NACK)));
    a.destroy().done();
}

// ---------------------------------------------------------------- magnetometer

#[test]
fn mag_init_checks_identification_then_writes_cra_crb_mr() {
    let mut m = Lsm303Mag::new(
        Mock::new(&[
            T::write_read(MAG, vec![0x0A], b"H43".to_vec()),
            T::write_read(MAG, vec![0x0F], vec![0x3C]),
            T::write(MAG, vec![0x00, 0x10]),
            T::write(MAG, vec![0x01, 0x20]),
            T::write(MAG, vec![0x02, 0x03]),
        ]),
        MagChip::Lsm303dlhc,
    );
    let id = m.init().unwrap();
    assert!(id.is_lsm303() && id.answers_dlm_id());
    m.destroy().done();

    let mut m = Lsm303Mag::new(
        Mock::new(&[
            T::write_read(MAG, vec![0x0A], b"X43".to_vec()),
            T::write_read(MAG, vec![0x0F], vec![0x00]),
        ]),
        MagChip::Lsm303dlhc,
    );
    assert_eq!(
        m.init(),
        Err(Error::UnknownDevice {
            address: MAG,
            who_am_i: b'X'
        })
    );
    m.destroy().done();
}

#[test]
fn mag_seed_preset_writes_only_mr() {
    let mut m = Lsm303Mag::new(Mock::new(&[T::write(MAG, vec![0x02, 0x00])]), MagChip::Lsm303dlhc);
    m.set_config(MagConfig::SEED).unwrap();
    m.set_config(MagConfig::SEED).unwrap();
    m.destroy().done();
}

#[test]
fn mag_setters_single_mode_always_writes() {
    let mut m = Lsm303Mag::new(
        Mock::new(&[
            T::write(MAG, vec![0x00, 0x18]), // 75 Hz: DO = 110
            T::write(MAG, vec![0x01, 0xE0]), // ±8.1 gauss
            T::write(MAG, vec![0x02, 0x01]), // single
            T::write(MAG, vec![0x02, 0x01]), // single again: a new conversion
            T::write(MAG, vec![0x00, 0x98]), // temperature sensor on
        ]),
        MagChip::Lsm303dlhc,
    );
    m.set_output_data_rate(MagOdr::Hz75).unwrap();
    m.set_gain(MagGain::Gauss8_1).unwrap();
    m.set_mode(MagMode::Single).unwrap();
    m.set_mode(MagMode::Single).unwrap();
    m.set_temperature_sensor(true).unwrap();
    m.destroy().done();
    let mut m = Lsm303Mag::new(Mock::new(&[]), MagChip::Lsm303dlm);
    assert_eq!(m.set_temperature_sensor(true), Err(Error::InvalidInput));
    assert_eq!(m.set_output_data_rate(MagOdr::Hz220), Err(Error::InvalidInput));
    assert_eq!(m.temperature_raw(), Err(Error::InvalidInput));
    m.destroy().done();
}

#[test]
fn mag_reads_field_status_temperature_in_chip_order() {
    let bytes = vec![0x00, 110, 0x01, 0xEA, 0xFF, 0x92];
    let mut m = Lsm303Mag::new(
        Mock::new(&[
            T::write_read(MAG, vec![0x03], bytes.clone()),
            T::write_read(MAG, vec![0x09], vec![0x01]),
            T::write_read(MAG, vec![0x31], vec![0x01, 0x80]),
        ]),
        MagChip::Lsm303dlhc,
    );
    let f = m.magnetic_field().unwrap();
    assert_eq!(f.raw(), [110, -110, 490]); // X, Z, Y on the wire
    let ut = f.micro_tesla();
    assert!((ut.x - 10.0).abs() < 1e-4 && (ut.y + 10.0).abs() < 1e-4 && (ut.z - 50.0).abs() < 1e-4);
    assert!(m.status().unwrap().data_ready());
    assert_eq!(m.temperature_raw(), Ok(24)); // 3 °C above the unspecified zero
    m.destroy().done();

    let mut m = Lsm303Mag::new(Mock::new(&[T::write_read(MAG, vec![0x03], bytes)]), MagChip::Lsm303dlh);
    let f = m.magnetic_field().unwrap();
    assert_eq!(f.raw(), [110, 490, -110]); // X, Y, Z on the wire
    m.destroy().done();
}

#[test]
fn mag_power_up_waits_one_period_plus_1_ms() {
    let mut m = Lsm303Mag::new(Mock::new(&[T::write(MAG, vec![0x02, 0x00])]), MagChip::Lsm303dlhc);
    let mut delay = CheckedDelay::new(&[D::delay_us(67_666)]);
    m.power_up(&mut delay).unwrap();
    m.power_up(&mut delay).unwrap();
    delay.done();
    m.destroy().done();
}

// ---------------------------------------------------------------- board

fn v2_detection() -> Vec<T> {
    vec![
        T::write_read(0x6B, vec![0x0F], vec![0xD4]),
        T::write_read(0x19, vec![0x20], vec![0x07]),
        T::write_read(MAG, vec![0x0A], b"H43".to_vec()),
        T::write_read(MAG, vec![0x0F], vec![0x3C]),
    ]
}

fn v2_seed_writes() -> Vec<T> {
    vec![
        T::write(0x6B, vec![0x23, 0x20]),
        T::write(0x6B, vec![0x20, 0x0F]),
        T::write(0x19, vec![0x23, 0x28]),
        T::write(0x19, vec![0x20, 0x47]),
        T::write(MAG, vec![0x00, 0x10]),
        T::write(MAG, vec![0x01, 0x20]),
        T::write(MAG, vec![0x02, 0x00]),
    ]
}

/// The configuration check of every `read`: gyro CTRL_REG1, accelerometer CTRL_REG1_A, magnetometer MR_REG_M.
fn v2_verify() -> Vec<T> {
    vec![
        T::write_read(0x6B, vec![0x20], vec![0x0F]),
        T::write_read(0x19, vec![0x20], vec![0x47]),
        T::write_read(MAG, vec![0x02], vec![0x00]),
    ]
}

#[test]
fn board_v2_init_and_read() {
    let mut expect = v2_detection();
    expect.extend(v2_seed_writes());
    expect.extend(v2_verify());
    expect.extend([
        T::write_read(0x6B, vec![0xA8], vec![0xE8, 0x03, 0, 0, 0, 0]),
        T::write_read(0x19, vec![0xA8], vec![0, 0, 0, 0, 0x60, 0xF0]),
        T::write_read(MAG, vec![0x03], vec![0x00, 110, 0x00, 0x00, 0x00, 0x00]),
    ]);
    let mut imu = MinImu9::new(Mock::new(&expect), Mounting::Underside);
    let mut delay = CheckedDelay::new(&[D::delay_us(67_666)]); // the magnetometer's first conversion is last
    assert_eq!(imu.init(&mut delay), Ok(BoardInfo::V2));
    delay.done();
    let s = imu.read().unwrap();
    assert!((s.gyro.x - 70f32.to_radians()).abs() < 1e-5);
    assert_eq!(s.raw.accel, [0, 0, -250]);
    assert!((s.accel.z + 9.80665).abs() < 1e-5);
    assert!((s.mag.x - 10.0).abs() < 1e-4);
    imu.destroy().done();
}

#[test]
fn board_v1_detection_skips_nacking_addresses() {
    let expect = vec![
        T::write_read(0x6B, vec![0x0F], vec![0]).with_error(NACK),
        T::write_read(0x6A, vec![0x0F], vec![0]).with_error(NACK),
        T::write_read(0x69, vec![0x0F], vec![0xD3]),
        T::write_read(0x19, vec![0x20], vec![0]).with_error(NACK),
        T::write_read(0x18, vec![0x20], vec![0x07]),
        T::write_read(MAG, vec![0x0A], b"H43".to_vec()),
        T::write_read(MAG, vec![0x0F], vec![0x00]),
        T::write(0x69, vec![0x23, 0x20]),
        T::write(0x69, vec![0x20, 0x0F]),
        T::write(0x18, vec![0x23, 0x30]),
        T::write(0x18, vec![0x20, 0x27]),
        T::write(MAG, vec![0x00, 0x10]),
        T::write(MAG, vec![0x01, 0x20]),
        T::write(MAG, vec![0x02, 0x00]),
    ];
    let mut imu = MinImu9::new(Mock::new(&expect), Mounting::TopSide);
    assert_eq!(imu.init(&mut NoopDelay::new()), Ok(BoardInfo::V1_DLH));
    imu.destroy().done();
}

#[test]
fn board_detection_errors() {
    // No gyro anywhere.
    let expect: Vec<T> = [0x6B, 0x6A, 0x69, 0x68]
        .iter()
        .map(|&a| T::write_read(a, vec![0x0F], vec![0]).with_error(NACK))
        .collect();
    let mut imu = MinImu9::new(Mock::new(&expect), Mounting::Underside);
    assert_eq!(imu.detect(), Err(Error::NotDetected(Sensor::Gyro)));
    assert_eq!(imu.read(), Err(Error::NotDetected(Sensor::Gyro)));
    imu.destroy().done();
    // A bus error that is not a NACK stops the probing.
    let mut imu = MinImu9::new(
        Mock::new(&[T::write_read(0x6B, vec![0x0F], vec![0]).with_error(ErrorKind::Bus)]),
        Mounting::Underside,
    );
    assert_eq!(imu.detect(), Err(Error::Bus(ErrorKind::Bus)));
    imu.destroy().done();
    // Gyro found, no accelerometer.
    let mut imu = MinImu9::new(
        Mock::new(&[
            T::write_read(0x6B, vec![0x0F], vec![0xD4]),
            T::write_read(0x19, vec![0x20], vec![0]).with_error(NACK),
            T::write_read(0x18, vec![0x20], vec![0]).with_error(NACK),
        ]),
        Mounting::Underside,
    );
    assert_eq!(imu.detect(), Err(Error::NotDetected(Sensor::Accel)));
    imu.destroy().done();
    // Something else at 0x1E.
    let mut e = v2_detection();
    e[2] = T::write_read(MAG, vec![0x0A], vec![0x49, 0x00, 0x00]);
    let mut imu = MinImu9::new(Mock::new(&e), Mounting::Underside);
    assert_eq!(
        imu.detect(),
        Err(Error::UnknownDevice {
            address: MAG,
            who_am_i: 0x49
        })
    );
    imu.destroy().done();
    // An unknown gyro id.
    let mut imu = MinImu9::new(
        Mock::new(&[T::write_read(0x6B, vec![0x0F], vec![0xD5])]),
        Mounting::Underside,
    );
    assert_eq!(
        imu.detect(),
        Err(Error::UnknownDevice {
            address: 0x6B,
            who_am_i: 0xD5
        })
    );
    imu.destroy().done();
}

#[test]
fn board_init_known_skips_probing_and_validates_first() {
    let mut imu = MinImu9::new(Mock::new(&v2_seed_writes()), Mounting::Underside);
    imu.init_known(BoardInfo::V2, &mut NoopDelay::new()).unwrap();
    imu.destroy().done();
    let settings = archytas_sensors::Settings {
        accel: AccelConfig {
            full_scale: AccelFullScale::G16,
            ..AccelConfig::SEED
        },
        ..Default::default()
    };
    let mut imu = MinImu9::with_settings(Mock::new(&[]), Mounting::Underside, settings);
    assert_eq!(
        imu.init_known(BoardInfo::V1_DLM, &mut NoopDelay::new()),
        Err(Error::InvalidInput)
    );
    imu.destroy().done();
}

// ---------------------------------------------------------------- async flavour

#[cfg(feature = "async")]
mod asynchronous {
    use super::*;
    use crate::common::block_on;
    use archytas_sensors::asynch;

    #[test]
    fn async_board_does_the_same_transactions() {
        let mut expect = v2_detection();
        expect.extend(v2_seed_writes());
        expect.extend(v2_verify());
        expect.push(T::write_read(0x6B, vec![0xA8], vec![0xE8, 0x03, 0, 0, 0, 0]));
        expect.push(T::write_read(0x19, vec![0xA8], vec![0, 0, 0, 0, 0x60, 0xF0]));
        expect.push(T::write_read(MAG, vec![0x03], vec![0; 6]));
        let mut imu = asynch::MinImu9::new(Mock::new(&expect), Mounting::Underside);
        let mut delay = CheckedDelay::new(&[D::async_delay_us(67_666)]);
        assert_eq!(block_on(imu.init(&mut delay)), Ok(BoardInfo::V2));
        let s = block_on(imu.read()).unwrap();
        assert_eq!(s.raw.gyro, [1000, 0, 0]);
        delay.done();
        imu.destroy().done();
    }

    #[test]
    fn async_drivers_each_register() {
        let mut g = asynch::L3g::new(
            Mock::new(&[
                T::write_read(GYRO, vec![0x0F], vec![0xD7]),
                T::write(GYRO, vec![0x23, 0x00]),
                T::write(GYRO, vec![0x20, 0x07]),
                T::write(GYRO, vec![0x20, 0x0F]),
                T::write_read(GYRO, vec![0x27], vec![0x08]),
                T::write_read(GYRO, vec![0x26], vec![5]),
            ]),
            GYRO,
        );
        assert_eq!(block_on(g.init()), Ok(GyroChip::L3gd20h));
        let mut delay = CheckedDelay::new(&[D::async_delay_us(63_158)]);
        block_on(g.power_up(&mut delay)).unwrap();
        assert!(block_on(g.status()).unwrap().xyz_new_data());
        assert_eq!(block_on(g.temperature_raw()), Ok(5));
        delay.done();
        g.destroy().done();

        let mut a = asynch::Lsm303Accel::new(
            Mock::new(&[
                T::write(0x18, vec![0x23, 0x30]),
                T::write(0x18, vec![0x20, 0x27]).with_error(NACK),
                T::write(0x18, vec![0x20, 0x27]),
            ]),
            AccelChip::Lsm303dlm,
        );
        assert_eq!(block_on(a.set_config(AccelConfig::SEED)), Err(Error::Bus(NACK)));
        block_on(a.set_config(AccelConfig::SEED)).unwrap();
        a.destroy().done();

        let mut m = asynch::Lsm303Mag::new(
            Mock::new(&[
                T::write(MAG, vec![0x02, 0x01]),
                T::write_read(MAG, vec![0x09], vec![0x03]),
            ]),
            MagChip::Lsm303dlm,
        );
        block_on(m.set_mode(MagMode::Single)).unwrap();
        assert!(block_on(m.status()).unwrap().locked());
        m.destroy().done();
    }
}
