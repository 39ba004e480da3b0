"""Exact synthetic IMU at rest on the Earth, optionally swaying, for alignment tests.

At rest the body turns with the Earth, so an ideal IMU measures the Earth rate
w_ib^b = C_n^b w_ie^n, w_ie^n = [w cos lat, 0, -w sin lat], and the specific force
f^b = -C_n^b g^n (g^n gravity, gravitation plus centrifugal). Both are constant, so the
increments w_ib^b dt and f^b dt are exact.

A disturbance adds an angular sway of the Euler angles about their nominal values and a
linear vibration of the IMU about its nominal position (an engine running, wind, people
boarding: a "moving" vehicle that stays put on average). The increments are then the
integrals, by 8-point Gauss-Legendre quadrature per interval, of
w_ib^b = w_nb^b(Euler angles and rates) + C_n^b w_ie^n and
f^b = C_n^b (a^n + 2 w_ie^n x v^n - g^n), with a^n, v^n the vibration's acceleration and
velocity in NED; gravity and the Earth rate are held at the nominal position, an error of
order displacement / Earth radius.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from harness.geodesy import earth_rate_ned
from harness.sensors.gravity import gravity_ned
from harness.sensors.rotation import body_to_ned, euler_rates_to_body_rate

_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(8)

Vector3 = tuple[float, float, float]


@dataclass(frozen=True)
class Disturbance:
    """Sinusoidal motion of a vehicle at rest on average.

    Each field is one value per axis, (3,), or several sinusoids per axis, (K, 3), summed.

    Attributes:
        sway_deg: amplitude of roll, pitch, yaw sway (deg): angle = nominal + A sin(2 pi f t + p).
        sway_hz: frequency of each sway (Hz).
        vibration_m: amplitude of the north, east, down vibration (m): displacement
            A (cos p - cos(2 pi f t + p)), so the IMU starts at the nominal position.
        vibration_hz: frequency of each vibration (Hz).
        sway_phase, vibration_phase: phases p (rad), 0 by default.
    """

    sway_deg: Any = (0.0, 0.0, 0.0)
    sway_hz: Any = (0.5, 0.4, 0.3)
    vibration_m: Any = (0.0, 0.0, 0.0)
    vibration_hz: Any = (2.0, 2.5, 3.0)
    sway_phase: Any = (0.0, 0.0, 0.0)
    vibration_phase: Any = (0.0, 0.0, 0.0)


def rocking(
    rng: np.random.Generator,
    accel_rms: float = 0.3,
    rate_rms: float = 3e-3,
    band_hz: tuple[float, float] = (1.0, 5.0),
    components: int = 4,
) -> Disturbance:
    """Random rocking of a vehicle at rest, as people boarding a car cause: on every axis
    `components` sinusoids at random frequencies in `band_hz` and random phases, scaled so the
    specific-force disturbance has RMS `accel_rms` (m/s^2) and the angular rate `rate_rms`
    (rad/s) per axis. Displacements and angles stay bounded (millimetres, tenths of mrad)."""
    shape = (components, 3)
    hz_v = rng.uniform(*band_hz, shape)
    hz_s = rng.uniform(*band_hz, shape)
    w_v, w_s = 2.0 * np.pi * hz_v, 2.0 * np.pi * hz_s
    # Equal acceleration (rate) amplitude per sinusoid: RMS of the sum = a sqrt(K / 2).
    a = accel_rms / np.sqrt(components / 2.0)
    r = rate_rms / np.sqrt(components / 2.0)
    return Disturbance(
        sway_deg=np.degrees(r / w_s),
        sway_hz=hz_s,
        vibration_m=a / w_v**2,
        vibration_hz=hz_v,
        sway_phase=rng.uniform(0.0, 2.0 * np.pi, shape),
        vibration_phase=rng.uniform(0.0, 2.0 * np.pi, shape),
    )


@dataclass(frozen=True)
class StationaryImu:
    """Synthetic IMU increments of a vehicle at rest, and their exact truth.

    Attributes:
        dt: sample interval (s).
        dtheta: (N, 3) angular increments w.r.t. inertial space, body FRD (rad).
        dvel: (N, 3) specific-force increments, body FRD (m/s).
        euler: (N+1, 3) true roll, pitch, yaw at the epochs k dt (rad).
        euler0: (3,) nominal (mean) roll, pitch, yaw (rad): what an alignment should find.
        displacement_ned: (N+1, 3) true displacement from the nominal position (m).
        lat, lon: nominal geodetic latitude and longitude (rad).
        alt: nominal ellipsoidal height (m).
        gravity_ned: (3,) gravity g^n used (m/s^2).
        gravity_model: "normal" or "j2".
    """

    dt: float
    dtheta: np.ndarray
    dvel: np.ndarray
    euler: np.ndarray
    euler0: np.ndarray
    displacement_ned: np.ndarray
    lat: float
    lon: float
    alt: float
    gravity_ned: np.ndarray
    gravity_model: str

    def initial_state(self) -> dict[str, Any]:
        """Return the true state at t = 0, keyed like `harness.truth.Trajectory.at(0)`."""
        return {
            "t": 0.0,
            "lat": self.lat,
            "lon": self.lon,
            "alt": self.alt,
            "v_ned": np.zeros(3),
            "euler": self.euler[0].copy(),
        }


def stationary_imu(
    lat: float,
    lon: float,
    alt: float,
    euler: np.ndarray | Vector3,
    n: int,
    dt: float,
    gravity_model: str = "normal",
    disturbance: Disturbance | None = None,
) -> StationaryImu:
    """Return the increments an ideal IMU measures at rest on the Earth.

    Args:
        lat, lon: geodetic latitude and longitude (rad).
        alt: ellipsoidal height (m).
        euler: nominal roll, pitch, yaw of body FRD w.r.t. NED, Z-Y-X (rad).
        n: number of samples.
        dt: sample interval (s).
        gravity_model: "normal" (WGS84 Somigliana) or "j2" (J2 gravitation + centrifugal).
        disturbance: optional sway and vibration; None for a vehicle perfectly at rest.
    """
    euler0 = np.asarray(euler, dtype=float).copy()
    g_n = gravity_ned(lat, lon, alt, gravity_model)
    w_ie = earth_rate_ned(lat)
    epochs = np.arange(n + 1) * dt
    if disturbance is None:
        c_nb = body_to_ned(euler0).T
        dtheta = np.tile(c_nb @ w_ie * dt, (n, 1))
        dvel = np.tile(-(c_nb @ g_n) * dt, (n, 1))
        euler_k = np.tile(euler0, (n + 1, 1))
        displacement = np.zeros((n + 1, 3))
    else:
        t = epochs[:-1, None] + 0.5 * dt * (1.0 + _GAUSS_NODES[None, :])  # (n, 8)
        weights = 0.5 * dt * _GAUSS_WEIGHTS[None, :, None]
        rate, force = _body_rate_and_force(t, euler0, w_ie, g_n, disturbance)
        dtheta = np.sum(weights * rate, axis=1)
        dvel = np.sum(weights * force, axis=1)
        euler_k, _ = _sway(epochs, euler0, disturbance)
        displacement = _vibration(epochs, disturbance)[0]
    return StationaryImu(
        dt=dt,
        dtheta=dtheta,
        dvel=dvel,
        euler=euler_k,
        euler0=euler0,
        displacement_ned=displacement,
        lat=float(lat),
        lon=float(lon),
        alt=float(alt),
        gravity_ned=g_n,
        gravity_model=gravity_model,
    )


def _sway(t: np.ndarray, euler0: np.ndarray, d: Disturbance) -> tuple[np.ndarray, np.ndarray]:
    """Euler angles and their rates (..., 3) at times t (...)."""
    amp, omega, p0 = _components(np.radians(np.asarray(d.sway_deg)), d.sway_hz, d.sway_phase)
    phase = t[..., None, None] * omega + p0
    return euler0 + np.sum(amp * np.sin(phase), axis=-2), np.sum(
        amp * omega * np.cos(phase), axis=-2
    )


def _components(amp, hz, phase) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Amplitudes, angular frequencies and phases as (K, 3) arrays."""
    amp = np.atleast_2d(np.asarray(amp, dtype=float))
    omega = 2.0 * np.pi * np.broadcast_to(np.atleast_2d(np.asarray(hz, dtype=float)), amp.shape)
    p0 = np.broadcast_to(np.atleast_2d(np.asarray(phase, dtype=float)), amp.shape)
    return amp, omega, p0


def _vibration(t: np.ndarray, d: Disturbance) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Displacement, velocity and acceleration (..., 3) in NED at times t (...)."""
    amp, omega, p0 = _components(d.vibration_m, d.vibration_hz, d.vibration_phase)
    phase = t[..., None, None] * omega + p0
    return (
        np.sum(amp * (np.cos(p0) - np.cos(phase)), axis=-2),
        np.sum(amp * omega * np.sin(phase), axis=-2),
        np.sum(amp * omega**2 * np.cos(phase), axis=-2),
    )


def _body_rate_and_force(
    t: np.ndarray, euler0: np.ndarray, w_ie: np.ndarray, g_n: np.ndarray, d: Disturbance
) -> tuple[np.ndarray, np.ndarray]:
    """Inertial angular rate and specific force in body axes (..., 3) at times t (...)."""
    angles, angle_rates = _sway(t, euler0, d)
    c_nb = np.swapaxes(body_to_ned(angles), -1, -2)
    _, vel, acc = _vibration(t, d)
    force_n = acc + 2.0 * np.cross(w_ie, vel) - g_n
    rate = euler_rates_to_body_rate(angles, angle_rates) + np.einsum("...ij,j->...i", c_nb, w_ie)
    return rate, np.einsum("...ij,...j->...i", c_nb, force_n)
