"""The front end in one call: raw log -> ephemerides -> corrected epochs -> the 12 channels,
with every dropped observation counted. GPS and Galileo by default; `systems=("GPS",)` is the
GPS-only front end (the same result as before Galileo was added).

The raw log is a u-blox UBX file (`ubx_log`, its subframes decoded by `ephemeris`) or a RINEX 3
observation file with its navigation file (`rinex`); either gives the same raw epochs and the
same ephemeris store, and from there the chain (corrections, channels) is one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.gnss.channels import CoverageWindow
from harness.gnss_raw.channels import plan_channels
from harness.gnss_raw.drops import DropCounter
from harness.gnss_raw.dual_frequency import MODES, Smoother
from harness.gnss_raw.ephemeris import LETTERS, SYSTEMS, EphemerisStore, build_store
from harness.gnss_raw.iono_scaling import ScaleFit
from harness.gnss_raw.observations import (
    EpochMeasurements,
    SatMeasurement,
    correct_log,
    epoch_fix,
)
from harness.gnss_raw.rinex import RinexLog, read_rinex
from harness.gnss_raw.ubx_log import UbxLog, read_ubx

#: Elevation mask (deg): RTKLIB's default, so that the yardstick sees the same satellites.
DEFAULT_MASK_DEG = 15.0


@dataclass(eq=False)
class FrontEnd:
    """A log turned into FMU channels.

    Attributes:
        log: what was read (with its problems): a UBX log or a RINEX pair.
        store: the ephemerides (with what was refused).
        epochs: the corrected measurements of every epoch with at least one satellite.
        plan: per epoch of `epochs`, the measurement on each of the 12 channels.
        drops: dropped observations by reason.
        mask_deg: the elevation mask applied.
        first_position: ECEF position of the first epoch's own fix (m), to start the FMU.
        systems: the systems used.
        iono: the ionosphere model (`dual_frequency.MODES`).
        smoother: the carrier arcs of the dual-frequency delay and why they restarted (None:
            the codes alone).
    """

    log: UbxLog | RinexLog
    store: EphemerisStore
    epochs: list[EpochMeasurements]
    plan: list[list[SatMeasurement | None]]
    drops: DropCounter
    mask_deg: float
    first_position: np.ndarray
    systems: tuple[str, ...] = ("GPS",)
    iono: str = "auto"
    smoother: Smoother | None = None

    @property
    def tow(self) -> np.ndarray:
        """Receive time of each epoch (GPS s of week)."""
        return np.array([e.tow for e in self.epochs])

    def report(self) -> list[str]:
        """Lines describing what was read, used and dropped."""
        n_used = sum(sum(s is not None for s in ch) for ch in self.plan)
        log = self.log
        eph = [
            f"{LETTERS[system]}{p:02d} x{len(e)}"
            for system in self.systems
            for p, e in sorted(self.store.sets(system).items())
        ]
        store = self.store
        iono = f"broadcast ({store.iono_source})" if store.iono else "log has none: default set"
        lines = [
            log.summary(),
            "ephemerides: " + ", ".join(eph),
            f"ionosphere: --iono {self.iono}; Klobuchar coefficients: {iono}",
            *self.iono_lines(),
            f"channels: {n_used} measurements on {len(self.plan)} epochs, mask {self.mask_deg} deg",
        ]
        lines += [f"refused ephemeris data: {r}: {n}" for r, n in self.store.refused.items()]
        lines += [f"dropped: {r}: {n}" for r, n in self.drops.table()]
        lines += [f"read problem: {p}" for p in self.log.problems]
        return lines

    def iono_lines(self) -> list[str]:
        """How many channel measurements had which ionosphere, per system, and why the
        carrier arcs restarted."""
        out = []
        on = [s for ch in self.plan for s in ch if s is not None]
        for system in self.systems:
            sats = [s for s in on if s.system == system]
            models = {m: sum(s.iono_model == m for s in sats) for m in ("dual", "dual code")}
            arcs = sorted(s.arc for s in sats if s.arc > 0)
            median = arcs[len(arcs) // 2] if arcs else 0
            fits = [s.scale for s in sats if s.scale is not None]
            scaled = f" ({len(fits)} scaled)" if fits else ""
            out.append(
                f"ionosphere {system}: dual-frequency {models['dual']} (carrier-smoothed, median"
                f" arc {median} epochs), dual-frequency code alone {models['dual code']},"
                f" Klobuchar {len(sats) - sum(models.values())}{scaled} of {len(sats)}"
                " measurements"
            )
            if fits:
                out.append(_scaled_line(system, fits))
        if self.smoother is not None and self.iono != "klobuchar":
            why = ", ".join(f"{k} {v}" for k, v in sorted(self.smoother.restarts.items()))
            out.append(f"ionosphere arcs restarted: {why or 'never'}")
        return out


def _scaled_line(system: str, fits: list[ScaleFit]) -> str:
    """How the Klobuchar satellites of `system` were scaled (`iono_scaling`)."""
    both = [f for f in fits if f.both]
    ks = [f.k for f in fits]
    line = (
        f"ionosphere {system}: Klobuchar scaled to the epoch's dual-frequency delays on"
        f" {len(fits)} measurements, k and b fitted on {len(both)}, k alone on"
        f" {len(fits) - len(both)}, k clamped on {sum(f.clamped for f in fits)};"
        f" k {min(ks):.2f} .. {max(ks):.2f}"
    )
    if both:
        bs = [f.b for f in both]
        line += f", b {min(bs):+.2f} .. {max(bs):+.2f} m"
    return line


def front_end(
    source: str | Path,
    mask_deg: float = DEFAULT_MASK_DEG,
    schedule: tuple[CoverageWindow, ...] = (),
    causal: bool = False,
    systems: tuple[str, ...] = SYSTEMS,
    nav: str | Path | None = None,
    iono: str = "auto",
    smoothing: bool = True,
) -> FrontEnd:
    """Read `source` and build the FMU channels: a UBX log, or with `nav` (its RINEX 3
    navigation file) a RINEX 3 observation file. `schedule` withholds satellites (s from the
    first epoch); `causal` uses an ephemeris only from the epoch it was received (real time;
    for RINEX, from its record's transmission time) instead of everywhere in the log
    (post-processing, RTKLIB's way); `systems` are the systems used ("GPS", "Galileo"; the
    others' observations are dropped and counted); `iono` the ionosphere model
    (`dual_frequency.MODES`: auto, the default, measures it where the satellite's second
    frequency is tracked and uses Klobuchar elsewhere), `smoothing` False takes the codes'
    delay alone (the ionosphere-free code combination, as RTKLIB's dual-frequency single point
    solution does). A missing or unreadable file is a `ValueError` naming it
    (`rinex_text.RinexError` for RINEX)."""
    if iono not in MODES:
        raise ValueError(f"ionosphere model {iono!r}: choose from {MODES}")
    unknown = set(systems) - set(SYSTEMS)
    if unknown or not systems:
        raise ValueError(f"systems {systems}: choose from {SYSTEMS}")
    systems = tuple(s for s in SYSTEMS if s in systems)
    if nav is None:
        if not Path(source).is_file():
            raise ValueError(f"{source}: UBX log not found")
        log = read_ubx(source)
        store = build_store(log.subframes, systems)
    else:
        log, store = read_rinex(source, nav, systems)
    drops = DropCounter()
    smoother = Smoother() if smoothing else None
    corrected = correct_log(log.epochs, store, drops, causal, systems, iono, smoother)
    epochs = [e for e in corrected if e.sats]
    if not epochs:
        raise ValueError(f"{source}: no epoch with a usable {' or '.join(systems)} measurement")
    plan = plan_channels(epochs, math.radians(mask_deg), drops, schedule)
    first = _first_position(epochs)
    return FrontEnd(log, store, epochs, plan, drops, mask_deg, first, systems, iono, smoother)


def _first_position(epochs: list[EpochMeasurements]) -> np.ndarray:
    """ECEF position of the first epoch with a valid fix of its own."""
    for e in epochs:
        if len(e.sats) >= 4:
            fix = epoch_fix(e.sats)
            if fix.valid:
                return fix.position
    raise ValueError("no epoch with four usable satellites")
