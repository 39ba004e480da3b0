"""Sensor logs for `gpsins-hil replay`, written from any scenario's `StepInputs`.

Format (see the hil crate's `sensor_log` module): a header `time,step_size,<input names>`, one
row per communication step with the time t_k, the step h and the inputs set at t_k, and a final
row holding only the end time. Times are written as `run_fmu` computes them
(`start_time + k * dt`) and every value with `repr`, so the runner passes the FMU exactly the
numbers FMPy would.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from harness.cosim import StepInputs


def _column(values: np.ndarray, kind: str) -> list[str]:
    if kind == "real":
        return [repr(x) for x in np.asarray(values, dtype=float).tolist()]
    if kind == "integer":
        return [str(x) for x in np.asarray(values).astype(np.int64).tolist()]
    return ["1" if x else "0" for x in np.asarray(values, dtype=bool).tolist()]


def log_times(n_steps: int, dt: float, start_time: float = 0.0) -> list[float]:
    """Communication points t_0..t_N, computed as the FMPy driver computes them."""
    return [start_time] + [start_time + (k + 1) * dt for k in range(n_steps)]


def write_sensor_log(path: str | Path, inputs: StepInputs, start_time: float = 0.0) -> Path:
    """Write `inputs` as a sensor log at `path` (N steps: N + 1 rows); return the path."""
    inputs.check()
    n = inputs.n_steps
    names: list[str] = []
    columns: list[list[str]] = []
    for kind in ("real", "integer", "boolean"):
        for name, values in getattr(inputs, kind).items():
            names.append(name)
            columns.append(_column(values, kind))
    if inputs.times is None:
        points = log_times(n, inputs.dt, start_time)
        steps = [float(inputs.dt)] * n
    else:  # variable steps: h_k = t_{k+1} - t_k, as the FMPy driver computes it
        points = [float(x) for x in inputs.times]
        steps = [points[k + 1] - points[k] for k in range(n)]
    times = [repr(t) for t in points]
    path = Path(path)
    with path.open("w", encoding="ascii", newline="\n") as f:
        f.write(",".join(["time", "step_size", *names]) + "\n")
        for k, row in enumerate(zip(*columns, strict=True)):
            f.write(f"{times[k]},{steps[k]!r},{','.join(row)}\n")
        f.write(times[n] + "\n")
    return path
