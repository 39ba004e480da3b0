"""The system co-simulation (harness/system): each part against the harness code it stands for,
the FMUs and the SSP against FMPy, and the whole loop against today's replay."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from harness.gnss import CoverageWindow, GnssConfig, simulate_gnss
from harness.sensors import GRADES, all_errors_case
from harness.system.aircraft import Aircraft
from harness.system.description import Scenario, describe
from harness.system.gnss_stream import GnssStream
from harness.system.guidance import WaypointGuidance
from harness.system.imu_stream import ImuStream
from harness.system.route_waypoints import cross_track, waypoints
from harness.truth import FlightSettings, Leg, Trajectory, fly, paper_route

#: A short flight for the FMU runs: 1 s of pre-roll keeps JSBSim's share small.
QUICK = dataclasses.replace(FlightSettings(), pre_roll_s=1.0)


@pytest.fixture(scope="module")
def fmus(tmp_path_factory, fmu_path):
    from harness.system.fmu_build import build_fmus

    out = dict(build_fmus(tmp_path_factory.mktemp("fmus"), force=True))
    out["gpsins.fmu"] = fmu_path
    return out


def test_aircraft_steps_reproduce_the_truth_flight_bit_for_bit():
    s = FlightSettings(route=(Leg("straight", 90.0, 1.0), Leg("turn", 180.0, 2.0)), pre_roll_s=1.0)
    tr = fly(s)
    a = Aircraft(s)
    rows = []
    for k in range(tr.n_steps):
        a.command(s.route[tr.leg[k]].heading_deg, s.alt_ft)
        rows.append((*a.step(tr.dt_imu), a.state()))
    a.close()
    assert np.array_equal(np.array([r[0] for r in rows]), tr.dtheta)
    assert np.array_equal(np.array([r[1] for r in rows]), tr.dvel)
    assert np.array_equal(np.array([r[2].lat for r in rows]), tr.lat[1:])
    assert np.array_equal(np.array([r[2].euler for r in rows]), tr.euler[1:])
    with pytest.raises(ValueError, match="whole number"):
        Aircraft(s).step(0.0123)


def test_aircraft_speed_command_holds_the_airspeed():
    from harness.system.aircraft import KT
    from harness.truth.jsbsim_flight import FT

    a = Aircraft(QUICK)
    speeds = []
    for k in range(6000):
        a.command(90.0, QUICK.alt_ft, 90.0)
        a.step(0.01)
        if k >= 3000 and k % 100 == 0:
            speeds.append(a.fdm["velocities/vtrue-fps"] * FT / KT)
    alt = a.state().alt
    a.close()
    assert abs(np.mean(speeds) - 90.0) < 1.0  # from 100 kt trim
    assert np.max(np.abs(np.array(speeds) - 90.0)) < 3.0
    assert abs(alt - QUICK.alt_ft * FT) < 50.0  # the altitude hold kept


@pytest.mark.parametrize("grade", [None, "tactical", "consumer"])
def test_imu_stream_equals_the_batch_error_model(grade):
    model = GRADES[grade] if grade else all_errors_case("high").imu
    model = dataclasses.replace(model, gyro_lsb_rad=2e-7, accel_lsb_mps=3e-5)  # carry tested
    rng = np.random.default_rng(5)
    n, dt = 2000, 0.01
    dtheta, dvel = 1e-3 * rng.standard_normal((n, 3)), 0.1 * rng.standard_normal((n, 3))
    batch = model.apply(dtheta, dvel, dt, np.random.default_rng(11))
    stream = ImuStream(model, n, dt, 11)
    out = [stream.apply(k, dtheta[k], dvel[k]) for k in range(n)]
    assert np.array_equal(np.array([o[0] for o in out]), batch.dtheta)
    assert np.array_equal(np.array([o[1] for o in out]), batch.dvel)
    with pytest.raises(IndexError, match="outside"):
        stream.apply(n, dtheta[0], dvel[0])


def _slice(tr: Trajectory, n: int) -> Trajectory:
    cut = {f: getattr(tr, f)[: n + 1] for f in ("t", "lat", "lon", "alt", "v_ned", "euler")}
    cut |= {f: getattr(tr, f)[: n + 1] for f in ("gyro_inst", "accel_inst", "leg")}
    cut |= {f: getattr(tr, f)[:n] for f in ("dtheta", "dvel", "gyro", "accel")}
    return Trajectory(dt_imu=tr.dt_imu, **cut)


def test_gnss_stream_equals_the_batch_simulator(short_flight):
    tr = _slice(short_flight, 6000)  # 60 s, into the first turn
    schedule = (
        CoverageWindow(20.0, 35.0, 5),
        CoverageWindow(35.0, 50.0, 3),
        CoverageWindow(50.0, 1e9, 0),
    )
    config = GnssConfig(schedule=schedule, lever_arm=(0.5, -0.2, -1.0))
    batch = simulate_gnss(tr, config, seed=3)
    stream = GnssStream(config, 3, tr.n_steps, tr.dt_imu)
    assert np.array_equal(stream.index, batch.raw.index)
    raw, pvt = batch.raw.fmu_inputs(), batch.pvt.fmu_inputs()
    for j, k in enumerate(stream.index[:-1]):
        truth = {
            "lat": tr.lat[k],
            "lon": tr.lon[k],
            "alt": tr.alt[k],
            "v_ned": tr.v_ned[k],
            "euler": tr.euler[k],
        }
        got = stream.measure(j, truth, tr.gyro[max(k - 1, 0)], tr.gyro[k])
        for name, value in got.items():
            want = raw[name][j] if name in raw else pvt[name][j]
            assert value == want, f"{name} at epoch {j}"
    assert batch.raw.valid[-2].sum() == 0 and batch.raw.valid[25].sum() == 5


def test_route_waypoints_and_cross_track_sign():
    v = 50.0
    p = waypoints(paper_route(), v)
    assert np.allclose(p[1], [0.0, v * (180 + 22.5)])
    assert np.allclose(p[2] - p[1], [-v * (22.5 + 180 + 22.5), 0.0])
    assert np.allclose(p[3] - p[2], [0.0, -v * (22.5 + 180)])
    assert cross_track(p, 0, np.array([-10.0, 100.0])) == pytest.approx(10.0)  # south = right
    assert cross_track(p, 1, np.array([p[1][0] - 50.0, p[1][1] + 7.0])) == pytest.approx(-7.0)


def test_guidance_brings_a_kinematic_aircraft_onto_each_leg():
    v, dt = 50.0, 0.1
    law = WaypointGuidance(waypoints(paper_route(), v), v)
    pos, heading, xte = np.array([30.0, 0.0]), 90.0, []  # 30 m left of the first leg
    for _ in range(6300):
        cmd, x = law.update(pos, dt)
        turn = (cmd - heading + 180.0) % 360.0 - 180.0
        heading += float(np.clip(turn, -3.0 * dt * 6.0, 3.0 * dt * 6.0))  # 18 deg/s at most
        pos = pos + v * dt * np.array(
            [math.cos(math.radians(heading)), math.sin(math.radians(heading))]
        )
        xte.append(x)
    assert law.segment == 2
    assert abs(xte[1500]) < 0.5  # 150 s: converged on the first leg
    assert abs(xte[-1]) < 0.5  # the end of the last leg


def test_each_fmu_passes_fmpy_validation(fmus):
    for name, path in fmus.items():
        assert validate_fmu(str(path)) == [], name


def _initial(s: Scenario) -> dict:
    a = Aircraft(s.flight)
    st = a.state()
    a.close()
    return {"lat": st.lat, "lon": st.lon, "alt": st.alt, "v_ned": st.v_ned, "euler": st.euler}


def test_open_loop_gpsins_outputs_equal_todays_replay(fmus):
    from harness.system.master import run_system
    from harness.system.replay import replay

    s = Scenario(mode="TC", source=0, coverage=0, duration_s=12.0, flight=QUICK)
    run = run_system(s, fmus)
    ref = replay(run, fmus["gpsins.fmu"])
    metres = 6.4e6 * math.pi / 180.0
    for name in ("nav_lat", "nav_lon"):
        assert np.max(np.abs(run.nav[name] - ref[name])) * metres < 1e-6, name
    for name in ("nav_alt", "nav_vn", "nav_ve", "nav_vd", "nav_yaw", "sats_used"):
        assert np.max(np.abs(run.nav[name] - ref[name])) < 1e-6, name
    assert run.nav["sats_used"][-1] >= 4  # the raw channels reached the filter
    # and the loop was real: the aircraft followed the guidance's commands
    assert np.ptp(run.guidance["heading_cmd"]) > 0.0


def test_closed_loop_steers_by_the_navigation_solution(fmus):
    from harness.system.closed_loop import loop_errors
    from harness.system.master import run_system

    s = Scenario(mode="LC", source=1, coverage=0, duration_s=12.0, flight=QUICK)
    nav_run = run_system(s, fmus)
    truth_run = run_system(dataclasses.replace(s, source=0), fmus)
    nav, truth = loop_errors(nav_run), loop_errors(truth_run)
    # the guidance FMU's own cross-track error is that of GpsIns's solution (source 1), of the
    # truth (source 0), as recomputed from the recorded outputs
    assert np.max(np.abs(nav_run.guidance["xte"][1:] - nav.xte_seen[1:])) < 1e-6
    assert np.max(np.abs(truth_run.guidance["xte"][1:] - truth.xte_true[1:])) < 1e-6
    assert np.max(np.abs(nav.xte_seen - nav.xte_true)) > 0.1  # the two differ by metres
    # so the flights differ: the navigation error moved the aircraft
    assert np.max(np.abs(nav.xte_true - truth.xte_true)) > 0.1


def test_ssp_validates_and_runs_in_fmpy(fmus, tmp_path):
    from fmpy.ssp.ssd import read_ssd

    from harness.system.fmpy_runner import run_with_fmpy
    from harness.system.ssp import write_ssp

    s = Scenario(mode="TC", source=1, coverage=0, duration_s=0.3, flight=QUICK)
    desc = describe(s, _initial(s))
    path = write_ssp(desc, fmus, tmp_path / "system.ssp")
    ssd = read_ssd(str(path))  # schema validation
    assert len(ssd.system.connections) == len(desc.connections)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result, _ = run_with_fmpy(path, s.n_steps, s.step)
    assert len(result) == s.n_steps
    lat = np.radians(result["gpsins.nav_lat"][-1])
    assert abs(lat - result["aircraft.lat"][-1]) * 6.4e6 < 30.0  # within the initial error
