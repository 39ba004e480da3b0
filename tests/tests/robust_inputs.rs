//! Bad input through the C ABI: non-finite and impossible IMU samples, GNSS fixes and raw
//! channels are refused (fmi2Warning, a message, a counter, nav_status 3 for that step) and
//! leave the navigation state exactly as if they had never been given; parameters outside
//! their declared range are refused at initialization with their name and range.

use fmu_tests::scene::{
    at_rest, satellite, set_channel, Channel, ALT, DT, IMU, LAT, LON, PVT, RATES, SKY, STATE,
};
use fmu_tests::{Fmu, Instance, Type, ERROR, OK, WARNING};
use std::ffi::c_int;

/// The bit patterns of the navigation state (counters and status apart).
fn bits(i: &Instance) -> Vec<u64> {
    let (s, v) = i.get_reals(&STATE);
    assert_eq!(s, OK);
    v.iter().map(|x| x.to_bits()).collect()
}

fn start<'a>(fmu: &'a Fmu, mode: c_int, imu_input: c_int) -> Instance<'a> {
    let i = fmu.instantiate("robust", &fmu.guid).expect("instantiate");
    assert_eq!(i.setup(0.0), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.set_reals(&["init_lat", "init_lon", "init_alt"], &[LAT, LON, ALT]), OK);
    assert_eq!(i.set_ints(&["mode", "imu_input"], &[mode, imu_input]), OK);
    assert_eq!(i.exit_init(), OK);
    i
}

/// What one run saw at the poisoned step and at the end.
#[derive(Debug)]
struct Run {
    status_at_bad: c_int,
    nav_status_at_bad: c_int,
    counters: Vec<c_int>,
    end: Vec<u64>,
    warned: bool,
}

/// Step `n` times; `inputs(i, k)` sets the inputs of step k; step `bad` is the one checked.
fn run(i: &Instance, n: usize, bad: usize, inputs: &dyn Fn(&Instance, usize)) -> Run {
    let mut t = 0.0;
    let (mut status_at_bad, mut nav_status_at_bad) = (-1, -1);
    let mut warned = false;
    for k in 0..n {
        inputs(i, k);
        let before = i.messages().len();
        let s = i.step(t, DT);
        if k == bad {
            status_at_bad = s;
            nav_status_at_bad = i.get_ints(&["nav_status"]).1[0];
            warned = i.messages()[before..]
                .iter()
                .any(|(st, c, m)| *st == WARNING && c == "logStatusWarning" && m.contains("refused"));
        } else {
            assert_eq!(s, OK, "step {k}: {:?}", i.messages().last());
            assert_ne!(i.get_ints(&["nav_status"]).1[0], 3, "step {k}: fault without a bad input");
        }
        t += DT;
    }
    let counters = i.get_ints(&["meas_accepted", "meas_rejected", "imu_refused"]).1;
    Run { status_at_bad, nav_status_at_bad, counters, end: bits(i), warned }
}

fn assert_refused_cleanly(what: &str, clean: &Run, bad: &Run, rejected: c_int, imu_refused: c_int) {
    assert_eq!(bad.status_at_bad, WARNING, "{what}: fmi2Warning");
    assert_eq!(bad.nav_status_at_bad, 3, "{what}: nav_status 3 that step");
    assert!(bad.warned, "{what}: logged as refused");
    assert_eq!(bad.counters[0], clean.counters[0], "{what}: accepted measurements");
    assert_eq!(bad.counters[1] - clean.counters[1], rejected, "{what}: meas_rejected");
    assert_eq!(bad.counters[2] - clean.counters[2], imu_refused, "{what}: imu_refused");
    assert_eq!(bad.end, clean.end, "{what}: the state is exactly the clean run's");
}

#[test]
fn non_finite_and_impossible_imu_samples_are_refused_without_pollution() {
    let fmu = Fmu::load();
    let imu = at_rest();
    for (names, input, scale) in [(&IMU, 0, 1.0), (&RATES, 1, 1.0 / DT)] {
        let sample = |i: &Instance, _k: usize| {
            i.set_reals(names, &imu.map(|x| x * scale));
        };
        let clean = run(&start(&fmu, 0, input), 300, 150, &sample);
        for channel in 0..6 {
            for poison in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e9] {
                let what = format!("{} = {poison} (imu_input {input})", names[channel]);
                let poisoned = |i: &Instance, k: usize| {
                    let mut x = imu.map(|x| x * scale);
                    if k == 150 {
                        x[channel] = poison;
                    }
                    i.set_reals(names, &x);
                };
                let bad = run(&start(&fmu, 0, input), 300, 150, &poisoned);
                assert_refused_cleanly(&what, &clean, &bad, 0, 1);
            }
        }
    }
}

/// Inputs of a loosely coupled run at rest: the IMU and one GNSS fix per second.
fn loose_inputs(i: &Instance, k: usize) {
    i.set_reals(&IMU, &at_rest());
    if k % 100 == 0 {
        let n = (k / 100) as f64;
        // A small, repeatable wander so the fixes really move the filter.
        let d = 1e-6 * (n * 1.7).sin();
        i.set_reals(&PVT, &[LAT + d, LON - d, ALT + 0.5 * (n * 0.9).cos(), 0.01, -0.02, 0.0]);
        i.set_ints(&["gps_fix"], &[k as c_int / 100 + 1]);
    }
}

#[test]
fn impossible_gnss_fixes_are_refused_without_pollution() {
    let fmu = Fmu::load();
    let clean = run(&start(&fmu, 2, 0), 600, 250, &loose_inputs);
    assert!(clean.counters[0] > 20, "the clean run fuses the fixes: {:?}", clean.counters);
    let cases: [(&str, [f64; 6]); 8] = [
        ("velocity 1e9 m/s", [LAT, LON, ALT, 1e9, 0.0, 0.0]),
        ("latitude 95 deg", [95.0, LON, ALT, 0.0, 0.0, 0.0]),
        ("latitude -90.5 deg", [-90.5, LON, ALT, 0.0, 0.0, 0.0]),
        ("longitude 540 deg", [LAT, 540.0, ALT, 0.0, 0.0, 0.0]),
        ("height 1e8 m", [LAT, LON, 1e8, 0.0, 0.0, 0.0]),
        ("NaN latitude", [f64::NAN, LON, ALT, 0.0, 0.0, 0.0]),
        ("infinite height", [LAT, LON, f64::INFINITY, 0.0, 0.0, 0.0]),
        ("-inf down velocity", [LAT, LON, ALT, 0.0, 0.0, f64::NEG_INFINITY]),
    ];
    for (what, fix) in cases {
        let poisoned = |i: &Instance, k: usize| {
            loose_inputs(i, k);
            if k == 250 {
                i.set_reals(&PVT, &fix);
                i.set_ints(&["gps_fix"], &[9999]);
            }
        };
        let bad = run(&start(&fmu, 2, 0), 600, 250, &poisoned);
        assert_refused_cleanly(what, &clean, &bad, 6, 0);
    }
}

// ---------------------------------------------------------------------------------------------
// Tight coupling: a consistent raw epoch of six satellites (see `scene`).

fn tight_inputs(i: &Instance, k: usize) {
    i.set_reals(&IMU, &at_rest());
    if k % 100 == 0 {
        for (c, &(prn, az, el)) in SKY.iter().enumerate() {
            set_channel(i, c + 1, Some(satellite(prn, az, el)));
        }
        set_channel(i, 7, None);
        i.set_ints(&["gnss_epoch"], &[k as c_int / 100 + 1]);
    }
}

#[test]
fn impossible_satellites_are_refused_without_pollution() {
    let fmu = Fmu::load();
    let clean = run(&start(&fmu, 3, 0), 600, 300, &tight_inputs);
    assert!(clean.counters[0] > 30, "the clean run fuses pseudoranges: {:?}", clean.counters);
    let ok = satellite(27, 120.0, 60.0);
    let cases: [(&str, Channel); 7] = [
        ("satellite at the Earth's centre", (27, ok.1, ok.2, [0.0; 3], ok.4)),
        ("satellite inside the Earth", (27, ok.1, ok.2, [1.0e6, 2.0e6, 3.0e6], ok.4)),
        ("NaN pseudorange", (27, f64::NAN, ok.2, ok.3, ok.4)),
        ("infinite pseudorange rate", (27, ok.1, f64::INFINITY, ok.3, ok.4)),
        ("pseudorange 1e300 m", (27, 1e300, ok.2, ok.3, ok.4)),
        ("satellite speed 1e9 m/s", (27, ok.1, ok.2, ok.3, [1e9, 0.0, 0.0])),
        ("duplicate PRN", (SKY[0].0, ok.1, ok.2, ok.3, ok.4)),
    ];
    for (what, sat) in cases {
        // The same epochs, with channel 7 holding the impossible satellite at the bad epoch.
        let poisoned = |i: &Instance, k: usize| {
            tight_inputs(i, k);
            if k == 300 {
                set_channel(i, 7, Some(sat));
            }
        };
        let bad = run(&start(&fmu, 3, 0), 600, 300, &poisoned);
        assert_refused_cleanly(what, &clean, &bad, 2, 0);
    }
}

// ---------------------------------------------------------------------------------------------
// Parameters.

/// `x` as the modelDescription writes it and Rust prints it ("-90", "1000000000", "0.5").
fn shown(x: f64) -> String {
    format!("{x}")
}

#[test]
fn every_parameter_declares_its_range_and_values_outside_it_are_refused_by_name() {
    let fmu = Fmu::load();
    let params: Vec<_> = fmu.variables().iter().filter(|v| v.causality == "parameter").cloned().collect();
    assert!(params.len() >= 40, "the contract's parameters: {}", params.len());
    let mut failures = Vec::new();
    for p in &params {
        let (Some(lo), Some(hi)) = (p.min, p.max) else {
            failures.push(format!("{}: no min/max in modelDescription.xml", p.name));
            continue;
        };
        let start = p.start.expect("start");
        assert!(lo <= start && start <= hi, "{}: start inside its range", p.name);
        let mut bad = match p.ty {
            Type::Real => {
                let span = (hi - lo).max(1.0);
                vec![lo - 0.01 * span, hi + 0.01 * span, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
            }
            _ => vec![lo - 1.0, hi + 1.0],
        };
        if p.ty == Type::Integer {
            bad.extend([f64::from(c_int::MIN), f64::from(c_int::MAX)]);
        }
        for x in bad {
            let i = fmu.instantiate("param", &fmu.guid).expect("instantiate");
            assert_eq!(i.enter_init(), OK);
            let set = match p.ty {
                Type::Real => i.set_real_vrs(&[p.vr], &[x]),
                Type::Integer => i.set_int_vrs(&[p.vr], &[x.round() as c_int]),
                Type::Boolean => i.set_bool_vrs(&[p.vr], &[x as c_int]),
            };
            if set == ERROR {
                // Refused already when set: acceptable, if it says why.
                if !i.logged(&[&p.name]) {
                    failures.push(format!("{} = {x}: refused when set, without its name", p.name));
                }
                continue;
            }
            let status = i.exit_init();
            let range = format!("[{}, {}]", shown(lo), shown(hi));
            if status != ERROR {
                failures.push(format!("{} = {x}: accepted (declared range {range})", p.name));
            } else if !i.logged(&[&p.name, &range]) {
                let msg = i.messages().last().map(|m| m.2.clone()).unwrap_or_default();
                failures.push(format!("{} = {x}: message lacks the name and {range}: {msg:?}", p.name));
            }
        }
        // The declared bounds themselves are accepted (in-motion alignment, align = 2, in an
        // aided mode: the one constraint between two parameters).
        for x in [lo, hi] {
            let i = fmu.instantiate("param", &fmu.guid).expect("instantiate");
            assert_eq!(i.enter_init(), OK);
            if p.name == "align" {
                assert_eq!(i.set_ints(&["mode"], &[2]), OK);
            }
            match p.ty {
                Type::Real => i.set_real_vrs(&[p.vr], &[x]),
                _ => i.set_int_vrs(&[p.vr], &[x as c_int]),
            };
            if i.exit_init() != OK {
                let msg = i.messages().last().map(|m| m.2.clone()).unwrap_or_default();
                failures.push(format!("{} = {x} (a declared bound) refused: {msg}", p.name));
            }
        }
    }
    assert!(failures.is_empty(), "{} problems:\n{}", failures.len(), failures.join("\n"));
}
