//! Criterion benchmarks of the built `gpsins.so` through its C ABI (loaded with libloading, as a
//! co-simulation master would): `fmi2DoStep` in each mode (0 INS, 1 UC, 2 LC, 3 TC with 8 and
//! 12 satellites) at 100 Hz IMU with 1 Hz raw GNSS, amortized per IMU step, the step carrying
//! the GNSS epoch, a step without GNSS, and the step as the Python harness drives it (every
//! input set and every output read at each step); and the set/get calls alone.
//!
//! `make fmu && cargo bench -p fmu-tests --bench fmi2_step` (or `GPSINS_SO=... cargo bench ...`).

// `criterion_group!` defines an undocumented public function.
#![allow(missing_docs)]

mod scene;

use criterion::{criterion_group, criterion_main, Criterion};
use fmu_tests::scene::{COUNTERS as OUT_INTS, FIX, IMU, STATE};
use fmu_tests::{Api, Fmu, Instance, OK};
use gpsins::fmi2::groups::{names_of, Group};
use gpsins::fmi2::variables::CHANNEL_FIELDS;
use gpsins::fmi2::VarType::Boolean;
use scene::{CHANNELS, DT};
use std::ffi::{c_int, c_uint, c_void};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Seconds flown before timing starts, and the length of the track the benchmark loops over
/// (restoring the FMU state saved after the warm-up, untimed, at its end).
const WARMUP_S: usize = 30;
const TRACK_S: usize = 300;
/// IMU steps per GNSS epoch (100 Hz IMU, 1 Hz GNSS).
const STEPS_PER_EPOCH: usize = 100;

/// Outputs the Python harness reads at every step (every output): the navigation state and the
/// GNSS fix.
fn out_reals() -> Vec<&'static str> {
    STATE.iter().chain(&FIX).copied().collect()
}
const OUT_BOOLS: [&str; 1] = names_of(&[Group::GnssFix], Boolean);
/// The Real fields of a channel (after `valid` and `prn`).
const CHANNEL_REALS: &[&str] = CHANNEL_FIELDS.split_at(2).1;

/// Value references and buffers of every input and output, in the harness's grouping:
/// Reals (IMU then channels), Integers (`gnss_epoch` then PRNs), Booleans (valid flags).
struct Io {
    in_real_vr: Vec<c_uint>,
    in_int_vr: Vec<c_uint>,
    in_bool_vr: Vec<c_uint>,
    in_real: Vec<f64>,
    in_int: Vec<c_int>,
    in_bool: Vec<c_int>,
    out_real_vr: Vec<c_uint>,
    out_int_vr: Vec<c_uint>,
    out_bool_vr: Vec<c_uint>,
    out_real: Vec<f64>,
    out_int: Vec<c_int>,
    out_bool: Vec<c_int>,
}

impl Io {
    fn new(fmu: &Fmu) -> Io {
        let vrs = |names: &[String]| names.iter().map(|n| fmu.vr(n)).collect::<Vec<_>>();
        let owned = |names: &[&str]| names.iter().map(|n| n.to_string()).collect::<Vec<_>>();
        let mut reals = owned(&IMU);
        let mut ints = vec!["gnss_epoch".to_string()];
        let mut bools = vec![];
        for k in 1..=CHANNELS {
            reals.extend(CHANNEL_REALS.iter().map(|f| format!("sv{k}_{f}")));
            ints.push(format!("sv{k}_prn"));
            bools.push(format!("sv{k}_valid"));
        }
        let (in_real_vr, in_int_vr, in_bool_vr) = (vrs(&reals), vrs(&ints), vrs(&bools));
        let (out_real_vr, out_int_vr, out_bool_vr) =
            (vrs(&owned(&out_reals())), vrs(&owned(&OUT_INTS)), vrs(&owned(&OUT_BOOLS)));
        Io {
            in_real: vec![0.0; in_real_vr.len()],
            in_int: vec![0; in_int_vr.len()],
            in_bool: vec![0; in_bool_vr.len()],
            out_real: vec![0.0; out_real_vr.len()],
            out_int: vec![0; out_int_vr.len()],
            out_bool: vec![0; out_bool_vr.len()],
            in_real_vr,
            in_int_vr,
            in_bool_vr,
            out_real_vr,
            out_int_vr,
            out_bool_vr,
        }
    }

    /// Put epoch `counter`'s channels into the input buffers.
    fn load_epoch(&mut self, e: &scene::Epoch, counter: i32) {
        self.in_real[IMU.len()..].copy_from_slice(&e.reals);
        self.in_int[0] = counter;
        self.in_int[1..].copy_from_slice(&e.prn);
        self.in_bool.copy_from_slice(&e.valid);
    }
}

/// One initialized instance flying the scene, with its FMU state after the warm-up.
struct Bench<'a> {
    inst: Instance<'a>,
    api: Api,
    io: Io,
    epochs: Vec<scene::Epoch>,
    saved: *mut c_void,
    t_saved: f64,
}

impl<'a> Bench<'a> {
    fn new(fmu: &'a Fmu, mode: i32, sats: usize) -> Bench<'a> {
        let inst = fmu.instantiate("bench", &fmu.guid).expect("instantiate");
        assert_eq!(inst.setup(0.0), OK);
        assert_eq!(inst.enter_init(), OK);
        let (reals, ints) = scene::params(mode);
        let names = |p: &[(&'static str, f64)]| p.iter().map(|x| x.0).collect::<Vec<_>>();
        assert_eq!(inst.set_reals(&names(&reals), &reals.iter().map(|x| x.1).collect::<Vec<_>>()), OK);
        let int_names: Vec<&str> = ints.iter().map(|x| x.0).collect();
        assert_eq!(inst.set_ints(&int_names, &ints.iter().map(|x| x.1).collect::<Vec<_>>()), OK);
        assert_eq!(inst.exit_init(), OK);
        let mut io = Io::new(fmu);
        io.in_real[..IMU.len()].copy_from_slice(&scene::imu());
        let mut b = Bench {
            api: Api::new(fmu),
            inst,
            io,
            epochs: (0..WARMUP_S + TRACK_S).map(|k| scene::epoch(k as f64, sats)).collect(),
            saved: std::ptr::null_mut(),
            t_saved: 0.0,
        };
        let mut t = 0.0;
        for k in 0..WARMUP_S {
            for s in 0..STEPS_PER_EPOCH {
                assert_eq!(b.harness_step(t, (s == 0).then_some(k)), OK, "t = {t}");
                t = (k * STEPS_PER_EPOCH + s + 1) as f64 * DT;
            }
        }
        let meas = |name: &str| b.io.out_int[OUT_INTS.iter().position(|n| *n == name).unwrap()];
        assert_eq!(meas("meas_rejected"), 0, "mode {mode}: the scene's measurements are exact");
        assert!(mode == 0 || meas("meas_accepted") > 0, "mode {mode}: GNSS is fused");
        assert_eq!(b.io.out_bool[0], 1, "mode {mode}: the GNSS-only fix is computed");
        // SAFETY: a fresh state slot for this instance.
        assert_eq!(unsafe { (b.api.get_state)(b.inst.c, &mut b.saved) }, OK);
        b.t_saved = t;
        b.epochs.drain(..WARMUP_S);
        b
    }

    /// Back to the state after the warm-up.
    fn rewind(&mut self) {
        // SAFETY: `saved` is this instance's state.
        assert_eq!(unsafe { (self.api.set_state)(self.inst.c, self.saved) }, OK);
    }

    /// Time of step `s` of track epoch `k`.
    fn time(&self, k: usize, s: usize) -> f64 {
        self.t_saved + (k * STEPS_PER_EPOCH + s) as f64 * DT
    }

    /// Set the inputs a minimal master sets: the IMU, and the channels when `epoch` is new.
    fn set_inputs(&mut self, epoch: Option<usize>) {
        let (api, c, io) = (self.api, self.inst.c, &mut self.io);
        // SAFETY: buffers of the lengths passed, value references of the right types.
        unsafe {
            if let Some(k) = epoch {
                io.load_epoch(&self.epochs[k], (WARMUP_S + k + 1) as i32);
                (api.set_real)(c, io.in_real_vr.as_ptr(), io.in_real.len(), io.in_real.as_ptr());
                (api.set_int)(c, io.in_int_vr.as_ptr(), io.in_int.len(), io.in_int.as_ptr());
                (api.set_bool)(c, io.in_bool_vr.as_ptr(), io.in_bool.len(), io.in_bool.as_ptr());
            } else {
                (api.set_real)(c, io.in_real_vr.as_ptr(), IMU.len(), io.in_real.as_ptr());
            }
        }
    }

    fn do_step(&self, t: f64) -> c_int {
        // SAFETY: an initialized instance at time t.
        black_box(unsafe { (self.api.do_step)(self.inst.c, t, DT, 1) })
    }

    /// Every input set (held between epochs), one step, every output read: the harness's
    /// per-step pattern. `epoch` (an index into the warm-up's epochs before the track exists,
    /// then into the track) is new at this step.
    fn harness_step(&mut self, t: f64, epoch: Option<usize>) -> c_int {
        if let Some(k) = epoch {
            let counter = if self.saved.is_null() { k + 1 } else { WARMUP_S + k + 1 };
            self.io.load_epoch(&self.epochs[k], counter as i32);
        }
        self.set_all();
        let s = self.do_step(t);
        self.get_all();
        s
    }

    fn set_all(&self) {
        let (api, c, io) = (self.api, self.inst.c, &self.io);
        // SAFETY: buffers of the lengths passed, value references of the right types.
        unsafe {
            (api.set_real)(c, io.in_real_vr.as_ptr(), io.in_real.len(), io.in_real.as_ptr());
            (api.set_int)(c, io.in_int_vr.as_ptr(), io.in_int.len(), io.in_int.as_ptr());
            (api.set_bool)(c, io.in_bool_vr.as_ptr(), io.in_bool.len(), io.in_bool.as_ptr());
        }
    }

    fn get_all(&mut self) {
        let (api, c, io) = (self.api, self.inst.c, &mut self.io);
        // SAFETY: buffers of the lengths passed, value references of the right types.
        unsafe {
            (api.get_real)(c, io.out_real_vr.as_ptr(), io.out_real.len(), io.out_real.as_mut_ptr());
            (api.get_int)(c, io.out_int_vr.as_ptr(), io.out_int.len(), io.out_int.as_mut_ptr());
            (api.get_bool)(c, io.out_bool_vr.as_ptr(), io.out_bool.len(), io.out_bool.as_mut_ptr());
        }
    }

    /// Time `iters` iterations of `pick` along the track.
    fn run(&mut self, pick: Pick, iters: u64) -> Duration {
        self.rewind();
        let (mut k, mut done, mut total, mut worst) = (0, 0, Duration::ZERO, OK);
        while done < iters {
            if k == self.epochs.len() {
                self.rewind();
                k = 0;
            }
            match pick {
                Pick::Amortized | Pick::Harness => {
                    let t0 = Instant::now();
                    for s in 0..STEPS_PER_EPOCH {
                        let epoch = (s == 0).then_some(k);
                        let status = if let Pick::Harness = pick {
                            self.harness_step(self.time(k, s), epoch)
                        } else {
                            self.set_inputs(epoch);
                            self.do_step(self.time(k, s))
                        };
                        worst = worst.max(status);
                    }
                    total += t0.elapsed();
                    done += STEPS_PER_EPOCH as u64;
                }
                Pick::EpochStep => {
                    self.set_inputs(Some(k));
                    let t0 = Instant::now();
                    worst = worst.max(self.do_step(self.time(k, 0)));
                    total += t0.elapsed();
                    done += 1;
                    for s in 1..STEPS_PER_EPOCH {
                        self.set_inputs(None);
                        self.do_step(self.time(k, s));
                    }
                }
                Pick::ImuStep => {
                    self.set_inputs(Some(k));
                    self.do_step(self.time(k, 0));
                    let n = (iters - done).min(STEPS_PER_EPOCH as u64 - 1) as usize;
                    let t0 = Instant::now();
                    for s in 1..=n {
                        self.set_inputs(None);
                        worst = worst.max(self.do_step(self.time(k, s)));
                    }
                    total += t0.elapsed();
                    done += n as u64;
                    for s in n + 1..STEPS_PER_EPOCH {
                        self.set_inputs(None);
                        self.do_step(self.time(k, s));
                    }
                }
            }
            k += 1;
        }
        assert_eq!(worst, OK, "every timed fmi2DoStep succeeds");
        total.mul_f64(iters as f64 / done as f64)
    }
}

impl Drop for Bench<'_> {
    fn drop(&mut self) {
        // SAFETY: the state this instance returned.
        unsafe { (self.api.free_state)(self.inst.c, &mut self.saved) };
    }
}

/// Which steps a benchmark times.
#[derive(Clone, Copy)]
enum Pick {
    /// IMU set at every step, the channels at each epoch, fmi2DoStep; per IMU step.
    Amortized,
    /// fmi2DoStep of the step carrying the epoch.
    EpochStep,
    /// IMU set and fmi2DoStep of a step without GNSS.
    ImuStep,
    /// Every input set, fmi2DoStep, every output read, at every step; per IMU step.
    Harness,
}

fn steps(c: &mut Criterion) {
    let fmu = Fmu::load();
    for (name, mode, sats) in [("ins", 0, 8), ("uc", 1, 8), ("lc", 2, 8), ("tc", 3, 8), ("tc12", 3, 12)] {
        let mut b = Bench::new(&fmu, mode, sats);
        let mut g = c.benchmark_group(format!("fmi2/{name}"));
        // The epoch-step benchmark runs 99 untimed steps per timed one: keep its wall time short.
        g.measurement_time(Duration::from_secs(2)).sample_size(50);
        for (what, pick) in [
            ("amortized", Pick::Amortized),
            ("epoch_step", Pick::EpochStep),
            ("imu_step", Pick::ImuStep),
            ("harness_pattern", Pick::Harness),
        ] {
            g.bench_function(what, |bench| bench.iter_custom(|iters| b.run(pick, iters)));
        }
        g.finish();
    }
}

/// The set and get calls of one harness step alone (loosely coupled instance).
fn io(c: &mut Criterion) {
    let fmu = Fmu::load();
    let mut b = Bench::new(&fmu, 2, 8);
    let mut g = c.benchmark_group("fmi2_io");
    g.bench_function("set_imu", |bench| bench.iter(|| b.set_inputs(None)));
    g.bench_function("set_all_inputs", |bench| bench.iter(|| b.set_all()));
    g.bench_function("get_all_outputs", |bench| bench.iter(|| b.get_all()));
    g.finish();
}

criterion_group! {
    name = benches;
    // Short defaults for a 2-core machine; `-- --measurement-time 10` for steadier figures.
    config = Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    targets = steps, io
}
criterion_main!(benches);
