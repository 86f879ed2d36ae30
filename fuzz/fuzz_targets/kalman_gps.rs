//! The GPS smoother (f64) with arbitrary fixes (times, latitudes, longitudes, altitudes, in any order): no panic;
//! every accepted fix gives a finite estimate and σ; a refused fix changes nothing.
#![no_main]

use archytas_kalman::{GpsConfig, GpsFix, GpsSmoother};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let v: Vec<f64> = data
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    let mut s = GpsSmoother::new(GpsConfig::default()).unwrap();
    for f in v.chunks_exact(4) {
        let fix = GpsFix {
            t: f[0],
            lat_deg: f[1],
            lon_deg: f[2],
            alt_m: f[3],
        };
        let before = s;
        match s.push(fix) {
            Ok(e) => {
                let all = [e.position.x, e.position.y, e.velocity.x, e.velocity.y, e.down, e.nis];
                assert!(all.iter().all(|v| v.is_finite()), "{e:?}");
                assert!(e
                    .position_sigma
                    .iter()
                    .chain(e.velocity_sigma.iter())
                    .all(|v| v.is_finite() && *v >= 0.0));
            }
            Err(_) => assert_eq!(s, before, "a refused fix changed the smoother"),
        }
    }
});
