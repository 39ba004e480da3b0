"""The nominal 24-slot GPS constellation on circular Keplerian orbits, in ECEF.

Source: GPS SPS Performance Standard (October 2001), Table 3-1 "Reference Orbit Slot
Assignments as of the Defined Epoch" (the same table is Table 3.1 of Kaplan and Hegarty,
"Understanding GPS"): six planes A-F, four slots each, given as the right ascension of the
ascending node (RAAN) and the argument of latitude at the epoch 0000Z, 1 July 1993, when the
Greenwich hour angle was 18 h 36 m 14.4 s; inclination 55 deg, semi-major axis 26,559.7 km,
eccentricity nominally 0. (Kaplan prints slot D3 as 35.136 deg; this module uses the SPS PS
value 35.156 deg.)

Why a nominal constellation and not a real almanac: there is no internet access to fetch a
current almanac, and a published nominal table is reproducible by anyone, forever. Geometry is
varied from flight to flight through the time at which the flight starts.

Model and its simplifications (a simulation needs realistic geometry, not ephemeris accuracy):
    * circular orbits (e = 0), no J2 nodal regression or other perturbations;
    * time t is in seconds since the table epoch (GPS time and UTC are not distinguished);
    * the ECEF longitude of the ascending node is RAAN - GHA_0 - omega_e * t;
    * PRNs 1..24 are assigned to slots A1, A2, ..., F4 in order (the SPS PS assigns none).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from harness.geodesy import elevation_azimuth
from harness.gnss.constants import GM, OMEGA_E

FloatArray = NDArray[np.float64]

#: Slot names, RAAN (deg) and argument of latitude (deg) at the epoch, SPS PS 2001 Table 3-1.
NOMINAL_SLOTS: tuple[tuple[str, float, float], ...] = (
    ("A1", 272.847, 268.126),
    ("A2", 272.847, 161.786),
    ("A3", 272.847, 11.676),
    ("A4", 272.847, 41.806),
    ("B1", 332.847, 80.956),
    ("B2", 332.847, 173.336),
    ("B3", 332.847, 309.976),
    ("B4", 332.847, 204.376),
    ("C1", 32.847, 111.876),
    ("C2", 32.847, 11.796),
    ("C3", 32.847, 339.666),
    ("C4", 32.847, 241.556),
    ("D1", 92.847, 135.226),
    ("D2", 92.847, 265.446),
    ("D3", 92.847, 35.156),
    ("D4", 92.847, 167.356),
    ("E1", 152.847, 197.046),
    ("E2", 152.847, 302.596),
    ("E3", 152.847, 66.066),
    ("E4", 152.847, 333.686),
    ("F1", 212.847, 238.886),
    ("F2", 212.847, 345.226),
    ("F3", 212.847, 105.206),
    ("F4", 212.847, 135.346),
)
#: Greenwich hour angle at the table epoch, 18 h 36 m 14.4 s, in degrees.
NOMINAL_GHA_DEG = (18.0 + 36.0 / 60.0 + 14.4 / 3600.0) * 15.0
#: Nominal semi-major axis (m).
NOMINAL_SEMI_MAJOR_AXIS = 26559.7e3
#: Nominal inclination (deg).
NOMINAL_INCLINATION_DEG = 55.0


@dataclass(frozen=True, eq=False)
class Constellation:
    """Satellites on circular orbits, one entry per satellite in every array.

    Attributes:
        prn: (n,) PRN numbers.
        slot: (n,) slot names.
        raan: (n,) right ascension of the ascending node at the epoch (rad).
        arg_lat: (n,) argument of latitude at the epoch (rad).
        inclination: (n,) inclination (rad).
        semi_major_axis: (n,) orbit radius (m).
        gha: Greenwich hour angle at the epoch (rad).
    """

    prn: NDArray[np.int64]
    slot: tuple[str, ...]
    raan: FloatArray
    arg_lat: FloatArray
    inclination: FloatArray
    semi_major_axis: FloatArray
    gha: float

    @property
    def size(self) -> int:
        """Number of satellites."""
        return int(self.prn.size)

    @property
    def mean_motion(self) -> FloatArray:
        """Mean motion of each satellite (rad/s)."""
        return np.sqrt(GM / self.semi_major_axis**3)

    @property
    def period(self) -> FloatArray:
        """Orbital period of each satellite (s)."""
        return 2.0 * np.pi / self.mean_motion

    def states(self, t_gps: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """ECEF positions (m) and velocities (m/s) of all satellites at the times t_gps (s).

        Args:
            t_gps: times since the constellation epoch, any shape (...).

        Returns:
            position, velocity, each (..., n, 3).
        """
        t = np.asarray(t_gps, float)[..., None]
        return self.states_per_satellite(np.broadcast_to(t, t.shape[:-1] + (self.size,)))

    def states_per_satellite(self, t_gps: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """ECEF positions and velocities with a time of its own for each satellite.

        Args:
            t_gps: times since the constellation epoch (s), shape (..., n): entry [..., j] is
                the time at which satellite j is evaluated.

        Returns:
            position (m), velocity (m/s), each (..., n, 3), in the ECEF frame of each time.
        """
        t = np.asarray(t_gps, float)
        a, n = self.semi_major_axis, self.mean_motion
        u = self.arg_lat + n * t
        node = self.raan - self.gha - OMEGA_E * t
        cu, su = np.cos(u), np.sin(u)
        cn, sn = np.cos(node), np.sin(node)
        ci, si = np.cos(self.inclination), np.sin(self.inclination)
        x = a * (cu * cn - su * ci * sn)
        y = a * (cu * sn + su * ci * cn)
        z = a * su * si
        # d/dt through u (rate n) and through the node (rate -omega_e): dx/dnode = -y, dy/dnode = x.
        vx = a * n * (-su * cn - cu * ci * sn) + OMEGA_E * y
        vy = a * n * (-su * sn + cu * ci * cn) - OMEGA_E * x
        vz = a * n * cu * si
        return np.stack([x, y, z], axis=-1), np.stack([vx, vy, vz], axis=-1)


def nominal_constellation() -> Constellation:
    """The 24-slot nominal GPS constellation of the SPS Performance Standard (2001, Table 3-1)."""
    n = len(NOMINAL_SLOTS)
    return Constellation(
        prn=np.arange(1, n + 1, dtype=np.int64),
        slot=tuple(s[0] for s in NOMINAL_SLOTS),
        raan=np.radians([s[1] for s in NOMINAL_SLOTS]),
        arg_lat=np.radians([s[2] for s in NOMINAL_SLOTS]),
        inclination=np.full(n, np.radians(NOMINAL_INCLINATION_DEG)),
        semi_major_axis=np.full(n, NOMINAL_SEMI_MAJOR_AXIS),
        gha=float(np.radians(NOMINAL_GHA_DEG)),
    )


def visible(
    constellation: Constellation,
    t_gps: ArrayLike,
    r_rx: ArrayLike,
    lat: ArrayLike,
    lon: ArrayLike,
    mask_deg: float = 10.0,
) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
    """Which satellites are above the elevation mask of a receiver, ignoring light time.

    A quick geometric look (satellite positions at t_gps itself); the measurement simulation
    uses the light-time-corrected positions instead.

    Args:
        constellation: the satellites.
        t_gps: times (s), shape (...).
        r_rx: receiver ECEF positions (..., 3).
        lat, lon: receiver geodetic latitude, longitude (rad), shape (...).
        mask_deg: elevation mask (deg).

    Returns:
        visible (..., n) bool, elevation (..., n) rad, azimuth (..., n) rad.
    """
    pos, _ = constellation.states(t_gps)
    elevation, azimuth = elevation_azimuth(r_rx, pos, lat, lon)
    return elevation >= np.radians(mask_deg), elevation, azimuth
