"""From one raw epoch to corrected measurements, one per usable GPS or Galileo satellite.

For each GPS L1 C/A or Galileo E1 observation with a valid pseudorange and a valid ephemeris
(others are dropped and counted):
    t_tx  = t_rx - pr / c - dt_L1                 (orbit.transmission_state)
    pr_c  = pr + c dt_L1 - I - T_saastamoinen
    prr_c = -lambda_L1 D + c d(dt_sv)/dt          (doppler)
with dt_L1 = af-polynomial + relativistic term - group delay (TGD; BGD(E1,E5b)). The L1
ionospheric delay I is, by the model chosen (`dual_frequency.MODES`): measured from the
satellite's second code (GPS L2C, Galileo E5b or E5a) and smoothed with the two carriers, less
the satellite's group delay that the measurement holds (`dual_frequency`: the combination is
then the ionosphere-free one with the broadcast clock, T_GD not counted twice), where the
receiver gives that code valid (`auto`, the default; `dual`: only there, the others dropped);
else Klobuchar's: with `auto`, scaled to the epoch's dual-frequency delays of the satellite's
system where it has any, k K + b (`iono_scaling`: so that both kinds of range carry the same
receiver term), plain where it has none or with `klobuchar`. Galileo E1 is on the L1
frequency (1575.42 MHz): the same Klobuchar delay (the broadcast GPS coefficients, as a
single-frequency user mixing the systems applies them, not Galileo's NeQuick), the same
wavelength for the Doppler. u-blox reports E1 as sigId 0 (E1-C, the pilot) or 1 (E1-B, the
data channel); the walk's log has E1-C only. One E1 signal per satellite is used, E1-C when a
receiver reports both.

The receiver clock bias and drift stay in (the FMU estimates them), and so does the receiver's
Galileo-minus-GPS time offset. Elevation, azimuth and the model delays need a receiver
position: each epoch's own least-squares fix on the clock-corrected pseudoranges (10 m off at
most without the model delays, which changes them by millimetres; with both systems, with one
more unknown, the Galileo clock offset: `epoch_fix`), or the last one before it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from harness.geodesy import ecef_to_geodetic, elevation_azimuth, rotate_z
from harness.gnss.constants import C
from harness.gnss.least_squares import LsqFix, solve_fix
from harness.gnss_raw.doppler import pseudorange_rate
from harness.gnss_raw.drops import DropCounter
from harness.gnss_raw.dual_frequency import (
    F_L1,
    SECOND_BANDS,
    Band,
    CarrierPair,
    Smoother,
    carrier_delay,
    code_delay,
    gamma,
    group_delay_term,
)
from harness.gnss_raw.ephemeris import L1CA, LETTERS, SYSTEMS, EphemerisStore
from harness.gnss_raw.iono_scaling import ScaleFit, fit_scale
from harness.gnss_raw.klobuchar import DEFAULT_COEFFICIENTS, klobuchar_delay
from harness.gnss_raw.orbit import OMEGA_E, SatState, l1_clock, transmission_state
from harness.gnss_raw.troposphere import tropo_delay
from harness.gnss_raw.ubx_log import RawEpoch, RawMeasurement

#: u-blox sigIds of Galileo E1: C (pilot) first, the one kept when both are reported.
GALILEO_E1 = (0, 1)
#: Signals used per system.
SIGNALS = {"GPS": (L1CA,), "Galileo": GALILEO_E1}
#: System -> the index that `solve_fix` takes (GPS's clock is the reference).
SYSTEM_INDEX = {name: k for k, name in enumerate(SYSTEMS)}


@dataclass(frozen=True)
class SatMeasurement:
    """One satellite's corrected measurement at one epoch (see the module docstring).

    Attributes:
        prn: satellite number in its system (GPS PRN, Galileo SVID).
        pr: pseudorange corrected for satellite clock, group delay, ionosphere, troposphere (m).
        prr: pseudorange rate corrected for the satellite clock drift (m/s).
        pos, vel: satellite ECEF position (m) and velocity (m/s) at transmission.
        elevation, azimuth: as seen from the epoch's receiver position (rad).
        iono, tropo, sat_clock: the corrections applied (m): pr_c = pr + sat_clock - iono - tropo.
        system: "GPS" or "Galileo".
        iono_model: "klobuchar", or "dual" (measured from two frequencies; "dual code": from
            the codes alone, the carriers unusable at this epoch or the smoothing off), or
            "scaled" / "scaled k" (Klobuchar scaled, k and b or k alone: `scale`).
        arc: epochs of the carrier arc the dual-frequency delay was levelled over (0: none).
        scale: for "scaled" (k and b fitted) and "scaled k" (k alone): Klobuchar's delay
            scaled to the epoch's dual-frequency delays of the system (`iono_scaling`).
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
    system: str = "GPS"
    iono_model: str = "klobuchar"
    arc: int = 0
    scale: ScaleFit | None = None

    @property
    def sat_id(self) -> str:
        """RINEX-style name: G10, E07."""
        return f"{LETTERS[self.system]}{self.prn:02d}"


class _Staged(NamedTuple):
    """A satellite of an epoch before its geometry: the range with the satellite clock applied
    (m), the rate (m/s), the orbit state, the clock term (m), the system, and the measured
    ionosphere (delay less the group delay, arc) or None (`measured_delay`)."""

    prn: int
    pr: float
    prr: float
    state: SatState
    sat_clock: float
    system: str
    measured: tuple[float, int] | None


@dataclass(frozen=True)
class EpochMeasurements:
    """The corrected measurements of one epoch at receive time (week, tow)."""

    week: int
    tow: float
    sats: tuple[SatMeasurement, ...]


def epoch_fix(sats: Sequence[SatMeasurement], initial: ArrayLike | None = None) -> LsqFix:
    """`solve_fix` on one epoch's corrected measurements: with both systems the Galileo clock
    offset is one more unknown (`LsqFix.system_offsets[1]`, m); with one system it is the
    one-clock fix."""
    return solve_fix(
        [s.pos for s in sats],
        [s.vel for s in sats],
        [s.pr for s in sats],
        [s.prr for s in sats],
        initial=initial,
        system=[SYSTEM_INDEX[s.system] for s in sats],
    )


def _usable(
    epoch: RawEpoch, drops: DropCounter, systems: tuple[str, ...]
) -> dict[tuple[str, int], RawMeasurement]:
    """(system, PRN) -> the epoch's L1 C/A or E1 measurement with a valid pseudorange, in
    `SYSTEMS` then PRN order."""
    out: dict[tuple[str, int], RawMeasurement] = {}
    for m in epoch.measurements:
        if m.gnss not in systems:
            drops.drop("system not used")
        elif m.signal not in SIGNALS[m.gnss]:
            drops.drop("signal not used")
        elif not m.pr_valid:
            drops.drop("pseudorange invalid")
        elif (m.gnss, m.sv) in out:  # a second E1 signal of the satellite: one is enough
            kept = out[(m.gnss, m.sv)]
            if SIGNALS[m.gnss].index(m.signal) < SIGNALS[m.gnss].index(kept.signal):
                out[(m.gnss, m.sv)] = m
            drops.drop("signal not used")
        else:
            out[(m.gnss, m.sv)] = m
    return dict(sorted(out.items(), key=lambda kv: (SYSTEMS.index(kv[0][0]), kv[0][1])))


def second_codes(epoch: RawEpoch) -> dict[tuple[str, int], tuple[Band, RawMeasurement]]:
    """(system, PRN) -> the second frequency of the satellite with a valid code at this epoch:
    its band and measurement, the preferred band and signal first (`SECOND_BANDS`). These
    measurements stay counted as "signal not used" (none is a channel's measurement)."""
    found: dict[tuple[str, int], tuple[int, int, Band, RawMeasurement]] = {}
    for m in epoch.measurements:
        for b, band in enumerate(SECOND_BANDS.get(m.gnss, ())):
            if m.signal in band.signals and m.pr_valid:
                rank = (b, band.signals.index(m.signal))
                kept = found.get((m.gnss, m.sv))
                if kept is None or rank < kept[:2]:
                    found[(m.gnss, m.sv)] = (*rank, band, m)
    return {k: (v[2], v[3]) for k, v in found.items()}


def _carrier_usable(m: RawMeasurement) -> bool:
    return m.cp_valid and m.half_cycle and m.carrier != 0.0


def measured_delay(
    m1: RawMeasurement,
    band: Band,
    m2: RawMeasurement,
    tow: float,
    key: tuple[str, int],
    smoother: Smoother | None,
) -> tuple[float, int]:
    """The L1 delay from the two codes (m; with the satellite's group delay, not yet removed),
    smoothed by `smoother` (None: the code delay alone), and the arc's epochs."""
    g = gamma(F_L1, band.frequency)
    code = code_delay(m1.pr, m2.pr, g)
    if smoother is None:
        return code, 0
    carrier = None
    if _carrier_usable(m1) and _carrier_usable(m2):
        carrier = carrier_delay(m1.carrier, m2.carrier, F_L1, band.frequency)
    pair = CarrierPair(
        tow, code, carrier, (m1.locktime, m2.locktime), (m1.sub_half, m2.sub_half),
        m1.slip or m2.slip,
    )  # fmt: skip
    return smoother.update(key, pair)


def correct_epoch(
    epoch: RawEpoch,
    store: EphemerisStore,
    drops: DropCounter,
    previous_position: np.ndarray | None,
    causal: bool = False,
    systems: tuple[str, ...] = SYSTEMS,
    iono: str = "auto",
    smoother: Smoother | None = None,
) -> tuple[EpochMeasurements, np.ndarray | None]:
    """Corrected measurements of `epoch` and the receiver position used for the geometry;
    `causal` uses only ephemerides received by the epoch; `systems` are those used (the others'
    observations are dropped as "system not used"); `iono` the ionosphere model
    (`dual_frequency.MODES`), its carriers smoothed by `smoother` (None: the codes alone)."""
    coefficients = store.iono or DEFAULT_COEFFICIENTS
    second = second_codes(epoch) if iono != "klobuchar" else {}
    staged = []
    for (system, prn), m in _usable(epoch, drops, systems).items():
        if iono == "dual" and (system, prn) not in second:
            drops.drop("no second frequency")
            continue
        eph, reason = store.select(prn, epoch.tow, causal, system)
        if eph is None:
            drops.drop(reason)
            continue
        t_tx, st = transmission_state(eph, epoch.tow, m.pr)
        sat_clock = C * l1_clock(eph, st.clock)
        prr = pseudorange_rate(m.doppler, st.drift)
        measured = None
        if (system, prn) in second:
            band, m2 = second[(system, prn)]
            delay, arc = measured_delay(m, band, m2, epoch.tow, (system, prn), smoother)
            measured = (delay - group_delay_term(eph, band), arc)
        staged.append(_Staged(prn, m.pr + sat_clock, prr, st, sat_clock, system, measured))
    position = previous_position
    if len(staged) >= 4:
        fix = solve_fix(
            [s.state.pos for s in staged],
            [s.state.vel for s in staged],
            [s.pr for s in staged],
            [s.prr for s in staged],
            system=[SYSTEM_INDEX[s.system] for s in staged],
        )
        if fix.valid:
            position = fix.position
    if position is None:
        drops.drop("no position yet", len(staged))
        return EpochMeasurements(epoch.week, epoch.tow, ()), None
    lat, lon, alt = (float(v) for v in ecef_to_geodetic(position))
    seen_from = []
    for s in staged:
        tau = np.linalg.norm(s.state.pos - position) / C
        # where the satellite is seen from, at reception
        seen = rotate_z(s.state.pos, OMEGA_E * tau)
        el, az = (float(v[0]) for v in elevation_azimuth(position, seen[None, :], lat, lon))
        seen_from.append((el, az))

    def klobuchar(el: float, az: float) -> float:
        return klobuchar_delay(lat, lon, el, az, epoch.tow, coefficients) if el > 0 else 0.0

    fits = {}
    if iono == "auto":
        fits = _scale_fits(staged, seen_from, klobuchar)
    sats = []
    for (prn, pr, prr, st, sat_clock, system, measured), (el, az) in zip(
        staged, seen_from, strict=True
    ):
        fit = None
        if measured is None:
            delay = klobuchar(el, az)
            fit = fits.get(system) if el > 0 else None
            if fit is None:
                model, arc = "klobuchar", 0
            else:
                delay = fit.delay(delay)
                model, arc = ("scaled" if fit.both else "scaled k"), 0
        else:
            delay, arc = measured
            model = "dual" if arc > 0 else "dual code"
        tropo = tropo_delay(lat, alt, el)
        sats.append(
            SatMeasurement(
                prn,
                pr - delay - tropo,
                prr,
                st.pos,
                st.vel,
                el,
                az,
                delay,
                tropo,
                sat_clock,
                system,
                model,
                arc,
                fit,
            )  # fmt: skip
        )
    return EpochMeasurements(epoch.week, epoch.tow, tuple(sats)), position


def _scale_fits(
    staged: list[_Staged], seen_from: list[tuple[float, float]], klobuchar
) -> dict[str, ScaleFit]:
    """System -> Klobuchar scaled to its dual-frequency delays at this epoch (`iono_scaling`),
    for each system with a single-frequency satellite above the horizon and a dual-frequency
    one above the horizon to fit on."""
    pairs = list(zip(staged, seen_from, strict=True))
    single = {s.system for s, (el, _) in pairs if s.measured is None and el > 0}
    fits = {}
    for system in single:
        dual = [
            (s.measured[0], klobuchar(el, az), el)
            for s, (el, az) in pairs
            if s.system == system and s.measured is not None and el > 0
        ]
        fit = fit_scale(*zip(*dual, strict=True)) if dual else None
        if fit is not None:
            fits[system] = fit
    return fits


def correct_log(
    epochs: list[RawEpoch],
    store: EphemerisStore,
    drops: DropCounter,
    causal: bool = False,
    systems: tuple[str, ...] = SYSTEMS,
    iono: str = "auto",
    smoother: Smoother | None = None,
) -> list[EpochMeasurements]:
    """Every epoch corrected, in order (`iono`, `smoother`: as `correct_epoch`)."""
    out = []
    position = None
    for epoch in epochs:
        em, position = correct_epoch(epoch, store, drops, position, causal, systems, iono, smoother)
        out.append(em)
    return out
