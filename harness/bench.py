"""`python -m harness bench`: the harness's speed figures.

* Microseconds per co-simulation step through FMPy (`harness.cosim.run_fmu`) in each mode, on the
  paper's route with the study's inputs (Table II errors, simulated GNSS raw channels at 1 Hz,
  100 Hz IMU) and parameters (`harness.study.aided.filter_params`).
* The raw FMPy call floor: the very same `run_fmu` loop (the same set and get calls with the same
  number of values at every step) with `fmi2DoStep` replaced by a C function that does nothing
  (the C library's `fegetround`, called through ctypes with fmi2DoStep's argument types), so
  the difference is what the FMU's step itself costs.
* The wall time of the whole paper study (`harness.study.run_study`), JSBSim flight included:
  run in a fresh process with `GPSINS_CACHE` pointing at an empty folder.
* Scaling: the wall time of one loosely coupled run over a quarter, a half and all of the
  route, and of Monte Carlo campaigns (`harness.montecarlo`, loosely coupled, 2 workers) of
  2, 4 and 8 runs, each with its cost per step or per run, which stays flat when the cost grows
  linearly.

Per-step figures are the slope between a run over the whole route and a short run, so the fixed
costs (FMU extraction, instantiation, input preparation) drop out; each is the median of
`--repeat` runs, the cases interleaved so that a burst of load elsewhere hits all of them alike.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import ctypes.util
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from harness.interface import add_fmu_argument

if TYPE_CHECKING:
    from harness.cosim import StepInputs

#: Budgets of the speed issue: FMPy step over the call floor, and the whole study's wall time.
BUDGET_FLOOR_RATIO = 1.5
BUDGET_STUDY_S = 60.0

#: Steps of the short run whose time is subtracted (fixed costs).
SHORT_STEPS = 1000

#: The C library function standing in for fmi2DoStep in the floor: it takes no argument (extra
#: register arguments are ignored on the platforms the FMU is built for), touches no state and
#: returns 0 (FE_TONEAREST), i.e. fmi2OK.
NOP_FUNCTION = "fegetround"


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the `bench` command to a CLI's subparsers."""
    p = subparsers.add_parser(
        "bench",
        help="speed: us per FMPy step in each mode, the FMPy call floor, the study's wall time",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_fmu_argument(p)
    p.add_argument("--repeat", type=int, default=5, help="runs per case (median reported)")
    p.add_argument(
        "--steps", type=int, default=None, help="IMU steps per run (default: the whole route)"
    )
    p.add_argument("--level", default="low", help="Table II error level of the inputs")
    p.add_argument("--no-study", action="store_true", help="skip the paper study's wall time")
    p.add_argument("--study-repeat", type=int, default=1, help="runs of the whole study")
    p.add_argument(
        "--no-scaling", action="store_true", help="skip the flight-length and run-count scaling"
    )
    p.add_argument("--json", default=None, help="also write the figures to this file")
    p.set_defaults(func=main)
    return p


def main(args: argparse.Namespace) -> int:
    """Run the benchmarks and print the table (and write `--json`)."""
    fmu = Path(args.fmu)
    if not fmu.is_file():
        raise SystemExit(f"error: FMU {fmu} not found; build it with `make fmu`")
    print(f"machine: {machine()}")
    figures: dict[str, object] = {"machine": machine(), "fmu": str(fmu)}
    steps = step_figures(fmu, args.level, args.repeat, args.steps)
    figures["fmpy_us_per_step"] = steps
    floor = steps["floor"]["median"]
    rows = []
    for case, f in steps.items():
        ratio = f["median"] / floor
        budget = "" if case == "floor" else f"<= {BUDGET_FLOOR_RATIO:g}x floor"
        verdict = "" if case == "floor" else ("ok" if ratio <= BUDGET_FLOOR_RATIO else "MISSED")
        med, low = f"{f['median']:.2f}", f"{f['min']:.2f}"
        rows.append([_label(case), med, low, f"{ratio:.2f}x", budget, verdict])
    print(f"\nFMPy co-simulation, {steps['floor']['steps']} steps per run, median of {args.repeat}")
    _table(["case", "us/step", "min", "/ floor", "budget", ""], rows)
    if not args.no_study:
        walls = [study_wall_s(fmu) for _ in range(max(args.study_repeat, 1))]
        wall = statistics.median(walls)
        figures["study_wall_s"] = {"median": wall, "runs": walls}
        verdict = "ok" if wall <= BUDGET_STUDY_S else "MISSED"
        each = [round(w, 1) for w in walls]
        print(f"\nwhole paper study (JSBSim flight included): {wall:.1f} s wall (runs: {each} s);")
        print(f"budget {BUDGET_STUDY_S:g} s: {verdict}")
    if not args.no_scaling:
        figures["scaling"] = scaling_figures(fmu, args.level)
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + "\n")
        print(f"\nwrote {args.json}")
    return 0


def machine() -> str:
    """One line about this machine: CPU model, cores, Python."""
    model = "unknown CPU"
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    return f"{model}, {os.cpu_count()} cores, Python {sys.version.split()[0]}"


def _label(case: str) -> str:
    return "FMPy call floor (no-op step)" if case == "floor" else f"mode {case}"


def _table(header: list[str], rows: list[list[str]]) -> None:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    print("  ".join(f"{h:<{w}}" for h, w in zip(header, widths, strict=True)))
    for r in rows:
        print("  ".join(f"{c:<{w}}" for c, w in zip(r, widths, strict=True)))


def study_case(level: str) -> tuple[object, StepInputs, dict[str, float]]:
    """The truth, the study's aided inputs (IMU with the level's errors, raw GNSS channels) and
    the filter parameters (without `mode`)."""
    from harness.gnss import GnssConfig, simulate_gnss
    from harness.scenario import aided_inputs
    from harness.study.aided import GNSS_SEED, corrupted_imu, filter_params
    from harness.truth import load_or_fly

    tr = load_or_fly()
    gnss = GnssConfig()
    dtheta, dvel, _, _ = corrupted_imu(tr, level)
    sim = simulate_gnss(tr, gnss, seed=GNSS_SEED)
    inputs = aided_inputs(tr, dtheta, dvel, sim, raw=True)
    return tr, inputs, filter_params(tr, level, gnss)


def head(inputs: StepInputs, n: int) -> StepInputs:
    """The first `n` steps of `inputs`."""
    from harness.cosim import StepInputs

    return StepInputs(
        dt=inputs.dt,
        real={k: v[:n] for k, v in inputs.real.items()},
        integer={k: v[:n] for k, v in inputs.integer.items()},
        boolean={k: v[:n] for k, v in inputs.boolean.items()},
    )


class _NoStepLibrary:
    """An FMU's ctypes library whose `fmi2DoStep` is a no-op; everything else is the FMU's."""

    def __init__(self, dll: ctypes.CDLL, nop: ctypes._CFuncPtr) -> None:
        self._dll = dll
        nop.argtypes = dll.fmi2DoStep.argtypes
        nop.restype = dll.fmi2DoStep.restype
        self.fmi2DoStep = nop

    def __getattr__(self, name: str) -> object:
        return getattr(self._dll, name)


def _nop() -> ctypes._CFuncPtr:
    lib = ctypes.CDLL(ctypes.util.find_library("m") or ctypes.util.find_library("c"))
    f = getattr(lib, NOP_FUNCTION)
    f.argtypes, f.restype = [], ctypes.c_int
    if f() != 0:
        raise RuntimeError(f"{NOP_FUNCTION}() is not 0 here: it cannot stand in for fmi2DoStep")
    return f


@contextlib.contextmanager
def no_step() -> Iterator[None]:
    """Inside: `run_fmu` drives the FMU as usual except that fmi2DoStep does nothing."""
    from harness.cosim import driver

    real = driver.FMU2Slave
    nop = _nop()

    # FMPy picks the FMI version of its bindings from the class name.
    class FMU2SlaveNoStep(real):  # type: ignore[misc, valid-type]
        def __init__(self, **kwargs: object) -> None:
            super().__init__(**kwargs)
            self.dll = _NoStepLibrary(self.dll, nop)

    driver.FMU2Slave = FMU2SlaveNoStep
    try:
        yield
    finally:
        driver.FMU2Slave = real


def _wall(fmu: Path, params: dict[str, float], inputs: StepInputs) -> float:
    from harness.cosim import run_fmu

    t0 = time.perf_counter()
    run_fmu(fmu, params, inputs)
    return time.perf_counter() - t0


def step_figures(
    fmu: Path, level: str, repeat: int, steps: int | None
) -> dict[str, dict[str, float]]:
    """Microseconds per step for the floor and each mode: median, min and every run."""
    from harness.study.aided import MODES

    _, inputs, params = study_case(level)
    n = min(steps or inputs.n_steps, inputs.n_steps)
    if n <= 2 * SHORT_STEPS:
        raise SystemExit(f"error: --steps must exceed {2 * SHORT_STEPS}")
    full, short = head(inputs, n), head(inputs, SHORT_STEPS)
    cases = {"floor": {**params, "mode": MODES["LC"]}} | {
        name: {**params, "mode": code} for name, code in MODES.items()
    }
    runs: dict[str, list[float]] = {c: [] for c in cases}
    for _ in range(max(repeat, 1)):
        for case, p in cases.items():
            with no_step() if case == "floor" else contextlib.nullcontext():
                t_full, t_short = _wall(fmu, p, full), _wall(fmu, p, short)
            runs[case].append(1e6 * (t_full - t_short) / (n - SHORT_STEPS))
    return {
        c: {"median": statistics.median(r), "min": min(r), "runs": r, "steps": n}
        for c, r in runs.items()
    }


#: Flight fractions and campaign sizes of the scaling table.
FLIGHT_FRACTIONS = (0.25, 0.5, 1.0)
CAMPAIGN_RUNS = (2, 4, 8)


def scaling_figures(fmu: Path, level: str) -> dict[str, list[dict[str, float]]]:
    """Wall time against flight length (one LC run) and against the number of Monte Carlo
    runs (LC, 2 workers); print both tables."""
    from harness.montecarlo.campaign import run_campaign
    from harness.montecarlo.config import CampaignConfig
    from harness.study.aided import MODES

    _, inputs, params = study_case(level)
    p = {**params, "mode": MODES["LC"]}
    flights = []
    for frac in FLIGHT_FRACTIONS:
        n = int(inputs.n_steps * frac)
        wall = _wall(fmu, p, head(inputs, n))
        flights.append({"steps": n, "seconds_flown": n * inputs.dt, "wall_s": wall})
    rows = [
        [f"{f['seconds_flown']:.0f} s", str(f["steps"]), f"{f['wall_s']:.2f}"]
        + [f"{1e6 * f['wall_s'] / f['steps']:.2f}"]
        for f in flights
    ]
    print("\nflight length (one loosely coupled run through FMPy, fixed costs included)")
    _table(["flown", "steps", "wall s", "us/step"], rows)
    campaigns = []
    with tempfile.TemporaryDirectory(prefix="gpsins-scaling-") as tmp:
        for runs in CAMPAIGN_RUNS:
            config = CampaignConfig(runs=runs, modes=("LC",))
            out = Path(tmp) / f"runs{runs}"
            result = run_campaign(config, fmu, out, workers=2, progress=False)
            timing = result.summary["timing"]
            campaigns.append({"runs": runs, "wall_s": timing["wall_s"]})
    rows = [
        [str(c["runs"]), f"{c['wall_s']:.1f}", f"{c['wall_s'] / c['runs']:.2f}"] for c in campaigns
    ]
    print("\nMonte Carlo campaign (loosely coupled, 2 workers; cluster start-up excluded)")
    _table(["runs", "wall s", "s/run"], rows)
    return {"flight_length": flights, "campaign_runs": campaigns}


def study_wall_s(fmu: Path) -> float:
    """Wall time (s) of the whole paper study in a fresh process with an empty truth cache, so
    JSBSim flies the route; the report goes to a temporary folder."""
    code = (
        "import sys\n"
        "from harness.study import run_study\n"
        "run_study(sys.argv[1], sys.argv[2], progress=False)\n"
    )
    with tempfile.TemporaryDirectory(prefix="gpsins-bench-") as tmp:
        env = {**os.environ, "GPSINS_CACHE": str(Path(tmp) / "cache")}
        out = Path(tmp) / "report"
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-c", code, str(fmu.resolve()), str(out)],
            env=env,
            check=True,
            stdout=subprocess.DEVNULL,
        )
        return time.perf_counter() - t0


if __name__ == "__main__":
    commands = argparse.ArgumentParser(prog="python -m harness.bench").add_subparsers()
    sys.exit(main(add_parser(commands).parse_args()))
