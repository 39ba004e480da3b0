//! FMI 2.0 co-simulation compliance through the C ABI: the standard's state machine (every
//! call in every state), NULL pointers, unknown value references, outputs and fixed parameters
//! set, bad step sizes and communication points, instantiation arguments (GUID, type, name,
//! callbacks, resource location), fmi2Reset and the Error state, and logging (categories and
//! `%` escaping).
//!
//! Every case runs in its own process (this binary re-executed with one case selected), so a
//! crash of the FMU fails that case instead of the whole run.

use fmu_tests::{
    case_done_marker, child_case, run_cases_isolated, CallbackMode, Fmu, Instance, Options, ERROR, FATAL,
    MODEL_EXCHANGE, OK, TERMINATED, WARNING,
};
use std::ffi::{c_char, c_int, c_uint, c_void};
use std::ptr::{null, null_mut};

const DT: f64 = 0.01;
const ENTRY: &str = "zz_child_entry";

// ---------------------------------------------------------------------------------------------
// The state machine matrix.

/// The states a host can bring an instance into.
const STATES: [&str; 5] = ["instantiated", "initialization", "step_complete", "terminated", "error"];

/// What the standard says about a call in a state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Expect {
    /// Allowed: fmi2OK.
    Ok,
    /// Not allowed: fmi2Error (with a message), never a crash.
    Err,
    /// The standard leaves room: any status but fmi2Fatal, never a crash.
    Any,
}

/// The calls of the matrix and the states in which the standard allows them
/// (FMI 2.0.4, section 4.2.4, co-simulation calling sequence).
fn expectation(call: &str, state: &str) -> Expect {
    use Expect::*;
    let is = |allowed: &[&str]| if allowed.contains(&state) { Ok } else { Err };
    match call {
        "setup_experiment" | "enter_initialization" => is(&["instantiated"]),
        "exit_initialization" => is(&["initialization"]),
        "do_step" | "terminate" => is(&["step_complete"]),
        "reset" | "set_debug_logging" => Ok,
        "get_real" | "get_integer" | "get_boolean" => {
            is(&["initialization", "step_complete", "terminated", "error"])
        }
        // Inputs in Instantiated: the standard's footnote covers variables with initial=exact or
        // approx, which inputs do not declare; either answer is acceptable there.
        "set_real_input" | "set_integer_input" | "set_boolean_input" if state == "instantiated" => Any,
        "set_real_input" | "set_integer_input" | "set_boolean_input" => {
            is(&["initialization", "step_complete"])
        }
        "set_fixed_parameter" => is(&["instantiated", "initialization"]),
        "set_tunable_parameter" => is(&["instantiated", "initialization", "step_complete"]),
        // FMU state functions: everywhere except start/end; in Error, the FMI 2.0 table and
        // common importers differ, so only "no crash" is required there.
        "get_fmu_state" | "set_fmu_state" | "serialize_fmu_state" if state == "error" => Any,
        "get_fmu_state" | "set_fmu_state" | "serialize_fmu_state" => Ok,
        // Status queries belong to the stepping states and Terminated.
        "get_real_status" | "get_boolean_status" if state == "error" => Any,
        "get_real_status" | "get_boolean_status" => is(&["step_complete", "terminated"]),
        // Never available in this FMU (no asynchronous step, no derivatives).
        "cancel_step"
        | "get_directional_derivative"
        | "set_real_input_derivatives"
        | "get_real_output_derivatives" => Err,
        other => panic!("unknown call {other}"),
    }
}

const CALLS: [&str; 24] = [
    "setup_experiment",
    "enter_initialization",
    "exit_initialization",
    "do_step",
    "terminate",
    "reset",
    "set_debug_logging",
    "get_real",
    "get_integer",
    "get_boolean",
    "set_real_input",
    "set_integer_input",
    "set_boolean_input",
    "set_fixed_parameter",
    "set_tunable_parameter",
    "get_fmu_state",
    "set_fmu_state",
    "serialize_fmu_state",
    "get_real_status",
    "get_boolean_status",
    "cancel_step",
    "get_directional_derivative",
    "set_real_input_derivatives",
    "get_real_output_derivatives",
];

/// A normal instantiation.
fn fresh<'a>(fmu: &'a Fmu, name: &str) -> Instance<'a> {
    fmu.instantiate(name, &fmu.guid).expect("instantiate")
}

/// Bring `i` into `state`; returns the FMU's time then.
fn bring_to(i: &Instance, state: &str) -> f64 {
    match state {
        "instantiated" => 0.0,
        "initialization" => {
            assert_eq!(i.setup(0.0), OK);
            assert_eq!(i.enter_init(), OK);
            0.0
        }
        "step_complete" | "terminated" | "error" => {
            assert_eq!(i.setup(0.0), OK);
            assert_eq!(i.enter_init(), OK);
            assert_eq!(i.exit_init(), OK);
            assert_eq!(i.step(0.0, DT), OK);
            if state == "terminated" {
                assert_eq!(i.terminate(), OK);
            }
            if state == "error" {
                assert_eq!(i.step(DT, -1.0), ERROR, "a negative step is an error");
            }
            DT
        }
        other => panic!("unknown state {other}"),
    }
}

/// Make one call of the matrix.
fn call(i: &Instance, name: &str, t: f64, saved: *mut c_void) -> c_int {
    let fmu = i.fmu();
    let c = i.c;
    match name {
        "setup_experiment" => i.setup(0.0),
        "enter_initialization" => i.enter_init(),
        "exit_initialization" => i.exit_init(),
        "do_step" => i.step(t, DT),
        "terminate" => i.terminate(),
        "reset" => i.reset(),
        "set_debug_logging" => i.set_debug_logging(true, &["logEvents"]),
        "get_real" => i.get_reals(&["nav_lat"]).0,
        "get_integer" => i.get_ints(&["nav_status"]).0,
        "get_boolean" => i.get_bool_vrs(&[fmu.vr("gnss_valid")]).0,
        "set_real_input" => i.set_reals(&["imu_dvel_z"], &[-0.098]),
        "set_integer_input" => i.set_ints(&["gps_fix"], &[0]),
        "set_boolean_input" => i.set_bools(&["zupt"], &[false]),
        "set_fixed_parameter" => i.set_reals(&["init_lat"], &[10.0]),
        "set_tunable_parameter" => i.set_reals(&["gate_sigma"], &[4.0]),
        "get_fmu_state" => {
            let mut s = null_mut();
            let r = i.get_state(&mut s);
            if !s.is_null() {
                i.free_state(&mut s);
            }
            r
        }
        "set_fmu_state" => i.set_state(saved),
        "serialize_fmu_state" => i.serialize(saved).0,
        "get_real_status" => i.last_successful_time().0,
        "get_boolean_status" => {
            type F = unsafe extern "C" fn(*mut c_void, c_int, *mut c_int) -> c_int;
            let mut b = -1;
            unsafe { fmu.sym::<F>("fmi2GetBooleanStatus")(c, TERMINATED, &mut b) }
        }
        "cancel_step" => i.call0("fmi2CancelStep"),
        "get_directional_derivative" => {
            type F = unsafe extern "C" fn(
                *mut c_void,
                *const c_uint,
                usize,
                *const c_uint,
                usize,
                *const f64,
                *mut f64,
            ) -> c_int;
            let (u, k, dv) = ([fmu.vr("nav_lat")], [fmu.vr("imu_dvel_x")], [1.0]);
            let mut out = [0.0];
            unsafe {
                fmu.sym::<F>("fmi2GetDirectionalDerivative")(
                    c,
                    u.as_ptr(),
                    1,
                    k.as_ptr(),
                    1,
                    dv.as_ptr(),
                    out.as_mut_ptr(),
                )
            }
        }
        "set_real_input_derivatives" => {
            type F =
                unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *const c_int, *const f64) -> c_int;
            let (vr, order, v) = ([fmu.vr("imu_dvel_x")], [1], [0.5]);
            unsafe {
                fmu.sym::<F>("fmi2SetRealInputDerivatives")(c, vr.as_ptr(), 1, order.as_ptr(), v.as_ptr())
            }
        }
        "get_real_output_derivatives" => {
            type F = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *const c_int, *mut f64) -> c_int;
            let (vr, order) = ([fmu.vr("nav_lat")], [1]);
            let mut v = [0.0];
            unsafe {
                fmu.sym::<F>("fmi2GetRealOutputDerivatives")(
                    c,
                    vr.as_ptr(),
                    1,
                    order.as_ptr(),
                    v.as_mut_ptr(),
                )
            }
        }
        other => panic!("unknown call {other}"),
    }
}

/// After an fmi2Error the standard allows reset: the instance must then run normally again.
fn assert_recovers(i: &Instance) {
    assert_eq!(i.reset(), OK, "fmi2Reset after an error");
    assert_eq!(i.setup(0.0), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    assert_eq!(i.step(0.0, DT), OK);
    let (s, v) = i.get_reals(&["nav_lat", "nav_alt"]);
    assert_eq!(s, OK);
    assert!(v.iter().all(|x| x.is_finite()));
}

fn matrix_case(state: &str, name: &str) {
    let fmu = Fmu::load();
    let i = fresh(&fmu, "matrix");
    // A state of this instance to restore or serialize, taken before anything else.
    let mut saved = null_mut();
    assert_eq!(i.get_state(&mut saved), OK);
    let t = bring_to(&i, state);
    let before = i.messages().len();
    let status = call(&i, name, t, saved);
    let new: Vec<_> = i.messages()[before..].to_vec();
    let expect = expectation(name, state);
    assert_ne!(status, FATAL, "{name} in {state}: fmi2Fatal");
    match expect {
        Expect::Ok => {
            assert_eq!(status, OK, "{name} in {state} is allowed: {new:?}");
            assert!(new.iter().all(|(s, _, _)| *s < ERROR), "{name} in {state} logged an error: {new:?}");
        }
        Expect::Err => {
            assert_eq!(status, ERROR, "{name} in {state} is not allowed");
            assert!(
                new.iter().any(|(s, c, m)| *s == ERROR && c == "logStatusError" && !m.is_empty()),
                "{name} in {state}: no error message: {new:?}"
            );
            if name != "reset" {
                // Once in Error, only reads, reset and free are allowed.
                assert_eq!(i.step(t, DT), ERROR, "{name} in {state}: a step after fmi2Error");
                assert_eq!(i.set_reals(&["imu_dvel_z"], &[0.0]), ERROR, "set after fmi2Error");
                assert_eq!(i.get_reals(&["nav_lat"]).0, OK, "get after fmi2Error");
            }
            assert_recovers(&i);
        }
        Expect::Any => {}
    }
    if expect != Expect::Err && status == OK {
        // An allowed call leaves a working instance behind.
        assert_ne!(i.reset(), FATAL);
        assert_recovers(&i);
    }
    assert_eq!(i.free_state(&mut saved), OK);
}

#[test]
fn state_machine_every_call_in_every_state() {
    let cases: Vec<String> =
        STATES.iter().flat_map(|s| CALLS.iter().map(move |c| format!("matrix/{s}/{c}"))).collect();
    run_cases_isolated(ENTRY, &cases);
}

// ---------------------------------------------------------------------------------------------
// The Error state and fmi2Reset.

fn after_error_only_get_reset_free() {
    let fmu = Fmu::load();
    let i = fresh(&fmu, "after-error");
    bring_to(&i, "error");
    for (what, s) in [
        ("fmi2DoStep", i.step(DT, DT)),
        ("fmi2SetReal", i.set_reals(&["imu_dvel_z"], &[-0.098])),
        ("fmi2SetInteger", i.set_ints(&["gps_fix"], &[1])),
        ("fmi2SetBoolean", i.set_bools(&["zupt"], &[true])),
        ("fmi2SetupExperiment", i.setup(0.0)),
        ("fmi2EnterInitializationMode", i.enter_init()),
        ("fmi2ExitInitializationMode", i.exit_init()),
        ("fmi2Terminate", i.terminate()),
    ] {
        assert_eq!(s, ERROR, "{what} after fmi2Error");
    }
    assert_eq!(i.get_reals(&["nav_lat", "nav_alt"]).0, OK);
    assert_eq!(i.get_ints(&["nav_status"]).0, OK);
    assert_eq!(i.get_bool_vrs(&[fmu.vr("gnss_valid")]).0, OK);
    assert_recovers(&i);
    // fmi2FreeInstance in Error: the drop; a second instance in Error is freed right away.
    let j = fresh(&fmu, "free-in-error");
    bring_to(&j, "error");
    drop(j);
}

/// A run that moves every counter: loosely coupled with fixes, one refused IMU sample.
fn busy_run(i: &Instance, t0: f64, steps: usize) -> f64 {
    let mut t = t0;
    for k in 0..steps {
        let mut dv = -9.80 * DT;
        if k == 7 {
            dv = f64::NAN;
        }
        i.set_reals(&["imu_dvel_x", "imu_dvel_y", "imu_dvel_z"], &[0.0, 0.0, dv]);
        if k % 10 == 0 {
            i.set_reals(
                &["gps_lat", "gps_lon", "gps_alt", "gps_vn", "gps_ve", "gps_vd"],
                &[45.0, 7.0, 300.0, 0.0, 0.0, 0.0],
            );
            i.set_ints(&["gps_fix"], &[(k / 10 + 1) as c_int]);
        }
        let s = i.step(t, DT);
        assert!(s == OK || s == WARNING, "step {k}: {s}");
        t += DT;
    }
    t
}

fn reset_returns_to_instantiated_with_time_and_counters_reset() {
    let fmu = Fmu::load();
    let i = fresh(&fmu, "reset");
    assert_eq!(i.setup(100.0), OK);
    assert_eq!(i.enter_init(), OK);
    i.set_reals(&["init_lat", "init_lon", "init_alt"], &[45.0, 7.0, 300.0]);
    i.set_ints(&["mode"], &[2]);
    assert_eq!(i.exit_init(), OK);
    let t = busy_run(&i, 100.0, 120);
    let (_, c) = i.get_ints(&["meas_accepted", "imu_refused"]);
    assert!(c[0] > 0 && c[1] == 1, "the run moved the counters: {c:?}");
    assert!((i.last_successful_time().1 - t).abs() < 1e-9);

    assert_eq!(i.reset(), OK);
    // Instantiated again: reading is not allowed yet, setting up is.
    assert_eq!(i.get_reals(&["nav_lat"]).0, ERROR, "fmi2GetReal in Instantiated after reset");
    assert_eq!(i.reset(), OK);
    assert_eq!(i.setup(0.0), OK, "fmi2SetupExperiment is allowed after reset");
    assert_eq!(i.enter_init(), OK);
    // Parameters are back at their start values.
    let (_, p) = i.get_reals(&["init_lat", "init_lon", "init_alt"]);
    assert_eq!(p, vec![0.0, 0.0, 0.0], "parameters back at start");
    assert_eq!(i.get_ints(&["mode"]).1, vec![0]);
    assert_eq!(i.exit_init(), OK);
    let (_, c) = i.get_ints(&["meas_accepted", "meas_rejected", "imu_refused", "nav_status"]);
    assert_eq!(&c[..3], &[0, 0, 0], "counters back at zero");
    assert_eq!(i.last_successful_time(), (OK, 0.0), "time back at the start");
    assert_eq!(i.step(t, DT), ERROR, "the old time is gone");
    assert_eq!(i.reset(), OK);

    // A reset instance runs exactly like a fresh one.
    let run = |j: &Instance| {
        assert_eq!(j.setup(0.0), OK);
        assert_eq!(j.enter_init(), OK);
        j.set_reals(&["init_lat", "init_lon", "init_alt"], &[45.0, 7.0, 300.0]);
        j.set_ints(&["mode"], &[2]);
        assert_eq!(j.exit_init(), OK);
        busy_run(j, 0.0, 60);
        let names = ["nav_lat", "nav_lon", "nav_alt", "nav_vn", "nav_vd", "nav_sd_n", "nav_yaw"];
        let v = j.get_reals(&names).1;
        let c = j.get_ints(&["meas_accepted", "meas_rejected", "imu_refused"]).1;
        (v.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), c)
    };
    let again = run(&i);
    let j = fresh(&fmu, "fresh");
    assert_eq!(again, run(&j), "reset instance == fresh instance, bit for bit");
}

// ---------------------------------------------------------------------------------------------
// NULL pointers.

fn null_component_everywhere() {
    let fmu = Fmu::load();
    let n = null_mut::<c_void>();
    type C0 = unsafe extern "C" fn(*mut c_void) -> c_int;
    for f in [
        "fmi2EnterInitializationMode",
        "fmi2ExitInitializationMode",
        "fmi2Terminate",
        "fmi2Reset",
        "fmi2CancelStep",
    ] {
        assert_eq!(unsafe { fmu.sym::<C0>(f)(n) }, ERROR, "{f}(NULL)");
    }
    unsafe {
        fmu.sym::<unsafe extern "C" fn(*mut c_void)>("fmi2FreeInstance")(n);
        type Setup = unsafe extern "C" fn(*mut c_void, c_int, f64, f64, c_int, f64) -> c_int;
        assert_eq!(fmu.sym::<Setup>("fmi2SetupExperiment")(n, 0, 0.0, 0.0, 0, 0.0), ERROR);
        type Step = unsafe extern "C" fn(*mut c_void, f64, f64, c_int) -> c_int;
        assert_eq!(fmu.sym::<Step>("fmi2DoStep")(n, 0.0, DT, 1), ERROR);
        type Log = unsafe extern "C" fn(*mut c_void, c_int, usize, *const *const c_char) -> c_int;
        assert_eq!(fmu.sym::<Log>("fmi2SetDebugLogging")(n, 1, 0, null()), ERROR);
        let vr = [0u32];
        let mut r = [0.0f64];
        let mut k = [0 as c_int];
        type GR = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *mut f64) -> c_int;
        type GI = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *mut c_int) -> c_int;
        type GS = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *mut *const c_char) -> c_int;
        assert_eq!(fmu.sym::<GR>("fmi2GetReal")(n, vr.as_ptr(), 1, r.as_mut_ptr()), ERROR);
        assert_eq!(fmu.sym::<GI>("fmi2GetInteger")(n, vr.as_ptr(), 1, k.as_mut_ptr()), ERROR);
        assert_eq!(fmu.sym::<GI>("fmi2GetBoolean")(n, vr.as_ptr(), 1, k.as_mut_ptr()), ERROR);
        let mut s = [null::<c_char>()];
        assert_eq!(fmu.sym::<GS>("fmi2GetString")(n, vr.as_ptr(), 1, s.as_mut_ptr()), ERROR);
        type SR = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *const f64) -> c_int;
        type SI = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *const c_int) -> c_int;
        type SS = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *const *const c_char) -> c_int;
        assert_eq!(fmu.sym::<SR>("fmi2SetReal")(n, vr.as_ptr(), 1, r.as_ptr()), ERROR);
        assert_eq!(fmu.sym::<SI>("fmi2SetInteger")(n, vr.as_ptr(), 1, k.as_ptr()), ERROR);
        assert_eq!(fmu.sym::<SI>("fmi2SetBoolean")(n, vr.as_ptr(), 1, k.as_ptr()), ERROR);
        assert_eq!(fmu.sym::<SS>("fmi2SetString")(n, vr.as_ptr(), 1, s.as_ptr()), ERROR);
        type GSt = unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int;
        type SSt = unsafe extern "C" fn(*mut c_void, *mut c_void) -> c_int;
        let mut st = null_mut();
        assert_eq!(fmu.sym::<GSt>("fmi2GetFMUstate")(n, &mut st), ERROR);
        assert_eq!(fmu.sym::<SSt>("fmi2SetFMUstate")(n, st), ERROR);
        assert_eq!(fmu.sym::<GSt>("fmi2FreeFMUstate")(n, &mut st), ERROR);
        type Size = unsafe extern "C" fn(*mut c_void, *mut c_void, *mut usize) -> c_int;
        let mut size = 0;
        assert_eq!(fmu.sym::<Size>("fmi2SerializedFMUstateSize")(n, st, &mut size), ERROR);
        type Ser = unsafe extern "C" fn(*mut c_void, *mut c_void, *mut c_char, usize) -> c_int;
        let mut buf = [0 as c_char; 8];
        assert_eq!(fmu.sym::<Ser>("fmi2SerializeFMUstate")(n, st, buf.as_mut_ptr(), 8), ERROR);
        type De = unsafe extern "C" fn(*mut c_void, *const c_char, usize, *mut *mut c_void) -> c_int;
        assert_eq!(fmu.sym::<De>("fmi2DeSerializeFMUstate")(n, buf.as_ptr(), 8, &mut st), ERROR);
        type RS = unsafe extern "C" fn(*mut c_void, c_int, *mut f64) -> c_int;
        let mut t = 0.0;
        assert_eq!(fmu.sym::<RS>("fmi2GetRealStatus")(n, 2, &mut t), ERROR);
        type BS = unsafe extern "C" fn(*mut c_void, c_int, *mut c_int) -> c_int;
        let mut b = 0;
        assert_eq!(fmu.sym::<BS>("fmi2GetBooleanStatus")(n, 3, &mut b), ERROR);
        assert_eq!(fmu.sym::<BS>("fmi2GetIntegerStatus")(n, 0, &mut b), ERROR);
        assert_eq!(fmu.sym::<BS>("fmi2GetStatus")(n, 0, &mut b), ERROR);
        type SSs = unsafe extern "C" fn(*mut c_void, c_int, *mut *const c_char) -> c_int;
        assert_eq!(fmu.sym::<SSs>("fmi2GetStringStatus")(n, 1, s.as_mut_ptr()), ERROR);
        type V = unsafe extern "C" fn() -> *const c_char;
        let txt = |f: &str| std::ffi::CStr::from_ptr(fmu.sym::<V>(f)()).to_str().unwrap().to_string();
        assert_eq!(txt("fmi2GetVersion"), "2.0");
        assert_eq!(txt("fmi2GetTypesPlatform"), "default");
    }
}

/// A stepping instance for the pointer cases.
fn stepping(fmu: &Fmu) -> Instance<'_> {
    let i = fresh(fmu, "pointers");
    bring_to(&i, "step_complete");
    i
}

fn null_arrays_with_values() {
    let fmu = Fmu::load();
    type GR = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *mut c_void) -> c_int;
    type SR = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *const c_void) -> c_int;
    let real = [fmu.vr("nav_lat")];
    let int = [fmu.vr("nav_status")];
    let boolean = [fmu.vr("gnss_valid")];
    let input = [fmu.vr("imu_dvel_x")];
    let int_in = [fmu.vr("gps_fix")];
    let bool_in = [fmu.vr("zupt")];
    let mut space = [0u64; 4];
    let buf = space.as_mut_ptr() as *mut c_void;
    for (f, vr) in [("fmi2GetReal", real), ("fmi2GetInteger", int), ("fmi2GetBoolean", boolean)] {
        // NULL value-reference array, NULL value array, each with n = 1.
        let i = stepping(&fmu);
        assert_eq!(unsafe { fmu.sym::<GR>(f)(i.c, null(), 1, buf) }, ERROR, "{f}: vr NULL");
        assert!(i.logged(&[f, "NULL"]), "{f}: message names the NULL array");
        let i = stepping(&fmu);
        assert_eq!(unsafe { fmu.sym::<GR>(f)(i.c, vr.as_ptr(), 1, null_mut()) }, ERROR, "{f}: value NULL");
        // n = 0 with NULL arrays is a valid empty call.
        let i = stepping(&fmu);
        assert_eq!(unsafe { fmu.sym::<GR>(f)(i.c, null(), 0, null_mut()) }, OK, "{f}: n = 0");
    }
    for (f, vr) in [("fmi2SetReal", input), ("fmi2SetInteger", int_in), ("fmi2SetBoolean", bool_in)] {
        let i = stepping(&fmu);
        assert_eq!(unsafe { fmu.sym::<SR>(f)(i.c, null(), 1, buf) }, ERROR, "{f}: vr NULL");
        let i = stepping(&fmu);
        assert_eq!(unsafe { fmu.sym::<SR>(f)(i.c, vr.as_ptr(), 1, null()) }, ERROR, "{f}: value NULL");
        let i = stepping(&fmu);
        assert_eq!(unsafe { fmu.sym::<SR>(f)(i.c, null(), 0, null()) }, OK, "{f}: n = 0");
    }
    for f in ["fmi2GetString", "fmi2SetString"] {
        let i = stepping(&fmu);
        assert_eq!(unsafe { fmu.sym::<GR>(f)(i.c, null(), 1, buf) }, ERROR, "{f}: vr NULL");
        let i = stepping(&fmu);
        assert_eq!(unsafe { fmu.sym::<GR>(f)(i.c, null(), 0, null_mut()) }, OK, "{f}: n = 0");
    }
    // Status queries with a NULL result pointer.
    type RS = unsafe extern "C" fn(*mut c_void, c_int, *mut c_void) -> c_int;
    for (f, kind) in [("fmi2GetRealStatus", 2), ("fmi2GetBooleanStatus", 3)] {
        let i = stepping(&fmu);
        assert_eq!(unsafe { fmu.sym::<RS>(f)(i.c, kind, null_mut()) }, ERROR, "{f}: NULL value");
    }
    // fmi2SetDebugLogging: NULL category array with n > 0, a NULL entry, non-UTF-8 entry.
    type Log = unsafe extern "C" fn(*mut c_void, c_int, usize, *const *const c_char) -> c_int;
    let i = stepping(&fmu);
    assert_eq!(unsafe { fmu.sym::<Log>("fmi2SetDebugLogging")(i.c, 1, 2, null()) }, ERROR);
    let i = stepping(&fmu);
    let cats = [c"logEvents".as_ptr(), null()];
    assert_eq!(unsafe { fmu.sym::<Log>("fmi2SetDebugLogging")(i.c, 1, 2, cats.as_ptr()) }, ERROR);
    let i = stepping(&fmu);
    let odd = [c"log\xff\xfe".as_ptr()];
    assert_eq!(unsafe { fmu.sym::<Log>("fmi2SetDebugLogging")(i.c, 1, 1, odd.as_ptr()) }, ERROR);
}

fn null_state_pointers() {
    let fmu = Fmu::load();
    type GSt = unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int;
    type Size = unsafe extern "C" fn(*mut c_void, *mut c_void, *mut usize) -> c_int;
    type Ser = unsafe extern "C" fn(*mut c_void, *mut c_void, *mut c_char, usize) -> c_int;
    type De = unsafe extern "C" fn(*mut c_void, *const c_char, usize, *mut *mut c_void) -> c_int;
    let i = stepping(&fmu);
    assert_eq!(unsafe { fmu.sym::<GSt>("fmi2GetFMUstate")(i.c, null_mut()) }, ERROR, "get: NULL slot");
    let i = stepping(&fmu);
    assert_eq!(i.set_state(null_mut()), ERROR, "set: NULL state");
    // Freeing through a NULL slot, or a slot holding NULL, is ignored.
    let i = stepping(&fmu);
    assert_eq!(unsafe { fmu.sym::<GSt>("fmi2FreeFMUstate")(i.c, null_mut()) }, OK, "free: NULL slot");
    let mut empty = null_mut();
    assert_eq!(i.free_state(&mut empty), OK, "free: slot holding NULL");
    let mut s = null_mut();
    assert_eq!(i.get_state(&mut s), OK);
    let mut n = 0usize;
    assert_eq!(unsafe { fmu.sym::<Size>("fmi2SerializedFMUstateSize")(i.c, null_mut(), &mut n) }, ERROR);
    let i = stepping(&fmu);
    let mut s = null_mut();
    assert_eq!(i.get_state(&mut s), OK);
    assert_eq!(unsafe { fmu.sym::<Size>("fmi2SerializedFMUstateSize")(i.c, s, null_mut()) }, ERROR);
    let i = stepping(&fmu);
    let mut s = null_mut();
    assert_eq!(i.get_state(&mut s), OK);
    assert_eq!(unsafe { fmu.sym::<Size>("fmi2SerializedFMUstateSize")(i.c, s, &mut n) }, OK);
    assert!(n > 0);
    assert_eq!(unsafe { fmu.sym::<Ser>("fmi2SerializeFMUstate")(i.c, s, null_mut(), n) }, ERROR, "NULL buf");
    let i = stepping(&fmu);
    let mut s = null_mut();
    assert_eq!(i.get_state(&mut s), OK);
    assert_eq!(unsafe { fmu.sym::<Ser>("fmi2SerializeFMUstate")(i.c, null_mut(), null_mut(), 0) }, ERROR);
    let i = stepping(&fmu);
    let mut out = null_mut();
    assert_eq!(unsafe { fmu.sym::<De>("fmi2DeSerializeFMUstate")(i.c, null(), 64, &mut out) }, ERROR);
    let i = stepping(&fmu);
    let bytes = [0 as c_char; 64];
    assert_eq!(
        unsafe { fmu.sym::<De>("fmi2DeSerializeFMUstate")(i.c, bytes.as_ptr(), 64, null_mut()) },
        ERROR
    );
    let i = stepping(&fmu);
    assert_eq!(unsafe { fmu.sym::<De>("fmi2DeSerializeFMUstate")(i.c, null(), 0, &mut out) }, ERROR, "empty");
    assert!(out.is_null());
}

// ---------------------------------------------------------------------------------------------
// Value references, causality, variability.

/// One call on an instance, for the tables of cases.
type Op = Box<dyn Fn(&Instance) -> c_int>;

fn unknown_value_references_are_refused() {
    let fmu = Fmu::load();
    let n_vars = fmu.variables().len() as c_uint;
    for bad in [n_vars, n_vars + 1, 999_999, c_uint::MAX] {
        for state in ["initialization", "step_complete"] {
            let cases: [(&str, Op); 6] = [
                ("fmi2GetReal", Box::new(move |i: &Instance| i.get_real_vrs(&[bad]).0)),
                ("fmi2GetInteger", Box::new(move |i: &Instance| i.get_int_vrs(&[bad]).0)),
                ("fmi2GetBoolean", Box::new(move |i: &Instance| i.get_bool_vrs(&[bad]).0)),
                ("fmi2SetReal", Box::new(move |i: &Instance| i.set_real_vrs(&[bad], &[1.0]))),
                ("fmi2SetInteger", Box::new(move |i: &Instance| i.set_int_vrs(&[bad], &[1]))),
                ("fmi2SetBoolean", Box::new(move |i: &Instance| i.set_bool_vrs(&[bad], &[1]))),
            ];
            for (f, op) in cases {
                let i = fresh(&fmu, "vr");
                bring_to(&i, state);
                assert_eq!(op(&i), ERROR, "{f} vr {bad} in {state}");
                assert!(i.logged(&[f, &bad.to_string()]), "{f}: the message names vr {bad}");
            }
        }
    }
    // A reference of another type is refused too.
    let i = stepping(&fmu);
    assert_eq!(i.get_real_vrs(&[fmu.vr("nav_status")]).0, ERROR, "Integer vr through fmi2GetReal");
    assert!(i.logged(&["nav_status"]));
    let i = stepping(&fmu);
    assert_eq!(i.get_int_vrs(&[fmu.vr("nav_lat")]).0, ERROR, "Real vr through fmi2GetInteger");
    let i = stepping(&fmu);
    assert_eq!(i.set_bool_vrs(&[fmu.vr("gps_fix")], &[1]), ERROR, "Integer vr through fmi2SetBoolean");
    // String variables do not exist.
    let i = stepping(&fmu);
    type SS = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *const *const c_char) -> c_int;
    let v = [c"x".as_ptr()];
    let vr = [fmu.vr("mode")];
    assert_eq!(unsafe { fmu.sym::<SS>("fmi2SetString")(i.c, vr.as_ptr(), 1, v.as_ptr()) }, ERROR);
    // A refused call changes nothing, not even the valid references before the bad one.
    let i = stepping(&fmu);
    assert_eq!(i.set_reals(&["imu_dvel_z"], &[-0.5]), OK);
    assert_eq!(i.set_real_vrs(&[fmu.vr("imu_dvel_z"), 999_999], &[7.0, 1.0]), ERROR);
    assert_eq!(i.get_reals(&["imu_dvel_z"]), (OK, vec![-0.5]), "all-or-nothing set");
}

fn outputs_cannot_be_set() {
    let fmu = Fmu::load();
    for state in ["instantiated", "initialization", "step_complete"] {
        for name in ["nav_lat", "nav_sd_yaw", "nav_status", "meas_accepted", "gnss_valid"] {
            let i = fresh(&fmu, "outputs");
            bring_to(&i, state);
            let v = fmu.variable(name);
            let s = match v.ty {
                fmu_tests::Type::Real => i.set_real_vrs(&[v.vr], &[1.0]),
                fmu_tests::Type::Integer => i.set_int_vrs(&[v.vr], &[1]),
                fmu_tests::Type::Boolean => i.set_bool_vrs(&[v.vr], &[1]),
            };
            assert_eq!(s, ERROR, "{name} set in {state}");
            assert!(i.logged(&[name, "output"]), "{name}: the message says it is an output");
        }
    }
}

fn fixed_parameters_cannot_change_after_initialization() {
    let fmu = Fmu::load();
    let fixed: Vec<_> = fmu
        .variables()
        .iter()
        .filter(|v| v.causality == "parameter" && v.variability == "fixed")
        .cloned()
        .collect();
    assert!(fixed.len() > 30, "the contract's fixed parameters are declared fixed");
    for state in ["step_complete", "terminated"] {
        for v in &fixed {
            let i = fresh(&fmu, "fixed");
            bring_to(&i, state);
            let x = v.start.unwrap_or(0.0);
            let s = match v.ty {
                fmu_tests::Type::Real => i.set_real_vrs(&[v.vr], &[x]),
                fmu_tests::Type::Integer => i.set_int_vrs(&[v.vr], &[x as c_int]),
                fmu_tests::Type::Boolean => i.set_bool_vrs(&[v.vr], &[x as c_int]),
            };
            assert_eq!(s, ERROR, "{} set in {state}", v.name);
            if state == "step_complete" {
                assert!(i.logged(&[&v.name, "fixed"]), "{}: message says it is fixed", v.name);
            }
        }
    }
    // The tunable gate may change while stepping, but not outside its declared range.
    let i = stepping(&fmu);
    assert_eq!(i.set_reals(&["gate_sigma"], &[3.0]), OK);
    assert_eq!(i.step(DT, DT), OK);
    for bad in [-1.0, 1.0e4, f64::NAN, f64::INFINITY] {
        let i = stepping(&fmu);
        assert_eq!(i.set_reals(&["gate_sigma"], &[bad]), ERROR, "gate_sigma = {bad}");
        assert!(i.logged(&["gate_sigma", "[0, 1000]"]));
    }
    // A value out of range refuses the whole call: the input set with it is not written.
    let i = stepping(&fmu);
    assert_eq!(i.set_reals(&["imu_dvel_z"], &[-0.5]), OK);
    assert_eq!(i.set_real_vrs(&[fmu.vr("imu_dvel_z"), fmu.vr("gate_sigma")], &[7.0, -1.0]), ERROR);
    assert_eq!(i.get_reals(&["imu_dvel_z"]), (OK, vec![-0.5]), "all-or-nothing set");
}

// ---------------------------------------------------------------------------------------------
// Step sizes and communication points.

fn bad_step_sizes_are_refused() {
    let fmu = Fmu::load();
    for h in [-DT, 0.0, -0.0, f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1e300] {
        let i = stepping(&fmu);
        assert_eq!(i.step(DT, h), ERROR, "h = {h}");
        assert!(i.logged(&["fmi2DoStep"]), "h = {h}: a message");
        assert_eq!(i.last_successful_time().1, DT, "h = {h}: time unchanged");
    }
    // Variable step sizes are fine (canHandleVariableCommunicationStepSize).
    let i = stepping(&fmu);
    let mut t = DT;
    for h in [0.005, 0.02, 1e-4, 0.013] {
        assert_eq!(i.step(t, h), OK, "h = {h}");
        t += h;
    }
}

fn wrong_communication_points_are_refused() {
    let fmu = Fmu::load();
    for t in [0.0, 3.0, DT + 1e-3, -DT, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300] {
        let i = stepping(&fmu);
        assert_eq!(i.step(t, DT), ERROR, "t = {t} while the FMU is at {DT}");
        assert!(i.logged(&["communication point"]), "t = {t}: message");
    }
    // Rounding noise in the master's time is tolerated.
    let i = stepping(&fmu);
    assert_eq!(i.step(DT + 1e-12, DT), OK);
    // A start time other than zero.
    let i = fresh(&fmu, "t0");
    assert_eq!(i.setup(1234.5), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    assert_eq!(i.step(1234.5, DT), OK);
    assert_eq!(i.step(1234.5 + DT, DT), OK);
    // fmi2SetupExperiment: a non-finite start or a stop before the start.
    for (t0, stop) in [(f64::NAN, None), (f64::INFINITY, None), (10.0, Some(5.0)), (0.0, Some(f64::NAN))] {
        let i = fresh(&fmu, "setup");
        assert_eq!(i.setup_full(false, 0.0, t0, stop), ERROR, "start {t0} stop {stop:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// fmi2Instantiate.

fn guid_type_and_name_are_checked() {
    let fmu = Fmu::load();
    let refused = |o: &Options, what: &str, needle: &str| {
        let log = fmu.try_instantiate(o).err().unwrap_or_else(|| panic!("{what}: instance created"));
        assert!(
            log.iter().any(|e| e.status == ERROR && e.message.contains(needle)),
            "{what}: the refusal says why ({needle}): {log:?}"
        );
    };
    let mut o = fmu.options("guid");
    o.guid = Some(b"{00000000-0000-0000-0000-000000000000}".to_vec());
    refused(&o, "wrong GUID", "GUID");
    let mut flipped = fmu.guid.clone().into_bytes();
    flipped[5] = if flipped[5] == b'0' { b'1' } else { b'0' };
    o.guid = Some(flipped);
    refused(&o, "GUID one digit off", "GUID");
    o.guid = Some(fmu.guid.to_uppercase().into_bytes());
    if fmu.guid != fmu.guid.to_uppercase() {
        refused(&o, "GUID in upper case", "GUID");
    }
    o.guid = None;
    refused(&o, "NULL GUID", "GUID");
    o.guid = Some(Vec::new());
    refused(&o, "empty GUID", "GUID");
    o.guid = Some(b"\xff\xfe".to_vec());
    refused(&o, "non-UTF-8 GUID", "GUID");

    for ty in [MODEL_EXCHANGE, 2, -1, c_int::MAX] {
        let mut o = fmu.options("type");
        o.fmu_type = ty;
        refused(&o, &format!("fmuType {ty}"), "co-simulation");
    }
    let mut o = fmu.options("name");
    o.name = None;
    refused(&o, "NULL name", "name");
    o.name = Some(Vec::new());
    refused(&o, "empty name", "name");
    // A non-UTF-8 name: refused or accepted, never a crash.
    o.name = Some(b"inst\xff".to_vec());
    drop(fmu.try_instantiate(&o));
}

fn null_callbacks_run_without_logging() {
    let fmu = Fmu::load();
    for mode in [CallbackMode::Null, CallbackMode::NoLogger] {
        for logging_on in [false, true] {
            let mut o = fmu.options("quiet");
            o.callbacks = mode;
            o.logging_on = logging_on;
            let i = fmu.instantiate_with(&o).unwrap_or_else(|| panic!("{mode:?}: instance"));
            assert_eq!(i.set_debug_logging(true, &[]), OK);
            assert_eq!(i.setup(0.0), OK);
            assert_eq!(i.enter_init(), OK);
            assert_eq!(i.exit_init(), OK);
            let mut t = 0.0;
            for k in 0..50 {
                let dv = if k == 10 { f64::NAN } else { -0.098 };
                i.set_reals(&["imu_dvel_z"], &[dv]);
                assert_eq!(i.step(t, DT), if k == 10 { WARNING } else { OK }, "{mode:?} step {k}");
                t += DT;
            }
            // Misuse still answers fmi2Error, with nobody to tell.
            assert_eq!(i.set_reals(&["nav_lat"], &[1.0]), ERROR);
            assert_eq!(i.reset(), OK);
        }
    }
    // Instantiation errors without a logger: NULL, no crash.
    let mut o = fmu.options("quiet");
    o.callbacks = CallbackMode::Null;
    o.guid = Some(b"wrong".to_vec());
    assert!(fmu.instantiate_with(&o).is_none());
}

/// Resource locations a host may pass; `None` is NULL.
fn resource_locations() -> Vec<(String, Option<Vec<u8>>)> {
    let mut long = b"file:///".to_vec();
    long.extend(std::iter::repeat_n(b'a', 100_000));
    vec![
        ("NULL".into(), None),
        ("empty".into(), Some(Vec::new())),
        ("file:///".into(), Some(b"file:///tmp/gpsins/resources/".to_vec())),
        ("file:/".into(), Some(b"file:/tmp/gpsins/resources".to_vec())),
        ("file://host".into(), Some(b"file://localhost/tmp/resources/".to_vec())),
        ("percent-encoded".into(), Some(b"file:///tmp/my%20fmu/%C3%A9t%C3%A9/resources/".to_vec())),
        ("bad escapes".into(), Some(b"file:///tmp/%ZZ%/%%%s%n%x/".to_vec())),
        ("relative".into(), Some(b"resources".to_vec())),
        ("windows".into(), Some(b"file:///C:/Users/me/fmu/resources/".to_vec())),
        ("http".into(), Some(b"http://example.invalid/fmu/resources/".to_vec())),
        ("non-UTF-8".into(), Some(b"file:///tmp/\xff\xfe\xc3(/resources/".to_vec())),
        ("100 kB".into(), Some(long)),
        ("no scheme, spaces".into(), Some(b"  /tmp/a b/  ".to_vec())),
    ]
}

fn instantiate_tolerates_any_resource_location() {
    let fmu = Fmu::load();
    for (what, loc) in resource_locations() {
        for logging_on in [false, true] {
            let mut o = fmu.options("resources");
            o.resource = loc.clone();
            o.logging_on = logging_on;
            let i = fmu.instantiate_with(&o).unwrap_or_else(|| panic!("{what}: refused"));
            assert_eq!(i.setup(0.0), OK, "{what}");
            assert_eq!(i.enter_init(), OK, "{what}");
            assert_eq!(i.exit_init(), OK, "{what}");
            assert_eq!(i.step(0.0, DT), OK, "{what}");
            assert!(i.log.entries().iter().all(|e| !e.printed.starts_with(b"<unescaped")), "{what}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Logging.

fn log_categories_are_declared_and_honoured() {
    let fmu = Fmu::load();
    let declared: Vec<String> = fmu
        .xml()
        .split("<Category ")
        .skip(1)
        .map(|c| c.split('"').nth(1).expect("name").to_string())
        .collect();
    assert_eq!(declared, ["logEvents", "logStatusWarning", "logStatusError", "logAll"]);

    let count = |i: &Instance, cat: &str| i.messages().iter().filter(|(_, c, _)| c == cat).count();
    let warn_step = |i: &Instance, t: f64| {
        i.set_reals(&["imu_dvel_z"], &[f64::NAN]);
        assert_eq!(i.step(t, DT), WARNING);
    };
    // loggingOn = false: no events; warnings and errors still reach the host.
    let i = fresh(&fmu, "log");
    bring_to(&i, "step_complete");
    assert_eq!(count(&i, "logEvents"), 0, "events off by default");
    warn_step(&i, DT);
    assert_eq!(count(&i, "logStatusWarning"), 1);
    assert!(i.messages().iter().all(|(s, c, _)| c != "logStatusWarning" || *s == WARNING));

    // Switch events on alone: the next initialization is logged.
    let i = fresh(&fmu, "log");
    assert_eq!(i.set_debug_logging(true, &["logEvents"]), OK);
    bring_to(&i, "step_complete");
    assert!(count(&i, "logEvents") >= 1, "events on");
    // Warnings off alone: a refused input returns fmi2Warning silently.
    assert_eq!(i.set_debug_logging(false, &["logStatusWarning"]), OK);
    warn_step(&i, DT);
    assert_eq!(count(&i, "logStatusWarning"), 0, "warnings off");
    // Errors off alone: misuse returns fmi2Error silently.
    assert_eq!(i.set_debug_logging(false, &["logStatusError"]), OK);
    assert_eq!(i.set_reals(&["nav_lat"], &[0.0]), ERROR);
    assert_eq!(count(&i, "logStatusError"), 0, "errors off");
    assert_eq!(i.reset(), OK);
    let events = count(&i, "logEvents");
    assert!(events >= 2, "reset is an event");
    // And back on, individually.
    assert_eq!(i.set_debug_logging(true, &["logStatusError"]), OK);
    assert_eq!(i.step(0.0, DT), ERROR);
    assert_eq!(count(&i, "logStatusError"), 1, "errors on again");

    // No categories: all off, then all on.
    let i = fresh(&fmu, "log");
    assert_eq!(i.set_debug_logging(false, &[]), OK);
    bring_to(&i, "step_complete");
    warn_step(&i, DT);
    assert_eq!(i.step(0.0, DT), ERROR);
    assert!(i.messages().is_empty(), "all off: {:?}", i.messages());
    let i = fresh(&fmu, "log");
    assert_eq!(i.set_debug_logging(true, &[]), OK);
    bring_to(&i, "step_complete");
    assert!(count(&i, "logEvents") >= 1, "all on");
    // logAll alone opens everything.
    let i = fresh(&fmu, "log");
    assert_eq!(i.set_debug_logging(false, &[]), OK);
    assert_eq!(i.set_debug_logging(true, &["logAll"]), OK);
    bring_to(&i, "step_complete");
    assert!(count(&i, "logEvents") >= 1, "logAll");
    // Several at once.
    let i = fresh(&fmu, "log");
    assert_eq!(i.set_debug_logging(true, &["logEvents", "logStatusWarning", "logStatusError"]), OK);
    bring_to(&i, "step_complete");
    assert!(count(&i, "logEvents") >= 1);

    // An unknown category is an error that names it.
    for bad in ["bogus", "logevents", "", "logEvents "] {
        let i = fresh(&fmu, "log");
        assert_eq!(i.set_debug_logging(true, &[bad]), ERROR, "category {bad:?}");
        assert!(i.logged(&["fmi2SetDebugLogging", &format!("{bad:?}")]), "{bad:?}: {:?}", i.messages());
    }
    let i = fresh(&fmu, "log");
    assert_eq!(i.set_debug_logging(true, &["logEvents", "nope"]), ERROR, "one unknown among known");
}

fn percent_signs_arrive_escaped() {
    let fmu = Fmu::load();
    // The resource location is part of the instantiation event; a category name of the error.
    let mut o = fmu.options("pct%s%d%n%%");
    o.resource = Some(b"file:///tmp/100%25%20sure%s%n/".to_vec());
    o.logging_on = true;
    let i = fmu.instantiate_with(&o).expect("instance");
    assert_eq!(i.set_debug_logging(true, &["50%d%s%n"]), ERROR);
    let entries = i.log.entries();
    let with_percent: Vec<_> = entries.iter().filter(|e| e.raw.contains(&b'%')).collect();
    assert!(with_percent.len() >= 2, "messages with '%' were logged: {entries:?}");
    for e in &with_percent {
        // Every '%' in the format string is doubled.
        let mut k = 0;
        while k < e.raw.len() {
            if e.raw[k] == b'%' {
                assert_eq!(e.raw.get(k + 1), Some(&b'%'), "lone % in {:?}", e.message);
                k += 2;
            } else {
                k += 1;
            }
        }
    }
    let shown: Vec<String> =
        with_percent.iter().map(|e| String::from_utf8_lossy(&e.printed).into()).collect();
    let raw: Vec<&str> = with_percent.iter().map(|e| e.message.as_str()).collect();
    assert!(raw.iter().any(|m| m.contains("100%%25%%20sure%%s%%n")), "raw: {raw:?}");
    assert!(shown.iter().any(|m| m.contains("100%25%20sure%s%n")), "printf shows the text: {shown:?}");
    assert!(raw.iter().any(|m| m.contains("50%%d%%s%%n")), "raw: {raw:?}");
    assert!(shown.iter().any(|m| m.contains("50%d%s%n")), "printed: {shown:?}");
    // The instance name is passed as its own argument, unescaped.
    assert!(entries.iter().all(|e| e.instance == b"pct%s%d%n%%"), "instance name verbatim");
}

// ---------------------------------------------------------------------------------------------
// The child entry point and the grouped parents.

fn run_named(case: &str) {
    if let Some(rest) = case.strip_prefix("matrix/") {
        let (state, call) = rest.split_once('/').expect("matrix/<state>/<call>");
        return matrix_case(state, call);
    }
    let f: fn() = match case {
        "after_error_only_get_reset_free" => after_error_only_get_reset_free,
        "reset_returns_to_instantiated" => reset_returns_to_instantiated_with_time_and_counters_reset,
        "null_component_everywhere" => null_component_everywhere,
        "null_arrays_with_values" => null_arrays_with_values,
        "null_state_pointers" => null_state_pointers,
        "unknown_value_references" => unknown_value_references_are_refused,
        "outputs_cannot_be_set" => outputs_cannot_be_set,
        "fixed_parameters_after_initialization" => fixed_parameters_cannot_change_after_initialization,
        "bad_step_sizes" => bad_step_sizes_are_refused,
        "wrong_communication_points" => wrong_communication_points_are_refused,
        "guid_type_and_name" => guid_type_and_name_are_checked,
        "null_callbacks" => null_callbacks_run_without_logging,
        "resource_locations" => instantiate_tolerates_any_resource_location,
        "log_categories" => log_categories_are_declared_and_honoured,
        "percent_escaping" => percent_signs_arrive_escaped,
        other => panic!("unknown case {other}"),
    };
    f()
}

/// Not a test of its own: the entry point of the child processes the tests below start.
#[test]
fn zz_child_entry() {
    if let Some(case) = child_case() {
        run_named(&case);
        println!("{}", case_done_marker(&case));
    }
}

fn isolated(cases: &[&str]) {
    run_cases_isolated(ENTRY, &cases.iter().map(|c| c.to_string()).collect::<Vec<_>>());
}

#[test]
fn error_state_and_reset() {
    isolated(&["after_error_only_get_reset_free", "reset_returns_to_instantiated"]);
}

#[test]
fn null_pointers_never_crash() {
    isolated(&["null_component_everywhere", "null_arrays_with_values", "null_state_pointers"]);
}

#[test]
fn value_references_causality_and_variability() {
    isolated(&["unknown_value_references", "outputs_cannot_be_set", "fixed_parameters_after_initialization"]);
}

#[test]
fn step_sizes_and_communication_points() {
    isolated(&["bad_step_sizes", "wrong_communication_points"]);
}

#[test]
fn instantiation_arguments() {
    isolated(&["guid_type_and_name", "null_callbacks", "resource_locations"]);
}

#[test]
fn logging_categories_and_escaping() {
    isolated(&["log_categories", "percent_escaping"]);
}
