//! The two commands, from parsed arguments to the summary line.

use crate::binding::{resolve_params, Binding, Role};
use crate::cli::{ReplayArgs, UdpArgs};
use crate::error::{io_at, Result};
use crate::fmi::Fmu;
use crate::output::OutputBuffer;
use crate::replay::{replay, ReplayOptions};
use crate::rt::current_fifo_priority;
use crate::sensor_log::SensorLog;
use crate::udp::{bridge, stop_on_signals, UdpOptions};
use std::fs::File;
use std::io::BufWriter;

/// `replay`: parse the log, step through it, write the outputs; returns the JSON summary line.
pub fn run_replay(a: &ReplayArgs) -> Result<String> {
    let fmu = Fmu::open(&a.common.fmu)?;
    let md = fmu.model();
    resolve_params(md, &a.common.params)?;
    let log = SensorLog::read(&a.input, md)?;
    let names = a.outputs.clone().unwrap_or_else(|| md.output_names());
    let binding = Binding::resolve(md, &names, Role::Read, "output")?;
    // Open the output before stepping, so a bad path fails at once, not after the run.
    let file = File::create(&a.output).map_err(io_at(&a.output))?;
    let mut out = OutputBuffer::new(binding, log.steps() + 1);
    let opts = ReplayOptions {
        realtime: a.realtime,
        spin: a.spin,
        params: a.common.params.clone(),
        changed_only: a.changed_only,
        logging_on: a.common.log,
        busy_wait: a.busy_wait,
    };
    if a.busy_wait && a.common.fifo_priority.is_some() && !rt_throttling_off() {
        return Err(crate::error::Error::Usage(
            "--busy-wait with --rt-priority: a SCHED_FIFO thread that never sleeps is stopped by the \
             kernel's RT throttling (50 ms in every second by default); turn it off first \
             (echo -1 > /proc/sys/kernel/sched_rt_runtime_us) or busy-wait without --rt-priority"
                .into(),
        ));
    }
    a.common.rt().apply()?;
    let summary = replay(&fmu, &log, &mut out, &opts)?;
    out.write_csv(BufWriter::with_capacity(1 << 20, file)).map_err(io_at(&a.output))?;
    Ok(crate::summary::replay_json(&summary, a.realtime, current_fifo_priority()))
}

/// True when the kernel does not throttle real-time threads (`sched_rt_runtime_us` is -1).
fn rt_throttling_off() -> bool {
    std::fs::read_to_string("/proc/sys/kernel/sched_rt_runtime_us").is_ok_and(|s| s.trim() == "-1")
}

/// `udp`: run the bridge; announces the bound address on stderr; returns the summary line.
pub fn run_udp(a: &UdpArgs) -> Result<String> {
    let fmu = Fmu::open(&a.common.fmu)?;
    let opts = UdpOptions {
        listen: a.listen.clone(),
        send: a.send.clone(),
        params: a.common.params.clone(),
        count: a.count,
        idle_timeout: a.idle_timeout,
        max_gap: a.max_gap,
        logging_on: a.common.log,
        ..UdpOptions::default()
    };
    stop_on_signals();
    a.common.rt().apply()?;
    let summary = bridge(&fmu, &opts, |addr| eprintln!("gpsins-hil udp: listening on {addr}"))?;
    Ok(crate::summary::udp_json(&summary, current_fifo_priority()))
}
