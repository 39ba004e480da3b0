"""Read a RINEX 3.0x observation file into the raw epochs the front end takes from a UBX log.

Reading path: an own parser of the fixed-column format (RINEX 3.04, sections 5.1 and 5.2,
Tables A1-A3), not georinex. georinex is well kept but brings xarray and pandas for what is
here a few hundred lines of columns, and it reads a file whole or fails: the front end needs
what the UBX reader gives, a bad or truncated record reported with the file, the line and the
epoch, and the rest of the file used. So each epoch is read on its own; any error in it (a
malformed epoch line, a satellite field or number that does not parse, a line cut inside a
field, fewer satellite records than announced, the file ending inside the epoch) drops that
epoch whole with one `RinexProblem`, and reading resumes at the next epoch line (`>`).

Observables read: per satellite the code (pseudorange, C), carrier phase (L, with its loss of
lock indicator), Doppler (D) and carrier-to-noise (S) of GPS L1 C/A (C1C L1C D1C S1C) and
Galileo E1 (E1-C C1C, E1-B C1B, E1 B+C C1X), and of the second frequencies the dual-frequency
ionosphere takes (`dual_frequency`): GPS L2C (C2L, C2S, C2X), Galileo E5a (C5I, C5Q, C5X) and
E5b (C7I, C7Q, C7X); each signal becomes one `RawMeasurement` with the u-blox sigId the front
end uses for it, so the rest of the chain is the UBX one. The loss of lock indicator gives
`slip` (bit 0: lock lost since the previous epoch) and `half_cycle` (bit 1 clear: no half-cycle
ambiguity); a RINEX file has no lock time. GPS C1X is not C/A but the new L1C signal: like
every other code it becomes a measurement of an unused signal (dropped and counted as such by
the front end), as do the other systems' satellites (dropped as "system not used"). The
observables not read (the other signals' L, D and S) are counted by type in `ignored`. A blank
or zero pseudorange marks the measurement invalid (convbin leaves it blank when u-blox's
prValid is clear). convbin 2.4.3 writes GPS L2C (C2L L2L) from the walk's log but not its
Galileo E5a: from that RINEX pair Galileo keeps Klobuchar under `--iono auto`.

Doppler: RINEX's sign is u-blox's (positive for an approaching satellite, RINEX 3.04 section
5.7), so D1C is used as RXM-RAWX's doMes is.

Time: RINEX 3 observation epochs are in the file's time system (TIME OF FIRST OBS; GPS unless
said otherwise for GPS and mixed files, GAL for Galileo-only ones). GPS is read as is; GAL
(Galileo System Time, steered to GPS time with the same seconds) is read as GPS, the few-ns
offset left in the receiver clock as the front end does for Galileo's ephemeris times; any
other time system (GLO, BDT, QZS, IRN, UTC) is refused with a `RinexError`.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from harness.gnss_raw.ephemeris import L1CA
from harness.gnss_raw.rinex_text import (
    RinexError,
    RinexProblem,
    calendar,
    gps_week_tow,
    label,
    number,
    read_lines,
    rinex_version,
)
from harness.gnss_raw.rinex_text import field as column
from harness.gnss_raw.ubx_log import RawEpoch, RawMeasurement

#: RINEX system letter -> the system names of `ubx_log.GNSS_NAMES`.
SYSTEM_NAMES = {
    "G": "GPS",
    "E": "Galileo",
    "S": "SBAS",
    "C": "BeiDou",
    "J": "QZSS",
    "R": "GLONASS",
    "I": "IRNSS",
}
#: (system, RINEX band and attribute) -> u-blox sigId of the signals the front end uses.
SIGNAL_IDS = {
    ("GPS", "1C"): L1CA,
    ("Galileo", "1C"): 0,
    ("Galileo", "1B"): 1,
    ("Galileo", "1X"): 0,
    # Second frequencies (u-blox: GPS 3 L2 CL, 4 L2 CM; Galileo 3/4 E5a I/Q, 5/6 E5b I/Q).
    ("GPS", "2L"): 3,
    ("GPS", "2X"): 3,
    ("GPS", "2S"): 4,
    ("Galileo", "5I"): 3,
    ("Galileo", "5Q"): 4,
    ("Galileo", "5X"): 4,
    ("Galileo", "7I"): 5,
    ("Galileo", "7Q"): 6,
    ("Galileo", "7X"): 6,
}
#: sigId given to every other signal: not one the front end uses.
OTHER_SIGNAL = -1
#: The time systems whose epochs are read as GPS time.
TIME_SYSTEMS = ("GPS", "GAL")
#: Width of one observation in a satellite record: F14.3, LLI (I1), signal strength (I1).
OBS_WIDTH = 16


@dataclass
class RinexObs:
    """Everything read from one RINEX observation file.

    Attributes:
        path: the file.
        version: its RINEX version (3.0x).
        time_system: the epochs' time system ("GPS" or "GAL", read as GPS).
        types: system letter -> its observation types in record order (SYS / # / OBS TYPES).
        epochs: the epochs read whole, as `RawEpoch`s (offset: the epoch line's number).
        problems: records not used, with file, line and epoch.
        ignored: observation type (with system: "G L1C") -> values present but not read.
        event_records: header, event and cycle-slip records of epoch flags 2-6, skipped.
    """

    path: str
    version: float = 0.0
    time_system: str = "GPS"
    types: dict[str, list[str]] = field(default_factory=dict)
    epochs: list[RawEpoch] = field(default_factory=list)
    problems: list[RinexProblem] = field(default_factory=list)
    ignored: Counter = field(default_factory=Counter)
    event_records: int = 0

    def summary(self) -> str:
        """One line: what the file held."""
        n = sum(len(e.measurements) for e in self.epochs)
        kinds = ", ".join(f"{k}: {' '.join(v)}" for k, v in self.types.items())
        return (
            f"{self.path}: RINEX {self.version:.2f} observations ({self.time_system} time),"
            f" {len(self.epochs)} epochs, {n} signal measurements ({kinds}),"
            f" {sum(self.ignored.values())} observations of other types not read"
        )


def _header(lines: list[str], obs: RinexObs) -> int:
    """Read the header into `obs`; the index of the first line after it."""
    obs.version = rinex_version(lines, obs.path, "O", "observation")
    file_system = column(lines[0], 40, 1)
    stated = ""
    pending: tuple[str, int] | None = None  # (system, types still to come) of SYS / # / OBS TYPES
    for i, line in enumerate(lines[1:], start=1):
        what = label(line)
        if what == "END OF HEADER":
            break
        if what == "SYS / # / OBS TYPES":
            if line[0] != " ":
                pending = (line[0], int(line[3:6]))
                obs.types[line[0]] = []
            if pending is None:
                text = "OBS TYPES continuation without a system"
                raise RinexError(f"{obs.path}: line {i + 1}: {text}")
            system, n = pending
            names = line[7:58].split()
            obs.types[system] += names[: n - len(obs.types[system])]
        elif what == "TIME OF FIRST OBS":
            stated = line[48:51].strip()
    else:
        raise RinexError(f"{obs.path}: no END OF HEADER")
    default = "GAL" if file_system == "E" else "GPS"
    obs.time_system = stated or default
    if obs.time_system not in TIME_SYSTEMS:
        raise RinexError(
            f"{obs.path}: time system {obs.time_system} (TIME OF FIRST OBS): only GPS time"
            " (and GAL, read as GPS) epochs are read"
        )
    if not obs.types:
        raise RinexError(f"{obs.path}: no SYS / # / OBS TYPES in the header")
    return i + 1


class _EpochError(ValueError):
    """One epoch that cannot be used; `line` is the 0-based index of the line at fault."""

    def __init__(self, line: int, text: str) -> None:
        super().__init__(text)
        self.line = line


def _satellite(line: str, types: list[str], system: str, ignored: Counter) -> list[RawMeasurement]:
    """The signal measurements of one satellite record (`types`: its system's observation
    types). Raises ValueError for a value that does not parse or a line cut inside a field."""
    name = SYSTEM_NAMES.get(system, system)
    sv = int(line[1:3])
    values: dict[str, float] = {}
    lli: dict[str, int] = {}
    for k, kind in enumerate(types):
        start = 3 + OBS_WIDTH * k
        text = line[start : start + 14]
        if text.strip() and len(text) < 14:
            raise ValueError(f"{line[:3]} {kind}: line ends inside the value ({text.strip()!r})")
        value = number(text)
        if value is not None:
            values[kind] = value
            flag = line[start + 14 : start + 15].strip()
            lli[kind] = int(flag) if flag else 0
    out = []
    codes = [kind[1:] for kind in types if kind[0] == "C"]
    for code in codes:
        pr = values.get("C" + code)
        signal = SIGNAL_IDS.get((name, code), OTHER_SIGNAL)
        read = signal != OTHER_SIGNAL
        doppler = values.get("D" + code, 0.0) if read else 0.0
        cno = values.get("S" + code, 0.0) if read else 0.0
        carrier = values.get("L" + code, 0.0) if read else 0.0
        flags = lli.get("L" + code, 0)
        if pr is None and not any(k + code in values for k in "LDS"):
            continue  # the satellite has no observation of this signal at this epoch
        out.append(
            RawMeasurement(
                name,
                sv,
                signal,
                pr or 0.0,
                doppler,
                cno,
                bool(pr),
                0,
                carrier=carrier,
                cp_valid=carrier != 0.0,
                half_cycle=not flags & 2,
                slip=bool(flags & 1),
            )  # fmt: skip
        )
    for kind in values:
        used = kind[0] == "C" or (kind[0] in "LDS" and (name, kind[1:]) in SIGNAL_IDS)
        if not used:
            ignored[f"{system} {kind}"] += 1
    return out


def _epoch(lines: list[str], i: int, obs: RinexObs) -> tuple[RawEpoch | None, int]:
    """The epoch whose `>` line is `lines[i]` (None for an event epoch) and the index of the
    line after it. Raises _EpochError."""
    head = lines[i]
    try:
        y, mo, d, h, mi, s = calendar(head, 2, 11)
        flag = int(column(head, 31, 1))
        n = int(column(head, 32, 3))
    except ValueError as err:
        raise _EpochError(i, f"unreadable epoch line: {err}") from None
    if flag > 1:  # 2-5: n header or event lines; 6: n cycle-slip records: none are observations
        obs.event_records += n
        if i + n >= len(lines):
            text = f"file ends inside the {n} records of an event (flag {flag})"
            raise _EpochError(len(lines) - 1, text)
        return None, i + 1 + n
    week, tow = gps_week_tow(y, mo, d, h, mi, s)
    measurements: list[RawMeasurement] = []
    for k in range(n):
        j = i + 1 + k
        if j >= len(lines):
            raise _EpochError(j - 1, f"file ends after {k} of {n} satellite records")
        line = lines[j]
        if line.startswith(">"):
            raise _EpochError(j, f"next epoch after {k} of {n} satellite records")
        system = line[:1]
        types = obs.types.get(system)
        if types is None:
            raise _EpochError(j, f"satellite {line[:3]!r}: system not in the header's OBS TYPES")
        try:
            measurements += _satellite(line, types, system, obs.ignored)
        except ValueError as err:
            raise _EpochError(j, f"satellite record {line[:3]!r}: {err}") from None
    return RawEpoch(week, tow, tuple(measurements), offset=i + 1), i + 1 + n


def read_obs(path: str | Path) -> RinexObs:
    """Read the RINEX 3.0x observation file `path`: a `RinexError` if it cannot be read at all
    (missing, not RINEX 3 observations, another time system); each bad or truncated epoch is
    listed in `problems` and the rest is used."""
    obs = RinexObs(path=str(path))
    lines = read_lines(path, "observation")
    i = _header(lines, obs)
    while i < len(lines):
        line = lines[i]
        if not line.startswith(">"):
            if line.strip():
                obs.problems.append(
                    RinexProblem(obs.path, i + 1, _where(obs), "line outside an epoch, skipped")
                )
            i += 1
            continue
        try:
            epoch, i = _epoch(lines, i, obs)
        except _EpochError as err:
            where = f"epoch {line[2:29].strip()}"
            text = f"{err}; epoch dropped"
            obs.problems.append(RinexProblem(obs.path, err.line + 1, where, text))
            i = _next_epoch(lines, i + 1)
            continue
        if epoch is not None:
            obs.epochs.append(epoch)
    return obs


def _where(obs: RinexObs) -> str:
    """The last epoch read, for a problem outside any epoch."""
    if not obs.epochs:
        return "before the first epoch"
    e = obs.epochs[-1]
    return f"after epoch GPS week {e.week} tow {e.tow:.3f}"


def _next_epoch(lines: list[str], i: int) -> int:
    """The index of the next epoch line (`>`) from `i`, or the end."""
    while i < len(lines) and not lines[i].startswith(">"):
        i += 1
    return i
