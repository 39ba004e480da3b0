"""The dual-frequency ionosphere of the raw front end: each formula against a published or
hand-computed value, the carrier smoothing on a synthetic arc, the arc rules, the satellite
group delay in the combination, and the fallback to Klobuchar."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from harness.gnss.constants import C
from harness.gnss_raw.drops import DropCounter
from harness.gnss_raw.dual_frequency import (
    E5A,
    E5B,
    F_E5A,
    F_E5B,
    F_L1,
    F_L2,
    L2C,
    SLIP_M,
    CarrierPair,
    Smoother,
    carrier_delay,
    code_delay,
    gamma,
    group_delay_term,
)
from harness.gnss_raw.observations import correct_epoch, second_codes
from harness.gnss_raw.orbit import l1_clock
from harness.gnss_raw.ubx_log import RawEpoch, RawMeasurement

LAMBDA1, LAMBDA2 = C / F_L1, C / F_L2


def test_gammas_are_the_frequency_ratios_squared():
    # GPS: f1 = 154 f0, f2 = 120 f0 (IS-GPS-200 3.3.1.1): gamma = (77/60)^2 = 1.646944...
    assert gamma(F_L1, F_L2) == pytest.approx((77 / 60) ** 2, rel=1e-15)
    assert gamma(F_L1, F_L2) == pytest.approx(1.6469444, abs=1e-7)
    # Galileo: E1 154, E5b 118, E5a 115 times 10.23 MHz (OS SIS ICD 2.3).
    assert gamma(F_L1, F_E5B) == pytest.approx((154 / 118) ** 2, rel=1e-15)  # 1.70325
    assert gamma(F_L1, F_E5A) == pytest.approx((154 / 115) ** 2, rel=1e-15)  # 1.79327
    assert (E5B.frequency, E5A.frequency, L2C.frequency) == (F_E5B, F_E5A, F_L2)


def test_code_delay_is_1_546_times_the_code_difference_for_gps():
    g = gamma(F_L1, F_L2)
    assert 1.0 / (g - 1.0) == pytest.approx(1.5457, abs=1e-4)
    # L1 delay 5 m: L2 is delayed gamma times more; the codes differ by 3.2347 m.
    rho = 21_000_000.0
    p1, p2 = rho + 5.0, rho + g * 5.0
    assert p2 - p1 == pytest.approx(3.23472, abs=1e-5)
    assert code_delay(p1, p2, g) == pytest.approx(5.0, abs=1e-6)
    assert code_delay(rho + 2.0, rho, g) == pytest.approx(-2.0 * 1.54574, abs=1e-4)  # sign


def test_carrier_delay_has_the_opposite_sign_and_metres_per_wavelength():
    # The carrier is advanced by the delay: L_i = rho - I_i + A_i (metres), phi = L / lambda.
    g = gamma(F_L1, F_L2)
    rho, i1 = 21_000_000.0, 4.0
    phi1 = (rho - i1) / LAMBDA1 + 1234.0  # ambiguities: whole cycles
    phi2 = (rho - g * i1) / LAMBDA2 - 567.0
    offset = (1234.0 * LAMBDA1 + 567.0 * LAMBDA2) / (g - 1.0)
    assert carrier_delay(phi1, phi2, F_L1, F_L2) == pytest.approx(i1 + offset, abs=1e-6)
    # A one-cycle slip on L1 moves it by lambda1 / (gamma - 1) = 0.294 m, on L2 by 0.377 m:
    # both above the slip test's threshold.
    jump1 = carrier_delay(phi1 + 1, phi2, F_L1, F_L2) - carrier_delay(phi1, phi2, F_L1, F_L2)
    jump2 = carrier_delay(phi1, phi2 + 1, F_L1, F_L2) - carrier_delay(phi1, phi2, F_L1, F_L2)
    assert jump1 == pytest.approx(0.29414, abs=1e-5) and jump2 == pytest.approx(-0.37748, abs=1e-5)
    assert min(abs(jump1), abs(jump2)) > SLIP_M


def _arc(n, i_true, code_sd, rng, dt=0.25, ambiguity=(1234.0, -567.0)):
    """Synthetic pairs: the codes with white noise, the carriers exact (cycles)."""
    g = gamma(F_L1, F_L2)
    rho = 21_000_000.0 + 300.0 * np.arange(n) * dt
    pairs = []
    for k in range(n):
        p1 = rho[k] + i_true[k] + rng.normal(0, code_sd)
        p2 = rho[k] + g * i_true[k] + rng.normal(0, code_sd)
        phi1 = (rho[k] - i_true[k]) / LAMBDA1 + ambiguity[0]
        phi2 = (rho[k] - g * i_true[k]) / LAMBDA2 + ambiguity[1]
        il = carrier_delay(phi1, phi2, F_L1, F_L2)
        pairs.append(CarrierPair(k * dt, code_delay(p1, p2, g), il, (1000 + 250 * k,) * 2))
    return pairs


def test_smoothing_recovers_a_known_delay_from_noisy_codes():
    rng = np.random.default_rng(7)
    n = 400
    i_true = 5.0 + 0.004 * np.arange(n) * 0.25  # 5 m rising 4 mm/s
    sm = Smoother()
    out = [sm.update(("GPS", 10), p) for p in _arc(n, i_true, 0.5, rng)]
    est = np.array([d for d, _ in out])
    raw = np.array([p.code for p in _arc(n, i_true, 0.5, np.random.default_rng(7))])
    assert [a for _, a in out] == list(range(1, n + 1))  # one arc
    assert not sm.restarts
    # The code delay alone scatters 1.546 sqrt(2) 0.5 = 1.09 m; levelled over the arc, the
    # error falls as 1 / sqrt(k): under 0.2 m after 100 epochs, and it follows the trend.
    assert np.std(raw - i_true) == pytest.approx(1.09, rel=0.1)
    assert np.abs(est[100:] - i_true[100:]).max() < 0.2
    assert abs(est[-1] - i_true[-1]) < 0.1
    # The levelled delay is the carrier's plus the mean code-minus-carrier offset (hand).
    pairs = _arc(n, i_true, 0.5, np.random.default_rng(7))
    hand = pairs[9].carrier + np.mean([p.code - p.carrier for p in pairs[:10]])
    assert est[9] == pytest.approx(hand, abs=1e-9)


def test_a_cycle_slip_restarts_the_smoothing():
    rng = np.random.default_rng(3)
    n = 200
    pairs = _arc(n, np.full(n, 6.0), 0.5, rng)
    slipped = [
        p if k < 120 else CarrierPair(p.tow, p.code, p.carrier + LAMBDA1 / 0.6469, p.locktimes)
        for k, p in enumerate(pairs)
    ]  # one cycle on L1 from epoch 120: the carrier delay jumps 0.29 m
    sm = Smoother()
    out = [sm.update(("GPS", 10), p) for p in slipped]
    arcs = [a for _, a in out]
    assert arcs[119] == 120 and arcs[120] == 1 and arcs[-1] == n - 120
    assert sm.restarts == {"carrier jump": 1}
    # The new arc starts at the code delay: the slip does not leak into the estimate.
    assert out[120][0] == pytest.approx(slipped[120].code, abs=1e-9)
    assert abs(out[-1][0] - 6.0) < 0.25


@pytest.mark.parametrize(
    ("change", "why"),
    [
        ({"locktimes": (100, 100_000)}, "loss of lock"),  # lock time fell (reset)
        ({"slip": True}, "loss of lock"),  # RINEX LLI bit 0
        ({"sub_half": (True, False)}, "half cycle"),
        ({"tow": 10.0 + 1.5}, "gap"),
        ({"carrier": None}, "carrier unusable"),
    ],
)
def test_each_arc_rule_restarts(change, why):
    sm = Smoother()
    first = CarrierPair(10.0, 5.0, 1.0, (60_000, 60_000))
    sm.update(("GPS", 1), first)
    fields = {"tow": 10.25, "code": 5.5, "carrier": 1.001, "locktimes": (60_250, 60_250)}
    fields.update(change)
    _, arc = sm.update(("GPS", 1), CarrierPair(**fields))
    assert arc in (0, 1) and sm.restarts == {why: 1}
    # Unchanged, the arc goes on.
    sm2 = Smoother()
    sm2.update(("GPS", 1), first)
    assert sm2.update(("GPS", 1), CarrierPair(10.25, 5.5, 1.001, (60_250, 60_250)))[1] == 2


# --------------------------------------------------------------------------------------------
# The group delay: the measured delay holds c T_GD (GPS) or c BGD (Galileo).


def _gps_eph(tgd):
    return SimpleNamespace(system="GPS", sf1=SimpleNamespace(tgd=tgd), group_delay=tgd)


def _gal_eph(bgd_a, bgd_b):
    w5 = SimpleNamespace(bgd_e1_e5a=bgd_a, bgd_e1_e5b=bgd_b)
    return SimpleNamespace(system="Galileo", w5=w5, group_delay=bgd_b)


def test_gps_dual_frequency_range_is_the_iono_free_one_with_the_broadcast_clock():
    """Hand computation (IS-GPS-200 20.3.3.3.3.2-3): a satellite with T_GD = -10 ns, clock
    dt_sv = 100 us, L1 delay 5 m. The codes it transmits: P1 = rho - c (dt_sv - T_GD) + I,
    P2 = rho - c (dt_sv - gamma T_GD) + gamma I. The front end's range must be rho."""
    g = gamma(F_L1, F_L2)
    tgd, dt_sv, i1, rho = -10e-9, 100e-6, 5.0, 21_000_000.0
    p1 = rho - C * (dt_sv - tgd) + i1
    p2 = rho - C * (dt_sv - g * tgd) + g * i1
    eph = _gps_eph(tgd)
    measured = code_delay(p1, p2, g)
    assert measured == pytest.approx(i1 + C * tgd, abs=1e-6)  # 5 m - 2.998 m
    iono = measured - group_delay_term(eph, L2C)
    assert iono == pytest.approx(i1, abs=1e-6)  # the ionosphere itself
    sat_clock = C * l1_clock(eph, dt_sv)  # the single-frequency clock: dt_sv - T_GD
    assert p1 + sat_clock - iono == pytest.approx(rho, abs=1e-6)
    # It is the ionosphere-free combination with the broadcast clock, T_GD not applied:
    iono_free = (p2 - g * p1) / (1.0 - g)
    assert p1 + sat_clock - iono == pytest.approx(iono_free + C * dt_sv, abs=1e-6)
    # Subtracting T_GD on top of the measured delay would be 3 m off (the double count).
    assert abs(p1 + sat_clock - measured - rho) == pytest.approx(C * abs(tgd), abs=1e-6)


@pytest.mark.parametrize("band", [E5B, E5A])
def test_galileo_dual_frequency_range_with_bgd_of_its_pair(band):
    """Galileo ICD 5.1.5, hand computation: I/NAV clock dt(E1,E5b) = 50 us, BGD(E1,E5b) =
    4 ns, BGD(E1,E5a) = 3 ns; the E1 clock dt(E1,E5b) - BGD(E1,E5b) is that of every pair,
    so dt(E1,E5a) = dt(E1,E5b) - BGD(E1,E5b) + BGD(E1,E5a). E1 delay 7 m."""
    bgd_a, bgd_b, clk_b, i1, rho = 3e-9, 4e-9, 50e-6, 7.0, 23_000_000.0
    bgd = bgd_b if band is E5B else bgd_a
    clk_pair = clk_b - bgd_b + bgd
    g = gamma(F_L1, band.frequency)
    p1 = rho - C * (clk_pair - bgd) + i1
    p2 = rho - C * (clk_pair - g * bgd) + g * i1
    eph = _gal_eph(bgd_a, bgd_b)
    assert group_delay_term(eph, band) == pytest.approx(C * bgd, rel=1e-12)
    iono = code_delay(p1, p2, g) - group_delay_term(eph, band)
    assert iono == pytest.approx(i1, abs=1e-6)
    assert p1 + C * l1_clock(eph, clk_b) - iono == pytest.approx(rho, abs=1e-6)


# --------------------------------------------------------------------------------------------
# The choice per satellite in the front end.


def _m(gnss, sv, sig, pr, **kw):
    return RawMeasurement(gnss, sv, sig, pr, 0.0, 45.0, True, 5000, **kw)


def test_second_codes_prefer_l2cl_and_e5b_and_need_a_valid_code():
    e = RawEpoch(2381, 0.0, (
        _m("GPS", 1, 0, 2e7), _m("GPS", 1, 4, 2e7 + 3), _m("GPS", 1, 3, 2e7 + 4),
        _m("GPS", 2, 0, 2e7), _m("GPS", 2, 7, 2e7 + 3),  # L5 only: no second code
        _m("Galileo", 3, 0, 2e7), _m("Galileo", 3, 4, 2e7 + 2), _m("Galileo", 3, 6, 2e7 + 1),
        _m("Galileo", 4, 0, 2e7), _m("Galileo", 4, 4, 2e7 + 2),
        RawMeasurement("GPS", 5, 3, 2e7, 0.0, 40.0, False, 0),  # pseudorange invalid
        _m("BeiDou", 6, 3, 2e7),
    ))  # fmt: skip
    got = {k: (band.name, m.signal) for k, (band, m) in second_codes(e).items()}
    assert got == {
        ("GPS", 1): ("L2C", 3),
        ("Galileo", 3): ("E5b", 6),
        ("Galileo", 4): ("E5a", 4),
    }


def test_a_satellite_with_l1_only_falls_back_to_klobuchar(monkeypatch):
    """Four satellites; two have L2C. In auto those two get the measured delay (less T_GD),
    the other two Klobuchar scaled to it (`iono_scaling`: k alone with two, their 4 m over
    Klobuchar's); `dual` drops the two without L2C; `klobuchar` ignores L2C."""
    import harness.gnss_raw.observations as obs

    positions = {
        1: np.array([15600e3, 7540e3, 20140e3]),
        2: np.array([18760e3, 2750e3, 18610e3]),
        3: np.array([17610e3, 14630e3, 13480e3]),
        4: np.array([19170e3, 610e3, 18390e3]),
    }
    receiver = np.array([6378137.0, 0.0, 0.0])

    def state(eph, tow, pr):
        st = SimpleNamespace(pos=positions[eph.prn], vel=np.zeros(3), clock=0.0, drift=0.0)
        return tow, st

    monkeypatch.setattr(obs, "transmission_state", state)
    tgd = -5e-9
    ephs = {p: SimpleNamespace(prn=p, **vars(_gps_eph(tgd))) for p in positions}

    class Store:
        iono = None

        def select(self, prn, tow, causal, system):
            return ephs[prn], ""

    g = gamma(F_L1, F_L2)
    meas = []
    for p, pos in positions.items():
        rho = float(np.linalg.norm(pos - receiver))
        p1 = rho + C * tgd + 4.0  # satellite clock 0, so dt_L1 = -T_GD
        meas.append(_m("GPS", p, 0, p1))
        if p in (1, 2):
            meas.append(_m("GPS", p, 3, rho + g * C * tgd + g * 4.0))
    epoch = RawEpoch(2381, 100.0, tuple(meas))
    plain = {}  # Klobuchar's delays, from the first mode
    for mode in ("klobuchar", "auto", "dual"):
        drops = DropCounter()
        em, _ = correct_epoch(epoch, Store(), drops, receiver, iono=mode)
        by = {s.prn: s for s in em.sats}
        if mode == "dual":
            assert sorted(by) == [1, 2] and drops["no second frequency"] == 2
        else:
            assert sorted(by) == [1, 2, 3, 4]
        for p, s in by.items():
            measured = mode != "klobuchar" and p in (1, 2)
            if measured:
                assert s.iono_model == "dual code"
                assert s.iono == pytest.approx(4.0, abs=1e-6)  # T_GD taken out of it
            elif mode == "auto":
                assert s.iono_model == "scaled k" and s.scale.n == 2 and s.scale.b == 0.0
                assert s.iono == pytest.approx(s.scale.k * plain[p], rel=1e-9)
            else:
                assert s.iono_model == "klobuchar" and s.scale is None
                assert s.iono > 0.0 and s.iono != pytest.approx(4.0, abs=1e-3)
        if mode == "klobuchar":
            plain = {p: s.iono for p, s in by.items()}
    # Sanity of the stand-in geometry: every satellite above the horizon.
    assert all(s.elevation > 0.0 for s in em.sats)
    assert math.isfinite(em.sats[0].azimuth)
