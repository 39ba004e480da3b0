"""Build the aircraft, sensor and guidance FMUs with pythonfmu into one folder.

A pythonfmu FMU carries its script and pythonfmu's binary; the script imports `harness` from
the Python environment the host process (or, in another tool, the Python on its PATH and
PYTHONPATH) provides, with jsbsim, numpy and the harness installed.
"""

from __future__ import annotations

from pathlib import Path

from pythonfmu.builder import FmuBuilder

HERE = Path(__file__).resolve().parent

#: FMU file name -> the pythonfmu script that defines it.
SCRIPTS = {
    "Aircraft.fmu": HERE / "aircraft_fmu.py",
    "Sensors.fmu": HERE / "sensor_fmu.py",
    "Guidance.fmu": HERE / "guidance_fmu.py",
}

#: Default folder of the built FMUs.
DEFAULT_DIR = HERE.parents[1] / "target" / "system"


def build_fmus(dest: str | Path = DEFAULT_DIR, force: bool = False) -> dict[str, Path]:
    """Build each FMU whose file is missing or older than the harness sources; return them."""
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    newest = max(p.stat().st_mtime for p in HERE.glob("*.py"))
    out = {}
    for name, script in SCRIPTS.items():
        path = dest / name
        if force or not path.exists() or path.stat().st_mtime < newest:
            FmuBuilder.build_FMU(script, dest=dest)
        out[name] = path
    return out
