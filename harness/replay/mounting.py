"""Check a data set's claimed IMU mounting against its own data (`gpsins replay --check-mounting`).

Three tests, each of which a wrong mounting fails:
- at rest (the first `align_time` s) the body-frame specific force must be about (0, 0, -g);
- the body yaw rate (gyro z in body axes) must follow the rate of the GNSS course while moving;
- the body x axis must point along the track: the start heading that best turns the
  gyro-propagated specific force into the GNSS acceleration (a 2-D Wahba fit over the walk)
  must agree with the start heading that makes the propagated heading follow the GNSS course.
  The last test is the only one that tells a mounting yaw from the same yaw + 180 deg, so it
  is run for the claimed yaw and for the claim turned by 180 deg about the body z.
"""

from __future__ import annotations

import re

import numpy as np
from scipy.spatial.transform import Rotation

from harness.replay.config import ReplayConfig
from harness.replay.outside import MOUNT, level, mount_matrix
from harness.replay.sources import load_sources, receiver_velocity


def _attitude(t, gyro, roll, pitch, rest) -> Rotation:
    """Body-to-level attitude over the log from a level start with heading 0."""
    w = gyro - gyro[rest].mean(axis=0)
    att = [Rotation.from_euler("ZYX", [0.0, pitch, roll])]
    for r in Rotation.from_rotvec(w[1:] * np.diff(t)[:, None]):
        att.append(att[-1] * r)
    return Rotation.concatenate(att)


def _check(t, gyro, accel, g, align_time: float, speed_min: float) -> dict[str, float]:
    rest = t < t[0] + align_time
    f_rest = accel[rest].mean(axis=0)
    roll, pitch = level(f_rest)
    att = _attitude(t, gyro, roll, pitch, rest)
    vel = receiver_velocity(g, "--check-mounting")
    speed = np.hypot(vel[:, 0], vel[:, 1])
    moving = speed > speed_min
    course = np.arctan2(vel[:, 1], vel[:, 0])
    heading = np.interp(g.time, t, np.unwrap(att.as_euler("ZYX")[:, 0]))
    off = np.exp(1j * (course - heading))[moving]
    from_course = np.angle(np.mean(off))
    course_rate = np.gradient(np.unwrap(course), g.time)
    yaw_rate = np.interp(g.time, t, gyro[:, 2])
    # GNSS acceleration between epochs against the mean level-frame specific force there
    f_level = att.apply(accel)
    a = np.diff(vel, axis=0) / np.diff(g.time)[:, None]
    k = np.searchsorted(t, g.time)
    fm = np.array(
        [
            f_level[i:j].mean(axis=0) if j > i else [np.nan] * 3
            for i, j in zip(k[:-1], k[1:], strict=True)
        ]
    )
    ok = np.isfinite(fm[:, 0])
    za, zf = a[ok, 0] + 1j * a[ok, 1], fm[ok, 0] + 1j * fm[ok, 1]
    from_accel = np.angle(np.sum(za * np.conj(zf)))
    return {
        "rest_f_x": float(f_rest[0]),
        "rest_f_y": float(f_rest[1]),
        "rest_f_z": float(f_rest[2]),
        "yaw_rate_correlation": float(np.corrcoef(course_rate[moving], yaw_rate[moving])[0, 1]),
        "course_minus_heading_sd_deg": float(np.degrees(np.std(np.angle(off / np.mean(off))))),
        "start_heading_from_course_deg": float(np.degrees(from_course)),
        "start_heading_from_accel_deg": float(np.degrees(from_accel)),
        "disagreement_deg": float(
            np.degrees(abs(np.angle(np.exp(1j * (from_course - from_accel)))))
        ),
    }


def check_mounting(cfg: ReplayConfig, speed_min: float = 0.7) -> dict[str, dict[str, float]]:
    """The three tests for the config's `imu_mount_*` and for its yaw turned by 180 deg."""
    src = load_sources(cfg)
    claim = [float(cfg.parameters.get(n, 0.0)) for n in MOUNT]
    align_time = float(cfg.parameters.get("align_time", 5.0))
    out = {}
    for label, yaw in (("claimed", claim[2]), ("yaw + 180", claim[2] + 180.0)):
        c = mount_matrix(claim[0], claim[1], yaw)
        out[f"{label} (roll {claim[0]:g}, pitch {claim[1]:g}, yaw {yaw:g})"] = _check(
            src.imu_gpst, src.imu.gyro @ c.T, src.imu.accel @ c.T, src.gnss, align_time, speed_min
        )
    return out


def with_vehicle_frame(told_deg, pitch_deg: float, yaw_deg: float) -> tuple[float, float, float]:
    """The `imu_mount_*` (roll, pitch, yaw deg) that puts the body on the vehicle frame the FMU
    learned with `nhc=2` (its event "vehicle frame learned ...: pitch P yaw Y deg from the body")
    while told `told_deg`: C_sv = (Rz(Y) Ry(P))^T C_sb. The roll about the vehicle's x axis is
    not learned (the constraint does not see it), so it stays as told."""
    c_sb = mount_matrix(*told_deg)
    c_bv = Rotation.from_euler("ZY", [yaw_deg, pitch_deg], degrees=True).as_matrix()
    yaw, pitch, roll = Rotation.from_matrix(c_bv.T @ c_sb).as_euler("ZYX", degrees=True)
    return float(roll), float(pitch), float(yaw)


#: The FMU's event for a learned (first) or refined vehicle frame (`nhc=2`).
FRAME_EVENT = re.compile(
    r"t=(?P<t>[-\d.e+]+): vehicle frame (?:learned|refined) over (?P<d>[\d.]+) m: "
    r"pitch (?P<pitch>-?[\d.]+) yaw (?P<yaw>-?[\d.]+) deg"
)


def learn_mounting(cfg: ReplayConfig, fmu) -> dict:
    """Replay the whole log with `nhc=2` and no outages, and turn the FMU's last report of the
    vehicle frame into `imu_mount_*` for the data set (`gpsins replay --learn-mounting`)."""
    from dataclasses import replace

    from harness.replay.run import run_replay

    told = [float(cfg.parameters.get(n, 0.0)) for n in MOUNT]
    run = run_replay(replace(cfg, parameters={**cfg.parameters, "nhc": 2}), fmu, "off")
    found = [m for m in map(FRAME_EVENT.search, run.notes) if m]
    if not found:
        raise ValueError(
            "no vehicle frame learned: the FMU needs 200 m of straight driving above 3 m/s "
            "within 1.5 s of a fused GNSS fix, with its heading known to 2 deg"
        )
    last = found[-1]
    pitch, yaw = float(last["pitch"]), float(last["yaw"])
    mount = with_vehicle_frame(told, pitch, yaw)
    return {
        "told": dict(zip(MOUNT, told, strict=True)),
        "vehicle_frame": {
            "pitch_deg": pitch,
            "yaw_deg": yaw,
            "learned_over_m": float(last["d"]),
            "at_s": float(last["t"]),
            "reports": len(found),
        },
        "learned": {n: round(v, 3) for n, v in zip(MOUNT, mount, strict=True)},
    }
