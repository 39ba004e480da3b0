//! GNSS timing (`imu_time_offset`, its sign) and the in-motion alignment on the bench scene: a
//! level aircraft flying east at 50 m/s with exact IMU increments and exact raw epochs.

use super::scene;

use gpsins::attitude::Euler;
use gpsins::navigator::{Aiding, Alignment, Mode, Navigator, Status};
use scene::{config, epoch, imu, truth, DT, STEPS_PER_EPOCH};

/// Horizontal position error (m) after `seconds` of loose coupling from the raw channels,
/// when each epoch valid at GNSS time t is set at communication point t and the IMU samples
/// set at t were measured `latency` s earlier (the IMU's stamps are late), with the navigator
/// told `offset`.
fn error_with(latency: f64, offset: f64, seconds: f64) -> f64 {
    let mut c = config(Mode::Loose);
    c.imu_time_offset = offset;
    let mut nav = Navigator::new(c).unwrap();
    let lag = (latency / DT).round() as usize;
    let steps = (seconds / DT) as usize;
    for k in 0..steps {
        // The IMU stream is the truth's own time; the epoch set at step k is the one of truth
        // time k DT + latency: the GNSS runs ahead of the late IMU.
        let raw = (k % STEPS_PER_EPOCH == 0).then(|| epoch((k + lag) as f64 * DT, 8));
        nav.step(&imu(), &Aiding { zupt: false, pvt: None, raw });
    }
    let s = nav.solution();
    let t = truth(steps as f64 * DT);
    let r = 6.378e6;
    let dn = (s.lat - t.pos.lat) * r;
    let de = (s.lon - t.pos.lon) * r * t.pos.lat.cos();
    dn.hypot(de)
}

#[test]
fn a_late_imu_is_matched_by_a_positive_offset() {
    let latency = 0.3; // 15 m of flight at 50 m/s
    let matched = error_with(latency, latency, 60.0);
    let ignored = error_with(latency, 0.0, 60.0);
    let wrong_sign = error_with(latency, -latency, 60.0);
    let none = error_with(0.0, 0.0, 60.0);
    assert!(matched < 0.3 && none < 0.3, "matched {matched} m, no latency {none} m");
    assert!(ignored > 5.0, "latency ignored: {ignored} m");
    assert!(wrong_sign > 5.0, "wrong sign: {wrong_sign} m");
}

#[test]
fn an_early_imu_is_matched_by_a_negative_offset() {
    // The IMU stamps early: epochs set at step k are those of truth time k DT - 0.3.
    let mut c = config(Mode::Loose);
    c.imu_time_offset = -0.3;
    let mut nav = Navigator::new(c).unwrap();
    let steps = 6000;
    for k in 0..steps {
        let raw = (k % STEPS_PER_EPOCH == 0 && k >= 30).then(|| epoch((k - 30) as f64 * DT, 8));
        nav.step(&imu(), &Aiding { zupt: false, pvt: None, raw });
    }
    let s = nav.solution();
    let t = truth(steps as f64 * DT);
    let de = (s.lon - t.pos.lon) * 6.378e6 * t.pos.lat.cos();
    assert!(de.abs() < 0.3 && (s.lat - t.pos.lat).abs() * 6.378e6 < 0.3, "east error {de} m");
}

#[test]
fn in_motion_alignment_takes_heading_position_and_velocity_from_the_gnss() {
    let mut c = config(Mode::Loose);
    c.align = Alignment::InMotion;
    // A land vehicle (the constraint on): its heading is its track within a degree or two.
    c.nhc_sd = Some(0.1);
    // Nonsense initial state: it must be ignored.
    c.init.euler = Euler { roll: 0.3, pitch: -0.2, yaw: -2.0 };
    c.init.pos.lat += 0.01;
    c.init.v_ned *= 0.0;
    let mut nav = Navigator::new(c).unwrap();
    let mut handed_over = None;
    for k in 0..4000 {
        // The first epoch comes after 5 s.
        let raw = (k % STEPS_PER_EPOCH == 0 && k >= 500).then(|| epoch(k as f64 * DT, 8));
        let report = nav.step(&imu(), &Aiding { zupt: false, pvt: None, raw });
        let s = nav.solution();
        if handed_over.is_none() {
            if report.events.iter().any(|e| e.contains("aligned in motion")) {
                handed_over = Some((k, s));
            } else {
                assert_eq!(s.status, Status::Initializing, "step {k}");
            }
        }
    }
    let (k, s) = handed_over.expect("aligned");
    assert_eq!(k, 500, "at the first epoch above align_speed");
    let t = truth((k + 1) as f64 * DT);
    let yaw_err = s.rpy.z - t.euler().yaw;
    assert!(
        yaw_err.abs() < 3.0 * s.att_sd.z && s.att_sd.z < 3f64.to_radians(),
        "{yaw_err} vs {}",
        s.att_sd.z
    );
    assert!((s.lat - t.pos.lat).abs() * 6.378e6 < 1.0 && (s.v_ned - t.v_ned).norm() < 0.2);
    // Mechanized and aided from the hand-over on.
    let end = nav.solution();
    let t = truth(4000.0 * DT);
    assert_eq!(end.status, Status::Aided);
    assert!((end.lon - t.pos.lon).abs() * 6.378e6 * t.pos.lat.cos() < 1.0, "{}", end.lon - t.pos.lon);
}

/// The heading 1-sigma (deg) the in-motion alignment hands over with the constraint in mode
/// `nhc` (0, 1 or 2), on the scene's flight with fixes every second from 5 s.
fn handed_over_yaw_sd(nhc: i32) -> f64 {
    let mut c = config(Mode::Loose);
    c.align = Alignment::InMotion;
    c.nhc_sd = (nhc >= 1).then_some(0.1);
    c.nhc_learn_frame = nhc == 2;
    let mut nav = Navigator::new(c).unwrap();
    for k in 0..=500 {
        let raw = (k % STEPS_PER_EPOCH == 0 && k >= 500).then(|| epoch(k as f64 * DT, 8));
        nav.step(&imu(), &Aiding { zupt: false, pvt: None, raw });
    }
    nav.solution().att_sd.z.to_degrees()
}

#[test]
fn a_learned_vehicle_frame_hands_over_the_free_body_heading_allowance() {
    // nhc=1 says the body follows its track (1.5 deg); without the constraint, or with the
    // frame still to be learned (nhc=2), it need not (20 deg).
    let (none, fixed, learned) = (handed_over_yaw_sd(0), handed_over_yaw_sd(1), handed_over_yaw_sd(2));
    assert!(fixed < 3.0, "nhc=1: {fixed} deg");
    assert!(none > 15.0 && (learned - none).abs() < 1e-9, "nhc=0: {none}, nhc=2: {learned} deg");
}

/// Largest velocity error (m/s) from 3 s to 30 s of loose coupling at 10 Hz from an
/// IMU stamped 0.3 s early (offset told), starting 1 m/s off in north velocity: the epochs'
/// state history spans three corrections.
fn early_imu_velocity_error() -> f64 {
    let mut c = config(Mode::Loose);
    c.imu_time_offset = -0.3;
    c.init.v_ned.x += 1.0;
    let mut nav = Navigator::new(c).unwrap();
    let mut worst: f64 = 0.0;
    for k in 30..3000 {
        let raw = (k % 10 == 0).then(|| epoch((k - 30) as f64 * DT, 8));
        nav.step(&imu(), &Aiding { zupt: false, pvt: None, raw });
        if k > 300 {
            worst = worst.max((nav.solution().v_ned - truth((k + 1) as f64 * DT).v_ned).norm());
        }
    }
    worst
}

#[test]
fn corrections_reach_the_state_history_of_an_early_imu() {
    // A measurement fused against a recorded past state must not find again the error that a
    // feedback already removed from the present (measured: 0.030 m/s with the correction of
    // the history, 0.084 m/s without).
    let worst = early_imu_velocity_error();
    assert!(worst < 0.05, "velocity error {worst} m/s");
}

/// Tight coupling aligning in motion from its own raw fix, with an initial position that says
/// nothing (a user leaves it at the interface's default (0, 0, 0), a third of the globe from a
/// user in Colorado): the first fix must not be masked from there. Here it is the antipode,
/// where every satellite of the sky is below the horizon.
#[test]
fn tight_in_motion_alignment_needs_no_initial_position() {
    let mut c = config(Mode::Tight);
    c.align = Alignment::InMotion;
    let p = truth(0.0).pos;
    c.init.pos = gpsins::earth::Geodetic::new(-p.lat, p.lon - std::f64::consts::PI, 0.0);
    let mut nav = Navigator::new(c).unwrap();
    let mut aligned_at = None;
    for k in 0..1500 {
        let raw = (k % STEPS_PER_EPOCH == 0 && k >= 500).then(|| epoch(k as f64 * DT, 8));
        let report = nav.step(&imu(), &Aiding { zupt: false, pvt: None, raw });
        if report.events.iter().any(|e| e.contains("aligned in motion")) {
            aligned_at = Some(k);
        }
    }
    assert_eq!(aligned_at, Some(500), "at the first epoch");
    let (s, t) = (nav.solution(), truth(1500.0 * DT));
    assert_eq!(s.status, Status::Aided);
    assert!(s.gnss.valid && s.gnss.sats == 8, "{:?}", s.gnss);
    assert!((s.lat - t.pos.lat).abs() * 6.378e6 < 1.0, "{}", s.lat - t.pos.lat);
}

/// A static alignment that keeps seeing motion restarts its window every time, but says so
/// once per episode of motion, not at every restart.
#[test]
fn motion_during_a_static_alignment_is_reported_once() {
    let mut c = config(Mode::Loose);
    c.align = Alignment::Static;
    let mut nav = Navigator::new(c).unwrap();
    // Turning at 10 deg/s: every window sees the turn within a few steps.
    let mut turning = imu();
    turning.dtheta.z += 10f64.to_radians() * DT;
    let reports = (0..500)
        .filter(|_| {
            let r = nav.step(&turning, &Aiding::default());
            r.refused.iter().any(|m| m.contains("alignment restarted"))
        })
        .count();
    assert_eq!(reports, 1);
    assert_eq!(nav.solution().status, Status::Initializing);
}

/// The in-motion hand-over from an external fix at the antenna, 3 m ahead of the IMU, 1 m to
/// the right and 0.5 m above it: the navigator starts at the IMU (the lever arm taken off along
/// the track's heading), with the fix's velocity and its sigmas.
#[test]
fn in_motion_alignment_takes_the_lever_arm_off_the_antenna_fix() {
    use gpsins::navigator::PvtFix;
    let mut c = config(Mode::Loose);
    c.align = Alignment::InMotion;
    c.lever_arm = nalgebra::Vector3::new(3.0, 1.0, -0.5);
    c.init.pos.lat += 0.01;
    let mut nav = Navigator::new(c).unwrap();
    let gps_sd = [2.0, 4.0, 0.3];
    let antenna = |t: f64| {
        let s = truth(t);
        // Heading east: body x is east, y south, z down.
        let (n, e, d) = (-1.0, 3.0, -0.5);
        let r = gpsins::earth::Radii::at(s.pos.lat);
        let pos = gpsins::earth::Geodetic::new(
            s.pos.lat + n / (r.meridian + s.pos.alt),
            s.pos.lon + e / ((r.transverse + s.pos.alt) * s.pos.lat.cos()),
            s.pos.alt - d,
        );
        PvtFix::new(pos, s.v_ned, gps_sd)
    };
    let k = 500;
    for j in 0..k {
        nav.step(&imu(), &Aiding::default());
        assert_eq!(nav.solution().status, Status::Initializing, "step {j}");
    }
    let report = nav.step(&imu(), &Aiding { pvt: Some(antenna(k as f64 * DT)), ..Default::default() });
    assert!(report.events.iter().any(|e| e.contains("aligned in motion")), "{:?}", report.events);
    let (s, t) = (nav.solution(), truth((k + 1) as f64 * DT));
    let r = 6.378e6;
    let (dn, de) = ((s.lat - t.pos.lat) * r, (s.lon - t.pos.lon) * r * t.pos.lat.cos());
    assert!(dn.abs() < 0.05 && de.abs() < 0.05 && (s.alt - t.pos.alt).abs() < 0.05, "{dn} {de}");
    // Reset to the fix's velocity sigma, then that fix fused: half its variance.
    let half = 0.3 / 2f64.sqrt();
    assert!(s.vel_sd.iter().all(|v| (v - half).abs() < 1e-3 * half), "{:?}", s.vel_sd);
    assert!(s.pos_sd.x > 1.9 && s.pos_sd.x < 2.3 && s.pos_sd.z > 3.0 && s.pos_sd.z < 4.0, "{:?}", s.pos_sd);
}
