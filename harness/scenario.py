"""Building FMU runs from a truth trajectory: parameters, inputs, and scoring of the result."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness.cosim import CosimRun, StepInputs, imu_only, run_fmu
from harness.cosim.held import held_inputs, merge
from harness.interface import DEFAULT_FMU
from harness.scoring import NavErrors, metrics, nav_errors
from harness.scoring.errors import wrap_deg
from harness.truth import Trajectory


def exact_init_params(tr: Trajectory) -> dict[str, float]:
    """The FMU's init_* parameters for the truth state at the first epoch (no error)."""
    roll, pitch, yaw = np.degrees(tr.euler[0])
    return {
        "init_lat": float(np.degrees(tr.lat[0])),
        "init_lon": float(np.degrees(tr.lon[0])),
        "init_alt": float(tr.alt[0]),
        "init_vn": float(tr.v_ned[0, 0]),
        "init_ve": float(tr.v_ned[0, 1]),
        "init_vd": float(tr.v_ned[0, 2]),
        "init_roll": float(roll),
        "init_pitch": float(pitch),
        "init_yaw": float(wrap_deg(np.array(yaw))),
    }


def aided_inputs(
    tr: Trajectory,
    dtheta: np.ndarray,
    dvel: np.ndarray,
    gnss: object | None = None,
    raw: bool = True,
    pvt: bool = False,
    zupt: np.ndarray | None = None,
    fmu: str | Path = DEFAULT_FMU,
    imu_latency: float = 0.0,
) -> StepInputs:
    """Per-step FMU inputs: the IMU increments, and from a `harness.gnss.GnssSimulation` the raw
    channels (`raw`) and/or the external receiver's PVT (`pvt`), held between epochs; `zupt` an
    optional (N,) boolean of known-at-rest steps; `fmu` names the IMU inputs.

    `imu_latency` L (s, a multiple of the IMU interval): the IMU's time stamps are L late
    against GNSS time, as the FMU's `imu_time_offset` describes. The IMU stream keeps the
    truth's time (so the outputs are scored as usual) and each GNSS epoch of truth time t is
    set L earlier, at t - L, where the IMU stream shows the samples measured L before; epochs
    that would fall before the start are dropped."""
    n = tr.n_steps
    lag = int(round(imu_latency / tr.dt_imu))
    if abs(lag * tr.dt_imu - imu_latency) > 1e-9:
        raise ValueError(
            f"imu_latency {imu_latency} s is not a multiple of the IMU interval {tr.dt_imu} s"
        )
    parts = [imu_only(dtheta, dvel, tr.dt_imu, fmu=fmu)]
    for use, meas in ((raw, getattr(gnss, "raw", None)), (pvt, getattr(gnss, "pvt", None))):
        if gnss is not None and use:
            index = np.asarray(meas.index, int) - lag
            keep = index >= 0
            values = {k: np.asarray(v)[keep] for k, v in meas.fmu_inputs().items()}
            parts.append(held_inputs(n, index[keep], values))
    if zupt is not None:
        parts.append(StepInputs(dt=tr.dt_imu, boolean={"zupt": np.asarray(zupt, bool)[:n]}))
    return merge(tr.dt_imu, *parts)


@dataclass
class RunResult:
    """One scored FMU run.

    Attributes:
        name: unique run name.
        labels: descriptive labels (case, level, mode, ...), copied into the summary rows.
        run: the raw co-simulation result.
        errors: navigation errors against truth at every output epoch.
        figures: name -> (value, unit) figures of merit.
    """

    name: str
    labels: dict[str, str]
    run: CosimRun
    errors: NavErrors
    figures: dict[str, tuple[float, str]] = field(default_factory=dict)

    def rows(self) -> list[dict[str, object]]:
        """Summary rows: one per figure of merit."""
        return [
            {"run": self.name, **self.labels, "metric": k, "value": v, "unit": u}
            for k, (v, u) in self.figures.items()
        ]


def score(tr: Trajectory, run: CosimRun) -> NavErrors:
    """Errors of an FMU run against the truth at the same epochs."""
    o = run.outputs
    return nav_errors(
        run.t - run.t[0],
        o["nav_lat"],
        o["nav_lon"],
        o["nav_alt"],
        np.column_stack([o["nav_vn"], o["nav_ve"], o["nav_vd"]]),
        np.column_stack([o["nav_roll"], o["nav_pitch"], o["nav_yaw"]]),
        tr.lat,
        tr.lon,
        tr.alt,
        tr.v_ned,
        tr.euler,
    )


def run_and_score(
    fmu: str | Path,
    tr: Trajectory,
    name: str,
    params: dict[str, float],
    inputs: StepInputs | None = None,
    labels: dict[str, str] | None = None,
    progress: bool = False,
) -> RunResult:
    """Run the FMU on `inputs` (default: the truth's ideal IMU) and score it against `tr`."""
    inputs = inputs if inputs is not None else imu_only(tr.dtheta, tr.dvel, tr.dt_imu, fmu=fmu)
    run = run_fmu(fmu, params, inputs, progress=progress, label=name)
    errors = score(tr, run)
    return RunResult(
        name=name, labels=labels or {}, run=run, errors=errors, figures=metrics(errors)
    )
