"""IMU logs as CSV with declared columns and units.

The columns are named by the data set's config (the file need not have a header): three
accelerometer axes, three gyro axes and a time column, in the sensor's own axes. Units are
declared too (accel `g` or `m/s^2`, gyro `deg/s` or `rad/s`, time `ms` or `s`) and converted
to SI here, so nothing downstream guesses.

Bad input: a line that cannot be parsed is skipped and counted when it is the first or last line
(loggers cut them when they start or stop mid-line) and otherwise raises `LogError` naming the
line, unless `skip_bad_lines` (then counted). A line whose time equals the previous one is a
duplicate, skipped and counted; a time going backwards raises.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness.logs.errors import LogError, Skips

#: Standard gravity (m/s^2), for accelerometers that report in g.
G0 = 9.80665
ACCEL_UNITS = {"g": G0, "m/s^2": 1.0}
GYRO_UNITS = {"deg/s": np.pi / 180.0, "rad/s": 1.0}
TIME_UNITS = {"ms": 1e-3, "s": 1.0}
#: The columns an IMU log must name.
REQUIRED = ("ax", "ay", "az", "gx", "gy", "gz", "time")


@dataclass(frozen=True)
class ImuColumns:
    """How to read an IMU CSV.

    Attributes:
        names: one name per CSV column; must include every name of `REQUIRED` (others ignored).
        accel_unit, gyro_unit, time_unit: units of those columns (keys of the *_UNITS tables).
        header_lines: lines to skip at the top.
        skip_bad_lines: count and skip unparsable lines in the middle instead of raising.
    """

    names: tuple[str, ...]
    accel_unit: str = "m/s^2"
    gyro_unit: str = "rad/s"
    time_unit: str = "s"
    header_lines: int = 0
    skip_bad_lines: bool = False

    def check(self, where: str) -> None:
        """Raise ValueError naming `where` if a column or unit is missing or unknown."""
        missing = [n for n in REQUIRED if n not in self.names]
        if missing:
            raise ValueError(f"{where}: IMU columns lack {missing}")
        for unit, table, what in (
            (self.accel_unit, ACCEL_UNITS, "accel_unit"),
            (self.gyro_unit, GYRO_UNITS, "gyro_unit"),
            (self.time_unit, TIME_UNITS, "time_unit"),
        ):
            if unit not in table:
                raise ValueError(f"{where}: {what} {unit!r} is not one of {sorted(table)}")


@dataclass
class ImuLog:
    """The samples of an IMU log, in SI units and the sensor's axes.

    Attributes:
        path: the file read.
        time: (N,) time stamps in the file's own clock (s), strictly increasing.
        gyro: (N, 3) angular rate (rad/s).
        accel: (N, 3) specific force (m/s^2).
        line: (N,) 1-based line number of each sample.
        end_offset: (N,) byte offset just past each sample's line (for time-tag files).
        skipped: what was skipped, by reason.
    """

    path: Path
    time: np.ndarray
    gyro: np.ndarray
    accel: np.ndarray
    line: np.ndarray
    end_offset: np.ndarray
    skipped: Skips = field(default_factory=Skips)


def _lines(data: bytes):
    """(line number, text, end offset) of each line of `data`."""
    start = 0
    number = 0
    while start < len(data):
        stop = data.find(b"\n", start)
        end = len(data) if stop < 0 else stop + 1
        number += 1
        yield number, data[start:end].decode("ascii", errors="replace").strip(), end
        start = end


def read_imu_csv(path: str | Path, columns: ImuColumns) -> ImuLog:
    """Read an IMU CSV described by `columns`; raise `LogError` on what cannot be trusted."""
    path = Path(path)
    columns.check(str(path))
    data = path.read_bytes()
    width = len(columns.names)
    index = [columns.names.index(n) for n in REQUIRED]
    lines = list(_lines(data))
    last = lines[-1][0] if lines else 0
    rows, numbers, ends = [], [], []
    skipped = Skips()
    for number, text, end in lines:
        if number <= columns.header_lines or not text:
            continue
        fields = text.split(",")
        try:
            if len(fields) != width:
                raise ValueError(f"{len(fields)} fields, expected {width}")
            values = [float(fields[i]) for i in index]
            if not all(np.isfinite(values)):
                raise ValueError("a non-finite value")
        except ValueError as e:
            edge = number in (columns.header_lines + 1, last)
            if edge or columns.skip_bad_lines:
                skipped.add("truncated edge line" if edge else "unparsable line", number)
                continue
            raise LogError(path, f"cannot read IMU sample ({e}): {text[:60]!r}", number) from e
        if rows and values[6] <= rows[-1][6]:
            if values[6] == rows[-1][6]:
                skipped.add("duplicate time stamp", number)
                continue
            raise LogError(
                path,
                f"time stamp {values[6]} goes back from {rows[-1][6]} (line {numbers[-1]})",
                number,
            )
        rows.append(values)
        numbers.append(number)
        ends.append(end)
    if len(rows) < 2:
        raise LogError(path, f"only {len(rows)} readable IMU samples")
    a = np.array(rows)
    return ImuLog(
        path=path,
        time=a[:, 6] * TIME_UNITS[columns.time_unit],
        gyro=a[:, 3:6] * GYRO_UNITS[columns.gyro_unit],
        accel=a[:, 0:3] * ACCEL_UNITS[columns.accel_unit],
        line=np.array(numbers),
        end_offset=np.array(ends),
        skipped=skipped,
    )
