"""The harness's one earth model: the WGS84 constants, geodetic <-> ECEF, radii of curvature,
the NED frame, Euler angles, Earth rotation. Every part of the harness (truth, sensors, GNSS,
scoring) uses it; the independent check of these formulas is the FMU's own Rust earth model,
which the tests compare against.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: Semi-major axis (m).
WGS84_A = 6378137.0
#: Flattening.
WGS84_F = 1.0 / 298.257223563
#: First eccentricity squared.
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
#: Earth rotation rate with respect to inertial space (rad/s).
OMEGA_IE = 7.292115e-5
#: Earth's gravitational constant, atmosphere included (m^3/s^2).
WGS84_GM = 3.986004418e14
#: Second zonal harmonic of the gravitational potential.
WGS84_J2 = 1.08262982e-3
#: Normal gravity at the equator (m/s^2).
GAMMA_E = 9.7803253359
#: Somigliana's constant k = b gamma_p / (a gamma_e) - 1.
SOMIGLIANA_K = 0.00193185265241
#: First eccentricity squared, as written in Somigliana's formula (its published digits).
SOMIGLIANA_E2 = 0.00669437999014
#: m = omega^2 a^2 b / GM.
NORMAL_M = 0.00344978650684


def radii_of_curvature(lat: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Return (R_M, R_N) in m: meridian and prime-vertical radii of curvature at latitude (rad)."""
    s2 = np.sin(np.asarray(lat, dtype=float)) ** 2
    w = np.sqrt(1.0 - WGS84_E2 * s2)
    return WGS84_A * (1.0 - WGS84_E2) / w**3, WGS84_A / w


def earth_rate_ned(lat: ArrayLike) -> FloatArray:
    """Return omega_ie^n (..., 3) rad/s: the Earth rate in NED axes at latitude (rad)."""
    lat = np.asarray(lat, dtype=float)
    return np.stack([OMEGA_IE * np.cos(lat), np.zeros_like(lat), -OMEGA_IE * np.sin(lat)], axis=-1)


def geodetic_to_ecef(lat: ArrayLike, lon: ArrayLike, alt: ArrayLike) -> FloatArray:
    """ECEF position (m), shape (..., 3), of geodetic latitude, longitude (rad) and height (m)."""
    lat, lon, alt = np.asarray(lat, float), np.asarray(lon, float), np.asarray(alt, float)
    sin_lat = np.sin(lat)
    n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * sin_lat**2)
    r_xy = (n + alt) * np.cos(lat)
    return np.stack(
        [r_xy * np.cos(lon), r_xy * np.sin(lon), (n * (1.0 - WGS84_E2) + alt) * sin_lat], axis=-1
    )


def ecef_to_geodetic(r: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Geodetic latitude, longitude (rad) and ellipsoidal height (m) of ECEF points (..., 3).

    Fixed-point iteration on latitude; the height formula is valid at all latitudes. Ten
    iterations reach machine precision for points from the Earth's surface to GPS altitude.
    """
    r = np.asarray(r, float)
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    p = np.hypot(x, y)
    lon = np.arctan2(y, x)
    lat = np.arctan2(z, p * (1.0 - WGS84_E2))
    for _ in range(10):
        sin_lat = np.sin(lat)
        n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * sin_lat**2)
        lat = np.arctan2(z + WGS84_E2 * n * sin_lat, p)
    sin_lat, cos_lat = np.sin(lat), np.cos(lat)
    alt = p * cos_lat + z * sin_lat - WGS84_A * np.sqrt(1.0 - WGS84_E2 * sin_lat**2)
    return lat, lon, alt


def ecef_to_ned_matrix(lat: ArrayLike, lon: ArrayLike) -> FloatArray:
    """Rotation matrices C_e^n (ECEF -> local NED), shape (..., 3, 3)."""
    lat, lon = np.asarray(lat, float), np.asarray(lon, float)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    zero = np.zeros_like(sl * so)
    rows = [
        np.stack([-sl * co, -sl * so, cl + zero], axis=-1),
        np.stack([-so + zero, co + zero, zero], axis=-1),
        np.stack([-cl * co, -cl * so, -sl + zero], axis=-1),
    ]
    return np.stack(rows, axis=-2)


def body_to_ned_matrix(euler: ArrayLike) -> FloatArray:
    """Rotation matrices C_b^n (body FRD -> NED), (..., 3, 3), of Z-Y-X Euler angles (..., 3)."""
    euler = np.asarray(euler, float)
    sr, cr = np.sin(euler[..., 0]), np.cos(euler[..., 0])
    sp, cp = np.sin(euler[..., 1]), np.cos(euler[..., 1])
    sy, cy = np.sin(euler[..., 2]), np.cos(euler[..., 2])
    rows = [
        np.stack([cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy], axis=-1),
        np.stack([cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy], axis=-1),
        np.stack([-sp, sr * cp, cr * cp], axis=-1),
    ]
    return np.stack(rows, axis=-2)


def rotate_z(v: ArrayLike, angle: ArrayLike) -> FloatArray:
    """Apply R3(angle) to vectors (..., 3): the coordinates of a fixed vector in a frame turned by
    `angle` (rad) about z. With angle = omega_e * tau it takes ECEF coordinates at signal
    transmission into the ECEF frame at reception (the Earth-rotation, or Sagnac, correction).
    """
    v, angle = np.asarray(v, float), np.asarray(angle, float)
    c, s = np.cos(angle), np.sin(angle)
    return np.stack(
        [c * v[..., 0] + s * v[..., 1], -s * v[..., 0] + c * v[..., 1], v[..., 2] + 0.0 * c],
        axis=-1,
    )


def elevation_azimuth(
    r_rx: ArrayLike, r_sat: ArrayLike, lat: ArrayLike, lon: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Elevation and azimuth (rad, azimuth in [0, 2 pi) from north) of satellites seen from a
    receiver.

    Args:
        r_rx: receiver ECEF position (..., 3).
        r_sat: satellite ECEF positions (..., n, 3), in the same ECEF frame as r_rx.
        lat, lon: receiver geodetic latitude and longitude (rad), shape (...).

    Returns:
        elevation, azimuth, each (..., n).
    """
    los = np.asarray(r_sat, float) - np.asarray(r_rx, float)[..., None, :]
    c_en = ecef_to_ned_matrix(lat, lon)
    los_ned = np.einsum("...ij,...nj->...ni", c_en, los)
    elevation = np.arctan2(-los_ned[..., 2], np.hypot(los_ned[..., 0], los_ned[..., 1]))
    azimuth = np.mod(np.arctan2(los_ned[..., 1], los_ned[..., 0]), 2.0 * np.pi)
    return elevation, azimuth
