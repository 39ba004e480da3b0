//! The gate watch recovers a filter that is wrong, whatever components the gate refuses: a
//! receiver clock jump (tight), an overconfident start (loose), and the partial lock-out of
//! issue 16 (north/east position and east velocity refused while the down ones are accepted).
//! Each fails when the recovery is disabled (`GateWatch::observe` returning no component) and
//! the partial one fails with the old per-epoch watch (every watched scalar refused).

#![allow(missing_docs)]

use super::scene;

use gpsins::earth::{Geodetic, Radii};
use gpsins::navigator::{Aiding, Mode, NavConfig, Navigator, PvtFix, Solution};
use nalgebra::Vector3;
use scene::{DT, STEPS_PER_EPOCH};

/// NED position error (m) of `s` against the truth at `t`.
fn pos_error(s: &Solution, t: f64) -> Vector3<f64> {
    scene::ned_error(s.lat, s.lon, s.alt, t)
}

/// `pos` displaced by `d` (NED, m).
fn displaced(pos: &Geodetic, d: Vector3<f64>) -> Geodetic {
    let r = Radii::at(pos.lat);
    Geodetic::new(
        pos.lat + d.x / (r.meridian + pos.alt),
        pos.lon + d.y / ((r.transverse + pos.alt) * pos.lat.cos()),
        pos.alt - d.z,
    )
}

/// Fly `seconds` of the scene with `aiding(epoch)` at each 1 Hz epoch; the solution and the
/// events after each epoch's second.
fn fly(c: NavConfig, seconds: usize, aiding: impl Fn(usize) -> Aiding) -> Vec<(Solution, Vec<String>)> {
    let mut nav = Navigator::new(c).expect("valid configuration");
    let (imu, none) = (scene::imu(), Aiding::default());
    let mut out = Vec::new();
    for k in 0..seconds {
        let mut events = nav.step(&imu, &aiding(k)).events;
        for _ in 1..STEPS_PER_EPOCH {
            events.extend(nav.step(&imu, &none).events);
        }
        out.push((nav.solution(), events));
    }
    out
}

fn pvt(k: usize) -> Aiding {
    let s = scene::truth(k as f64);
    Aiding { pvt: Some(PvtFix::new(s.pos, s.v_ned, [0.0; 3])), ..Default::default() }
}

/// Seconds of flight before a solution's time.
fn time_of(k: usize) -> f64 {
    ((k + 1) * STEPS_PER_EPOCH) as f64 * DT
}

#[test]
fn tight_recovers_from_a_receiver_clock_jump() {
    const JUMP: f64 = 3000.0; // m (10 us)
    let run = fly(scene::config(Mode::Tight), 60, |k| {
        let mut e = scene::epoch(k as f64, 8);
        if k >= 20 {
            e.channels.iter_mut().flatten().for_each(|s| s.pr += JUMP);
        }
        Aiding { raw: Some(e), ..Default::default() }
    });
    let fired: Vec<usize> =
        (0..run.len()).filter(|k| run[*k].1.iter().any(|e| e.contains("Pseudorange"))).collect();
    assert_eq!(fired.first(), Some(&24), "locked out after 5 refused epochs: {fired:?}");
    assert!(!run[24].1.iter().any(|e| e.contains("PseudorangeRate")), "the rates were accepted");
    let (last, _) = &run[59];
    let clock = scene::clock(time_of(59)).0 + JUMP;
    assert!((last.clock[0] - clock).abs() < 2.0, "clock {} m, truth {clock} m", last.clock[0]);
    assert!(pos_error(last, time_of(59)).norm() < 2.0, "{:?}", pos_error(last, time_of(59)));
    // Every scalar accepted again at the end: 8 satellites, pseudorange and rate.
    assert_eq!(last.meas_accepted - run[58].0.meas_accepted, 16);
    assert_eq!(last.meas_rejected, run[58].0.meas_rejected);
}

/// A jump of both the clock and its drift: every scalar is refused until the watch fires, and
/// the satellites fused after the widening then count as used.
#[test]
fn tight_counts_the_satellites_fused_after_the_widening() {
    let run = fly(scene::config(Mode::Tight), 30, |k| {
        let mut e = scene::epoch(k as f64, 8);
        if k >= 20 {
            e.channels.iter_mut().flatten().for_each(|s| {
                s.pr += 3000.0;
                s.prr += 30.0;
            });
        }
        Aiding { raw: Some(e), ..Default::default() }
    });
    let fired = (0..run.len()).find(|k| !run[*k].1.is_empty()).expect("the watch fires");
    assert!(run[fired].1.iter().any(|e| e.contains("PseudorangeRate")), "{:?}", run[fired].1);
    assert_eq!((run[fired - 1].0.sats_used, run[fired].0.sats_used), (0, 8));
}

#[test]
fn loose_recovers_from_an_overconfident_start() {
    let mut c = scene::config(Mode::Loose);
    c.init.pos = displaced(&c.init.pos, Vector3::new(40.0, -40.0, 40.0));
    c.sensors.init_pos_sd = 0.5;
    let run = fly(c, 30, pvt);
    assert!(run[3].1.is_empty() && pos_error(&run[3].0, time_of(3)).norm() > 60.0, "refused at first");
    assert!(run[4].1.iter().any(|e| e.contains("PosN, PosE, PosD")), "{:?}", run[4].1);
    let e = pos_error(&run[29].0, time_of(29));
    assert!(e.norm() < 3.0, "position error after 30 s {e:?}");
}

#[test]
fn loose_recovers_from_a_partial_lock_out() {
    // North/east position 40 m off and east velocity 2 m/s off, the filter sure of both;
    // the down position and the north and down velocities are right and keep being accepted.
    let mut c = scene::config(Mode::Loose);
    c.init.pos = displaced(&c.init.pos, Vector3::new(40.0, 40.0, 0.0));
    c.init.v_ned += Vector3::new(0.0, 2.0, 0.0);
    (c.sensors.init_pos_sd, c.sensors.init_vel_sd) = (0.5, 0.02);
    let run = fly(c, 30, pvt);
    let first = run.iter().position(|(_, ev)| !ev.is_empty()).expect("the watch fires");
    assert_eq!(first, 4, "after 5 epochs");
    assert!(run[first].1[0].starts_with("PosN, PosE, VelE refused"), "{:?}", run[first].1);
    let last = &run[29].0;
    let e = pos_error(last, time_of(29));
    assert!(e.xy().norm() < 3.0, "horizontal error after 30 s {e:?}");
    let dv = last.v_ned - scene::truth(time_of(29)).v_ned;
    assert!(dv.norm() < 0.3, "velocity error after 30 s {dv:?}");
}

/// The gate is the one tunable parameter: a fix 40 m off is refused with the gate at 5 sigma,
/// and fused once the host sets it to 0 (off).
#[test]
fn the_gate_sigma_can_be_changed_while_running() {
    let mut nav = gpsins::navigator::Navigator::new(scene::config(Mode::Loose)).unwrap();
    let off = |k: usize| {
        let Aiding { pvt, .. } = pvt(k);
        let mut f = pvt.unwrap();
        f.pos.lat += 40.0 / 6.4e6;
        Aiding { pvt: Some(f), ..Default::default() }
    };
    let step_epoch = |nav: &mut gpsins::navigator::Navigator, k: usize| {
        nav.step(&scene::imu(), &off(k));
        for _ in 1..STEPS_PER_EPOCH {
            nav.step(&scene::imu(), &Aiding::default());
        }
        nav.solution()
    };
    let s = step_epoch(&mut nav, 0);
    assert_eq!(s.meas_rejected, 1, "the north position refused at 5 sigma");
    nav.set_gate_sigma(0.0);
    let t = step_epoch(&mut nav, 1);
    assert_eq!((t.meas_accepted - s.meas_accepted, t.meas_rejected), (6, 1), "all six fused, gate off");
}

/// A fix whose every scalar is refused (here: invalid) does not make the solution aided: 2 s
/// after the last accepted scalar the status is coasting.
#[test]
fn refused_fixes_do_not_keep_the_solution_aided() {
    use gpsins::navigator::Status;
    let run = fly(scene::config(Mode::Loose), 4, |k| {
        let mut a = pvt(k);
        if k > 0 {
            a.pvt.as_mut().unwrap().pos.alt = f64::NAN;
        }
        a
    });
    assert_eq!(run[0].0.status, Status::Aided);
    assert_eq!(run[3].0.meas_rejected, 18, "three fixes of six scalars refused");
    assert_eq!(run[3].0.status, Status::Coasting, "3 s after the last accepted scalar");
}

/// Closed-loop sensor-bias feedback, one bias at a time (level flight cannot tell an
/// accelerometer bias from a tilt made by a gyro bias): 0.02 m/s^2 on the body x accelerometer,
/// or 5e-5 rad/s on the body x gyro; 3 min of exact fixes: the estimate converges on it with
/// the right sign.
#[test]
fn the_sensor_bias_estimates_converge_with_their_sign() {
    let run = |dvel: f64, dtheta: f64| {
        let mut c = scene::config(Mode::Loose);
        c.sensors.accel_bias_sd = 0.05;
        c.sensors.gyro_bias_sd = 1e-4;
        let mut nav = Navigator::new(c).expect("valid configuration");
        let mut imu = scene::imu();
        imu.dvel.x += dvel * DT;
        imu.dtheta.x += dtheta * DT;
        for k in 0..180 {
            nav.step(&imu, &pvt(k));
            for _ in 1..STEPS_PER_EPOCH {
                nav.step(&imu, &Aiding::default());
            }
        }
        (nav.solution().accel_bias.x, nav.solution().gyro_bias.x)
    };
    let (ba, _) = run(0.02, 0.0);
    assert!((ba - 0.02).abs() < 4e-3, "accelerometer: estimated {ba}");
    let (_, bg) = run(0.0, 5e-5);
    assert!((bg - 5e-5).abs() < 1.5e-5, "gyro: estimated {bg}");
}
