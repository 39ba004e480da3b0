"""`gpsins cosim`: build the FMUs and the SSP, check FMPy runs it, fly the route in the loop."""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from pathlib import Path
from typing import TYPE_CHECKING

from harness.interface import add_fmu_argument

if TYPE_CHECKING:
    from harness.system.description import Scenario

#: Where the Python FMUs are built (as `harness.system.fmu_build.DEFAULT_DIR`).
DEFAULT_DIR = Path(__file__).resolve().parents[2] / "target" / "system"


def initial_truth(s: Scenario) -> dict:
    """The truth at time 0 (after the pre-roll), as the aircraft FMU will report it."""
    from harness.system.aircraft import Aircraft

    a = Aircraft(s.flight)
    st = a.state()
    a.close()
    return {"lat": st.lat, "lon": st.lon, "alt": st.alt, "v_ned": st.v_ned, "euler": st.euler}


def fmpy_check(base: Scenario, fmus: dict, out: Path, steps: int) -> dict:
    """Run short SSP packages of `steps` and 3 x `steps` through FMPy's simulate_ssp (warnings
    are errors); the difference of their wall times gives FMPy's cost per step."""
    import warnings

    from harness.system.description import describe
    from harness.system.fmpy_runner import run_with_fmpy
    from harness.system.ssp import write_ssp

    walls = []
    for n in (steps, 3 * steps):
        short = dataclasses.replace(base, duration_s=n * base.step)
        ssp = write_ssp(describe(short, initial_truth(short)), fmus, out / "fmpy_check.ssp")
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            result, wall = run_with_fmpy(ssp, short.n_steps, short.step)
        walls.append(wall)
    per_step = (walls[1] - walls[0]) / (2 * steps)
    return {
        "steps": [steps, 3 * steps],
        "wall_s": [round(w, 2) for w in walls],
        "ms_per_step": round(1e3 * per_step, 2),
        "route_estimate_s": round(per_step * base.n_steps, 0),
        "connectors": len(result.dtype.names) - 1,
    }


def cmd_cosim(args: argparse.Namespace) -> int:
    """Build, package, check with FMPy and run the closed loop; write the report."""
    from harness.cli import _fmu, print_table
    from harness.system.closed_loop import closed_loop_runs, loop_errors
    from harness.system.description import Scenario, describe
    from harness.system.fmu_build import build_fmus
    from harness.system.ssp import write_ssp
    from harness.system.system_report import table, write_report

    fmus = dict(build_fmus(args.fmus))
    fmus["gpsins.fmu"] = _fmu(args.fmu)
    out = Path(args.out)
    base = Scenario(duration_s=args.duration)
    extra: dict = {}
    ssp = write_ssp(describe(base, initial_truth(base)), fmus, out / "gpsins_system.ssp")
    print(f"SSP: {ssp}")
    if args.fmpy_steps > 0:
        extra["fmpy_ssp"] = fmpy_check(base, fmus, out, args.fmpy_steps)
        f = extra["fmpy_ssp"]
        print(
            f"FMPy simulate_ssp: {f['ms_per_step']} ms per step, the route in about "
            f"{f['route_estimate_s']:.0f} s; {f['connectors']} connectors"
        )
    modes = tuple(m for m in args.modes.split(",") if m)
    t0 = time.perf_counter()
    runs = closed_loop_runs(
        fmus, modes, base, with_truth=not args.no_truth, progress=not args.quiet
    )
    errors = {name: loop_errors(r) for name, r in runs.items()}
    digest = write_report(out, runs, errors, extra)
    header, rows = table(digest)
    print_table(header, rows, "cross-track (true track) and navigation error, m")
    for name, r in runs.items():
        print(
            f"{name}: {r.total_cpu_s:.1f} s CPU, {r.total_wall_s:.1f} s wall for "
            f"{r.scenario.duration_s} s flown (stepping alone {r.cpu_s:.1f} s CPU)"
        )
    print(f"report: {out}/index.html  ({time.perf_counter() - t0:.1f} s)")
    return 0 if all(math.isfinite(r.cpu_s) for r in runs.values()) else 1


def add_parser(sub) -> None:
    """Register `cosim` on the harness's command line."""
    s = sub.add_parser(
        "cosim",
        help="the system co-simulation: aircraft, sensors, GpsIns, "
        "guidance as FMUs, an SSP package, navigation in the loop",
    )
    add_fmu_argument(s)
    s.add_argument("--fmus", default=str(DEFAULT_DIR), help="where to build the Python FMUs")
    s.add_argument("--out", default="report/cosim")
    s.add_argument("--duration", type=float, default=630.0, help="flown time (s)")
    s.add_argument("--modes", default="INS,LC,TC", help="GpsIns modes steering the aircraft")
    s.add_argument("--no-truth", action="store_true", help="skip the run steered by the truth")
    s.add_argument(
        "--fmpy-steps",
        type=int,
        default=100,
        help="steps of the SSP run through FMPy's simulate_ssp (0: skip)",
    )
    s.add_argument("--quiet", action="store_true", help="no progress bars")
    s.set_defaults(func=cmd_cosim)
