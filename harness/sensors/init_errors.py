"""Initialization errors: the truth initial state made wrong, as the FMU's `init_*` parameters."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from harness.geodesy import radii_of_curvature
from harness.sensors.rotation import wrap_deg


@dataclass(frozen=True)
class InitErrors:
    """Errors of the initial navigation state (initial value minus truth); all zero = exact.

    Attributes:
        vel_n_mps, vel_e_mps, vel_d_mps: initial velocity error north, east, down (m/s).
        roll_deg, pitch_deg: initial tilt error (deg), added to the Euler angles.
        yaw_deg: initial heading error (deg).
        pos_n_m, pos_e_m, pos_d_m: initial position error north, east, down (m).
    """

    vel_n_mps: float = 0.0
    vel_e_mps: float = 0.0
    vel_d_mps: float = 0.0
    roll_deg: float = 0.0
    pitch_deg: float = 0.0
    yaw_deg: float = 0.0
    pos_n_m: float = 0.0
    pos_e_m: float = 0.0
    pos_d_m: float = 0.0


def apply_init_errors(truth_init: Mapping[str, Any], errors: InitErrors) -> dict[str, float]:
    """Return the FMU `init_*` parameters of a truth initial state with errors added.

    The north and east position errors become latitude and longitude offsets through the
    WGS84 meridian and prime-vertical radii of curvature at the true position,
    dlat = dn / (R_M + h) and dlon = de / ((R_N + h) cos lat); a down error lowers the height.

    Args:
        truth_init: the true initial state with keys lat, lon (rad), alt (m),
            v_ned (3,) (m/s) and euler (3,) roll, pitch, yaw (rad), as given by
            `harness.truth.Trajectory.at(0)`.
        errors: the initialization errors.

    Returns:
        init_lat, init_lon (deg), init_alt (m), init_vn, init_ve, init_vd (m/s),
        init_roll, init_pitch, init_yaw (deg; roll and yaw wrapped to (-180, 180]).
    """
    lat = float(truth_init["lat"])
    lon = float(truth_init["lon"])
    alt = float(truth_init["alt"])
    v_ned = np.asarray(truth_init["v_ned"], dtype=float)
    euler_deg = np.degrees(np.asarray(truth_init["euler"], dtype=float))
    r_m, r_n = radii_of_curvature(lat)
    return {
        "init_lat": math.degrees(lat + errors.pos_n_m / (float(r_m) + alt)),
        "init_lon": float(
            wrap_deg(math.degrees(lon + errors.pos_e_m / ((float(r_n) + alt) * math.cos(lat))))
        ),
        "init_alt": alt - errors.pos_d_m,
        "init_vn": float(v_ned[0]) + errors.vel_n_mps,
        "init_ve": float(v_ned[1]) + errors.vel_e_mps,
        "init_vd": float(v_ned[2]) + errors.vel_d_mps,
        "init_roll": float(wrap_deg(euler_deg[0] + errors.roll_deg)),
        "init_pitch": float(euler_deg[1]) + errors.pitch_deg,
        "init_yaw": float(wrap_deg(euler_deg[2] + errors.yaw_deg)),
    }
