"""`gpsins hil ...`: write a sensor log for `gpsins-hil`, or measure the runner."""

from __future__ import annotations

import argparse

from harness.hil import bench


def cmd_log(a: argparse.Namespace) -> int:
    """Write the scenario's sensor log and print the matching --param arguments."""
    from harness.hil.binary import param_args
    from harness.hil.log import write_sensor_log

    sc = bench.paper_100hz() if a.scenario == "paper" else bench.short_1khz()
    inputs = sc.inputs
    if a.seconds is not None:
        inputs = bench.head(inputs, round(a.seconds / inputs.dt))
    write_sensor_log(a.out, inputs)
    print(" ".join(param_args(sc.params)))
    return 0


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add `hil log` and `hil bench` to a CLI's subparsers."""
    p = subparsers.add_parser("hil", help="the HIL runner: write a sensor log, measure the runner")
    sub = p.add_subparsers(dest="hil_cmd", required=True)
    s = sub.add_parser(
        "log",
        help="write a scenario's sensor log for `gpsins-hil replay`",
        description="Write the loosely coupled raw-GNSS scenario as a sensor log and print the "
        "matching --param arguments of `gpsins-hil replay`.",
    )
    s.add_argument("out", help="the CSV to write")
    s.add_argument("--scenario", choices=("paper", "1khz"), default="paper")
    s.add_argument("--seconds", type=float, help="keep only the first seconds of the flight")
    s.set_defaults(func=cmd_log)
    s = sub.add_parser("bench", help="speed and real-time figures of gpsins-hil, as JSON")
    bench.add_arguments(s)
    s.set_defaults(func=bench.run_args)
    return p
