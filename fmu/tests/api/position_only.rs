//! Position-only fixes (`gps_vel_valid` false) on the bench scene: the filter fuses their
//! positions alone, never the velocity inputs; the in-motion alignment takes its track from the
//! displacement between two fixes.

#![allow(missing_docs)]

use super::scene;

use gpsins::attitude::Euler;
use gpsins::navigator::{Aiding, Alignment, Mode, Navigator, PvtFix, Solution, Status, Velocity};
use nalgebra::Vector3;
use scene::{config, imu, truth, DT, STEPS_PER_EPOCH};

/// The true antenna fix at epoch `k` (1 Hz), position only, its velocity inputs `v`.
fn position_only(k: usize, v: Vector3<f64>) -> PvtFix {
    PvtFix { velocity: Velocity::Absent, ..PvtFix::new(truth(k as f64).pos, v, [0.0; 3]) }
}

/// Fly `seconds` with `fix(k)` at each 1 Hz epoch from `first`; the solution at the end.
fn fly(mut nav: Navigator, seconds: usize, first: usize, fix: impl Fn(usize) -> PvtFix) -> Solution {
    for k in 0..seconds * STEPS_PER_EPOCH {
        let at_epoch = k % STEPS_PER_EPOCH == 0 && k / STEPS_PER_EPOCH >= first;
        let pvt = at_epoch.then(|| fix(k / STEPS_PER_EPOCH));
        nav.step(&imu(), &Aiding { pvt, ..Default::default() });
    }
    nav.solution()
}

/// The velocity inputs of a position-only fix are not looked at: fixes whose inputs say the
/// truth, nonsense or NaN give the same solution to the bit, 3 scalars fused per fix, and the
/// solution follows the truth (a filter that fused the velocity would go wrong with nonsense
/// and NaN with NaN).
#[test]
fn a_position_only_fix_fuses_its_position_and_ignores_the_velocity_inputs() {
    for mode in [Mode::Uncoupled, Mode::Loose] {
        let run =
            |v: Vector3<f64>| fly(Navigator::new(config(mode)).unwrap(), 60, 0, |k| position_only(k, v));
        let honest =
            fly(Navigator::new(config(mode)).unwrap(), 60, 0, |k| position_only(k, truth(k as f64).v_ned));
        let nonsense = run(Vector3::new(-300.0, 20.0, 9.0));
        let nan = run(Vector3::repeat(f64::NAN));
        assert_eq!(honest, nonsense, "{mode:?}");
        assert_eq!(honest, nan, "{mode:?}");
        assert_eq!((honest.meas_accepted, honest.meas_rejected), (3 * 60, 0), "{mode:?}");
        let t = truth(60.0);
        assert!((honest.v_ned - t.v_ned).norm() < 0.1, "{mode:?}: {}", honest.v_ned - t.v_ned);
        assert_eq!(honest.status, Status::Aided);
    }
}

/// A fix that says it measured its velocity is refused whole (6 scalars) when that velocity
/// is NaN, as before.
#[test]
fn a_measured_nan_velocity_still_refuses_the_fix() {
    let s = fly(Navigator::new(config(Mode::Loose)).unwrap(), 10, 0, |k| {
        PvtFix::new(truth(k as f64).pos, Vector3::repeat(f64::NAN), [0.0; 3])
    });
    assert_eq!((s.meas_accepted, s.meas_rejected), (0, 6 * 10));
}

/// In-motion alignment on position-only fixes: the first fix has no velocity, so the hand-over
/// is at the second (one epoch later than with a measured velocity), with the heading of the
/// displacement and its velocity (exact on this straight, level flight), whatever the ignored
/// velocity inputs say (NaN, or the true velocity, which must not be taken either).
#[test]
fn in_motion_alignment_takes_its_track_from_two_position_only_fixes() {
    for inputs in [Vector3::repeat(f64::NAN), truth(0.0).v_ned] {
        let mut c = config(Mode::Loose);
        c.align = Alignment::InMotion;
        c.init.euler = Euler { roll: 0.3, pitch: -0.2, yaw: -2.0 };
        c.init.v_ned *= 0.0;
        let mut nav = Navigator::new(c).unwrap();
        let mut handed_over = None;
        for k in 0..1500 {
            let epoch = k % STEPS_PER_EPOCH == 0 && k >= 500;
            let pvt = epoch.then(|| position_only(k / STEPS_PER_EPOCH, inputs));
            let report = nav.step(&imu(), &Aiding { pvt, ..Default::default() });
            if handed_over.is_none() && report.events.iter().any(|e| e.contains("aligned in motion")) {
                handed_over = Some((k, nav.solution()));
            }
        }
        let (k, s) = handed_over.expect("aligned");
        assert_eq!(k, 600, "at the second fix ({inputs})");
        let t = truth((k + 1) as f64 * DT);
        let yaw_err = s.rpy.z - t.euler().yaw;
        assert!(yaw_err.abs() < 0.5f64.to_radians(), "{}", yaw_err.to_degrees());
        assert!((s.v_ned - t.v_ned).norm() < 0.05, "{}", s.v_ned - t.v_ned);
        assert_eq!(nav.solution().status, Status::Aided);
    }
}

/// A refused position-only fix (NaN height) is not taken as the previous position: the fix
/// after it has a finite velocity from the one before, and is fused (3 scalars).
#[test]
fn a_refused_position_only_fix_does_not_spoil_the_next_velocity() {
    let s = fly(Navigator::new(config(Mode::Loose)).unwrap(), 6, 0, |k| {
        let mut fix = position_only(k, Vector3::zeros());
        if k == 3 {
            fix.pos.alt = f64::NAN;
        }
        fix
    });
    assert_eq!((s.meas_accepted, s.meas_rejected), (3 * 5, 3));
}
