"""`replay --raw`: a raw receiver log in place of the data set's position solution.

The u-blox log (or a RINEX 3 observation file with its navigation file) goes through the raw
front end (`harness.gnss_raw`: ephemerides, corrections,
the 12 channels) and the FMU runs tightly coupled (mode 3) on the `svK_*` inputs, with the same
IMU, timeline, outages, scoring and report as the loose-coupling replay. An outage withholds
every channel of the epochs inside it. The data set's own position solution is not read: the
fixes the report shows as "GNSS" are the front end's single-point fixes of the same epochs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.geodesy import ecef_to_geodetic
from harness.gnss_raw.ephemeris import SYSTEMS
from harness.gnss_raw.fmu_feed import channel_values
from harness.gnss_raw.gps_time import unix_gpst
from harness.gnss_raw.observations import epoch_fix
from harness.gnss_raw.pipeline import DEFAULT_MASK_DEG, FrontEnd, front_end
from harness.logs import PosLog

#: The receiver model the tight coupling starts from when the data set's parameters do not say
#: (they are written for loose coupling): white pseudorange noise, a per-satellite correlated
#: part (multipath, residual atmosphere: metres lasting minutes on a u-blox patch antenna),
#: Doppler noise, and a loose TCXO clock. `[fmu.parameters]` overrides any of them.
RAW_DEFAULTS = {
    "gnss_pr_sd": 1.0,
    "gnss_prr_sd": 0.1,
    "gnss_pr_bias_sd": 4.0,
    "gnss_pr_bias_tau": 600.0,
    "clock_bias_noise": 0.5,
    "clock_drift_noise": 0.5,
}
#: Quality flag the single-point fixes carry in the report's GNSS track (RTKLIB's "single").
Q_SINGLE = 5


@dataclass(eq=False)
class RawFeed:
    """What a raw log feeds the FMU.

    Attributes:
        front_end: the front end's result (what was read, used and dropped).
        time: (M,) GPST (Unix-style s) of each epoch with at least one channel.
        values: FMU input name (`svK_*`) -> (M,) per-epoch values.
        track: the front end's own single-point fixes (for the report's GNSS track).
    """

    front_end: FrontEnd
    time: np.ndarray
    values: dict[str, np.ndarray]
    track: PosLog

    def notes(self) -> list[str]:
        """The front end's account of the log, one line each, for the report."""
        return [f"raw: {line}" for line in self.front_end.report()]


def raw_parameters(params: dict, mask_deg: float) -> tuple[dict, list[str]]:
    """The data set's parameters for tight coupling: mode 3, the mask the channels were chosen
    with, and `RAW_DEFAULTS` where the data set gives no receiver model."""
    out = dict(params)
    notes = []
    if out.get("mode", 3) != 3:
        notes.append(f"raw: mode {out['mode']} of the data set replaced by 3 (tightly coupled)")
    out["mode"] = 3
    out["elevation_mask"] = mask_deg
    missing = {k: v for k, v in RAW_DEFAULTS.items() if k not in out}
    if missing:
        given = ", ".join(f"{k}={v}" for k, v in missing.items())
        notes.append(f"raw: receiver model not in the data set, defaults used: {given}")
    out.update(missing)
    return out, notes


def read_raw(
    path: str | Path,
    mask_deg: float = DEFAULT_MASK_DEG,
    causal: bool = False,
    systems: tuple[str, ...] = SYSTEMS,
    nav: str | Path | None = None,
    iono: str = "auto",
    smoothing: bool = True,
) -> RawFeed:
    """Run the front end on the u-blox log `path` (or, with `nav`, the RINEX 3 observation file
    `path` and navigation file `nav`) with `systems` (GPS and Galileo by default) and the
    ionosphere model `iono` (`smoothing`: as `front_end`); raise
    `ValueError` naming the file when it is missing or gives no usable epoch."""
    if not Path(path).is_file():
        raise ValueError(f"{path}: raw log not found")
    fe = front_end(
        path, mask_deg, causal=causal, systems=systems, nav=nav, iono=iono, smoothing=smoothing
    )
    used = [i for i, ch in enumerate(fe.plan) if any(s is not None for s in ch)]
    if not used:
        raise ValueError(f"{path}: no epoch has a satellite above the {mask_deg} deg mask")
    epochs = [fe.epochs[i] for i in used]
    time = np.array([unix_gpst(e.week, e.tow) for e in epochs])
    values = {k: v[used] for k, v in channel_values(fe.plan).items() if k != "gnss_epoch"}
    return RawFeed(fe, time, values, _single_point_track(Path(path), fe))


def _single_point_track(path: Path, fe: FrontEnd) -> PosLog:
    """The front end's least-squares fixes (4+ satellites; with both systems, the Galileo clock
    offset solved too) as a solution log."""
    rows = []
    for e in fe.epochs:
        if len(e.sats) < 4:
            continue
        fix = epoch_fix(e.sats)
        if fix.valid:
            lat, lon, h = ecef_to_geodetic(fix.position)
            vn, ve, vd = fix.v_ned
            rows.append((unix_gpst(e.week, e.tow), lat, lon, h, vn, ve, -vd))
    if not rows:
        raise ValueError(f"{path}: no epoch with four usable satellites")
    a = np.array(rows)
    n = len(a)
    return PosLog(
        path,
        a[:, 0],
        np.degrees(a[:, 1]),
        np.degrees(a[:, 2]),
        a[:, 3],
        np.full(n, Q_SINGLE),
        np.full((n, 3), math.nan),
        a[:, 4:7],
        np.full((n, 3), math.nan),
    )
