"""`gpsins replay`: config, outages, the timeline the FMU sees, refusals of logs that do not fit
together, and the walk through the FMU (FMPy and gpsins-hil)."""

from __future__ import annotations

import numpy as np
import pytest
from test_replay_logs import POS_HEAD, pos_line

from harness.logs import LogError
from harness.replay.config import ConfigError, load_config
from harness.replay.outages import parse_outages
from harness.replay.run import prepare
from harness.replay.timeline import SNAP, build_timeline

T0 = 1756402240.0  # 2025/08/28 17:30:40 GPST

CONFIG = """
name = "synthetic"
[imu]
file = "imu.csv"
columns = ["time", "gx", "gy", "gz", "ax", "ay", "az"]
max_gap = 0.05
[gnss]
file = "gnss.pos"
[reference]
file = "gnss.pos"
[fmu.parameters]
mode = 2
imu_input = 1
{extra}
"""


def dataset(tmp_path, imu_times, fix_times, extra="") -> object:
    """A data set at rest: IMU rows at `imu_times`, fixes at `fix_times` (GPST s)."""
    (tmp_path / "imu.csv").write_text("".join(f"{float(t)!r},0,0,0,0,0,-9.8\n" for t in imu_times))
    lines = []
    for t in fix_times:
        whole = int(np.floor(t))
        frac = t - whole
        stamp = f"2025/08/28 17:{30 + (whole - 1756402200) // 60:02d}:"
        stamp += f"{(whole - 1756402200) % 60:02d}.{round(frac * 1000):03d}"
        lines.append(pos_line(stamp, vn=0.0, vu=0.0))
    (tmp_path / "gnss.pos").write_text(POS_HEAD + "".join(lines))
    (tmp_path / "replay.toml").write_text(CONFIG.format(extra=extra))
    return load_config(tmp_path)


def test_outage_specs():
    o = parse_outages("40:15:45", 100.0, 250.0)
    np.testing.assert_allclose(o.windows, [[140, 155], [185, 200], [230, 245]])
    assert list(o.inside([139.9, 140.0, 154.9, 155.0])) == [False, True, True, False]
    o = parse_outages("10-20,30-35", 100.0, 250.0)
    np.testing.assert_allclose(o.windows, [[110, 120], [130, 135]])
    assert parse_outages("off", 0, 1).windows.shape == (0, 2)
    for bad in ("40:15:10", "40:15", "20-10", "1-5,4-8", "a:b:c"):
        with pytest.raises(ValueError, match="outage spec"):
            parse_outages(bad, 0.0, 100.0)


def test_timeline_fuses_each_fix_at_its_time_with_positive_steps():
    t = T0 + 0.5 + np.cumsum(np.r_[0, np.full(99, 0.006), 0.009, np.full(99, 0.007)])
    rng = np.random.default_rng(2)
    gyro, accel = rng.normal(size=(200, 3)), rng.normal(size=(200, 3))
    fixes = np.array([T0 + 0.75, t[50] + SNAP / 2, T0 + 1.5])  # between, at, between samples
    rates = ("imu_gyro_x", "imu_gyro_y", "imu_gyro_z", "imu_accel_x", "imu_accel_y", "imu_accel_z")
    tl = build_timeline(t, gyro, accel, fixes, {"gps_lat": np.array([1.0, 2.0, 3.0])}, rates)
    p = tl.inputs.times
    assert tl.origin == T0 and np.all(np.diff(p) > 0) and np.diff(p).min() >= SNAP
    assert len(p) == len(t) + 2  # two fixes between samples, one snapped
    np.testing.assert_allclose(p[tl.fix_step] + T0, [fixes[0], t[50], fixes[2]], atol=1e-9)
    fix = tl.inputs.integer["gps_fix"]
    assert fix[tl.fix_step[0] - 1] == 0 and fix[tl.fix_step[0]] == 1
    assert tl.inputs.real["gps_lat"][tl.fix_step[2]] == 3.0
    # every step [p_k, p_k+1] carries the sample that ends at or after p_k+1
    k = np.searchsorted(t - T0, p[1:] - SNAP / 2)
    np.testing.assert_array_equal(tl.inputs.real["imu_gyro_x"], gyro[k, 0])
    assert tl.inputs.real["imu_accel_z"][0] == accel[1, 2]
    # a fix split step keeps the sample's rate on both parts
    j = tl.fix_step[0]
    assert tl.inputs.real["imu_gyro_y"][j - 1] == tl.inputs.real["imu_gyro_y"][j]


def test_imu_gap_longer_than_max_gap_names_the_line(tmp_path, fmu_path):
    t = T0 + 1 + 0.01 * np.arange(300)
    t[150:] += 0.2
    cfg = dataset(tmp_path, t, T0 + 1.25 + 0.25 * np.arange(8))
    with pytest.raises(LogError, match=r"imu.csv:151: 0.210 s without IMU samples"):
        prepare(cfg, fmu_path, "off")


def test_gnss_not_overlapping_the_imu_is_refused(tmp_path, fmu_path):
    cfg = dataset(tmp_path, T0 + 1 + 0.01 * np.arange(300), T0 + 10 + 0.25 * np.arange(8))
    with pytest.raises(LogError, match=r"gnss.pos: no fix of quality \[1, 2\] within the IMU"):
        prepare(cfg, fmu_path, "off")


def test_a_name_the_fmu_lacks_is_refused_before_running(tmp_path, fmu_path):
    cfg = dataset(tmp_path, T0 + 1 + 0.01 * np.arange(300), T0 + 1.25 + 0.25 * np.arange(8),
                  extra="no_such_parameter = 1.0\nmode_x = 2")  # fmt: skip
    with pytest.raises(ConfigError, match=r"has no variable \['no_such_parameter', 'mode_x'\]"):
        prepare(cfg, fmu_path, "off")
    cfg = dataset(tmp_path, T0 + 1 + 0.01 * np.arange(300), T0 + 1.25 + 0.25 * np.arange(8),
                  extra="nav_lat = 1.0")  # fmt: skip
    with pytest.raises(ConfigError, match=r"\['nav_lat'\] are not parameters"):
        prepare(cfg, fmu_path, "off")


def test_config_errors_name_file_and_key(tmp_path):
    (tmp_path / "replay.toml").write_text('name = "x"\n[imu]\nfile = "a.csv"\n')
    with pytest.raises(ConfigError, match=r"replay.toml \[imu\]: missing key 'columns'"):
        load_config(tmp_path)
    (tmp_path / "replay.toml").write_text(CONFIG.format(extra="") + "\n[gpss]\nfile = 'x'\n")
    with pytest.raises(ConfigError, match=r"unknown keys \['gpss'\]"):
        load_config(tmp_path)
    (tmp_path / "replay.toml").write_text(CONFIG.format(extra="align = 'two'"))
    with pytest.raises(ConfigError, match="align = 'two' is not a number"):
        load_config(tmp_path)


# --- the walk (data/walk_0827), a real log ------------------------------------------------
WALK = "data/walk_0827"
#: The full run (`python -m harness replay data/walk_0827`, outages 40:15:45, the FMU's own
#: mounting, in-motion alignment and per-fix sigmas): outage 1 ends 6.80 m off, outside the
#: outages at most 0.026 m, 100 % of outage epochs inside 3 sigma. The first 60 s hold that
#: outage whole, so the slice must give the same figures; the bounds leave room for a better
#: filter, not for a broken one (a wrong mounting gives hundreds of metres).
FULL_OUTAGE_END, FULL_OUTSIDE_MAX = 6.80, 0.026


@pytest.fixture(scope="module")
def walk_slice(fmu_path):
    from harness.replay.outside import missing_features
    from harness.replay.run import run_replay

    cfg = load_config(WALK)
    return run_replay(cfg, fmu_path, "40:15:45", seconds=60.0, outside=missing_features(fmu_path))


def test_walk_slice_regression(walk_slice):
    from harness.replay.score import score

    f = {k: v for k, (v, _) in score(walk_slice).figures.items()}
    assert f["outages_scored"] == 1
    assert f["outage_end_h_max"] < 1.5 * FULL_OUTAGE_END
    assert f["outside_h_max"] < 2.0 * FULL_OUTSIDE_MAX
    assert f["inside_3sigma"] >= 0.9
    assert f["reference_epochs"] > 150  # after the alignment (14.5 s)


def test_walk_through_gpsins_hil_gives_the_same_outputs(fmu_path, walk_slice):
    from harness.replay.run import run_replay
    from harness.replay.score import score

    cfg = load_config(WALK)
    hil = run_replay(
        cfg, fmu_path, "40:15:45", seconds=60.0, runner="hil", outside=walk_slice.outside
    )
    assert np.array_equal(hil.t_gpst, walk_slice.t_gpst)
    for name, values in walk_slice.outputs.items():
        assert np.array_equal(hil.outputs[name], values), name
    assert score(hil).figures == score(walk_slice).figures


def test_walk_mounting_claim_holds_and_its_yaw_flip_fails():
    from harness.replay.mounting import check_mounting

    claimed, flipped = check_mounting(load_config(WALK)).values()
    assert (
        abs(claimed["rest_f_z"] + 9.8) < 0.2
        and np.hypot(claimed["rest_f_x"], claimed["rest_f_y"]) < 0.3
    )
    assert claimed["yaw_rate_correlation"] > 0.8
    assert claimed["disagreement_deg"] < 30 and flipped["disagreement_deg"] > 150


def test_score_errors_in_metres_outage_ends_and_3sigma_share():
    from types import SimpleNamespace

    from harness.logs.rtklib_pos import PosLog
    from harness.replay.score import score
    from harness.scoring.errors import radii

    ft = T0 + 0.25 * np.arange(1, 41)  # reference epochs over 10 s, moving 1 m/s north
    lat0, lon0 = 40.0, -105.0
    rm, rn = radii(np.radians(lat0))
    rm, rn = rm + 1600.0, rn + 1600.0  # at the reference's height
    north = 1.0 * (ft - ft[0])
    ref = PosLog(
        path=None, time=ft, lat=lat0 + np.degrees(north / rm), lon=np.full(40, lon0),
        height=np.full(40, 1600.0), q=np.ones(40, int), sd=np.full((40, 3), 0.01),
        vel=np.tile([1.0, 0.0, 0.0], (40, 1)), sd_vel=np.full((40, 3), 0.05),
    )  # fmt: skip
    t = T0 + 0.005 * np.arange(2000)  # output rows every 5 ms, 5 ms after each epoch at worst
    n_nav = np.interp(t, ft, north) + 0.3 * (t > ft[0])  # 0.3 m north error ...
    e_nav = np.where((t >= T0 + 4) & (t < T0 + 6), 2.0, 0.0)  # ... and 2 m east in the outage
    out = {
        "nav_lat": lat0 + np.degrees(n_nav / rm),
        "nav_lon": lon0 + np.degrees(e_nav / (rn * np.cos(np.radians(lat0)))),
        "nav_alt": np.full(len(t), 1600.5),
        "nav_sd_n": np.full(len(t), 0.2), "nav_sd_e": np.where(t < T0 + 5, 1.0, 0.5),
        "nav_sd_d": np.full(len(t), 1.0), "nav_status": np.ones(len(t)),
    }  # fmt: skip
    replay = SimpleNamespace(
        sources=SimpleNamespace(reference=ref), outputs=out, t_gpst=t,
        outages=parse_outages("4-6", T0, T0 + 10),
    )  # fmt: skip
    s = score(replay)
    later = s.t > ft[1]
    np.testing.assert_allclose(s.err[later, 0], 0.3, atol=1e-6)
    np.testing.assert_allclose(s.err[:, 2], -0.5, atol=1e-6)
    np.testing.assert_allclose(s.ends, [[T0 + 5.75, np.hypot(0.3, 2.0)]], atol=1e-5)
    f = {k: v for k, (v, _) in s.figures.items()}
    # in the outage: 2 m east is inside 3 x 1.0 for t < 5 s, outside 3 x 0.5 after
    assert f["inside_3sigma"] == pytest.approx(4 / 8)
    assert f["outside_h_max"] == pytest.approx(0.3, abs=1e-6)


def test_outside_fallback_mount_convention_and_levelling():
    from harness.replay.outside import level, mount_matrix

    def rx(a):
        c, s = np.cos(np.radians(a)), np.sin(np.radians(a))
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    def ry(a):
        c, s = np.cos(np.radians(a)), np.sin(np.radians(a))
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def rz(a):
        c, s = np.cos(np.radians(a)), np.sin(np.radians(a))
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])

    # the interface: C_sb = Rz(yaw) Ry(pitch) Rx(roll)
    np.testing.assert_allclose(mount_matrix(10, 20, 30), rz(30) @ ry(20) @ rx(10), atol=1e-12)
    # a body rolled 5 deg and pitched -3 deg at rest: f_b = C_nb (0, 0, -g)
    c_bn = rz(40) @ ry(-3) @ rx(5)
    roll, pitch = level(c_bn.T @ [0.0, 0.0, -9.8])
    assert np.degrees([roll, pitch]) == pytest.approx([5.0, -3.0])


def test_the_imu_start_drops_the_samples_and_fixes_before_it(tmp_path, fmu_path):
    cfg = dataset(tmp_path, T0 + 1 + 0.01 * np.arange(300), T0 + 1.25 + 0.25 * np.arange(8))
    _, full, *_ = prepare(cfg, fmu_path, "off")
    text = (
        (tmp_path / "replay.toml")
        .read_text()
        .replace("max_gap = 0.05", "max_gap = 0.05\nstart = " + repr(T0 + 2.0))
    )
    (tmp_path / "replay.toml").write_text(text)
    cfg = load_config(tmp_path)
    _, cut, *_ = prepare(cfg, fmu_path, "off")
    assert cut.origin + cut.inputs.times[0] == pytest.approx(T0 + 2.0)
    assert len(cut.fix_step) == 4 and len(full.fix_step) == 8, "the fixes at 2.25 s and after"
    late = text.replace(f"start = {T0 + 2.0!r}", f"start = {T0 + 10.0!r}")
    (tmp_path / "replay.toml").write_text(late)
    with pytest.raises(ConfigError, match="after the IMU log"):
        prepare(load_config(tmp_path), fmu_path, "off")


def test_a_solution_without_velocities_is_fed_position_only(tmp_path, fmu_path):
    cfg = dataset(tmp_path, T0 + 1 + 0.01 * np.arange(300), T0 + 1.25 + 0.25 * np.arange(8))
    _, with_vel, *_ = prepare(cfg, fmu_path, "off")
    assert "gps_vel_valid" not in with_vel.inputs.boolean, "fed only when a fix lacks a velocity"
    short = [
        " ".join(line.split()[:15]) + "\n" for line in cfg.gnss.file.read_text().splitlines()[2:]
    ]
    cfg.gnss.file.write_text(POS_HEAD + "".join(short))
    _, timeline, *_ = prepare(cfg, fmu_path, "off")
    valid = timeline.inputs.boolean["gps_vel_valid"][timeline.fix_step]
    assert len(valid) == 8 and not valid.any()
    for name in ("gps_vn", "gps_ve", "gps_vd"):
        assert not timeline.inputs.real[name].any(), name


@pytest.fixture(scope="module")
def walk_raw_slice(fmu_path):
    from harness.replay.raw import read_raw
    from harness.replay.run import run_replay

    raw = read_raw(f"{WALK}/gnss_1730.ubx", systems=("GPS",))  # the four GPS satellites' figures
    return run_replay(load_config(WALK), fmu_path, "40:15:45", seconds=60.0, raw=raw)


def test_walk_raw_replay_is_tightly_coupled_on_the_receivers_channels(walk_raw_slice):
    """`replay --raw`: the same walk on the u-blox log's pseudoranges and Doppler (four GPS
    satellites with ephemerides), aligned in motion from the FMU's own fix. The error is the
    satellites' own (the single-point fix is 8.47 m off horizontally over the log, RTKLIB's
    SPP the same): coupling cannot remove it, but must not add to it much."""
    from harness.replay.score import score

    r = walk_raw_slice
    assert r.params["mode"] == 3 and any("receiver model" in n for n in r.notes)
    out = r.outputs
    assert (out["nav_status"] != 3).all() and np.isfinite(out["nav_lat"]).all()
    navigating = out["nav_status"] != 0
    assert np.mean(out["sats_used"][navigating] == 4) > 0.8
    f = {k: v for k, (v, _) in score(r).figures.items()}
    assert f["aligned_at"] < 20.0  # the walk starts about 12 s in
    assert f["outages_scored"] == 1
    assert f["outside_h_rms"] < 1.15 * 8.47
    assert f["inside_3sigma"] >= 0.9


def test_raw_replay_refuses_a_missing_log_and_the_fallback(tmp_path, fmu_path):
    from harness.replay.raw import RawFeed, read_raw

    with pytest.raises(ValueError, match="nope.ubx: raw log not found"):
        read_raw(tmp_path / "nope.ubx")
    cfg = load_config(WALK)
    raw = RawFeed.__new__(RawFeed)  # never read: the refusal comes first
    with pytest.raises(ConfigError, match="--raw needs an FMU"):
        prepare(cfg, fmu_path, None, 10.0, frozenset({"mount"}), raw)
