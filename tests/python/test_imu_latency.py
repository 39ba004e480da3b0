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
