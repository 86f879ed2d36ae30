//! The loosely coupled position/velocity filter: start at the first fix, smoothing of noisy
//! fixes, and dead reckoning through an outage with the AHRS acceleration.

use archytas_nav::geo::{destination, distance};
use archytas_nav::{InsParams, NavFilter, Waypoint, EARTH_RADIUS};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

fn moved(p: &Waypoint<f64>, dn: f64, de: f64) -> Waypoint<f64> {
    let lat = p.lat_deg.to_radians();
    Waypoint::new(
        p.lat_deg + (dn / EARTH_RADIUS).to_degrees(),
        p.lon_deg + (de / (EARTH_RADIUS * lat.cos())).to_degrees(),
        p.alt_m,
    )
}

#[test]
fn starts_at_the_first_fix_and_refuses_bad_input() {
    let mut f = NavFilter::<f64>::new(InsParams::default());
    assert!(f.position().is_none());
    f.predict(0.02).unwrap(); // nothing to propagate yet
    let p = Waypoint::new(52.5, 13.4, 40.0);
    f.update_fix(&p, 3.0, None).unwrap();
    let est = f.position().unwrap();
    assert!(distance(&est, &p) < 1e-6);
    assert!((f.position_sigma().unwrap() - 3.0).abs() < 1e-9);
    assert!(f.update_fix(&Waypoint::new(f64::NAN, 0.0, 0.0), 3.0, None).is_err());
    assert!(f.update_fix(&p, 0.0, None).is_err());
    assert!(f.predict(-1.0).is_err());
    assert!(distance(&f.position().unwrap(), &p) < 1e-6);
}

/// Flies a curved path (a 1.5 °/s turn at 20 m/s) with fixes at 5 Hz of σ 3 m (and velocity),
/// the AHRS acceleration at 50 Hz with σ 0.3 m/s², and an outage from 60 s to 80 s. Returns
/// (RMS position error with fixes, worst error at the end of the outage), m.
fn fly(with_accel: bool, seed: u64) -> (f64, f64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let (gps, acc) = (Normal::new(0.0, 3.0).unwrap(), Normal::new(0.0, 0.3).unwrap());
    let vel_noise = Normal::new(0.0, 0.2).unwrap();
    let mut f = NavFilter::new(InsParams::default());
    let mut truth = Waypoint::new(46.0, 7.0, 500.0);
    let (v, rate, dt) = (20.0f64, 1.5f64.to_radians(), 0.02);
    let mut heading = 0.0f64;
    let (mut sum2, mut n, mut end_of_outage) = (0.0, 0, 0.0);
    for k in 0..(120 * 50) {
        let t = k as f64 * dt;
        let vel = (v * heading.cos(), v * heading.sin());
        let a = (-v * rate * heading.sin(), v * rate * heading.cos());
        f.predict(dt).unwrap();
        if with_accel {
            f.update_acceleration((a.0 + acc.sample(&mut rng), a.1 + acc.sample(&mut rng)))
                .unwrap();
        }
        let outage = (60.0..80.0).contains(&t);
        if k % 10 == 0 && !outage {
            let fix = moved(&truth, gps.sample(&mut rng), gps.sample(&mut rng));
            let vm = (vel.0 + vel_noise.sample(&mut rng), vel.1 + vel_noise.sample(&mut rng));
            f.update_fix(&fix, 3.0, Some(vm)).unwrap();
        }
        if k > 0 {
            let err = distance(&f.position().unwrap(), &truth);
            if !outage && t > 10.0 {
                sum2 += err * err;
                n += 1;
            }
            if (t - 79.98).abs() < 1e-9 {
                end_of_outage = err;
            }
        }
        truth = destination(&truth, heading, v * dt);
        heading += rate * dt;
    }
    ((sum2 / n as f64).sqrt(), end_of_outage)
}

#[test]
fn smooths_fixes_and_dead_reckons_through_an_outage() {
    let (mut rms, mut dr, mut dr_without) = (0.0f64, 0.0f64, 0.0f64);
    for seed in 0..5 {
        let (r, d) = fly(true, seed);
        let (_, d0) = fly(false, seed);
        rms = rms.max(r);
        dr = dr.max(d);
        dr_without = dr_without.max(d0);
    }
    println!("worst of 5 seeds: RMS with fixes {rms:.2} m (fix σ 3 m); after a 20 s outage {dr:.1} m with the AHRS acceleration, {dr_without:.1} m without");
    // Fixes of σ 3 m (about 4.2 m of horizontal RMS) smoothed to well below it.
    assert!(rms < 2.0, "{rms}");
    // In a 1.5 °/s turn, 20 s without fixes: without acceleration the filter flies straight
    // on and misses the arc (≈ ½ a t² = ½ · 0.52 · 400 ≈ 105 m); with it, it follows the turn.
    assert!(dr < 10.0, "{dr}");
    assert!(dr_without > 50.0, "{dr_without}");
}
