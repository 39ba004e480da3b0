"""GNSS solutions in RTKLIB's position format (`.pos`, as rtknavi/rnx2rtkp/rtkpost write it).

Lines starting with `%` are header; the last of them names the columns. Time is either
calendar GPST (`2025/08/28 17:30:39.749`) or GPS week and seconds (`2370 236239.749`); both
become Unix-style GPST seconds, the time-tag files' scale. Only the geodetic form (latitude,
longitude, height) is read; ECEF or ENU solutions are refused by name. Velocities and their
sigmas are optional (RTKLIB writes them with "output velocity" on).

Bad input: an unparsable line raises `LogError` naming the line; a repeated epoch is skipped
and counted; an epoch going backwards raises.
"""

from __future__ import annotations

import calendar
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness.logs.errors import LogError, Skips

#: Unix-style seconds of the GPS time origin, 1980-01-06 00:00:00.
GPS_EPOCH = 315964800.0
#: Columns after the time, in the order RTKLIB writes them in geodetic form.
GEODETIC = ("lat", "lon", "height", "Q", "ns", "sdn", "sde", "sdu", "sdne", "sdeu", "sdun")
VELOCITY = ("vn", "ve", "vu", "sdvn", "sdve", "sdvu", "sdvne", "sdveu", "sdvun")
#: Solution quality flags.
Q_FIX, Q_FLOAT, Q_SINGLE = 1, 2, 5


@dataclass
class PosLog:
    """A GNSS solution.

    Attributes:
        path: the file read.
        time: (M,) GPST (Unix-style s), strictly increasing.
        lat, lon, height: (M,) deg, deg, m (ellipsoidal).
        q: (M,) quality flag (1 fix, 2 float, 5 single, ...).
        sd: (M, 3) sigmas north, east, up (m).
        vel: (M, 3) north, east, up velocity (m/s), NaN without velocity columns.
        sd_vel: (M, 3) their sigmas (m/s), NaN without.
        skipped: what was skipped, by reason.
    """

    path: Path
    time: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    height: np.ndarray
    q: np.ndarray
    sd: np.ndarray
    vel: np.ndarray
    sd_vel: np.ndarray
    skipped: Skips = field(default_factory=Skips)

    def select(self, keep: np.ndarray) -> PosLog:
        """The epochs where `keep` is true."""
        return PosLog(
            self.path,
            self.time[keep],
            self.lat[keep],
            self.lon[keep],
            self.height[keep],
            self.q[keep],
            self.sd[keep],
            self.vel[keep],
            self.sd_vel[keep],
            self.skipped,
        )


def _gpst(fields: list[str]) -> tuple[float, int]:
    """GPST seconds of a line's time fields and how many fields the time took."""
    if "/" in fields[0]:
        date, clock = fields[0], fields[1]
        y, mo, d = (int(x) for x in date.split("/"))
        h, mi, s = clock.split(":")
        whole = calendar.timegm((y, mo, d, int(h), int(mi), 0, 0, 0, 0))
        return whole + float(s), 2
    return GPS_EPOCH + int(fields[0]) * 604800 + float(fields[1]), 2


def read_pos(path: str | Path) -> PosLog:
    """Read an RTKLIB .pos solution; raise `LogError` where it cannot be trusted."""
    path = Path(path)
    header = ""
    rows: list[list[float]] = []
    skipped = Skips()
    with path.open(encoding="ascii", errors="replace") as f:
        for number, text in enumerate(f, start=1):
            text = text.strip()
            if not text:
                continue
            if text.startswith("%"):
                header = text
                continue
            if "x-ecef" in header or "e-baseline" in header:
                raise LogError(path, "only geodetic (lat/lon/height) solutions are read", number)
            fields = text.split()
            try:
                t, used = _gpst(fields)
                values = [float(x) for x in fields[used:]]
                if len(values) not in (len(GEODETIC) + 2, len(GEODETIC) + 2 + 9):
                    raise ValueError(f"{len(values) + used} fields")
                if not all(np.isfinite(values)):
                    raise ValueError("a non-finite value")
            except (ValueError, IndexError) as e:
                msg = f"cannot read solution line ({e}): {text[:60]!r}"
                raise LogError(path, msg, number) from e
            if rows and t <= rows[-1][0]:
                if t == rows[-1][0]:
                    skipped.add("repeated epoch", number)
                    continue
                raise LogError(path, f"epoch {fields[0]} {fields[1]} goes backwards", number)
            rows.append([t, *values])
    if not rows:
        raise LogError(path, "no solution lines")
    a = np.array([r + [np.nan] * (1 + 13 + 9 - len(r)) for r in rows])
    # columns: t, 11 geodetic, age, ratio, then vn, ve, vu, their sigmas and 3 covariances
    return PosLog(
        path=path,
        time=a[:, 0],
        lat=a[:, 1],
        lon=a[:, 2],
        height=a[:, 3],
        q=a[:, 4].astype(int),
        sd=a[:, 6:9],
        vel=a[:, 14:17],
        sd_vel=a[:, 17:20],
        skipped=skipped,
    )
