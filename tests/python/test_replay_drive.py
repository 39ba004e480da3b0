"""A land vehicle whose IMU is mounted off its nominal axes: the land-vehicle constraint with the
nominal mounting (`nhc=1`) against the vehicle frame the FMU learns (`nhc=2`), on the synthetic
drive of `harness.logs.synthetic_drive` through the real FMU (FMPy)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from harness.logs.synthetic_drive import trajectory, write_drive
from harness.replay.config import load_config
from harness.replay.mounting import learn_mounting, with_vehicle_frame
from harness.replay.run import run_replay
from harness.replay.score import score

#: The IMU as installed (a car's IMU turned over and around, plus a few degrees of boresight:
#: the publisher of rtklibexplorer/GNSS_IMU's drive_0708 states 180/0/180 plus -0.29/-6.60/5.35).
INSTALLED = (179.71, -6.6, 185.35)
#: What the FMU is told: the nominal turns only.
NOMINAL = (180.0, 0.0, 180.0)


def _mount(rpy) -> Rotation:
    return Rotation.from_euler("ZYX", [rpy[2], rpy[1], rpy[0]], degrees=True)


def boresight_deg() -> tuple[float, float]:
    """Pitch and yaw of the car's x axis in the body frame the nominal mounting gives."""
    u = (_mount(NOMINAL) * _mount(INSTALLED).inv()).apply([1.0, 0.0, 0.0])
    return float(np.degrees(np.arctan2(-u[2], np.hypot(u[0], u[1])))), float(
        np.degrees(np.arctan2(u[1], u[0]))
    )


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    return write_drive(tmp_path_factory.mktemp("drive"), INSTALLED)


def replay(folder, fmu_path, told, nhc: int):
    text = (folder / "replay.toml").read_text()
    for name, value in zip(("roll", "pitch", "yaw"), told, strict=True):
        text = re.sub(rf"(?m)^imu_mount_{name} = .*$", f"imu_mount_{name} = {value}", text)
    (folder / "replay.toml").write_text(text + f"nhc = {nhc}\n")
    try:
        r = run_replay(load_config(folder), fmu_path)
    finally:
        (folder / "replay.toml").write_text(
            re.sub(r"(?m)^nhc = .*\n", "", (folder / "replay.toml").read_text())
        )
    return r, {k: v for k, (v, _) in score(r).figures.items()}, score(r).ends[:, 1]


def test_the_drive_is_a_car_on_its_track():
    # No sideslip, no vertical velocity: the constraint's premise, exactly.
    t, lat, lon, h, vel, yaw, yaw_rate, a = trajectory(dt=1e-2)
    speed = np.hypot(vel[:, 0], vel[:, 1])
    moving = speed > 1.0
    course = np.arctan2(vel[moving, 1], vel[moving, 0])
    assert np.max(np.abs(np.angle(np.exp(1j * (course - yaw[moving]))))) < 1e-9
    assert np.all(vel[:, 2] == 0.0) and speed.max() > 15.0
    assert speed[0] == 0.0 and speed[-1] < 0.01, "starts and ends at rest"
    assert np.degrees(np.abs(yaw_rate)).max() > 15.0, "it turns"


def test_with_the_nominal_mounting_the_constraint_is_false_and_wrecks_the_solution(drive, fmu_path):
    _, f, ends = replay(drive, fmu_path, NOMINAL, nhc=1)
    # 6.6 deg of pitch boresight: the constraint denies a vertical body velocity of 1 m/s at
    # 10 m/s, and the filter tilts its attitude to obey.
    assert f["outage_end_h_max"] > 10.0, f
    _, f0, ends0 = replay(drive, fmu_path, NOMINAL, nhc=0)
    assert f0["outage_end_h_max"] < 6.0 and f0["inside_3sigma"] == 1.0, f0


def test_the_learned_vehicle_frame_is_the_boresight_and_the_constraint_then_helps(drive, fmu_path):
    r, f, ends = replay(drive, fmu_path, NOMINAL, nhc=2)
    learned = [n for n in r.notes if "vehicle frame learned" in n]
    assert len(learned) == 1, r.notes
    m = re.search(r"pitch (-?[\d.]+) yaw (-?[\d.]+) deg", learned[0])
    pitch, yaw = float(m.group(1)), float(m.group(2))
    p_true, y_true = boresight_deg()
    assert abs(pitch - p_true) < 0.5 and abs(yaw - y_true) < 0.75, (pitch, yaw, p_true, y_true)
    t_learned = float(re.search(r"t=([\d.]+)", learned[0]).group(1)) + r.timeline.origin
    # Outages that end after the frame was learned: the constraint holds the car on its track.
    _, f0, ends0 = replay(drive, fmu_path, NOMINAL, nhc=0)
    after = score(r).ends[:, 0] > t_learned + 15.0
    assert after.sum() >= 2, score(r).ends
    assert np.all(ends[after] < 1.5) and np.all(ends[after] < ends0[after]), (ends, ends0)
    assert f["inside_3sigma"] == 1.0 and f["outside_h_max"] < 0.5, f
    # Told as the mounting of the next drive, the learned frame makes `nhc=1` hold from the start.
    again = with_vehicle_frame(NOMINAL, pitch, yaw)
    _, f1, ends1 = replay(drive, fmu_path, again, nhc=1)
    assert np.all(ends1 < 1.0) and f1["inside_3sigma"] == 1.0, (again, ends1, f1)


def test_a_learned_frame_composes_into_the_installed_mounting():
    again = with_vehicle_frame(NOMINAL, *boresight_deg())
    # The car's x axis in sensor axes is the installed one; the roll about it stays as told.
    x_installed = _mount(INSTALLED).inv().apply([1.0, 0.0, 0.0])
    x_again = _mount(again).inv().apply([1.0, 0.0, 0.0])
    np.testing.assert_allclose(x_again, x_installed, atol=1e-12)
    assert with_vehicle_frame((10.0, 20.0, 30.0), 0.0, 0.0) == pytest.approx((10.0, 20.0, 30.0))


def test_learn_mounting_gives_the_installed_x_axis(drive, fmu_path):
    out = learn_mounting(load_config(drive), fmu_path)
    assert out["vehicle_frame"]["reports"] >= 2, out  # learned at 200 m, refined at 400 m
    assert out["vehicle_frame"]["learned_over_m"] >= 400.0, out
    learned = [out["learned"][f"imu_mount_{n}"] for n in ("roll", "pitch", "yaw")]
    x_installed = _mount(INSTALLED).inv().apply([1.0, 0.0, 0.0])
    x_learned = _mount(learned).inv().apply([1.0, 0.0, 0.0])
    off = np.degrees(np.arccos(np.clip(x_installed @ x_learned, -1.0, 1.0)))
    assert off < 0.5, (learned, off)


def test_learn_mounting_says_why_when_nothing_is_learned(fmu_path):
    # The walk never reaches 3 m/s: no frame, a clear error.
    from pathlib import Path

    walk = Path(__file__).resolve().parents[2] / "data" / "walk_0827"
    with pytest.raises(ValueError, match="no vehicle frame learned.*200 m"):
        learn_mounting(load_config(walk), fmu_path)
