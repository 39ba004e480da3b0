"""RINEX 3 observation and navigation files as the raw front end's second input: convbin's RINEX
of the walk's u-blox log gives the UBX front end's channels; hand-written excerpts read field
by field; truncated and corrupted records named by file, line and epoch with the rest used;
missing files named."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from harness.gnss_raw import rtklib
from harness.gnss_raw.pipeline import front_end
from harness.gnss_raw.rinex_nav import read_nav
from harness.gnss_raw.rinex_obs import OTHER_SIGNAL, read_obs
from harness.gnss_raw.rinex_text import RinexError

ROOT = Path(__file__).resolve().parents[2]
UBX = ROOT / "data" / "walk_0827" / "gnss_1730.ubx"
MASK = 15.0


def head(text: str, label: str) -> str:
    """A header line: content in columns 1-60, the label from column 61."""
    return f"{text:60s}{label}"


@pytest.fixture(scope="module")
def ubx_fe():
    # Klobuchar on both inputs: convbin writes GPS L2C but not the log's Galileo E5a, so the
    # dual-frequency front ends differ by input (compared below on GPS).
    return front_end(UBX, MASK, iono="klobuchar")


@pytest.fixture(scope="module")
def rinex(ubx_fe, tmp_path_factory):
    """convbin's observations (with Doppler and C/N0) and navigation file of the walk's log,
    our Galileo records added as `gpsins gnss-raw` does for rnx2rtkp."""
    if not rtklib.available():
        pytest.fail("RTKLIB (convbin, rnx2rtkp) not found: apt-get install rtklib (.ci/run does)")
    tmp = tmp_path_factory.mktemp("rinex_input")
    obs, nav = rtklib.to_rinex(UBX, tmp, doppler_snr=True)
    return obs, rtklib.mixed_nav(nav, ubx_fe.store, tmp / "mixed.nav")


@pytest.fixture(scope="module")
def rinex_fe(rinex):
    obs, nav = rinex
    return front_end(obs, MASK, nav=nav, iono="klobuchar")


# ---------------------------------------------------------------------------------------------
# (1) The same log through both inputs.


def test_rinex_front_end_gives_the_ubx_channels(ubx_fe, rinex_fe):
    """Same epochs, same satellites on the same channels; pseudoranges within 1 mm (RINEX
    rounds them to 1 mm), rates within 1 mm/s (Doppler rounded to 1 mHz: 0.19 mm/s), satellite
    positions within 1 mm (the navigation file's 12-digit mantissas); no systematic offset
    (convbin writes the receiver's own time tags: the epochs are identical to the ns)."""
    assert len(rinex_fe.epochs) == len(ubx_fe.epochs) == 536
    np.testing.assert_allclose(rinex_fe.tow, ubx_fe.tow, rtol=0, atol=1e-9)
    d_pr, d_prr, d_pos = [], [], []
    for pu, pr in zip(ubx_fe.plan, rinex_fe.plan, strict=True):
        assert [s and s.sat_id for s in pu] == [s and s.sat_id for s in pr]
        for u, r in zip(pu, pr, strict=True):
            if u is not None:
                d_pr.append(r.pr - u.pr)
                d_prr.append(r.prr - u.prr)
                d_pos.append(np.linalg.norm(r.pos - u.pos))
    d_pr, d_prr, d_pos = np.array(d_pr), np.array(d_prr), np.array(d_pos)
    assert len(d_pr) == 4985
    assert np.abs(d_pr).max() < 1e-3 and abs(d_pr.mean()) < 5e-5
    assert np.abs(d_prr).max() < 1e-3 and abs(d_prr.mean()) < 5e-5
    assert d_pos.max() < 1e-3
    # The same ephemerides chosen for the same reasons.
    for reason in ("no ephemeris", "unhealthy"):
        assert rinex_fe.drops[reason] == ubx_fe.drops[reason] > 0
    assert rinex_fe.report()[1] == ubx_fe.report()[1]  # "ephemerides: G10 x1, ..."


def test_rinex_dual_frequency_codes_give_the_ubx_ranges(rinex):
    """GPS L1/L2C from the RINEX pair (C2L) and from the UBX log: the code-only ionosphere gives
    the same ranges to the codes' 1 mm rounding times the combination's 2.5."""
    obs, nav = rinex
    u = front_end(UBX, MASK, systems=("GPS",), iono="dual", smoothing=False)
    r = front_end(obs, MASK, systems=("GPS",), nav=nav, iono="dual", smoothing=False)
    d = [
        b.pr - a.pr
        for pu, pr in zip(u.plan, r.plan, strict=True)
        for a, b in zip(pu, pr, strict=True)
        if a is not None
    ]
    assert len(d) == 2136 and np.abs(d).max() < 3e-3
    # Smoothed, both have arcs (the RINEX ones cut by the loss of lock indicators).
    smoothed = front_end(obs, MASK, systems=("GPS",), nav=nav)
    on = [s for ch in smoothed.plan for s in ch if s is not None]
    assert sum(s.iono_model == "dual" for s in on) > 0.5 * len(on)


def test_rinex_doppler_has_the_ubx_sign(rinex):
    """RINEX and u-blox both count Doppler positive for an approaching satellite: convbin's
    D1C is RXM-RAWX's doMes to its 1 mHz rounding (the opposite sign would miss by 2 |D|)."""
    from harness.gnss_raw.ubx_log import read_ubx

    ubx = read_ubx(UBX)
    obs = read_obs(rinex[0])
    compared = 0
    for eu, er in zip(ubx.epochs, obs.epochs, strict=True):
        mine = {(m.gnss, m.sv): m for m in er.measurements if m.signal == 0}
        for m in eu.measurements:
            if m.signal == 0 and m.gnss in ("GPS", "Galileo") and (m.gnss, m.sv) in mine:
                r = mine[(m.gnss, m.sv)]
                assert r.doppler == pytest.approx(m.doppler, abs=5.1e-4)
                assert r.cno == m.cno and r.pr == pytest.approx(m.pr, abs=5.1e-4)
                compared += abs(m.doppler) > 50.0
    assert compared > 4000


def test_gps_only_rinex_front_end_from_convbin_alone(rinex, tmp_path):
    """convbin's own GPS navigation file (no Galileo records) gives the GPS-only channels."""
    obs, _ = rinex
    nav = obs.with_name("log.nav")
    gps = front_end(obs, MASK, systems=("GPS",), nav=nav)
    assert sum(sum(s is not None for s in ch) for ch in gps.plan) == 2136  # as from the UBX
    assert "ephemerides: G10 x1, G23 x1, G27 x1, G32 x1" in gps.report()


# ---------------------------------------------------------------------------------------------
# (2) Hand-written excerpts, field by field.

OBS_EXCERPT = [
    head("     3.04           OBSERVATION DATA    M", "RINEX VERSION / TYPE"),
    head("G    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES"),
    head("E    3 C1X D1X S1X", "SYS / # / OBS TYPES"),
    head("R    1 C1C", "SYS / # / OBS TYPES"),
    head("  2025    08    28    17    30   39.7480000     GPS", "TIME OF FIRST OBS"),
    head("", "END OF HEADER"),
    "> 2025 08 28 17 30 39.7480000  0  4",
    "G10  20576396.770 7 108129693.93415      1064.326          51.000",
    "G23                 108650635.858       -1092.531          47.000",
    "E07  23205808.406                          48.000",
    "R05  21000000.123",
    "> 2025 08 28 17 30 39.9980000  4  1",
    head("an event's header record", "COMMENT"),
    "> 2025 08 28 17 30 40.2480000  0  1",
    "G10  20576346.113                        1064.100          50.000",
]


def test_observation_excerpt_read_field_by_field(tmp_path):
    path = tmp_path / "excerpt.obs"
    path.write_text("\n".join(OBS_EXCERPT) + "\n")
    obs = read_obs(path)
    assert not obs.problems and obs.time_system == "GPS" and obs.version == 3.04
    assert obs.types == {
        "G": ["C1C", "L1C", "D1C", "S1C"],
        "E": ["C1X", "D1X", "S1X"],
        "R": ["C1C"],
    }
    assert len(obs.epochs) == 2 and obs.event_records == 1
    e = obs.epochs[0]
    assert e.week == 2381 and e.tow == pytest.approx(4 * 86400 + 17 * 3600 + 30 * 60 + 39.748)
    assert obs.epochs[1].tow - e.tow == pytest.approx(0.5, abs=1e-9)
    g10, g23, e07, r05 = e.measurements
    assert (g10.gnss, g10.sv, g10.signal, g10.pr_valid) == ("GPS", 10, 0, True)
    assert (g10.pr, g10.doppler, g10.cno) == (20576396.770, 1064.326, 51.0)  # LLI/SSI skipped
    assert (g23.sv, g23.pr_valid, g23.pr, g23.doppler, g23.cno) == (23, False, 0.0, -1092.531, 47.0)
    assert (e07.gnss, e07.sv, e07.signal) == ("Galileo", 7, 0)  # E1 B+C as the E1 signal
    assert (e07.pr, e07.doppler, e07.cno) == (23205808.406, 0.0, 48.0)  # blank Doppler
    assert (r05.gnss, r05.signal, r05.pr) == ("GLONASS", OTHER_SIGNAL, 21000000.123)
    assert not obs.ignored  # the L1 carrier phase is read now
    assert g10.carrier == 108129693.934 and g10.cp_valid
    assert g10.slip and g10.half_cycle  # its LLI 1: lock lost (bit 0), half cycle known (bit 1)
    assert g23.cp_valid and g23.carrier == 108650635.858 and not g23.slip  # no code, a phase
    later = obs.epochs[1].measurements[0]
    assert (later.pr, later.doppler, later.cno) == (20576346.113, 1064.1, 50.0)


GPS_RECORD = [
    "G27 2025 08 28 18 00 00 -.241119414568D-04 -.454747350886D-12  .000000000000D+00",
    "      .370000000000D+02  .393125000000D+02  .471198198725D-08  .207980738167D+01",
    "      .185333192348D-05  .134965911275D-01  .398792326450D-05  .515365434456D+04",
    "      .410400000000D+06 -.212341547012D-06 -.899875640232D+00 -.216066837311D-06",
    "      .955122867307D+00  .299843750000D+03  .851029381955D+00 -.830248868912D-08",
    "      .260725145963D-10  .100000000000D+01  .238100000000D+04",
    "      .200000000000D+01  .000000000000D+00  .186264514923D-08  .370000000000D+02",
    "      .408756000000D+06",
]
GALILEO_RECORD = [
    "E07 2025 08 28 17 10 00-2.029410679825E-04-2.060573933704E-12 0.000000000000E+00",
    "     4.400000000000E+01-3.528125000000E+01 3.581934916253E-09 6.130816616549E-01",
    "    -1.486390829086E-06 3.099185414612E-04 4.768371582031E-06 5.440609928131E+03",
    "     4.074000000000E+05 8.940696716309E-08 2.386764505590E+00 0.000000000000E+00",
    "     9.654544000110E-01 2.389687500000E+02 3.301908596947E-01-5.789169713584E-09",
    "     5.178787145843E-11 5.170000000000E+02 2.381000000000E+03 0.000000000000E+00",
    "     3.120000000000E+00 6.400000000000E+01 4.656612873077E-09 4.889443516731E-09",
    "     4.086640000000E+05 0.000000000000E+00 0.000000000000E+00 0.000000000000E+00",
]
GLONASS_RECORD = [
    "R05 2025 08 28 17 45 00 -.123456789012D-03  .000000000000D+00  .408600000000D+06",
    "      .123456789012D+05  .100000000000D+01  .000000000000D+00  .000000000000D+00",
    "      .123456789012D+05  .100000000000D+01  .000000000000D+00  .100000000000D+01",
    "      .123456789012D+05  .100000000000D+01  .000000000000D+00  .000000000000D+00",
]
NAV_HEADER = [
    head("     3.04           N: GNSS NAV DATA    M: Mixed", "RINEX VERSION / TYPE"),
    head("GPSA    .1025D-07   .1490D-07  -.5960D-07  -.1192D-06", "IONOSPHERIC CORR"),
    head("GPSB    .8806D+05   .4915D+05  -.1311D+06  -.3277D+06", "IONOSPHERIC CORR"),
    head("", "END OF HEADER"),
]


def test_navigation_excerpt_read_field_by_field(tmp_path):
    path = tmp_path / "excerpt.nav"
    path.write_text("\n".join(NAV_HEADER + GPS_RECORD + GLONASS_RECORD + GALILEO_RECORD) + "\n")
    nav = read_nav(path)
    assert not nav.problems and nav.records == {"G": 1, "R": 1, "E": 1}
    store = nav.store
    assert store.iono == ((0.1025e-7, 0.1490e-7, -0.5960e-7, -0.1192e-6),
                          (0.8806e5, 0.4915e5, -0.1311e6, -0.3277e6))  # fmt: skip
    (g,) = store.ephemerides[27]
    c, o, p = g.sf1, g.sf2, g.sf3
    assert (g.prn, g.week, c.week10, c.toc) == (27, 2381, 2381 % 1024, 410400.0)  # Thu 18:00
    assert (c.af0, c.af1, c.af2) == (-0.241119414568e-4, -0.454747350886e-12, 0.0)
    assert (o.iode, o.crs, o.delta_n, o.m0) == (37, 39.3125, 0.471198198725e-8, 0.207980738167e1)
    assert (o.cuc, o.e, o.cus, o.sqrt_a) == (
        0.185333192348e-5, 0.134965911275e-1, 0.398792326450e-5, 0.515365434456e4,
    )  # fmt: skip
    assert (o.toe, p.cic, p.omega0, p.cis) == (
        410400.0, -0.212341547012e-6, -0.899875640232, -0.216066837311e-6,
    )  # fmt: skip
    assert (p.i0, p.crc, p.omega, p.omega_dot) == (
        0.955122867307, 299.84375, 0.851029381955, -0.830248868912e-8,
    )  # fmt: skip
    assert p.idot == 0.260725145963e-10 and p.iode == 37
    assert (c.ura, c.health, c.tgd, c.iodc) == (0, 0, 0.186264514923e-8, 37)  # 2.0 m: URA 0
    assert g.received_tow == 408756.0
    assert o.fit_flag == 0 and g.fit_interval_s == 4 * 3600.0  # blank fit interval: 4 h
    assert g.healthy and store.select(27, 410400.0)[0] is g
    (e,) = store.galileo[7]
    assert (e.prn, e.week, e.gps_week, e.w4.toc, e.toe) == (7, 1357, 2381, 407400.0, 407400.0)
    assert (e.w4.af0, e.w4.af1, e.w4.af2) == (-2.029410679825e-4, -2.060573933704e-12, 0.0)
    assert (e.iodnav, e.w3.crs, e.w3.delta_n, e.w1.m0) == (
        44, -35.28125, 3.581934916253e-09, 6.130816616549e-01,
    )  # fmt: skip
    assert (e.w3.cuc, e.w1.e, e.w3.cus, e.w1.sqrt_a) == (
        -1.486390829086e-06, 3.099185414612e-04, 4.768371582031e-06, 5.440609928131e03,
    )  # fmt: skip
    assert (e.w4.cic, e.w2.omega0, e.w4.cis) == (8.940696716309e-08, 2.386764505590, 0.0)
    assert (e.w2.i0, e.w3.crc, e.w2.omega, e.w3.omega_dot) == (
        9.654544000110e-01, 238.96875, 3.301908596947e-01, -5.789169713584e-09,
    )  # fmt: skip
    assert e.w2.idot == 5.178787145843e-11 and e.w3.sisa == 107  # 3.12 m
    assert (e.w5.bgd_e1_e5a, e.w5.bgd_e1_e5b) == (4.656612873077e-09, 4.889443516731e-09)
    # SV health 64: bit 6, the E5b data validity: the E1-B signal stays usable.
    assert (e.w5.e5b_dvs, e.w5.e5b_hs, e.w5.e1b_dvs, e.w5.e1b_hs) == (1, 0, 0, 0) and e.healthy
    assert e.received_tow == 408664.0 and e.group_delay == e.w5.bgd_e1_e5b
    assert store.select(7, 408700.0, system="Galileo")[0] is e
    only_gps = read_nav(path, ("GPS",)).store
    assert not only_gps.galileo and 27 in only_gps.ephemerides


def test_navigation_checks_of_the_decoded_sets_apply(tmp_path):
    """Health, IODE/IODC, F/NAV, the week against toc: the same refusals as for subframes."""
    bad_iodc = GPS_RECORD[:6] + [GPS_RECORD[6].replace(".370000000000D+02", ".380000000000D+02")]
    bad_iodc[0] = "G10" + bad_iodc[0][3:]
    bad_iodc += GPS_RECORD[7:]
    sick = [("G23" + GPS_RECORD[0][3:])] + GPS_RECORD[1:6]
    sick += [GPS_RECORD[6].replace("  .000000000000D+00", "  .100000000000D+01", 1)]
    sick += GPS_RECORD[7:]
    week = [("G32" + GPS_RECORD[0][3:])] + GPS_RECORD[1:5]
    week += [GPS_RECORD[5].replace(".238100000000D+04", ".238200000000D+04")] + GPS_RECORD[6:]
    fnav = GALILEO_RECORD[:5] + [GALILEO_RECORD[5].replace("5.17000", "2.58000")]  # F/NAV: 258
    fnav += GALILEO_RECORD[6:]
    path = tmp_path / "checks.nav"
    path.write_text("\n".join(NAV_HEADER + bad_iodc + sick + week + fnav) + "\n")
    nav = read_nav(path)
    store = nav.store
    assert 10 not in store.ephemerides and store.refused["IODE/IODC mismatch"] == 1
    assert store.select(23, 410400.0) == (None, "unhealthy")
    assert store.select(23, 410400.0 + 2.1 * 3600) == (None, "unhealthy")
    assert 32 not in store.ephemerides and len(nav.problems) == 1
    assert "GPS week 2382" in str(nav.problems[0]) and "7.0 days from toc" in str(nav.problems[0])
    assert f"{path}: line {len(NAV_HEADER) + 3 * 8 - 2}" in str(nav.problems[0])
    assert not store.galileo and store.refused["Galileo F/NAV record (E1,E5a clock): I/NAV used"]


def test_other_time_systems_and_versions_refused(tmp_path):
    path = tmp_path / "bdt.obs"
    lines = list(OBS_EXCERPT)
    lines[4] = lines[4].replace("     GPS    ", "     BDT    ")
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(RinexError, match=r"bdt.obs: time system BDT .*only GPS time"):
        read_obs(path)
    lines[0] = lines[0].replace("3.04", "2.11")
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(RinexError, match=r"bdt.obs: line 1: RINEX 2.11 .*only RINEX 3.0x"):
        read_obs(path)


# ---------------------------------------------------------------------------------------------
# (3) Bad and truncated records: named, and the rest used.


def test_truncated_and_corrupted_files_named_and_the_rest_used(ubx_fe, rinex, tmp_path):
    obs_path, nav_path = rinex
    lines = obs_path.read_text().splitlines()
    epochs = [i for i, line in enumerate(lines) if line.startswith(">")]
    # Epoch 300 loses its last two satellite records (the next epoch line comes early); the
    # file is cut in the middle of the last epoch, inside the first value of a record.
    mid = epochs[300]
    n_mid = int(lines[mid][32:35])
    cut = epochs[-1] + 1 + int(lines[epochs[-1]][32:35]) // 2
    damaged = lines[: mid + n_mid - 1] + lines[mid + n_mid + 1 : cut] + [lines[cut][:10]]
    bad_obs = tmp_path / "cut.obs"
    bad_obs.write_text("\n".join(damaged))  # no final newline: cut
    # The navigation file: a number of G27's record garbled, E33's record cut after 5 lines.
    nav_lines = nav_path.read_text().splitlines()
    g27 = next(i for i, line in enumerate(nav_lines) if line.startswith("G27"))
    nav_lines[g27 + 2] = nav_lines[g27 + 2].replace(".515365434456D+04", ".5153654X4456D+04")
    e33 = next(i for i, line in enumerate(nav_lines) if line.startswith("E33"))
    assert e33 + 8 == len(nav_lines)  # the last record
    bad_nav = tmp_path / "bad.nav"
    bad_nav.write_text("\n".join(nav_lines[: e33 + 5]) + "\n")

    fe = front_end(bad_obs, MASK, nav=bad_nav, iono="klobuchar")
    texts = [str(p) for p in fe.log.problems]
    assert len(texts) == 4, texts
    first = lines[mid][2:29].strip()
    assert texts[0] == (
        f"{bad_obs}: line {mid + n_mid} (epoch {first}): next epoch after {n_mid - 2} of"
        f" {n_mid} satellite records; epoch dropped"
    )
    last = lines[epochs[-1]][2:29].strip()
    assert texts[1].startswith(f"{bad_obs}: line {len(damaged)} (epoch {last}): satellite record")
    assert "line ends inside the value" in texts[1] and texts[1].endswith("epoch dropped")
    assert texts[2] == (
        f"{bad_nav}: line {g27 + 3} (record G27 2025 08 28 18 00 00): sqrt_a:"
        " '.5153654X4456D+04' is not a number; record skipped"
    )
    assert texts[3].startswith(f"{bad_nav}: line {e33 + 5} (record E33 2025 08 28 17 ")
    assert "truncated record: the file ends after 5 of 8 lines" in texts[3]
    assert any(line.startswith("read problem: ") and "G27" in line for line in fe.report())
    # The rest is used: every other epoch, every other ephemeris, the same measurements.
    assert len(fe.epochs) == 534
    assert 27 not in fe.store.ephemerides and 33 not in fe.store.galileo
    assert set(fe.store.ephemerides) == {10, 23, 32} and len(fe.store.galileo) == 6
    ubx = {round(e.tow, 3): p for e, p in zip(ubx_fe.epochs, ubx_fe.plan, strict=True)}
    for e, plan in zip(fe.epochs, fe.plan, strict=True):
        want = {s.sat_id: s for s in ubx[round(e.tow, 3)] if s is not None}
        want = {k: s for k, s in want.items() if k not in ("G27", "E33")}
        got = {s.sat_id: s for s in plan if s is not None}
        assert set(got) == set(want)
        # Without G27 and E33 the geometry's fix moves by metres: corrections change by mm.
        for k, s in got.items():
            assert s.prr == pytest.approx(want[k].prr, abs=1e-3)
            assert s.pr == pytest.approx(want[k].pr, abs=0.05)
    assert fe.drops["no ephemeris"] > ubx_fe.drops["no ephemeris"]
    assert math.isfinite(fe.first_position[0])


# ---------------------------------------------------------------------------------------------
# (4) Missing files.


def test_missing_files_named(rinex, tmp_path):
    obs, nav = rinex
    with pytest.raises(ValueError, match=r"nope\.obs: RINEX observation file not found"):
        front_end(tmp_path / "nope.obs", MASK, nav=nav)
    with pytest.raises(ValueError, match=r"nope\.nav: RINEX navigation file not found"):
        front_end(obs, MASK, nav=tmp_path / "nope.nav")
    with pytest.raises(ValueError, match=r"nope\.ubx: UBX log not found"):
        front_end(tmp_path / "nope.ubx", MASK)


def test_gnss_raw_command_on_rinex_gives_the_ubx_figures(rinex, fmu_path):
    """`gpsins gnss-raw --rinex OBS NAV` end to end (front end, FMU, RTKLIB, scoring) prints the
    figures the UBX input gives."""
    obs, nav = rinex

    def run(*extra: str) -> str:
        cmd = [sys.executable, "-m", "harness", "gnss-raw", "--fmu", str(fmu_path), *extra]
        done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True)
        return done.stdout

    def rmse(out: str) -> float:
        line = next(x for x in out.splitlines() if x.startswith("FMU gnss_* vs RTK reference"))
        return float(line.split("horizontal RMSE")[1].split()[0])

    # Klobuchar: convbin's RINEX has no Galileo E5a, so the measured ionosphere differs by input.
    from_rinex = run("--rinex", str(obs), str(nav), "--iono", "klobuchar")
    from_ubx = run("--iono", "klobuchar")
    assert abs(rmse(from_rinex) - rmse(from_ubx)) < 0.01, (from_rinex, from_ubx)
    assert "rnx2rtkp SPP vs RTK ref." in from_rinex
