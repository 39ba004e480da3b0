//! Speed as a co-simulation master sees it: a 10-minute flight (100 Hz IMU, 1 Hz GNSS) in which
//! every step sets the 6 IMU increments, the GNSS inputs at each epoch, calls `fmi2DoStep` and
//! reads the 36 Real outputs (the contract's 35 and `nav_isb`) in one `fmi2GetReal`: what FMPy, fmusim, Simulink
//! or a HIL loop do. The same flight is flown, in the same run and alternating with it, by the
//! yardstick: a minimal C FMU of the same interface that only runs a strapdown
//! (`yardstick/strapdown_fmu.c`, compiled here with the system C compiler). The machine's noise
//! moves both alike, so the figure to read is the ratio; the table gives the median of the
//! per-run ratios, and of the epoch steps of each mode.
//!
//! `make fmu && cargo bench -p fmu-tests --bench master_pattern` (`MASTER_RUNS=21` for more
//! runs, `MASTER_CASE=tight` for one row, `GPSINS_SO=...` for another build,
//! `MASTER_ALONE=gpsins|yardstick` to fly one library once per row, for
//! `tests/benches/instructions.py`, which counts instructions per step with callgrind).

#![allow(missing_docs)]

mod scene;

use fmu_tests::scene::{FIX, IMU, STATE};
use fmu_tests::{Api, Fmu, OK};
use gpsins::fmi2::variables::CHANNEL_FIELDS;
use scene::{ALT, CHANNELS, DT, LAT_DEG, LON_DEG, SPEED};
use std::ffi::{c_int, c_uint};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// Length of the flight (s) and IMU steps per GNSS epoch.
const FLIGHT_S: usize = 600;
const STEPS_PER_EPOCH: usize = 100;

/// The GNSS a case feeds at each epoch.
#[derive(Clone, Copy, PartialEq)]
enum Gnss {
    /// None (free inertial).
    Off,
    /// The external receiver's PVT fix (`gps_*`).
    Pvt,
    /// Raw channels of this many satellites.
    Raw(usize),
}

/// One row of the table.
struct Case {
    name: &'static str,
    mode: i32,
    gnss: Gnss,
}

const CASES: [Case; 3] = [
    Case { name: "free inertial", mode: 0, gnss: Gnss::Off },
    Case { name: "loosely coupled (PVT)", mode: 2, gnss: Gnss::Pvt },
    Case { name: "tightly coupled, 12 sv", mode: 3, gnss: Gnss::Raw(12) },
];

/// One epoch's GNSS inputs as a master holds them: value references and values by type.
#[derive(Default)]
struct EpochInputs {
    real_vr: Vec<c_uint>,
    real: Vec<f64>,
    int_vr: Vec<c_uint>,
    int: Vec<c_int>,
    bool_vr: Vec<c_uint>,
    bool: Vec<c_int>,
}

/// The GNSS inputs of epoch `k` (at t = k s) for `gnss`.
fn epoch_inputs(fmu: &Fmu, gnss: Gnss, k: usize) -> EpochInputs {
    let vr = |n: &str| fmu.vr(n);
    let t = k as f64;
    let counter = k as c_int + 1;
    match gnss {
        Gnss::Off => EpochInputs::default(),
        Gnss::Pvt => {
            let names = ["gps_lat", "gps_lon", "gps_alt", "gps_vn", "gps_ve", "gps_vd"];
            let (lat, lon) = scene::geodetic_deg(t);
            EpochInputs {
                real_vr: names.iter().map(|n| vr(n)).collect(),
                real: vec![lat, lon, ALT, 0.0, SPEED, 0.0],
                int_vr: vec![vr("gps_fix")],
                int: vec![counter],
                ..EpochInputs::default()
            }
        }
        Gnss::Raw(n) => {
            let e = scene::epoch(t, n);
            let mut x =
                EpochInputs { int_vr: vec![vr("gnss_epoch")], int: vec![counter], ..Default::default() };
            for ch in 1..=CHANNELS {
                let fields = &CHANNEL_FIELDS[2..];
                x.real_vr.extend(fields.iter().map(|f| vr(&format!("sv{ch}_{f}"))));
                x.int_vr.push(vr(&format!("sv{ch}_prn")));
                x.bool_vr.push(vr(&format!("sv{ch}_valid")));
            }
            x.real = e.reals.to_vec();
            x.int.extend(e.prn);
            x.bool = e.valid.to_vec();
            x
        }
    }
}

/// What one flight cost.
struct Flight {
    /// Mean wall time of a step (set, step, get), over the whole flight.
    per_step: Duration,
    /// Median wall time of the steps that carry a GNSS epoch.
    epoch_step: Duration,
    /// The outputs at the end.
    last: Vec<f64>,
}

/// Fly the whole flight on `fmu`: initialize with the scene's parameters, then the master's
/// loop. Only the loop is timed.
fn fly(fmu: &Fmu, case: &Case, epochs: &[EpochInputs], out_vr: &[c_uint]) -> Flight {
    let inst = fmu.instantiate("master", &fmu.guid).expect("instantiate");
    assert_eq!(inst.setup(0.0), OK);
    assert_eq!(inst.enter_init(), OK);
    let (reals, ints) = scene::params(case.mode);
    let names = |p: &[(&'static str, f64)]| p.iter().map(|x| x.0).collect::<Vec<_>>();
    assert_eq!(inst.set_reals(&names(&reals), &reals.iter().map(|x| x.1).collect::<Vec<_>>()), OK);
    let int_names: Vec<&str> = ints.iter().map(|x| x.0).collect();
    assert_eq!(inst.set_ints(&int_names, &ints.iter().map(|x| x.1).collect::<Vec<_>>()), OK);
    assert_eq!(inst.exit_init(), OK);
    let (api, c) = (Api::new(fmu), inst.c);
    let imu_vr: Vec<c_uint> = IMU.iter().map(|n| fmu.vr(n)).collect();
    let imu = scene::imu();
    let mut out = vec![0.0; out_vr.len()];
    let mut epoch_steps = Vec::with_capacity(epochs.len());
    let mut worst = OK;
    let start = Instant::now();
    for (k, e) in epochs.iter().enumerate() {
        for s in 0..STEPS_PER_EPOCH {
            let t = (k * STEPS_PER_EPOCH + s) as f64 * DT;
            let t0 = (s == 0).then(Instant::now);
            // SAFETY: buffers of the lengths passed, value references of the right types.
            let status = unsafe {
                let mut st = (api.set_real)(c, imu_vr.as_ptr(), 6, imu.as_ptr());
                if s == 0 && case.gnss != Gnss::Off {
                    st = st.max((api.set_real)(c, e.real_vr.as_ptr(), e.real.len(), e.real.as_ptr()));
                    st = st.max((api.set_int)(c, e.int_vr.as_ptr(), e.int.len(), e.int.as_ptr()));
                    if !e.bool.is_empty() {
                        st = st.max((api.set_bool)(c, e.bool_vr.as_ptr(), e.bool.len(), e.bool.as_ptr()));
                    }
                }
                st = st.max((api.do_step)(c, t, DT, 1));
                st.max((api.get_real)(c, out_vr.as_ptr(), out_vr.len(), out.as_mut_ptr()))
            };
            if let Some(t0) = t0 {
                epoch_steps.push(t0.elapsed());
            }
            worst = worst.max(status);
        }
    }
    let total = start.elapsed();
    assert_eq!(worst, OK, "{}: every call of the loop succeeds", case.name);
    epoch_steps.sort();
    Flight {
        per_step: total / (epochs.len() * STEPS_PER_EPOCH) as u32,
        epoch_step: epoch_steps[epoch_steps.len() / 2],
        last: out,
    }
}

/// Build the yardstick FMU with the C compiler: the header of value references is written from
/// the variable table of the FMU under test.
fn build_yardstick(gpsins: &Fmu) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("yardstick");
    std::fs::create_dir_all(&dir).expect("yardstick build directory");
    let list = |names: &[&str]| names.iter().map(|n| gpsins.vr(n).to_string()).collect::<Vec<_>>().join(", ");
    let n_vr = gpsins.variables().iter().map(|v| v.vr).max().expect("variables") + 1;
    let header = format!(
        "#define YS_N_VR {n_vr}\n#define YS_VR_IMU {{{}}}\n#define YS_VR_INIT {{{}}}\n#define YS_VR_NAV {{{}}}\n",
        list(&IMU),
        list(&[
            "init_lat", "init_lon", "init_alt", "init_vn", "init_ve", "init_vd", "init_roll", "init_pitch",
            "init_yaw"
        ]),
        list(&STATE[..9]),
    );
    let h = dir.join("yardstick_vr.h");
    std::fs::write(&h, header).expect("write the yardstick header");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/yardstick/strapdown_fmu.c");
    let so = dir.join("strapdown_fmu.so");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&cc)
        .args(["-O2", "-shared", "-fPIC", "-Wall", "-Werror", "-include"])
        .arg(&h)
        .arg(&src)
        .arg("-o")
        .arg(&so)
        .arg("-lm")
        .status()
        .unwrap_or_else(|e| panic!("{cc}: {e}"));
    assert!(status.success(), "the yardstick FMU did not compile");
    so
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

fn us(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else is taken.
    let runs: usize = std::env::var("MASTER_RUNS").ok().and_then(|r| r.parse().ok()).unwrap_or(11).max(1);
    let gpsins = Fmu::load();
    let yardstick = Fmu::load_library(&build_yardstick(&gpsins), gpsins.xml().to_string());
    let out_vr: Vec<c_uint> = STATE.iter().chain(&FIX).map(|n| gpsins.vr(n)).collect();
    assert_eq!(out_vr.len(), 36, "the contract's 35 Real outputs and nav_isb");
    println!(
        "master's pattern: {FLIGHT_S} s flight, {} Hz IMU, 1 Hz GNSS; set IMU (+ GNSS at epochs), \
         fmi2DoStep, fmi2GetReal of {} outputs, every step; median of {runs} runs",
        (1.0 / DT).round(),
        out_vr.len()
    );
    println!(
        "{:<24} {:>12} {:>12} {:>7} {:>15} {:>15}",
        "mode", "GpsIns us", "C FMU us", "ratio", "epoch step us", "C epoch us"
    );
    // MASTER_CASE=<substring> runs only the matching rows (for a profiler).
    let only = std::env::var("MASTER_CASE").unwrap_or_default();
    // MASTER_ALONE=gpsins|yardstick flies that library alone, once per row.
    let alone = std::env::var("MASTER_ALONE").ok().filter(|w| w == "gpsins" || w == "yardstick");
    for case in CASES.iter().filter(|c| c.name.contains(only.as_str())) {
        let epochs: Vec<EpochInputs> = (0..FLIGHT_S).map(|k| epoch_inputs(&gpsins, case.gnss, k)).collect();
        let (mut ratio, mut g_step, mut y_step, mut g_epoch, mut y_epoch) =
            (vec![], vec![], vec![], vec![], vec![]);
        let mut ends = None;
        if let Some(which) = alone.as_deref() {
            // One library alone, once (for an instruction counter such as callgrind).
            let fmu = if which == "yardstick" { &yardstick } else { &gpsins };
            let f = fly(fmu, case, &epochs, &out_vr);
            println!("{:<24} {which}: {:.3} us per step", case.name, us(f.per_step));
            continue;
        }
        for _ in 0..runs {
            let y = fly(&yardstick, case, &epochs, &out_vr);
            let g = fly(&gpsins, case, &epochs, &out_vr);
            ratio.push(g.per_step.as_secs_f64() / y.per_step.as_secs_f64());
            g_step.push(us(g.per_step));
            y_step.push(us(y.per_step));
            g_epoch.push(us(g.epoch_step));
            y_epoch.push(us(y.epoch_step));
            ends = Some((g.last, y.last));
        }
        let (g, y) = ends.expect("at least one run");
        // The yardstick must navigate, or its time means nothing: after 10 minutes on exact
        // increments its position agrees with GpsIns to metres.
        let m_per_deg = 111_000.0;
        let dn = (g[0] - y[0]) * m_per_deg;
        let de = (g[1] - y[1]) * m_per_deg * LAT_DEG.to_radians().cos();
        assert!(
            dn.hypot(de) < 50.0 && (g[2] - y[2]).abs() < 50.0,
            "{}: yardstick off by {dn} / {de} m",
            case.name
        );
        assert!((y[1] - LON_DEG).abs() > 0.1, "the yardstick flew east");
        println!(
            "{:<24} {:>12.3} {:>12.3} {:>6.2}x {:>15.2} {:>15.2}",
            case.name,
            median(g_step),
            median(y_step),
            median(ratio),
            median(g_epoch),
            median(y_epoch)
        );
    }
}
