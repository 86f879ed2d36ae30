//! `archytas calibrate`: the profile written as JSON equals the library's, applies identically
//! after loading; bad input exits with code 2, file:line and no output file; the magnetometer fit
//! follows a hard-iron shift exactly.

use archytas_calib::{CalibError, CalibrationProfile, CalibrationSource, FitKind};
use archytas_cli::calibrate::{calibrate, fit_mag, CalibrateArgs};
use archytas_cli::log::read_log;
use archytas_math::Vector3;
use std::path::PathBuf;
use std::process::Command;

fn fixture() -> PathBuf {
    archytas_cli::fixtures_dir().join("broad_02_undisturbed_slow_rotation_B_excerpt.csv.gz")
}

fn args(log: PathBuf, out: Option<PathBuf>) -> CalibrateArgs {
    CalibrateArgs {
        logs: vec![log],
        out,
        window: 0.5,
        gyro_std_max: 0.01,
        accel_std_max: 0.1,
        gyro_mean_max: 0.1,
        gravity: 9.80665,
    }
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("archytas-calib-cli-{}-{}", name, std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn written_profile_equals_the_library_fit_and_applies_identically() {
    let dir = tmpdir("ok");
    let out = dir.join("profile.json");
    let o = Command::new(env!("CARGO_BIN_EXE_archytas"))
        .args(["calibrate", fixture().to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = String::from_utf8_lossy(&o.stdout);
    for key in [
        "still windows:",
        "gyro bias:",
        "mag fit:",
        "field strength:",
        "coverage:",
        "accel:",
    ] {
        assert!(report.contains(key), "{key} missing in\n{report}");
    }
    let loaded: CalibrationProfile<f64> = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let log = read_log(&fixture()).unwrap();
    let c = calibrate(&log, &args(fixture(), None));
    let again: CalibrationProfile<f64> = serde_json::from_str(&serde_json::to_string(&c.profile).unwrap()).unwrap();
    assert_eq!(again, c.profile, "serde_json round trip");
    assert_eq!(loaded, c.profile);
    // The excerpt has still parts (gyro bias) and turns (mag), but only one still face (no accel).
    assert_eq!(loaded.gyro.source, CalibrationSource::Startup);
    assert!(matches!(
        loaded.mag.source,
        CalibrationSource::Ellipsoid | CalibrationSource::Sphere
    ));
    assert_eq!(loaded.accel.source, CalibrationSource::Identity);
    assert!(matches!(c.accel, Err(CalibError::MissingOrientations { .. })));
    for r in log.rows.iter().step_by(997) {
        assert_eq!(
            loaded.apply_mag(Vector3::from(r.mag)),
            c.profile.apply_mag(Vector3::from(r.mag))
        );
        assert_eq!(
            loaded.apply_gyro(Vector3::from(r.gyr), None),
            c.profile.apply_gyro(Vector3::from(r.gyr), None)
        );
    }
    // Gyro bias from still windows: the mean of still samples, |b| well under 0.01 rad/s here.
    let g = c.gyro.unwrap();
    assert!(g.bias.norm() < 0.01 && g.samples > 1000, "{g:?}");
}

#[test]
fn bad_input_exits_2_with_file_and_line_and_writes_nothing() {
    let dir = tmpdir("bad");
    let log = dir.join("bad.csv");
    std::fs::write(
        &log,
        "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,qw,qx,qy,qz,moving\n\
         0,0,0,0,0,0,9.8,20,0,40,1,0,0,0,0\n\
         0.01,0,0,x,0,0,9.8,20,0,40,1,0,0,0,0\n",
    )
    .unwrap();
    let out = dir.join("p.json");
    let o = Command::new(env!("CARGO_BIN_EXE_archytas"))
        .args(["calibrate", log.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.csv:3:"), "{err}");
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "a temporary file was left behind"
    );
}

#[test]
fn mag_fit_follows_a_hard_iron_shift_exactly() {
    let log = read_log(&fixture()).unwrap();
    let base = fit_mag(&log.rows).unwrap();
    let shift = Vector3::new(10.0, -20.0, 5.0);
    let mut rows = log.rows.clone();
    for r in &mut rows {
        r.mag = (Vector3::from(r.mag) + shift).to_array();
    }
    let shifted = fit_mag(&rows).unwrap();
    assert_eq!(shifted.kind, base.kind);
    assert!((shifted.calibration.offset - base.calibration.offset - shift).norm() < 1e-6);
    for i in 0..3 {
        assert!((shifted.calibration.matrix.row(i) - base.calibration.matrix.row(i)).norm() < 1e-8);
    }
    assert!((shifted.field_strength - base.field_strength).abs() < 1e-8);
    // The excerpt (17 k rows) leaves a second quadric nearly as good (eigen gap ≈ 2): hard iron
    // only, with a field near BROAD's 44 µT.
    assert_eq!(base.kind, FitKind::Sphere);
    assert!((base.field_strength - 44.6).abs() < 0.5, "{}", base.field_strength);
}

#[test]
fn a_log_that_never_rests_has_no_gyro_bias() {
    let mut log = read_log(&fixture()).unwrap();
    for (i, r) in log.rows.iter_mut().enumerate() {
        r.gyr[0] += if i % 2 == 0 { 0.1 } else { -0.1 };
    }
    let c = calibrate(&log, &args(fixture(), None));
    assert_eq!(c.still_windows.0, 0);
    assert_eq!(c.gyro, Err(CalibError::NeverStill));
    assert_eq!(c.profile.gyro.source, CalibrationSource::Identity);
}

#[test]
fn a_log_turned_about_one_axis_reports_which_way_to_turn() {
    let dir = tmpdir("oneaxis");
    let log = dir.join("yaw_only.csv");
    let mut text = String::from("t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,qw,qx,qy,qz,moving\n");
    for i in 0..3000 {
        let t = i as f64 * 0.01;
        let psi = 0.5 * t;
        // Level board turning about its z axis: the field (16, 0, 41) µT turns in the x-y plane.
        let noise = if i % 2 == 0 { 0.05 } else { -0.05 };
        text += &format!(
            "{t},0,0,0.5,0,0,9.81,{},{},{},1,0,0,0,1\n",
            16.0 * psi.cos() + noise,
            -16.0 * psi.sin() - noise,
            41.0 + noise
        );
    }
    std::fs::write(&log, text).unwrap();
    let out = dir.join("p.json");
    let o = Command::new(env!("CARGO_BIN_EXE_archytas"))
        .args(["calibrate", log.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    // Nothing could be fitted: the report says why, but an all-identity profile is not written
    // (exit 2).
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing could be fitted"));
    let report = String::from_utf8_lossy(&o.stdout);
    // Turning at a constant 0.5 rad/s has no gyro variance, but it is not rest.
    assert!(
        report.contains("still windows: 0 of 60") && report.contains("the board was never still"),
        "{report}"
    );
    assert!(report.contains("orientation coverage too small"), "{report}");
    // The weakest direction is z: either horizontal axis adds the missing spread.
    assert!(
        report.contains("turn the board about its x axis") || report.contains("turn the board about its y axis"),
        "{report}"
    );
    assert!(!out.exists(), "an identity profile was written");
}

#[test]
fn robust_fit_ignores_a_magnet_near_the_board_for_part_of_the_log() {
    let log = read_log(&fixture()).unwrap();
    let n = log.rows.len();
    // The reference: the fit of the rows the magnet leaves alone.
    let base = fit_mag(&log.rows[..n - n / 10]).unwrap();
    // A magnet adds (30, −25, 20) µT on the last 10 % of the rows.
    let mut rows = log.rows.clone();
    for r in &mut rows[n - n / 10..] {
        r.mag = (Vector3::from(r.mag) + Vector3::new(30.0, -25.0, 20.0)).to_array();
    }
    let plain = archytas_cli::calibrate::fit_mag(&rows);
    let robust = archytas_cli::calibrate::fit_mag_robust(&rows).unwrap();
    let err = |f: &archytas_calib::MagFit| (f.calibration.offset - base.calibration.offset).norm();
    // Measured: plain 7.1 µT off, robust 1.3 µT (it keeps ~350 disturbed samples where the shifted
    // sphere crosses the true one; the excerpt's partial coverage makes the sphere sensitive).
    let plain = plain.unwrap();
    assert!(err(&robust) < 1.5, "robust |Δb| = {}", err(&robust));
    assert!(
        err(&plain) > 4.0 * err(&robust),
        "plain {} vs robust {}",
        err(&plain),
        err(&robust)
    );
    assert!(robust.samples < n as u32 - 1000, "{}", robust.samples);
}

#[test]
fn several_logs_are_pooled() {
    let dir = tmpdir("pool");
    let out = dir.join("pooled.json");
    let f = fixture();
    let o = Command::new(env!("CARGO_BIN_EXE_archytas"))
        .args([
            "calibrate",
            f.to_str().unwrap(),
            f.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = String::from_utf8_lossy(&o.stdout);
    let rows = read_log(&f).unwrap().rows.len();
    assert!(report.contains(&format!("{} rows", 2 * rows)), "{report}");
    // The same log twice: the same hard iron as the log alone (the fit sees each sample twice).
    let pooled: CalibrationProfile<f64> = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let single = fit_mag(&read_log(&f).unwrap().rows).unwrap();
    assert!((pooled.mag.offset - single.calibration.offset).norm() < 1e-6);
    // No log at all is a usage error.
    let o = Command::new(env!("CARGO_BIN_EXE_archytas"))
        .args(["calibrate"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn calibrate_refuses_non_finite_huge_and_unfittable_samples_with_exit_2() {
    let dir = tmpdir("values");
    let header =
        "# sample_period_s: 0.01\nt,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,qw,qx,qy,qz,moving\n";
    let log = |name: &str, row: &dyn Fn(usize) -> String| {
        let p = dir.join(name);
        let rows: String = (0..500).map(row).collect();
        std::fs::write(&p, format!("{header}{rows}")).unwrap();
        p
    };
    let cases = [
        (
            log("nan.csv", &|i| {
                format!(
                    "{},nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,0\n",
                    i as f64 * 0.01
                )
            }),
            "nan.csv:3:2: column `gyr_x`: `nan` is not finite",
        ),
        (
            log("huge.csv", &|i| {
                format!("{},0,0,0,0,0,9.8,1e300,1e300,1e300,1,0,0,0,0\n", i as f64 * 0.01)
            }),
            "huge.csv:3:8: column `mag_x`: `1e300` is beyond",
        ),
        // At the bounds and constant: never still (gyro mean too large), no mag coverage, no
        // accel faces: nothing fitted, so no all-identity profile.
        (
            log("edge.csv", &|i| {
                format!("{},1e3,1e3,1e3,1e4,1e4,1e4,1e5,1e5,1e5,1,0,0,0,0\n", i as f64 * 0.01)
            }),
            "edge.csv: nothing could be fitted",
        ),
    ];
    for (p, expect) in cases {
        let out = dir.join("p.json");
        let o = Command::new(env!("CARGO_BIN_EXE_archytas"))
            .args(["calibrate", p.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", p.display());
        assert!(err.contains(expect), "{err}");
        assert!(!out.exists(), "{}: a profile was written", p.display());
    }
}
