//! `archytas simulate`: reproducible logs that the other subcommands read, and bad scenarios
//! refused with the file and field, exit 2 and no output.

use std::path::{Path, PathBuf};
use std::process::Command;

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_archytas"))
}

fn scenarios() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../archytas-sim/scenarios"))
}

fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("archytas-sim-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn simulate(scenario: &Path, out: &Path, seed: Option<u64>) -> std::process::Output {
    let mut c = exe();
    c.arg("simulate").arg(scenario).arg("--out").arg(out);
    if let Some(s) = seed {
        c.arg("--seed").arg(s.to_string());
    }
    c.output().unwrap()
}

#[test]
fn same_seed_same_bytes_and_eval_reads_it() {
    let d = tmpdir("seed");
    let sc = scenarios().join("loop_and_roll.toml");
    let (a, b, c) = (d.join("a.csv.gz"), d.join("b.csv.gz"), d.join("c.csv.gz"));
    for (p, s) in [(&a, 7), (&b, 7), (&c, 8)] {
        let o = simulate(&sc, p, Some(s));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let read = |p: &Path| std::fs::read(p).unwrap();
    assert_eq!(read(&a), read(&b));
    assert_eq!(read(&d.join("a.aux.gz")), read(&d.join("b.aux.gz")));
    assert_ne!(read(&a), read(&c));
    // The sidecar names the frame, rate, source and seed.
    let side: serde_json::Value = serde_json::from_slice(&read(&d.join("a.json"))).unwrap();
    assert_eq!(side["reference_frame"], "ned");
    assert_eq!(side["source"], "archytas-sim");
    assert_eq!(side["seed"], 7);
    assert_eq!(side["sample_period_s"], 0.01);
    let log = archytas_cli::log::read_log(&a).unwrap();
    assert_eq!(log.meta.frame, Some(archytas_math::Frame::Ned));
    assert_eq!(log.meta.sample_period, Some(0.01));
    // 15 + 2πR/V + 10 + 4 + 15 s at 100 Hz.
    let want = ((44.0 + std::f64::consts::TAU * 60.0 / 25.0) * 100.0) as usize;
    assert_eq!(log.rows.len(), want);
    // eval runs every filter on it; the gyro baseline on Table 1 errors stays within 1°.
    let o = exe().arg("eval").arg(&a).arg("--filter").arg("gyro").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let line = text.lines().find(|l| l.starts_with("a ")).unwrap();
    let total: f64 = line.split_whitespace().nth(3).unwrap().parse().unwrap();
    assert!(total < 1.0, "{line}");
    // And calibrate reads it too.
    let o = exe().arg("calibrate").arg(&a).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&d);
}

const GOOD: &str = r#"
name = "t"
mode = "flight"
rate_hz = 100
[vehicle]
mass_kg = 1.5
inertia_kgm2 = [0.08, 0.12, 0.18, 0.0, 0.004, 0.0]
[sensors]
preset = "table1"
[[segment]]
kind = "turn"
duration = 5
bank_deg = 30
"#;

#[test]
fn bad_scenarios_name_file_and_field_exit_2_and_write_nothing() {
    let d = tmpdir("bad");
    let cases: &[(&str, &str, &str)] = &[
        ("unknown_key", "rate_hz = 100\nspeed = 3", "unknown field `speed`"),
        ("negative_mass", "mass_kg = 1.5|mass_kg = -1", "vehicle.mass_kg"),
        ("not_pd", "0.004, 0.0]|0.5, 0.0]", "vehicle.inertia_kgm2"),
        ("rate_zero", "rate_hz = 100|rate_hz = 0", "rate_hz"),
        (
            "kinematic_turn",
            "mode = \"flight\"|mode = \"kinematic\"",
            "segment[0].kind",
        ),
        ("too_steep", "bank_deg = 30|bank_deg = 85", "segment[0].bank_deg"),
        ("unknown_preset", "\"table1\"|\"table2\"", "sensors.preset"),
        (
            "bad_override",
            "preset = \"table1\"|preset = \"table1\"\ngyro = { noise = 1.0 }",
            "sensors.gyro",
        ),
        (
            "negative_noise",
            "preset = \"table1\"|preset = \"table1\"\ngyro = { noise_density = -1.0 }",
            "sensors.gyro.noise_density",
        ),
        (
            "segment_key",
            "bank_deg = 30|bank_deg = 30\nradius_m = 3",
            "unknown field `radius_m`",
        ),
    ];
    // A loop too tight for the load limit (1 + V²/(gR) > 8 g).
    let tight = GOOD.replace(
        "kind = \"turn\"\nduration = 5\nbank_deg = 30",
        "kind = \"loop\"\nradius_m = 5",
    );
    let mut texts: Vec<(String, String, &str)> = cases
        .iter()
        .map(|(name, edit, want)| {
            let text = if let Some((from, to)) = edit.split_once('|') {
                assert!(GOOD.contains(from), "{name}");
                GOOD.replacen(from, to, 1)
            } else {
                let (from, to) = (edit.lines().next().unwrap(), edit);
                GOOD.replacen(from, to, 1)
            };
            (name.to_string(), text, *want)
        })
        .collect();
    texts.push(("tight_loop".into(), tight, "segment[0].kind"));
    for (name, text, want) in &texts {
        let sc = d.join(format!("{name}.toml"));
        std::fs::write(&sc, text).unwrap();
        let out = d.join(format!("{name}.csv.gz"));
        let o = simulate(&sc, &out, None);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(&format!("{name}.toml")) && err.contains(want),
            "{name}: {err}"
        );
    }
    // Nothing but the scenarios in the directory: no log, sidecar, aux or temporary file.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".toml"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    // The good one works.
    let sc = d.join("good.toml");
    std::fs::write(&sc, GOOD).unwrap();
    assert!(simulate(&sc, &d.join("good.csv"), None).status.success());
    // JSON errors carry line:column.
    let sc = d.join("bad.json");
    std::fs::write(&sc, "{\n  \"name\": 3\n}").unwrap();
    let o = simulate(&sc, &d.join("j.csv"), None);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("bad.json:2:"), "{err}");
    // Never overwrites the scenario.
    let o = simulate(&d.join("good.toml"), &d.join("good.toml.csv"), None);
    assert!(o.status.success());
    let _ = std::fs::remove_dir_all(&d);
}
