"""The IMU-latency option of the sensor model and the FMU's `imu_time_offset`: with the IMU's
stamps 0.3 s late, the loose and tight horizontal figures return to the no-latency ones when
the offset is set, and are far off when it is not (the sign of the offset is the contract's)."""

from __future__ import annotations

import pytest

from harness.study.aided import AidedCase, run_case


@pytest.mark.parametrize("mode", ["LC", "TC"])
def test_a_set_offset_undoes_an_imu_latency(fmu_path, short_flight, mode):
    def rmse(**kw):
        r = run_case(fmu_path, short_flight, AidedCase("medium", mode, **kw))
        return r.figures["rmse_horizontal"][0]

    none = rmse()
    matched = rmse(imu_latency=0.3)
    ignored = rmse(imu_latency=0.3, offset_known=False)
    print(
        f"{mode}: no latency {none:.3f} m, 0.3 s late with the offset {matched:.3f} m, "
        f"ignored {ignored:.3f} m"
    )
    assert abs(matched - none) <= 0.05 * none
    assert ignored > 2.0 * none


def test_the_latency_must_be_a_whole_number_of_imu_steps(short_flight):
    from harness.scenario import aided_inputs

    with pytest.raises(ValueError, match="multiple of the IMU interval"):
        aided_inputs(short_flight, short_flight.dtheta, short_flight.dvel, None, imu_latency=0.005)


def test_the_offset_is_found_from_the_data_and_undoes_the_latency(fmu_path, short_flight):
    """An IMU 0.3 s late, its offset estimated offline from the specific-force magnitude the
    IMU measured against the one the receiver's velocities imply: the estimate within 0.05 s,
    and the loose and tight figures with it within 10 % of the no-latency ones."""
    from harness.gnss import simulate_gnss
    from harness.study.aided import GNSS_SEED, corrupted_imu, estimated_imu_offset, run_case

    case = AidedCase("medium", "LC", imu_latency=0.3, offset_estimated=True)
    _, dvel, _, _ = corrupted_imu(short_flight, case.level, case.grade)
    sim = simulate_gnss(short_flight, case.gnss, seed=GNSS_SEED)
    for latency in (0.3, 0.0, -0.2):
        est = estimated_imu_offset(short_flight, dvel, sim, latency)
        print(f"latency {latency:+.2f} s: estimated {est:+.3f} s")
        assert abs(est - latency) < 0.05
    for mode in ("LC", "TC"):
        none = run_case(fmu_path, short_flight, AidedCase("medium", mode))
        est = run_case(
            fmu_path,
            short_flight,
            AidedCase("medium", mode, imu_latency=0.3, offset_estimated=True),
        )
        a, b = none.figures["rmse_horizontal"][0], est.figures["rmse_horizontal"][0]
        print(f"{mode}: no latency {a:.3f} m, 0.3 s late with the estimated offset {b:.3f} m")
        assert abs(b - a) <= 0.10 * a


def test_the_estimator_refuses_data_without_a_manoeuvre():
    import numpy as np

    from harness.time_offset import imu_offset

    t = np.arange(1001) * 0.01
    dvel = np.tile([0.0, 0.0, -9.8 * 0.01], (1000, 1))
    fix_t = np.arange(0.0, 10.0, 1.0)
    with pytest.raises(ValueError, match="manoeuvre|10 fixes"):
        imu_offset(t, dvel, np.arange(0.0, 10.5, 0.5), np.tile([10.0, 0.0, 0.0], (21, 1)))
    with pytest.raises(ValueError, match="10 fixes"):
        imu_offset(t, dvel, fix_t[:5], np.zeros((5, 3)))
