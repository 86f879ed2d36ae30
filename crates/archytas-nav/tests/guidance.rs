//! The L1 law and the waypoint logic, against hand-derived values; refusals; invariants.

use approx::assert_relative_eq;
use archytas_nav::geo::{destination, track_position};
use archytas_nav::guidance::steer_to;
use archytas_nav::{NavError, Navigator, Params, Waypoint, EARTH_RADIUS};
use proptest::prelude::*;

const G: f64 = archytas_math::STANDARD_GRAVITY;

fn wp(lat: f64, lon: f64) -> Waypoint<f64> {
    Waypoint::new(lat, lon, 100.0)
}

/// Metres to degrees of latitude on the model sphere.
fn m_to_deg(m: f64) -> f64 {
    (m / EARTH_RADIUS).to_degrees()
}

#[test]
fn l1_distance_follows_damping_period_and_speed() {
    let p = Params::<f64>::default();
    // L1 = ζ T V / π = 0.75 · 20 · 20 / π = 95.49 m; below l1_min at low speed.
    assert_relative_eq!(p.l1_distance(20.0), 300.0 / core::f64::consts::PI, max_relative = 1e-12);
    assert_eq!(p.l1_distance(1.0), 10.0);
}

#[test]
fn on_the_path_and_parallel_there_is_no_command() {
    let route = [wp(0.0, 0.0), wp(0.0, 1.0)];
    let mut nav = Navigator::new(&route, Params::default()).unwrap();
    let g = nav.update(&wp(0.0, 0.2), (0.0, 20.0)).unwrap();
    assert_relative_eq!(g.cross_track, 0.0, epsilon = 1e-6);
    assert_relative_eq!(g.lateral_accel, 0.0, epsilon = 1e-9);
    assert_relative_eq!(g.course, core::f64::consts::FRAC_PI_2, epsilon = 1e-9);
    assert!(!g.arrived && g.reached == 0 && g.target == 1);
}

#[test]
fn offset_right_and_parallel_by_hand() {
    // Eastbound on the equator, e metres south (right), flying east at V: the L1 point is
    // √(L1² − e²) ahead on the path, so sin η = −e / L1 and a = −2 V² e / L1².
    let (v, e) = (20.0, 30.0);
    let params = Params::<f64>::default();
    let l1 = params.l1_distance(v);
    let route = [wp(0.0, 0.0), wp(0.0, 1.0)];
    let mut nav = Navigator::new(&route, params).unwrap();
    let g = nav.update(&wp(-m_to_deg(e), 0.3), (0.0, v)).unwrap();
    assert_relative_eq!(g.cross_track, e, max_relative = 1e-9);
    let a = -2.0 * v * v * e / (l1 * l1);
    assert_relative_eq!(g.lateral_accel, a, max_relative = 1e-6);
    assert_relative_eq!(g.bank, (a / G).atan(), max_relative = 1e-6);
    // The course is rotated left of east by asin(e / L1).
    assert_relative_eq!(g.course, core::f64::consts::FRAC_PI_2 - (e / l1).asin(), epsilon = 1e-7);
}

#[test]
fn far_from_the_path_it_heads_straight_for_it_at_full_bank() {
    // 2 km left of an eastbound path (north of it), flying east at 30 m/s: aim at the foot (due
    // south), η = +90° → a = 2 V² / L1 = 1800 / 143.2 = 12.6 m/s², beyond 1 g: bank limited to 45°.
    let route = [wp(0.0, 0.0), wp(0.0, 1.0)];
    let params = Params::<f64>::default();
    let mut nav = Navigator::new(&route, params).unwrap();
    let g = nav.update(&wp(m_to_deg(2000.0), 0.3), (0.0, 30.0)).unwrap();
    assert_relative_eq!(g.course.to_degrees(), 180.0, epsilon = 1e-6);
    assert_relative_eq!(
        g.lateral_accel,
        2.0 * 900.0 / params.l1_distance(30.0),
        max_relative = 1e-9
    );
    assert_relative_eq!(g.bank, params.max_bank, epsilon = 1e-12);
    // Flying away from the path (north) still commands the full turn, never a reversal.
    let g = nav.update(&wp(m_to_deg(2000.0), 0.3), (30.0, 0.0)).unwrap();
    assert!(g.bank.abs() == params.max_bank);
}

#[test]
fn waypoints_switch_on_the_radius_and_on_passing_the_perpendicular() {
    let a = wp(47.0, 8.0);
    let b = destination(&a, 0.0, 1000.0); // 1 km north
    let c = destination(&b, core::f64::consts::FRAC_PI_2, 1000.0); // then 1 km east
    let route = [a, b, c];
    let mut nav = Navigator::new(&route, Params::default()).unwrap();
    // 40 m short of b, on the path: not yet (radius 30 m).
    let g = nav.update(&destination(&a, 0.0, 960.0), (20.0, 0.0)).unwrap();
    assert_eq!((g.target, g.reached), (1, 0));
    // 25 m short: reached, now flying to c.
    let g = nav.update(&destination(&a, 0.0, 975.0), (20.0, 0.0)).unwrap();
    assert_eq!((g.target, g.reached), (2, 1));
    // Restart; blown 200 m west of b and past its perpendicular: reached although far from it.
    nav.restart();
    let wide = destination(&destination(&a, 0.0, 1001.0), 1.5 * core::f64::consts::PI, 200.0);
    let t = track_position(&a, &b, &wide);
    assert!(t.along_track > 1000.0 && (t.cross_track + 200.0).abs() < 0.1);
    let g = nav.update(&wide, (20.0, 0.0)).unwrap();
    assert_eq!((g.target, g.reached, g.arrived), (2, 1, false));
    // At c: arrival, which stays; the guidance keeps steering to c.
    let g = nav.update(&destination(&c, 0.0, 10.0), (0.0, 20.0)).unwrap();
    assert!(g.arrived && g.reached == 1 && g.target == 2);
    let g = nav.update(&destination(&c, 0.0, 500.0), (20.0, 0.0)).unwrap();
    assert!(g.arrived && g.reached == 0);
    assert_relative_eq!(g.course.to_degrees(), 180.0, epsilon = 0.01);
}

#[test]
fn bad_routes_settings_and_fixes_are_refused() {
    let p = Params::<f64>::default();
    assert_eq!(Navigator::new(&[wp(0.0, 0.0)], p).err(), Some(NavError::RouteTooShort));
    assert_eq!(
        Navigator::new(&[wp(0.0, 0.0), wp(91.0, 0.0)], p).err(),
        Some(NavError::InvalidWaypoint(1))
    );
    assert_eq!(
        Navigator::new(&[wp(f64::NAN, 0.0), wp(1.0, 0.0)], p).err(),
        Some(NavError::InvalidWaypoint(0))
    );
    let r = [wp(0.0, 0.0), wp(1.0, 0.0), wp(1.0, 0.0)];
    assert_eq!(Navigator::new(&r, p).err(), Some(NavError::ZeroLengthLeg(2)));
    for bad in [
        Params { l1_period: 0.0, ..p },
        Params {
            l1_damping: f64::NAN,
            ..p
        },
        Params { max_bank: 1.6, ..p },
        Params {
            acceptance_radius: -1.0,
            ..p
        },
        Params {
            min_speed: f64::INFINITY,
            ..p
        },
    ] {
        assert_eq!(Navigator::new(&r[..2], bad).err(), Some(NavError::InvalidParams));
    }
    let route = [wp(0.0, 0.0), wp(0.0, 1.0)];
    let mut nav = Navigator::new(&route, p).unwrap();
    let before = nav.update(&wp(0.0, 0.5), (0.0, 20.0)).unwrap();
    assert_eq!(
        nav.update(&wp(0.0, f64::NAN), (0.0, 20.0)).err(),
        Some(NavError::InvalidFix)
    );
    assert_eq!(
        nav.update(&wp(0.0, 0.5), (f64::INFINITY, 0.0)).err(),
        Some(NavError::InvalidFix)
    );
    assert_eq!(nav.update(&wp(0.0, 0.5), (0.0, 20.0)).unwrap(), before);
}

#[test]
fn below_the_minimum_speed_there_is_no_lateral_command() {
    let p = Params::<f64>::default();
    let c = steer_to(&p, &wp(0.0, 0.0), (0.5, 0.0), &wp(0.0, 0.01), p.l1_distance(0.5));
    assert!(c.low_speed && c.accel == 0.0 && c.bank == 0.0);
    assert_relative_eq!(c.course.to_degrees(), 90.0, epsilon = 1e-9);
}

proptest! {
    #[test]
    fn any_finite_fix_gives_a_bounded_command(
        lat in -85.0f64..85.0, lon in -180.0f64..180.0, vn in -80.0f64..80.0, ve in -80.0f64..80.0,
        dlat in -0.5f64..0.5, dlon in -0.5f64..0.5,
    ) {
        let route = [wp(10.0, 10.0), wp(10.2, 10.1), wp(10.1, 10.4)];
        let mut nav = Navigator::new(&route, Params::default()).unwrap();
        let g = nav.update(&wp((lat + dlat).clamp(-89.0, 89.0), lon + dlon), (vn, ve)).unwrap();
        prop_assert!(g.course.is_finite() && (0.0..core::f64::consts::TAU).contains(&g.course));
        prop_assert!(g.bank.abs() <= nav.params().max_bank);
        prop_assert!(g.lateral_accel.is_finite() && g.cross_track.is_finite() && g.distance_to_go >= 0.0);
    }
}
