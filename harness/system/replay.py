"""Today's replay of a system run: its truth through the harness's batch sensors and the
FMPy-driven GpsIns run (`harness.scenario`), for checking the co-simulation against it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from harness.cosim import CosimRun, run_fmu
from harness.gnss import simulate_gnss
from harness.scenario import aided_inputs
from harness.sensors import LEVELS
from harness.system.description import TRUTH, describe
from harness.system.master import NAV_OUTPUTS, SystemRun
from harness.system.sensor_models import GRADE_CODES, gnss_for, imu_for
from harness.truth import Trajectory


def trajectory_of(run: SystemRun) -> Trajectory:
    """The aircraft FMU's outputs as a truth Trajectory (time 0 = the first output)."""
    o, dt, n = run.truth, run.scenario.step, run.scenario.n_steps
    dtheta = np.column_stack([o[f"dtheta_{a}"][1:] for a in "xyz"])
    dvel = np.column_stack([o[f"dvel_{a}"][1:] for a in "xyz"])
    zeros = np.zeros((n + 1, 3))
    return Trajectory(
        dt_imu=dt,
        t=np.arange(n + 1) * dt,
        lat=o["lat"].copy(),
        lon=o["lon"].copy(),
        alt=o["alt"].copy(),
        v_ned=np.column_stack([o["vn"], o["ve"], o["vd"]]),
        euler=np.column_stack([o["roll"], o["pitch"], o["yaw"]]),
        dtheta=dtheta,
        dvel=dvel,
        gyro=dtheta / dt,
        accel=dvel / dt,
        gyro_inst=zeros,  # not output by the aircraft FMU; unused by the replay
        accel_inst=zeros,
        leg=np.zeros(n + 1, dtype=np.int16),
    )


def replay(run: SystemRun, gpsins_fmu: str | Path) -> CosimRun:
    """Replay the run's truth the harness's way: `ImuErrorModel.apply` and `simulate_gnss` on
    the whole record, `aided_inputs`, and `run_fmu` with the same GpsIns parameters."""
    s = run.scenario
    tr = trajectory_of(run)
    level, grade = LEVELS.index(s.level), GRADE_CODES.index(s.grade)
    imu = imu_for(level, grade).apply(
        tr.dtheta, tr.dvel, tr.dt_imu, np.random.default_rng(s.imu_seed)
    )
    sim = simulate_gnss(tr, gnss_for(s.coverage), seed=s.gnss_seed)
    initial = tr.at(0)
    params = {c.name: c.parameters for c in describe(s, initial).components}["gpsins"]
    inputs = aided_inputs(tr, imu.dtheta, imu.dvel, sim, raw=True)
    return run_fmu(gpsins_fmu, params, inputs, outputs=NAV_OUTPUTS)


__all__ = ["TRUTH", "replay", "trajectory_of"]
