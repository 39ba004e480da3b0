"""The raw-GNSS front end on the real u-blox log, against pyubx2 and RTKLIB on the same data."""

from __future__ import annotations

import math
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest

from harness.gnss.least_squares import solve_fix
from harness.gnss_raw import rtklib
from harness.gnss_raw.ephemeris import build_store
from harness.gnss_raw.gps_time import WEEK_S
from harness.gnss_raw.orbit import transmission_state
from harness.gnss_raw.pipeline import front_end
from harness.gnss_raw.reference import GPS_EPOCH, match_epochs, read_pos
from harness.gnss_raw.ubx_log import GNSS_NAMES, read_ubx

ROOT = Path(__file__).resolve().parents[2]
UBX = ROOT / "data" / "walk_0827" / "gnss_1730.ubx"
MASK = 15.0


@pytest.fixture(scope="module")
def log():
    return read_ubx(UBX)


@pytest.fixture(scope="module")
def fe():
    """The GPS-only front end with Klobuchar (RTKLIB's model when compared below): the figures
    below are those of the four GPS satellites (the GPS + Galileo front end is tested in
    test_gnss_raw_galileo.py, the dual-frequency ionosphere in test_gnss_raw_iono.py and
    below)."""
    return front_end(UBX, MASK, systems=("GPS",), iono="klobuchar")


@pytest.fixture(scope="module")
def rinex(tmp_path_factory):
    if not rtklib.available():
        pytest.fail("RTKLIB (convbin, rnx2rtkp) not found: apt-get install rtklib (.ci/run does)")
    return rtklib.to_rinex(UBX, tmp_path_factory.mktemp("rinex"))


def test_clean_log_reads_whole(log):
    assert len(log.epochs) == 536 and not log.problems
    assert len(log.subframes) == 2328
    tow = np.array([e.tow for e in log.epochs])
    assert np.allclose(np.diff(tow), 0.25, atol=2e-3)
    assert {e.week for e in log.epochs} == {2381}


def test_decoding_agrees_with_pyubx2(log):
    from pyubx2 import UBXReader

    with open(UBX, "rb") as f:
        rawx, sfrbx = [], []
        for _, msg in UBXReader(f, protfilter=2):
            if msg.identity == "RXM-RAWX":
                rawx.append(msg)
            elif msg.identity == "RXM-SFRBX":
                sfrbx.append(msg)
            if len(rawx) >= 2 and len(sfrbx) >= 20:
                break
    for ours, theirs in zip(log.epochs, rawx, strict=False):
        assert ours.tow == theirs.rcvTow and ours.week == theirs.week
        assert len(ours.measurements) == theirs.numMeas
        for i, m in enumerate(ours.measurements, start=1):
            k = f"_{i:02d}"
            assert m.gnss == GNSS_NAMES[getattr(theirs, "gnssId" + k)]
            assert (m.sv, m.signal) == (getattr(theirs, "svId" + k), getattr(theirs, "sigId" + k))
            assert m.pr == getattr(theirs, "prMes" + k)
            assert m.doppler == pytest.approx(getattr(theirs, "doMes" + k), rel=1e-7)
            assert m.cno == getattr(theirs, "cno" + k)
            assert m.pr_valid == bool(getattr(theirs, "prValid" + k))
            assert m.carrier == getattr(theirs, "cpMes" + k)
            assert m.locktime == getattr(theirs, "locktime" + k)
            assert m.cp_valid == bool(getattr(theirs, "cpValid" + k))
            assert m.half_cycle == bool(getattr(theirs, "halfCyc" + k))
            assert m.sub_half == bool(getattr(theirs, "subHalfCyc" + k))
    for ours, theirs in zip(log.subframes, sfrbx, strict=False):
        assert (ours.gnss, ours.sv) == (GNSS_NAMES[theirs.gnssId], theirs.svId)
        assert ours.words == tuple(
            getattr(theirs, f"dwrd_{i:02d}") for i in range(1, theirs.numWords + 1)
        )


def _rinex_gps_nav(path: Path) -> dict[int, list[float]]:
    """PRN -> the 3 clock values and 28 orbit values of each GPS record (RINEX 3)."""
    lines = path.read_text().splitlines()
    body = lines[next(i for i, line in enumerate(lines) if "END OF HEADER" in line) + 1 :]
    out = {}
    for i, line in enumerate(body):
        if line.startswith("G"):
            cells = [line[23:42], line[42:61], line[61:80]]
            for more in body[i + 1 : i + 8]:
                cells += [more[4 + 19 * j : 23 + 19 * j] for j in range(4)]
            out[int(line[1:3])] = [float(c.replace("D", "E")) if c.strip() else 0.0 for c in cells]
    return out


def test_ephemerides_equal_rtklib_convbin(log, rinex):
    store = build_store(log.subframes)
    theirs = _rinex_gps_nav(rinex[1])
    assert sorted(store.ephemerides) == sorted(theirs) == [10, 23, 27, 32]
    for prn, v in theirs.items():
        (e,) = store.ephemerides[prn]
        o, p, c = e.sf2, e.sf3, e.sf1
        ours = [c.af0, c.af1, c.af2, o.iode, o.crs, o.delta_n, o.m0, o.cuc, o.e, o.cus]
        ours += [o.sqrt_a, o.toe, p.cic, p.omega0, p.cis, p.i0, p.crc, p.omega, p.omega_dot]
        ours += [p.idot, None, e.week, None, None, c.health, c.tgd, c.iodc]
        for name, a, b in zip(range(len(ours)), ours, v, strict=False):
            if a is not None:
                assert a == pytest.approx(b, rel=1e-11, abs=1e-20), f"G{prn} field {name}"
        assert e.healthy and e.fit_interval_s == 4 * 3600.0


def _tow(text: str) -> float:
    t = (datetime.strptime(text, "%Y/%m/%d %H:%M:%S.%f") - GPS_EPOCH).total_seconds()
    return t % WEEK_S


def test_satellites_at_transmission_equal_rtklib(log, rinex, tmp_path):
    out = rtklib.spp(*rinex, tmp_path / "spp.pos", MASK, trace=True)
    trace = [
        (_tow(t), prn, np.array(xyz), dts)
        for t, prn, xyz, dts in rtklib.trace_satellites(Path(str(out) + ".trace"))
        if prn <= 32
    ]
    store = build_store(log.subframes)
    ours = []
    for epoch in log.epochs[:40]:
        for m in epoch.measurements:
            if m.gnss == "GPS" and m.signal == 0 and m.sv in store.ephemerides:
                eph = store.ephemerides[m.sv][0]
                t, st = transmission_state(eph, epoch.tow, m.pr)
                ours.append((t, m.sv, st))
    compared = 0
    for t, prn, xyz, dts in trace:
        near = [s for tt, p, s in ours if p == prn and abs(tt - t) < 2e-6]
        if not near:
            continue
        np.testing.assert_allclose(near[0].pos, xyz, atol=2e-3)  # the trace prints mm
        assert near[0].clock * 1e9 == pytest.approx(dts, abs=2e-3)  # and ps
        compared += 1
    assert compared >= 4 * 40


@pytest.mark.parametrize(("iono", "tropo"), [(False, False), (True, False), (True, True)])
def test_each_correction_reproduces_rtklib_spp(fe, rinex, tmp_path, iono, tropo):
    """Our corrected pseudoranges solved by the harness solver land where rnx2rtkp's single-point
    solution does with the same models; each model switched on adds metres of difference if
    its sign or size were wrong."""
    spp = read_pos(rtklib.spp(*rinex, tmp_path / "spp.pos", MASK, iono=iono, tropo=tropo))
    k = match_epochs(fe.tow, spp.tow)
    diffs = []
    for e, j in zip(fe.epochs, k, strict=True):
        if j < 0 or len(e.sats) < 4:
            continue
        pr = [s.pr + (0 if iono else s.iono) + (0 if tropo else s.tropo) for s in e.sats]
        fix = solve_fix([s.pos for s in e.sats], [s.vel for s in e.sats], pr, [0.0] * len(pr))
        assert fix.valid
        d_lat = (math.degrees(fix.lat) - spp.lat[j]) * 111e3
        d_lon = (math.degrees(fix.lon) - spp.lon[j]) * 85e3
        diffs.append((d_lat, d_lon, fix.alt - spp.height[j]))
    diffs = np.array(diffs)
    assert len(diffs) >= 500
    assert np.abs(diffs).max() < 0.03, np.abs(diffs).max(axis=0)


def test_doppler_rate_matches_pseudorange_differences(log):
    """-lambda D against the time difference of the raw pseudoranges (both carry the receiver
    clock drift): agreement to a few cm/s; the opposite sign would miss by 2 |prr|."""
    misses, rates = [], []
    for a, b in zip(log.epochs[:-1], log.epochs[1:], strict=True):
        pa = {m.sv: m for m in a.measurements if m.gnss == "GPS" and m.signal == 0 and m.pr_valid}
        for m in b.measurements:
            if m.gnss == "GPS" and m.signal == 0 and m.pr_valid and m.sv in pa:
                fd = (m.pr - pa[m.sv].pr) / (b.tow - a.tow)
                prr = -0.5 * (m.doppler + pa[m.sv].doppler) * 0.190293672798
                misses.append(prr - fd)
                rates.append(abs(prr))
    assert np.median(np.abs(misses)) < 0.3
    assert np.median(rates) > 100.0


def test_every_observation_used_or_counted(log, fe):
    total = sum(len(e.measurements) for e in log.epochs)
    used = sum(sum(s is not None for s in ch) for ch in fe.plan)
    assert used + sum(fe.drops.values()) == total
    assert fe.drops["no ephemeris"] > 0 and fe.drops["system not used"] > 0
    assert used == 2136  # 4 satellites at 536 epochs, less G23's 2 s without a valid pseudorange


def test_channels_keep_their_prn(fe):
    seen: dict[int, set[int]] = {}
    for ch in fe.plan:
        for k, s in enumerate(ch):
            if s is not None:
                seen.setdefault(s.prn, set()).add(k)
                assert s.elevation >= math.radians(MASK)
    assert all(len(v) == 1 for v in seen.values()), seen
    gap = [k for k, ch in enumerate(fe.plan) if all(s is None or s.prn != 23 for s in ch)]
    assert len(gap) == 8  # G23 leaves and comes back on the same channel


def test_inconsistent_unhealthy_and_stale_ephemerides_refused(log):
    subframes = [s for s in log.subframes if s.gnss == "GPS" and s.signal == 0]
    iode_msb = 1 << 29  # data bit 1 of word 10 of subframe 3: the IODE's most significant bit
    tampered = []
    for s in subframes:
        sid = (s.words[1] >> 8) & 7
        words = list(s.words)
        if sid == 3 and s.sv == 10:
            words[9] ^= iode_msb
        if sid == 1 and s.sv == 23:
            words[2] ^= 1 << 12  # a health bit (word 3 data bit 17)
        tampered.append(type(s)(s.gnss, s.sv, s.signal, tuple(words), s.week))
    store = build_store(tampered)
    assert 10 not in store.ephemerides and store.refused["IODE/IODC mismatch"] >= 1
    assert store.select(23, 408700.0) == (None, "unhealthy")
    eph, why = store.select(27, 408700.0)
    assert eph is not None and why == ""
    assert store.select(27, 410400.0 + 2.1 * 3600) == (None, "outside fit interval")
    assert store.select(5, 408700.0) == (None, "no ephemeris")


def test_damaged_and_truncated_log_names_file_and_epoch(log, tmp_path):
    data = bytearray(UBX.read_bytes())
    hit = log.epochs[200]
    data[hit.offset + 40] ^= 0xFF  # inside epoch 200's RXM-RAWX payload
    cut = log.epochs[-1].offset + 100  # the last RXM-RAWX cut short
    bad = tmp_path / "damaged.ubx"
    bad.write_bytes(bytes(data[:cut]))
    damaged = read_ubx(bad)
    texts = [str(p) for p in damaged.problems]
    assert len(texts) == 2, texts
    previous = f"tow {log.epochs[199].tow:.3f}"
    assert str(bad) in texts[0] and "checksum" in texts[0] and previous in texts[0]
    assert "truncated" in texts[1] and f"tow {log.epochs[-2].tow:.3f}" in texts[1]
    assert len(damaged.epochs) == 534  # only the two damaged epochs are lost
    kept = {e.tow for e in damaged.epochs}
    assert hit.tow not in kept and log.epochs[201].tow in kept
    fe = front_end(bad, MASK)
    assert len(fe.epochs) == 534 and any("checksum" in line for line in fe.report())


def test_pos_reader_names_file_and_line(tmp_path):
    p = tmp_path / "bad.pos"
    p.write_text("% header\n2381 408639.750 40.0 -105.0 1600.0 1 5\n2381 408640.0 40.0 oops\n")
    with pytest.raises(ValueError, match=r"bad.pos:3"):
        read_pos(p)


def test_causal_use_waits_for_each_ephemeris(log):
    """In real time an ephemeris is usable only once its three subframes are in: G10, G23 and
    G32 complete 26 s into the log, G27 only at 116 s, so a four-satellite fix starts there."""
    store = build_store(log.subframes)
    t0 = log.epochs[0].tow
    done = {p: e[0].received_tow - t0 for p, e in store.ephemerides.items()}
    assert done == pytest.approx({10: 26.25, 23: 26.25, 32: 26.25, 27: 116.25}, abs=0.01)
    assert store.select(27, t0 + 100.0, causal=True) == (None, "ephemeris not yet received")
    assert store.select(27, t0 + 100.0)[0] is not None
    fe = front_end(UBX, MASK, causal=True, systems=("GPS",))
    assert fe.epochs[0].tow == pytest.approx(t0 + 116.25, abs=0.01) and len(fe.epochs) == 71
    assert fe.drops["ephemeris not yet received"] > 0
    total = sum(len(e.measurements) for e in log.epochs)
    used = sum(sum(s is not None for s in ch) for ch in fe.plan)
    assert used + sum(fe.drops.values()) == total


def test_dual_frequency_codes_reproduce_rtklib_iono_free_spp(rinex, tmp_path):
    """With the ionosphere from the two codes alone (no smoothing), the corrected GPS L1 C/A
    ranges are the L1/L2C ionosphere-free combination with the broadcast clock: rnx2rtkp's
    dual-frequency single point solution (`pos1-ionoopt=dual-freq`, which applies no T_GD)
    lands within millimetres of ours. Subtracting T_GD on top of the measured delay, or keeping
    Klobuchar, would put metres between them."""
    fe = front_end(UBX, MASK, systems=("GPS",), iono="dual", smoothing=False)
    assert {s.iono_model for e in fe.epochs for s in e.sats} == {"dual code"}
    spp = read_pos(rtklib.spp(*rinex, tmp_path / "spp.pos", MASK, dual=True))
    k = match_epochs(fe.tow, spp.tow)
    diffs = []
    for e, j in zip(fe.epochs, k, strict=True):
        if j < 0 or len(e.sats) < 4:
            continue
        pr = [s.pr for s in e.sats]
        fix = solve_fix([s.pos for s in e.sats], [s.vel for s in e.sats], pr, [0.0] * len(pr))
        d_lat = (math.degrees(fix.lat) - spp.lat[j]) * 111e3
        d_lon = (math.degrees(fix.lon) - spp.lon[j]) * 85e3
        diffs.append((d_lat, d_lon, fix.alt - spp.height[j]))
    diffs = np.array(diffs)
    assert len(diffs) >= 500
    assert (np.abs(diffs).max(axis=0) < [0.01, 0.01, 0.03]).all(), np.abs(diffs).max(axis=0)
    # The measured delay with T_GD taken out is positive and metres, as an ionosphere is.
    delays = np.array([s.iono for e in fe.epochs for s in e.sats])
    assert 0.0 < np.median(delays) < 20.0
