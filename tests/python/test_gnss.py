"""Tests of the GNSS simulation (harness.gnss) on synthetic truth: no JSBSim needed."""

from __future__ import annotations

import numpy as np
import pytest

from harness.geodesy import WGS84_A, WGS84_E2
from harness.gnss import (
    N_CHANNELS,
    OMEGA_E,
    C,
    ClockModel,
    CoverageWindow,
    FixStatus,
    GnssConfig,
    GnssErrorModel,
    TruthArrays,
    antenna_states,
    assign_channels,
    body_to_ned_matrix,
    clock_process_noise,
    ecef_to_geodetic,
    ecef_to_ned_matrix,
    elevation_azimuth,
    geodetic_to_ecef,
    iono_obliquity,
    nominal_constellation,
    pvt_from_raw,
    rotate_z,
    simulate_clock,
    simulate_gnss,
    simulate_raw,
    solve_fix,
    solve_light_time,
    tropo_mapping,
    visible,
)

LAT0, LON0, ALT0 = np.radians(45.0), np.radians(7.0), 300.0
SPEED = 60.0


def static_truth(
    duration: float,
    dt: float = 1.0,
    lat: float = LAT0,
    lon: float = LON0,
    alt: float = ALT0,
    yaw0: float = 0.0,
    yaw_rate: float = 0.0,
) -> TruthArrays:
    """A receiver at rest, level, turning in yaw at a constant rate (0 by default)."""
    t = np.arange(0.0, duration + dt / 2, dt)
    n = t.size
    euler = np.zeros((n, 3))
    euler[:, 2] = yaw0 + yaw_rate * t
    mid = 0.5 * (euler[:-1] + euler[1:])
    omega_ie_n = OMEGA_E * np.array([np.cos(lat), 0.0, -np.sin(lat)])
    gyro = np.einsum("kji,j->ki", body_to_ned_matrix(mid), omega_ie_n) + [0.0, 0.0, yaw_rate]
    return TruthArrays(
        t, np.full(n, lat), np.full(n, lon), np.full(n, alt), np.zeros((n, 3)), euler, gyro
    )


def northbound_truth(duration: float, dt: float = 1.0) -> TruthArrays:
    """Level flight due north at about 60 m/s and constant height; lat(t) is linear, and the
    north velocity is (M + h) dlat/dt exactly, so position and velocity agree to rounding."""
    t = np.arange(0.0, duration + dt / 2, dt)
    n = t.size

    def meridian_radius(lat: np.ndarray) -> np.ndarray:
        return WGS84_A * (1 - WGS84_E2) / (1 - WGS84_E2 * np.sin(lat) ** 2) ** 1.5

    rate = SPEED / (meridian_radius(np.array(LAT0)) + ALT0)
    lat = LAT0 + rate * t
    v_ned = np.zeros((n, 3))
    v_ned[:, 0] = (meridian_radius(lat) + ALT0) * rate
    mid_lat = 0.5 * (lat[:-1] + lat[1:])
    # Level, heading north: body = NED; omega_ib = omega_ie + omega_en, omega_en = (0, -rate, 0).
    gyro = np.stack(
        [OMEGA_E * np.cos(mid_lat), -rate + 0 * mid_lat, -OMEGA_E * np.sin(mid_lat)], axis=-1
    )
    return TruthArrays(t, lat, np.full(n, LON0), np.full(n, ALT0), v_ned, np.zeros((n, 3)), gyro)


def fix_errors(raw, k: int) -> tuple[float, float]:
    """Position (m) and velocity (m/s) error norms of the least-squares fix at epoch k."""
    fix = solve_fix(*raw.used(k))
    assert fix.valid
    return (
        float(np.linalg.norm(fix.position - raw.antenna_pos[k])),
        float(np.linalg.norm(fix.velocity - raw.antenna_vel[k])),
    )


# ---------------------------------------------------------------- constellation


def test_constellation_radius_and_period():
    const = nominal_constellation()
    assert const.size == 24
    assert sorted(const.prn) == list(range(1, 25))
    pos, vel = const.states(np.array([0.0, 1234.5, 86400.0]))
    assert pos.shape == vel.shape == (3, 24, 3)
    np.testing.assert_allclose(np.linalg.norm(pos, axis=-1), 26559.7e3, rtol=1e-12)
    period_min = const.period / 60.0
    np.testing.assert_allclose(period_min, 11 * 60 + 58, atol=0.5)
    # The velocity is the time derivative of the position.
    h = 1e-3
    p_plus, _ = const.states(1000.0 + h)
    p_minus, _ = const.states(1000.0 - h)
    _, v = const.states(1000.0)
    np.testing.assert_allclose((p_plus - p_minus) / (2 * h), v, atol=1e-4)
    # Six planes of four, 55 deg inclination: the angular momentum makes 55 deg with the z axis.
    h_vec = np.cross(pos[0], vel[0] + np.cross([0, 0, OMEGA_E], pos[0]))
    incl = np.degrees(np.arccos(h_vec[:, 2] / np.linalg.norm(h_vec, axis=1)))
    np.testing.assert_allclose(incl, 55.0, atol=1e-9)


def test_visibility_everywhere():
    const = nominal_constellation()
    t = np.arange(0.0, 86400.0, 900.0)
    counts = []
    for lat_deg in range(-90, 91, 15):
        for lon_deg in range(-180, 180, 45):
            lat, lon = np.radians(lat_deg), np.radians(lon_deg)
            r = np.broadcast_to(geodetic_to_ecef(lat, lon, 0.0), (t.size, 3))
            vis, _, _ = visible(const, t, r, np.full(t.size, lat), np.full(t.size, lon), 10.0)
            counts.append(vis.sum(axis=1))
    counts = np.concatenate(counts)
    assert counts.min() >= 4
    assert 6 <= np.median(counts) <= 10
    assert np.mean((counts >= 6) & (counts <= 10)) > 0.8


def test_start_time_changes_geometry():
    truth = static_truth(10.0)
    a = simulate_raw(truth, GnssConfig.ideal(start_gps_seconds=0.0))
    b = simulate_raw(truth, GnssConfig.ideal(start_gps_seconds=4 * 3600.0))
    assert set(a.prn[0][a.valid[0]]) != set(b.prn[0][b.valid[0]])


# ---------------------------------------------------------------- light time, Sagnac


def test_light_time_converges():
    const = nominal_constellation()
    truth = static_truth(600.0, dt=60.0)
    r = geodetic_to_ecef(truth.lat, truth.lon, truth.alt)
    sol = solve_light_time(const, truth.t, r)
    assert sol.iterations <= 5
    lat, lon, _ = ecef_to_geodetic(r)
    el, _ = elevation_azimuth(r, sol.sat_pos_rx, lat, lon)
    above = el > 0
    assert np.all((sol.tau[above] > 0.067) & (sol.tau[above] < 0.086))
    # The fixed point holds: tau = |R3(w tau) r_sat(t - tau) - r_rx| / c.
    pos, _ = const.states_per_satellite(truth.t[:, None] - sol.tau)
    resid = np.linalg.norm(rotate_z(pos, OMEGA_E * sol.tau) - r[:, None, :], axis=-1) / C - sol.tau
    assert np.abs(resid).max() < 1e-12


def test_sagnac_matters():
    truth = static_truth(300.0, dt=60.0)
    raw = simulate_raw(truth, GnssConfig.ideal())
    const = nominal_constellation()
    with_rot = solve_light_time(const, raw.t_gps, raw.antenna_pos)
    without = solve_light_time(const, raw.t_gps, raw.antenna_pos, earth_rotation=False)
    assert np.abs(with_rot.range - without.range).max() > 10.0
    for k in range(len(raw)):
        good = solve_fix(*raw.used(k))
        naive = solve_fix(*raw.used(k), earth_rotation=False)
        assert good.valid and naive.valid
        assert np.linalg.norm(good.position - raw.antenna_pos[k]) < 0.01
        assert 10.0 < np.linalg.norm(naive.position - good.position) < 200.0


def test_reported_satellite_state_is_at_transmission_not_rotated():
    truth = static_truth(5.0)
    raw = simulate_raw(truth, GnssConfig.ideal())
    const = nominal_constellation()
    for k in range(len(raw)):
        v = raw.valid[k]
        idx = raw.prn[k, v] - 1
        full_tau = np.zeros(24)
        full_tau[idx] = raw.pr[k, v] / C  # ideal clock and no errors: pr = c tau
        pos_tx, vel_tx = const.states_per_satellite(raw.t_gps[k] - full_tau)
        np.testing.assert_allclose(raw.sat_pos[k, v], pos_tx[idx], atol=1e-3)
        np.testing.assert_allclose(raw.sat_vel[k, v], vel_tx[idx], atol=1e-6)


# ---------------------------------------------------------------- least squares, ideal


@pytest.mark.parametrize("make_truth", [static_truth, northbound_truth])
def test_least_squares_recovers_truth(make_truth):
    truth = make_truth(120.0)
    raw = simulate_raw(truth, GnssConfig.ideal(lever_arm=(1.5, -0.4, -1.2)))
    assert np.all(raw.clock_bias == 0.0)
    for k in range(len(raw)):
        fix = solve_fix(*raw.used(k))
        assert fix.status == FixStatus.OK
        assert np.linalg.norm(fix.position - raw.antenna_pos[k]) < 0.01
        assert np.linalg.norm(fix.velocity - raw.antenna_vel[k]) < 1e-3
        assert abs(fix.clock_bias) < 0.01 and abs(fix.clock_drift) < 1e-3
        lat, lon, alt = ecef_to_geodetic(raw.antenna_pos[k])
        assert abs(fix.lat - lat) < 1e-8 and abs(fix.lon - lon) < 1e-8 and abs(fix.alt - alt) < 0.01
        v_ned = ecef_to_ned_matrix(lat, lon) @ raw.antenna_vel[k]
        np.testing.assert_allclose(fix.v_ned, v_ned, atol=1e-3)
        assert 0 < fix.hdop < fix.pdop < fix.gdop and fix.vdop > 0


def test_least_squares_recovers_deterministic_clock():
    clock = ClockModel(initial_bias=3.0e4, initial_drift=-7.0, noise=False)
    truth = northbound_truth(30.0)
    raw = simulate_raw(truth, GnssConfig.ideal(clock=clock))
    np.testing.assert_allclose(raw.clock_bias, 3.0e4 - 7.0 * raw.t)
    for k in range(len(raw)):
        fix = solve_fix(*raw.used(k))
        assert abs(fix.clock_bias - raw.clock_bias[k]) < 0.01
        assert abs(fix.clock_drift - raw.clock_drift[k]) < 1e-3
        assert np.linalg.norm(fix.position - raw.antenna_pos[k]) < 0.01
        assert np.linalg.norm(fix.velocity - raw.antenna_vel[k]) < 1e-3


@pytest.mark.parametrize("make_truth", [static_truth, northbound_truth])
def test_prr_is_derivative_of_pr(make_truth):
    clock = ClockModel(initial_bias=500.0, initial_drift=3.0, noise=False)
    truth = make_truth(60.0)
    raw = simulate_raw(truth, GnssConfig.ideal(clock=clock))
    dt = raw.t[2:] - raw.t[:-2]
    checked = 0
    for c in range(N_CHANNELS):
        same = (
            raw.valid[2:, c]
            & raw.valid[:-2, c]
            & raw.valid[1:-1, c]
            & (raw.prn[2:, c] == raw.prn[:-2, c])
        )
        fd = (raw.pr[2:, c] - raw.pr[:-2, c]) / dt
        assert np.all(np.abs(fd - raw.prr[1:-1, c])[same] < 1e-3)
        checked += same.sum()
    assert checked > 100


# ---------------------------------------------------------------- lever arm


def test_lever_arm_position():
    truth = static_truth(2.0, yaw0=np.radians(90.0))
    r_ant, v_ant = antenna_states(truth, [0, 1, 2], (1.0, 0.0, -2.0))
    r_imu = geodetic_to_ecef(truth.lat[0], truth.lon[0], truth.alt[0])
    ned = ecef_to_ned_matrix(LAT0, LON0) @ (r_ant[0] - r_imu)
    np.testing.assert_allclose(ned, [0.0, 1.0, -2.0], atol=1e-9)  # nose east, antenna above
    np.testing.assert_allclose(v_ant, 0.0, atol=1e-9)


def test_lever_arm_velocity_when_turning():
    rate = 0.2
    truth = static_truth(20.0, dt=0.01, yaw_rate=rate)
    lever = (2.0, 0.0, 0.0)
    idx = np.arange(100, 1900, 100)
    r, v = antenna_states(truth, idx, lever)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 2.0 * rate, rtol=1e-6)
    r_p, _ = antenna_states(truth, idx + 1, lever)
    r_m, _ = antenna_states(truth, idx - 1, lever)
    np.testing.assert_allclose((r_p - r_m) / 0.02, v, atol=1e-4)


# ---------------------------------------------------------------- channels and schedule


def test_channels_are_stable():
    truth = static_truth(4 * 3600.0, dt=30.0)
    raw = simulate_raw(truth, GnssConfig.ideal(interval=30.0))
    np.testing.assert_array_equal(raw.valid.sum(axis=1), np.minimum(raw.n_visible, N_CHANNELS))
    assert np.all(raw.prn[~raw.valid] == 0) and np.all(raw.pr[~raw.valid] == 0.0)
    assert np.all(raw.sat_pos[~raw.valid] == 0.0)
    for k in range(len(raw)):
        prns = raw.prn[k, raw.valid[k]]
        assert len(set(prns)) == prns.size
        assert np.all(raw.elevation[k, raw.valid[k]] >= np.radians(10.0))
    for k in range(1, len(raw)):
        for c in range(N_CHANNELS):
            prn = raw.prn[k - 1, c]
            if raw.valid[k - 1, c] and prn in raw.prn[k, raw.valid[k]]:
                assert raw.prn[k, c] == prn
    assert len(set(raw.prn[raw.valid])) > 12  # satellites rose and set


def test_more_than_twelve_keeps_highest():
    rng = np.random.default_rng(3)
    el = np.radians(rng.uniform(11.0, 89.0, size=(3, 20)))
    el[1, 0] = np.radians(5.0)  # satellite 0 sets at epoch 1
    ch = assign_channels(np.arange(3.0), el, np.radians(10.0))
    for k in range(3):
        tracked = ch[k][ch[k] >= 0]
        above = np.flatnonzero(el[k] >= np.radians(10.0))
        best = above[np.argsort(-el[k, above])][:N_CHANNELS]
        assert set(tracked) == set(best)
    for c in range(N_CHANNELS):
        if ch[0, c] >= 0 and ch[0, c] in ch[1]:
            assert ch[1, c] == ch[0, c]


def test_schedule_keeps_n_max():
    schedule = (
        CoverageWindow(20.0, 40.0, 5),
        CoverageWindow(40.0, 60.0, 3),
        CoverageWindow(60.0, 80.0, 1),
        CoverageWindow(80.0, 100.0, 0),
        CoverageWindow(90.0, 95.0, 2),  # overlapping: the smaller limit wins
    )
    truth = static_truth(120.0)
    raw = simulate_raw(truth, GnssConfig.ideal(schedule=schedule))
    n = raw.valid.sum(axis=1)
    for t0, t1, n_max in [(20, 40, 5), (40, 60, 3), (60, 80, 1), (80, 100, 0)]:
        inside = (raw.t >= t0) & (raw.t < t1)
        assert np.all(n[inside] == n_max)
    outside = (raw.t < 20.0) | (raw.t >= 100.0)
    np.testing.assert_array_equal(n[outside], raw.n_visible[outside])
    # The ones kept are the highest.
    k = int(np.flatnonzero(raw.t == 50.0)[0])
    full = simulate_raw(truth, GnssConfig.ideal())
    best = np.sort(full.elevation[k])[::-1][:3]
    np.testing.assert_allclose(np.sort(raw.elevation[k, raw.valid[k]])[::-1], best)


# ---------------------------------------------------------------- invalid fixes


def test_fewer_than_four_is_clean():
    truth = static_truth(5.0)
    raw = simulate_raw(truth, GnssConfig.ideal())
    sp, sv, pr, prr = raw.used(0)
    for n in range(4):
        fix = solve_fix(sp[:n], sv[:n], pr[:n], prr[:n])
        assert fix.status == FixStatus.TOO_FEW_SATELLITES and not fix.valid
        values = [fix.clock_bias, fix.clock_drift, fix.lat, fix.lon, fix.alt, fix.pdop, fix.hdop]
        assert np.all(np.isfinite(values)) and np.all(np.isfinite(fix.position))
        assert np.all(fix.position == 0.0) and np.all(fix.v_ned == 0.0)


def test_singular_geometry_and_bad_input():
    truth = static_truth(5.0)
    raw = simulate_raw(truth, GnssConfig.ideal())
    sp, sv, pr, prr = raw.used(0)
    same = solve_fix(np.repeat(sp[:1], 5, axis=0), np.repeat(sv[:1], 5, axis=0), pr[:5], prr[:5])
    assert same.status == FixStatus.SINGULAR_GEOMETRY and np.all(np.isfinite(same.position))
    bad = pr.copy()
    bad[0] = np.nan
    fix = solve_fix(sp, sv, bad, prr)
    assert fix.status == FixStatus.BAD_INPUT and np.all(fix.position == 0.0)


def test_pvt_counter_and_hold():
    schedule = (CoverageWindow(10.0, 20.0, 3),)
    truth = northbound_truth(30.0)
    sim = simulate_gnss(truth, GnssConfig.ideal(schedule=schedule), seed=0)
    pvt = sim.pvt
    gap = (pvt.t >= 10.0) & (pvt.t < 20.0)
    assert not pvt.valid[gap].any() and pvt.valid[~gap].all()
    np.testing.assert_array_equal(pvt.fix, np.cumsum(pvt.valid))
    held = np.flatnonzero(gap)
    assert np.all(pvt.lat[held] == pvt.lat[held[0] - 1])
    ok = pvt.valid
    lat, lon, alt = ecef_to_geodetic(sim.raw.antenna_pos)
    np.testing.assert_allclose(pvt.lat[ok], np.degrees(lat[ok]), atol=1e-9)
    np.testing.assert_allclose(pvt.lon[ok], np.degrees(lon[ok]), atol=1e-9)
    np.testing.assert_allclose(pvt.alt[ok], alt[ok], atol=0.01)
    np.testing.assert_allclose(pvt.v_ned[ok], truth.v_ned[sim.raw.index[ok]], atol=1e-3)
    inputs = pvt.fmu_inputs()
    assert set(inputs) == {"gps_fix", "gps_lat", "gps_lon", "gps_alt", "gps_vn", "gps_ve", "gps_vd"}


def test_pvt_before_first_fix_is_zero():
    schedule = (CoverageWindow(0.0, 5.0, 2),)
    pvt = pvt_from_raw(simulate_raw(static_truth(10.0), GnssConfig.ideal(schedule=schedule)))
    assert np.all(pvt.fix[:5] == 0) and np.all(pvt.lat[:5] == 0.0)
    assert np.all(pvt.status[:5] == FixStatus.TOO_FEW_SATELLITES)
    assert pvt.fix[-1] == 6


# ---------------------------------------------------------------- errors and clock


def test_default_errors_consistent_with_dop():
    model = GnssErrorModel()
    h_err, v_err, h_pred, v_pred = [], [], [], []
    for seed, start in enumerate([0.0, 5000.0, 20000.0, 40000.0, 60000.0, 75000.0]):
        truth = static_truth(3600.0, dt=20.0)
        cfg = GnssConfig(interval=20.0, start_gps_seconds=start, errors=model)
        raw = simulate_raw(truth, cfg, seed=seed)
        for k in range(len(raw)):
            fix = solve_fix(*raw.used(k))
            assert fix.valid
            ned = ecef_to_ned_matrix(fix.lat, fix.lon) @ (fix.position - raw.antenna_pos[k])
            sigma = np.sqrt(np.mean(model.pr_sigma(raw.elevation[k, raw.valid[k]]) ** 2))
            h_err.append(ned[0] ** 2 + ned[1] ** 2)
            v_err.append(ned[2] ** 2)
            h_pred.append((fix.hdop * sigma) ** 2)
            v_pred.append((fix.vdop * sigma) ** 2)
    rms_h, rms_v = np.sqrt(np.mean(h_err)), np.sqrt(np.mean(v_err))
    pred_h, pred_v = np.sqrt(np.mean(h_pred)), np.sqrt(np.mean(v_pred))
    assert 0.5 < rms_h / pred_h < 2.0
    assert 0.5 < rms_v / pred_v < 2.0
    assert rms_v > rms_h
    assert 1.0 < rms_h < 10.0


def test_error_switches_and_seeds():
    truth = static_truth(50.0)
    off = simulate_raw(
        truth, GnssConfig(errors=GnssErrorModel().all_off(), clock=ClockModel.ideal())
    )
    assert np.all(off.pr_error == 0.0) and np.all(off.prr_error == 0.0)
    a = simulate_raw(truth, GnssConfig(), seed=7)
    b = simulate_raw(truth, GnssConfig(), seed=7)
    c = simulate_raw(truth, GnssConfig(), seed=8)
    np.testing.assert_array_equal(a.pr, b.pr)
    assert not np.array_equal(a.pr, c.pr)
    # Switching one term off leaves the others' realisations unchanged.
    no_iono = simulate_raw(truth, GnssConfig(errors=GnssErrorModel(iono=False)), seed=7)
    np.testing.assert_array_equal(no_iono.clock_bias, a.clock_bias)
    np.testing.assert_array_equal(no_iono.prr_error, a.prr_error)
    prr_noise = a.prr_error[a.valid]
    assert 0.03 < np.std(prr_noise) < 0.07


def test_error_mapping_functions():
    el = np.radians([90.0, 30.0, 10.0, 5.0])
    f = iono_obliquity(el)
    assert abs(f[0] - 1.0) < 1e-3 and np.all(np.diff(f) > 0) and 2.5 < f[2] < 3.0
    m = tropo_mapping(el)
    assert abs(m[0] - 1.0) < 1e-3 and abs(m[1] - 2.0) < 0.01 and np.all(np.diff(m) > 0)
    assert np.all(np.diff(GnssErrorModel().multipath_sigma(el)) > 0)


def test_clock_model():
    clock = ClockModel()
    assert abs(clock.q_bias - 2e-19 / 2 * C**2) < 1e-12
    assert abs(clock.q_drift - 2 * np.pi**2 * 2e-20 * C**2) < 1e-12
    q = clock_process_noise(clock.q_bias, clock.q_drift, 2.0)
    np.testing.assert_allclose(q, q.T)
    assert np.all(np.linalg.eigvalsh(q) > 0)
    t = np.arange(0.0, 20001.0, 1.0)
    bias, drift = simulate_clock(t, clock, np.random.default_rng(1))
    assert bias[0] == clock.initial_bias and drift[0] == clock.initial_drift
    var_drift = np.var(np.diff(drift))
    assert 0.9 < var_drift / clock.q_drift < 1.1
    pred = bias[:-1] + drift[:-1]
    var_bias = np.var(bias[1:] - pred)
    assert 0.9 < var_bias / (clock.q_bias + clock.q_drift / 3) < 1.1
    ideal_bias, ideal_drift = simulate_clock(t[:10], ClockModel.ideal(), np.random.default_rng(1))
    assert np.all(ideal_bias == 0.0) and np.all(ideal_drift == 0.0)


def test_raw_fmu_inputs_and_epochs():
    truth = static_truth(10.0, dt=0.1)
    raw = simulate_raw(truth, GnssConfig.ideal(interval=1.0))
    np.testing.assert_allclose(raw.t, np.arange(11.0))
    np.testing.assert_array_equal(raw.epoch, np.arange(1, 12))
    inputs = raw.fmu_inputs()
    assert len(inputs) == 1 + 12 * 10
    assert inputs["sv1_valid"].dtype == bool and inputs["sv12_vz"].shape == (11,)
    np.testing.assert_array_equal(inputs["sv3_x"], raw.sat_pos[:, 2, 0])
