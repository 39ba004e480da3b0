"""Error histories of a navigation solution: position in metres (NED), velocity, attitude."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.geodesy import radii_of_curvature as radii


def wrap_deg(x: np.ndarray) -> np.ndarray:
    """Angles (deg) wrapped to (-180, 180]."""
    return 180.0 - np.mod(180.0 - x, 360.0)


@dataclass
class NavErrors:
    """Navigation minus truth at each epoch.

    Attributes:
        t: (K,) times (s).
        pos_ned: (K, 3) position error north, east, down (m).
        vel_ned: (K, 3) velocity error (m/s).
        att: (K, 3) roll, pitch, yaw error (deg), yaw wrapped.
    """

    t: np.ndarray
    pos_ned: np.ndarray
    vel_ned: np.ndarray
    att: np.ndarray

    @property
    def horizontal(self) -> np.ndarray:
        """Horizontal position error magnitude (m)."""
        return np.hypot(self.pos_ned[:, 0], self.pos_ned[:, 1])

    def select(self, mask: np.ndarray) -> NavErrors:
        """The errors at the epochs where `mask` is true."""
        return NavErrors(self.t[mask], self.pos_ned[mask], self.vel_ned[mask], self.att[mask])


def nav_errors(
    t: np.ndarray,
    lat_deg: np.ndarray,
    lon_deg: np.ndarray,
    alt: np.ndarray,
    v_ned: np.ndarray,
    rpy_deg: np.ndarray,
    truth_lat: np.ndarray,
    truth_lon: np.ndarray,
    truth_alt: np.ndarray,
    truth_v_ned: np.ndarray,
    truth_euler: np.ndarray,
) -> NavErrors:
    """Errors of a solution (degrees at the interface) against truth (radians)."""
    rm, rn = radii(truth_lat)
    dlat = np.radians(lat_deg) - truth_lat
    dlon = np.radians(wrap_deg(lon_deg - np.degrees(truth_lon)))
    north = dlat * (rm + truth_alt)
    east = dlon * (rn + truth_alt) * np.cos(truth_lat)
    down = -(alt - truth_alt)
    att = rpy_deg - np.degrees(truth_euler)
    att[:, 2] = wrap_deg(att[:, 2])
    att[:, 0] = wrap_deg(att[:, 0])
    return NavErrors(
        t=t,
        pos_ned=np.column_stack([north, east, down]),
        vel_ned=v_ned - truth_v_ned,
        att=att,
    )
