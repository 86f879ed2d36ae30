//! Great-circle geometry against published and hand-derived values.

use approx::assert_relative_eq;
use archytas_nav::geo::{bearing, destination, distance, track_position};
use archytas_nav::{Waypoint, EARTH_RADIUS};
use proptest::prelude::*;

fn dms(d: f64, m: f64, s: f64) -> f64 {
    d + m / 60.0 + s / 3600.0
}

#[test]
fn lands_end_to_john_o_groats() {
    // The worked example of the haversine and initial-bearing formulas (R = 6371 km):
    // 50°03′59″N 005°42′53″W → 58°38′38″N 003°04′12″W: 968.9 km, initial bearing 009°07′11″.
    let a = Waypoint::<f64>::new(dms(50.0, 3.0, 59.0), -dms(5.0, 42.0, 53.0), 0.0);
    let b = Waypoint::<f64>::new(dms(58.0, 38.0, 38.0), -dms(3.0, 4.0, 12.0), 0.0);
    let d_6371 = distance(&a, &b) * 6_371_000.0 / EARTH_RADIUS;
    assert!((d_6371 - 968.9e3).abs() < 50.0, "{d_6371}");
    assert!((bearing(&a, &b).to_degrees() - dms(9.0, 7.0, 11.0)).abs() < 1.0 / 3600.0);
}

#[test]
fn equator_leg_by_hand() {
    // Eastbound along the equator from (0, 0) to (0, 10°); P = (1°N, 5°E) lies left of the
    // path by exactly R·1° and its foot is R·5° along (meridians cross the equator at right angles).
    let deg = EARTH_RADIUS * 1f64.to_radians(); // R · 1°
    let a = Waypoint::<f64>::new(0.0, 0.0, 0.0);
    let b = Waypoint::<f64>::new(0.0, 10.0, 0.0);
    let p = Waypoint::<f64>::new(1.0, 5.0, 0.0);
    let t = track_position(&a, &b, &p);
    assert_relative_eq!(t.cross_track, -deg, max_relative = 1e-12);
    assert_relative_eq!(t.along_track, 5.0 * deg, max_relative = 1e-12);
    assert_relative_eq!(t.leg_length, 10.0 * deg, max_relative = 1e-12);
    assert_relative_eq!(t.leg_bearing, core::f64::consts::FRAC_PI_2, epsilon = 1e-15);
    // South of the path is right of it; behind the start is negative along-track.
    let q = Waypoint::<f64>::new(-0.5, -2.0, 0.0);
    let t = track_position(&a, &b, &q);
    assert_relative_eq!(t.cross_track, 0.5 * deg, max_relative = 1e-12);
    assert!(t.along_track < -1.9 * deg && t.along_track > -2.1 * deg);
}

#[test]
fn bearings_of_the_four_directions() {
    let o = Waypoint::<f64>::new(10.0, 20.0, 0.0);
    let north = Waypoint::<f64>::new(10.1, 20.0, 0.0);
    let south = Waypoint::<f64>::new(9.9, 20.0, 0.0);
    let east = Waypoint::<f64>::new(10.0, 20.1, 0.0);
    assert_relative_eq!(bearing(&o, &north), 0.0, epsilon = 1e-12);
    assert_relative_eq!(bearing(&o, &south).to_degrees(), 180.0, epsilon = 1e-9);
    // Due east along a parallel the great circle starts slightly north of east.
    let be = bearing(&o, &east).to_degrees();
    assert!(be < 90.0 && be > 89.98, "{be}");
    assert_eq!(bearing(&o, &o), 0.0);
    // Across the antimeridian the short way round is taken.
    let w = Waypoint::<f64>::new(0.0, 179.9, 0.0);
    let e = Waypoint::<f64>::new(0.0, -179.9, 0.0);
    assert_relative_eq!(
        distance(&w, &e),
        0.2f64.to_radians() * EARTH_RADIUS,
        max_relative = 1e-9
    );
    assert_relative_eq!(bearing(&w, &e).to_degrees(), 90.0, epsilon = 1e-9);
}

#[test]
fn short_distances_keep_their_precision() {
    // 1 m north at 45°: the haversine form does not lose the metre to rounding.
    let a = Waypoint::<f64>::new(45.0, 7.0, 0.0);
    let b = Waypoint::<f64>::new(45.0 + (1.0 / EARTH_RADIUS).to_degrees(), 7.0, 0.0);
    assert_relative_eq!(distance(&a, &b), 1.0, max_relative = 1e-8);
}

proptest! {
    #[test]
    fn destination_inverts_distance_and_bearing(
        lat in -80.0f64..80.0, lon in -180.0f64..180.0,
        brg in 0.0f64..core::f64::consts::TAU, d in 1.0f64..2.0e6,
    ) {
        let a = Waypoint::<f64>::new(lat, lon, 0.0);
        let b = destination(&a, brg, d);
        prop_assert!((distance(&a, &b) - d).abs() < 1e-6 * d.max(1.0));
        let db = archytas_math::wrap_pi(bearing(&a, &b) - brg).abs();
        prop_assert!(db < 1e-7, "bearing off by {db}");
    }

    #[test]
    fn cross_and_along_track_rebuild_the_distance(
        lat in -70.0f64..70.0, lon in -180.0f64..180.0, brg in 0.0f64..core::f64::consts::TAU,
        leg in 100.0f64..5.0e5, s in -1.0e5f64..5.0e5, e in -2.0e4f64..2.0e4,
    ) {
        // Build p from its along/cross-track coordinates, then measure them back.
        let a = Waypoint::<f64>::new(lat, lon, 0.0);
        let b = destination(&a, brg, leg);
        let foot = destination(&a, brg, s);
        // The path's direction at the foot: toward a point 1 m further along it.
        let path_brg_at_foot = bearing(&foot, &destination(&a, brg, s + 1.0));
        let p = destination(&foot, path_brg_at_foot + core::f64::consts::FRAC_PI_2, e);
        let t = track_position(&a, &b, &p);
        prop_assert!((t.cross_track - e).abs() < 1e-3 + 1e-6 * e.abs(), "xt {} vs {e}", t.cross_track);
        prop_assert!((t.along_track - s).abs() < 1e-3 + 1e-6 * s.abs(), "at {} vs {s}", t.along_track);
    }
}
