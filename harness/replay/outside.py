"""Development fallback, `--outside`: mounting and alignment done by the harness, not the FMU.

For an FMU that predates `imu_mount_*` and `align=2`: the samples are rotated to the body axes
here with the config's `imu_mount_*` (the interface's convention, v_b = C_sb v_s with
C_sb = Rz(yaw) Ry(pitch) Rx(roll)), and the FMU starts from `init_*` (`align=0`) computed here:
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

MOUNT = ("imu_mount_roll", "imu_mount_pitch", "imu_mount_yaw")
#: The FMU features this fallback stands in for.
FEATURES = (*MOUNT, "align_speed")


def fmu_lacks_features(fmu: str | Path) -> bool:
    """True when the FMU has not got `imu_mount_*` and `align_speed` (for `--outside auto`)."""
    names = {v.name for v in read_model_description(str(fmu)).modelVariables}
    return not set(FEATURES) <= names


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
