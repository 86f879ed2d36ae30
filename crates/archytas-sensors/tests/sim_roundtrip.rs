//! Round trips through the simulated devices: a known rate, force and field in → the same values out, for each
//! full scale / gain, both mountings and each board version.

use archytas_math::Vector3;
use archytas_sensors::sim::{
    L3gSim, Lsm303AccelSim, Lsm303MagSim, MinImu9Sim, SimBus, SimGyroChip, SimMagChip, Targets,
};
use archytas_sensors::{
    AccelChip, AccelConfig, AccelFullScale, AccelMode, AccelOdr, BoardInfo, BoardVersion, GyroConfig, GyroFullScale,
    L3g, Lsm303Accel, Lsm303Mag, MagChip, MagConfig, MagGain, MinImu9, Mounting, Saturation,
};
use core::cell::RefCell;
use proptest::prelude::*;

const G: f32 = 9.80665;

mod common;
use common::NoDelay;

fn close(a: Vector3<f32>, b: Vector3<f32>, tol: [f32; 3], what: &str) {
    let (a3, b3) = (a.to_array(), b.to_array());
    for i in 0..3 {
        // Float slack: a few ulps of the value on top of the quantisation tolerance.
        let slack = 1e-6 + 1e-6 * b3[i].abs();
        assert!(
            (a3[i] - b3[i]).abs() <= tol[i] + slack,
            "{what}: axis {i}: got {a:?}, want {b:?}, tol {tol:?}"
        );
    }
}

/// Half a digit (the rounding error of the simulated ADC).
fn half(lsb: f32) -> f32 {
    0.5 * lsb * 1.0001
}

fn boards() -> [(MinImu9Sim, BoardInfo); 3] {
    [
        (MinImu9Sim::v2(), BoardInfo::V2),
        (MinImu9Sim::v1(SimMagChip::Lsm303dlm), BoardInfo::V1_DLM),
        (MinImu9Sim::v1(SimMagChip::Lsm303dlh), BoardInfo::V1_DLH),
    ]
}

#[test]
fn each_board_version_and_mounting_round_trips_in_si() {
    let rate = Vector3::new(0.3, -1.2, 2.5); // rad/s
    let force = Vector3::new(1.5, -2.0, -9.0); // m/s²
    let field = Vector3::new(21.0, -3.5, 43.0); // µT
    for (board, expected) in boards() {
        for mounting in [Mounting::Underside, Mounting::TopSide] {
            let world = RefCell::new(SimBus::new(board.clone()));
            let mut imu = MinImu9::new(SimBus::shared(&world), mounting);
            assert_eq!(imu.init(&mut NoDelay), Ok(expected));
            assert_eq!(imu.version(), Some(expected.version));
            world
                .borrow_mut()
                .devices_mut()
                .set_board_motion(mounting, rate, force, field);
            let s = imu.read().unwrap();
            let gyro_lsb = 0.07f32.to_radians();
            let accel_lsb = if expected.accel == AccelChip::Lsm303dlhc {
                4e-3 * G
            } else {
                3.9e-3 * G
            };
            let (xy, z) = if expected.mag == MagChip::Lsm303dlh {
                (1055.0f32, 950.0f32)
            } else {
                (1100.0, 980.0)
            };
            close(s.gyro, rate, [half(gyro_lsb); 3], "gyro");
            close(s.accel, force, [half(accel_lsb); 3], "accel");
            close(
                s.mag,
                field,
                [half(100.0 / xy), half(100.0 / xy), half(100.0 / z)],
                "mag",
            );
            assert!(s.saturation.is_empty());
            // Raw access agrees with the sample: chip axes, body = mounting applied.
            let raw = imu.read_raw().unwrap();
            assert_eq!(raw, s.raw);
            let body = raw.to_body(mounting);
            assert_eq!(body.gyro[2] > 0, rate.z > 0.0);
            assert_eq!(body.accel[2] < 0, force.z < 0.0);
        }
    }
}

#[test]
fn level_and_still_reads_minus_g_on_body_z_for_both_mountings() {
    for mounting in [Mounting::Underside, Mounting::TopSide] {
        let mut board = MinImu9Sim::v2();
        // What the chip sees: with the chips on the underside chip z points down, so the upward specific force
        // reads −1 g on chip z; on top, +1 g.
        let chip_z = if mounting == Mounting::Underside { -G } else { G };
        board.accel.set_specific_force(Vector3::new(0.0, 0.0, chip_z));
        let mut imu = MinImu9::new(SimBus::new(board), mounting);
        imu.init(&mut NoDelay).unwrap();
        let s = imu.read().unwrap();
        close(s.accel, Vector3::new(0.0, 0.0, -G), [0.02; 3], "accel");
        // The seed's SENSOR_SIGN applied to the chip counts gives the gravity vector instead (+1 g on body z).
        let seed_z = mounting.seed_sensor_sign()[5] as i32 * s.raw.accel[2] as i32;
        assert_eq!(seed_z, 250);
    }
}

fn gyro_world(fs: GyroFullScale) -> (RefCell<SimBus<L3gSim>>, GyroConfig) {
    (
        RefCell::new(SimBus::new(L3gSim::l3gd20())),
        GyroConfig {
            full_scale: fs,
            ..GyroConfig::SEED
        },
    )
}

#[test]
fn gyro_each_full_scale() {
    for fs in [GyroFullScale::Dps250, GyroFullScale::Dps500, GyroFullScale::Dps2000] {
        let (world, config) = gyro_world(fs);
        let mut g = L3g::new(SimBus::shared(&world), 0x6B);
        g.init().unwrap();
        g.set_config(config).unwrap();
        let lsb = fs.rad_per_s_per_digit();
        let range = fs.dps().to_radians();
        for k in [-0.95f32, -0.5, -0.01, 0.0, 0.003, 0.37, 0.95] {
            let rate = Vector3::new(k * range, -k * range * 0.5, k * range * 0.25);
            world.borrow_mut().devices_mut().set_angular_rate(rate);
            let r = g.angular_rate().unwrap();
            close(r.rad_per_s(), rate, [half(lsb); 3], "gyro");
            assert!(!r.is_saturated());
        }
        // Beyond the range: saturates and says so.
        world
            .borrow_mut()
            .devices_mut()
            .set_angular_rate(Vector3::new(2.0 * range, -2.0 * range, 0.0));
        let r = g.angular_rate().unwrap();
        assert_eq!(&r.raw()[..2], &[i16::MAX, i16::MIN]);
        assert!(r.is_saturated());
        // Status bits follow the reads.
        world.borrow_mut().devices_mut().sample();
        assert!(g.status().unwrap().xyz_new_data());
        g.angular_rate().unwrap();
        assert!(!g.status().unwrap().xyz_new_data());
    }
}

#[test]
fn gyro_each_chip_and_address() {
    for (chip, address) in [
        (SimGyroChip::L3gd20, 0x6A),
        (SimGyroChip::L3gd20h, 0x6B),
        (SimGyroChip::L3g4200d, 0x68),
        (SimGyroChip::I3g4250d, 0x69),
    ] {
        let mut bus = SimBus::new(L3gSim::new(chip, address));
        bus.devices_mut().set_temperature_raw(-7);
        let mut g = L3g::new(bus, address);
        let found = g.init().unwrap();
        assert_eq!(found.who_am_i(), chip.who_am_i());
        g.set_config(GyroConfig::SEED).unwrap();
        assert_eq!(g.temperature_raw(), Ok(-7));
        let mut bus = g.destroy();
        bus.devices_mut().set_angular_rate(Vector3::new(1.0, 2.0, 3.0));
        let mut g = L3g::new(bus, address);
        g.set_config(GyroConfig::SEED).unwrap(); // cache is fresh again: both registers rewritten
        close(
            g.angular_rate().unwrap().rad_per_s(),
            Vector3::new(1.0, 2.0, 3.0),
            [6.2e-4; 3],
            "gyro",
        );
    }
}

#[test]
fn accel_each_chip_full_scale_and_mode() {
    let chips = [
        (AccelChip::Lsm303dlhc, Lsm303AccelSim::lsm303dlhc()),
        (AccelChip::Lsm303dlm, Lsm303AccelSim::lsm303dlm()),
        (AccelChip::Lsm303dlh, Lsm303AccelSim::lsm303dlh()),
    ];
    let scales = [
        AccelFullScale::G2,
        AccelFullScale::G4,
        AccelFullScale::G8,
        AccelFullScale::G16,
    ];
    let modes = [AccelMode::LowPower, AccelMode::Normal, AccelMode::HighResolution];
    let mut checked = 0;
    for (chip, sim) in chips {
        for fs in scales {
            for mode in modes {
                let odr = if mode == AccelMode::LowPower && chip != AccelChip::Lsm303dlhc {
                    AccelOdr::Hz10
                } else {
                    AccelOdr::Hz100
                };
                let config = AccelConfig {
                    odr,
                    full_scale: fs,
                    mode,
                    block_data_update: true,
                };
                let Some(mg) = fs.mg_per_digit(chip) else { continue };
                let world = RefCell::new(SimBus::new(sim.clone()));
                let mut a = Lsm303Accel::new(SimBus::shared(&world), chip);
                a.init().unwrap();
                if config.registers(chip).is_none() {
                    assert_eq!(a.set_config(config), Err(archytas_sensors::Error::InvalidInput));
                    continue;
                }
                a.set_config(config).unwrap();
                // Resolution: 12 bits, except the DLHC's normal (10) and low-power (8) modes.
                let step = match (chip, mode) {
                    (AccelChip::Lsm303dlhc, AccelMode::Normal) => 4.0,
                    (AccelChip::Lsm303dlhc, AccelMode::LowPower) => 16.0,
                    _ => 1.0,
                };
                // Truncation to the coarser resolution loses up to (step − 0.5) digits.
                let tol = (step - 0.5) * mg * 1e-3 * G * 1.0001;
                let range = fs.g() * G;
                for k in [-0.95f32, -0.3, 0.0, 0.01, 0.5, 0.95] {
                    let f = Vector3::new(k * range, -0.7 * k * range, 0.2 * k * range);
                    world.borrow_mut().devices_mut().set_specific_force(f);
                    let acc = a.acceleration().unwrap();
                    close(acc.m_per_s2(), f, [tol; 3], "accel");
                    assert!(!acc.is_saturated());
                }
                world
                    .borrow_mut()
                    .devices_mut()
                    .set_specific_force(Vector3::new(0.0, 0.0, 2.0 * range));
                assert!(a.acceleration().unwrap().is_saturated());
                checked += 1;
            }
        }
    }
    // DLHC: 4 scales × 3 modes; DLM, DLH: 3 scales × 2 modes (low-power is a rate there, and is rejected).
    assert_eq!(checked, 12 + 6 + 6);
}

#[test]
fn mag_each_chip_and_gain() {
    use MagGain::*;
    let gains = [Gauss1_3, Gauss1_9, Gauss2_5, Gauss4_0, Gauss4_7, Gauss5_6, Gauss8_1];
    for (chip, sim) in [
        (MagChip::Lsm303dlhc, Lsm303MagSim::lsm303dlhc()),
        (MagChip::Lsm303dlm, Lsm303MagSim::lsm303dlm()),
        (MagChip::Lsm303dlh, Lsm303MagSim::lsm303dlh()),
    ] {
        for gain in gains {
            let world = RefCell::new(SimBus::new(sim.clone()));
            let mut m = Lsm303Mag::new(SimBus::shared(&world), chip);
            m.init().unwrap();
            m.set_config(MagConfig {
                gain,
                ..MagConfig::SEED
            })
            .unwrap();
            let (xy, z) = gain.lsb_per_gauss(chip);
            let range_ut = gain.gauss() * 100.0;
            for k in [-0.9f32, -0.2, 0.0, 0.05, 0.6, 0.9] {
                let f = Vector3::new(k * range_ut, 0.5 * k * range_ut, -k * range_ut);
                world.borrow_mut().devices_mut().set_field(f);
                let field = m.magnetic_field().unwrap();
                let tol = [half(100.0 / xy as f32), half(100.0 / xy as f32), half(100.0 / z as f32)];
                close(field.micro_tesla(), f, tol, "mag");
                assert!(!field.is_overflow());
            }
            // 4096 digits on every axis is far outside the 12-bit output: overflow (−4096).
            let huge = 4096.0 / z as f32 * 100.0;
            world.borrow_mut().devices_mut().set_field(Vector3::new(0.0, 0.0, huge));
            let field = m.magnetic_field().unwrap();
            assert_eq!(field.raw()[2], -4096);
            assert!(field.is_overflow());
            assert!(!m.status().unwrap().data_ready());
        }
    }
}

#[test]
fn mag_single_mode_and_temperature() {
    let world = RefCell::new(SimBus::new(Lsm303MagSim::lsm303dlhc()));
    let mut m = Lsm303Mag::new(SimBus::shared(&world), MagChip::Lsm303dlhc);
    m.init().unwrap();
    world
        .borrow_mut()
        .devices_mut()
        .set_field(Vector3::new(10.0, 20.0, 30.0)); // asleep: not latched
    m.set_temperature_sensor(true).unwrap();
    world.borrow_mut().devices_mut().set_temperature_raw(200);
    assert_eq!(m.temperature_raw(), Ok(200));
    m.set_mode(archytas_sensors::MagMode::Single).unwrap();
    assert!(m.status().unwrap().data_ready());
    close(
        m.magnetic_field().unwrap().micro_tesla(),
        Vector3::new(10.0, 20.0, 30.0),
        [0.06; 3],
        "single",
    );
    // The chip went back to sleep: a new field is not converted until the next single request.
    world
        .borrow_mut()
        .devices_mut()
        .set_field(Vector3::new(-10.0, 0.0, 0.0));
    assert!(!m.status().unwrap().data_ready());
    m.set_mode(archytas_sensors::MagMode::Single).unwrap();
    close(
        m.magnetic_field().unwrap().micro_tesla(),
        Vector3::new(-10.0, 0.0, 0.0),
        [0.06; 3],
        "single again",
    );
}

#[test]
fn board_saturation_flags() {
    // Set while the chips are still powered down: latched when init powers them up.
    let mut board = MinImu9Sim::v2();
    board.gyro.set_raw([i16::MIN, 0, 0]);
    board.mag.set_raw([0, -4096, 0]);
    board.accel.set_specific_force(Vector3::new(100.0, 0.0, 0.0)); // 10.2 g on ±8 g
    let mut imu = MinImu9::new(SimBus::new(board), Mounting::TopSide);
    imu.init(&mut NoDelay).unwrap();
    let s = imu.read().unwrap();
    assert!(s.saturation.contains(Saturation::GYRO));
    assert!(s.saturation.contains(Saturation::ACCEL));
    assert!(s.saturation.contains(Saturation::MAG));
    // TopSide: y and z negated; −32768 on x stays.
    assert_eq!(s.raw.to_body(Mounting::TopSide).gyro[0], i16::MIN);
    assert!(s.gyro.x < -34.0);
}

#[test]
fn other_combinations_detect_as_expected() {
    // An L3GD20 at SA0 low with a DLHC: still v2.
    let board = MinImu9Sim::custom(
        SimGyroChip::L3gd20,
        0x6A,
        Lsm303AccelSim::lsm303dlhc(),
        Lsm303MagSim::lsm303dlhc(),
    );
    let mut imu = MinImu9::new(SimBus::new(board), Mounting::Underside);
    let info = imu.init(&mut NoDelay).unwrap();
    assert_eq!((info.version, info.gyro_address), (BoardVersion::V2, 0x6A));
    // An I3G4250D with a DLM whose accelerometer is at SA0 high (0x19).
    let board = MinImu9Sim::custom(
        SimGyroChip::I3g4250d,
        0x68,
        Lsm303AccelSim::new(archytas_sensors::sim::SimAccelChip::Lsm303dlm, 0x19),
        Lsm303MagSim::lsm303dlm(),
    );
    let mut imu = MinImu9::new(SimBus::new(board), Mounting::Underside);
    let info = imu.init(&mut NoDelay).unwrap();
    assert_eq!(info.version, BoardVersion::V1);
    assert_eq!(
        (info.accel, info.accel_address, info.mag),
        (AccelChip::Lsm303dlm, 0x19, MagChip::Lsm303dlm)
    );
    // Nothing at the magnetometer's address.
    let mut bus = SimBus::new(MinImu9Sim::v2());
    bus.devices_mut().mag.faults_mut().absent = true;
    let mut imu = MinImu9::new(bus, Mounting::Underside);
    assert_eq!(
        imu.init(&mut NoDelay),
        Err(archytas_sensors::Error::NotDetected(archytas_sensors::Sensor::Mag))
    );
    // Arrays of devices work as a bus too.
    let mut devices = [L3gSim::l3gd20(), L3gSim::new(SimGyroChip::L3g4200d, 0x69)];
    assert!(devices.target(0x69).is_some() && devices.target(0x6A).is_none());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn prop_board_round_trip(
        rate in proptest::array::uniform3(-30.0f32..30.0),
        force in proptest::array::uniform3(-70.0f32..70.0),
        field in proptest::array::uniform3(-120.0f32..120.0),
        top in any::<bool>(),
        which in 0usize..3,
    ) {
        let mounting = if top { Mounting::TopSide } else { Mounting::Underside };
        let (board, info) = boards()[which].clone();
        let world = RefCell::new(SimBus::new(board));
        let mut imu = MinImu9::new(SimBus::shared(&world), mounting);
        imu.init(&mut NoDelay).unwrap();
        let (rate, force, field) = (Vector3::from_array(rate), Vector3::from_array(force), Vector3::from_array(field));
        world.borrow_mut().devices_mut().set_board_motion(mounting, rate, force, field);
        let s = imu.read().unwrap();
        let accel_lsb = if info.accel == AccelChip::Lsm303dlhc { 4e-3 * G } else { 3.9e-3 * G };
        let (xy, z) = if info.mag == MagChip::Lsm303dlh { (1055.0f32, 950.0f32) } else { (1100.0, 980.0) };
        // Error beyond the half-step quantisation bound, less the f32 rounding of the scaling
        // (a few ulps of the value: at 44 m/s² that is 1e-5 m/s², which a tie can need).
        let d = |a: Vector3<f32>, b: Vector3<f32>| {
            let slack = |t: f32| (4.0 * f32::EPSILON * t.abs()).max(0.0);
            [(a.x - b.x).abs() - slack(b.x), (a.y - b.y).abs() - slack(b.y), (a.z - b.z).abs() - slack(b.z)]
        };
        for e in d(s.gyro, rate) { prop_assert!(e <= half(0.07f32.to_radians())); }
        for e in d(s.accel, force) { prop_assert!(e <= half(accel_lsb)); }
        let em = d(s.mag, field);
        prop_assert!(em[0] <= half(100.0 / xy) && em[1] <= half(100.0 / xy) && em[2] <= half(100.0 / z));
        prop_assert!(s.saturation.is_empty());
    }
}

#[cfg(feature = "async")]
#[test]
fn async_board_round_trip_through_the_sim() {
    use common::block_on;
    let world = RefCell::new(SimBus::new(MinImu9Sim::v1(SimMagChip::Lsm303dlm)));
    let mut imu = archytas_sensors::asynch::MinImu9::new(SimBus::shared(&world), Mounting::TopSide);
    assert_eq!(block_on(imu.init(&mut NoDelay)), Ok(BoardInfo::V1_DLM));
    let (rate, force, field) = (
        Vector3::new(-0.5, 0.25, 1.0),
        Vector3::new(0.0, 3.0, -9.0),
        Vector3::new(5.0, 6.0, 7.0),
    );
    world
        .borrow_mut()
        .devices_mut()
        .set_board_motion(Mounting::TopSide, rate, force, field);
    let s = block_on(imu.read()).unwrap();
    close(s.gyro, rate, [6.2e-4; 3], "gyro");
    close(s.accel, force, [0.02; 3], "accel");
    close(s.mag, field, [0.06; 3], "mag");
}
