"""Static alignment (align=1) through the FMU: leveling and gyrocompassing at two latitudes,
within the theory's bounds for the sensor biases, through rocking (a Monte Carlo of a
navigation-grade IMU with an honest heading sigma), a clear status when the vehicle drives
off, and the GNSS-only fix while aligning."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.cosim import imu_only, run_fmu
from harness.geodesy import OMEGA_IE
from harness.gnss import GnssConfig, simulate_gnss
from harness.scenario import aided_inputs
from harness.sensors import GRADES, ImuErrorModel, stationary_imu
from harness.sensors.stationary import rocking
from harness.study.synthetic import at_rest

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
    # The filter's attitude uncertainty after alignment follows the same theory.
    assert r["nav_sd_yaw"][k] < 3 * yaw_bound + 0.5


def test_driving_off_is_refused_and_the_alignment_restarts(fmu_path):
    # At rest (rocking) for 30 s, then 1 m/s^2 forward: the window is refused as it happens.
    dt = 0.01
    s = stationary_imu(
        math.radians(45.0),
        0.3,
        50.0,
        np.radians((0.0, 0.0, 10.0)),
        int(70 / dt),
        dt,
        disturbance=rocking(np.random.default_rng(5)),
    )
    dvel = s.dvel.copy()
    dvel[3000:, 0] += 1.0 * dt
    params = {"mode": 0, "align": 1, "align_time": ALIGN_S, "gravity_model": 0, "init_lat": 45.0}
    r = run_fmu(fmu_path, params, imu_only(s.dtheta, dvel, dt))
    assert r.warnings == 1, "reported once per episode of motion"
    assert any("not at rest" in m and "sustained" in m for _, _, m in r.log), r.log
    moved = np.flatnonzero(r["nav_status"] == 3)
    assert 3000 < moved[0] < 3300, moved
    assert np.all(r["nav_status"][moved[0] + 1 :] == 0), "still aligning: the window restarted"


def test_rocking_navigation_grade_alignment_is_accurate_and_honest(fmu_path):
    """24 draws: navigation-grade IMU, 45 deg latitude, 60 s at rest with people boarding
    (0.3 m/s^2, 3 mrad/s RMS at 1-5 Hz), random heading. Every window completes; the heading
    error is small and inside the reported 3 sigma, and the sigma is not inflated."""
    dt, lat = 0.01, 45.0
    imu = GRADES["navigation"]
    errs, sds = [], []
    for seed in range(24):
        rng = np.random.default_rng(100 + seed)
        euler = (rng.normal(0, 1.0), rng.normal(0, 1.0), rng.uniform(-180, 180))
        s = stationary_imu(
            math.radians(lat),
            0.3,
            50.0,
            np.radians(euler),
            int(61 / dt),
            dt,
            disturbance=rocking(rng),
        )
        out = imu.apply(s.dtheta, s.dvel, dt, rng)
        params = {
            "mode": 0,
            "align": 1,
            "align_time": ALIGN_S,
            "gravity_model": 0,
            "init_lat": lat,
            "init_lon": math.degrees(0.3),
            "init_alt": 50.0,
            **imu.fmu_parameters(),
        }
        r = run_fmu(fmu_path, params, imu_only(out.dtheta, out.dvel, dt))
        k = int(ALIGN_S / dt)
        assert r["nav_status"][k - 1] == 0 and r["nav_status"][k] != 0, f"draw {seed} did not align"
        true_yaw = math.degrees(s.euler[k, 2])
        errs.append((r["nav_yaw"][k] - true_yaw + 180.0) % 360.0 - 180.0)
        sds.append(r["nav_sd_yaw"][k])
    errs, sds = np.array(errs), np.array(sds)
    rms = float(np.sqrt(np.mean(errs**2)))
    inside = float(np.mean(np.abs(errs) <= 3 * sds))
    normalized = float(np.sqrt(np.mean((errs / sds) ** 2)))
    print(
        f"heading error RMS {rms:.4f} deg, sigma {np.mean(sds):.4f} deg, inside 3 sigma "
        f"{inside:.0%}, normalized RMS {normalized:.2f}"
    )
    assert rms <= 0.5 and inside >= 0.95 and normalized > 0.3, (errs, sds)


def test_the_gnss_only_fix_is_output_while_aligning(fmu_path):
    tr = at_rest(45.0, 10.0, 100.0, (0.0, 0.0, 30.0), 20.0)
    sim = simulate_gnss(tr, GnssConfig(), seed=3)
    inputs = aided_inputs(tr, tr.dtheta, tr.dvel, sim)
    params = {"mode": 3, "align": 1, "align_time": 60.0, "gravity_model": 0, "init_lat": 45.0}
    r = run_fmu(fmu_path, params, inputs)
    assert np.all(r["nav_status"][1:] == 0), "still aligning"
    valid = r["gnss_valid"].astype(bool)
    assert valid.sum() > 0.8 * len(valid), "a fix at every epoch"
    north = np.radians(r["gnss_lat"][valid] - 45.0) * 6.37e6
    assert np.all(np.abs(north) < 30.0) and np.all(r["gnss_sats"][valid] >= 4)


def test_a_nan_sample_during_alignment_is_refused_and_alignment_still_succeeds(fmu_path):
    dt = 0.01
    s = stationary_imu(math.radians(30.0), 0.0, 0.0, np.radians((0.5, 0.5, 80.0)), int(70 / dt), dt)
    dtheta = s.dtheta.copy()
    dtheta[1000, 1] = np.nan
    params = {"mode": 0, "align": 1, "align_time": ALIGN_S, "gravity_model": 0, "init_lat": 30.0}
    r = run_fmu(fmu_path, params, imu_only(dtheta, s.dvel, dt))
    assert r["imu_refused"][-1] == 1 and r["nav_status"][1001] == 3
    assert abs(r["nav_yaw"][-1] - 80.0) < 0.01 and np.all(np.isfinite(r["nav_lat"]))
