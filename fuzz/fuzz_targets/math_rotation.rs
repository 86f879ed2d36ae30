//! Arbitrary floats through the math core's conversions: quaternion ↔ matrix ↔ Euler angles and
//! the exponential map must never panic, and whatever is accepted as a unit quaternion must stay
//! unit and round-trip through the rotation matrix.
#![no_main]

use archytas_math::{EulerAngles, Quaternion, UnitQuaternion, Vector3};
use libfuzzer_sys::fuzz_target;

fn f64s(data: &[u8]) -> impl Iterator<Item = f64> + '_ {
    data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
}

fuzz_target!(|data: &[u8]| {
    let v: Vec<f64> = f64s(data).take(7).collect();
    if v.len() < 7 {
        return;
    }
    let q = Quaternion::new(v[0], v[1], v[2], v[3]);
    if let Some(uq) = UnitQuaternion::try_new(q) {
        assert!((uq.quaternion().norm() - 1.0).abs() < 1e-9);
        let r = uq.to_rotation_matrix();
        if let Some(back) = UnitQuaternion::from_rotation_matrix(&r) {
            assert!(back.angle_to(&uq) < 1e-6, "matrix round trip");
        }
        let e = EulerAngles::from_quaternion(&uq);
        assert!(e.is_finite());
        let _ = e.euler_rates_from_body_rates(Vector3::new(v[4], v[5], v[6]));
    }
    let step = UnitQuaternion::<f64>::identity().integrate(Vector3::new(v[4], v[5], v[6]), 0.01);
    if step.quaternion().is_finite() {
        assert!((step.quaternion().norm() - 1.0).abs() < 1e-6);
    }
});
