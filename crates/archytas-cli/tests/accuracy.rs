//! End-to-end accuracy of the registered filters against the optical ground truth of the bundled
//! BROAD excerpts (official metric). The bounds sit above the measured figures (see the
//! comments) with a margin for platform rounding; a regression in a filter fails here.

use archytas_cli::{filters, fixtures_dir, log, metrics, run};

fn fixture_logs() -> Vec<(log::Log, archytas_math::Frame)> {
    let files = log::expand_inputs(&[fixtures_dir()]).unwrap();
    assert_eq!(files.len(), 2, "the two bundled excerpts");
    files
        .iter()
        .map(|p| {
            let l = log::read_log(p).unwrap();
            let f = l.frame_or(None).unwrap();
            (l, f)
        })
        .collect()
}

/// (total°, inclination°) of `name` on each fixture, 9D or 6D.
fn scores(name: &str, no_mag: bool) -> Vec<(String, f64, f64)> {
    let spec = filters::find(name).unwrap();
    fixture_logs()
        .iter()
        .map(|(l, f)| {
            let r = run::run_filter(spec, l, *f, no_mag);
            let m = metrics::evaluate(l, &r.estimates);
            assert!(m.scored_rows > 11_000);
            (l.name.clone(), m.total_deg, m.inclination_deg)
        })
        .collect()
}

#[test]
fn quat_is_accurate_in_9d_and_6d() {
    // Measured: 9D total 0.97° / 1.38°, inclination 0.35° / 0.82°; 6D inclination the same.
    for (log, total, incl) in scores("quat", false) {
        assert!(total < 2.0, "{log}: 9D total {total}°");
        assert!(incl < 1.1, "{log}: 9D inclination {incl}°");
    }
    for (log, _, incl) in scores("quat", true) {
        assert!(incl < 1.1, "{log}: 6D inclination {incl}°");
    }
}

#[test]
fn dcm_is_accurate_in_9d_and_6d() {
    // Measured: 9D total 2.21° / 1.77°, inclination 0.58° / 0.88°; 6D inclination 0.59° / 0.89°.
    for (log, total, incl) in scores("dcm", false) {
        assert!(total < 3.0, "{log}: 9D total {total}°");
        assert!(incl < 1.2, "{log}: 9D inclination {incl}°");
    }
    for (log, _, incl) in scores("dcm", true) {
        assert!(incl < 1.2, "{log}: 6D inclination {incl}°");
    }
}

#[test]
fn seed_dcm_baseline_and_gyro_only_are_worse_than_the_filters() {
    // The seed's DCM is reported as it is (measured 1.85° on the undisturbed excerpt, 39.6° near
    // the magnet, which it cannot reject); the gyro-only baseline drifts (11.5° / 9.2°).
    let seed = scores("dcm-seed", false);
    assert!(seed[0].1 < 3.0, "{seed:?}");
    assert!(seed[1].1 > 10.0, "the seed has no magnetic rejection: {seed:?}");
    let gyro = scores("gyro", false);
    let quat = scores("quat", false);
    for (g, q) in gyro.iter().zip(&quat) {
        assert!(g.1 > 3.0 * q.1, "gyro-only {g:?} vs quat {q:?}");
    }
}
