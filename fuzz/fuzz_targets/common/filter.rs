//! Shared by the filter fuzz targets: input bytes → a sequence of (gyro, acc, mag, dt) samples,
//! each fed to the filter, after each of which the campaign's invariants
//! (`archytas_math::testing::check_invariants`: finite, `| |q| − 1 | ≤ 1e-6`,
//! `‖RᵀR − I‖ ≤ 1e-5`, finite Euler angles) must hold.
//!
//! Each sample is 1 control byte then 10 little-endian f32 (gyro 3, accel 3, mag 3, dt). The
//! control byte's low 2 bits select how the floats are used, so that the fuzzer reaches both
//! raw bit patterns (NaN, ∞, denormals, huge) and plausible readings: 0 raw; 1 raw scaled into
//! sensor ranges (tanh-like squashing: gyro ±40 rad/s, accel ±200 m/s², mag ±100 µT, dt 0..0.6 s);
//! 2 and 3 a clean still sample plus the raw floats as a small perturbation. Bit 2: no
//! magnetometer sample.
#![allow(dead_code)]

use archytas_math::testing::check_invariants;
use archytas_math::{Estimator, Vector3};

fn squash(x: f32, range: f32) -> f32 {
    if x.is_finite() {
        range * x / (1.0 + x.abs())
    } else {
        x
    }
}

/// The samples of `data`.
pub fn samples(data: &[u8]) -> impl Iterator<Item = (Vector3<f32>, Vector3<f32>, Option<Vector3<f32>>, f32)> + '_ {
    data.chunks_exact(41).map(|c| {
        let f: Vec<f32> = c[1..].chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
        let v = |i: usize| Vector3::new(f[i], f[i + 1], f[i + 2]);
        let (g, a, m, dt) = match c[0] & 3 {
            0 => (v(0), v(3), v(6), f[9]),
            1 => (
                v(0).map(|x| squash(x, 40.0)),
                v(3).map(|x| squash(x, 200.0)),
                v(6).map(|x| squash(x, 100.0)),
                0.3 + squash(f[9], 0.3),
            ),
            _ => (
                v(0).map(|x| squash(x, 0.5)),
                Vector3::new(0.0, 0.0, -9.81) + v(3).map(|x| squash(x, 2.0)),
                Vector3::new(20.0, 0.0, 44.0) + v(6).map(|x| squash(x, 5.0)),
                0.01,
            ),
        };
        (g, a, if c[0] & 4 != 0 { None } else { Some(m) }, dt)
    })
}

/// Feeds `data` to `f`, checking the invariants after every sample.
pub fn run<E: Estimator<f32>>(f: &mut E, data: &[u8]) {
    for (i, (g, a, m, dt)) in samples(data).enumerate() {
        f.update(g, a, m, dt);
        if let Err(e) = check_invariants(f) {
            panic!("sample {i} ({g:?}, {a:?}, {m:?}, {dt}): {e}");
        }
    }
}
