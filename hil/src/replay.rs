//! Replay of a parsed sensor log through an FMU, as fast as possible or paced to wall-clock
//! time at the log's own rate.
//!
//! Everything is in memory before the first step: the parsed log, the output buffer (one row
//! per communication point) and the latency samples. The stepping loop then only calls the FMU
//! (one fmi2Set per input type, fmi2DoStep, one fmi2Get per output type, straight into the
//! buffer) and reads the clock: no allocation, no I/O.
//!
//! With `realtime`, each release sleeps until `spin` (at most half the step) before it and
//! spins the rest, or with `busy_wait` spins all of it (see [`crate::timing`]).
//!
//! Latency of a step is measured from its release (the instant the loop began it; with
//! `realtime`, its deadline-paced release time) to the instant its outputs are read. In
//! real time, step k is released at `origin + (t_k - t_0)` and must be done by the release of
//! step k + 1; a step that finishes later is a deadline miss.

use crate::binding::{apply_params, Param};
use crate::error::{Error, Result};
use crate::fmi::{Fmu, Instance};
use crate::output::OutputBuffer;
use crate::sensor_log::SensorLog;
use crate::timing::{Latencies, LatencySummary, Pacer};
use std::time::{Duration, Instant};

/// A spin margin longer than any wait: never sleep.
const BUSY_WAIT: Duration = Duration::from_secs(3600);

/// How to replay.
#[derive(Clone, Debug, Default)]
pub struct ReplayOptions {
    /// Pace the steps to wall-clock time at the log's rate.
    pub realtime: bool,
    /// With `realtime`: how long before each release to stop sleeping and spin.
    pub spin: Duration,
    /// Parameters set in initialization mode.
    pub params: Vec<Param>,
    /// Set only the inputs that changed since the previous step (FMI inputs keep their
    /// values); by default every input is set at every step, as FMPy's driver does.
    pub changed_only: bool,
    /// Turn on the FMU's debug logging.
    pub logging_on: bool,
    /// With `realtime`: spin the whole wait instead of sleeping (see [`crate::timing`]).
    pub busy_wait: bool,
}

/// What a replay measured.
#[derive(Clone, Debug, Default)]
pub struct ReplaySummary {
    /// Steps taken.
    pub steps: usize,
    /// Wall-clock duration of the stepping loop (s).
    pub wall_s: f64,
    /// Step latency percentiles.
    pub latency: LatencySummary,
    /// With `realtime`: steps that finished after their deadline.
    pub deadline_misses: Option<u64>,
    /// Largest lateness of a release behind its deadline (µs, `realtime` only).
    pub release_late_max_us: Option<f64>,
    /// Calls that returned fmi2Warning.
    pub warnings: u64,
}

impl ReplaySummary {
    /// Steps per second of wall-clock time.
    pub fn steps_per_s(&self) -> f64 {
        if self.wall_s > 0.0 {
            self.steps as f64 / self.wall_s
        } else {
            0.0
        }
    }
}

/// Replay `log` through a new instance of `fmu`, filling `out` (which must have room for
/// `log.steps() + 1` rows: row 0 is read after initialization, row k + 1 after step k).
pub fn replay(
    fmu: &Fmu,
    log: &SensorLog,
    out: &mut OutputBuffer,
    opts: &ReplayOptions,
) -> Result<ReplaySummary> {
    let n = log.steps();
    if n == 0 || log.time.len() != n + 1 {
        return Err(Error::Variable(format!(
            "a log of {} times and {n} steps cannot be replayed",
            log.time.len()
        )));
    }
    let t0 = log.time[0];
    let mut inst = Instance::new(fmu, "gpsins-hil", opts.logging_on)?;
    let mut warnings = 0u64;
    let mut count = |w: bool| warnings += u64::from(w);
    count(inst.setup_experiment(t0)?);
    count(inst.enter_initialization()?);
    apply_params(&mut inst, &opts.params)?;
    count(inst.exit_initialization()?);
    count(out.read(&mut inst, 0, t0)?);

    let mut latencies = Latencies::with_capacity(n);
    let mut misses = 0u64;
    let mut late_max = Duration::ZERO;
    // Start a little ahead so the first real-time release is not already late.
    let lead = if opts.realtime { opts.spin + Duration::from_millis(2) } else { Duration::ZERO };
    let origin = Instant::now() + lead;
    let pacer = Pacer::new(origin, opts.spin);
    let b = &log.binding;
    let deltas = if opts.changed_only { log.deltas() } else { Default::default() };
    for k in 0..n {
        let (t, h) = (log.time[k], log.step[k]);
        let release = if opts.realtime {
            let due = pacer.at(t - t0);
            let margin = if opts.busy_wait { BUSY_WAIT } else { pacer.margin(h) };
            let now = pacer.wait_until(due, margin);
            late_max = late_max.max(now - due);
            due
        } else {
            Instant::now()
        };
        if opts.changed_only {
            let ((rv, rx), (iv, ix), (bv, bx)) =
                (deltas.real.row(k), deltas.integer.row(k), deltas.boolean.row(k));
            count(inst.set_reals(rv, rx)?);
            count(inst.set_integers(iv, ix)?);
            count(inst.set_booleans(bv, bx)?);
        } else {
            let row = log.row(k);
            count(b.set(&mut inst, row.real, row.integer, row.boolean)?);
        }
        count(inst.do_step(t, h)?);
        count(out.read(&mut inst, k + 1, log.time[k + 1])?);
        let done = Instant::now();
        latencies.record(done - release);
        if opts.realtime && done > pacer.at(log.time[k + 1] - t0) {
            misses += 1;
        }
    }
    if opts.realtime {
        // The replay lasts as long as the log: until the end of the last step.
        let end = log.time[n];
        pacer.wait_until(pacer.at(end - t0), pacer.margin(log.step[n - 1]));
    }
    let wall_s = (Instant::now() - origin).as_secs_f64();
    count(inst.terminate()?);
    Ok(ReplaySummary {
        steps: n,
        wall_s,
        latency: latencies.summary(),
        deadline_misses: opts.realtime.then_some(misses),
        release_late_max_us: opts.realtime.then_some(late_max.as_secs_f64() * 1e6),
        warnings,
    })
}
