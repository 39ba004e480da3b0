"""Figures of the Rust HIL runner on the paper's scenario: loosely coupled (mode 2) on the
FMU's own fixes from simulated raw GNSS, replayed as fast as possible over the whole route
(every input set at every step, and only the changed ones), and in real time at 100 Hz and
at 1 kHz."""

from __future__ import annotations

import argparse
import json
import tempfile
from dataclasses import dataclass
from pathlib import Path

from harness.cosim import StepInputs
from harness.fmu_params import gnss_params
from harness.gnss import GnssConfig, simulate_gnss
from harness.hil.binary import hil_binary, replay_log
from harness.hil.log import write_sensor_log
from harness.interface import add_fmu_argument
from harness.scenario import aided_inputs, exact_init_params
from harness.truth import FlightSettings, load_or_fly, paper_route


@dataclass
class Scenario:
    """FMU parameters and per-step inputs of one flight."""

    name: str
    params: dict[str, float | int]
    inputs: StepInputs


def head(inputs: StepInputs, n: int) -> StepInputs:
    """The first `n` steps of `inputs`."""
    return StepInputs(
        dt=inputs.dt,
        real={k: v[:n] for k, v in inputs.real.items()},
        integer={k: v[:n] for k, v in inputs.integer.items()},
        boolean={k: v[:n] for k, v in inputs.boolean.items()},
    )


def loose_raw(settings: FlightSettings, name: str, seed: int = 0) -> Scenario:
    """Mode 2 with raw GNSS (the FMU's own least-squares fixes) on the ideal IMU of a flight."""
    tr = load_or_fly(settings)
    config = GnssConfig()
    inputs = aided_inputs(tr, tr.dtheta, tr.dvel, simulate_gnss(tr, config, seed=seed), raw=True)
    params = {"mode": 2, "gravity_model": 1, **exact_init_params(tr), **gnss_params(config)}
    return Scenario(name, params, inputs)


def paper_100hz() -> Scenario:
    """The paper's full route (630 s) at the project's 100 Hz IMU."""
    return loose_raw(FlightSettings(), "paper route, 100 Hz")


def short_1khz() -> Scenario:
    """A shorter version of the route (80 s) flown with a 1 kHz IMU."""
    settings = FlightSettings(
        route=paper_route(straight_s=20.0, turn_s=10.0),
        pre_roll_s=20.0,
        imu_rate_hz=1000,
        jsbsim_rate_hz=1000,
    )
    return loose_raw(settings, "short route, 1 kHz")


def run(
    fmu: str | Path,
    seconds: float = 60.0,
    repeats: int = 5,
    rt: tuple[str, ...] = (),
    spin_us: int | None = None,
) -> dict[str, dict]:
    """Fast replays of the paper route (best and median of `repeats`, with every input set at
    each step and with `--changed-only`) and `seconds`-long real-time replays at 100 Hz and
    1 kHz; `rt` are extra runner options for the real-time runs (e.g. `--rt-priority 80
    --lock-memory`)."""
    hil_binary()
    results: dict[str, dict] = {}
    spin = ("--spin-us", str(spin_us)) if spin_us is not None else ()
    with tempfile.TemporaryDirectory(prefix="gpsins-hil-bench-") as tmp:
        tmp = Path(tmp)
        paper = paper_100hz()
        log = write_sensor_log(tmp / "paper.csv", paper.inputs)
        for key, extra in (("fast", ()), ("fast_changed_only", ("--changed-only",))):
            fast = [
                replay_log(fmu, paper.params, log, tmp / "out.csv", ("nav_lat",), False, extra)
                for _ in range(repeats)
            ]
            best = max(fast, key=lambda r: r.summary["steps_per_s"]).summary
            rates = sorted(r.summary["steps_per_s"] for r in fast)
            results[key] = {
                "scenario": paper.name,
                "steps": best["steps"],
                "steps_per_s_best": rates[-1],
                "steps_per_s_median": rates[len(rates) // 2],
                "latency_us_of_best": best["latency_us"],
            }
        for key, sc in (("realtime_100hz", paper), ("realtime_1khz", short_1khz())):
            n = round(seconds / sc.inputs.dt)
            log = write_sensor_log(tmp / f"{key}.csv", head(sc.inputs, n))
            s = replay_log(fmu, sc.params, log, tmp / "out.csv", None, True, (*rt, *spin)).summary
            results[key] = {"scenario": sc.name, **s}
    return results


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of `gpsins hil bench`."""
    add_fmu_argument(p)
    p.add_argument("--seconds", type=float, default=60.0, help="length of each real-time run")
    p.add_argument("--repeats", type=int, default=5, help="fast replays (best and median)")
    p.add_argument("--rt-priority", type=int, help="SCHED_FIFO priority of the real-time runs")
    p.add_argument("--lock-memory", action="store_true", help="mlockall in the real-time runs")
    p.add_argument("--spin-us", type=int, help="spin margin before each release")
    p.add_argument(
        "--busy-wait", action="store_true", help="spin between real-time steps instead of sleeping"
    )


def run_args(a: argparse.Namespace) -> int:
    """`gpsins hil bench`: print the figures as JSON."""
    rt: tuple[str, ...] = ()
    if a.rt_priority is not None:
        rt += ("--rt-priority", str(a.rt_priority))
    if a.lock_memory:
        rt += ("--lock-memory",)
    if a.busy_wait:
        rt += ("--busy-wait",)
    print(json.dumps(run(a.fmu, a.seconds, a.repeats, rt, a.spin_us), indent=2))
    return 0
