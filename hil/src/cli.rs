//! Command-line parsing (no dependencies): `replay` and `udp` with `--name value` or
//! `--name=value` options.

use crate::binding::Param;
use crate::error::{Error, Result};
use crate::rt::RtSettings;
use std::path::PathBuf;
use std::time::Duration;

/// The help text.
pub const USAGE: &str = "\
gpsins-hil: run an FMI 2.0 co-simulation FMU on a real-time loop, without Python

USAGE:
  gpsins-hil replay --fmu F --input LOG --output OUT [--realtime] [--spin-us N] [--busy-wait]
                    [--param name=value ...] [--outputs name,name,...] [--changed-only]
                    [RT] [--log]
  gpsins-hil udp --fmu F --listen ADDR --send ADDR [--param name=value ...]
                 [--count N] [--idle-timeout S] [--max-gap S] [RT] [--log]
  RT: [--rt-priority P] [--lock-memory]

replay   steps the FMU through a recorded sensor log (CSV: `time`, optional `step_size`, then
         input variables; one row per communication point, the last row only ends the previous
         step) and writes the outputs as CSV (`time` then the outputs, every bit preserved).
         --realtime paces the steps to wall-clock time at the log's rate (absolute deadlines,
         sleep, then spin for the last --spin-us microseconds, default 200, at most half a
         step) and counts deadline misses. --busy-wait never sleeps between steps: on a
         virtual machine a sleeping vCPU can wake a millisecond late; spinning keeps it
         running (with --rt-priority it needs RT throttling off, sched_rt_runtime_us = -1). --outputs picks the variables written (default:
         every output). --changed-only sets only the inputs that changed since the previous
         row (by default every input is set at every step).
udp      receives sensor packets (version 1, see the crate documentation), steps the FMU once
         per packet and sends a navigation packet back to --send. Malformed, duplicate and
         out-of-order packets are counted and refused. Ends after --count N datagrams, after
         --idle-timeout S seconds without one, or on SIGINT/SIGTERM. --max-gap (default 1 s) is
         the largest time gap covered by held-input steps.

Both print one JSON summary line on stdout. --param sets a parameter in initialization mode
(repeat it); --log turns on the FMU's debug logging. --rt-priority runs the stepping thread
under SCHED_FIFO at priority P (1..99) and --lock-memory locks the process's memory (both need
root or CAP_SYS_NICE / CAP_IPC_LOCK). Exit status: 0 done, 1 failed, 2 usage.
";

/// Options of `replay`.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayArgs {
    /// The FMU (archive or extracted folder).
    pub fmu: PathBuf,
    /// The sensor log.
    pub input: PathBuf,
    /// The output CSV.
    pub output: PathBuf,
    /// Pace to wall-clock time.
    pub realtime: bool,
    /// Spin margin before each release.
    pub spin: Duration,
    /// Parameters.
    pub params: Vec<Param>,
    /// Variables written, default every output.
    pub outputs: Option<Vec<String>>,
    /// Set only the inputs that changed.
    pub changed_only: bool,
    /// With `realtime`: spin between steps instead of sleeping.
    pub busy_wait: bool,
    /// Real-time scheduling and memory locking.
    pub rt: RtSettings,
    /// FMU debug logging.
    pub log: bool,
}

/// Options of `udp`.
#[derive(Clone, Debug, PartialEq)]
pub struct UdpArgs {
    /// The FMU.
    pub fmu: PathBuf,
    /// Address to listen on.
    pub listen: String,
    /// Address replies go to.
    pub send: String,
    /// Parameters.
    pub params: Vec<Param>,
    /// Stop after this many datagrams.
    pub count: Option<u64>,
    /// Stop after this long without a datagram.
    pub idle_timeout: Option<Duration>,
    /// Largest time gap filled with held inputs (s).
    pub max_gap: f64,
    /// Real-time scheduling and memory locking.
    pub rt: RtSettings,
    /// FMU debug logging.
    pub log: bool,
}

/// A parsed command line.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Replay a log.
    Replay(ReplayArgs),
    /// Run the UDP bridge.
    Udp(UdpArgs),
    /// Print the help.
    Help,
    /// Print the version.
    Version,
}

fn usage(m: String) -> Error {
    Error::Usage(m)
}

/// Options as (name, value) pairs; flags get `None`.
fn options(args: &[String], flags: &[&str], valued: &[&str]) -> Result<Vec<(String, Option<String>)>> {
    let mut out = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let (name, inline) = match a.split_once('=') {
            Some((n, v)) if a.starts_with("--") => (n.to_string(), Some(v.to_string())),
            _ => (a.clone(), None),
        };
        if flags.contains(&name.as_str()) {
            if inline.is_some() {
                return Err(usage(format!("{name} takes no value")));
            }
            out.push((name, None));
        } else if valued.contains(&name.as_str()) {
            let value = match inline {
                Some(v) => v,
                None => it.next().cloned().ok_or_else(|| usage(format!("{name} needs a value")))?,
            };
            out.push((name, Some(value)));
        } else if name.starts_with('-') {
            return Err(usage(format!("unknown option {name}")));
        } else {
            return Err(usage(format!("unexpected argument {a:?}")));
        }
    }
    Ok(out)
}

fn single<'a>(opts: &'a [(String, Option<String>)], name: &str) -> Result<Option<&'a str>> {
    let mut found = opts.iter().filter(|(n, _)| n == name).filter_map(|(_, v)| v.as_deref());
    let first = found.next();
    if found.next().is_some() {
        return Err(usage(format!("{name} given more than once")));
    }
    Ok(first)
}

fn required<'a>(opts: &'a [(String, Option<String>)], name: &str) -> Result<&'a str> {
    single(opts, name)?.ok_or_else(|| usage(format!("{name} is required")))
}

fn flag(opts: &[(String, Option<String>)], name: &str) -> bool {
    opts.iter().any(|(n, _)| n == name)
}

fn params(opts: &[(String, Option<String>)]) -> Result<Vec<Param>> {
    opts.iter().filter(|(n, _)| n == "--param").filter_map(|(_, v)| v.as_deref()).map(Param::parse).collect()
}

fn rt(opts: &[(String, Option<String>)]) -> Result<RtSettings> {
    let fifo_priority = single(opts, "--rt-priority")?
        .map(|t| t.trim().parse::<i32>().map_err(|_| usage(format!("--rt-priority {t:?}: expected 1..99"))))
        .transpose()?;
    Ok(RtSettings { fifo_priority, lock_memory: flag(opts, "--lock-memory") })
}

fn seconds(name: &str, text: &str) -> Result<f64> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|s| s.is_finite() && *s >= 0.0)
        .ok_or_else(|| usage(format!("{name} {text:?}: expected a number of seconds")))
}

/// Parse the arguments after the program name.
pub fn parse(args: &[String]) -> Result<Command> {
    let Some((command, rest)) = args.split_first() else {
        return Err(usage("no command given: replay or udp".into()));
    };
    match command.as_str() {
        "-h" | "--help" | "help" => Ok(Command::Help),
        "-V" | "--version" => Ok(Command::Version),
        "replay" => {
            let o = options(
                rest,
                &["--realtime", "--log", "--lock-memory", "--changed-only", "--busy-wait"],
                &["--fmu", "--input", "--output", "--spin-us", "--param", "--outputs", "--rt-priority"],
            )?;
            let spin_us = match single(&o, "--spin-us")? {
                None => 200,
                Some(t) => t
                    .trim()
                    .parse::<u64>()
                    .map_err(|_| usage(format!("--spin-us {t:?}: expected microseconds")))?,
            };
            let outputs = single(&o, "--outputs")?.map(|list| {
                list.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect::<Vec<_>>()
            });
            if outputs.as_ref().is_some_and(|v| v.is_empty()) {
                return Err(usage("--outputs names no variable".into()));
            }
            Ok(Command::Replay(ReplayArgs {
                fmu: required(&o, "--fmu")?.into(),
                input: required(&o, "--input")?.into(),
                output: required(&o, "--output")?.into(),
                realtime: flag(&o, "--realtime"),
                spin: Duration::from_micros(spin_us),
                params: params(&o)?,
                outputs,
                changed_only: flag(&o, "--changed-only"),
                busy_wait: flag(&o, "--busy-wait"),
                rt: rt(&o)?,
                log: flag(&o, "--log"),
            }))
        }
        "udp" => {
            let o = options(
                rest,
                &["--log", "--lock-memory"],
                &[
                    "--fmu",
                    "--listen",
                    "--send",
                    "--param",
                    "--count",
                    "--idle-timeout",
                    "--max-gap",
                    "--rt-priority",
                ],
            )?;
            let count = single(&o, "--count")?
                .map(|t| {
                    t.trim().parse::<u64>().map_err(|_| usage(format!("--count {t:?}: expected a count")))
                })
                .transpose()?;
            let idle_timeout = single(&o, "--idle-timeout")?
                .map(|t| seconds("--idle-timeout", t).map(Duration::from_secs_f64))
                .transpose()?;
            let max_gap =
                single(&o, "--max-gap")?.map(|t| seconds("--max-gap", t)).transpose()?.unwrap_or(1.0);
            Ok(Command::Udp(UdpArgs {
                fmu: required(&o, "--fmu")?.into(),
                listen: required(&o, "--listen")?.to_string(),
                send: required(&o, "--send")?.to_string(),
                params: params(&o)?,
                count,
                idle_timeout,
                max_gap,
                rt: rt(&o)?,
                log: flag(&o, "--log"),
            }))
        }
        other => Err(usage(format!("unknown command {other:?}: replay or udp"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn replay_options() {
        let c = parse(&args(
            "replay --fmu a.fmu --input in.csv --output=out.csv --realtime --param mode=2 \
             --param=gate_sigma=5 --outputs nav_lat,nav_lon --spin-us 50 --rt-priority 80 --lock-memory",
        ))
        .unwrap();
        let Command::Replay(r) = c else { panic!("{c:?}") };
        assert_eq!((r.fmu, r.input, r.output), ("a.fmu".into(), "in.csv".into(), "out.csv".into()));
        assert!(r.realtime && !r.log && !r.busy_wait);
        assert_eq!(r.spin, Duration::from_micros(50));
        assert_eq!(r.params[1], Param { name: "gate_sigma".into(), value: "5".into() });
        assert_eq!(r.outputs.unwrap(), ["nav_lat", "nav_lon"]);
        assert_eq!(r.rt, RtSettings { fifo_priority: Some(80), lock_memory: true });
        let c = parse(&args("replay --fmu a --input b --output c --realtime --busy-wait")).unwrap();
        let Command::Replay(r) = c else { panic!("{c:?}") };
        assert!(r.busy_wait);
    }

    #[test]
    fn udp_options() {
        let c =
            parse(&args("udp --fmu f --listen 127.0.0.1:0 --send 127.0.0.1:9 --count 10 --idle-timeout 2.5"));
        let Command::Udp(u) = c.unwrap() else { panic!() };
        assert_eq!((u.count, u.idle_timeout, u.max_gap), (Some(10), Some(Duration::from_millis(2500)), 1.0));
    }

    #[test]
    fn mistakes_are_usage_errors() {
        for (line, expect) in [
            ("", "no command"),
            ("fly", "unknown command"),
            ("replay --fmu a --input b", "--output is required"),
            ("replay --fmu a --input b --output c --bogus", "unknown option --bogus"),
            ("replay --fmu a --input b --output c --fmu d", "more than once"),
            ("replay --fmu a --input b --output c --param x", "expected name=value"),
            ("replay --fmu a --input b --output c --realtime=1", "takes no value"),
            ("replay --fmu", "--fmu needs a value"),
            ("udp --fmu a --listen b --send c --count -1", "expected a count"),
            ("udp --fmu a --listen b --send c --idle-timeout soon", "seconds"),
        ] {
            let e = parse(&args(line)).unwrap_err();
            assert!(matches!(e, Error::Usage(_)) && e.to_string().contains(expect), "{line}: {e}");
        }
        assert_eq!(parse(&args("--help")).unwrap(), Command::Help);
    }
}
