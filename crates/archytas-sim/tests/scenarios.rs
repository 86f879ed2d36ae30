//! The shipped scenarios load, and with ideal sensors the samples agree with the truth.

use archytas_math::{UnitQuaternion, Vector3};
use archytas_sim::scenario::Scenario;
use archytas_sim::{presets, Simulator};
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios"))
}

#[test]
fn every_shipped_scenario_loads() {
    let mut n = 0;
    for e in std::fs::read_dir(dir()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml" || x == "json") {
            let sc = Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
            assert!(Simulator::new(sc.config(), 1).sample_count() > 1000, "{}", p.display());
            n += 1;
        }
    }
    assert!(n >= 6);
}

#[test]
fn wmm_field_at_berlin_is_plausible() {
    let sc = Scenario::load(&dir().join("handheld_figure_eight.toml")).unwrap();
    let b = sc.field_ned;
    // Berlin 2026: about 17.5 µT north, 1.6 µT east (declination ≈ 5°), 46.5 µT down.
    let decl = b.y.atan2(b.x).to_degrees();
    let incl = b.z.atan2(b.x.hypot(b.y)).to_degrees();
    assert!(
        (3.0..8.0).contains(&decl) && (66.0..70.0).contains(&incl),
        "{b:?} {decl} {incl}"
    );
    assert!((45.0..55.0).contains(&b.norm()));
}

#[test]
fn ideal_sensors_read_the_truth_in_flight() {
    // Loop and roll with ideal sensors: the accelerometer is the truth's specific force, the
    // magnetometer the earth field rotated into the body, and integrating the gyro (exact
    // exponential map at 100 Hz) follows the truth attitude: the truth is self-consistent.
    let mut sc = Scenario::load(&dir().join("loop_and_roll.toml")).unwrap();
    sc.imu = presets::ideal();
    let mut sim = Simulator::new(sc.config(), 1);
    let mut q: Option<UnitQuaternion<f64>> = None;
    let mut prev_gyro = Vector3::zeros();
    let (mut worst_att, mut worst_mag) = (0.0f64, 0.0f64);
    while let Some(s) = sim.next_sample() {
        assert!((s.accel - s.truth.specific_force).norm() < 1e-12);
        let b = s.truth.att.inverse_rotate(sc.field_ned);
        worst_mag = worst_mag.max((s.mag - b).norm());
        // Trapezoid of the rates over the step (the truth is sampled at the end of each).
        q = Some(match q {
            None => s.truth.att,
            Some(q) => q.integrate((prev_gyro + s.gyro) * 0.5, 0.01),
        });
        prev_gyro = s.gyro;
        worst_att = worst_att.max(q.unwrap().angle_to(&s.truth.att));
    }
    assert!(worst_mag < 1e-9, "{worst_mag}");
    // Rates up to π rad/s at 100 Hz: the trapezoid's commutation error stays below 0.1°.
    assert!(worst_att.to_degrees() < 0.1, "{}", worst_att.to_degrees());
}
