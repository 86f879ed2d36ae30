//! The planar position filter (f32, the default constant-acceleration model) under arbitrary time steps, fixes,
//! gates and noise settings: no panic; every accepted call leaves the state finite and the per-axis covariance
//! positive semidefinite; a refused predict or update changes nothing.
#![no_main]

use archytas_kalman::{is_positive_semidefinite, Gate, PositionFilter};
use libfuzzer_sys::fuzz_target;
use nalgebra::Vector2;

fn check(kf: &PositionFilter<f32>) {
    assert!(kf.state().iter().all(|v| v.is_finite()), "state {}", kf.state());
    assert!(
        is_positive_semidefinite(kf.axis_covariance()),
        "P not PSD: {}",
        kf.axis_covariance()
    );
}

fuzz_target!(|data: &[u8]| {
    let mut kf = PositionFilter::<f32>::default();
    for c in data.chunks_exact(9) {
        let a = f32::from_le_bytes([c[1], c[2], c[3], c[4]]);
        let b = f32::from_le_bytes([c[5], c[6], c[7], c[8]]);
        let before = kf;
        let ok = match c[0] % 5 {
            0 => kf.predict_dt(a).is_ok(),
            1 => kf.update(Vector2::new(a, b), None).is_ok(),
            2 => kf.update(Vector2::new(a, b), Gate::new(9.21)).is_ok(),
            3 => kf.set_measurement_noise(a).is_ok(),
            _ => {
                // `step` keeps a valid prediction when its update fails: only the invariants are checked.
                let _ = kf.step(Vector2::new(a, b));
                check(&kf);
                continue;
            }
        };
        if ok {
            check(&kf);
        } else {
            assert_eq!(kf, before, "a refused call changed the filter");
        }
    }
});
