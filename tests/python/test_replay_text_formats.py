"""Data sets in the KF-GINS / Awesome-GINS formats: IMU increments as white-space text stamped in
GPS seconds of week, a seven-column position-only GNSS solution, a `truth.nav`-style reference;
their readers, and the synthetic drive written in them replayed through the real FMU (FMPy)
against the same drive in RTKLIB's formats."""

from __future__ import annotations

import re

import numpy as np
import pytest

from harness.logs import LogError, read_imu_csv, read_pos
from harness.logs.imu_csv import ImuColumns
from harness.logs.rtklib_pos import GPS_EPOCH
from harness.logs.solution_text import SolutionColumns, read_solution_text
from harness.logs.synthetic_drive import write_drive
from harness.replay.config import ConfigError, load_config
from harness.replay.run import run_replay
from harness.replay.score import score

#: KF-GINS's IMU text: seconds of week, angle increments (rad), velocity increments (m/s).
IMU_COLUMNS = ["time", "dtx", "dty", "dtz", "dvx", "dvy", "dvz"]
#: Awesome-GINS's GNSS solution: seconds of week, lat, lon (deg), height, sigmas (m).
GNSS_COLUMNS = ["time", "lat", "lon", "height", "sd_n", "sd_e", "sd_u"]
#: truth.nav: week, seconds of week, position, NED velocity, attitude (deg).
TRUTH_COLUMNS = ["_", "time", "lat", "lon", "height", "vn", "ve", "vd", "_", "_", "_"]


def test_increments_become_the_mean_rates_of_their_intervals(tmp_path):
    # 0.01 rad and 0.2 m/s over 0.005 s are 2 rad/s and 40 m/s^2; the first line has no interval.
    (tmp_path / "imu.txt").write_text(
        "100.000 9 9 9 9 9 9\n100.005 0.01 0 -0.02 0.2 0 -0.05\n100.015 0 0.01 0 0 0.1 0\n"
    )
    cols = ImuColumns(
        names=tuple(IMU_COLUMNS), accel_unit="m/s", gyro_unit="rad", delimiter="whitespace"
    )
    log = read_imu_csv(tmp_path / "imu.txt", cols)
    np.testing.assert_allclose(log.time, [100.005, 100.015])
    np.testing.assert_allclose(log.gyro, [[2.0, 0.0, -4.0], [0.0, 1.0, 0.0]], rtol=1e-9)
    np.testing.assert_allclose(log.accel, [[40.0, 0.0, -10.0], [0.0, 10.0, 0.0]], rtol=1e-9)
    assert list(log.line) == [2, 3]
    assert "first increment" in " ".join(log.skipped.describe())
    deg = ImuColumns(
        names=tuple(IMU_COLUMNS), accel_unit="m/s", gyro_unit="deg", delimiter="whitespace"
    )
    assert read_imu_csv(tmp_path / "imu.txt", deg).gyro[0, 0] == pytest.approx(np.radians(2.0))


def test_a_binary_log_of_doubles_reads_as_its_text(tmp_path):
    rows = np.array([[100.0, 9, 9, 9, 9, 9, 9], [100.005, 0.01, 0, -0.02, 0.2, 0, -0.05]])
    rows = np.vstack([rows, [100.015, 0, 0.01, 0, 0, 0.1, 0]])
    np.savetxt(tmp_path / "imu.txt", rows, fmt="%.17g")
    rows.astype("<f8").tofile(tmp_path / "imu.bin")
    text = ImuColumns(
        names=tuple(IMU_COLUMNS), accel_unit="m/s", gyro_unit="rad", delimiter="whitespace"
    )
    binary = ImuColumns(
        names=tuple(IMU_COLUMNS), accel_unit="m/s", gyro_unit="rad", delimiter="f64"
    )
    a, b = read_imu_csv(tmp_path / "imu.txt", text), read_imu_csv(tmp_path / "imu.bin", binary)
    for name in ("time", "gyro", "accel", "line"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), name)
    assert list(b.end_offset) == [112, 168]
    (tmp_path / "cut.bin").write_bytes((tmp_path / "imu.bin").read_bytes()[:-8])
    with pytest.raises(LogError, match="not whole records of 7 doubles"):
        read_imu_csv(tmp_path / "cut.bin", binary)


def test_imu_columns_must_be_rates_or_increments_in_their_units():
    for names, units, what in (
        (["time", "dtx", "dty", "dtz", "dvx", "dvy", "az"], ("m/s", "rad"), "lack"),
        (["time", "dtx", "dty", "dtz", "dvx", "dvy", "dvz", "gx"], ("m/s", "rad"), "mix"),
        (IMU_COLUMNS, ("m/s^2", "rad"), "accel_unit"),
        (IMU_COLUMNS, ("m/s", "rad/s"), "gyro_unit"),
    ):
        cols = ImuColumns(names=tuple(names), accel_unit=units[0], gyro_unit=units[1])
        with pytest.raises(ValueError, match=what):
            cols.check("imu")


def test_a_solution_in_columns_reads_its_time_position_sigmas_and_velocity(tmp_path):
    (tmp_path / "truth.nav").write_text(
        "2300 345600.0 30.5 114.2 20.0 1.0 2.0 3.0 0 0 90\n"
        "2300 345600.0 30.5 114.2 20.0 1.0 2.0 3.0 0 0 90\n"
        "2300 345601.0 30.6 114.3 21.0 -1.0 0.5 -2.0 0 0 91\n"
    )
    names = ("week", *TRUTH_COLUMNS[1:])
    ref = read_solution_text(tmp_path / "truth.nav", SolutionColumns(names=names))
    np.testing.assert_allclose(ref.time, GPS_EPOCH + 2300 * 604800 + np.array([345600.0, 345601.0]))
    np.testing.assert_allclose(ref.vel, [[1.0, 2.0, -3.0], [-1.0, 0.5, 2.0]])  # north, east, up
    assert list(ref.q) == [1, 1] and np.isnan(ref.sd).all()
    assert "repeated epoch" in " ".join(ref.skipped.describe())
    # Without a week column the time is as written; without velocity columns it is NaN.
    (tmp_path / "gnss.pos").write_text(
        "# sow lat lon h sn se su\n345600.5,30.5,114.2,20,0.1,0.2,0.3\n"
    )
    g = read_solution_text(
        tmp_path / "gnss.pos", SolutionColumns(names=tuple(GNSS_COLUMNS), delimiter=",")
    )
    assert g.time[0] == 345600.5 and np.isnan(g.vel).all()
    np.testing.assert_allclose(g.sd, [[0.1, 0.2, 0.3]])


def test_solution_columns_and_lines_that_cannot_be_read_are_refused(tmp_path):
    for names, what in (
        (["time", "lat", "lon"], "lack"),
        (["time", "lat", "lon", "height", "vn", "ve"], "velocity"),
        (["time", "lat", "lon", "height", "vn", "ve", "vd", "vu"], "velocity"),
        (["time", "lat", "lon", "height", "sd_n", "sd_e"], "all together"),
        (["time", "lat", "lon", "height", "speed"], "unknown"),
        (["time", "lat", "lat", "lon", "height"], "more than once"),
    ):
        with pytest.raises(ValueError, match=what):
            SolutionColumns(names=tuple(names)).check("gnss")
    cols = SolutionColumns(names=("time", "lat", "lon", "height"))
    (tmp_path / "a.pos").write_text("1 30 114 20\n2 30 114\n")
    with pytest.raises(LogError, match=r"a.pos:2: cannot read"):
        read_solution_text(tmp_path / "a.pos", cols)
    (tmp_path / "b.pos").write_text("2 30 114 20\n1 30 114 20\n")
    with pytest.raises(LogError, match="goes back"):
        read_solution_text(tmp_path / "b.pos", cols)


def as_kf_gins(folder):
    """The synthetic drive of `folder` rewritten in the KF-GINS / Awesome-GINS formats, with a
    replay.toml for them; the drive's own files stay."""
    imu = np.loadtxt(folder / "imu.csv", delimiter=",")
    week = int((imu[0, 6] - GPS_EPOCH) // 604800)
    sow = imu[:, 6] - GPS_EPOCH - week * 604800
    dt = np.diff(sow, prepend=sow[0] - 0.01)[:, None]
    inc = np.column_stack([sow, imu[:, 3:6] * dt, imu[:, 0:3] * dt])
    np.savetxt(folder / "ADIS.txt", inc, fmt=["%.4f"] + ["%.12e"] * 6)
    g = read_pos(folder / "gnss.pos")
    g_sow = g.time - GPS_EPOCH - week * 604800
    gnss = np.column_stack([g_sow, g.lat, g.lon, g.height, g.sd])
    np.savetxt(folder / "GNSS_RTK.pos", gnss, fmt=["%.3f", "%.9f", "%.9f"] + ["%.4f"] * 4)
    truth = np.column_stack(
        [np.full(len(g_sow), week), g_sow, g.lat, g.lon, g.height, g.vel * [1, 1, -1]]
    )
    truth = np.column_stack([truth, np.zeros((len(g_sow), 3))])
    np.savetxt(folder / "truth.nav", truth, fmt=["%d", "%.3f", "%.9f", "%.9f"] + ["%.4f"] * 7)
    toml = (folder / "replay.toml").read_text()
    toml = re.sub(
        r"(?s)\[imu\].*?\n\n",
        '[imu]\nfile = "ADIS.txt"\ncolumns = '
        + str(IMU_COLUMNS).replace("'", '"')
        + '\naccel_unit = "m/s"\ngyro_unit = "rad"\ndelimiter = "whitespace"\n\n',
        toml,
        count=1,
    )
    toml = re.sub(
        r'(?m)^\[gnss\]\nfile = "gnss.pos"',
        '[gnss]\nfile = "GNSS_RTK.pos"\nformat = "columns"\ncolumns = '
        + str(GNSS_COLUMNS).replace("'", '"'),
        toml,
    )
    toml = re.sub(
        r'(?m)^\[reference\]\nfile = "gnss.pos"',
        '[reference]\nfile = "truth.nav"\nformat = "columns"\ncolumns = '
        + str(TRUTH_COLUMNS).replace("'", '"'),
        toml,
    )
    assert "ADIS.txt" in toml and "GNSS_RTK.pos" in toml and "truth.nav" in toml, toml
    (folder / "kf_gins").mkdir()
    for name in ("ADIS.txt", "GNSS_RTK.pos", "truth.nav"):
        (folder / name).rename(folder / "kf_gins" / name)
    (folder / "kf_gins" / "replay.toml").write_text(toml)
    return folder / "kf_gins"


def position_only(folder):
    """The drive of `folder` in RTKLIB's formats, its fed solution without velocities."""
    rows = (folder / "gnss.pos").read_text().splitlines()
    short = [" ".join(r.split()[:15]) for r in rows[1:]]
    (folder / "gnss_position_only.pos").write_text("% GPST lat lon h Q ns sd\n" + "\n".join(short))
    toml = (folder / "replay.toml").read_text()
    toml = toml.replace('[gnss]\nfile = "gnss.pos"', '[gnss]\nfile = "gnss_position_only.pos"')
    (folder / "position_only").mkdir()
    for name in ("imu.csv", "gnss.pos", "gnss_position_only.pos"):
        (folder / "position_only" / name).symlink_to(folder / name)
    (folder / "position_only" / "replay.toml").write_text(toml)
    return folder / "position_only"


@pytest.fixture(scope="module")
def drives(tmp_path_factory, fmu_path):
    folder = write_drive(tmp_path_factory.mktemp("drive"))
    out = {}
    for name, where in (("kf-gins", as_kf_gins(folder)), ("rtklib", position_only(folder))):
        r = run_replay(load_config(where), fmu_path)
        out[name] = (r, {k: v for k, (v, _) in score(r).figures.items()}, score(r).ends[:, 1])
    return out


def test_the_kf_gins_drive_replays_as_the_same_drive_in_rtklib_formats(drives):
    """Same samples and fixes, other formats and time scale (seconds of week): the same
    navigation to the rounding of the written increments."""
    r, kf, kf_ends = drives["kf-gins"]
    _, rt, rt_ends = drives["rtklib"]
    print({k: (round(kf[k], 4), round(rt[k], 4)) for k in kf})
    assert r.sources.imu.time[0] < 604800, "stamped in seconds of the week"
    assert not r.timeline.inputs.boolean["gps_vel_valid"][r.timeline.fix_step].any()
    assert kf["aligned_at"] == pytest.approx(rt["aligned_at"], abs=0.02)
    np.testing.assert_allclose(kf_ends, rt_ends, rtol=0.02, atol=0.05)
    assert kf["outside_h_rms"] == pytest.approx(rt["outside_h_rms"], rel=0.05)
    assert kf["inside_3sigma"] >= 0.98 and kf["outside_h_rms"] < 0.05


def test_a_format_key_without_columns_or_an_unknown_format_is_refused(tmp_path):
    folder = write_drive(tmp_path)
    toml = (folder / "replay.toml").read_text()
    for extra, what in (
        ('format = "nmea"\n', "format 'nmea'"),
        ('delimiter = ","\n', "need format"),
    ):
        (folder / "replay.toml").write_text(toml.replace("[gnss]\n", "[gnss]\n" + extra))
        with pytest.raises(ConfigError, match=what):
            load_config(folder)
