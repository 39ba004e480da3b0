"""RTKLIB position files (`.pos`, latitude/longitude/height form): the receiver's RTK solution
as the reference and RTKLIB's own single-point solution.

Times are read in either of RTKLIB's forms, `yyyy/mm/dd hh:mm:ss.sss` or `week tow`, and kept
as GPS week and time of week (the files are in GPST). A line that cannot be read is an error
naming the file and line.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import numpy as np

from harness.gnss_raw.gps_time import WEEK_S

#: The GPS time origin.
GPS_EPOCH = datetime(1980, 1, 6)
#: RTKLIB's solution quality flags.
Q_FIX, Q_FLOAT, Q_SINGLE = 1, 2, 5


@dataclass(frozen=True)
class PosFile:
    """Solutions of a `.pos` file: (n,) arrays; lat, lon in deg, height in m (ellipsoidal);
    `v_neu` (n, 3) north, east, up velocity (m/s) when every line has it, else None."""

    week: np.ndarray
    tow: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    height: np.ndarray
    quality: np.ndarray
    n_sats: np.ndarray
    v_neu: np.ndarray | None = None


def _time(fields: list[str]) -> tuple[int, float, int]:
    """(week, tow, index of the first field after the time)."""
    if "/" in fields[0]:
        day = datetime.strptime(fields[0], "%Y/%m/%d")
        h, m, s = fields[1].split(":")
        seconds = (day - GPS_EPOCH).total_seconds() + int(h) * 3600 + int(m) * 60 + float(s)
        week = int(seconds // WEEK_S)
        return week, seconds - week * WEEK_S, 2
    return int(fields[0]), float(fields[1]), 2


def read_pos(path: str | Path) -> PosFile:
    """Read an RTKLIB `.pos` file."""
    rows = []
    for number, line in enumerate(Path(path).read_text().splitlines(), start=1):
        if not line.strip() or line.startswith("%"):
            continue
        fields = line.split()
        try:
            week, tow, i = _time(fields)
            lat, lon, h = (float(v) for v in fields[i : i + 3])
            q, ns = (int(float(v)) for v in fields[i + 3 : i + 5])
            vel = [float(v) for v in fields[i + 13 : i + 16]]
            rows.append((week, tow, lat, lon, h, q, ns, vel if len(vel) == 3 else None))
        except (ValueError, IndexError) as err:
            raise ValueError(f"{path}:{number}: not an RTKLIB lat/lon/height line ({err})") from err
    if not rows:
        raise ValueError(f"{path}: no solutions")
    cols = list(zip(*rows, strict=True))
    return PosFile(
        week=np.array(cols[0], int),
        tow=np.array(cols[1]),
        lat=np.array(cols[2]),
        lon=np.array(cols[3]),
        height=np.array(cols[4]),
        quality=np.array(cols[5], int),
        n_sats=np.array(cols[6], int),
        v_neu=None if any(v is None for v in cols[7]) else np.array(cols[7]),
    )


def match_epochs(tow: np.ndarray, ref_tow: np.ndarray, tolerance: float = 0.01) -> np.ndarray:
    """Index into `ref_tow` (sorted) of the solution within `tolerance` s of each `tow`, -1 if
    none (the receiver's epochs are a few ms off the reference's whole quarter seconds)."""
    tow = np.asarray(tow, float)
    j = np.clip(np.searchsorted(ref_tow, tow), 1, len(ref_tow) - 1)
    nearer = np.where(np.abs(ref_tow[j - 1] - tow) <= np.abs(ref_tow[j] - tow), j - 1, j)
    return np.where(np.abs(ref_tow[nearer] - tow) <= tolerance, nearer, -1)
