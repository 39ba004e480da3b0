"""Geometric range from the signal's light time, with the Earth's rotation during the flight.

The signal received at t_rx left the satellite at t_rx - tau, where tau solves

    tau = | R3(omega_e tau) r_sat(t_rx - tau) - r_rx(t_rx) | / c

(R3 takes the ECEF coordinates of the transmission epoch into the ECEF frame of the reception
epoch: the Sagnac effect). The fixed point is found by iteration: each step shrinks the error by
about |range rate| / c ~ 3e-6, so three steps reach picoseconds.

The range rate is the exact time derivative of this range, taken by central differences of the
light-time solution at t_rx +- delta with the receiver moved by +- v delta.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from harness.geodesy import rotate_z
from harness.gnss.constants import OMEGA_E, C
from harness.gnss.constellation import Constellation

FloatArray = NDArray[np.float64]

#: Initial guess of the light time (s): GPS signals take 67-86 ms to reach the ground.
TAU_GUESS = 0.075
#: Convergence threshold of the light-time iteration (s).
TAU_TOL = 1e-14
#: Half-step of the central difference for the range rate (s).
RATE_DELTA = 0.01


@dataclass(eq=False)
class LightTimeSolution:
    """Light-time solution for every satellite and receive epoch.

    Attributes:
        tau: (m, n) light time (s).
        range: (m, n) geometric range c tau (m), including the Sagnac effect.
        sat_pos: (m, n, 3) satellite ECEF position at transmission, transmission-time frame.
        sat_vel: (m, n, 3) satellite ECEF velocity at transmission, transmission-time frame.
        sat_pos_rx: (m, n, 3) the same position rotated into the reception-time ECEF frame.
        iterations: number of iterations used.
    """

    tau: FloatArray
    range: FloatArray
    sat_pos: FloatArray
    sat_vel: FloatArray
    sat_pos_rx: FloatArray
    iterations: int


def solve_light_time(
    constellation: Constellation,
    t_rx: ArrayLike,
    r_rx: ArrayLike,
    max_iterations: int = 10,
    earth_rotation: bool = True,
) -> LightTimeSolution:
    """Light time of every satellite's signal to a receiver.

    Args:
        constellation: the satellites.
        t_rx: (m,) reception times since the constellation epoch (s).
        r_rx: (m, 3) receiver ECEF positions at t_rx.
        max_iterations: iteration limit.
        earth_rotation: False drops R3 (only for showing how much the Sagnac term matters).

    Returns:
        the solution; see `LightTimeSolution`.
    """
    t_rx = np.asarray(t_rx, float)
    r_rx = np.asarray(r_rx, float)
    tau = np.full(t_rx.shape + (constellation.size,), TAU_GUESS)
    iterations = 0
    while iterations < max_iterations:
        iterations += 1
        pos, _ = constellation.states_per_satellite(t_rx[:, None] - tau)
        pos_rx = rotate_z(pos, OMEGA_E * tau) if earth_rotation else pos
        new_tau = np.linalg.norm(pos_rx - r_rx[:, None, :], axis=-1) / C
        change = np.max(np.abs(new_tau - tau), initial=0.0)
        tau = new_tau
        if change < TAU_TOL:
            break
    pos, vel = constellation.states_per_satellite(t_rx[:, None] - tau)
    pos_rx = rotate_z(pos, OMEGA_E * tau) if earth_rotation else pos
    rng = np.linalg.norm(pos_rx - r_rx[:, None, :], axis=-1)
    return LightTimeSolution(rng / C, rng, pos, vel, pos_rx, iterations)


def range_rate(
    constellation: Constellation,
    t_rx: ArrayLike,
    r_rx: ArrayLike,
    v_rx: ArrayLike,
    delta: float = RATE_DELTA,
) -> FloatArray:
    """Time derivative (m/s), shape (m, n), of the light-time range at t_rx.

    Central difference of `solve_light_time` at t_rx +- delta, the receiver at r_rx +- v_rx
    delta (its acceleration does not enter the first derivative at t_rx).
    """
    t_rx = np.asarray(t_rx, float)
    r_rx = np.asarray(r_rx, float)
    v_rx = np.asarray(v_rx, float)
    plus = solve_light_time(constellation, t_rx + delta, r_rx + v_rx * delta).range
    minus = solve_light_time(constellation, t_rx - delta, r_rx - v_rx * delta).range
    return (plus - minus) / (2.0 * delta)
