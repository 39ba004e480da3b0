"""Galileo in the raw-GNSS front end: the I/NAV page and its CRC against an encoder written here
from the ICD, the real log's ephemerides, the orbits and corrections against RTKLIB fed with our
decoded records, the two-system least squares, and the GPS-only front end kept as it was."""

from __future__ import annotations

import math
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest

from harness.geodesy import rotate_z
from harness.gnss.constants import OMEGA_E, C
from harness.gnss.least_squares import solve_fix
from harness.gnss_raw import rtklib
from harness.gnss_raw.channels import plan_channels
from harness.gnss_raw.drops import DropCounter
from harness.gnss_raw.ephemeris import build_store
from harness.gnss_raw.galileo_ephemeris import VALIDITY_S
from harness.gnss_raw.gps_time import WEEK_S
from harness.gnss_raw.inav import (
    InavError,
    Word1,
    Word2,
    Word3,
    Word4,
    Word5,
    crc24q,
    decode_word,
    nominal_word,
)
from harness.gnss_raw.observations import SYSTEM_INDEX, EpochMeasurements, SatMeasurement
from harness.gnss_raw.orbit import transmission_state
from harness.gnss_raw.pipeline import front_end
from harness.gnss_raw.reference import GPS_EPOCH, match_epochs, read_pos
from harness.gnss_raw.ubx_log import Subframe, read_ubx

ROOT = Path(__file__).resolve().parents[2]
UBX = ROOT / "data" / "walk_0827" / "gnss_1730.ubx"
MASK = 15.0
PI = 3.1415926535898  # the ICD's pi

# ---------------------------------------------------------------------------------------------
# An I/NAV encoder written from the ICD's tables (section 4.3.5), independent of harness.inav:
# (name, bits, signed, scale) in the order of each word type, after the 6-bit type.
LAYOUT = {
    1: [("iodnav", 10, 0, 1), ("toe", 14, 0, 60), ("m0", 32, 1, 2**-31 * PI),
        ("e", 32, 0, 2**-33), ("sqrt_a", 32, 0, 2**-19), ("_", 2, 0, 1)],
    2: [("iodnav", 10, 0, 1), ("omega0", 32, 1, 2**-31 * PI), ("i0", 32, 1, 2**-31 * PI),
        ("omega", 32, 1, 2**-31 * PI), ("idot", 14, 1, 2**-43 * PI), ("_", 2, 0, 1)],
    3: [("iodnav", 10, 0, 1), ("omega_dot", 24, 1, 2**-43 * PI), ("delta_n", 16, 1, 2**-43 * PI),
        ("cuc", 16, 1, 2**-29), ("cus", 16, 1, 2**-29), ("crc", 16, 1, 2**-5),
        ("crs", 16, 1, 2**-5), ("sisa", 8, 0, 1)],
    4: [("iodnav", 10, 0, 1), ("svid", 6, 0, 1), ("cic", 16, 1, 2**-29), ("cis", 16, 1, 2**-29),
        ("toc", 14, 0, 60), ("af0", 31, 1, 2**-34), ("af1", 21, 1, 2**-46),
        ("af2", 6, 1, 2**-59), ("_", 2, 0, 1)],
    5: [("ai0", 11, 0, 2**-2), ("ai1", 11, 1, 2**-8), ("ai2", 14, 1, 2**-15), ("r1", 1, 0, 1),
        ("r2", 1, 0, 1), ("r3", 1, 0, 1), ("r4", 1, 0, 1), ("r5", 1, 0, 1),
        ("bgd_e1_e5a", 10, 1, 2**-32), ("bgd_e1_e5b", 10, 1, 2**-32), ("e5b_hs", 2, 0, 1),
        ("e1b_hs", 2, 0, 1), ("e5b_dvs", 1, 0, 1), ("e1b_dvs", 1, 0, 1), ("wn", 12, 0, 1),
        ("tow", 20, 0, 1), ("_", 23, 0, 1)],
}  # fmt: skip


def bit_crc24q(bits: list[int]) -> int:
    """CRC-24Q by long division, one bit at a time (generator 0x1864CFB)."""
    reg = 0
    for b in bits + [0] * 24:
        reg = (reg << 1) | b
        if reg >> 24:
            reg ^= 0x1864CFB
    return reg


def to_bits(value: int, n: int) -> list[int]:
    return [(value >> (n - 1 - i)) & 1 for i in range(n)]


def encode_word(word_type: int, raw: dict[str, int]) -> list[int]:
    """The 128 data bits of a word from raw (integer) field values."""
    bits = to_bits(word_type, 6)
    for name, n, signed, _ in LAYOUT[word_type]:
        v = raw.get(name, 0)
        assert -(1 << (n - 1)) <= v < (1 << (n - 1)) if signed else 0 <= v < (1 << n)
        bits += to_bits(v & ((1 << n) - 1), n)
    assert len(bits) == 128
    return bits


def encode_page(data: list[int], page_type: int = 0, sar: int = 0x2AAAAA) -> tuple[int, ...]:
    """The receiver's eight words of a page carrying the 128 data bits `data`."""
    even = [0, page_type] + data[:112]
    odd = [1, page_type] + data[112:] + to_bits(0x5A5A5A5A5A, 40) + to_bits(sar, 22) + [0, 0]
    crc = bit_crc24q([0, 0, 0, 0] + even + odd)  # 4 pad bits: 200 bits, as the ICD computes it
    even += [0] * 6 + [0] * 8  # tail, then u-blox's 8 bits to fill four words
    odd += to_bits(crc, 24) + [0] * 8 + [0] * 6 + [0] * 8
    words = []
    for part in (even, odd):
        for k in range(4):
            words.append(int("".join(map(str, part[32 * k : 32 * k + 32])), 2))
    return tuple(words)


def expected(word_type: int, raw: dict[str, int]) -> dict[str, float]:
    fields = [(name, scale) for name, _, _, scale in LAYOUT[word_type] if name != "_"]
    return {name: raw.get(name, 0) * scale for name, scale in fields}


RAW = {
    1: {"iodnav": 1023, "toe": 6789, "m0": -(2**31) + 12345, "e": 2**31 + 7, "sqrt_a": 2**31 + 99},
    2: {"iodnav": 17, "omega0": 2**31 - 1, "i0": 1_000_000_001, "omega": -3, "idot": -8191},
    3: {"iodnav": 513, "omega_dot": -(2**23), "delta_n": 12345, "cuc": -1, "cus": 32767,
        "crc": -32768, "crs": 1234, "sisa": 107},
    4: {"iodnav": 600, "svid": 36, "cic": -17, "cis": 4242, "toc": 16383, "af0": -(2**30) + 5,
        "af1": 2**20 - 1, "af2": -32},
    5: {"ai0": 2047, "ai1": -1024, "ai2": 8191, "r2": 1, "r5": 1, "bgd_e1_e5a": -512,
        "bgd_e1_e5b": 511, "e5b_hs": 3, "e1b_hs": 1, "e5b_dvs": 1, "e1b_dvs": 0, "wn": 4095,
        "tow": 604799},
}  # fmt: skip


def test_crc24q_known_vector_and_bitwise_division():
    assert crc24q(b"123456789") == 0xCDE703  # the CRC-24Q check value
    rng = np.random.default_rng(7)
    for n in (1, 3, 25, 64):
        data = bytes(rng.integers(0, 256, n, dtype=np.uint8))
        bits = [b for byte in data for b in to_bits(byte, 8)]
        assert crc24q(data) == bit_crc24q(bits)


@pytest.mark.parametrize("word_type", [1, 2, 3, 4, 5])
def test_synthetic_page_decoded_field_by_field(word_type):
    raw = RAW[word_type]
    word = nominal_word(encode_page(encode_word(word_type, raw)))
    fields = decode_word(word)
    assert type(fields) is (Word1, Word2, Word3, Word4, Word5)[word_type - 1]
    want = expected(word_type, raw)
    if word_type == 5:
        assert fields.regions == tuple(int(want.pop(f"r{k}")) for k in range(1, 6))
    for name, value in want.items():
        assert getattr(fields, name) == value, name  # exact: the scales are powers of two


def test_other_word_types_and_alert_pages_are_not_read():
    other = to_bits(6, 6) + [1] * 122  # word type 6 (GST-UTC): not used here
    assert decode_word(nominal_word(encode_page(other))) is None
    alert = encode_page(encode_word(1, RAW[1]), page_type=1)
    assert nominal_word(alert) is None


def test_a_flipped_bit_is_refused_by_the_crc():
    words = encode_page(encode_word(4, RAW[4]))
    assert nominal_word(words) is not None
    for word, bit in ((0, 20), (2, 3), (4, 29), (5, 0), (6, 31), (6, 10)):  # data, SAR, CRC
        bad = list(words)
        bad[word] ^= 1 << bit
        with pytest.raises(InavError, match="CRC mismatch") as err:
            nominal_word(tuple(bad))
        assert err.value.reason == "CRC mismatch" and isinstance(err.value, ValueError)
    swapped = words[4:] + words[:4]
    with pytest.raises(InavError, match="out of order"):
        nominal_word(swapped)
    with pytest.raises(InavError, match="not 8 words"):
        nominal_word(words[:7])


# ---------------------------------------------------------------------------------------------
# The real log.


@pytest.fixture(scope="module")
def log():
    return read_ubx(UBX)


@pytest.fixture(scope="module")
def store(log):
    return build_store(log.subframes)


@pytest.fixture(scope="module")
def fe():
    # Klobuchar: RTKLIB's model in the comparisons below (the dual-frequency ionosphere is
    # tested in test_gnss_raw_iono.py).
    return front_end(UBX, MASK, iono="klobuchar")


def test_galileo_is_paired_with_e5a_on_the_walk(log):
    """The walk's receiver tracks Galileo E1 C, E5a Q and E6 B (sigIds 0, 4, 8), no E5b: with
    `--iono auto` every Galileo channel measurement has a dual-frequency (E1/E5a) delay."""
    signals = {m.signal for e in log.epochs for m in e.measurements if m.gnss == "Galileo"}
    assert signals == {0, 4, 8}
    auto = front_end(UBX, MASK)
    on = [s for ch in auto.plan for s in ch if s is not None and s.system == "Galileo"]
    assert {s.iono_model for s in on} == {"dual", "dual code"}
    assert sum(s.iono_model == "dual" for s in on) > 0.8 * len(on)
    assert any(line.startswith("ionosphere Galileo: dual-frequency") for line in auto.report())


def test_real_log_gives_consistent_galileo_ephemerides(log, store):
    assert {7, 26, 29, 33} <= set(store.galileo)
    assert sorted(store.galileo) == [7, 8, 13, 14, 26, 29, 33]
    pages = [s for s in log.subframes if s.gnss == "Galileo" and s.signal == 1]
    assert len(pages) == 396 and not any(r.startswith("Galileo page") for r in store.refused)
    for prn, sets in store.galileo.items():
        for e in sets:
            assert e.w1.iodnav == e.w2.iodnav == e.w3.iodnav == e.w4.iodnav
            assert e.w4.svid == prn and e.w4.toc == e.toe and e.toe % 600 == 0
            assert e.week == 2381 - 1024 and e.gps_week == 2381 and e.w5.wn == 1357
            assert abs(e.w5.tow - log.epochs[0].tow) < 150.0  # word 5's GST is the log's time
            if prn == 14:  # left in an eccentric, lower orbit by its launch (2014)
                assert 5280.0 < e.w1.sqrt_a < 5300.0 and 0.15 < e.w1.e < 0.17
                assert math.degrees(e.w2.i0) == pytest.approx(49.5, abs=1.0)
            else:  # the nominal 29600 km circular orbit at 56 deg
                assert 5440.0 < e.w1.sqrt_a < 5441.0 and e.w1.e < 0.001
                assert math.degrees(e.w2.i0) == pytest.approx(56.0, abs=1.5)
    # E26 changed IODnav 44 -> 45 in the log's first minute: its first words (of 44) never
    # completed a set, and the set kept is 45's.
    assert [e.iodnav for e in store.galileo[26]] == [45]
    assert store.refused["Galileo: words of an IODnav that completed no set"] >= 2
    # E14 (an eccentric-orbit satellite) broadcasts E1-B "out of service".
    assert store.galileo[14][0].w5.e1b_hs == 1
    assert store.select(14, 408700.0, system="Galileo") == (None, "unhealthy")
    eph, why = store.select(7, 408700.0, system="Galileo")
    assert why == "" and eph.prn == 7 and eph.system == "Galileo"
    late = eph.toe + VALIDITY_S + 1.0
    assert store.select(7, late, system="Galileo") == (None, "outside fit interval")
    assert store.select(5, 408700.0, system="Galileo") == (None, "no ephemeris")
    assert store.select(7, 408700.0) == (None, "no ephemeris")  # G07: GPS is the default


def _reencode(sf: Subframe, change) -> Subframe:
    """`sf` with its data word changed by `change` (a function of the 128 bits), CRC redone."""
    even = [(sf.words[k // 32] >> (31 - k % 32)) & 1 for k in range(128)]
    odd = [(sf.words[4 + k // 32] >> (31 - k % 32)) & 1 for k in range(128)]
    data = change(even[2:114] + odd[2:18])
    words = encode_page(data, sar=int("".join(map(str, odd[58:80])), 2))
    return Subframe(sf.gnss, sf.sv, sf.signal, words, sf.week, sf.tow)


def test_inconsistent_and_corrupted_pages_refused(log):
    def iodnav_bit(data):
        return data[:6] + [1 - data[6]] + data[7:]

    tampered, flipped = [], 0
    for s in log.subframes:
        if s.gnss == "Galileo" and s.signal == 1 and s.sv == 7:
            kind = (s.words[0] >> 24) & 0x3F
            if kind == 3:
                s = _reencode(s, iodnav_bit)  # every word 3 of E07 now from another IODnav
            elif kind == 1 and not flipped:
                s = Subframe(s.gnss, s.sv, s.signal, (s.words[0] ^ 1 << 5, *s.words[1:]), s.week)
                flipped += 1
        tampered.append(s)
    store = build_store(tampered)
    assert 7 not in store.galileo and 26 in store.galileo
    assert store.refused["Galileo page: CRC mismatch"] == 1
    assert store.refused["Galileo: words of an IODnav that completed no set"] >= 4


def _tow(text: str) -> float:
    t = (datetime.strptime(text, "%Y/%m/%d %H:%M:%S.%f") - GPS_EPOCH).total_seconds()
    return t % WEEK_S


@pytest.fixture(scope="module")
def rtklib_run(store, tmp_path_factory):
    """rnx2rtkp GPS + Galileo on convbin's observations and the mixed navigation file."""
    if not rtklib.available():
        pytest.fail("RTKLIB (convbin, rnx2rtkp) not found: apt-get install rtklib (.ci/run does)")
    tmp = tmp_path_factory.mktemp("rinex_galileo")
    obs, nav = rtklib.to_rinex(UBX, tmp)
    mixed = rtklib.mixed_nav(nav, store, tmp / "mixed.nav")
    out = rtklib.spp(obs, mixed, tmp / "spp.pos", MASK, trace=True, systems=("GPS", "Galileo"))
    return out, Path(str(out) + ".trace")


def test_galileo_satellites_at_transmission_equal_rtklib(log, store, rtklib_run):
    """Our Galileo orbit and clock (mu, F, the week and time scale) against RTKLIB's own on the
    same broadcast sets: the trace prints mm and ps."""
    trace = []
    for t, sat, xyz, dts in rtklib.trace_satellites(rtklib_run[1]):
        system, prn = rtklib.satellite(sat)
        if system == "Galileo":
            trace.append((_tow(t), prn, np.array(xyz), dts))
    ours = []
    for epoch in log.epochs[:40]:
        for m in epoch.measurements:
            if m.gnss == "Galileo" and m.signal == 0 and m.sv in store.galileo:
                t, st = transmission_state(store.galileo[m.sv][0], epoch.tow, m.pr)
                ours.append((t, m.sv, st))
    compared = set()
    for t, prn, xyz, dts in trace:
        near = [s for tt, p, s in ours if p == prn and abs(tt - t) < 2e-6]
        if not near:
            continue
        np.testing.assert_allclose(near[0].pos, xyz, atol=3e-3)
        assert near[0].clock * 1e9 == pytest.approx(dts, abs=2e-3)
        compared.add((prn, round(t, 1)))
    assert {p for p, _ in compared} == {7, 8, 13, 14, 26, 29, 33} and len(compared) >= 6 * 40


def test_galileo_corrections_reproduce_rtklib_spp(fe, rtklib_run):
    """The front end's corrected GPS + Galileo pseudoranges, solved with the two-clock least
    squares and RTKLIB's own weights (its trace's sigmas), land where rnx2rtkp's GPS + Galileo
    single-point solution does: clocks, BGD, ionosphere, troposphere, light time and the
    inter-system bias all agree to the trace's rounding."""
    spp = read_pos(rtklib_run[0])
    sigmas = rtklib.trace_sigmas(rtklib_run[1])
    times = sorted(sigmas, key=_tow)
    sigma_tow = np.array([_tow(t) for t in times])
    k = match_epochs(fe.tow, spp.tow)
    diffs, isb = [], []
    for e, j in zip(fe.epochs, k, strict=True):
        if j < 0:
            continue
        sats = [s for s in e.sats if s.elevation >= math.radians(MASK)]
        sig = sigmas[times[int(np.argmin(np.abs(sigma_tow - e.tow)))]]
        gal = rtklib.GALILEO_FIRST_SAT - 1
        numbers = [s.prn if s.system == "GPS" else gal + s.prn for s in sats]
        assert set(numbers) == set(sig), (e.tow, numbers, sig)  # the same satellites
        fix = solve_fix(
            [s.pos for s in sats],
            [s.vel for s in sats],
            [s.pr for s in sats],
            [s.prr for s in sats],
            sigma_pr=[sig[n] for n in numbers],
            system=[SYSTEM_INDEX[s.system] for s in sats],
        )
        assert fix.valid and set(fix.system_offsets) == {1}
        isb.append(fix.system_offsets[1])
        d_lat = (math.degrees(fix.lat) - spp.lat[j]) * 111e3
        d_lon = (math.degrees(fix.lon) - spp.lon[j]) * 85e3
        diffs.append((d_lat, d_lon, fix.alt - spp.height[j]))
    diffs = np.array(diffs)
    assert len(diffs) >= 530 and (spp.n_sats >= 8).all()
    assert np.abs(diffs).max() < 0.03, np.abs(diffs).max(axis=0)
    assert abs(np.mean(isb)) < 2.0  # this receiver's Galileo-GPS offset is small


def test_galileo_records_read_back_as_written(store, tmp_path):
    nav = tmp_path / "gps.nav"
    nav.write_text(
        f"{'3.04':>9s}{'':11s}{'N: GNSS NAV DATA':20s}{'M: Mixed':20s}RINEX VERSION / TYPE\n"
    )
    mixed = rtklib.mixed_nav(nav, store, tmp_path / "mixed.nav").read_text().splitlines()
    assert sum(line.startswith("E") for line in mixed) == 7
    i = next(k for k, line in enumerate(mixed) if line.startswith("E14"))
    e = store.galileo[14][0]
    values = [float(mixed[i][23 + 19 * c : 42 + 19 * c]) for c in range(3)]
    for line in mixed[i + 1 : i + 8]:
        values += [float(line[4 + 19 * c : 23 + 19 * c]) for c in range(4)]
    assert values[0] == pytest.approx(e.w4.af0, rel=1e-12) and values[3] == e.iodnav
    assert values[6] == pytest.approx(e.w1.m0, rel=1e-12) and values[11] == e.toe
    assert values[20] == rtklib.DATA_SOURCES_INAV_E1B == 513 and values[21] == 2381
    assert values[23] == pytest.approx(3.12)  # SISA index 107
    assert values[24] == 0x82 == 130  # E1-B HS 1 (bits 1-2), E5b HS 1 (bits 7-8)
    assert values[26] == pytest.approx(e.w5.bgd_e1_e5b, rel=1e-12)
    assert mixed[i].startswith("E14 2025 08 28 17 20 00")  # toc 408000 s of week 2381 (GPS)


# ---------------------------------------------------------------------------------------------
# The two-system least squares.


def _synthetic(n_gps: int, n_gal: int, isb: float, seed: int = 3):
    """Satellites around a receiver and their pseudoranges in solve_fix's model: Earth rotation
    over the light time, receiver clock b, Galileo ranges longer by `isb`."""
    rng = np.random.default_rng(seed)
    r = np.array([-1276965.0, -4717231.0, 4087230.0])
    up = r / np.linalg.norm(r)
    sats, kinds = [], []
    for k in range(n_gps + n_gal):
        d = rng.normal(size=3)
        d = d - min(d @ up, 0.0) * up * 1.5 + 0.5 * up
        d /= np.linalg.norm(d)
        radius = 26.56e6 if k < n_gps else 29.6e6
        t = -(r @ d) + math.sqrt((r @ d) ** 2 - r @ r + radius**2)  # where the ray meets it
        sats.append(r + t * d)
        kinds.append(0 if k < n_gps else 1)
    sats, kinds = np.array(sats), np.array(kinds)
    pr = []
    for s in sats:
        tau = np.linalg.norm(s - r) / C
        for _ in range(3):
            tau = np.linalg.norm(rotate_z(s, OMEGA_E * tau) - r) / C
        pr.append(tau * C)
    clock = 1.2345e4
    pr = np.array(pr) + clock + isb * kinds
    vel = rng.normal(size=sats.shape) * 3000.0
    return r, sats, vel, pr, np.zeros(len(pr)), kinds, clock


def test_two_system_least_squares_recovers_the_inter_system_bias():
    r, sats, vel, pr, prr, kinds, clock = _synthetic(4, 5, isb=7.5)
    fix = solve_fix(sats, vel, pr, prr, system=kinds)
    assert fix.valid and fix.n_sats == 9
    np.testing.assert_allclose(fix.position, r, atol=1e-4)
    assert fix.clock_bias == pytest.approx(clock, abs=1e-4)
    assert fix.system_offsets == {1: pytest.approx(7.5, abs=1e-4)}
    assert fix.residual_rms < 1e-4 and fix.gdop > fix.pdop > fix.hdop > 0
    one_clock = solve_fix(sats, vel, pr, prr)  # the bias left in: the fix is pulled off
    assert np.linalg.norm(one_clock.position - r) > 1.0 and one_clock.residual_rms > 1.0
    # Four GPS and one Galileo satellite: five unknowns, just determined; four in all: too few.
    five = solve_fix(sats[:5], vel[:5], pr[:5], prr[:5], system=kinds[:5])
    assert five.valid and five.system_offsets[1] == pytest.approx(7.5, abs=1e-4)
    assert not solve_fix(sats[3:7], vel[3:7], pr[3:7], prr[3:7], system=kinds[3:7]).valid
    assert not solve_fix(sats, vel, pr, prr, system=kinds.astype(float)).valid  # not indices


def test_one_system_least_squares_is_the_default_solution():
    r, sats, vel, pr, prr, kinds, _ = _synthetic(7, 0, isb=0.0)
    pr = pr + np.random.default_rng(5).normal(size=len(pr)) * 3.0
    default = solve_fix(sats, vel, pr, prr)
    for system in ([0] * 7, [1] * 7):  # GPS only, or Galileo only: its clock is the clock
        same = solve_fix(sats, vel, pr, prr, system=system)
        assert same.system_offsets == {} == default.system_offsets
        for name, value in vars(default).items():
            assert np.array_equal(getattr(same, name), value), name


# ---------------------------------------------------------------------------------------------
# Channels and the whole front end.


def test_gps_and_galileo_of_the_same_number_get_their_own_channels():
    z = np.zeros(3)

    def sat(prn: int, el_deg: float, system: str) -> SatMeasurement:
        return SatMeasurement(prn, 2e7, 0.0, z, z, math.radians(el_deg), 0.0, 0, 0, 0, system)

    sats = (sat(7, 40.0, "GPS"), sat(7, 60.0, "Galileo"), sat(36, 30.0, "Galileo"))
    drops = DropCounter()
    plan = plan_channels([EpochMeasurements(2381, 0.0, sats)], math.radians(MASK), drops)
    on = [(s.system, s.prn) for s in plan[0] if s is not None]
    assert sorted(on) == [("GPS", 7), ("Galileo", 7), ("Galileo", 36)] and not drops
    with pytest.raises(ValueError, match="outside 1..36"):
        plan_channels([EpochMeasurements(2381, 0.0, (sat(37, 30.0, "Galileo"),))], 0.2, drops)


def test_front_end_puts_galileo_on_the_channels_and_counts_the_rest(log, fe):
    total = sum(len(e.measurements) for e in log.epochs)
    used = sum(sum(s is not None for s in ch) for ch in fe.plan)
    assert used + sum(fe.drops.values()) == total
    on = {(s.system, s.prn) for ch in fe.plan for s in ch if s is not None}
    assert {p for sys_, p in on if sys_ == "Galileo"} == {7, 8, 13, 26, 29, 33}
    assert {p for sys_, p in on if sys_ == "GPS"} == {10, 23, 27, 32}
    e14 = sum(
        1
        for e in log.epochs
        for m in e.measurements
        if (m.gnss, m.sv, m.signal) == ("Galileo", 14, 0)
    )
    assert fe.drops["unhealthy"] == e14 == 349  # E14 refused for its health, every epoch
    assert min(sum(s is not None for s in ch) for ch in fe.plan) >= 8
    report = "\n".join(fe.report())
    assert "G10 x1, G23 x1, G27 x1, G32 x1, E07 x1, E08 x1, E13 x1, E14 x1" in report
    # Every epoch's geometry fix solves the Galileo offset: SBAS and BeiDou stay dropped.
    assert fe.drops["system not used"] > 0 and fe.drops["signal not used"] > 0
    assert all(s.sat_id[0] in "GE" for ch in fe.plan for s in ch if s is not None)


def test_gps_only_front_end_is_the_one_before_galileo(log):
    """systems=("GPS",) is the earlier front end: the same figures as its tests and no
    Galileo anywhere (the two-system one changes GPS measurements by mm only, through the
    geometry's position)."""
    gps = front_end(UBX, MASK, systems=("GPS",))
    assert gps.systems == ("GPS",) and not gps.store.galileo
    assert sum(sum(s is not None for s in ch) for ch in gps.plan) == 2136
    assert all(s.system == "GPS" for e in gps.epochs for s in e.sats)
    assert "ephemerides: G10 x1, G23 x1, G27 x1, G32 x1" in gps.report()
    assert not any("Galileo" in line for line in gps.report())
    with pytest.raises(ValueError, match="choose from"):
        front_end(UBX, MASK, systems=("GLONASS",))


def test_causal_galileo_waits_for_each_set(log):
    """In real time a Galileo set is usable once its words 1-5 are in: E07 and E29 26 s into
    the log, the others later; the first epoch with four satellites of one system or five in
    all comes then."""
    store = build_store(log.subframes)
    t0 = log.epochs[0].tow
    done = {p: e[0].received_tow - t0 for p, e in store.galileo.items()}
    assert done[7] == pytest.approx(25.25, abs=0.01) and done[29] == pytest.approx(25.25, abs=0.01)
    assert max(done.values()) < 90.0
    assert store.select(26, t0 + 20.0, causal=True, system="Galileo") == (
        None,
        "ephemeris not yet received",
    )
    fe = front_end(UBX, MASK, causal=True)
    assert fe.epochs[0].tow == pytest.approx(t0 + 26.25, abs=0.01)
    total = sum(len(e.measurements) for e in log.epochs)
    used = sum(sum(s is not None for s in ch) for ch in fe.plan)
    assert used + sum(fe.drops.values()) == total
