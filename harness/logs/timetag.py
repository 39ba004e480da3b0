"""RTKLIB time-tag files (`<log>.tag`): when each byte of a log arrived, in GPST.

Layout (little endian): a 60-byte text header starting `TIMETAG RTKLIB`, a `uint32` tick of
the logging computer, the `uint32` GPST seconds (Unix-style: GPST calendar time counted as if
it were UTC from 1970, no leap seconds) and the `double` fraction of the log's start, then
8-byte records (`uint32` ms since the start, `uint32` file position) written as data arrived:
every byte before that position had arrived by that time.

Arrival times are late by the transport's latency and jitter, so a sample's time is not its
arrival time; `fit_clock` maps the sensor's own clock to GPST through them instead.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.logs.errors import LogError

MAGIC = b"TIMETAG RTKLIB"
HEADER = 60


@dataclass
class TimeTags:
    """A parsed time-tag file.

    Attributes:
        path: the file read.
        start: GPST of the log's start (Unix-style seconds).
        ms: (M,) arrival time of each record, ms after `start`, non-decreasing.
        position: (M,) file position the data had reached by then, non-decreasing.
    """

    path: Path
    start: float
    ms: np.ndarray
    position: np.ndarray

    def arrival(self, end_offset: np.ndarray) -> np.ndarray:
        """GPST by which the bytes up to each `end_offset` had arrived (NaN past the last)."""
        k = np.searchsorted(self.position, end_offset, side="left")
        out = np.full(len(end_offset), np.nan)
        ok = k < len(self.ms)
        out[ok] = self.start + self.ms[k[ok]] * 1e-3
        return out


def read_timetags(path: str | Path) -> TimeTags:
    """Read an RTKLIB time-tag file; raise `LogError` if it is not one or is inconsistent."""
    path = Path(path)
    data = path.read_bytes()
    if len(data) < HEADER + 16 or not data.startswith(MAGIC):
        raise LogError(path, f"not an RTKLIB time-tag file (no {MAGIC.decode()!r} header)")
    _tick, seconds = struct.unpack_from("<II", data, HEADER)
    (fraction,) = struct.unpack_from("<d", data, HEADER + 8)
    body = data[HEADER + 16 :]
    if len(body) % 8:
        body = body[: len(body) // 8 * 8]  # a record cut short by the end of logging
    records = np.frombuffer(body, dtype="<u4").reshape(-1, 2).astype(np.int64)
    if not len(records):
        raise LogError(path, "no time-tag records")
    for col, what in ((0, "time"), (1, "file position")):
        back = np.flatnonzero(np.diff(records[:, col]) < 0)
        if len(back):
            raise LogError(path, f"record {back[0] + 1}: {what} goes backwards")
    if not (0.0 <= fraction < 1.0):
        raise LogError(path, f"start fraction {fraction} is not in [0, 1)")
    return TimeTags(path, seconds + fraction, records[:, 0], records[:, 1])


@dataclass(frozen=True)
class ClockFit:
    """GPST = `gpst0` + `rate` * (clock - `clock0`): a sensor clock mapped to GPST.

    Attributes:
        clock0, gpst0: the reference point (first sample's own time and its GPST).
        rate: GPST seconds per sensor second (1 + drift).
        latency_median, latency_max: arrival minus fitted sample time (s) over the log.
    """

    clock0: float
    gpst0: float
    rate: float
    latency_median: float
    latency_max: float

    def __call__(self, clock: np.ndarray) -> np.ndarray:
        """GPST of sensor times `clock`."""
        return self.gpst0 + self.rate * (np.asarray(clock) - self.clock0)


def fit_clock(clock: np.ndarray, arrival: np.ndarray, path: str | Path) -> ClockFit:
    """Fit the sensor clock to GPST under the arrival times.

    A sample arrives after it was taken, never before: the line through the arrivals is fitted
    by least squares (rate), then lowered to the earliest arrival (offset), so the fastest
    delivery is taken as zero latency. What remains is the sensor's own sampling latency, which
    is the data set's `time_offset` to give.
    """
    ok = np.isfinite(arrival)
    if ok.sum() < 2:
        raise LogError(path, "fewer than two samples have an arrival time in the tag file")
    c, a = np.asarray(clock)[ok], arrival[ok]
    c0 = float(clock[0])
    x = c - c0
    rate, offset = np.polyfit(x, a - a[0], 1)
    if not (0.9 < rate < 1.1):
        raise LogError(path, f"sensor clock runs at {rate:.4f} x GPST: wrong time unit?")
    residual = a - (a[0] + offset + rate * x)
    gpst0 = float(a[0] + offset + residual.min())
    latency = a - (gpst0 + rate * x)
    return ClockFit(c0, gpst0, float(rate), float(np.median(latency)), float(latency.max()))


def tagged_offsets(tags: TimeTags, end_offset: np.ndarray, line: np.ndarray, size: int):
    """The tag file's positions of each line end, and a note on how they were matched.

    A tag file counts the bytes as they arrived. A log recorded with CR LF line ends and later
    stored with LF (git's line-end conversion does this) is one byte per line shorter than its
    tags say; the last tagged position tells which: it equals the file size, or the file size
    plus the number of lines. Neither, beyond a line's length: `LogError`.
    """
    n_lines = int(line[-1])
    last = int(tags.position[-1])
    typical = int(np.median(np.diff(end_offset))) if len(end_offset) > 1 else 1
    as_is, crlf = abs(last - size), abs(last - (size + n_lines))
    if crlf < as_is and crlf <= typical:
        return end_offset + line, "tag positions count CR LF line ends, the file has LF: corrected"
    if as_is <= typical:
        return end_offset, "tag positions match the file"
    raise LogError(
        tags.path,
        f"tags end at byte {last}, the log has {size} bytes ({n_lines} lines): not this log's tags",
    )
