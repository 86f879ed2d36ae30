//! The seed's scalar Kalman filter (f32) with arbitrary settings and samples: no panic; accepted settings have a
//! finite steady-state gain; every accepted sample leaves x finite and 0 ≤ p, k ≤ 1; a refused one changes nothing.
#![no_main]

use archytas_kalman::ScalarKalman;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let v: Vec<f32> = data
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let [q, r, x0, p0, samples @ ..] = v.as_slice() else {
        return;
    };
    let Some(mut k) = ScalarKalman::new(*q, *r, *x0, *p0) else {
        return;
    };
    let g = k.steady_state_gain();
    assert!(g.is_finite() && (0.0..=1.0).contains(&g), "gain {g} for q {q} r {r}");
    for z in samples {
        let before = k;
        match k.update(*z) {
            Some(x) => {
                assert!(x.is_finite() && x == k.x);
                assert!(k.p.is_finite() && k.p >= 0.0, "p {}", k.p);
                assert!((0.0..=1.0).contains(&k.k), "k {}", k.k);
            }
            None => assert_eq!(k, before),
        }
    }
});
