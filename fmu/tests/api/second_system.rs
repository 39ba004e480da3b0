//! A second GNSS system in tight coupling: Galileo satellites whose ranges carry the receiver's
//! Galileo-minus-GPS time offset (the inter-system bias). The filter estimates it from the first
//! fix on and navigates as with GPS alone; told that every satellite is GPS, the same ranges pull
//! the solution off.

#![allow(missing_docs)]

use super::scene;

use gpsins::gnss::{RawEpoch, SYSTEM_GALILEO};
use gpsins::navigator::{Aiding, Mode, NavConfig, Navigator, Solution};
use nalgebra::Vector3;
use scene::STEPS_PER_EPOCH;

/// The receiver's inter-system bias of the scene (m).
const ISB: f64 = 15.0;
/// Channels whose satellites are Galileo.
const GALILEO: [usize; 4] = [1, 3, 5, 7];

/// The scene's epoch at `t` with 8 satellites, those of `GALILEO` on Galileo (or, with
/// `declared` false, the same ranges declared GPS).
fn epoch(t: f64, declared: bool) -> RawEpoch {
    let mut e = scene::epoch(t, 8);
    for k in GALILEO {
        let s = e.channels[k].as_mut().expect("8 satellites");
        s.pr += ISB;
        if declared {
            s.system = SYSTEM_GALILEO;
        }
    }
    e
}

/// NED position error (m) of `s` against the truth at `t`.
fn pos_error(s: &Solution, t: f64) -> Vector3<f64> {
    scene::ned_error(s.lat, s.lon, s.alt, t)
}

/// The solution after each second of `seconds` of tight coupling on `raw(t)`.
fn fly(c: NavConfig, seconds: usize, raw: impl Fn(f64) -> RawEpoch) -> Vec<Solution> {
    let mut nav = Navigator::new(c).expect("valid configuration");
    let (imu, none) = (scene::imu(), Aiding::default());
    (0..seconds)
        .map(|k| {
            nav.step(&imu, &Aiding { raw: Some(raw(k as f64)), ..Default::default() });
            for _ in 1..STEPS_PER_EPOCH {
                nav.step(&imu, &none);
            }
            nav.solution()
        })
        .collect()
}

#[test]
fn galileo_ranges_give_the_inter_system_bias_and_the_gps_accuracy() {
    let c = scene::config(Mode::Tight);
    let mixed = fly(c, 120, |t| epoch(t, true));
    let gps = fly(c, 120, |t| scene::epoch(t, 8));
    let last = mixed.last().unwrap();
    assert!((last.isb - ISB).abs() < 0.2, "isb {}", last.isb);
    let (e_mixed, e_gps) = (pos_error(last, 120.0).norm(), pos_error(gps.last().unwrap(), 120.0).norm());
    assert!(e_mixed < 0.5 && e_mixed < 2.0 * e_gps + 0.1, "mixed {e_mixed} m, GPS {e_gps} m");
    assert_eq!(last.meas_rejected, 0, "no Galileo range refused");
    assert_eq!(gps.last().unwrap().isb, 0.0, "with GPS alone the offset is never observed");
    // Declared GPS, the same ranges disagree by the offset: the solution is pulled off or the
    // gate refuses ranges.
    let blind = fly(c, 120, |t| epoch(t, false));
    let b = blind.last().unwrap();
    assert!(pos_error(b, 120.0).norm() > 2.0 * e_mixed + 0.5 || b.meas_rejected > 0, "{b:?}");
}

#[test]
fn the_first_fix_sets_the_inter_system_bias_whatever_its_prior() {
    // An overconfident prior (1 cm around 0) is replaced by the least-squares fix's value.
    let mut c = scene::config(Mode::Tight);
    c.sensors.isb_sd = 0.01;
    let first = fly(c, 2, |t| epoch(t, true));
    assert!((first[0].isb - ISB).abs() < 2.0, "after the first epoch: {}", first[0].isb);
    assert!(first[1].meas_rejected == 0, "the second epoch agrees with it");
}
