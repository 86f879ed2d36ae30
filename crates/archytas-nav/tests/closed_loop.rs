//! Closed loop: a point-mass aircraft with a bank-angle autopilot flies start → three waypoints →
//! destination in a steady crosswind, steered by the navigator; it must arrive within the
//! acceptance radius and hold its legs tightly once established.

use archytas_nav::geo::destination;
use archytas_nav::{InsParams, NavFilter, Navigator, Params, Waypoint, EARTH_RADIUS};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const G: f64 = archytas_math::STANDARD_GRAVITY;

struct Aircraft {
    pos: Waypoint<f64>,
    heading: f64,
    bank: f64,
}

struct Flight {
    arrived_at: Option<(f64, f64)>, // (time s, distance to the destination m)
    /// True cross-track RMS once established on each leg (from 30 s after a switch, outside an
    /// outage), m.
    established_rms: f64,
    worst_established: f64,
}

/// With `noisy = Some(seed)`, fixes carry 2.5 m (position) and 0.2 m/s (velocity) of noise and the
/// navigator is fed at 50 Hz by the [`NavFilter`] (AHRS acceleration σ 0.3 m/s²); otherwise by
/// exact fixes at 5 Hz, dead-reckoned between them from the last fix's velocity.
fn fly(wind_ne: (f64, f64), airspeed: f64, outage: Option<(f64, f64)>, noisy: Option<u64>) -> Flight {
    let mut rng = StdRng::seed_from_u64(noisy.unwrap_or(0));
    let (gps, vel_n, acc_n) = (
        Normal::new(0.0, 2.5).unwrap(),
        Normal::new(0.0, 0.2).unwrap(),
        Normal::new(0.0, 0.3).unwrap(),
    );
    let mut ins = NavFilter::new(InsParams::default());
    let mut prev_vel: Option<(f64, f64)> = None;
    let start = Waypoint::new(46.5, 7.5, 1000.0);
    let w1 = destination(&start, 20f64.to_radians(), 1500.0);
    let w2 = destination(&w1, 110f64.to_radians(), 1200.0);
    let w3 = destination(&w2, 200f64.to_radians(), 1800.0);
    let dest = destination(&w3, 300f64.to_radians(), 900.0);
    let route = [start, w1, w2, w3, dest];
    let params = Params::default();
    let mut nav = Navigator::new(&route, params).unwrap();
    let mut ac = Aircraft {
        pos: start,
        heading: 20f64.to_radians(),
        bank: 0.0,
    };
    let dt = 0.02;
    let (mut sum2, mut n, mut worst) = (0.0, 0usize, 0.0f64);
    let mut last_switch = 0.0;
    let (mut fix, mut fix_time) = ((ac.pos, (0.0, 0.0)), 0.0);
    for k in 0..(30 * 60 * 50) {
        let t = k as f64 * dt;
        let vel = (
            airspeed * ac.heading.cos() + wind_ne.0,
            airspeed * ac.heading.sin() + wind_ne.1,
        );
        // GPS at 5 Hz; between fixes, and through an outage, the navigator dead-reckons from the
        // last fix with its velocity.
        let in_outage = outage.is_some_and(|(a, b)| t >= a && t < b);
        if k % 10 == 0 && !in_outage {
            (fix, fix_time) = ((ac.pos, vel), t);
        }
        let (p, v) = fix;
        let run = (v.0 * v.0 + v.1 * v.1).sqrt() * (t - fix_time);
        let mut est = (destination(&p, v.1.atan2(v.0), run), v);
        if noisy.is_some() {
            // The AHRS's earth-frame acceleration (here the true one plus noise), then a fix.
            ins.predict(dt).unwrap();
            if let Some(pv) = prev_vel {
                let a: (f64, f64) = ((vel.0 - pv.0) / dt, (vel.1 - pv.1) / dt);
                ins.update_acceleration((a.0 + acc_n.sample(&mut rng), a.1 + acc_n.sample(&mut rng)))
                    .unwrap();
            }
            if k % 10 == 0 && !in_outage {
                let p = ac.pos;
                let lat = p.lat_deg.to_radians();
                let (dn, de) = (gps.sample(&mut rng), gps.sample(&mut rng));
                let noisy_fix = Waypoint::new(
                    p.lat_deg + (dn / EARTH_RADIUS).to_degrees(),
                    p.lon_deg + (de / (EARTH_RADIUS * lat.cos())).to_degrees(),
                    p.alt_m,
                );
                let vm = (vel.0 + vel_n.sample(&mut rng), vel.1 + vel_n.sample(&mut rng));
                ins.update_fix(&noisy_fix, 2.5, Some(vm)).unwrap();
            }
            est = (ins.position().unwrap(), ins.velocity().unwrap());
        }
        prev_vel = Some(vel);
        let g = nav.update(&est.0, est.1).unwrap();
        if g.reached > 0 {
            last_switch = t;
        }
        if g.arrived {
            let d = archytas_nav::geo::distance(&ac.pos, &dest);
            return Flight {
                arrived_at: Some((t, d)),
                established_rms: (sum2 / n.max(1) as f64).sqrt(),
                worst_established: worst,
            };
        }
        if t - last_switch > 30.0 && !in_outage {
            // The true aircraft's cross-track error from the active leg (not the estimate's).
            let xt = archytas_nav::geo::track_position(&route[g.target - 1], &route[g.target], &ac.pos).cross_track;
            sum2 += xt * xt;
            n += 1;
            worst = worst.max(xt.abs());
        }
        // Autopilot: bank follows the command with a 0.5 s lag; coordinated turn.
        ac.bank += (g.bank - ac.bank) * (dt / 0.5);
        ac.heading += G * ac.bank.tan() / airspeed * dt;
        let (dn, de) = (vel.0 * dt, vel.1 * dt);
        let lat = ac.pos.lat_deg.to_radians();
        ac.pos.lat_deg += (dn / EARTH_RADIUS).to_degrees();
        ac.pos.lon_deg += (de / (EARTH_RADIUS * lat.cos())).to_degrees();
    }
    Flight {
        arrived_at: None,
        established_rms: f64::NAN,
        worst_established: f64::NAN,
    }
}

#[test]
fn flies_the_route_in_a_crosswind_and_arrives() {
    // 20 m/s airspeed, 6 m/s wind from the west (blowing east: 30 % of the airspeed).
    let f = fly((0.0, 6.0), 20.0, None, None);
    let (t, d) = f.arrived_at.expect("did not arrive within 30 min");
    println!(
        "arrived after {t:.1} s, {d:.1} m from the destination; established cross-track RMS {:.2} m, worst {:.2} m",
        f.established_rms, f.worst_established
    );
    assert!(d <= Params::<f64>::default().acceptance_radius + 1.0, "{d}");
    assert!(f.established_rms < 1.0, "{}", f.established_rms);
    assert!(f.worst_established < 5.0, "{}", f.worst_established);
}

#[test]
fn a_gps_outage_in_a_leg_costs_tracking_but_not_the_arrival() {
    // 20 s without fixes in the second leg, dead-reckoned from the last fix's velocity.
    let f = fly((3.0, 4.0), 20.0, Some((110.0, 130.0)), None);
    let (t, d) = f.arrived_at.expect("did not arrive");
    println!(
        "outage flight: arrived after {t:.1} s, {d:.1} m off; established RMS {:.2} m",
        f.established_rms
    );
    assert!(d <= 31.0, "{d}");
}

#[test]
fn noisy_gps_through_the_nav_filter_with_an_outage_in_a_turn() {
    // Fixes of σ 2.5 m through the loosely coupled filter, and 25 s without fixes starting in
    // the turn at the first waypoint (≈ 75 s), over 5 seeds.
    for seed in 1..=5 {
        let f = fly((3.0, -4.0), 20.0, Some((70.0, 95.0)), Some(seed));
        let (t, d) = f.arrived_at.expect("did not arrive");
        println!(
            "seed {seed}: arrived after {t:.1} s, {d:.1} m off; established true cross-track RMS {:.2} m, worst {:.1} m",
            f.established_rms, f.worst_established
        );
        assert!(d <= 31.0 + 5.0, "{d}");
        assert!(f.established_rms < 3.0, "{}", f.established_rms);
    }
}
