//! `meas_accepted` and `meas_rejected` mean the same in every mode: scalars fused, and scalars
//! of the mode's measurements not fused (gate, invalid, or carried by a refused input); their
//! sum is the number of scalars offered.

#![allow(missing_docs)]

use super::scene;

use gpsins::navigator::{Aiding, Mode, Navigator, PvtFix};
use scene::STEPS_PER_EPOCH;

/// Fly `seconds` with `aiding(k)` at each 1 Hz epoch; (accepted, rejected) at the end.
fn counters(mode: Mode, seconds: usize, aiding: impl Fn(usize) -> Aiding) -> (i32, i32) {
    let mut nav = Navigator::new(scene::config(mode)).expect("valid configuration");
    let (imu, none) = (scene::imu(), Aiding::default());
    for k in 0..seconds {
        nav.step(&imu, &aiding(k));
        for _ in 1..STEPS_PER_EPOCH {
            nav.step(&imu, &none);
        }
    }
    let s = nav.solution();
    (s.meas_accepted, s.meas_rejected)
}

fn pvt(k: usize) -> PvtFix {
    let s = scene::truth(k as f64);
    PvtFix::new(s.pos, s.v_ned, [0.0; 3])
}

/// Both GNSS inputs each epoch; the external fix is made invalid at epoch 3 and 40 m off at
/// epoch 5, and channel 2 of the raw epoch non-finite at epoch 4.
fn everything(k: usize) -> Aiding {
    let mut raw = scene::epoch(k as f64, 8);
    if k == 4 {
        raw.channels[2].as_mut().expect("8 satellites").pr = f64::NAN;
    }
    let mut fix = pvt(k);
    if k == 3 {
        fix.pos.alt = f64::NAN;
    }
    if k == 5 {
        fix.pos.lat += 40.0 / 6.4e6;
    }
    Aiding { raw: Some(raw), pvt: Some(fix), zupt: false }
}

#[test]
fn free_inertial_fuses_nothing_and_counts_nothing() {
    let run = counters(Mode::FreeInertial, 10, |k| Aiding { zupt: true, ..everything(k) });
    assert_eq!(run, (0, 0));
}

#[test]
fn loose_modes_count_the_six_scalars_of_each_fix() {
    for mode in [Mode::Uncoupled, Mode::Loose] {
        // Own fix and external fix each epoch: 10 x 2 fixes of 6 scalars. Epoch 3's external
        // fix is refused as input (6), epoch 5's is 40 m off north (its north position refused
        // by the gate, the other five scalars fused).
        let (accepted, rejected) = counters(mode, 10, everything);
        assert_eq!(accepted + rejected, 2 * 10 * 6, "{mode:?}: every scalar counted once");
        assert_eq!(rejected, 6 + 1, "{mode:?}: the invalid fix and the 40 m north position");
        // A bad raw channel is not a scalar of these modes: the fix does without it.
    }
}

#[test]
fn tight_counts_the_two_scalars_of_each_channel() {
    let (accepted, rejected) = counters(Mode::Tight, 10, everything);
    // 8 channels x 2 scalars x 10 epochs; channel 2 of epoch 4 refused as input (2 scalars);
    // the external fix is not a measurement of this mode.
    assert_eq!((accepted, rejected), (8 * 2 * 10 - 2, 2));
}

#[test]
fn a_scalar_fused_after_the_gate_watch_counts_once_as_accepted() {
    // The external fix 40 m off north from epoch 2 on: refused 5 times, then widened and fused.
    let (accepted, rejected) = counters(Mode::Loose, 10, |k| {
        let mut fix = pvt(k);
        if k >= 2 {
            fix.pos.lat += 40.0 / 6.4e6;
        }
        Aiding { pvt: Some(fix), ..Default::default() }
    });
    assert_eq!(accepted + rejected, 10 * 6);
    assert_eq!(rejected, 4, "epochs 2-5 refused, epoch 6 fused after widening: {accepted}/{rejected}");
}
