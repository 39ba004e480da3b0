//! One FMU instance: the FMI 2.0 co-simulation state machine, the value array and the
//! navigator. Every operation checks that it is allowed in the current state.

use super::bindings::{self, Counters, Values};
use super::logger::{Category, Logger};
use super::state_blob;
use super::types::fmi2Status;
use super::variables::{Causality, VarType, Variability, ACCESS, N_VARIABLES, VARIABLES};
use crate::navigator::{ImuInput, Navigator};
use crate::vr;

/// The states of the FMI 2.0 co-simulation state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiState {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready to step (slaveInitialized / stepComplete).
    StepComplete,
    /// A step failed; only reads, terminate, reset and free are allowed.
    StepFailed,
    /// After fmi2Terminate.
    Terminated,
    /// After a call returned fmi2Error.
    Error,
    /// After a call returned fmi2Fatal.
    Fatal,
}

fn state_code(s: FmiState) -> u8 {
    s as u8
}

/// The FMI state of a blob's code. Fatal is not a state that can be saved (fmi2GetFMUstate
/// refuses it), so a blob claiming it is forged or damaged.
fn code_state(c: u8) -> Option<FmiState> {
    use FmiState::*;
    [Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error].get(c as usize).copied()
}
/// The outcome of an operation: `Ok` carries OK or Warning, `Err` the message of an error.
pub type OpResult = Result<fmi2Status, String>;

/// The part of an instance an FMU state saves and restores.
#[derive(Clone, Debug)]
pub struct Snapshot {
    state: FmiState,
    values: Box<Values>,
    start_time: f64,
    time: f64,
    nav: Option<Navigator>,
    counters: Counters,
    /// The outputs in `values` predate the last step: they are written when first read (a host
    /// that reads outputs every few steps does not pay for the solution at every step).
    outputs_stale: bool,
}

impl Snapshot {
    fn fresh() -> Self {
        let values = start_values();
        let counters = Counters::from_values(&values);
        Snapshot {
            state: FmiState::Instantiated,
            values,
            start_time: 0.0,
            time: 0.0,
            nav: None,
            counters,
            outputs_stale: false,
        }
    }

    /// Write the navigator's current solution into the outputs if they are stale.
    fn refresh_outputs(&mut self) {
        if self.outputs_stale {
            if let Some(nav) = &self.nav {
                bindings::write_solution(&mut self.values, &nav.solution());
            }
            self.outputs_stale = false;
        }
    }
}

/// An FMU instance.
#[derive(Debug)]
pub struct Instance {
    /// The instance name given by the host.
    pub name: String,
    /// The host's logger.
    pub logger: Logger,
    /// Where the FMU's resources are (unused; kept for diagnostics).
    pub resource_location: Option<String>,
    now: Snapshot,
}

/// Largest difference accepted between the host's communication point and the FMU's time (s).
const TIME_TOLERANCE: f64 = 1e-6;

/// Every parameter against the range modelDescription.xml declares for it, in the units of the
/// interface (degrees where the user gave degrees), so the message names what the user set.
/// The navigator's own physical checks follow.
fn check_declared_ranges(values: &Values) -> Result<(), String> {
    for (v, &x) in VARIABLES.iter().zip(values.iter()) {
        if v.causality != Causality::Parameter {
            continue;
        }
        let (lo, hi) = (v.min.unwrap_or(f64::NEG_INFINITY), v.max.unwrap_or(f64::INFINITY));
        if !(x >= lo && x <= hi) {
            let unit = v.unit.map(|u| format!(" {u}")).unwrap_or_default();
            return Err(format!("parameter {}: {x}{unit} is outside [{lo}, {hi}]{unit}", v.name));
        }
    }
    Ok(())
}

/// The message for a value reference that is not a variable of type `ty`.
#[cold]
fn vr_error(r: u32, ty: VarType, what: &str) -> String {
    match VARIABLES.get(r as usize) {
        Some(v) => format!("{what}: value reference {r} is {} of type {:?}, not {ty:?}", v.name, v.ty),
        None => format!("{what}: unknown value reference {r}"),
    }
}

fn start_values() -> Box<Values> {
    let mut v = Box::new([0.0; N_VARIABLES]);
    for (i, var) in VARIABLES.iter().enumerate() {
        v[i] = var.start.unwrap_or(0.0);
    }
    v
}

impl Instance {
    /// A new instance in the Instantiated state with every start value set.
    pub fn new(name: String, logger: Logger, resource_location: Option<String>) -> Self {
        Instance { name, logger, resource_location, now: Snapshot::fresh() }
    }

    /// Current state.
    pub fn state(&self) -> FmiState {
        self.now.state
    }

    /// Force the state (after an error or a caught panic).
    pub fn set_state(&mut self, s: FmiState) {
        self.now.state = s;
    }

    /// Current time of the FMU (s).
    pub fn time(&self) -> f64 {
        self.now.time
    }

    fn require(&self, what: &str, allowed: &[FmiState]) -> Result<(), String> {
        if allowed.contains(&self.now.state) {
            Ok(())
        } else {
            Err(format!("{what} is not allowed in state {:?}", self.now.state))
        }
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start_time: f64) -> OpResult {
        self.require("fmi2SetupExperiment", &[FmiState::Instantiated])?;
        if !start_time.is_finite() {
            return Err(format!("fmi2SetupExperiment: start time {start_time} is not finite"));
        }
        self.now.start_time = start_time;
        self.now.time = start_time;
        Ok(fmi2Status::OK)
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self) -> OpResult {
        self.require("fmi2EnterInitializationMode", &[FmiState::Instantiated])?;
        self.now.state = FmiState::InitializationMode;
        Ok(fmi2Status::OK)
    }

    /// fmi2ExitInitializationMode: build the navigator from the parameters.
    pub fn exit_initialization(&mut self) -> OpResult {
        self.require("fmi2ExitInitializationMode", &[FmiState::InitializationMode])?;
        check_declared_ranges(&self.now.values).map_err(|e| format!("fmi2ExitInitializationMode: {e}"))?;
        let nav = bindings::config(&self.now.values)
            .and_then(Navigator::new)
            .map_err(|e| format!("fmi2ExitInitializationMode: {e}"))?;
        bindings::write_solution(&mut self.now.values, &nav.solution());
        self.now.counters = Counters::from_values(&self.now.values);
        self.logger.log(fmi2Status::OK, Category::Events, &format!("initialized: {:?}", nav.config().mode));
        self.now.nav = Some(nav);
        self.now.state = FmiState::StepComplete;
        Ok(fmi2Status::OK)
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> OpResult {
        self.require("fmi2Terminate", &[FmiState::StepComplete, FmiState::StepFailed])?;
        self.now.state = FmiState::Terminated;
        Ok(fmi2Status::OK)
    }

    /// fmi2Reset: back to Instantiated with start values, time and counters reset.
    pub fn reset(&mut self) -> OpResult {
        if self.now.state == FmiState::Fatal {
            return Err("fmi2Reset is not allowed after a fatal error".into());
        }
        self.now = Snapshot::fresh();
        self.logger.log(fmi2Status::OK, Category::Events, "reset");
        Ok(fmi2Status::OK)
    }

    /// The index of value reference `r` if it is a variable of type `ty`.
    #[inline]
    fn check_vr(r: u32, ty: VarType, what: &str) -> Result<usize, String> {
        let i = r as usize;
        match ACCESS.get(i) {
            Some(a) if a.ty == ty => Ok(i),
            _ => Err(vr_error(r, ty, what)),
        }
    }

    /// fmi2GetReal/Integer/Boolean: `out[k]` = variable `vrs[k]`, converted from its double.
    pub fn get<T>(
        &mut self,
        vrs: &[u32],
        ty: VarType,
        what: &str,
        out: &mut [T],
        convert: impl Fn(f64) -> T,
    ) -> OpResult {
        use FmiState::*;
        self.require(what, &[InitializationMode, StepComplete, StepFailed, Terminated, Error])?;
        if self.now.state == InitializationMode {
            self.preview_initial_outputs();
        }
        self.now.refresh_outputs();
        let values = &self.now.values;
        for (o, &r) in out.iter_mut().zip(vrs) {
            *o = convert(values[Self::check_vr(r, ty, what)?]);
        }
        Ok(fmi2Status::OK)
    }

    /// In initialization mode the outputs show the initial solution of the current parameters.
    fn preview_initial_outputs(&mut self) {
        if let Ok(nav) = bindings::config(&self.now.values).and_then(Navigator::new) {
            bindings::write_solution(&mut self.now.values, &nav.solution());
        }
    }

    /// fmi2SetReal/Integer/Boolean: write values given as doubles. All references are checked
    /// before any value is written, so a refused call changes nothing.
    pub fn set(&mut self, vrs: &[u32], ty: VarType, what: &str, value: impl Fn(usize) -> f64) -> OpResult {
        use FmiState::*;
        self.require(what, &[Instantiated, InitializationMode, StepComplete])?;
        let stepping = self.now.state == StepComplete;
        let mut tuned = false;
        for (k, &r) in vrs.iter().enumerate() {
            let i = Self::check_vr(r, ty, what)?;
            let a = ACCESS[i];
            match (a.causality, a.variability) {
                (Causality::Output, _) => {
                    return Err(format!("{what}: {} is an output and cannot be set", VARIABLES[i].name))
                }
                (Causality::Parameter, Variability::Fixed) if stepping => {
                    return Err(format!(
                        "{what}: {} is a fixed parameter and cannot change after initialization",
                        VARIABLES[i].name
                    ))
                }
                (Causality::Parameter, _) if stepping => {
                    // A tunable parameter: refuse a value outside its declared range.
                    let (v, x) = (&VARIABLES[i], value(k));
                    let (lo, hi) = (v.min.unwrap_or(f64::NEG_INFINITY), v.max.unwrap_or(f64::INFINITY));
                    if !(x >= lo && x <= hi) {
                        return Err(format!("{what}: {} = {x} is outside [{lo}, {hi}]", v.name));
                    }
                    tuned = true;
                }
                _ => {}
            }
        }
        let values = &mut self.now.values;
        for (k, &r) in vrs.iter().enumerate() {
            values[r as usize] = value(k);
        }
        if tuned && vrs.contains(&(vr!("gate_sigma") as u32)) {
            // Tunable parameters reach the navigator at the next step through the config.
            if let Some(nav) = self.now.nav.as_mut() {
                nav.set_gate_sigma(self.now.values[vr!("gate_sigma")]);
            }
        }
        Ok(fmi2Status::OK)
    }

    /// fmi2DoStep: fuse the aiding valid at `t`, propagate to `t + h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> OpResult {
        self.require("fmi2DoStep", &[FmiState::StepComplete])?;
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("fmi2DoStep: communication step {h} must be positive and finite"));
        }
        if !t.is_finite() || (t - self.now.time).abs() > TIME_TOLERANCE * (1.0 + t.abs()) {
            return Err(format!(
                "fmi2DoStep: communication point {t} differs from the FMU time {}",
                self.now.time
            ));
        }
        let nav = self.now.nav.as_mut().ok_or("fmi2DoStep: navigator missing")?;
        let input = nav.config().imu_input;
        let imu = bindings::imu(&self.now.values, input, h);
        let aiding = bindings::aiding(&self.now.values, &mut self.now.counters);
        let report = nav.step(&imu, &aiding);
        for e in &report.events {
            self.logger.log(fmi2Status::OK, Category::Events, &format!("t={t}: {e}"));
        }
        self.now.outputs_stale = true;
        self.now.time = t + h;
        if report.refused.is_empty() {
            Ok(fmi2Status::OK)
        } else {
            // Name the IMU inputs in use, so the host knows which signals to look at.
            let imu = match input {
                ImuInput::Increments => "imu_dtheta_*, imu_dvel_*",
                ImuInput::Rates => "imu_gyro_*, imu_accel_*",
            };
            let msg = format!("t={t}: input refused (IMU inputs are {imu}): {}", report.refused.join("; "));
            self.logger.log(fmi2Status::Warning, Category::StatusWarning, &msg);
            Ok(fmi2Status::Warning)
        }
    }

    /// fmi2GetFMUstate: a copy of everything that evolves.
    pub fn snapshot(&self) -> Result<Snapshot, String> {
        if self.now.state == FmiState::Fatal {
            return Err("fmi2GetFMUstate is not allowed after a fatal error".into());
        }
        let mut s = self.now.clone();
        s.refresh_outputs();
        Ok(s)
    }

    /// fmi2SerializeFMUstate: the bytes of a saved state.
    pub fn serialize(s: &Snapshot) -> Result<Vec<u8>, String> {
        debug_assert!(!s.outputs_stale, "snapshots are taken with fresh outputs");
        let mut payload = Vec::with_capacity(8 * (N_VARIABLES + 8));
        payload.push(state_code(s.state));
        for x in [s.start_time, s.time] {
            payload.extend_from_slice(&x.to_le_bytes());
        }
        payload.extend_from_slice(&postcard::to_stdvec(&s.counters).map_err(|e| e.to_string())?);
        payload.extend_from_slice(&(N_VARIABLES as u32).to_le_bytes());
        for x in s.values.iter() {
            payload.extend_from_slice(&x.to_le_bytes());
        }
        let nav = postcard::to_stdvec(&s.nav).map_err(|e| format!("fmi2SerializeFMUstate: {e}"))?;
        payload.extend_from_slice(&nav);
        Ok(state_blob::seal(&payload))
    }

    /// fmi2DeSerializeFMUstate: a saved state from bytes, or why they cannot be one.
    pub fn deserialize(blob: &[u8]) -> Result<Snapshot, String> {
        let p = state_blob::open(blob)?;
        let bad = |what: &str| format!("FMU state payload is malformed ({what})");
        let take = |at: usize, n: usize| p.get(at..at + n).ok_or_else(|| bad("too short"));
        let state = code_state(*p.first().ok_or_else(|| bad("empty"))?).ok_or_else(|| bad("state"))?;
        let f64_at = |at: usize| -> Result<f64, String> {
            Ok(f64::from_le_bytes(take(at, 8)?.try_into().expect("8 bytes")))
        };
        let (start_time, time) = (f64_at(1)?, f64_at(9)?);
        let (counters, rest): (Counters, &[u8]) =
            postcard::take_from_bytes(take(17, 0).map(|_| &p[17..])?).map_err(|e| bad(&e.to_string()))?;
        let at = p.len() - rest.len();
        let n = u32::from_le_bytes(take(at, 4)?.try_into().expect("4 bytes")) as usize;
        if n != N_VARIABLES {
            return Err(format!("FMU state holds {n} variables, this build has {N_VARIABLES}"));
        }
        let mut values = Box::new([0.0; N_VARIABLES]);
        for (i, v) in values.iter_mut().enumerate() {
            *v = f64_at(at + 4 + 8 * i)?;
        }
        let nav_bytes = p.get(at + 4 + 8 * N_VARIABLES..).ok_or_else(|| bad("too short"))?;
        let (nav, tail): (Option<Navigator>, &[u8]) =
            postcard::take_from_bytes(nav_bytes).map_err(|e| bad(&e.to_string()))?;
        if !tail.is_empty() {
            return Err(bad("trailing bytes"));
        }
        Ok(Snapshot { state, values, start_time, time, nav, counters, outputs_stale: false })
    }

    /// fmi2SetFMUstate.
    pub fn restore(&mut self, s: &Snapshot) -> OpResult {
        if self.now.state == FmiState::Fatal {
            return Err("fmi2SetFMUstate is not allowed after a fatal error".into());
        }
        self.now = s.clone();
        Ok(fmi2Status::OK)
    }
}
