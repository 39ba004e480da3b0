"""The real .fmu archive through the real FMPy importer, flown by the real JSBSim."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from harness.cosim import imu_only, run_fmu
from harness.cosim.driver import FmuError
from harness.scenario import exact_init_params, run_and_score


def test_fmpy_validate_finds_no_problem(fmu_path):
    assert validate_fmu(str(fmu_path)) == []


def test_error_free_free_inertial_follows_jsbsim_truth(fmu_path, short_flight):
    tr = short_flight
    params = {"mode": 0, "gravity_model": 1, **exact_init_params(tr)}
    r = run_and_score(fmu_path, tr, "short", params)
    assert r.run.warnings == 0
    assert np.max(r.errors.horizontal) < 1.0
    assert np.max(np.abs(r.errors.pos_ned[:, 2])) < 3.0
    # The mechanization keeps this short flight within 3.5 mm; without the coning and sculling
    # terms it is 22 mm off, and a broken Earth-rate term shows up as metres.
    assert np.max(r.errors.horizontal) < 0.01


def test_rate_inputs_give_the_same_navigation_as_increments(fmu_path, short_flight):
    tr = short_flight
    params = {"mode": 0, "gravity_model": 1, **exact_init_params(tr)}
    inc = run_fmu(fmu_path, params, imu_only(tr.dtheta, tr.dvel, tr.dt_imu))
    rate = run_fmu(
        fmu_path, {**params, "imu_input": 1}, imu_only(tr.dtheta, tr.dvel, tr.dt_imu, rates=True)
    )
    for name in ("nav_lat", "nav_lon", "nav_alt", "nav_yaw"):
        np.testing.assert_allclose(rate[name], inc[name], rtol=0, atol=1e-9)


def test_wrong_gravity_model_is_visible(fmu_path, short_flight):
    # Normal gravity differs from JSBSim's J2 field by ~1e-5 g here: the error-free run
    # with the mismatched model drifts measurably more, so the gravity_model switch is real.
    tr = short_flight
    base = {"mode": 0, **exact_init_params(tr)}
    j2 = run_and_score(fmu_path, tr, "j2", {**base, "gravity_model": 1})
    normal = run_and_score(fmu_path, tr, "normal", {**base, "gravity_model": 0})
    assert np.max(np.abs(normal.errors.pos_ned[:, 2])) > 3 * np.max(np.abs(j2.errors.pos_ned[:, 2]))


def test_a_mode_out_of_range_is_refused_with_its_name_and_range(fmu_path, short_flight):
    tr = short_flight
    inputs = imu_only(tr.dtheta[:10], tr.dvel[:10], tr.dt_imu)
    with pytest.raises(FmuError, match=r"mode.*\[0, 3\]"):
        run_fmu(fmu_path, {"mode": 7, **exact_init_params(tr)}, inputs)


def test_same_inputs_same_outputs_bit_for_bit(fmu_path, short_flight):
    tr = short_flight
    params = {"mode": 0, **exact_init_params(tr)}
    inputs = imu_only(tr.dtheta[:2000], tr.dvel[:2000], tr.dt_imu)
    a = run_fmu(fmu_path, params, inputs)
    b = run_fmu(fmu_path, params, inputs)
    for k in a.outputs:
        assert np.array_equal(a[k], b[k]), k
