"""Loosely coupled, uncoupled and tightly coupled integration on the JSBSim route: what the
paper's section V must show (issues "Loosely coupled and uncoupled integration, ZUPT" and
"Tightly coupled integration and degraded satellite coverage")."""

from __future__ import annotations

import numpy as np
import pytest

from harness.gnss import GnssConfig, simulate_gnss
from harness.montecarlo.mistune import SIGMAS, mistuned
from harness.study import loose, tight
from harness.study.aided import GNSS_SEED, AidedCase, corrupted_imu, filter_params, run_case
from harness.study.gnss_fixes import fix_errors, fmu_fixes
from harness.truth import load_or_fly

#: After the first turn (the route turns at 180-225 s), when heading has become observable.
AFTER_FIRST_TURN = 230.0
AXES = ("n", "e", "d", "vn", "ve", "vd", "roll", "pitch", "yaw")


@pytest.fixture(scope="module")
def route():
    """The paper's route (cached JSBSim truth)."""
    return load_or_fly()


#: Lower bounds of a single run's time-mean NEES per 3-dof block (3 expected): a third of it
#: for velocity and attitude (sigmas 1.7 times too large), a tenth for position, whose error
#: in one run is one draw of the slow ionosphere (eight matched Monte Carlo runs of the short
#: route range 0.6-5.8). Together with the 98 % inside 3 sigma (upper side) the check is
#: two-sided: a filter that inflates its sigmas fails it (see the IMU-x3 test below).
NEES_FLOOR = {"pos": 0.3, "vel": 1.0, "att": 1.0}


def _containment(r) -> np.ndarray:
    e = r.errors
    err = np.column_stack([e.pos_ned, e.vel_ned, e.att])
    sd = np.column_stack([r.run[f"nav_sd_{a}"] for a in AXES])
    return np.mean(np.abs(err) <= 3 * sd, axis=0)


def _nees_means(r) -> dict[str, float]:
    e = r.errors
    err = np.column_stack([e.pos_ned, e.vel_ned, e.att])
    sd = np.column_stack([r.run[f"nav_sd_{a}"] for a in AXES])
    return {
        k: float(v)
        for k, v in zip(NEES_FLOOR, np.mean((err / sd) ** 2, 0).reshape(3, 3).sum(1), strict=True)
    }


def _consistency_failures(r) -> list[str]:
    """Why a run is not consistent with its covariance: fewer than 98 % of the samples of an
    axis inside 3 sigma (overconfident), or a block's NEES under its floor (underconfident)."""
    inside = _containment(r)
    out = [
        f"{a}: {100 * x:.1f} % inside 3 sigma"
        for a, x in zip(AXES, inside, strict=True)
        if x < 0.98
    ]
    out += [
        f"{b} NEES {v:.2f} < {NEES_FLOOR[b]}"
        for b, v in _nees_means(r).items()
        if v < NEES_FLOOR[b]
    ]
    return out


@pytest.fixture(scope="module")
def lc_high(fmu_path, route):
    """Loosely coupled, High errors, default GNSS budget."""
    return run_case(fmu_path, route, AidedCase("high", "LC"))


def test_lc_beats_gnss_only_and_meets_the_accuracy_targets(lc_high, route):
    r = lc_high
    raw = simulate_gnss(route, GnssConfig(), seed=GNSS_SEED).raw
    gnss = fix_errors(fmu_fixes(r.run, raw), raw)  # the FMU's own GNSS-only fixes, same run
    assert r.figures["rmse_horizontal"][0] < np.sqrt(np.mean(gnss.horizontal**2))
    late = r.errors.select(r.errors.t > AFTER_FIRST_TURN)
    assert np.sqrt(np.mean(late.vel_ned[:, 0] ** 2)) <= 0.05
    assert np.sqrt(np.mean(late.vel_ned[:, 1] ** 2)) <= 0.05
    assert np.sqrt(np.mean(late.att[:, 0] ** 2)) <= 0.05
    assert np.sqrt(np.mean(late.att[:, 1] ** 2)) <= 0.05
    assert np.sqrt(np.mean(late.att[:, 2] ** 2)) <= 0.3


def test_lc_estimates_the_observable_sensor_biases(lc_high, route):
    # Observable on this route: all accelerometer axes (vertical through gravity, horizontal
    # through the heading changes) and the gyro x/y axes (through tilt -> velocity). The gyro
    # z bias (0.15 deg/h) is seen only through heading in the turns: not required.
    _, _, gyro_bias, accel_bias = corrupted_imu(route, "high")
    r = lc_high.run
    for i, axis in enumerate("xyz"):
        est = r[f"nav_accel_bias_{axis}"][-1]
        assert abs(est - accel_bias[-1, i]) <= 0.3 * abs(accel_bias[-1, i]), axis
    for i, axis in enumerate("xy"):
        est = r[f"nav_gyro_bias_{axis}"][-1]
        assert abs(est - gyro_bias[-1, i]) <= 0.3 * abs(gyro_bias[-1, i]), axis


def test_lc_is_consistent_with_its_covariance(lc_high):
    assert _consistency_failures(lc_high) == []


def test_the_consistency_check_fails_a_filter_told_the_imu_x3(fmu_path, route):
    told = mistuned(filter_params(route, "high", GnssConfig()), 3.0, ("imu",))
    extra = {name: told[name] for name in SIGMAS["imu"]}
    r = run_case(fmu_path, route, AidedCase("high", "LC"), extra=extra)
    assert np.all(_containment(r) >= 0.98), "the one-sided check cannot tell"
    assert any(f.startswith("att NEES") for f in _consistency_failures(r)), _nees_means(r)


def test_open_loop_degrades_where_closed_loop_does_not(fmu_path, route):
    uc, lc = loose.open_vs_closed(fmu_path, route)
    assert uc.figures["max_horizontal"][0] > 5 * lc.figures["max_horizontal"][0]
    assert lc.figures["rmse_horizontal"][0] < 10.0


def test_outage_coasts_and_recovers(fmu_path, route, lc_high):
    r = loose.outage_run(fmu_path, route)
    t = r.errors.t
    inside = (t >= loose.OUTAGE[0] + 3) & (t < loose.OUTAGE[1])
    assert np.all(r.run["nav_status"][inside] == 2), "coasting during the outage"
    assert np.all(r.run["nav_sd_n"][inside][1:] >= r.run["nav_sd_n"][inside][:-1] - 1e-9), (
        "covariance grows"
    )
    after = (t >= loose.OUTAGE[1] + 30) & (t < loose.OUTAGE[1] + 90)
    before = (t >= loose.OUTAGE[0] - 60) & (t < loose.OUTAGE[0])
    rms = lambda m: np.sqrt(np.mean(r.errors.horizontal[m] ** 2))  # noqa: E731
    assert rms(after) < 1.5 * rms(before) + 1.0
    assert np.all(r.run["nav_status"][after] == 1)


def test_a_50_m_jump_is_rejected_by_the_gate(fmu_path, route):
    on, off, t_jump = loose.jump_runs(fmu_path, route)
    assert on.run["meas_rejected"][-1] >= 1 and off.run["meas_rejected"][-1] == 0
    near = (on.errors.t >= t_jump) & (on.errors.t < t_jump + 20)
    assert np.max(on.errors.horizontal[near]) < np.max(off.errors.horizontal[near]) - 1.0


def test_zupt_bounds_the_velocity_error_at_rest(fmu_path):
    _, z_on, z_off = loose.zupt_runs(fmu_path, seconds=120.0)
    assert np.max(np.abs(z_on.errors.vel_ned)) < 0.02
    assert np.max(np.abs(z_off.errors.vel_ned)) > 0.1, "without ZUPT the tactical INS drifts"
    assert z_on.run["meas_rejected"][-1] == 0


def test_tc_is_no_worse_than_lc_with_full_visibility(fmu_path, route):
    # One flight is one draw of 30-minute correlated ionosphere errors: compare over seeds.
    cfg = GnssConfig()
    rms = {"LC": [], "TC": []}
    for seed in range(4):
        sim = simulate_gnss(route, cfg, seed=100 + seed)
        for mode in rms:
            r = run_case(fmu_path, route, AidedCase("high", mode, cfg), gnss_sim=sim)
            rms[mode].append(r.figures["rmse_horizontal"][0])
            assert _consistency_failures(r) == [], (mode, seed)
    assert np.sqrt(np.mean(np.square(rms["TC"]))) <= np.sqrt(np.mean(np.square(rms["LC"])))


@pytest.fixture(scope="module")
def degraded(fmu_path, route):
    """INS, LC and TC through the degraded-coverage schedule."""
    return tight.degraded_runs(fmu_path, route)


def test_degraded_coverage_tc_keeps_navigating(degraded):
    ins, lc, tc = degraded["INS"], degraded["LC"], degraded["TC"]
    assert tc.figures["rmse_horizontal"][0] <= 0.1 * ins.figures["rmse_horizontal"][0]
    # Once fewer than four satellites remain LC coasts; TC keeps fusing and is better over the
    # 1- and 0-satellite windows together.
    assert tight.window_rms(tc, 370.0, 1e9) < tight.window_rms(lc, 370.0, 1e9)
    assert np.all(tc.run["sats_used"][(tc.errors.t > 260) & (tc.errors.t < 370)][1:] <= 3)
    for r in (lc, tc):
        assert all(np.all(np.isfinite(v)) for v in r.run.outputs.values())
        assert _consistency_failures(r) == []


def test_with_unbiased_pseudoranges_tc_with_three_satellites_beats_coasting(fmu_path, route):
    white = tight.degraded_runs(fmu_path, route, white_only=True)
    assert (
        tight.window_rms(white["TC"], 250.0, 370.0)
        <= tight.window_rms(white["LC"], 250.0, 370.0) / 3
    )
