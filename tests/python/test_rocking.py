"""The rocking disturbance of the simulated static cases: the RMS it is asked for, in the band,
with bounded displacement and angles (a vehicle at rest on average)."""

from __future__ import annotations

import math

import numpy as np

from harness.sensors import stationary_imu
from harness.sensors.stationary import rocking


def test_rocking_has_the_requested_rms_and_stays_put():
    rng = np.random.default_rng(7)
    d = rocking(rng, accel_rms=0.3, rate_rms=3e-3, components=4)
    dt = 0.01
    at_rest = stationary_imu(math.radians(45), 0.0, 0.0, (0.0, 0.0, 0.0), 6000, dt)
    s = stationary_imu(math.radians(45), 0.0, 0.0, (0.0, 0.0, 0.0), 6000, dt, disturbance=d)
    force = (s.dvel - at_rest.dvel) / dt
    rate = (s.dtheta - at_rest.dtheta) / dt
    # Per axis, over 60 s of four sinusoids: the RMS asked for within sampling scatter.
    assert np.all(np.abs(np.sqrt(np.mean(force**2, axis=0)) - 0.3) < 0.06), force.std(axis=0)
    assert np.all(np.abs(np.sqrt(np.mean(rate**2, axis=0)) - 3e-3) < 0.7e-3), rate.std(axis=0)
    assert np.max(np.abs(s.displacement_ned)) < 0.02
    assert np.max(np.abs(s.euler - s.euler0)) < 2e-3
    hz = np.asarray(d.vibration_hz)
    assert hz.shape == (4, 3) and np.all((hz >= 1.0) & (hz <= 5.0))
