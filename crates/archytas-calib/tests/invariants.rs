//! Property tests and fixed-size guarantees of the firmware-side accumulators.

use archytas_calib::{
    DownAxis, MagAccumulator, MinMax, SixFace, StartupOffsets, StillnessConfig, StillnessDetector, WindowStats,
};
use archytas_math::strategies::{adversarial_vector, vector_in};
use archytas_math::Vector3;
use proptest::prelude::*;

proptest! {
    /// The seed's normalisation (6.3) exactly, two-sided: for the raw reading p with limits min, max
    /// taken over the set (computed here), c = s·((p − min)/(max − min) − ½) per axis, so every sample
    /// lands in [−½, ½] and the extremes on ±½ (a normaliser returning 0, or a wrong scale, fails).
    #[test]
    fn min_max_normalises_exactly_per_equation_6_3(
        pts in prop::collection::vec(vector_in::<f64>(1000.0), 2..50),
        signs in prop::array::uniform3(prop::bool::ANY),
    ) {
        let mut mm = MinMax::new();
        for p in &pts {
            mm.push(*p);
        }
        let s = signs.map(|b| if b { 1i8 } else { -1 });
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in &pts {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        if mm.calibration().is_ok() {
            for p in &pts {
                let m = archytas_calib::SensorSign::apply(s, *p);
                let c = mm.normalise(m, s).unwrap();
                for i in 0..3 {
                    let expected = s[i] as f64 * ((p[i] - lo[i]) / (hi[i] - lo[i]) - 0.5);
                    prop_assert!((c[i] - expected).abs() <= 1e-12, "axis {}: {} vs {}", i, c[i], expected);
                    prop_assert!(c[i].abs() <= 0.5 + 1e-12);
                    if p[i] == lo[i] || p[i] == hi[i] {
                        prop_assert!((c[i].abs() - 0.5).abs() <= 1e-12, "extreme at {}", c[i]);
                    }
                }
            }
        }
    }

    /// Adversarial samples never make any accumulator panic or report non-finite results.
    #[test]
    fn accumulators_survive_adversarial_input(
        pts in prop::collection::vec((adversarial_vector::<f32>(), adversarial_vector::<f32>()), 0..60),
    ) {
        let mut so = StartupOffsets::new();
        let mut mm = MinMax::new();
        let mut sf = SixFace::new();
        let mut det = StillnessDetector::new(StillnessConfig::si(4));
        for (g, a) in &pts {
            so.push(*g, *a);
            mm.push(*a);
            sf.push(*a);
            let w: Option<WindowStats<f32>> = det.push(*g, *a);
            if let Some(w) = w {
                prop_assert!(w.still == (w.gyro_std <= 0.01 && w.accel_std <= 0.1));
            }
        }
        if let Ok(o) = so.offsets(9.81, [1, 1, 1], DownAxis::Auto) {
            prop_assert!(o.gyro.is_finite() && o.accel.is_finite());
        }
        if let Ok(c) = mm.calibration() {
            prop_assert!(c.is_finite());
        }
        if let Ok(f) = sf.fit(9.81) {
            prop_assert!(f.calibration.is_finite());
        }
    }
}

#[test]
fn firmware_accumulators_have_a_fixed_small_size() {
    // 55 f64 sums + first sample + counters: what a firmware keeps for the ellipsoid fit.
    assert!(
        core::mem::size_of::<MagAccumulator>() <= 512,
        "{}",
        core::mem::size_of::<MagAccumulator>()
    );
    // f32 on the MCU: 2 × 3 f32 min/max + count; 2 × 3 sums + count; window stats 4 × 3 f32 + config.
    assert!(core::mem::size_of::<MinMax<f32>>() <= 32);
    assert!(core::mem::size_of::<StartupOffsets<f32>>() <= 32);
    assert!(core::mem::size_of::<StillnessDetector<f32>>() <= 80);
    let _ = Vector3::<f32>::zeros();
}
