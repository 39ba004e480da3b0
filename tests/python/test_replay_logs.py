"""Readers of real logs: what they read right, and every kind of bad input they must refuse or
count (never a silent wrong answer)."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from harness.logs import ImuColumns, LogError, read_imu_csv, read_pos, read_timetags
from harness.logs.imu_csv import G0
from harness.logs.timetag import fit_clock, tagged_offsets

COLS = ImuColumns(("ax", "ay", "az", "gx", "gy", "gz", "time"), "g", "deg/s", "ms")
POS_HEAD = (
    "% program   : RTKLIB\n"
    "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)"
    "   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio    vn(m/s)    ve(m/s)    vu(m/s)"
    "      sdvn     sdve     sdvu    sdvne    sdveu    sdvun\n"
)


def pos_line(t: str, lat=40.0, q=1, vn=0.5, vu=0.1) -> str:
    return (
        f"{t} {lat:.9f} -105.000000000 1600.0000 {q} 20 0.0100 0.0200 0.0300 0 0 0 0.0 0.0"
        f" {vn} 0.0 {vu} 0.05 0.05 0.06 0 0 0\n"
    )


def imu_file(tmp_path, lines: list[str], name="imu.csv"):
    p = tmp_path / name
    p.write_text("".join(line + "\n" for line in lines))
    return p


def sample(tick: int, az=1.0, gz=0.0) -> str:
    return f"0.000,0.000,{az:.3f},0.000,0.000,{gz:.3f},{tick}"


def test_imu_units_converted_and_truncated_edges_counted(tmp_path):
    lines = ["1.0,0.5,-0.16,0.16,3326339"] + [sample(1000 + 6 * k, gz=90.0) for k in range(5)]
    lines.append("0.012,-0.042,1.009,0.015,-0.084,")  # the logger stopped mid-line
    log = read_imu_csv(imu_file(tmp_path, lines), COLS)
    assert len(log.time) == 5
    assert sum(log.skipped.values()) == 2 and log.skipped.first["truncated edge line"] == 1
    np.testing.assert_allclose(log.time, 1.0 + 0.006 * np.arange(5))
    np.testing.assert_allclose(log.accel[:, 2], G0)
    np.testing.assert_allclose(log.gyro[:, 2], np.pi / 2)
    assert list(log.line) == [2, 3, 4, 5, 6]


def test_imu_malformed_middle_line_names_file_and_line(tmp_path):
    lines = [sample(1000 + 6 * k) for k in range(6)]
    lines[3] = "0.0,0.0,1.0,0.0,x.0,0.0,1018"
    p = imu_file(tmp_path, lines)
    with pytest.raises(LogError, match=r"imu.csv:4: cannot read IMU sample"):
        read_imu_csv(p, COLS)
    skipping = ImuColumns(COLS.names, "g", "deg/s", "ms", skip_bad_lines=True)
    log = read_imu_csv(p, skipping)
    assert log.skipped["unparsable line"] == 1 and len(log.time) == 5


def test_imu_duplicate_stamp_skipped_and_backward_stamp_refused(tmp_path):
    lines = [sample(t) for t in (1000, 1006, 1006, 1012, 1018)]
    log = read_imu_csv(imu_file(tmp_path, lines), COLS)
    assert log.skipped["duplicate time stamp"] == 1 and len(log.time) == 4
    lines = [sample(t) for t in (1000, 1006, 1012, 1003, 1018)]
    with pytest.raises(LogError, match=r":4: time stamp 1003.0 goes back"):
        read_imu_csv(imu_file(tmp_path, lines, "back.csv"), COLS)


def test_imu_columns_and_units_checked():
    with pytest.raises(ValueError, match="lack"):
        ImuColumns(("ax", "ay", "az", "gx", "gy", "time")).check("x")
    with pytest.raises(ValueError, match="gyro_unit 'rpm'"):
        ImuColumns(COLS.names, gyro_unit="rpm").check("x")


def tag_file(tmp_path, records, start=(1756402240, 0.25)):
    p = tmp_path / "imu.csv.tag"
    head = b"TIMETAG RTKLIB EX".ljust(60, b"\0")
    body = struct.pack("<IId", 7, start[0], start[1])
    body += b"".join(struct.pack("<II", ms, pos) for ms, pos in records)
    p.write_bytes(head + body)
    return p


def test_timetags_map_a_drifting_clock_to_gpst_under_latency(tmp_path):
    # 10000 samples (60 s) of a clock running 50 ppm fast, every 6 ms; arrivals 2-20 ms late.
    rng = np.random.default_rng(1)
    tick = 5000 + 6.0 * np.arange(10000)
    true = 0.1 + (tick - tick[0]) * 1e-3 / (1 + 50e-6)  # s after the tag start
    late = np.r_[0.002, rng.uniform(0.002, 0.020, 9999)]
    ends = 40 * np.arange(1, 10001)
    arrive = np.maximum.accumulate(true + late)  # bytes arrive in order
    records = [(int(round(1e3 * a)), int(e)) for a, e in zip(arrive, ends, strict=True)]
    tags = read_timetags(tag_file(tmp_path, records))
    assert tags.start == 1756402240.25
    fit = fit_clock(tick * 1e-3, tags.arrival(ends), "x")
    err = fit(tick * 1e-3) - (tags.start + true)
    assert abs(fit.rate - 1 / (1 + 50e-6)) < 20e-6
    assert np.all(np.abs(err) < 0.003)  # the tag's ms resolution plus the fastest arrival


def test_timetags_refuse_garbage_and_detect_crlf(tmp_path):
    bad = tmp_path / "bad.tag"
    bad.write_bytes(b"hello" * 20)
    with pytest.raises(LogError, match="not an RTKLIB time-tag file"):
        read_timetags(bad)
    with pytest.raises(LogError, match="time goes backwards"):
        read_timetags(tag_file(tmp_path, [(10, 40), (5, 80)]))
    tags = read_timetags(tag_file(tmp_path, [(10, 41), (20, 82), (30, 123)]))
    ends, lines = np.array([40, 80, 120]), np.array([1, 2, 3])
    off, note = tagged_offsets(tags, ends, lines, size=120)
    assert list(off) == [41, 82, 123] and "CR LF" in note
    with pytest.raises(LogError, match="not this log's tags"):
        tagged_offsets(tags, ends, lines, size=400)


def test_pos_reads_rtklib_calendar_and_week_time(tmp_path):
    p = tmp_path / "a.pos"
    p.write_text(
        POS_HEAD + pos_line("2025/08/28 17:30:39.750") + pos_line("2025/08/28 17:30:40.000", q=2)
    )
    log = read_pos(p)
    assert log.time[0] == pytest.approx(1756402239.75)
    assert list(log.q) == [1, 2]
    np.testing.assert_allclose(log.sd[0], [0.01, 0.02, 0.03])
    np.testing.assert_allclose(log.vel[0], [0.5, 0.0, 0.1])
    np.testing.assert_allclose(log.sd_vel[0], [0.05, 0.05, 0.06])
    w = tmp_path / "w.pos"
    # GPS week 2381, 4 days 17:30:39.75 into it, is the same instant
    w.write_text(POS_HEAD + pos_line(f"2381 {4 * 86400 + 17 * 3600 + 30 * 60 + 39.75}"))
    assert read_pos(w).time[0] == pytest.approx(1756402239.75)


def test_pos_bad_lines_refused_repeats_counted(tmp_path):
    p = tmp_path / "a.pos"
    p.write_text(
        POS_HEAD + pos_line("2025/08/28 17:30:39.750") + "2025/08/28 17:30:40.000 40.0 -105\n"
    )
    with pytest.raises(LogError, match=r"a.pos:4: cannot read solution line"):
        read_pos(p)
    p.write_text(
        POS_HEAD + pos_line("2025/08/28 17:30:39.750") * 2 + pos_line("2025/08/28 17:30:40.000")
    )
    log = read_pos(p)
    assert log.skipped["repeated epoch"] == 1 and len(log.time) == 2
    p.write_text(
        POS_HEAD + pos_line("2025/08/28 17:30:40.000") + pos_line("2025/08/28 17:30:39.750")
    )
    with pytest.raises(LogError, match=r":4: epoch .* goes backwards"):
        read_pos(p)
    p.write_text("%  GPST  x-ecef(m) y-ecef(m) z-ecef(m) Q ns\n2025/08/28 17:30:40.000 1 2 3 1 9\n")
    with pytest.raises(LogError, match="only geodetic"):
        read_pos(p)
