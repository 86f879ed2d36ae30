//! `GeodeticOrigin::from_ned` is the inverse of `to_ned`, across the antimeridian too.

use archytas_kalman::GeodeticOrigin;
use nalgebra::Vector3;
use proptest::prelude::*;

proptest! {
    #[test]
    fn from_ned_inverts_to_ned(
        lat0 in -80.0f64..80.0, lon0 in -180.0f64..180.0, alt0 in -100.0f64..5000.0,
        n in -2.0e4f64..2.0e4, e in -2.0e4f64..2.0e4, d in -1000.0f64..1000.0,
    ) {
        let o = GeodeticOrigin::new(lat0, lon0, alt0).unwrap();
        let (lat, lon, alt) = o.from_ned(Vector3::new(n, e, d)).unwrap();
        prop_assert!((-180.0..180.0).contains(&lon));
        let back = o.to_ned(lat, lon, alt).unwrap();
        prop_assert!((back - Vector3::new(n, e, d)).norm() < 1e-6, "{back:?}");
    }
}

#[test]
fn wraps_the_longitude_and_refuses_the_pole_and_non_finite_points() {
    let o = GeodeticOrigin::<f64>::new(0.0, 179.99, 0.0).unwrap();
    let (lat, lon, alt) = o.from_ned(Vector3::new(0.0, 5000.0, -10.0)).unwrap();
    assert!(lat.abs() < 1e-12 && lon < -179.9 && (alt - 10.0).abs() < 1e-12, "{lon}");
    let back = o.to_ned(lat, lon, alt).unwrap();
    assert!((back - Vector3::new(0.0, 5000.0, -10.0)).norm() < 1e-6);
    let polar = GeodeticOrigin::new(89.9, 0.0, 0.0).unwrap();
    assert!(polar.from_ned(Vector3::new(50_000.0, 0.0, 0.0)).is_none());
    assert!(o.from_ned(Vector3::new(f64::NAN, 0.0, 0.0)).is_none());
}
