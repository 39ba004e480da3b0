//! The hot path's design rule: once its buffers have reached their size (the first seconds),
//! a step allocates nothing, in any mode, with GNSS epochs, with the IMU time offset's queue
//! or history and the receiver's velocity latency (an allocation in `fmi2DoStep` is a
//! non-deterministic call into the host's allocator at 100 Hz, which a real-time host cannot
//! have).

#![allow(missing_docs)]

use super::scene;

use crate::alloc_count::allocations_in;
use gpsins::navigator::{Aiding, Mode, Navigator, PvtFix};
use scene::{DT, STEPS_PER_EPOCH};

/// Steps flown before counting, and counted.
const WARM_UP: usize = 5 * STEPS_PER_EPOCH;
const COUNTED: usize = 10 * STEPS_PER_EPOCH;

/// Allocations while `mode` flies `COUNTED` steps (a step and a read of the solution each),
/// with a fix and a raw epoch of 8 satellites every second, after `WARM_UP` steps.
fn steady_state_allocations(mode: Mode, offset: f64, latency: f64) -> u64 {
    let mut c = scene::config(mode);
    (c.imu_time_offset, c.gps_vel_latency) = (offset, latency);
    let mut nav = Navigator::new(c).expect("valid configuration");
    let imu = scene::imu();
    // Built beforehand: the test's own aiding is not the navigator's allocation.
    let aiding: Vec<Aiding> = (0..WARM_UP + COUNTED)
        .map(|k| {
            if k % STEPS_PER_EPOCH != 0 {
                return Aiding::default();
            }
            let t = k as f64 * DT;
            let s = scene::truth(t);
            let pvt = PvtFix::new(s.pos, s.v_ned, [0.0; 3]);
            Aiding { zupt: false, pvt: Some(pvt), raw: Some(scene::epoch(t, 8)) }
        })
        .collect();
    let mut fly = |steps: std::ops::Range<usize>| {
        for k in steps {
            let report = nav.step(&imu, &aiding[k]);
            assert!(report.refused.is_empty(), "{mode:?} step {k}: {:?}", report.refused);
            std::hint::black_box(nav.solution());
        }
    };
    fly(0..WARM_UP);
    allocations_in(|| fly(WARM_UP..WARM_UP + COUNTED))
}

#[test]
fn a_warmed_up_step_allocates_nothing_in_any_mode() {
    for mode in [Mode::FreeInertial, Mode::Uncoupled, Mode::Loose, Mode::Tight] {
        assert_eq!(steady_state_allocations(mode, 0.0, 0.0), 0, "{mode:?}");
    }
}

#[test]
fn the_timing_queue_and_history_allocate_nothing_once_filled() {
    for mode in [Mode::Loose, Mode::Tight] {
        // A late IMU (the GNSS waits in the queue), an early one (the history), and the
        // receiver's velocity latency (the history again).
        for (offset, latency) in [(0.05, 0.0), (-0.05, 0.0), (0.0, 0.1), (0.05, 0.1)] {
            let n = steady_state_allocations(mode, offset, latency);
            assert_eq!(n, 0, "{mode:?}, offset {offset} s, latency {latency} s");
        }
    }
}
