//! A golden serialized navigator, committed in `fmu/tests/golden/navigator_state.txt`: the FMU
//! state's format version, the navigator's serialized bytes (the payload part of an FMU state)
//! after a fixed tightly coupled scenario stopped mid-interval, and the solution they give.
//! The test deserializes the golden bytes with today's code and requires the same solution and
//! the same bytes back, so a change of the navigator's serialized layout fails it unless
//! `FORMAT_VERSION` (fmu/src/fmi2/state_blob.rs) was bumped.
//!
//! After a bump (and only then, or when the outputs' computation changed on purpose), rewrite
//! the golden with
//! `GPSINS_REGENERATE_GOLDEN=1 cargo nextest run -p gpsins --test golden_state` and commit it.

#![allow(missing_docs)]

use super::scene;

use gpsins::fmi2::FORMAT_VERSION;
use gpsins::navigator::{Aiding, Mode, Navigator, Solution};
use scene::STEPS_PER_EPOCH;
use std::fmt::Write;

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/navigator_state.txt");

/// The fixed scenario: 12 s of tight coupling on the bench scene with 8 satellites and a PRN
/// change, ZUPT flags ignored in flight, then 37 more IMU steps (a covariance interval pending).
fn scenario() -> Navigator {
    let mut nav = Navigator::new(scene::config(Mode::Tight)).expect("valid configuration");
    let (imu, none) = (scene::imu(), Aiding::default());
    for k in 0..12 {
        let mut e = scene::epoch(k as f64, 8);
        if k >= 6 {
            e.channels[7] =
                scene::epoch(k as f64, 9).channels[8].map(|s| gpsins::gnss::SatObs { prn: 9, ..s });
        }
        nav.step(&imu, &Aiding { raw: Some(e), ..Default::default() });
        for _ in 1..STEPS_PER_EPOCH {
            nav.step(&imu, &none);
        }
    }
    for _ in 0..37 {
        nav.step(&imu, &none);
    }
    nav
}

/// The solution's values as named lines of exact f64 bits (and the value, for the reader).
fn solution_lines(s: &Solution) -> Vec<String> {
    let mut v: Vec<(String, f64)> = vec![("lat".into(), s.lat), ("lon".into(), s.lon), ("alt".into(), s.alt)];
    for (name, x) in [
        ("v_ned", s.v_ned),
        ("rpy", s.rpy),
        ("pos_sd", s.pos_sd),
        ("vel_sd", s.vel_sd),
        ("att_sd", s.att_sd),
        ("gyro_bias", s.gyro_bias),
        ("accel_bias", s.accel_bias),
    ] {
        (0..3).for_each(|i| v.push((format!("{name}[{i}]"), x[i])));
    }
    v.push(("clock[0]".into(), s.clock[0]));
    v.push(("clock[1]".into(), s.clock[1]));
    let mut out: Vec<String> = v.iter().map(|(n, x)| format!("{n} {:016x} {x:e}", x.to_bits())).collect();
    let ints = [
        ("status", s.status as i32),
        ("sats_used", s.sats_used),
        ("meas_accepted", s.meas_accepted),
        ("meas_rejected", s.meas_rejected),
        ("imu_refused", s.imu_refused),
    ];
    out.extend(ints.iter().map(|(n, x)| format!("{n} {x}")));
    out
}

fn golden_text(nav: &Navigator) -> String {
    let bytes = postcard::to_stdvec(nav).expect("the navigator serializes");
    let mut t =
        String::from("# Golden navigator state: see fmu/tests/golden_state.rs (how to regenerate).\n");
    writeln!(t, "format_version {FORMAT_VERSION}").unwrap();
    for chunk in bytes.chunks(64) {
        let hex: String = chunk.iter().map(|b| format!("{b:02x}")).collect();
        writeln!(t, "payload {hex}").unwrap();
    }
    for l in solution_lines(&nav.solution()) {
        writeln!(t, "solution {l}").unwrap();
    }
    t
}

/// The golden's format version, payload bytes and solution lines.
fn parse(text: &str) -> (u32, Vec<u8>, Vec<String>) {
    let (mut version, mut bytes, mut solution) = (None, Vec::new(), Vec::new());
    for (n, line) in text.lines().enumerate() {
        let (key, rest) = line.split_once(' ').unwrap_or((line, ""));
        match key {
            "#" | "" => {}
            "format_version" => version = Some(rest.parse().expect("a version number")),
            "payload" => bytes.extend((0..rest.len()).step_by(2).map(|i| {
                u8::from_str_radix(&rest[i..i + 2], 16)
                    .unwrap_or_else(|_| panic!("{GOLDEN}:{}: bad hex", n + 1))
            })),
            "solution" => solution.push(rest.to_string()),
            _ => panic!("{GOLDEN}:{}: unknown line {key:?}", n + 1),
        }
    }
    (version.expect("a format_version line"), bytes, solution)
}

#[test]
fn the_golden_state_still_reads_as_it_was_written() {
    if std::env::var_os("GPSINS_REGENERATE_GOLDEN").is_some() {
        std::fs::write(GOLDEN, golden_text(&scenario())).expect("golden written");
    }
    let text = std::fs::read_to_string(GOLDEN).expect("the golden state is committed");
    let (version, bytes, solution) = parse(&text);
    assert_eq!(
        version, FORMAT_VERSION,
        "FORMAT_VERSION is {FORMAT_VERSION}, the golden was written by format {version}: regenerate it \
         (GPSINS_REGENERATE_GOLDEN=1, see fmu/tests/golden_state.rs) and commit it with the bump"
    );
    let layout_changed = "the navigator's serialized layout changed without a FORMAT_VERSION bump \
                          (fmu/src/fmi2/state_blob.rs): bump it, then regenerate the golden";
    let (nav, rest): (Navigator, &[u8]) =
        postcard::take_from_bytes(&bytes).unwrap_or_else(|e| panic!("{layout_changed}: {e}"));
    assert!(rest.is_empty(), "{layout_changed}: {} bytes left over", rest.len());
    assert_eq!(postcard::to_stdvec(&nav).unwrap(), bytes, "{layout_changed}: the bytes differ");
    assert_eq!(
        solution_lines(&nav.solution()),
        solution,
        "{layout_changed} (or the outputs' computation changed: then regenerate without a bump)"
    );
}

#[test]
fn the_scenario_is_not_trivial() {
    // The golden must exercise the layout: clock initialized, a covariance interval pending,
    // measurements fused, a PRN change seen.
    let nav = scenario();
    let s = nav.solution();
    assert!(s.clock[0] != 0.0 && s.meas_accepted == 12 * 16 && s.sats_used == 8, "{s:?}");
    let restored: Navigator = postcard::from_bytes(&postcard::to_stdvec(&nav).unwrap()).unwrap();
    assert_eq!(restored.solution(), s);
}
