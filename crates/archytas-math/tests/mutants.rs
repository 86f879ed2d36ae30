//! Tests for code paths that the cargo-mutants sample (docs/mutants.md) found untested: each of
//! these fails for the mutant it names.

use archytas_math::{Quaternion, UnitQuaternion, Vector3};

/// `vector.rs`: `/` replaced by `*` in `Div<T> for Vector3<T>`.
#[test]
fn vector_divided_by_a_scalar_divides_every_component() {
    let v = Vector3::new(2.0f64, -4.0, 6.0) / 2.0;
    assert_eq!((v.x, v.y, v.z), (1.0, -2.0, 3.0));
    let w = Vector3::new(1.0f32, 3.0, -9.0) / 3.0;
    assert_eq!((w.x, w.y, w.z), (1.0 / 3.0, 1.0, -3.0));
}

/// `quaternion.rs`: `-` deleted in `UnitQuaternion::canonical` (w < 0 must flip the sign of all
/// four components, giving the same attitude with w ≥ 0).
#[test]
fn canonical_flips_a_negative_scalar_part() {
    let q = UnitQuaternion::try_new(Quaternion::new(-0.5f64, 0.5, -0.5, 0.5)).unwrap();
    let c = q.canonical().quaternion();
    assert_eq!((c.w, c.x, c.y, c.z), (0.5, -0.5, 0.5, -0.5));
    assert!(q.angle_to(&q.canonical()) < 1e-12);
    let p = UnitQuaternion::try_new(Quaternion::new(0.5f64, 0.5, -0.5, 0.5)).unwrap();
    assert_eq!(p.canonical(), p);
}
