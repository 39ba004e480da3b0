"""Satellite position, velocity and clock from a GPS broadcast ephemeris at a GPS time,
IS-GPS-200 20.3.3.3.3 (clock), 20.3.3.4.3 and Table 20-IV (orbit and its velocity).

The position is ECEF (WGS84) at that time, i.e. in the Earth-fixed frame of the transmission
instant, as the FMU's `svK_x/y/z` want it. The clock offset includes the relativistic term
F e sqrt(A) sin E; the L1 C/A group delay TGD is applied by `l1_clock`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from harness.gnss.constants import GM, OMEGA_E
from harness.gnss.constants import C as C_LIGHT
from harness.gnss_raw.ephemeris import Ephemeris
from harness.gnss_raw.gps_time import wrap_week

#: WGS84 Earth gravitational constant (m^3/s^2) and rotation rate (rad/s), IS-GPS-200.
MU = GM
#: Relativistic clock constant F = -2 sqrt(mu) / c^2 (s/m^0.5), IS-GPS-200 20.3.3.3.3.1.
F_REL = -4.442807633e-10


@dataclass(frozen=True)
class SatState:
    """Satellite at one GPS time: ECEF position (m), velocity (m/s), clock offset (s, with the
    relativistic term, without TGD) and drift (s/s)."""

    pos: np.ndarray
    vel: np.ndarray
    clock: float
    drift: float


def eccentric_anomaly(m: float, e: float) -> float:
    """Solve Kepler's equation E - e sin E = M by Newton's method."""
    big_e = m
    for _ in range(30):
        step = (big_e - e * math.sin(big_e) - m) / (1.0 - e * math.cos(big_e))
        big_e -= step
        if abs(step) < 1e-15:
            break
    return big_e


def clock_polynomial(eph: Ephemeris, tow: float) -> tuple[float, float]:
    """af0 + af1 (t - toc) + af2 (t - toc)^2 (s) and its rate (s/s)."""
    dt = wrap_week(tow - eph.sf1.toc)
    c = eph.sf1
    return c.af0 + c.af1 * dt + c.af2 * dt * dt, c.af1 + 2.0 * c.af2 * dt


def satellite_state(eph: Ephemeris, tow: float) -> SatState:
    """Position, velocity and clock of the satellite at GPS time `tow` (s of week)."""
    o, p = eph.sf2, eph.sf3
    a = o.sqrt_a**2
    tk = eph.age(tow)
    n = math.sqrt(MU / a**3) + o.delta_n
    big_e = eccentric_anomaly(o.m0 + n * tk, o.e)
    sin_e, cos_e = math.sin(big_e), math.cos(big_e)
    one_e = 1.0 - o.e * cos_e
    nu = math.atan2(math.sqrt(1.0 - o.e**2) * sin_e, cos_e - o.e)
    phi = nu + p.omega
    s2, c2 = math.sin(2.0 * phi), math.cos(2.0 * phi)
    u = phi + o.cus * s2 + o.cuc * c2
    r = a * one_e + o.crs * s2 + p.crc * c2
    i = p.i0 + p.cis * s2 + p.cic * c2 + p.idot * tk
    big_omega = p.omega0 + (p.omega_dot - OMEGA_E) * tk - OMEGA_E * eph.toe
    # Rates (Table 20-IV's velocity equations).
    e_dot = n / one_e
    nu_dot = e_dot * math.sqrt(1.0 - o.e**2) / one_e
    u_dot = nu_dot * (1.0 + 2.0 * (o.cus * c2 - o.cuc * s2))
    r_dot = a * o.e * sin_e * e_dot + 2.0 * nu_dot * (o.crs * c2 - p.crc * s2)
    i_dot = p.idot + 2.0 * nu_dot * (p.cis * c2 - p.cic * s2)
    big_omega_dot = p.omega_dot - OMEGA_E
    xp, yp = r * math.cos(u), r * math.sin(u)
    xp_dot = r_dot * math.cos(u) - r * u_dot * math.sin(u)
    yp_dot = r_dot * math.sin(u) + r * u_dot * math.cos(u)
    so, co, si, ci = math.sin(big_omega), math.cos(big_omega), math.sin(i), math.cos(i)
    pos = np.array([xp * co - yp * ci * so, xp * so + yp * ci * co, yp * si])
    vel = np.array(
        [
            xp_dot * co - yp_dot * ci * so + yp * si * i_dot * so - pos[1] * big_omega_dot,
            xp_dot * so + yp_dot * ci * co - yp * si * i_dot * co + pos[0] * big_omega_dot,
            yp_dot * si + yp * ci * i_dot,
        ]
    )
    poly, poly_rate = clock_polynomial(eph, tow)
    rel = F_REL * o.e * o.sqrt_a * sin_e
    rel_rate = F_REL * o.e * o.sqrt_a * cos_e * e_dot
    return SatState(pos, vel, poly + rel, poly_rate + rel_rate)


def l1_clock(eph: Ephemeris, clock: float) -> float:
    """Clock offset for an L1 C/A pseudorange: the broadcast offset less TGD
    (IS-GPS-200 20.3.3.3.3.2: dt_L1 = dt_sv - T_GD)."""
    return clock - eph.sf1.tgd


def transmission_state(eph: Ephemeris, tow_rx: float, pr: float) -> tuple[float, SatState]:
    """GPS time of transmission and the satellite then, from the receive time (receiver clock,
    s of week) and the measured pseudorange (m): t_tx = t_rx - pr / c - dt_sv(t_tx)."""
    t_sv = tow_rx - pr / C_LIGHT
    t = t_sv
    for _ in range(2):  # dt_sv varies by < 1e-11 s/s: two passes are exact
        t = t_sv - l1_clock(eph, satellite_state(eph, t).clock)
    return t, satellite_state(eph, t)
