"""In-motion alignment (align=2) through the FMU on the short JSBSim flight, loosely coupled
from the raw channels, initial attitude nonsense: the heading comes from the GNSS track at the
first epoch and stays inside the reported 3 sigma while the filter refines it."""

from __future__ import annotations

import numpy as np

from harness.study.aided import AidedCase, run_case


def test_heading_from_the_track_is_inside_its_sigma_and_refined(fmu_path, short_flight):
    extra = {"align": 2, "init_yaw": 170.0, "init_roll": 20.0, "init_pitch": -10.0}
    r = run_case(fmu_path, short_flight, AidedCase("medium", "LC", grade="tactical"), extra=extra)
    o = r.run.outputs
    k = int(np.argmax(o["nav_status"] != 0))
    assert np.all(o["nav_status"][:k] == 0)
    err, sd = r.errors.att[:, 2], o["nav_sd_yaw"]
    for j in (k, k + 3000, k + 6000):
        print(f"t {r.run.t[j]:.1f} s: yaw error {err[j]:.3f} deg, sigma {sd[j]:.3f} deg")
        assert abs(err[j]) < 3 * sd[j]
    assert sd[k + 6000] < 0.2 * sd[k], "refined by the filter"
    assert r.figures["rmse_horizontal"][0] < 10.0
