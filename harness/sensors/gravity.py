"""The two gravity models of the FMU's `gravity_model` parameter, as vectors in NED.

Gravity here is what a body at rest on the Earth feels: gravitation plus the centrifugal
acceleration of the Earth's rotation. An ideal accelerometer at rest measures its negative.
"""

from __future__ import annotations

import numpy as np

from harness.geodesy import (
    GAMMA_E,
    NORMAL_M,
    OMEGA_IE,
    SOMIGLIANA_E2,
    SOMIGLIANA_K,
    WGS84_A,
    WGS84_F,
    WGS84_GM,
    WGS84_J2,
    geodetic_to_ecef,
)
from harness.geodesy import ecef_to_ned_matrix as ecef_to_ned

#: Names accepted by `gravity_ned`, in the order of the FMU's `gravity_model` values (0, 1).
GRAVITY_MODELS = ("normal", "j2")


def normal_gravity(lat: np.ndarray | float, alt: np.ndarray | float) -> np.ndarray:
    """Return WGS84 normal gravity (m/s^2), Somigliana with the second-order height correction.

    Args:
        lat: geodetic latitude (rad).
        alt: ellipsoidal height (m).
    """
    lat, alt = np.asarray(lat, dtype=float), np.asarray(alt, dtype=float)
    s2 = np.sin(lat) ** 2
    g0 = GAMMA_E * (1.0 + SOMIGLIANA_K * s2) / np.sqrt(1.0 - SOMIGLIANA_E2 * s2)
    height = 1.0 - 2.0 / WGS84_A * (1.0 + WGS84_F + NORMAL_M - 2.0 * WGS84_F * s2) * alt
    return g0 * (height + 3.0 * alt**2 / WGS84_A**2)


def j2_gravity_ecef(r_ecef: np.ndarray) -> np.ndarray:
    """Return J2 gravitation plus centrifugal acceleration (..., 3) m/s^2 at ECEF points (m)."""
    r_ecef = np.asarray(r_ecef, dtype=float)
    x, y, z = r_ecef[..., 0], r_ecef[..., 1], r_ecef[..., 2]
    r2 = x**2 + y**2 + z**2
    r = np.sqrt(r2)
    common = 1.5 * WGS84_J2 * WGS84_A**2 / r2
    sin2 = z**2 / r2
    gm_r3 = WGS84_GM / (r2 * r)
    w2 = OMEGA_IE**2
    return np.stack(
        [
            -gm_r3 * x * (1.0 + common * (1.0 - 5.0 * sin2)) + w2 * x,
            -gm_r3 * y * (1.0 + common * (1.0 - 5.0 * sin2)) + w2 * y,
            -gm_r3 * z * (1.0 + common * (3.0 - 5.0 * sin2)),
        ],
        axis=-1,
    )


def gravity_ned(
    lat: np.ndarray | float, lon: np.ndarray | float, alt: np.ndarray | float, model: str
) -> np.ndarray:
    """Return the gravity vector g^n (..., 3) m/s^2 in NED.

    Args:
        lat, lon: geodetic latitude and longitude (rad).
        alt: ellipsoidal height (m).
        model: "normal" (Somigliana, along +down) or "j2" (J2 gravitation + centrifugal,
            rotated into NED, with a small north component).
    """
    if model == "normal":
        g = normal_gravity(lat, alt)
        zero = np.zeros_like(g)
        return np.stack([zero, zero, g], axis=-1)
    if model == "j2":
        g_ecef = j2_gravity_ecef(geodetic_to_ecef(lat, lon, alt))
        return np.einsum("...ij,...j->...i", ecef_to_ned(lat, lon), g_ecef)
    raise ValueError(f"unknown gravity model {model!r}; expected one of {GRAVITY_MODELS}")
