"""The raw-GNSS correction models against closed forms and published values (no log needed)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.gnss_raw.doppler import LAMBDA_L1, pseudorange_rate
from harness.gnss_raw.ephemeris import Ephemeris
from harness.gnss_raw.gps_time import full_week, wrap_week
from harness.gnss_raw.klobuchar import klobuchar_delay
from harness.gnss_raw.lnav import PI_SC, Subframe1, Subframe2, Subframe3
from harness.gnss_raw.orbit import eccentric_anomaly, satellite_state
from harness.gnss_raw.troposphere import standard_atmosphere, tropo_delay, zenith_delays

C = 299792458.0
ZENITH = math.pi / 2


def test_week_rollover_resolved_against_the_receiver_week():
    assert full_week(2381 % 1024, 2381) == 2381
    assert full_week(1023, 1024) == 1023  # broadcast just before the rollover
    assert full_week(0, 1023) == 1024  # just after it
    assert full_week(5, 2053) == 2053
    with pytest.raises(ValueError):
        full_week(1024, 2000)


def test_time_of_week_differences_wrap_at_half_a_week():
    assert wrap_week(604000.0 - 100.0) == pytest.approx(-900.0)
    assert wrap_week(100.0 - 604000.0) == pytest.approx(900.0)
    assert wrap_week(1800.0) == 1800.0


def test_klobuchar_night_is_5ns_times_the_obliquity_factor():
    # Local time 02:00 at longitude 0: outside the cosine's day, delay = F * 5 ns.
    d = klobuchar_delay(0.0, 0.0, ZENITH, 0.0, tow=2 * 3600.0)
    f = 1.0 + 16.0 * (0.53 - 0.5) ** 3
    assert d == pytest.approx(C * 5e-9 * f, rel=1e-12)  # 1.4996 m
    # At 18 deg (0.1 semicircle): F = 1 + 16 * 0.43^3 = 2.272
    low = klobuchar_delay(0.0, 0.0, 0.1 * PI_SC, 0.0, tow=2 * 3600.0)
    assert low == pytest.approx(C * 5e-9 * (1.0 + 16.0 * 0.43**3), rel=1e-9)


def test_klobuchar_day_peak_and_cosine_shape():
    # alpha = (1e-8, 0, 0, 0): AMP = 10 ns; beta = (72000, 0, 0, 0): PER = 72000 s.
    coeffs = ((1e-8, 0.0, 0.0, 0.0), (72000.0, 0.0, 0.0, 0.0))
    f = 1.0 + 16.0 * 0.03**3
    # Zenith at longitude 0: the pierce point is at longitude 0, local time = GPS time of day.
    peak = klobuchar_delay(0.0, 0.0, ZENITH, 0.0, 50400.0, coeffs)
    assert peak == pytest.approx(C * f * 15e-9, rel=1e-12)  # 4.4988 m at 14:00 local
    x = 1.0  # phase of the cosine, one radian after the peak
    later = klobuchar_delay(0.0, 0.0, ZENITH, 0.0, 50400.0 + 72000.0 * x / (2 * math.pi), coeffs)
    assert later == pytest.approx(C * f * (5e-9 + 1e-8 * (1 - x**2 / 2 + x**4 / 24)), rel=1e-9)
    # Same local time one hour of longitude (15 deg) east: local time is GPS time + 1 h.
    east = klobuchar_delay(0.0, math.radians(15.0), ZENITH, 0.0, 50400.0 - 3600.0, coeffs)
    assert east == pytest.approx(peak, rel=1e-6)


def test_klobuchar_amplitude_polynomial_uses_the_geomagnetic_latitude():
    # alpha = (0, 1e-7, 0, 0): AMP = 1e-7 * phi_m, phi_m by hand for Boulder at zenith.
    coeffs = ((0.0, 1e-7, 0.0, 0.0), (72000.0, 0.0, 0.0, 0.0))
    lat, lon = math.radians(40.0), math.radians(-105.0)
    psi = 0.0137 / 0.61 - 0.022
    phi_i, lam_i = 40.0 / 180.0 + psi, -105.0 / 180.0
    phi_m = phi_i + 0.064 * math.cos((lam_i - 1.617) * math.pi)  # 0.2664 semicircles
    tow = 50400.0 - 4.32e4 * lam_i  # local 14:00 at the pierce point
    f = 1.0 + 16.0 * 0.03**3
    d = klobuchar_delay(lat, lon, ZENITH, 0.0, tow, coeffs)
    assert d == pytest.approx(C * f * (5e-9 + 1e-7 * phi_m), rel=1e-6)


def test_standard_atmosphere_against_the_icao_table():
    p0, t0, _ = standard_atmosphere(0.0)
    assert (p0, t0) == (1013.25, pytest.approx(288.16))
    p, t, _ = standard_atmosphere(1600.0)
    assert p == pytest.approx(835.3, abs=0.3)  # ICAO standard atmosphere at 1600 m
    assert t == pytest.approx(288.16 - 10.4)


def test_saastamoinen_zenith_and_mapping():
    zhd, zwd = zenith_delays(math.radians(45.0), 0.0)
    assert zhd == pytest.approx(0.0022768 * 1013.25, rel=1e-9)  # 2.3070 m, Davis et al. 1985
    # Wet part with 70 % humidity at 15 C: e = 12.01 hPa, 0.002277 (1255/T + 0.05) e = 0.1205 m
    assert zwd == pytest.approx(0.1205, abs=2e-4)
    total = zhd + zwd
    assert tropo_delay(math.radians(45.0), 0.0, ZENITH) == pytest.approx(total)
    assert tropo_delay(math.radians(45.0), 0.0, math.radians(30.0)) == pytest.approx(2 * total)
    assert tropo_delay(0.7, 2.0e4, ZENITH) == 0.0  # outside the model: no guess


def test_doppler_wavelength_and_sign():
    assert LAMBDA_L1 == pytest.approx(0.190293672798, abs=1e-12)
    # An approaching satellite (positive Doppler) has a shrinking range.
    assert pseudorange_rate(1000.0, 0.0) == pytest.approx(-190.293672798)
    # A satellite clock running fast by 1e-11 s/s lengthens the true range rate seen.
    assert pseudorange_rate(0.0, 1e-11) == pytest.approx(C * 1e-11)


def _ephemeris() -> Ephemeris:
    """G32's broadcast set of 2025-08-28 18:00 (values of the RINEX file, rounded)."""
    sf1 = Subframe1(333, 0, 0, 83, 9.313e-10, 410400.0, -3.4448e-4, 1.3188e-11, 0.0)
    sf2 = Subframe2(
        83, -16.78, 4.7145e-09, 2.7348, -8.978e-07, 8.634e-03, 5.612e-06, 5153.6453, 410400.0, 0
    )
    sf3 = Subframe3(
        1.1176e-08, 2.2449, -1.6205e-07, 0.96578, 271.72, -2.0613, -7.96e-09, 83, 9.7e-11
    )
    return Ephemeris(32, 2381, sf1, sf2, sf3)


def test_kepler_equation_solved():
    for e in (0.0, 0.01, 0.2):
        for m in np.linspace(-3, 3, 13):
            big_e = eccentric_anomaly(m, e)
            assert big_e - e * math.sin(big_e) == pytest.approx(m, abs=1e-13)


def test_satellite_velocity_and_clock_drift_are_the_derivatives():
    eph = _ephemeris()
    t, h = 408700.0, 0.5
    s, a, b = (satellite_state(eph, t + d) for d in (0.0, -h, h))
    assert np.linalg.norm(s.pos) == pytest.approx(26.56e6, rel=0.01)  # a GPS orbit
    np.testing.assert_allclose(s.vel, (b.pos - a.pos) / (2 * h), atol=1e-3)
    assert s.drift == pytest.approx((b.clock - a.clock) / (2 * h), abs=1e-15)


def test_relativistic_clock_term():
    # F e sqrt(A) sin E, F = -2 sqrt(mu) / c^2: at most 4.44e-10 * 0.0086 * 5153.6 = 19.7 ns here.
    eph = _ephemeris()
    f = -2.0 * math.sqrt(3.986005e14) / C**2
    for t in np.linspace(408000.0, 420000.0, 7):
        s = satellite_state(eph, t)
        dt = t - eph.sf1.toc
        poly = eph.sf1.af0 + eph.sf1.af1 * dt
        rel = s.clock - poly
        # sin E from the position: r . v = sqrt(mu a) e sin E (two-body; harmonics < 1 %).
        r_dot_v = float(s.pos @ (s.vel + np.cross([0, 0, 7.2921151467e-5], s.pos)))
        expected = f * r_dot_v / math.sqrt(3.986005e14)
        assert rel == pytest.approx(expected, abs=0.3e-9)
        assert abs(rel) < 20e-9


def test_l1_clock_subtracts_the_group_delay():
    # IS-GPS-200 20.3.3.3.3.2: (dt_SV)_L1 = dt_SV - T_GD; G23's TGD is -8.4 ns (2.5 m).
    from harness.gnss_raw.orbit import l1_clock

    eph = _ephemeris()
    assert l1_clock(eph, 1e-4) == pytest.approx(1e-4 - 9.313e-10, abs=1e-20)


def test_channel_plan_keeps_the_twelve_highest_and_counts_the_rest():
    from harness.gnss_raw.channels import plan_channels
    from harness.gnss_raw.drops import DropCounter
    from harness.gnss_raw.observations import EpochMeasurements, SatMeasurement

    def sat(prn: int, el_deg: float) -> SatMeasurement:
        z = np.zeros(3)
        return SatMeasurement(prn, 2e7, 0.0, z, z, math.radians(el_deg), 0.0, 0.0, 0.0, 0.0)

    first = [sat(p, 20.0 + 4 * p) for p in range(1, 15)] + [sat(20, 5.0)]  # 14 above 15 deg
    second = [sat(p, 20.0 + 4 * p) for p in range(2, 15)] + [sat(1, 90.0)]  # PRN 1 now highest
    epochs = [
        EpochMeasurements(2381, 0.0, tuple(first)),
        EpochMeasurements(2381, 1.0, tuple(second)),
    ]
    drops = DropCounter()
    plan = plan_channels(epochs, math.radians(15.0), drops)
    prns = [[s.prn if s else 0 for s in ch] for ch in plan]
    assert sorted(prns[0]) == list(range(3, 15))  # the twelve highest
    assert drops["below elevation mask"] == 1 and drops["over channel count"] == 2 + 2
    for k, p in enumerate(prns[0]):  # a satellite still tracked keeps its channel
        if p in prns[1] and p != 3:
            assert prns[1][k] == p
    assert 1 in prns[1] and 3 not in prns[1]  # PRN 1 rose above PRN 3 and took its channel
    assert prns[1][prns[0].index(3)] == 1
