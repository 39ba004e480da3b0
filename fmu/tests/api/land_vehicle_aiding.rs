//! The land-vehicle aiding of the navigator through its public API: the non-holonomic
//! constraint and standstill detection, on the crate's own exact scene.

use super::scene;

use gpsins::earth::{earth_rate_ned, gravity_ned};
use gpsins::ins::ImuIncrement;
use gpsins::navigator::{Aiding, Mode, Navigator};
use nalgebra::Vector3;

/// Yaw error (deg) after flying `secs` with no GNSS, from a start 1 deg off in heading.
fn yaw_error_after(secs: f64, nhc: bool) -> (f64, f64) {
    let mut c = scene::config(Mode::Loose);
    c.init.euler.yaw += 1f64.to_radians();
    c.nhc_sd = nhc.then_some(0.1);
    let mut nav = Navigator::new(c).expect("valid configuration");
    let steps = (secs / scene::DT) as usize;
    for _ in 0..steps {
        nav.step(&scene::imu(), &Aiding::default());
    }
    let s = nav.solution();
    let truth = scene::truth(steps as f64 * scene::DT).euler();
    let err = (s.rpy.z - truth.yaw).to_degrees();
    (err, s.att_sd.z.to_degrees())
}

#[test]
fn the_constraint_finds_the_heading_of_a_vehicle_going_straight() {
    // At 50 m/s a 1 deg heading error is a 0.87 m/s sideways body velocity: the constraint
    // turns it into a heading correction; without it the error stays.
    let (without, _) = yaw_error_after(20.0, false);
    let (with, sd) = yaw_error_after(20.0, true);
    assert!((without - 1.0).abs() < 0.05, "without the constraint: {without} deg");
    assert!(with.abs() < 0.1, "with the constraint: {with} deg");
    assert!(with.abs() < 3.0 * sd && sd < 0.2, "error {with} deg, 1-sigma {sd} deg");
}

/// A vehicle at rest in the scene's attitude and place: exact increments.
fn at_rest() -> ImuIncrement {
    let s = scene::truth(0.0);
    let c_nb = s.q_nb.inverse();
    let g = gravity_ned(scene::GRAVITY, &s.pos);
    let dt = scene::DT;
    ImuIncrement { dtheta: c_nb * earth_rate_ned(s.pos.lat) * dt, dvel: -(c_nb * g) * dt, dt }
}

/// Velocity error (m/s) after `secs` at rest from a 0.3 m/s north error, and the scalars fused.
fn velocity_error_at_rest(secs: f64, auto: bool) -> (f64, i32) {
    let mut c = scene::config(Mode::Loose);
    c.init.v_ned = Vector3::new(0.3, 0.0, 0.0);
    c.zupt_auto = auto;
    let mut nav = Navigator::new(c).expect("valid configuration");
    for _ in 0..(secs / scene::DT) as usize {
        nav.step(&at_rest(), &Aiding::default());
    }
    let s = nav.solution();
    (s.v_ned.norm(), s.meas_accepted)
}

#[test]
fn standstill_is_found_from_the_imu_and_fused_at_the_zupt_rate() {
    let (err, fused) = velocity_error_at_rest(3.0, true);
    assert!(err < 0.01, "velocity error {err} m/s at rest with zupt_auto");
    // Quiet after 0.5 s, then 6 scalars (zero velocity and rate) at 10 Hz for 2.5 s.
    assert!((140..=160).contains(&fused), "{fused} scalars fused");
    let (err, fused) = velocity_error_at_rest(3.0, false);
    assert!(err > 0.25 && fused == 0, "without detection: {err} m/s, {fused} fused");
}

/// The constraint is fused at the ZUPT rate (10 Hz) while moving, two scalars each time
/// (lateral and vertical body velocity): 10 s of driving are 100 updates, the first at the
/// first step.
#[test]
fn the_constraint_is_fused_at_the_zupt_rate() {
    let mut c = scene::config(Mode::Loose);
    c.nhc_sd = Some(0.1);
    let mut nav = Navigator::new(c).expect("valid configuration");
    for _ in 0..1000 {
        nav.step(&scene::imu(), &Aiding::default());
    }
    let s = nav.solution();
    assert_eq!((s.meas_accepted, s.meas_rejected), (200, 0));
}

/// A static alignment at rest hands over when its window is full (30 s: step 3000), with the
/// attitude within its reported sigma.
#[test]
fn a_static_alignment_hands_over_when_its_window_is_full() {
    let mut c = scene::config(Mode::Loose);
    c.align = gpsins::navigator::Alignment::Static;
    c.align_time = 30.0;
    c.init.euler = gpsins::attitude::Euler { roll: 0.2, pitch: -0.1, yaw: 2.0 };
    let mut nav = Navigator::new(c).expect("valid configuration");
    let mut aligned = None;
    for k in 0..3500 {
        let r = nav.step(&at_rest(), &Aiding::default());
        if r.events.iter().any(|e| e.starts_with("aligned")) {
            aligned = Some(k);
        }
    }
    assert_eq!(aligned, Some(2999), "at 30 s");
    let (s, t) = (nav.solution(), scene::truth(0.0).euler());
    // Not mechanized while aligning (the attitude was unknown): still where it started.
    let p = scene::truth(0.0).pos;
    assert!((s.lat - p.lat).abs() * 6.4e6 < 0.05 && (s.alt - p.alt).abs() < 0.05, "{} {}", s.lat, s.alt);
    assert!(s.v_ned.norm() < 0.01, "{:?}", s.v_ned);
    assert!((s.rpy.x - t.roll).abs() < 3.0 * s.att_sd.x, "{} vs {}", s.rpy.x, t.roll);
    let yaw_err = (s.rpy.z - t.yaw + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
        - std::f64::consts::PI;
    assert!(yaw_err.abs() < 3.0 * s.att_sd.z, "{yaw_err} vs {}", s.att_sd.z);
}

/// A covariance that overflows (an absurd accelerometer noise) is reported as a diverged
/// filter, every step, in the fault status.
#[test]
fn an_overflowing_covariance_is_a_fault() {
    let mut c = scene::config(Mode::Loose);
    c.sensors.accel_noise = 1e160;
    let mut nav = Navigator::new(c).expect("valid configuration");
    let mut last = Default::default();
    for _ in 0..200 {
        last = nav.step(&scene::imu(), &Aiding::default());
    }
    assert!(last.refused.iter().any(|r| r.contains("diverged")), "{:?}", last.refused);
    assert_eq!(nav.solution().status, gpsins::navigator::Status::Fault);
}

/// A ZUPT asserted while the vehicle flies east at 50 m/s: the gate refuses the east velocity
/// (the other five scalars agree), and it is counted as refused.
#[test]
fn a_zupt_while_moving_is_refused_and_counted() {
    let mut nav = Navigator::new(scene::config(Mode::Loose)).expect("valid configuration");
    let zupt = Aiding { zupt: true, ..Aiding::default() };
    for _ in 0..20 {
        nav.step(&scene::imu(), &zupt);
    }
    let s = nav.solution();
    // The east velocity (50 m/s) is refused; north, down and the three rates are fused.
    assert!(s.meas_rejected >= 1, "{} refused", s.meas_rejected);
    assert_eq!(s.meas_accepted, 5 * s.meas_rejected, "{} accepted", s.meas_accepted);
}

/// `nhc` = 2 on the scene's straight flight at 50 m/s, GNSS fixes every second (loose
/// coupling), the FMU told a mounting of `mount` while the samples are in the body axes, and
/// started in the attitude of the body that mounting gives: the "learned" events, the
/// constraint's scalars fused (2 at each 10 Hz update), and when the first was fused (s).
fn learn_frame(
    mount: gpsins::attitude::Euler,
    yaw_sd_deg: f64,
    gnss: bool,
) -> (Vec<String>, i32, Option<f64>) {
    use gpsins::attitude::{dcm_from_euler, euler_from_dcm};
    let mut c = scene::config(Mode::Loose);
    c.nhc_sd = Some(0.1);
    c.nhc_learn_frame = true;
    c.imu_mount = mount;
    c.sensors.init_yaw_sd = yaw_sd_deg.to_radians();
    let c_nb_true = dcm_from_euler(&scene::truth(0.0).euler());
    c.init.euler = euler_from_dcm(&(c_nb_true * dcm_from_euler(&mount).transpose()));
    let mut nav = Navigator::new(c).expect("valid configuration");
    let (mut events, mut first_nhc) = (Vec::new(), None);
    let mut gnss_scalars = 0;
    for k in 0..1000 {
        let t = k as f64 * scene::DT;
        let aiding = if gnss && k % scene::STEPS_PER_EPOCH == 0 {
            Aiding { raw: Some(scene::epoch(t, 8)), ..Default::default() }
        } else {
            Aiding::default()
        };
        let before = nav.solution().meas_accepted;
        let r = nav.step(&scene::imu(), &aiding);
        let fused = nav.solution().meas_accepted - before;
        if aiding.raw.is_some() {
            gnss_scalars += 6.min(fused);
        }
        if fused % 6 == 2 && first_nhc.is_none() {
            first_nhc = Some(t);
        }
        events.extend(r.events.into_iter().filter(|e| e.contains("vehicle frame")));
    }
    (events, nav.solution().meas_accepted - gnss_scalars, first_nhc)
}

#[test]
fn the_vehicle_frame_is_learned_from_the_aided_velocity_and_then_constrains() {
    let mount = gpsins::attitude::Euler { roll: 0.0, pitch: 2f64.to_radians(), yaw: 3f64.to_radians() };
    let (events, nhc_scalars, first) = learn_frame(mount, 0.5, true);
    // Learned at 200 m, refined at 400 m (10 s at 50 m/s is 500 m).
    assert_eq!(events.len(), 2, "{events:?}");
    assert!(
        events[1].starts_with("vehicle frame refined over 400 m: pitch 2.00 yaw 3.00 deg"),
        "{}",
        events[1]
    );
    assert!(!events[1].contains("constraint on"), "{}", events[1]);
    // The samples are the body's, so the vehicle (the velocity) is where the told mounting
    // turned the body from: pitch 2, yaw 3 deg; 200 m at 50 m/s is 4 s.
    assert!(events[0].contains("pitch 2.00 yaw 3.00 deg"), "{}", events[0]);
    assert!(events[0].contains("over 200 m"), "{}", events[0]);
    let first = first.expect("the constraint is fused once learned");
    assert!((3.9..=4.1).contains(&first), "first fused at {first} s");
    // From then on, 2 scalars at 10 Hz to the end (10 s): about 60 updates.
    assert!((115..=125).contains(&nhc_scalars), "{nhc_scalars} constraint scalars");
}

#[test]
fn fixes_the_gate_refuses_are_not_gnss_aiding_for_the_vehicle_frame() {
    // Every satellite moved by 3 km and 30 m/s on each ECEF axis: the fix is that far off
    // in position and velocity, and the gate refuses all six components. Four epochs, one
    // short of the gate watch, at 0-3 s: the frame needs a fused fix within 1.5 s, so nothing
    // is learned by 4.5 s though 225 m were driven.
    let mut c = scene::config(Mode::Loose);
    c.nhc_sd = Some(0.1);
    c.nhc_learn_frame = true;
    let mut nav = Navigator::new(c).expect("valid configuration");
    let mut events = Vec::new();
    for k in 0..450 {
        let raw = (k % scene::STEPS_PER_EPOCH == 0 && k < 400).then(|| {
            let mut e = scene::epoch(k as f64 * scene::DT, 8);
            for sat in e.channels.iter_mut().flatten() {
                sat.pos += Vector3::repeat(3000.0);
                sat.vel += Vector3::repeat(30.0);
            }
            e
        });
        let r = nav.step(&scene::imu(), &Aiding { raw, ..Default::default() });
        events.extend(r.events);
    }
    let s = nav.solution();
    assert_eq!((s.meas_accepted, s.meas_rejected), (0, 24), "{events:?}");
    assert!(!events.iter().any(|e| e.contains("vehicle frame")), "{events:?}");
}

#[test]
fn the_vehicle_frame_is_not_learned_without_gnss_or_with_an_unknown_heading() {
    let mount = gpsins::attitude::Euler { roll: 0.0, pitch: 0.0, yaw: 3f64.to_radians() };
    // No GNSS: nothing learned, nothing constrained (with `nhc` = 1 it would fuse 200).
    assert_eq!(learn_frame(mount, 0.5, false), (vec![], 0, None));
    // Straight flight leaves a 5 deg heading sigma where it is, above the 2 deg needed.
    let (events, nhc_scalars, _) = learn_frame(mount, 5.0, true);
    assert!(events.is_empty() && nhc_scalars == 0, "{events:?} {nhc_scalars}");
    // Just below the limit it learns.
    let (events, _, _) = learn_frame(mount, 1.9, true);
    assert!(events[0].contains("vehicle frame learned"), "{events:?}");
}
