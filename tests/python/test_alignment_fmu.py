"""Static alignment (align=1) through the FMU: leveling and gyrocompassing at two latitudes,
within the theory's bounds for the sensor biases, and a clear status when the vehicle moves."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.cosim import imu_only, run_fmu
from harness.geodesy import OMEGA_IE
from harness.sensors import ImuErrorModel, stationary_imu
from harness.sensors.stationary import Disturbance

G = 9.80665
ALIGN_S = 60.0


def _align(fmu, lat_deg, euler_deg, imu_model=None, disturbance=None, seconds=ALIGN_S + 5):
    dt = 0.01
    s = stationary_imu(
        math.radians(lat_deg),
        0.3,
        50.0,
        np.radians(euler_deg),
        int(seconds / dt),
        dt,
        disturbance=disturbance,
    )
    dtheta, dvel = s.dtheta, s.dvel
    if imu_model is not None:
        out = imu_model.apply(dtheta, dvel, dt, np.random.default_rng(3))
        dtheta, dvel = out.dtheta, out.dvel
    params = {
        "mode": 0,
        "align": 1,
        "align_time": ALIGN_S,
        "gravity_model": 0,
        "init_lat": lat_deg,
        "init_lon": math.degrees(0.3),
        "init_alt": 50.0,
        # The initial attitude parameters are ignored when aligning: give nonsense.
        "init_roll": 40.0,
        "init_pitch": -30.0,
        "init_yaw": 170.0,
        **(imu_model.fmu_parameters() if imu_model is not None else {}),
    }
    return run_fmu(fmu, params, imu_only(dtheta, dvel, dt))


@pytest.mark.parametrize("lat_deg", [20.0, 55.0])
def test_alignment_errors_are_within_the_bias_bounds(fmu_path, lat_deg):
    ba, bg = 1e-3, 1e-7  # 100 micro-g, 0.02 deg/h
    model = ImuErrorModel(
        accel_bias_ug=(ba / G * 1e6,) * 3, gyro_bias_dph=(math.degrees(bg) * 3600,) * 3
    )
    euler = (1.0, -2.0, 35.0)
    r = _align(fmu_path, lat_deg, euler, model)
    k = int(ALIGN_S / 0.01) + 10
    assert np.all(r["nav_status"][: k - 20] == 0), "initializing while aligning"
    err = np.array([r["nav_roll"][k], r["nav_pitch"][k], r["nav_yaw"][k]]) - np.array(euler)
    tilt_bound = 2 * math.degrees(ba / G)
    yaw_bound = 2 * math.degrees(bg / (OMEGA_IE * math.cos(math.radians(lat_deg))))
    assert abs(err[0]) < tilt_bound and abs(err[1]) < tilt_bound, err
    assert abs(err[2]) < yaw_bound + 0.05, (err, yaw_bound)
    # The filter's attitude uncertainty after alignment follows the same theory: not inflated
    # past it, and not so small that the heading error falls outside 3 sigma (two-sided).
    assert r["nav_sd_yaw"][k] < 3 * yaw_bound + 0.5
    sd = np.array([r["nav_sd_roll"][k], r["nav_sd_pitch"][k], r["nav_sd_yaw"][k]])
    assert np.all(np.abs(err) <= 3 * sd), (err, sd)


def test_a_moving_vehicle_restarts_the_alignment_with_a_fault_status(fmu_path):
    r = _align(fmu_path, 45.0, (0.0, 0.0, 10.0), disturbance=Disturbance(sway_deg=(3.0, 3.0, 5.0)))
    k = int(ALIGN_S / 0.01)  # the output row after the step that closes the window
    assert r.warnings >= 1
    assert any("not at rest" in m for _, _, m in r.log)
    assert r["nav_status"][k] == 3
    assert np.all(r["nav_status"][k + 5 :] == 0), "still aligning: the window restarted"


def test_a_nan_sample_during_alignment_is_refused_and_alignment_still_succeeds(fmu_path):
    dt = 0.01
    s = stationary_imu(math.radians(30.0), 0.0, 0.0, np.radians((0.5, 0.5, 80.0)), int(70 / dt), dt)
    dtheta = s.dtheta.copy()
    dtheta[1000, 1] = np.nan
    params = {"mode": 0, "align": 1, "align_time": ALIGN_S, "gravity_model": 0, "init_lat": 30.0}
    r = run_fmu(fmu_path, params, imu_only(dtheta, s.dvel, dt))
    assert r["imu_refused"][-1] == 1 and r["nav_status"][1001] == 3
    assert abs(r["nav_yaw"][-1] - 80.0) < 0.01 and np.all(np.isfinite(r["nav_lat"]))
