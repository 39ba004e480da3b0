"""Instructions per step of the master's pattern, GpsIns against the strapdown-only yardstick.

Time on a shared two-core VM moves by 10 % between runs; the number of instructions executed
does not. This runs the master-pattern benchmark (`master_pattern.rs`) under valgrind's
callgrind once per mode and library, counting only inside the calls a master makes every
step (fmi2SetReal/Integer/Boolean, fmi2DoStep, fmi2GetReal), and prints instructions per
step and their ratio. Needs valgrind (Debian `valgrind`).

    python3 tests/benches/instructions.py [--so PATH/binaries/linux64/gpsins.so] [mode ...]

with modes among `free`, `loosely`, `tightly` (substrings of the benchmark's rows).

Each ratio is held against a standing budget (`BUDGET`): the exit status is 1 when one is over
it, so a change that slows the master's step shows. The budget is the figures of session 11's
build plus about 3 %; issue 19's targets (1.5x / 2x / 3x, in time) are not met (README, Speed).
Counts assume an x86-64 with AVX2 (the kernels `filter::simd` picks); without it they are higher.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: The calls of a master's every step (their callees are counted too).
PER_STEP_CALLS = ["fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean", "fmi2DoStep", "fmi2GetReal"]
#: Steps of the benchmark's flight: 600 s at 100 Hz.
STEPS = 60_000
#: Largest instruction ratio to the yardstick accepted per mode (session 11: 2.22x, 3.44x, 4.52x).
BUDGET = {"free": 2.30, "loosely": 3.55, "tightly": 4.65}


def bench_binary() -> str:
    """Build the benchmark and return its executable."""
    out = subprocess.run(
        [
            "cargo",
            "bench",
            "-p",
            "fmu-tests",
            "--bench",
            "master_pattern",
            "--no-run",
            "--message-format=json",
        ],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if (
            msg.get("reason") == "compiler-artifact"
            and msg.get("executable")
            and "master_pattern" in msg["executable"]
        ):
            return msg["executable"]
    sys.exit("the master_pattern benchmark built no executable")


def count(binary: str, so: str, mode: str, library: str) -> int:
    """Instructions executed inside the per-step FMI calls of `library` flying `mode`."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        env = dict(
            os.environ, GPSINS_SO=so, MASTER_CASE=mode, MASTER_ALONE=library, MASTER_RUNS="1"
        )
        toggles = [f"--toggle-collect={f}" for f in PER_STEP_CALLS]
        subprocess.run(
            [
                "valgrind",
                "--tool=callgrind",
                f"--callgrind-out-file={out}",
                *toggles,
                binary,
                "--bench",
            ],
            cwd=ROOT / "tests",
            env=env,
            check=True,
            capture_output=True,
        )
        text = out.read_text()
    m = re.search(r"^(?:summary|totals): (\d+)", text, re.M)
    if not m:
        sys.exit(f"no instruction total in callgrind's output for {mode} / {library}")
    return int(m.group(1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--so",
        default=str(ROOT / "target/fmu/staging/binaries/linux64/gpsins.so"),
        help="the GpsIns library, in a staged FMU tree (default: the one `make fmu` stages)",
    )
    ap.add_argument("modes", nargs="*", default=["free", "loosely", "tightly"])
    a = ap.parse_args()
    if not Path(a.so).exists():
        sys.exit(f"{a.so} not found: run `make fmu` first")
    binary = bench_binary()
    print(f"instructions per step (callgrind, {STEPS:,} steps; set, step, get of every output)")
    print(f"{'mode':<10} {'GpsIns':>8} {'yardstick':>10} {'ratio':>7} {'budget':>7}")
    over = []
    for mode in a.modes:
        g = count(binary, a.so, mode, "gpsins") / STEPS
        y = count(binary, a.so, mode, "yardstick") / STEPS
        budget = BUDGET.get(mode)
        verdict = "" if budget is None else ("ok" if g / y <= budget else "OVER")
        if verdict == "OVER":
            over.append(mode)
        shown = "" if budget is None else f"{budget:.2f}x"
        print(f"{mode:<10} {g:>8,.0f} {y:>10,.0f} {g / y:>6.2f}x {shown:>7} {verdict}")
    if over:
        sys.exit(f"over the standing budget: {', '.join(over)}")


if __name__ == "__main__":
    main()
