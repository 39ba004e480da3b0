"""IMU logs as CSV with declared columns and units.

The columns are named by the data set's config (the file need not have a header): three
accelerometer axes, three gyro axes and a time column, in the sensor's own axes. Units are
declared too (accel `g` or `m/s^2`, gyro `deg/s` or `rad/s`, time `ms` or `s`) and converted
to SI here, so nothing downstream guesses. An IMU that outputs increments (KF-GINS and
Awesome-GINS logs, delta-angle/delta-velocity outputs) names `dvx dvy dvz dtx dty dtz` instead
(velocity increments in `m/s`, angle increments in `rad` or `deg`, each over the interval that
ends at its time stamp): they become the mean rates over those intervals, exactly, and the
first sample, which has no interval, is skipped and counted. Columns are separated by commas
or, with `delimiter = "whitespace"`, by white space; `delimiter = "f64"` reads a binary log of
little-endian doubles, one per named column (KF-GINS's `.bin`).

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
#: Units of increments: velocity, angle.
DVEL_UNITS = {"m/s": 1.0}
DTHETA_UNITS = {"rad": 1.0, "deg": np.pi / 180.0}
#: The columns an IMU log of rates must name.
REQUIRED = ("ax", "ay", "az", "gx", "gy", "gz", "time")
#: The columns an IMU log of increments must name (instead), in the same order.
INCREMENTS = ("dvx", "dvy", "dvz", "dtx", "dty", "dtz", "time")
#: Delimiters a config may name; `f64` is a binary log of little-endian doubles, one per column.
DELIMITERS = {",": ",", "whitespace": None, "f64": None}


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
    delimiter: str = ","

    @property
    def increments(self) -> bool:
        """The log gives increments (`dv*`, `dt*`), not rates."""
        return any(n in self.names for n in INCREMENTS[:6])

    @property
    def required(self) -> tuple[str, ...]:
        """The columns this log must name, accelerometer, gyro, time."""
        return INCREMENTS if self.increments else REQUIRED

    def units(self) -> tuple[dict, dict]:
        """The unit tables of the accelerometer and gyro columns."""
        return (DVEL_UNITS, DTHETA_UNITS) if self.increments else (ACCEL_UNITS, GYRO_UNITS)

    def check(self, where: str) -> None:
        """Raise ValueError naming `where` if a column or unit is missing or unknown."""
        missing = [n for n in self.required if n not in self.names]
        if missing:
            raise ValueError(f"{where}: IMU columns lack {missing}")
        other = REQUIRED if self.increments else INCREMENTS
        mixed = [n for n in other[:6] if n in self.names]
        if mixed:
            raise ValueError(f"{where}: IMU columns mix rates and increments ({mixed})")
        if self.delimiter not in DELIMITERS:
            known = sorted(DELIMITERS)
            raise ValueError(f"{where}: delimiter {self.delimiter!r} is not one of {known}")
        accel_units, gyro_units = self.units()
        for unit, table, what in (
            (self.accel_unit, accel_units, "accel_unit"),
            (self.gyro_unit, gyro_units, "gyro_unit"),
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


def _text_samples(data: bytes, columns: ImuColumns, path: Path, skipped: Skips):
    """(line number, the required values, end offset) of each readable line of a text log."""
    width = len(columns.names)
    index = [columns.names.index(n) for n in columns.required]
    lines = list(_lines(data))
    last = lines[-1][0] if lines else 0
    for number, text, end in lines:
        if number <= columns.header_lines or not text:
            continue
        fields = text.split(DELIMITERS[columns.delimiter])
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
        yield number, values, end


def _binary_samples(data: bytes, columns: ImuColumns, path: Path):
    """(record number, the required values, end offset) of each record of a binary log of
    little-endian doubles, one per named column (KF-GINS's `.bin`)."""
    width = len(columns.names)
    size = 8 * width
    if len(data) % size:
        raise LogError(path, f"{len(data)} bytes are not whole records of {width} doubles")
    a = np.frombuffer(data, dtype="<f8").reshape(-1, width)
    a = a[:, [columns.names.index(n) for n in columns.required]]
    for k, values in enumerate(a.tolist()):
        if not all(np.isfinite(values)):
            raise LogError(path, "a non-finite value", k + 1)
        yield k + 1, values, (k + 1) * size


def read_imu_csv(path: str | Path, columns: ImuColumns) -> ImuLog:
    """Read an IMU log described by `columns`; raise `LogError` on what cannot be trusted.
    (Line numbers are record numbers in a binary log.)"""
    path = Path(path)
    columns.check(str(path))
    data = path.read_bytes()
    skipped = Skips()
    if columns.delimiter == "f64":
        samples = _binary_samples(data, columns, path)
    else:
        samples = _text_samples(data, columns, path, skipped)
    rows, numbers, ends = [], [], []
    for number, values, end in samples:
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
    if len(rows) < 2 + columns.increments:
        raise LogError(path, f"only {len(rows)} readable IMU samples")
    a = np.array(rows)
    accel_units, gyro_units = columns.units()
    time = a[:, 6] * TIME_UNITS[columns.time_unit]
    gyro = a[:, 3:6] * gyro_units[columns.gyro_unit]
    accel = a[:, 0:3] * accel_units[columns.accel_unit]
    line, end = np.array(numbers), np.array(ends)
    if columns.increments:
        # Each increment over the interval that ends at its stamp, as the mean rate there.
        dt = np.diff(time)[:, None]
        gyro, accel = gyro[1:] / dt, accel[1:] / dt
        time, line, end = time[1:], line[1:], end[1:]
        skipped.add("first increment (no interval before it)", numbers[0])
    return ImuLog(
        path=path,
        time=time,
        gyro=gyro,
        accel=accel,
        line=line,
        end_offset=end,
        skipped=skipped,
    )
