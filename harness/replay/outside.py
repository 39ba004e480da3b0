"""Development fallback, `--outside`: mounting or alignment done by the harness, not the FMU.

For an FMU that lacks `imu_mount_*` (part `mount`): the samples are rotated to the body axes
here with the config's `imu_mount_*` (the interface's convention, v_b = C_sb v_s with
C_sb = Rz(yaw) Ry(pitch) Rx(roll)). For an FMU that refuses `align=2` (part `align`): the FMU
starts from `init_*` (`align=0`) computed here:
level from the mean specific force over the first `align_time` s (the log must start at rest),
heading such that the gyro-propagated heading equals the GNSS course at the first fix with
`align_speed` (rotating the start about the vertical rotates the whole attitude history the
same way; the Earth's rate over the wait is neglected), position and velocity from the fix
nearest the start. Names of the new FMU features that the FMU lacks are dropped and listed.
This is not what a user gets from the FMU; the report says when it was used.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmpy import read_model_description
from scipy.spatial.transform import Rotation

from harness.cosim import StepInputs, run_fmu
from harness.cosim.driver import FmuError
from harness.replay.config import ConfigError
from harness.replay.sources import receiver_velocity

MOUNT = ("imu_mount_roll", "imu_mount_pitch", "imu_mount_yaw")
PARTS = frozenset({"mount", "align"})


def missing_features(fmu: str | Path) -> frozenset[str]:
    """The parts the FMU cannot do itself (for `--outside auto`): `mount` if it has no
    `imu_mount_*`, `align` if it refuses `align=2` at initialization (tried on one step)."""
    names = {v.name for v in read_model_description(str(fmu)).modelVariables}
    parts = set()
    if not set(MOUNT) <= names:
        parts.add("mount")
    if "align_speed" not in names:
        parts.add("align")
    else:
        probe = StepInputs(dt=0.01, real={"imu_accel_z": np.array([-9.8])})
        try:
            run_fmu(fmu, {"mode": 2, "align": 2}, probe, outputs=("nav_status",))
        except FmuError:
            parts.add("align")
    return frozenset(parts)


def stand_in(parts, params, values, variables, t, gyro, accel, gnss):
    """Do `parts` of the FMU's work here; return the samples to feed and a note for the report.

    Mutates `params` (mounting removed with `mount`; `align=0` and `init_*` with `align`) and
    drops from `params` and `values` the names the FMU lacks."""
    c = mount_matrix(*(float(params.get(n, 0.0)) for n in MOUNT))
    done = []
    if "align" in parts and params.get("align") == 2:
        start = initial_state(
            t, gyro @ c.T, accel @ c.T, gnss.time, receiver_velocity(gnss, "--outside align"),
            float(params.get("align_time", 1.0)), float(params.pop("align_speed", 0.5)),
        )  # fmt: skip
        j = int(np.argmin(abs(gnss.time - t[0])))
        params.update(start, init_lat=gnss.lat[j], init_lon=gnss.lon[j], init_alt=gnss.height[j])
        params["align"] = 0
        done.append(
            "FMU initialized by the harness (init_roll/pitch/yaw "
            + "/".join(f"{start[k]:.2f}" for k in ("init_roll", "init_pitch", "init_yaw"))
            + " deg, align=0)"
        )
    if "mount" in parts:
        for n in MOUNT:
            params.pop(n, None)
        gyro, accel = gyro @ c.T, accel @ c.T
        done.append("samples rotated to the body by the harness")
    dropped = sorted(n for n in list(params) + list(values) if n not in variables)
    if "gps_vel_valid" in dropped:
        # Without it the FMU would fuse the zeros fed for the missing velocities.
        raise ConfigError("position-only fixes need an FMU with the gps_vel_valid input")
    for n in dropped:
        params.pop(n, None)
        values.pop(n, None)
    note = f"DEVELOPMENT FALLBACK (--outside): {'; '.join(done) or 'nothing to do'}"
    if dropped:
        note += f"; not applied, the FMU lacks them: {dropped}"
    return gyro, accel, note


def mount_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """C_sb = Rz(yaw) Ry(pitch) Rx(roll) (degrees): sensor-axis vectors to body axes."""
    return Rotation.from_euler("ZYX", [yaw, pitch, roll], degrees=True).as_matrix()


def level(f_body: np.ndarray) -> tuple[float, float]:
    """Roll and pitch (rad) of a body at rest from its mean specific force (FRD, m/s^2)."""
    fx, fy, fz = f_body
    return float(np.arctan2(-fy, -fz)), float(np.arctan2(fx, np.hypot(fy, fz)))


def initial_state(t, gyro_b, accel_b, fix_t, fix_vel, align_time, align_speed) -> dict:
    """`init_roll/pitch/yaw` (deg) at t[0] from body-axis samples and the fixes' NED velocity."""
    rest = t < t[0] + align_time
    roll, pitch = level(accel_b[rest].mean(axis=0))
    speed = np.hypot(fix_vel[:, 0], fix_vel[:, 1])
    moving = np.flatnonzero((speed >= align_speed) & (fix_t > t[0]))
    if not len(moving):
        raise ValueError(f"the GNSS speed never reaches align_speed={align_speed} m/s")
    j = moving[0]
    upto = t <= fix_t[j]
    w = gyro_b[upto] - gyro_b[rest].mean(axis=0)  # the rest's mean rate is bias (and Earth)
    steps = Rotation.from_rotvec(w[1:] * np.diff(t[upto])[:, None])
    att = Rotation.from_euler("ZYX", [0.0, pitch, roll])
    for r in steps:
        att = att * r
    heading = att.as_euler("ZYX")[0]
    course = np.arctan2(fix_vel[j, 1], fix_vel[j, 0])
    yaw0 = np.angle(np.exp(1j * (course - heading)))
    return {
        "init_roll": np.degrees(roll),
        "init_pitch": np.degrees(pitch),
        "init_yaw": float(np.degrees(yaw0)),
    }
