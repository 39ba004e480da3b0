"""A synthetic land-vehicle log in the real logs' formats: a known answer for the replay tools.

A car on a level road near Boulder: at rest, then straights, turns and speed changes, then at
rest again. The vehicle frame (FRD, the car's own axes) moves along its track with no sideslip
and no vertical body velocity, which is what the non-holonomic constraint assumes. The IMU sits
at the GNSS antenna in its own sensor axes: `mount_deg` (roll, pitch, yaw in the interface's
convention of `imu_mount_*`, v_vehicle = C_sv v_s, C_sv = Rz(yaw) Ry(pitch) Rx(roll)) is the
true orientation of the sensor relative to the car, including any boresight error.

The samples are exact mean rates over their intervals (specific force and inertial angular
rate, with the Earth's rate, transport rate, Coriolis and WGS84 normal gravity) plus a MEMS-like
error: a constant bias and white noise per axis, from a seed. The GNSS solution is RTKLIB
`.pos`, 4 Hz, fixed (Q=1), with centimetre noise on the positions and 2 cm/s on the velocities.
Written files:
`imu.csv` (ax, ay, az m/s^2, gx, gy, gz rad/s, GPST s), `gnss.pos`, `replay.toml`.
"""

from __future__ import annotations

import calendar
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from harness.geodesy import earth_rate_ned, radii_of_curvature
from harness.sensors.gravity import normal_gravity

#: Start of the log, GPST calendar (Unix-style seconds, the .pos reader's scale).
START = calendar.timegm((2025, 7, 8, 19, 34, 18))
#: Where: latitude, longitude (deg), height (m).
ORIGIN = (40.0966, -105.1474, 1601.5)
#: IMU rate (Hz) and GNSS rate (Hz).
IMU_HZ, GNSS_HZ = 100, 4
#: The drive as (duration s, acceleration m/s^2, yaw rate deg/s) segments, from rest.
SEGMENTS = (
    (12.0, 0.0, 0.0),
    (6.0, 2.0, 0.0),
    (15.0, 0.0, 0.0),
    (9.0, 0.0, 10.0),
    (12.0, 0.5, 0.0),
    (12.0, 0.0, -15.0),
    (10.0, -1.0, 0.0),
    (8.0, 0.0, 20.0),
    (15.0, 0.5, 0.0),
    (10.0, 0.0, -12.0),
    (12.0, 0.0, 0.0),
    (10.0, -1.55, 8.0),
    (8.0, 0.0, 0.0),
)


def _smooth(t: np.ndarray, edges: np.ndarray, levels: np.ndarray, ramp: float = 1.0) -> np.ndarray:
    """Piecewise-constant `levels` between `edges`, each change spread over `ramp` s (a raised
    cosine), so that the rates are smooth."""
    out = np.full_like(t, levels[0])
    for e, lo, hi in zip(edges[1:-1], levels[:-1], levels[1:], strict=True):
        x = np.clip((t - e + ramp / 2) / ramp, 0.0, 1.0)
        out += (hi - lo) * (0.5 - 0.5 * np.cos(np.pi * x))
    return out


def trajectory(dt: float = 1e-3):
    """Time (s from the start), position (lat, lon rad, h m), NED velocity, yaw, yaw rate and
    NED acceleration on a grid of `dt`."""
    durations = np.array([s[0] for s in SEGMENTS])
    edges = np.concatenate([[0.0], np.cumsum(durations)])
    t = np.arange(0.0, edges[-1] + dt / 2, dt)
    accel = _smooth(t, edges, np.array([s[1] for s in SEGMENTS]))
    speed = np.maximum(np.concatenate([[0.0], np.cumsum((accel[1:] + accel[:-1]) / 2 * dt)]), 0.0)
    yaw_rate = np.radians(_smooth(t, edges, np.array([s[2] for s in SEGMENTS])))
    yaw_rate *= np.clip(speed / 1.0, 0.0, 1.0)  # a car turns only while it moves
    yaw = np.radians(30.0) + np.concatenate(
        [[0.0], np.cumsum((yaw_rate[1:] + yaw_rate[:-1]) / 2 * dt)]
    )
    vel = np.stack([speed * np.cos(yaw), speed * np.sin(yaw), np.zeros_like(t)], axis=-1)
    lat0, lon0, h = np.radians(ORIGIN[0]), np.radians(ORIGIN[1]), ORIGIN[2]
    rm, rn = radii_of_curvature(lat0)
    mid = (vel[1:] + vel[:-1]) / 2 * dt
    lat = lat0 + np.concatenate([[0.0], np.cumsum(mid[:, 0])]) / (rm + h)
    lon = lon0 + np.concatenate([[0.0], np.cumsum(mid[:, 1])]) / ((rn + h) * np.cos(lat0))
    a_ned = np.gradient(vel, dt, axis=0)
    return t, lat, lon, np.full_like(t, h), vel, yaw, yaw_rate, a_ned


def ideal_imu(mount_deg=(0.0, 0.0, 0.0), dt: float = 1e-3):
    """Exact specific force and inertial angular rate in the sensor axes at IMU_HZ, each the
    mean over the interval ending at its time (the first: the value at the start)."""
    t, lat, lon, h, vel, yaw, yaw_rate, a_ned = trajectory(dt)
    rm, rn = radii_of_curvature(lat)
    w_ie = earth_rate_ned(lat)
    w_en = np.stack(
        [vel[:, 1] / (rn + h), -vel[:, 0] / (rm + h), -vel[:, 1] * np.tan(lat) / (rn + h)], axis=-1
    )
    g = np.zeros_like(vel)
    g[:, 2] = normal_gravity(lat, h)
    f_ned = a_ned + np.cross(2 * w_ie + w_en, vel) - g
    # NED -> vehicle: a level road, no roll or pitch.
    c_bn = Rotation.from_euler("z", yaw[:, None]).inv()
    f_b = c_bn.apply(f_ned)
    w_b = c_bn.apply(w_ie + w_en) + np.stack([0 * yaw, 0 * yaw, yaw_rate], axis=-1)
    c_sv = Rotation.from_euler("ZYX", np.radians([mount_deg[2], mount_deg[1], mount_deg[0]]))
    # A sample is the mean over the interval that ends at its time stamp (the replay's and the
    # FMU's convention: "a sample describes the interval that ends at it").
    step = round(1.0 / (IMU_HZ * dt))
    means = []
    for x in (f_b, w_b):
        integral = np.concatenate([np.zeros((1, 3)), np.cumsum((x[1:] + x[:-1]) / 2 * dt, axis=0)])
        m = (integral[step::step] - integral[:-step:step]) / (step * dt)
        means.append(c_sv.inv().apply(np.vstack([x[:1], m])))
    return t[::step], means[0], means[1]


def write_drive(
    folder: str | Path,
    mount_deg=(0.0, 0.0, 0.0),
    seed: int = 1,
    accel_bias: float = 0.05,
    gyro_bias: float = 2e-3,
) -> Path:
    """Write the drive's log and a `replay.toml` (loosely coupled, the FMU told `mount_deg`
    itself; edit it to tell the FMU otherwise) into `folder`; return the folder."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    t, f_s, w_s = ideal_imu(mount_deg)
    f_s = f_s + accel_bias * rng.standard_normal(3) + 0.01 * rng.standard_normal(f_s.shape)
    w_s = w_s + gyro_bias * rng.standard_normal(3) + 3e-4 * rng.standard_normal(w_s.shape)
    rows = np.column_stack([f_s, w_s, START + t])
    np.savetxt(folder / "imu.csv", rows, fmt=["%.6f"] * 6 + ["%.3f"], delimiter=",")
    dt = 1e-3
    tt, lat, lon, h, vel, *_ = trajectory(dt)
    k = np.arange(0, len(tt), round(1.0 / (GNSS_HZ * dt)))
    rm, rn = radii_of_curvature(lat[k])
    dn, de, du = 0.01 * rng.standard_normal((3, len(k)))
    dv = 0.02 * rng.standard_normal((len(k), 3))
    lines = [
        "%  GPST            latitude(deg) longitude(deg) height(m) Q  ns  sdn(m) sde(m) sdu(m) "
        "sdne(m) sdeu(m) sdun(m) age(s) ratio vn(m/s) ve(m/s) vu(m/s) sdvn sdve sdvu sdvne "
        "sdveu sdvun"
    ]
    for j, i in enumerate(k):
        sec = START + tt[i]
        stamp = datetime.fromtimestamp(round(sec, 3), UTC)
        la = np.degrees(lat[i] + dn[j] / (rm[j] + h[i]))
        lo = np.degrees(lon[i] + de[j] / ((rn[j] + h[i]) * np.cos(lat[i])))
        v = vel[i] + dv[j]
        lines.append(
            f"{stamp:%Y/%m/%d %H:%M:%S}.{round(sec * 1000) % 1000:03d} {la:.9f} {lo:.9f} "
            f"{h[i] + du[j]:.4f} 1 12 0.0100 0.0100 0.0150 0 0 0 0 0 "
            f"{v[0]:.4f} {v[1]:.4f} {-v[2]:.4f} 0.0200 0.0200 0.0300 0 0 0"
        )
    (folder / "gnss.pos").write_text("\n".join(lines) + "\n")
    (folder / "replay.toml").write_text(
        _TOML.format(roll=mount_deg[0], pitch=mount_deg[1], yaw=mount_deg[2])
    )
    return folder


_TOML = """# A synthetic drive (harness/logs/synthetic_drive.py): a known answer for replays.
name = "synthetic_drive"
about = "synthetic car on a level road, MEMS-like IMU errors, 4 Hz fixed RTK"

[imu]
file = "imu.csv"
columns = ["ax", "ay", "az", "gx", "gy", "gz", "time"]
accel_unit = "m/s^2"
gyro_unit = "rad/s"
time_unit = "s"

[gnss]
file = "gnss.pos"
quality = [1]
sigmas = true

[reference]
file = "gnss.pos"
quality = [1]

[outages]
spec = "30:15:45"

[fmu.parameters]
mode = 2
imu_input = 1
imu_mount_roll = {roll}
imu_mount_pitch = {pitch}
imu_mount_yaw = {yaw}
align = 2
align_time = 8.0
align_speed = 2.0
imu_gyro_noise = 1e-4
imu_accel_noise = 3e-3
imu_gyro_bias_sd = 5e-3
imu_accel_bias_sd = 0.1
imu_gyro_bias_tau = 300.0
imu_accel_bias_tau = 300.0
init_pos_sd = 0.05
init_vel_sd = 0.05
init_att_sd = 2.0
init_yaw_sd = 20.0
gps_pos_bias_sd = 0.01
gps_pos_bias_tau = 60.0
"""
