//! A small FMI 2.0 co-simulation host over libloading, for the end-to-end tests of the built
//! `gpsins.so`. It is deliberately independent of the FMU's own crate: it declares the C types
//! itself and finds variables by name in the archive's modelDescription.xml text.
//!
//! Besides the plain calling sequence it can instantiate with any arguments (NULL name, GUID,
//! resource location or callbacks, another FMU type), record the raw bytes of every log
//! message, and drive the FMU-state functions, so the compliance, robustness, concurrency and
//! fuzz tests in `tests/` all share one host.

pub mod scene;

use libloading::{Library, Symbol};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::Mutex;

/// fmi2Status values.
pub const OK: c_int = 0;
/// fmi2Warning.
pub const WARNING: c_int = 1;
/// fmi2Discard.
pub const DISCARD: c_int = 2;
/// fmi2Error.
pub const ERROR: c_int = 3;
/// fmi2Fatal.
pub const FATAL: c_int = 4;

/// fmi2ModelExchange.
pub const MODEL_EXCHANGE: c_int = 0;
/// fmi2CoSimulation.
pub const CO_SIMULATION: c_int = 1;

/// fmi2StatusKind: fmi2DoStepStatus.
pub const DO_STEP_STATUS: c_int = 0;
/// fmi2StatusKind: fmi2PendingStatus.
pub const PENDING_STATUS: c_int = 1;
/// fmi2StatusKind: fmi2LastSuccessfulTime.
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
/// fmi2StatusKind: fmi2Terminated.
pub const TERMINATED: c_int = 3;

type Logger = extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// fmi2CallbackFunctions as the host lays it out.
#[repr(C)]
pub struct Callbacks {
    logger: Option<Logger>,
    allocate: Option<extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<extern "C" fn(*mut c_void)>,
    step_finished: Option<extern "C" fn(*mut c_void, c_int)>,
    env: *mut c_void,
}

/// One message as the FMU passed it.
#[derive(Clone, Debug)]
pub struct LogEntry {
    /// fmi2Status of the message.
    pub status: c_int,
    /// Category name.
    pub category: String,
    /// The message (lossy UTF-8 of `raw`).
    pub message: String,
    /// The exact bytes of the message argument (the format string of a printf-style host).
    pub raw: Vec<u8>,
    /// What a printf-style host shows: `raw` expanded by the C library's `snprintf`.
    pub printed: Vec<u8>,
    /// The instance name argument.
    pub instance: Vec<u8>,
}

/// Every message an instance logged.
#[derive(Default)]
pub struct Journal {
    entries: Mutex<Vec<LogEntry>>,
}

impl Journal {
    /// A copy of the entries so far.
    pub fn entries(&self) -> Vec<LogEntry> {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

extern "C" {
    fn snprintf(buf: *mut c_char, n: usize, format: *const c_char, ...) -> c_int;
}

/// What a C host using `printf(message)` would show, via the C library itself.
fn printf_expand(fmt: *const c_char) -> Vec<u8> {
    // Only `%%` can be expanded safely without arguments: anything else is reported, not
    // printed (the tests then fail on the text).
    let bytes = unsafe { CStr::from_ptr(fmt) }.to_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            if bytes.get(i + 1) != Some(&b'%') {
                return b"<unescaped %: not printed>".to_vec();
            }
            i += 2;
        } else {
            i += 1;
        }
    }
    let mut buf = vec![0 as c_char; bytes.len() + 1];
    // SAFETY: `fmt` is NUL-terminated and holds no conversion but `%%`, so no argument is read;
    // the output is never longer than the input.
    let n = unsafe { snprintf(buf.as_mut_ptr(), buf.len(), fmt) };
    buf.truncate(n.max(0) as usize);
    buf.into_iter().map(|c| c as u8).collect()
}

// The FMU calls this as a variadic function with only the fixed arguments, which the C ABI
// of this platform passes exactly like a non-variadic call.
extern "C" fn record(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    cat: *const c_char,
    msg: *const c_char,
) {
    // SAFETY: `env` is the Journal the host registered; strings are NUL-terminated.
    let journal = unsafe { &*(env as *const Journal) };
    let bytes = |p: *const c_char| {
        if p.is_null() {
            Vec::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_bytes().to_vec()
        }
    };
    let raw = bytes(msg);
    let printed = if msg.is_null() { Vec::new() } else { printf_expand(msg) };
    let entry = LogEntry {
        status,
        category: String::from_utf8_lossy(&bytes(cat)).into_owned(),
        message: String::from_utf8_lossy(&raw).into_owned(),
        raw,
        printed,
        instance: bytes(name),
    };
    journal.entries.lock().unwrap_or_else(|e| e.into_inner()).push(entry);
}

/// Path of the FMU's shared library under test: `$GPSINS_SO`, else the staged build.
pub fn library_path() -> PathBuf {
    if let Some(p) = std::env::var_os("GPSINS_SO") {
        return PathBuf::from(p);
    }
    let p =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/staging/binaries/linux64/gpsins.so");
    assert!(p.exists(), "{} not found: run `make fmu` first (or set GPSINS_SO)", p.display());
    p
}

/// The staged modelDescription.xml next to the library.
pub fn model_description() -> String {
    let lib = library_path();
    let md =
        lib.parent().and_then(|p| p.parent()).and_then(|p| p.parent()).unwrap().join("modelDescription.xml");
    std::fs::read_to_string(&md).unwrap_or_else(|e| panic!("{}: {e}", md.display()))
}

/// Attribute `attr` of the first element containing `key` in an XML text (enough for the flat,
/// generated modelDescription).
fn attribute(xml: &str, key: &str, attr: &str) -> Option<String> {
    let at = xml.find(key)?;
    let start = xml[..at].rfind('<')?;
    let end = start + xml[start..].find('>')?;
    tag_attribute(&xml[start..end], attr)
}

/// Attribute `attr` of one tag's text.
fn tag_attribute(tag: &str, attr: &str) -> Option<String> {
    let a = tag.find(&format!(" {attr}=\""))? + attr.len() + 3;
    Some(tag[a..a + tag[a..].find('"')?].to_string())
}

/// Base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
}

/// One ScalarVariable of the modelDescription.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Name.
    pub name: String,
    /// Value reference.
    pub vr: c_uint,
    /// Base type.
    pub ty: Type,
    /// Causality (`parameter`, `input`, `output`, ...).
    pub causality: String,
    /// Variability (`fixed`, `tunable`, `discrete`, `continuous`, ...).
    pub variability: String,
    /// Declared start value (booleans as 0/1).
    pub start: Option<f64>,
    /// Declared minimum.
    pub min: Option<f64>,
    /// Declared maximum.
    pub max: Option<f64>,
}

/// Every ScalarVariable of a generated modelDescription, in document order.
pub fn parse_variables(xml: &str) -> Vec<Variable> {
    let mut out = Vec::new();
    let mut rest = xml;
    while let Some(at) = rest.find("<ScalarVariable ") {
        rest = &rest[at..];
        let end = rest.find('>').expect("closed tag");
        let sv = &rest[..end];
        let body_end = rest.find("</ScalarVariable>").unwrap_or(rest.len());
        let body = &rest[end..body_end];
        let (ty, tag) = ["Real", "Integer", "Boolean"]
            .iter()
            .find_map(|t| {
                let open = format!("<{t}");
                body.find(&open).map(|i| (*t, &body[i..i + body[i..].find('>').unwrap_or(body.len() - i)]))
            })
            .expect("a type element");
        let num = |a: &str| {
            tag_attribute(tag, a).map(|v| match v.as_str() {
                "true" => 1.0,
                "false" => 0.0,
                x => x.parse().unwrap_or(f64::NAN),
            })
        };
        out.push(Variable {
            name: tag_attribute(sv, "name").expect("name"),
            vr: tag_attribute(sv, "valueReference").expect("valueReference").parse().expect("integer vr"),
            ty: match ty {
                "Real" => Type::Real,
                "Integer" => Type::Integer,
                _ => Type::Boolean,
            },
            causality: tag_attribute(sv, "causality").unwrap_or_else(|| "local".into()),
            variability: tag_attribute(sv, "variability").unwrap_or_else(|| "continuous".into()),
            start: num("start"),
            min: num("min"),
            max: num("max"),
        });
        rest = &rest[body_end.max(end)..];
    }
    out
}

/// The loaded library and the model's GUID.
pub struct Fmu {
    lib: Library,
    /// GUID from the modelDescription.
    pub guid: String,
    xml: String,
    variables: Vec<Variable>,
}

/// How the host fills fmi2CallbackFunctions at instantiation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CallbackMode {
    /// A logger that records every message (the normal case).
    Recording,
    /// A callback struct whose every function pointer is NULL.
    NoLogger,
    /// A NULL pointer instead of the struct.
    Null,
}

/// Every argument of fmi2Instantiate; `None` passes a NULL pointer.
#[derive(Clone, Debug)]
pub struct Options {
    /// instanceName.
    pub name: Option<Vec<u8>>,
    /// fmuType (1 co-simulation, 0 model exchange, anything else is invalid).
    pub fmu_type: c_int,
    /// fmuGUID.
    pub guid: Option<Vec<u8>>,
    /// fmuResourceLocation.
    pub resource: Option<Vec<u8>>,
    /// The callback functions.
    pub callbacks: CallbackMode,
    /// visible.
    pub visible: bool,
    /// loggingOn.
    pub logging_on: bool,
}

impl Fmu {
    /// Load the library under test.
    pub fn load() -> Fmu {
        Fmu::load_library(&library_path(), model_description())
    }

    /// Load another library of the same interface (the benchmark's yardstick), described by
    /// `xml`.
    pub fn load_library(path: &std::path::Path, xml: String) -> Fmu {
        let guid = attribute(&xml, "fmiVersion=", "guid").expect("guid in modelDescription");
        // SAFETY: loading an FMU (gpsins.so: Rust statics only; the yardstick: plain C); neither
        // runs code at load time.
        let lib = unsafe { Library::new(path) }.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let variables = parse_variables(&xml);
        Fmu { lib, guid, xml, variables }
    }

    /// The modelDescription.xml text.
    pub fn xml(&self) -> &str {
        &self.xml
    }

    /// Every variable of the modelDescription.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// A variable by name.
    pub fn variable(&self, name: &str) -> &Variable {
        self.variables.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}"))
    }

    /// Value reference of a variable by name.
    pub fn vr(&self, name: &str) -> c_uint {
        self.variable(name).vr
    }

    /// A raw symbol of the library.
    ///
    /// # Safety
    /// `T` must be the function's true C signature.
    pub unsafe fn sym<T>(&self, name: &str) -> Symbol<'_, T> {
        unsafe { self.lib.get(name.as_bytes()) }.unwrap_or_else(|e| panic!("{name}: {e}"))
    }

    /// The options of a normal instantiation: co-simulation, this GUID, a recording logger.
    pub fn options(&self, name: &str) -> Options {
        Options {
            name: Some(name.as_bytes().to_vec()),
            fmu_type: CO_SIMULATION,
            guid: Some(self.guid.as_bytes().to_vec()),
            resource: Some(b"file:///tmp/".to_vec()),
            callbacks: CallbackMode::Recording,
            visible: false,
            logging_on: false,
        }
    }

    /// Instantiate with a GUID (normally `self.guid`); `None` if the FMU refuses.
    pub fn instantiate(&self, name: &str, guid: &str) -> Option<Instance<'_>> {
        let mut o = self.options(name);
        o.guid = Some(guid.as_bytes().to_vec());
        self.instantiate_with(&o)
    }

    /// Instantiate with any arguments; `None` if the FMU returned NULL.
    pub fn instantiate_with(&self, o: &Options) -> Option<Instance<'_>> {
        self.try_instantiate(o).ok()
    }

    /// Instantiate with any arguments; when the FMU returns NULL, what it logged. The strings
    /// are freed as soon as fmi2Instantiate returns (the standard lets the host do so), so an
    /// FMU that kept pointers to them would show up under valgrind.
    pub fn try_instantiate(&self, o: &Options) -> Result<Instance<'_>, Vec<LogEntry>> {
        let journal: Box<Journal> = Box::default();
        let callbacks = Box::new(Callbacks {
            logger: (o.callbacks == CallbackMode::Recording).then_some(record as Logger),
            allocate: None,
            free: None,
            step_finished: None,
            env: if o.callbacks == CallbackMode::Recording {
                &*journal as *const Journal as *mut c_void
            } else {
                std::ptr::null_mut()
            },
        });
        let c_string = |b: &Option<Vec<u8>>| {
            b.as_ref()
                .map(|b| CString::new(b.iter().copied().filter(|&c| c != 0).collect::<Vec<u8>>()).unwrap())
        };
        let (n, g, r) = (c_string(&o.name), c_string(&o.guid), c_string(&o.resource));
        let ptr = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
        type Inst = unsafe extern "C" fn(
            *const c_char,
            c_int,
            *const c_char,
            *const c_char,
            *const Callbacks,
            c_int,
            c_int,
        ) -> *mut c_void;
        let cb: *const Callbacks =
            if o.callbacks == CallbackMode::Null { std::ptr::null() } else { &*callbacks };
        // SAFETY: the FMI 2.0 signature of fmi2Instantiate; the callbacks outlive the instance.
        let c = unsafe {
            self.sym::<Inst>("fmi2Instantiate")(
                ptr(&n),
                o.fmu_type,
                ptr(&g),
                ptr(&r),
                cb,
                o.visible as c_int,
                o.logging_on as c_int,
            )
        };
        drop((n, g, r));
        if c.is_null() {
            Err(journal.entries())
        } else {
            Ok(Instance { fmu: self, c, log: journal, _callbacks: callbacks })
        }
    }
}

/// A component pointer.
pub type Comp = *mut c_void;
type DoStep = unsafe extern "C" fn(Comp, f64, f64, c_int) -> c_int;
type SetReal = unsafe extern "C" fn(Comp, *const c_uint, usize, *const f64) -> c_int;
type SetInt = unsafe extern "C" fn(Comp, *const c_uint, usize, *const c_int) -> c_int;
type GetReal = unsafe extern "C" fn(Comp, *const c_uint, usize, *mut f64) -> c_int;
type GetInt = unsafe extern "C" fn(Comp, *const c_uint, usize, *mut c_int) -> c_int;
type GetState = unsafe extern "C" fn(Comp, *mut *mut c_void) -> c_int;
type SetState = unsafe extern "C" fn(Comp, *mut c_void) -> c_int;

/// The FMI functions a master calls in its loop, resolved once (the benchmarks would otherwise
/// time a symbol lookup per call).
#[derive(Clone, Copy)]
pub struct Api {
    /// fmi2DoStep.
    pub do_step: DoStep,
    /// fmi2SetReal.
    pub set_real: SetReal,
    /// fmi2SetInteger.
    pub set_int: SetInt,
    /// fmi2SetBoolean.
    pub set_bool: SetInt,
    /// fmi2GetReal.
    pub get_real: GetReal,
    /// fmi2GetInteger.
    pub get_int: GetInt,
    /// fmi2GetBoolean.
    pub get_bool: GetInt,
    /// fmi2GetFMUstate.
    pub get_state: GetState,
    /// fmi2SetFMUstate.
    pub set_state: SetState,
    /// fmi2FreeFMUstate.
    pub free_state: GetState,
}

impl Api {
    /// The functions of `fmu`.
    pub fn new(fmu: &Fmu) -> Api {
        // SAFETY: the FMI 2.0 signatures of these functions.
        unsafe {
            Api {
                do_step: *fmu.sym::<DoStep>("fmi2DoStep"),
                set_real: *fmu.sym::<SetReal>("fmi2SetReal"),
                set_int: *fmu.sym::<SetInt>("fmi2SetInteger"),
                set_bool: *fmu.sym::<SetInt>("fmi2SetBoolean"),
                get_real: *fmu.sym::<GetReal>("fmi2GetReal"),
                get_int: *fmu.sym::<GetInt>("fmi2GetInteger"),
                get_bool: *fmu.sym::<GetInt>("fmi2GetBoolean"),
                get_state: *fmu.sym::<GetState>("fmi2GetFMUstate"),
                set_state: *fmu.sym::<SetState>("fmi2SetFMUstate"),
                free_state: *fmu.sym::<GetState>("fmi2FreeFMUstate"),
            }
        }
    }
}

/// One live instance; freed on drop.
pub struct Instance<'a> {
    fmu: &'a Fmu,
    /// The raw component pointer.
    pub c: *mut c_void,
    /// Everything the instance logged.
    pub log: Box<Journal>,
    _callbacks: Box<Callbacks>,
}

// SAFETY: the FMU declares that instances may live on different threads (one call at a time per
// instance, which `&mut`-free use through one owner guarantees); the journal is a Mutex. This
// is exactly the property the concurrency tests check.
unsafe impl Send for Instance<'_> {}

type Call0 = unsafe extern "C" fn(*mut c_void) -> c_int;
type GetF<T> = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *mut T) -> c_int;
type SetF<T> = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *const T) -> c_int;

impl Instance<'_> {
    /// The FMU this instance belongs to.
    pub fn fmu(&self) -> &Fmu {
        self.fmu
    }

    /// Call a function that takes only the component (fmi2Terminate, fmi2Reset, ...).
    pub fn call0(&self, f: &str) -> c_int {
        // SAFETY: `f` takes only the component.
        unsafe { self.fmu.sym::<Call0>(f)(self.c) }
    }

    /// fmi2SetupExperiment with start time `t0`.
    pub fn setup(&self, t0: f64) -> c_int {
        self.setup_full(false, 0.0, t0, None)
    }
    /// fmi2SetupExperiment with every argument.
    pub fn setup_full(&self, tol_defined: bool, tol: f64, t0: f64, stop: Option<f64>) -> c_int {
        type F = unsafe extern "C" fn(*mut c_void, c_int, f64, f64, c_int, f64) -> c_int;
        unsafe {
            self.fmu.sym::<F>("fmi2SetupExperiment")(
                self.c,
                tol_defined as c_int,
                tol,
                t0,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        }
    }
    /// fmi2EnterInitializationMode.
    pub fn enter_init(&self) -> c_int {
        self.call0("fmi2EnterInitializationMode")
    }
    /// fmi2ExitInitializationMode.
    pub fn exit_init(&self) -> c_int {
        self.call0("fmi2ExitInitializationMode")
    }
    /// fmi2Terminate.
    pub fn terminate(&self) -> c_int {
        self.call0("fmi2Terminate")
    }
    /// fmi2Reset.
    pub fn reset(&self) -> c_int {
        self.call0("fmi2Reset")
    }
    /// fmi2DoStep.
    pub fn step(&self, t: f64, h: f64) -> c_int {
        type F = unsafe extern "C" fn(*mut c_void, f64, f64, c_int) -> c_int;
        unsafe { self.fmu.sym::<F>("fmi2DoStep")(self.c, t, h, 1) }
    }
    /// fmi2SetReal by names.
    pub fn set_reals(&self, names: &[&str], values: &[f64]) -> c_int {
        let vrs: Vec<c_uint> = names.iter().map(|n| self.fmu.vr(n)).collect();
        self.set_real_vrs(&vrs, values)
    }
    /// fmi2SetReal by value references.
    pub fn set_real_vrs(&self, vrs: &[c_uint], values: &[f64]) -> c_int {
        assert_eq!(vrs.len(), values.len());
        unsafe { self.fmu.sym::<SetF<f64>>("fmi2SetReal")(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    /// fmi2SetInteger by names.
    pub fn set_ints(&self, names: &[&str], values: &[c_int]) -> c_int {
        let vrs: Vec<c_uint> = names.iter().map(|n| self.fmu.vr(n)).collect();
        self.set_int_vrs(&vrs, values)
    }
    /// fmi2SetInteger by value references.
    pub fn set_int_vrs(&self, vrs: &[c_uint], values: &[c_int]) -> c_int {
        assert_eq!(vrs.len(), values.len());
        unsafe {
            self.fmu.sym::<SetF<c_int>>("fmi2SetInteger")(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        }
    }
    /// fmi2SetBoolean by names.
    pub fn set_bools(&self, names: &[&str], values: &[bool]) -> c_int {
        let vrs: Vec<c_uint> = names.iter().map(|n| self.fmu.vr(n)).collect();
        let v: Vec<c_int> = values.iter().map(|&b| b as c_int).collect();
        self.set_bool_vrs(&vrs, &v)
    }
    /// fmi2SetBoolean by value references (raw fmi2Boolean values).
    pub fn set_bool_vrs(&self, vrs: &[c_uint], values: &[c_int]) -> c_int {
        assert_eq!(vrs.len(), values.len());
        unsafe {
            self.fmu.sym::<SetF<c_int>>("fmi2SetBoolean")(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        }
    }
    /// fmi2GetReal by names; the status and the values.
    pub fn get_reals(&self, names: &[&str]) -> (c_int, Vec<f64>) {
        let vrs: Vec<c_uint> = names.iter().map(|n| self.fmu.vr(n)).collect();
        self.get_real_vrs(&vrs)
    }
    /// fmi2GetReal by value references.
    pub fn get_real_vrs(&self, vrs: &[c_uint]) -> (c_int, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe {
            self.fmu.sym::<GetF<f64>>("fmi2GetReal")(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        (s, out)
    }
    /// fmi2GetInteger by names.
    pub fn get_ints(&self, names: &[&str]) -> (c_int, Vec<c_int>) {
        let vrs: Vec<c_uint> = names.iter().map(|n| self.fmu.vr(n)).collect();
        self.get_int_vrs(&vrs)
    }
    /// fmi2GetInteger by value references.
    pub fn get_int_vrs(&self, vrs: &[c_uint]) -> (c_int, Vec<c_int>) {
        let mut out = vec![-999; vrs.len()];
        let s = unsafe {
            self.fmu.sym::<GetF<c_int>>("fmi2GetInteger")(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        (s, out)
    }
    /// fmi2GetBoolean by value references (raw fmi2Boolean values).
    pub fn get_bool_vrs(&self, vrs: &[c_uint]) -> (c_int, Vec<c_int>) {
        let mut out = vec![-999; vrs.len()];
        let s = unsafe {
            self.fmu.sym::<GetF<c_int>>("fmi2GetBoolean")(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        (s, out)
    }
    /// fmi2SetDebugLogging with the named categories (none: all of them).
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> c_int {
        let owned: Vec<CString> = categories.iter().map(|c| CString::new(*c).unwrap()).collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        type F = unsafe extern "C" fn(*mut c_void, c_int, usize, *const *const c_char) -> c_int;
        let p = if ptrs.is_empty() { std::ptr::null() } else { ptrs.as_ptr() };
        unsafe { self.fmu.sym::<F>("fmi2SetDebugLogging")(self.c, on as c_int, ptrs.len(), p) }
    }
    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> (c_int, f64) {
        type F = unsafe extern "C" fn(*mut c_void, c_int, *mut f64) -> c_int;
        let mut t = f64::NAN;
        let s = unsafe { self.fmu.sym::<F>("fmi2GetRealStatus")(self.c, LAST_SUCCESSFUL_TIME, &mut t) };
        (s, t)
    }
    /// fmi2GetFMUstate into `state` (NULL: a new state).
    pub fn get_state(&self, state: &mut *mut c_void) -> c_int {
        type F = unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int;
        unsafe { self.fmu.sym::<F>("fmi2GetFMUstate")(self.c, state) }
    }
    /// fmi2SetFMUstate.
    pub fn set_state(&self, state: *mut c_void) -> c_int {
        type F = unsafe extern "C" fn(*mut c_void, *mut c_void) -> c_int;
        unsafe { self.fmu.sym::<F>("fmi2SetFMUstate")(self.c, state) }
    }
    /// fmi2FreeFMUstate (sets `state` to NULL).
    pub fn free_state(&self, state: &mut *mut c_void) -> c_int {
        type F = unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int;
        unsafe { self.fmu.sym::<F>("fmi2FreeFMUstate")(self.c, state) }
    }
    /// fmi2SerializedFMUstateSize then fmi2SerializeFMUstate: the status and the bytes.
    pub fn serialize(&self, state: *mut c_void) -> (c_int, Vec<u8>) {
        type Size = unsafe extern "C" fn(*mut c_void, *mut c_void, *mut usize) -> c_int;
        type Ser = unsafe extern "C" fn(*mut c_void, *mut c_void, *mut c_char, usize) -> c_int;
        let mut n = 0usize;
        let s = unsafe { self.fmu.sym::<Size>("fmi2SerializedFMUstateSize")(self.c, state, &mut n) };
        if s != OK {
            return (s, Vec::new());
        }
        let mut buf = vec![0u8; n];
        let s = unsafe {
            self.fmu.sym::<Ser>("fmi2SerializeFMUstate")(self.c, state, buf.as_mut_ptr() as *mut c_char, n)
        };
        (s, buf)
    }
    /// fmi2DeSerializeFMUstate of `bytes` into `state` (NULL: a new state).
    pub fn deserialize(&self, bytes: &[u8], state: &mut *mut c_void) -> c_int {
        type De = unsafe extern "C" fn(*mut c_void, *const c_char, usize, *mut *mut c_void) -> c_int;
        unsafe {
            self.fmu.sym::<De>("fmi2DeSerializeFMUstate")(
                self.c,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                state,
            )
        }
    }
    /// Messages logged so far: (status, category, message).
    pub fn messages(&self) -> Vec<(c_int, String, String)> {
        self.log.entries().into_iter().map(|e| (e.status, e.category, e.message)).collect()
    }
    /// True when some message contains every one of `parts`.
    pub fn logged(&self, parts: &[&str]) -> bool {
        self.messages().iter().any(|(_, _, m)| parts.iter().all(|p| m.contains(p)))
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        type F = unsafe extern "C" fn(*mut c_void);
        // SAFETY: freeing the instance this host created, once.
        unsafe { self.fmu.sym::<F>("fmi2FreeInstance")(self.c) }
    }
}

/// Resident set size of this process in bytes (Linux `/proc/self/statm`).
pub fn rss_bytes() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: usize = statm.split_whitespace().nth(1).expect("rss field").parse().expect("pages");
    pages * 4096
}

/// A small deterministic PRNG (xorshift64*), for the seeded fuzz-style tests.
#[derive(Clone, Debug)]
pub struct XorShift(u64);

impl XorShift {
    /// A generator from `seed` (any value; 0 is remapped).
    pub fn new(seed: u64) -> Self {
        XorShift(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in `0..n` (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    /// One element of `items`.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Environment variable naming the case a re-executed test binary runs.
pub const CASE_VAR: &str = "GPSINS_TEST_CASE";

/// The case this process was started to run, if it is such a child.
pub fn child_case() -> Option<String> {
    std::env::var(CASE_VAR).ok()
}

/// Printed by a child when its case ran to the end.
pub fn case_done_marker(case: &str) -> String {
    format!("GPSINS-CASE-DONE {case}")
}

/// What a child process did.
#[derive(Debug)]
pub struct ChildRun {
    /// Exit status.
    pub status: std::process::ExitStatus,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

impl ChildRun {
    /// `Ok` when the child exited 0 after printing the done marker of `case`; otherwise a
    /// description (a crash by signal counts as a failure).
    pub fn verdict(&self, case: &str) -> Result<(), String> {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = self.status.signal() {
            return Err(format!("{case}: CRASHED with signal {sig}\n{}", self.tail()));
        }
        if !self.status.success() {
            return Err(format!("{case}: failed ({})\n{}", self.status, self.tail()));
        }
        if !self.stdout.contains(&case_done_marker(case)) {
            return Err(format!("{case}: the child did not run the case\n{}", self.tail()));
        }
        Ok(())
    }

    /// The end of the child's output, from its panic message when there is one.
    fn tail(&self) -> String {
        let last = |s: &str| {
            let lines: Vec<&str> = s.lines().collect();
            let from = lines
                .iter()
                .position(|l| l.contains("panicked at"))
                .unwrap_or(lines.len().saturating_sub(25));
            lines[from..].iter().take(25).copied().collect::<Vec<_>>().join("\n")
        };
        format!("--- stdout ---\n{}\n--- stderr ---\n{}", last(&self.stdout), last(&self.stderr))
    }
}

/// Run `case` in a child process: this test binary again, with only the test `entry` selected
/// and [`CASE_VAR`] set, so a crash in the FMU kills the child, not the test run.
pub fn run_child(entry: &str, case: &str, env: &[(&str, &str)]) -> ChildRun {
    let exe = std::env::current_exe().expect("current exe");
    run_command(std::process::Command::new(exe).args(child_args(entry)), case, env)
}

/// The test-harness arguments that select only `entry`.
pub fn child_args(entry: &str) -> Vec<String> {
    vec![entry.to_string(), "--exact".into(), "--nocapture".into(), "--test-threads=1".into()]
}

/// Run `cmd` as the child for `case` and collect what it did.
pub fn run_command(cmd: &mut std::process::Command, case: &str, env: &[(&str, &str)]) -> ChildRun {
    cmd.env(CASE_VAR, case).env("RUST_BACKTRACE", "0");
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().expect("spawn child");
    ChildRun {
        status: out.status,
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Run every case in its own child and panic with the list of those that failed.
pub fn run_cases_isolated(entry: &str, cases: &[String]) {
    let failures: Vec<String> =
        cases.iter().filter_map(|c| run_child(entry, c, &[]).verdict(c).err()).collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n\n")
    );
    println!("{} cases passed, each in its own process", cases.len());
}
