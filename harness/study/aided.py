"""Aided runs of the study: a Table II error level, the simulated GNSS, one FMU mode."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from harness.fmu_params import gnss_params, with_bias_margin
from harness.gnss import GnssConfig, simulate_gnss
from harness.scenario import RunResult, aided_inputs, run_and_score
from harness.sensors import (
    GRADES,
    NAVIGATION_NOISE,
    ImuErrorModel,
    all_errors_case,
    apply_init_errors,
)
from harness.truth import Trajectory

#: FMU mode codes by the paper's names.
MODES = {"INS": 0, "UC": 1, "LC": 2, "TC": 3}

#: White noise added to every aided case: Table II gives biases only, and a filter needs the
#: noise its sensors really have.
NOISE = NAVIGATION_NOISE

#: Seeds of the study's random draws (IMU noise, GNSS errors), fixed for reproducibility.
IMU_SEED, GNSS_SEED = 11, 22


@dataclass(frozen=True)
class AidedCase:
    """One aided run: error level, mode and GNSS configuration."""

    level: str
    mode: str
    gnss: GnssConfig = GnssConfig()
    source: str = "raw"  # "raw": the FMU's own fix / raw channels; "pvt": external gps_* inputs
    grade: str | None = None  # an IMU grade of harness.sensors.GRADES instead of Table II errors
    imu_latency: float = 0.0  # the IMU's stamps this late against GNSS time (s)
    offset_known: bool = True  # the FMU's imu_time_offset is set to the latency
    offset_estimated: bool = False  # ... or to its estimate from the data (harness.time_offset)


def imu_model(level: str, grade: str | None = None) -> ImuErrorModel:
    """The IMU errors of a run: the level's Table II errors plus navigation-grade noise, or a
    named grade's datasheet errors."""
    return GRADES[grade] if grade else all_errors_case(level, base=NOISE).imu


@lru_cache(maxsize=8)
def _imu(tr: Trajectory, level: str, grade: str | None) -> tuple[np.ndarray, ...]:
    model = imu_model(level, grade)
    out = model.apply(tr.dtheta, tr.dvel, tr.dt_imu, np.random.default_rng(IMU_SEED))
    return out.dtheta, out.dvel, out.gyro_bias, out.accel_bias


def corrupted_imu(tr: Trajectory, level: str, grade: str | None = None) -> tuple[np.ndarray, ...]:
    """Corrupted increments and the true gyro and accelerometer biases in effect (cached per
    trajectory, level and grade; a Trajectory hashes by identity)."""
    return _imu(tr, level, grade)


def filter_params(
    tr: Trajectory, level: str, gnss: GnssConfig, grade: str | None = None
) -> dict[str, float]:
    """FMU parameters for a run: the level's initial errors, and 1-sigma matching the injected
    errors."""
    case = all_errors_case(level, base=NOISE)
    init = apply_init_errors(tr.at(0), case.init)
    sd = {
        "init_pos_sd": 5.0,
        "init_vel_sd": max(case.init.vel_n_mps, 0.05),
        "init_att_sd": max(case.init.roll_deg, 0.05),
        "init_yaw_sd": 0.5,
    }
    imu = with_bias_margin(imu_model(level, grade).fmu_parameters())
    return {"gravity_model": 1, **init, **imu, **gnss_params(gnss), **sd}


def run_case(
    fmu: str | Path,
    tr: Trajectory,
    case: AidedCase,
    name: str | None = None,
    gnss_sim: object | None = None,
    extra: dict[str, float] | None = None,
    labels: dict[str, str] | None = None,
    progress: bool = False,
) -> RunResult:
    """Run one aided case; `gnss_sim` overrides the simulated GNSS (e.g. with an outage)."""
    dtheta, dvel, _, _ = corrupted_imu(tr, case.level, case.grade)
    sim = gnss_sim if gnss_sim is not None else simulate_gnss(tr, case.gnss, seed=GNSS_SEED)
    inputs = aided_inputs(
        tr,
        dtheta,
        dvel,
        sim,
        raw=case.source == "raw",
        pvt=case.source == "pvt",
        fmu=fmu,
        imu_latency=case.imu_latency,
    )
    offset = case.imu_latency if case.offset_known else 0.0
    if case.offset_estimated:
        offset = estimated_imu_offset(tr, dvel, sim, case.imu_latency)
    params = {
        "mode": MODES[case.mode],
        **filter_params(tr, case.level, case.gnss, case.grade),
        **({"imu_time_offset": offset} if offset else {}),
        **(extra or {}),
    }
    name = name or f"{case.mode.lower()}_{case.level}"
    lab = {"case": "all_errors", "level": case.level, "mode": case.mode, **(labels or {})}
    return run_and_score(fmu, tr, name, params, inputs, labels=lab, progress=progress)


def estimated_imu_offset(tr: Trajectory, dvel: np.ndarray, sim, imu_latency: float) -> float:
    """The IMU's time offset as a user would find it: from the IMU increments and the receiver's
    velocities as the host has them (each fix set `imu_latency` early, as `aided_inputs` does),
    by `harness.time_offset.imu_offset`."""
    from harness.time_offset import imu_offset

    lag = int(round(imu_latency / tr.dt_imu))
    index = np.asarray(sim.pvt.index, int) - lag
    keep = index >= 0
    v = np.asarray(sim.pvt.v_ned)[keep]
    imu_t = np.arange(len(dvel) + 1) * tr.dt_imu
    return imu_offset(imu_t, dvel, index[keep] * tr.dt_imu, v)
