"""The replay's communication points and the inputs set at each.

Communication points are the IMU sample times, plus every GNSS epoch time that falls between two
samples (more than `SNAP` from either), so each fix is fused at its own time; a fix closer than
`SNAP` to a sample is fused at that sample (an error of at most `SNAP` s). Each sample is taken
to describe the interval that ends at it (the rate a sensor outputs at t_i is its mean over
[t_{i-1}, t_i]), and the rates are given as rates (`imu_input=1`), so a step split by a GNSS epoch
keeps the sample's rate on both parts.

FMU time is GPST minus `origin` (the whole GPST second at or before the first sample), so
steps of a few ms keep full double precision.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.cosim import StepInputs
from harness.cosim.held import held_inputs, merge

#: A GNSS epoch closer than this to an IMU sample is fused at the sample (s).
SNAP = 2e-4


@dataclass
class Timeline:
    """Communication points and inputs of one replay.

    Attributes:
        origin: GPST (Unix-style s) of FMU time 0.
        inputs: the per-step inputs, with `times` = the communication points (FMU time).
        fix_step: (M,) the step index at which each fed GNSS epoch is set.
        fix_time: (M,) GPST of each fed epoch.
    """

    origin: float
    inputs: StepInputs
    fix_step: np.ndarray
    fix_time: np.ndarray


def build_timeline(
    imu_time: np.ndarray,
    gyro: np.ndarray,
    accel: np.ndarray,
    fix_time: np.ndarray,
    fix_values: dict[str, np.ndarray],
    imu_names: tuple[str, ...],
) -> Timeline:
    """Inputs over [imu_time[0], imu_time[-1]] with the fixes (inside that span) at their times.

    `fix_values` maps FMU input names (`gps_lat`, ...) to per-fix values; `gps_fix` counts.
    `imu_names` are the FMU's six rate inputs (its `imu_rates` group: gyro x/y/z, accel x/y/z).
    """
    origin = float(np.floor(imu_time[0]))
    ti = imu_time - origin
    tf = np.asarray(fix_time) - origin
    if not np.all(np.diff(ti) > 0):
        raise ValueError("IMU times must increase strictly")
    # where each fix goes: at a sample if within SNAP, else a new point between samples
    near = np.clip(np.searchsorted(ti, tf), 1, len(ti) - 1)
    left, right = ti[near - 1], ti[near]
    at = np.where(tf - left <= right - tf, left, right)
    snapped = np.abs(at - tf) <= SNAP
    points = np.union1d(ti, tf[~snapped])
    n = len(points) - 1
    # the sample describing step [p_k, p_k+1] is the first at or after p_k+1
    sample = np.searchsorted(ti, points[1:] - SNAP / 2, side="left")
    rates = np.hstack([gyro, accel])[sample]
    imu = StepInputs(dt=1.0, real={name: rates[:, i] for i, name in enumerate(imu_names)})
    where = np.where(snapped, at, tf)
    fix_step = np.searchsorted(points, where - SNAP / 4)
    if len(fix_step) and fix_step.max() >= n:
        raise ValueError("a fix at or after the last IMU sample cannot be fused")
    values = dict(fix_values)
    values["gps_fix"] = np.arange(1, len(tf) + 1, dtype=np.int32)
    gnss = held_inputs(n, fix_step, values) if len(tf) else StepInputs(dt=1.0)
    dt = float(np.median(np.diff(ti)))
    inputs = merge(dt, imu, gnss)
    inputs.times = points
    return Timeline(origin, inputs, fix_step, np.asarray(fix_time))
