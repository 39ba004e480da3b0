"""Read a u-blox UBX log: the raw measurements (RXM-RAWX) and navigation subframes (RXM-SFRBX).

The two payloads are decoded here with `struct` from the layouts of u-blox's interface
description (RXM-RAWX version 1, RXM-SFRBX version 2); pyubx2, the maintained Python UBX
decoder, checks this decoding in the tests but is not used to read: it takes some 50 ms per
message on this machine (a minute for a two-minute log), this code a few milliseconds in all.
The framing is done here too, so that a damaged or truncated message is reported with its
byte offset and the epoch it falls in, and reading goes on from the next sync word: one bad
message loses only itself.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

SYNC = b"\xb5\x62"
#: (class, id) of the messages used.
RAWX, SFRBX = (0x02, 0x15), (0x02, 0x13)
#: u-blox gnssId numbers and their names.
GNSS_NAMES = {0: "GPS", 1: "SBAS", 2: "Galileo", 3: "BeiDou", 5: "QZSS", 6: "GLONASS"}


@dataclass(frozen=True)
class RawMeasurement:
    """One signal of one satellite at one epoch (RXM-RAWX).

    Attributes:
        gnss: system name ("GPS", "Galileo", ...).
        sv: satellite number in its system (the PRN for GPS).
        signal: u-blox sigId (GPS: 0 L1 C/A, 3 L2 CL, 4 L2 CM, 6 L5 I, 7 L5 Q; Galileo: 0 E1 C,
            1 E1 B, 3 E5a I, 4 E5a Q, 5 E5b I, 6 E5b Q, 8 E6 B).
        pr: pseudorange (m).
        doppler: Doppler (Hz), positive for an approaching satellite (u-blox's sign).
        cno: carrier-to-noise density (dB-Hz).
        pr_valid: the receiver marks the pseudorange valid.
        locktime: carrier lock time (ms; 0 where unknown: a RINEX file has none).
        carrier: carrier phase (cycles; the sign of the pseudorange, RINEX's and cpMes's).
        cp_valid: the receiver marks the carrier phase valid (trkStat bit 1).
        half_cycle: its half-cycle ambiguity is resolved (trkStat bit 2; RINEX: LLI bit 1
            clear).
        sub_half: half a cycle was subtracted from it (trkStat bit 3; RINEX: never).
        slip: the file flags a loss of lock since the previous epoch (RINEX LLI bit 0; a UBX
            log says it by its lock time instead).
    """

    gnss: str
    sv: int
    signal: int
    pr: float
    doppler: float
    cno: float
    pr_valid: bool
    locktime: int
    carrier: float = 0.0
    cp_valid: bool = False
    half_cycle: bool = False
    sub_half: bool = False
    slip: bool = False


@dataclass(frozen=True)
class RawEpoch:
    """Measurements at one receive time: GPS week and receiver time of week (s), and the byte
    offset of their message in the file."""

    week: int
    tow: float
    measurements: tuple[RawMeasurement, ...]
    offset: int = -1


@dataclass(frozen=True)
class Subframe:
    """One navigation-message subframe (RXM-SFRBX) as the receiver passed it on.

    Attributes:
        gnss, sv, signal: as in RawMeasurement.
        words: the data words (u-blox layout: for GPS L1 C/A ten words, data in bits 29..6).
        week: GPS week of the last epoch read before it (to resolve the 10-bit week).
        tow: time of week of that epoch (s): when the subframe was known at the latest.
    """

    gnss: str
    sv: int
    signal: int
    words: tuple[int, ...]
    week: int
    tow: float = -1.0


@dataclass(frozen=True)
class ReadProblem:
    """A part of the file that could not be used, with where it is."""

    path: str
    offset: int
    epoch: str
    text: str

    def __str__(self) -> str:
        return f"{self.path}: byte {self.offset} ({self.epoch}): {self.text}"


@dataclass
class UbxLog:
    """Everything read from one UBX file."""

    path: str
    epochs: list[RawEpoch] = field(default_factory=list)
    subframes: list[Subframe] = field(default_factory=list)
    problems: list[ReadProblem] = field(default_factory=list)
    other_messages: int = 0
    skipped_bytes: int = 0

    def summary(self) -> str:
        """One line: what the file held."""
        return (
            f"{self.path}: {len(self.epochs)} epochs, {len(self.subframes)} subframes,"
            f" {self.other_messages} other UBX messages, {self.skipped_bytes} non-UBX bytes"
        )


def _checksum(body: bytes) -> bytes:
    a = b = 0
    for byte in body:
        a = (a + byte) & 0xFF
        b = (b + a) & 0xFF
    return bytes((a, b))


_RAWX_HEAD = struct.Struct("<dHbBBB2x")
_RAWX_MEAS = struct.Struct("<ddfBBBBHBBBBBx")
_SFRBX_HEAD = struct.Struct("<BBBBBBBx")


def _rawx(payload: bytes, offset: int) -> RawEpoch:
    tow, week, _leap, n, _stat, _version = _RAWX_HEAD.unpack_from(payload, 0)
    if len(payload) != 16 + 32 * n:
        raise ValueError(f"RXM-RAWX of {len(payload)} bytes for {n} measurements")
    meas = []
    for i in range(n):
        pr, cp, dop, gnss, sv, sig, _f, lock, cno, _prs, _cps, _ds, trk = _RAWX_MEAS.unpack_from(
            payload, 16 + 32 * i
        )
        name = GNSS_NAMES.get(gnss, str(gnss))
        meas.append(
            RawMeasurement(
                name, sv, sig, pr, float(dop), float(cno), bool(trk & 1), lock,
                carrier=cp, cp_valid=bool(trk & 2), half_cycle=bool(trk & 4),
                sub_half=bool(trk & 8),
            )
        )  # fmt: skip
    return RawEpoch(week=week, tow=tow, measurements=tuple(meas), offset=offset)


def _sfrbx(payload: bytes, week: int, tow: float) -> Subframe:
    gnss, sv, sig, _f, n, _chn, _version = _SFRBX_HEAD.unpack_from(payload, 0)
    if len(payload) != 8 + 4 * n:
        raise ValueError(f"RXM-SFRBX of {len(payload)} bytes for {n} words")
    words = struct.unpack_from(f"<{n}I", payload, 8)
    return Subframe(GNSS_NAMES.get(gnss, str(gnss)), sv, sig, words, week, tow)


def read_ubx(path: str | Path) -> UbxLog:
    """Read `path`; damaged messages are listed in `problems` and the rest is used."""
    data = Path(path).read_bytes()
    log = UbxLog(path=str(path))
    where = "before the first epoch"
    week, tow = 0, -1.0
    pos = 0
    while True:
        start = data.find(SYNC, pos)
        if start < 0:
            log.skipped_bytes += len(data) - pos
            break
        log.skipped_bytes += start - pos
        if start + 6 > len(data):
            log.problems.append(ReadProblem(log.path, start, where, "truncated message header"))
            break
        length = int.from_bytes(data[start + 4 : start + 6], "little")
        end = start + 6 + length + 2
        if end > len(data):
            text = f"truncated message: {length}-byte payload, file ends {end - len(data)} short"
            log.problems.append(ReadProblem(log.path, start, where, text))
            break
        frame = data[start:end]
        if _checksum(frame[2:-2]) != frame[-2:]:
            kind = f"class 0x{frame[2]:02x} id 0x{frame[3]:02x}"
            text = f"checksum mismatch ({kind}), message skipped"
            log.problems.append(ReadProblem(log.path, start, where, text))
            pos = start + 2  # the length may be the damaged part: resynchronize on the next sync
            continue
        pos = end
        kind = (frame[2], frame[3])
        if kind not in (RAWX, SFRBX):
            log.other_messages += 1
            continue
        payload = frame[6:-2]
        try:
            if kind == RAWX:
                epoch = _rawx(payload, start)
                log.epochs.append(epoch)
                week, tow = epoch.week, epoch.tow
                where = f"after epoch GPS week {epoch.week} tow {epoch.tow:.3f}"
            else:
                log.subframes.append(_sfrbx(payload, week, tow))
        except (struct.error, ValueError) as err:
            log.problems.append(ReadProblem(log.path, start, where, f"undecodable: {err}"))
    return log
