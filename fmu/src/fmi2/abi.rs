//! The exported FMI 2.0 co-simulation functions. Each one checks its pointers, runs the
//! operation inside `catch_unwind` so no panic crosses the C boundary, logs errors through the
//! host's logger and moves the instance to the Error (or Fatal) state as the standard says.

#![allow(non_snake_case)]
#![allow(clippy::missing_safety_doc)] // the FMI 2.0 standard is the contract of every function

use super::guid::GUID;
use super::instance::{FmiState, Instance, OpResult, Snapshot};
use super::logger::{Category, Logger};
use super::types::*;
use super::variables::VarType;
use std::ffi::CStr;
use std::os::raw::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Text of a caught panic.
fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Run `op` on the instance behind `c` with the error handling every function shares.
unsafe fn with_instance(c: fmi2Component, op: impl FnOnce(&mut Instance) -> OpResult) -> fmi2Status {
    if c.is_null() {
        return fmi2Status::Error;
    }
    let ptr = c as *mut Instance;
    // SAFETY: a non-null component is one fmi2Instantiate returned and fmi2FreeInstance has not
    // yet released; the host calls one function of an instance at a time.
    let result = catch_unwind(AssertUnwindSafe(|| op(unsafe { &mut *ptr })));
    let inst = unsafe { &mut *ptr };
    match result {
        Ok(Ok(status)) => status,
        Ok(Err(msg)) => {
            inst.logger.log(fmi2Status::Error, Category::StatusError, &msg);
            if inst.state() != FmiState::Fatal {
                inst.set_state(FmiState::Error);
            }
            fmi2Status::Error
        }
        Err(p) => {
            let msg = format!("internal error (panic): {}", panic_text(&*p));
            let _ = catch_unwind(AssertUnwindSafe(|| {
                inst.logger.log(fmi2Status::Fatal, Category::StatusError, &msg)
            }));
            inst.set_state(FmiState::Fatal);
            fmi2Status::Fatal
        }
    }
}

/// A borrowed C string, or `None` for NULL or invalid UTF-8.
unsafe fn c_str<'a>(s: fmi2String) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        // SAFETY: the host passes NUL-terminated strings.
        unsafe { CStr::from_ptr(s) }.to_str().ok()
    }
}

/// A slice from a C array, allowing NULL when the length is zero.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(format!("{what}: NULL array for {n} values"))
    } else {
        // SAFETY: the host guarantees `n` readable elements.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(format!("{what}: NULL array for {n} values"))
    } else {
        // SAFETY: the host guarantees `n` writable elements.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// `fmi2GetTypesPlatform`: the platform types this binary uses ("default").
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: the FMI version ("2.0").
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`: switch log categories on or off (all of them when none are named).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with_instance(c, |inst| {
            let names: Vec<String> = slice(categories, n, "fmi2SetDebugLogging")?
                .iter()
                .map(|&s| {
                    c_str(s).map(str::to_string).ok_or("fmi2SetDebugLogging: NULL or non-UTF-8 category")
                })
                .collect::<Result<_, _>>()?;
            let unknown = inst.logger.set_categories(logging_on != FMI2_FALSE, &names);
            if unknown.is_empty() {
                Ok(fmi2Status::OK)
            } else {
                Err(format!("fmi2SetDebugLogging: unknown log categories {unknown:?}"))
            }
        })
    }
}

/// `fmi2Instantiate`: create an instance; NULL on a wrong GUID, type or name.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    // The C enum as its integer: a Rust enum parameter holding a value outside its variants
    // (fmuType 2 from a careless host) would be undefined behaviour before any check runs.
    fmu_type: c_int,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a non-null callback struct is the host's and valid for the instance's life.
        let callbacks = if functions.is_null() { None } else { Some(unsafe { *functions }) };
        let name = unsafe { c_str(instance_name) }.unwrap_or("").to_string();
        let logger = Logger::new(callbacks, &name, logging_on != FMI2_FALSE);
        let fail = |msg: String| {
            logger.log(fmi2Status::Error, Category::StatusError, &msg);
            std::ptr::null_mut()
        };
        if instance_name.is_null() || name.is_empty() {
            return fail("fmi2Instantiate: the instance name is NULL or empty".into());
        }
        let ty = fmu_type;
        if ty != fmi2Type::CoSimulation as c_int {
            return fail(format!("fmi2Instantiate: only co-simulation is supported (fmuType {ty})"));
        }
        match unsafe { c_str(guid) } {
            Some(g) if g == GUID => {}
            other => {
                return fail(format!("fmi2Instantiate: GUID {other:?} does not match this binary's {GUID}"))
            }
        }
        let resources = unsafe { c_str(resource_location) }.map(str::to_string);
        logger.log(
            fmi2Status::OK,
            Category::Events,
            &format!("instantiated {name} (resources {resources:?})"),
        );
        Box::into_raw(Box::new(Instance::new(name, logger, resources))) as fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`: release an instance (NULL is ignored).
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: the component came from fmi2Instantiate and is freed once.
    let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(c as *mut Instance) })));
}

/// `fmi2SetupExperiment`: set the start time.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, |inst| {
            if stop_time_defined != FMI2_FALSE && (stop_time < start_time || stop_time.is_nan()) {
                return Err(format!(
                    "fmi2SetupExperiment: stop time {stop_time} before start time {start_time}"
                ));
            }
            inst.setup_experiment(start_time)
        })
    }
}

/// `fmi2EnterInitializationMode`: enter initialization mode.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance(c, |i| i.enter_initialization()) }
}

/// `fmi2ExitInitializationMode`: validate the parameters and start the navigator.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance(c, |i| i.exit_initialization()) }
}

/// `fmi2Terminate`: end the run.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance(c, |i| i.terminate()) }
}

/// `fmi2Reset`: return to the instantiated state with start values.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance(c, |i| i.reset()) }
}

/// `fmi2GetReal`: read Real variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, |i| {
            let (vr, out) = (slice(vr, n, "fmi2GetReal")?, slice_mut(value, n, "fmi2GetReal")?);
            i.get(vr, VarType::Real, "fmi2GetReal", out, |x| x)
        })
    }
}

/// `fmi2GetInteger`: read Integer variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        with_instance(c, |i| {
            let (vr, out) = (slice(vr, n, "fmi2GetInteger")?, slice_mut(value, n, "fmi2GetInteger")?);
            i.get(vr, VarType::Integer, "fmi2GetInteger", out, |x| x as fmi2Integer)
        })
    }
}

/// `fmi2GetBoolean`: read Boolean variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_instance(c, |i| {
            let (vr, out) = (slice(vr, n, "fmi2GetBoolean")?, slice_mut(value, n, "fmi2GetBoolean")?);
            i.get(
                vr,
                VarType::Boolean,
                "fmi2GetBoolean",
                out,
                |x| if x != 0.0 { FMI2_TRUE } else { FMI2_FALSE },
            )
        })
    }
}

/// `fmi2GetString`: there are no String variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        with_instance(c, |_| match slice(vr, n, "fmi2GetString")?.first() {
            None => Ok(fmi2Status::OK),
            Some(r) => {
                Err(format!("fmi2GetString: unknown value reference {r} (this FMU has no String variables)"))
            }
        })
    }
}

/// `fmi2SetReal`: write Real inputs and parameters.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, |i| {
            let (vr, v) = (slice(vr, n, "fmi2SetReal")?, slice(value, n, "fmi2SetReal")?);
            i.set(vr, VarType::Real, "fmi2SetReal", |k| v[k])
        })
    }
}

/// `fmi2SetInteger`: write Integer inputs and parameters.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        with_instance(c, |i| {
            let (vr, v) = (slice(vr, n, "fmi2SetInteger")?, slice(value, n, "fmi2SetInteger")?);
            i.set(vr, VarType::Integer, "fmi2SetInteger", |k| v[k] as f64)
        })
    }
}

/// `fmi2SetBoolean`: write Boolean inputs and parameters.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_instance(c, |i| {
            let (vr, v) = (slice(vr, n, "fmi2SetBoolean")?, slice(value, n, "fmi2SetBoolean")?);
            i.set(vr, VarType::Boolean, "fmi2SetBoolean", |k| if v[k] != FMI2_FALSE { 1.0 } else { 0.0 })
        })
    }
}

/// `fmi2SetString`: there are no String variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with_instance(c, |_| match slice(vr, n, "fmi2SetString")?.first() {
            None => Ok(fmi2Status::OK),
            Some(r) => {
                Err(format!("fmi2SetString: unknown value reference {r} (this FMU has no String variables)"))
            }
        })
    }
}

/// `fmi2GetFMUstate`: save the instance state (a new one, or over a given one).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance(c, |i| {
            if state.is_null() {
                return Err("fmi2GetFMUstate: NULL state pointer".into());
            }
            let snap = i.snapshot()?;
            // SAFETY: `state` points to the host's slot; a non-null value in it is a state this
            // instance returned earlier, which is overwritten in place as the standard allows.
            let slot = &mut *state;
            if slot.is_null() {
                *slot = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else {
                *(*slot as *mut Snapshot) = snap;
            }
            Ok(fmi2Status::OK)
        })
    }
}

/// `fmi2SetFMUstate`: restore a saved state.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance(c, |i| {
            if state.is_null() {
                return Err("fmi2SetFMUstate: NULL state".into());
            }
            // SAFETY: a non-null state is one fmi2GetFMUstate returned.
            i.restore(&*(state as *const Snapshot))
        })
    }
}

/// `fmi2FreeFMUstate`: release a saved state.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance(c, |_| {
            if state.is_null() || (*state).is_null() {
                return Ok(fmi2Status::OK);
            }
            // SAFETY: the state came from fmi2GetFMUstate and is released once.
            drop(Box::from_raw(*state as *mut Snapshot));
            *state = std::ptr::null_mut();
            Ok(fmi2Status::OK)
        })
    }
}

/// `fmi2SerializedFMUstateSize`: size of a serialized state.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        with_instance(c, |_| {
            if state.is_null() || size.is_null() {
                return Err("fmi2SerializedFMUstateSize: NULL state or size pointer".into());
            }
            // SAFETY: a non-null state is one fmi2GetFMUstate or fmi2DeSerializeFMUstate returned.
            let blob = Instance::serialize(&*(state as *const Snapshot))?;
            *size = blob.len();
            Ok(fmi2Status::OK)
        })
    }
}

/// `fmi2SerializeFMUstate`: serialize a saved state into the host's buffer of exactly its size.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        with_instance(c, |_| {
            if state.is_null() {
                return Err("fmi2SerializeFMUstate: NULL state".into());
            }
            let blob = Instance::serialize(&*(state as *const Snapshot))?;
            if size != blob.len() {
                return Err(format!(
                    "fmi2SerializeFMUstate: buffer of {size} bytes, the state needs {} (fmi2SerializedFMUstateSize)",
                    blob.len()
                ));
            }
            let out = slice_mut(bytes as *mut u8, size, "fmi2SerializeFMUstate")?;
            out.copy_from_slice(&blob);
            Ok(fmi2Status::OK)
        })
    }
}

/// `fmi2DeSerializeFMUstate`: rebuild a saved state from bytes (into a new state, or over the
/// one given).
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with_instance(c, |_| {
            if state.is_null() {
                return Err("fmi2DeSerializeFMUstate: NULL state pointer".into());
            }
            let blob = slice(bytes as *const u8, size, "fmi2DeSerializeFMUstate")?;
            let snap = Instance::deserialize(blob).map_err(|e| format!("fmi2DeSerializeFMUstate: {e}"))?;
            let slot = &mut *state;
            if slot.is_null() {
                *slot = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else {
                *(*slot as *mut Snapshot) = snap;
            }
            Ok(fmi2Status::OK)
        })
    }
}

/// `fmi2GetDirectionalDerivative`: not provided.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _unknown: *const fmi2ValueReference,
    _n_unknown: usize,
    _known: *const fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, |_| {
            Err("fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative=false)".into())
        })
    }
}

/// `fmi2SetRealInputDerivatives`: not provided (inputs are not interpolated).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, |_| {
            Err("fmi2SetRealInputDerivatives: inputs are not interpolated (canInterpolateInputs=false)"
                .into())
        })
    }
}

/// `fmi2GetRealOutputDerivatives`: not provided.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, |_| {
            Err("fmi2GetRealOutputDerivatives: not provided (maxOutputDerivativeOrder=0)".into())
        })
    }
}

/// `fmi2DoStep`: fuse the aiding at the communication point and propagate over the step.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe { with_instance(c, |i| i.do_step(current_communication_point, communication_step_size)) }
}

/// `fmi2CancelStep`: steps are synchronous; nothing to cancel.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance(c, |_| Err("fmi2CancelStep: steps are synchronous, there is nothing to cancel".into()))
    }
}

/// The status queries belong to the stepping states and Terminated (reads stay possible in
/// Error, as for variables).
fn status_allowed(i: &Instance, what: &str) -> Result<(), String> {
    use FmiState::*;
    if matches!(i.state(), StepComplete | StepFailed | Terminated | Error) {
        Ok(())
    } else {
        Err(format!("{what} is not allowed in state {:?}", i.state()))
    }
}

/// Name of an fmi2StatusKind given as its integer.
fn kind_name(kind: c_int) -> String {
    match kind {
        0 => "fmi2DoStepStatus".into(),
        1 => "fmi2PendingStatus".into(),
        2 => "fmi2LastSuccessfulTime".into(),
        3 => "fmi2Terminated".into(),
        k => format!("{k} (not an fmi2StatusKind)"),
    }
}

/// The status queries: only `fmi2LastSuccessfulTime` and `fmi2Terminated` have answers.
fn status_query(i: &Instance, kind: c_int, what: &str) -> OpResult {
    status_allowed(i, what)?;
    i.logger.log(
        fmi2Status::Discard,
        Category::StatusWarning,
        &format!("{what}: status kind {} is not available", kind_name(kind)),
    );
    Ok(fmi2Status::Discard)
}

/// `fmi2GetStatus`: asynchronous status (not available).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, kind: c_int, _value: *mut fmi2Status) -> fmi2Status {
    unsafe { with_instance(c, |i| status_query(i, kind, "fmi2GetStatus")) }
}

/// `fmi2GetRealStatus`: the last successful time.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    kind: c_int,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, |i| {
            if kind != fmi2StatusKind::LastSuccessfulTime as c_int {
                return status_query(i, kind, "fmi2GetRealStatus");
            }
            status_allowed(i, "fmi2GetRealStatus")?;
            let out = slice_mut(value, 1, "fmi2GetRealStatus")?;
            out[0] = i.time();
            Ok(fmi2Status::OK)
        })
    }
}

/// `fmi2GetIntegerStatus`: not available.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    kind: c_int,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { with_instance(c, |i| status_query(i, kind, "fmi2GetIntegerStatus")) }
}

/// `fmi2GetBooleanStatus`: whether the FMU wants to terminate (never).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    kind: c_int,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_instance(c, |i| {
            if kind != fmi2StatusKind::Terminated as c_int {
                return status_query(i, kind, "fmi2GetBooleanStatus");
            }
            status_allowed(i, "fmi2GetBooleanStatus")?;
            let out = slice_mut(value, 1, "fmi2GetBooleanStatus")?;
            out[0] = FMI2_FALSE; // the FMU never asks to end the simulation
            Ok(fmi2Status::OK)
        })
    }
}

/// `fmi2GetStringStatus`: not available.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    kind: c_int,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe { with_instance(c, |i| status_query(i, kind, "fmi2GetStringStatus")) }
}
