"""The truth trajectory: navigation state at IMU epochs and ideal IMU increments between them.

Conventions:
    * epochs t_k = k * dt_imu, k = 0..N, with t_0 = 0 at the first recorded epoch;
    * position: geodetic WGS84 latitude and longitude (rad), ellipsoidal height (m);
    * velocity: Earth-relative, in the local geodetic North-East-Down frame (m/s);
    * attitude: Z-Y-X Euler angles roll, pitch, yaw (rad) of the body frame (Forward-Right-
      Down) with respect to NED; roll in (-pi, pi], pitch in [-pi/2, pi/2], yaw in [0, 2 pi);
    * interval k is [t_k, t_k+1], k = 0..N-1: dtheta is the integral of the angular rate of
      the body with respect to inertial space, dvel the integral of the specific force, both
      in body axes without any frame rotation (what an ideal strapdown IMU outputs; coning
      and sculling compensation is the navigator's job);
    * the IMU sits at the centre of gravity, which is the point the position refers to.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from harness.geodesy import geodetic_to_ecef

_ARRAY_FIELDS = (
    "t",
    "lat",
    "lon",
    "alt",
    "v_ned",
    "euler",
    "dtheta",
    "dvel",
    "gyro",
    "accel",
    "gyro_inst",
    "accel_inst",
    "leg",
)


@dataclass(eq=False)
class Trajectory:
    """Truth of one flight sampled at IMU epochs, plus the ideal IMU increments.

    Attributes:
        dt_imu: IMU interval (s).
        t: (N+1,) epoch times (s), 0 at the first recorded epoch.
        lat, lon: (N+1,) geodetic WGS84 latitude and longitude (rad).
        alt: (N+1,) ellipsoidal height (m).
        v_ned: (N+1, 3) Earth-relative velocity in NED (m/s).
        euler: (N+1, 3) roll, pitch, yaw of body FRD w.r.t. NED, Z-Y-X (rad).
        dtheta: (N, 3) angular increment w.r.t. inertial space over [t_k, t_k+1], body (rad).
        dvel: (N, 3) specific-force increment over [t_k, t_k+1], body (m/s).
        gyro: (N, 3) mean angular rate over each interval, dtheta / dt_imu (rad/s).
        accel: (N, 3) mean specific force over each interval, dvel / dt_imu (m/s^2).
        gyro_inst: (N+1, 3) instantaneous inertial angular rate at each epoch, body (rad/s).
        accel_inst: (N+1, 3) instantaneous specific force at each epoch, body (m/s^2).
        leg: (N+1,) index into the route of the leg each epoch belongs to (a leg owns the
            epoch where it starts; the final epoch belongs to the last leg).
        meta: every setting, the JSBSim version and rates, and the conventions used.
    """

    dt_imu: float
    t: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    alt: np.ndarray
    v_ned: np.ndarray
    euler: np.ndarray
    dtheta: np.ndarray
    dvel: np.ndarray
    gyro: np.ndarray
    accel: np.ndarray
    gyro_inst: np.ndarray
    accel_inst: np.ndarray
    leg: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = self.n_steps
        expected = {"t": (n + 1,), "lat": (n + 1,), "lon": (n + 1,), "alt": (n + 1,)}
        expected |= {"v_ned": (n + 1, 3), "euler": (n + 1, 3), "leg": (n + 1,)}
        expected |= {"gyro_inst": (n + 1, 3), "accel_inst": (n + 1, 3)}
        expected |= {name: (n, 3) for name in ("dtheta", "dvel", "gyro", "accel")}
        for name, shape in expected.items():
            actual = np.shape(getattr(self, name))
            if actual != shape:
                raise ValueError(f"{name} has shape {actual}, expected {shape}")

    @property
    def n_steps(self) -> int:
        """Number N of IMU intervals (there are N+1 epochs)."""
        return len(self.dtheta)

    @property
    def duration_s(self) -> float:
        """Recorded duration t_N - t_0 (s)."""
        return float(self.t[-1] - self.t[0])

    def at(self, k: int) -> dict[str, Any]:
        """Return the truth at epoch k as a dict of plain values.

        Holds t, lat, lon, alt, v_ned, euler, gyro_inst, accel_inst and leg at epoch k and,
        for k < N, the increments dtheta, dvel and mean rates gyro, accel of the interval
        [t_k, t_k+1] that starts there.
        """
        if not -(self.n_steps + 1) <= k <= self.n_steps:
            raise IndexError(f"epoch {k} outside 0..{self.n_steps}")
        k %= self.n_steps + 1
        state: dict[str, Any] = {
            "k": k,
            "t": float(self.t[k]),
            "lat": float(self.lat[k]),
            "lon": float(self.lon[k]),
            "alt": float(self.alt[k]),
            "v_ned": self.v_ned[k].copy(),
            "euler": self.euler[k].copy(),
            "gyro_inst": self.gyro_inst[k].copy(),
            "accel_inst": self.accel_inst[k].copy(),
            "leg": int(self.leg[k]),
        }
        if k < self.n_steps:
            for name in ("dtheta", "dvel", "gyro", "accel"):
                state[name] = getattr(self, name)[k].copy()
        return state

    def ecef(self) -> np.ndarray:
        """Return the ECEF position (m) of the IMU at every epoch, shape (N+1, 3), WGS84."""
        return geodetic_to_ecef(self.lat, self.lon, self.alt)

    def save(self, path: str | Path) -> None:
        """Write the trajectory to `path` as an uncompressed .npz with a JSON `meta` string."""
        arrays = {name: np.asarray(getattr(self, name)) for name in _ARRAY_FIELDS}
        with open(path, "wb") as handle:
            np.savez(
                handle,
                dt_imu=np.float64(self.dt_imu),
                meta=np.str_(json.dumps(self.meta, sort_keys=True)),
                **arrays,
            )

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a trajectory written by `save`."""
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in _ARRAY_FIELDS}
            return cls(
                dt_imu=float(data["dt_imu"]),
                meta=json.loads(str(data["meta"])),
                **arrays,
            )

    def equals(self, other: Trajectory) -> bool:
        """Return True if both trajectories hold bit-identical arrays and equal meta."""
        return all(
            np.array_equal(getattr(self, f.name), getattr(other, f.name))
            if f.name in _ARRAY_FIELDS
            else getattr(self, f.name) == getattr(other, f.name)
            for f in fields(self)
        )
