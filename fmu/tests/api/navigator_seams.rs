//! Tests at the navigator's seams, through its public API on the bench scene: the ZUPT rate,
//! the mode dispatch (each mode fuses its own aiding and nothing else), and the mechanization
//! of a mounted IMU (samples in sensor axes rotated once into the body).

#![allow(missing_docs)]

use super::scene;

use gpsins::attitude::{dcm_from_euler, Euler};
use gpsins::earth::{earth_rate_ned, gravity_ned, Geodetic, Radii};
use gpsins::ins::ImuIncrement;
use gpsins::navigator::{Aiding, Mode, NavConfig, Navigator, PvtFix, Solution};
use nalgebra::Vector3;
use scene::{DT, STEPS_PER_EPOCH};

/// Fly `seconds` with `aiding(k)` at each 1 Hz epoch and `imu` every step.
fn fly(c: NavConfig, seconds: usize, imu: ImuIncrement, aiding: impl Fn(usize) -> Aiding) -> Solution {
    let mut nav = Navigator::new(c).expect("valid configuration");
    for k in 0..seconds {
        nav.step(&imu, &aiding(k));
        for _ in 1..STEPS_PER_EPOCH {
            nav.step(&imu, &Aiding::default());
        }
    }
    nav.solution()
}

/// The navigation outputs (no GNSS-only solution, no counters).
fn nav_outputs(s: &Solution) -> Vec<f64> {
    let mut v = vec![s.lat, s.lon, s.alt];
    for x in [s.v_ned, s.rpy, s.pos_sd, s.vel_sd, s.att_sd, s.gyro_bias, s.accel_bias] {
        v.extend(x.iter());
    }
    v
}

fn north_error(s: &Solution, t: f64) -> f64 {
    let truth = scene::truth(t).pos;
    (s.lat - truth.lat) * (Radii::at(truth.lat).meridian + truth.alt)
}

/// The true raw epoch, and an external fix 15 m north of the truth (inside the gate).
fn both(k: usize) -> Aiding {
    let s = scene::truth(k as f64);
    let r = Radii::at(s.pos.lat);
    let pos = Geodetic::new(s.pos.lat + 15.0 / (r.meridian + s.pos.alt), s.pos.lon, s.pos.alt);
    Aiding {
        raw: Some(scene::epoch(k as f64, 8)),
        pvt: Some(PvtFix::new(pos, s.v_ned, [0.0; 3])),
        zupt: false,
    }
}

#[test]
fn zupt_updates_run_at_10_hz() {
    // At rest at the scene's position, the ZUPT flag set at every 100 Hz step for 10 s: one
    // update (3 zero-velocity + 3 zero-rate scalars) every 0.1 s, the first 0.1 s after the flag.
    let mut c = scene::config(Mode::Loose);
    c.init.v_ned = Vector3::zeros();
    let s = scene::truth(0.0);
    let c_nb = s.q_nb.inverse();
    let imu = ImuIncrement {
        dtheta: c_nb * earth_rate_ned(s.pos.lat) * DT,
        dvel: -(c_nb * gravity_ned(scene::GRAVITY, &s.pos)) * DT,
        dt: DT,
    };
    let mut nav = Navigator::new(c).expect("valid configuration");
    let at_rest = Aiding { zupt: true, ..Default::default() };
    let mut updates = Vec::new();
    for i in 0..1000 {
        let before = nav.solution().meas_accepted;
        nav.step(&imu, &at_rest);
        let fused = nav.solution().meas_accepted - before;
        assert!(fused == 0 || fused == 6, "step {i}: {fused} scalars");
        if fused == 6 {
            updates.push(i);
        }
    }
    assert_eq!(updates.len(), 99, "10 Hz over 10 s: {updates:?}");
    assert!(updates.windows(2).all(|w| w[1] - w[0] == 10), "every 10th step: {updates:?}");
    assert_eq!(nav.solution().meas_rejected, 0);
}

#[test]
fn each_mode_fuses_its_own_aiding_only() {
    let none = |_| Aiding::default();
    // Mode 0: the aiding changes nothing in the navigation outputs and nothing is counted.
    let free = fly(scene::config(Mode::FreeInertial), 20, scene::imu(), none);
    let offered =
        fly(scene::config(Mode::FreeInertial), 20, scene::imu(), |k| Aiding { zupt: true, ..both(k) });
    assert_eq!(nav_outputs(&free), nav_outputs(&offered));
    assert_eq!((offered.meas_accepted, offered.meas_rejected), (0, 0));
    assert!(offered.gnss.valid, "the GNSS-only solution is computed in every mode");
    // Mode 3: the external fix is not one of its measurements.
    let raw = |k| Aiding { raw: Some(scene::epoch(k as f64, 8)), ..Default::default() };
    let tight = fly(scene::config(Mode::Tight), 20, scene::imu(), raw);
    let tight_both = fly(scene::config(Mode::Tight), 20, scene::imu(), both);
    assert_eq!(nav_outputs(&tight), nav_outputs(&tight_both));
    assert!(north_error(&tight_both, 20.0).abs() < 0.5);
    // Modes 1 and 2 fuse the external fix (pulled north) and the own fix, open and closed loop.
    let uc = fly(scene::config(Mode::Uncoupled), 20, scene::imu(), both);
    let lc = fly(scene::config(Mode::Loose), 20, scene::imu(), both);
    for s in [&uc, &lc] {
        assert!(north_error(s, 20.0) > 3.0, "the external fix pulls north: {}", north_error(s, 20.0));
        assert_eq!(s.meas_accepted, 20 * 2 * 6);
    }
    assert_ne!(nav_outputs(&uc), nav_outputs(&lc), "open and closed loop are different filters");
}

#[test]
fn a_mounted_imu_gives_the_body_solution() {
    // Sensor axes turned from the body: the host gives C_bs v_b, the navigator rotates it back.
    let mount = Euler { roll: 10f64.to_radians(), pitch: -5f64.to_radians(), yaw: 30f64.to_radians() };
    let c_sb = dcm_from_euler(&mount);
    let body = scene::imu();
    let sensor =
        ImuIncrement { dtheta: c_sb.transpose() * body.dtheta, dvel: c_sb.transpose() * body.dvel, dt: DT };
    let raw = |k| Aiding { raw: Some(scene::epoch(k as f64, 8)), ..Default::default() };
    let reference = fly(scene::config(Mode::Loose), 20, body, raw);
    let mut c = scene::config(Mode::Loose);
    c.imu_mount = mount;
    let mounted = fly(c, 20, sensor, raw);
    let (a, b) = (nav_outputs(&reference), nav_outputs(&mounted));
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-6), "output {i}: {x} vs {y}");
    }
    // Without the mounting the same samples fly elsewhere.
    let unmounted = fly(scene::config(Mode::Loose), 20, sensor, raw);
    let (dv, drpy) = ((unmounted.v_ned - reference.v_ned).norm(), (unmounted.rpy - reference.rpy).norm());
    assert!(dv > 0.1 || drpy > 0.01, "velocity {dv} m/s, attitude {drpy} rad apart");
}
