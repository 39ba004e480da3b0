"""From one raw epoch to corrected measurements, one per usable GPS satellite.

For each GPS L1 C/A observation with a valid pseudorange and a valid ephemeris (others are
dropped and counted):
    t_tx  = t_rx - pr / c - dt_L1                 (orbit.transmission_state)
    pr_c  = pr + c dt_L1 - I_klobuchar - T_saastamoinen
    prr_c = -lambda_L1 D + c d(dt_sv)/dt          (doppler)
with dt_L1 = af-polynomial + relativistic term - TGD. The receiver clock bias and drift stay
in (the FMU estimates them). Elevation, azimuth and the model delays need a receiver position:
each epoch's own least-squares fix on the clock-corrected pseudoranges (10 m off at most
without the model delays, which changes them by millimetres), or the last one before it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.geodesy import ecef_to_geodetic, elevation_azimuth, rotate_z
from harness.gnss.constants import C
from harness.gnss.least_squares import solve_fix
from harness.gnss_raw.doppler import pseudorange_rate
from harness.gnss_raw.drops import DropCounter
from harness.gnss_raw.ephemeris import L1CA, EphemerisStore
from harness.gnss_raw.klobuchar import DEFAULT_COEFFICIENTS, klobuchar_delay
from harness.gnss_raw.orbit import OMEGA_E, l1_clock, transmission_state
from harness.gnss_raw.troposphere import tropo_delay
from harness.gnss_raw.ubx_log import RawEpoch


@dataclass(frozen=True)
class SatMeasurement:
    """One satellite's corrected measurement at one epoch (see the module docstring).

    Attributes:
        prn: GPS PRN.
        pr: pseudorange corrected for satellite clock, TGD, ionosphere and troposphere (m).
        prr: pseudorange rate corrected for the satellite clock drift (m/s).
        pos, vel: satellite ECEF position (m) and velocity (m/s) at transmission.
        elevation, azimuth: as seen from the epoch's receiver position (rad).
        iono, tropo, sat_clock: the corrections applied (m): pr_c = pr + sat_clock - iono - tropo.
    """

    prn: int
    pr: float
    prr: float
    pos: np.ndarray
    vel: np.ndarray
    elevation: float
    azimuth: float
    iono: float
    tropo: float
    sat_clock: float


@dataclass(frozen=True)
class EpochMeasurements:
    """The corrected measurements of one epoch at receive time (week, tow)."""

    week: int
    tow: float
    sats: tuple[SatMeasurement, ...]


def _gps_l1(epoch: RawEpoch, drops: DropCounter) -> dict[int, object]:
    """PRN -> the epoch's L1 C/A measurement with a valid pseudorange."""
    out = {}
    for m in epoch.measurements:
        if m.gnss != "GPS":
            drops.drop("system not used")
        elif m.signal != L1CA:
            drops.drop("signal not used")
        elif not m.pr_valid:
            drops.drop("pseudorange invalid")
        else:
            out[m.sv] = m
    return out


def correct_epoch(
    epoch: RawEpoch,
    store: EphemerisStore,
    drops: DropCounter,
    previous_position: np.ndarray | None,
    causal: bool = False,
) -> tuple[EpochMeasurements, np.ndarray | None]:
    """Corrected measurements of `epoch` and the receiver position used for the geometry;
    `causal` uses only ephemerides received by the epoch."""
    coefficients = store.iono or DEFAULT_COEFFICIENTS
    staged = []
    for prn, m in sorted(_gps_l1(epoch, drops).items()):
        eph, reason = store.select(prn, epoch.tow, causal)
        if eph is None:
            drops.drop(reason)
            continue
        t_tx, st = transmission_state(eph, epoch.tow, m.pr)
        sat_clock = C * l1_clock(eph, st.clock)
        prr = pseudorange_rate(m.doppler, st.drift)
        staged.append((prn, m.pr + sat_clock, prr, st, sat_clock))
    position = previous_position
    if len(staged) >= 4:
        fix = solve_fix(
            [s[3].pos for s in staged],
            [s[3].vel for s in staged],
            [s[1] for s in staged],
            [s[2] for s in staged],
        )
        if fix.valid:
            position = fix.position
    if position is None:
        drops.drop("no position yet", len(staged))
        return EpochMeasurements(epoch.week, epoch.tow, ()), None
    lat, lon, alt = (float(v) for v in ecef_to_geodetic(position))
    sats = []
    for prn, pr, prr, st, sat_clock in staged:
        tau = np.linalg.norm(st.pos - position) / C
        seen = rotate_z(st.pos, OMEGA_E * tau)  # where the satellite is seen from, at reception
        el, az = (float(v[0]) for v in elevation_azimuth(position, seen[None, :], lat, lon))
        iono = klobuchar_delay(lat, lon, el, az, epoch.tow, coefficients) if el > 0 else 0.0
        tropo = tropo_delay(lat, alt, el)
        sats.append(
            SatMeasurement(
                prn, pr - iono - tropo, prr, st.pos, st.vel, el, az, iono, tropo, sat_clock
            )
        )
    return EpochMeasurements(epoch.week, epoch.tow, tuple(sats)), position


def correct_log(
    epochs: list[RawEpoch], store: EphemerisStore, drops: DropCounter, causal: bool = False
) -> list[EpochMeasurements]:
    """Every epoch corrected, in order."""
    out = []
    position = None
    for epoch in epochs:
        em, position = correct_epoch(epoch, store, drops, position, causal)
        out.append(em)
    return out
