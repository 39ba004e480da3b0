"""Position and velocity of the GNSS antenna from the IMU truth and the lever arm.

    r_ant = r_imu + C_n^e C_b^n l
    v_ant = v_imu + C_b^n (omega_eb^b x l),   omega_eb^b = omega_ib^b - C_n^b omega_ie^n

with l the lever arm in body FRD (from the IMU to the antenna). omega_ib^b at an epoch is the
mean of the two gyro intervals around it (the one interval at either end of the record).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from harness.geodesy import body_to_ned_matrix, ecef_to_ned_matrix, geodetic_to_ecef
from harness.gnss.constants import OMEGA_E
from harness.gnss.truth_input import TruthLike

FloatArray = NDArray[np.float64]


def gyro_at_epochs(gyro: ArrayLike, n_epochs: int) -> FloatArray:
    """Angular rate at each epoch (n_epochs, 3) from interval means (n_epochs - 1, 3)."""
    gyro = np.asarray(gyro, float)
    if gyro.shape[0] == 0:
        return np.zeros((n_epochs, 3))
    padded = np.concatenate([gyro[:1], gyro, gyro[-1:]], axis=0)
    return 0.5 * (padded[:-1] + padded[1:])


def antenna_states(
    truth: TruthLike, index: ArrayLike, lever_arm: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """ECEF position (m) and Earth-relative ECEF velocity (m/s) of the antenna at the truth
    epochs `index`.

    Returns:
        position (m, 3), velocity (m, 3).
    """
    idx = np.asarray(index, int)
    lever = np.asarray(lever_arm, float)
    lat, lon, alt = truth.lat[idx], truth.lon[idx], truth.alt[idx]
    c_bn = body_to_ned_matrix(truth.euler[idx])
    c_ne = np.swapaxes(ecef_to_ned_matrix(lat, lon), -1, -2)
    omega_ib = gyro_at_epochs(truth.gyro, truth.t.size)[idx]
    omega_ie_n = OMEGA_E * np.stack([np.cos(lat), np.zeros_like(lat), -np.sin(lat)], axis=-1)
    omega_eb = omega_ib - np.einsum("kji,kj->ki", c_bn, omega_ie_n)
    lever_ned = c_bn @ lever
    v_ned = truth.v_ned[idx] + np.einsum("kij,kj->ki", c_bn, np.cross(omega_eb, lever))
    r = geodetic_to_ecef(lat, lon, alt) + np.einsum("kij,kj->ki", c_ne, lever_ned)
    return r, np.einsum("kij,kj->ki", c_ne, v_ned)
