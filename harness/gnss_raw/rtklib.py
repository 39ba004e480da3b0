"""RTKLIB (Debian package `rtklib`) as the independent yardstick: `convbin` turns the UBX log
into RINEX 3, `rnx2rtkp` computes its single-point solution with the same systems, signals,
elevation mask and models as this package (GPS L1 C/A and Galileo E1, Saastamoinen; broadcast
Klobuchar, or with `--iono auto|dual` its dual-frequency ionosphere-free solution, which
rnx2rtkp 2.4.3 forms for GPS L1/L2 only: it pairs Galileo E1 with E5b alone).

Galileo: convbin (2.4.3) decodes no Galileo ephemeris from the walk's log, although its E1-B
pages hold every word type 1-5 and word type 0 with GST (its trace shows it reading this
receiver's E5a F/NAV pages, also eight words, as I/NAV pages and refusing them as even/odd
errors; why the I/NAV pages give it no set is not traced further). So the Galileo records are
ours: the sets decoded by `inav` and `galileo_ephemeris`, written as RINEX 3.04 Galileo records
(`galileo_record`) beside convbin's GPS records in one mixed navigation file (`mixed_nav`).
From there on RTKLIB computes the Galileo orbits, clocks (with its own relativistic term and
BGD), light time, corrections and its own Galileo-GPS receiver clock offset independently of
this package's code: it is the yardstick for everything but the decoding of the pages, which
the tests check field by field against an encoder of their own.

The records' data-source field is 513 (RINEX 3.04 Table A8: bit 0, I/NAV from E1-B; bit 9,
clock and SISA for the E1,E5b combination): the sets come from E1-B pages alone, so bit 2
(I/NAV from E5b-I, which 517 would add) is left clear; rnx2rtkp uses the records so written.
"""

from __future__ import annotations

import math
import shutil
import subprocess
from datetime import timedelta
from pathlib import Path

from harness.gnss_raw.ephemeris import EphemerisStore
from harness.gnss_raw.galileo_ephemeris import GalileoEphemeris
from harness.gnss_raw.gps_time import WEEK_S
from harness.gnss_raw.reference import GPS_EPOCH

#: RTKLIB's satellite numbers (Debian's build): GPS PRN 1..32, then 27 GLONASS slots, then
#: Galileo E01..E36 from 60.
GALILEO_FIRST_SAT = 32 + 27 + 1
#: rnx2rtkp's `pos1-navsys` bit of each system.
NAVSYS = {"GPS": 1, "Galileo": 8}
#: RINEX 3.04 Galileo data sources: I/NAV E1-B (bit 0), clock for E1,E5b (bit 9).
DATA_SOURCES_INAV_E1B = (1 << 0) | (1 << 9)

#: rnx2rtkp options for a single-point solution matching this package's models.
SPP_OPTIONS = """pos1-posmode       =single
pos1-frequency     =l1
pos1-elmask        ={mask_deg}
pos1-ionoopt       ={iono}
pos1-tropopt       ={tropo}
pos1-navsys        ={navsys}
out-solformat      =llh
out-timesys        =gpst
out-timeform       =tow
"""


def available() -> bool:
    """Both RTKLIB programs are on the PATH."""
    return shutil.which("convbin") is not None and shutil.which("rnx2rtkp") is not None


def to_rinex(ubx: str | Path, out_dir: str | Path, doppler_snr: bool = False) -> tuple[Path, Path]:
    """RINEX 3.04 observation and navigation files of a UBX log (convbin); `doppler_snr` adds
    the Doppler and signal strength observables (D, S: convbin's -od -os) to code and phase."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    obs, nav = out_dir / "log.obs", out_dir / "log.nav"
    cmd = ["convbin", "-r", "ubx", "-v", "3.04", "-o", str(obs), "-n", str(nav), str(ubx)]
    if doppler_snr:
        cmd[-1:-1] = ["-od", "-os"]
    subprocess.run(cmd, check=True, capture_output=True)
    return obs, nav


def spp(
    obs: Path,
    nav: Path,
    out: Path,
    mask_deg: float,
    iono: bool = True,
    tropo: bool = True,
    trace: bool = False,
    systems: tuple[str, ...] = ("GPS",),
    dual: bool = False,
) -> Path:
    """rnx2rtkp single-point solution to `out` (`.pos`); `iono`, `tropo` False turn the
    Klobuchar and Saastamoinen models off (rnx2rtkp's own defaults are off); `trace` also
    writes `out.trace` (level 4); `systems` are those used (Galileo needs a navigation file
    with Galileo records: `mixed_nav`). `dual` solves on the ionosphere-free code combination
    instead of Klobuchar (`pos1-ionoopt=dual-freq`, frequencies L1+L2): GPS L1/L2 with the
    broadcast clock and no T_GD; Galileo only E1/E5b (rnx2rtkp 2.4.3's pntpos), so a Galileo
    satellite without E5b (the walk's) is left out of it."""
    conf = out.with_suffix(".conf")
    iono = "dual-freq" if dual else ("brdc" if iono else "off")
    tropo = "saas" if tropo else "off"
    navsys = sum(NAVSYS[name] for name in set(systems))
    text = SPP_OPTIONS.format(mask_deg=mask_deg, iono=iono, tropo=tropo, navsys=navsys)
    if dual:
        text = text.replace("=l1\n", "=l1+2\n")
    conf.write_text(text)
    cmd = ["rnx2rtkp", "-k", str(conf), "-o", str(out), str(obs), str(nav)]
    if trace:
        cmd[1:1] = ["-x", "4"]
    subprocess.run(cmd, check=True, capture_output=True)
    return out


def trace_satellites(trace: Path) -> list[tuple[str, int, tuple[float, float, float], float]]:
    """(transmission time text, RTKLIB satellite number (`satellite`), ECEF position (m), clock
    (ns)) of every satellite that rnx2rtkp's level-4 trace positions (lines `sat=NN rs=x y z
    dts=...`, zeros skipped)."""
    out = []
    for line in trace.read_text().splitlines():
        if " rs=" not in line or " dts=" not in line:
            continue
        head, rest = line.split(" sat=")
        prn_text, rest = rest.split(" rs=")
        xyz_text, rest = rest.split(" dts=")
        xyz = tuple(float(v) for v in xyz_text.split())
        if xyz == (0.0, 0.0, 0.0):
            continue
        out.append((head[2:].strip(), int(prn_text), xyz, float(rest.split()[0])))
    return out


def sisa_m(index: int) -> float:
    """Signal-in-space accuracy (m) of a SISA index (Galileo ICD 5.1.11); -1 for "no accuracy
    prediction available" (255) and the spare indices, as RINEX writes it."""
    if index < 50:
        return index * 0.01
    if index < 75:
        return 0.5 + (index - 50) * 0.02
    if index < 100:
        return 1.0 + (index - 75) * 0.04
    if index < 126:
        return 2.0 + (index - 100) * 0.16
    return -1.0


def rinex_health(eph: GalileoEphemeris) -> int:
    """The RINEX 3.04 Galileo SV health field: E1-B DVS (bit 0), E1-B HS (bits 1-2), E5a DVS and
    HS (bits 3-5, not broadcast on I/NAV: 0), E5b DVS (bit 6), E5b HS (bits 7-8)."""
    w5 = eph.w5
    return w5.e1b_dvs | w5.e1b_hs << 1 | w5.e5b_dvs << 6 | w5.e5b_hs << 7


def _number(value: float) -> str:
    """A RINEX navigation number: 19 characters, 12 decimals."""
    return f"{value:19.12E}"


def galileo_record(eph: GalileoEphemeris) -> str:
    """One RINEX 3.04 Galileo navigation record (eight lines) of `eph`. Times: toc as a GST
    calendar epoch (GST reads as GPS time, `galileo_ephemeris`), toe in s of the week, the week
    as RINEX wants it (aligned with GPS's: GST week + 1024), the transmission time as the
    receive time of the epoch before the page that completed the set (GPS s of week)."""
    w1, w2, w3, w4, w5 = eph.w1, eph.w2, eph.w3, eph.w4, eph.w5
    toc_week = eph.gps_week + round((w1.toe - w4.toc) / WEEK_S)
    toc = GPS_EPOCH + timedelta(seconds=toc_week * WEEK_S + w4.toc)
    head = f"E{eph.prn:02d} {toc:%Y %m %d %H %M %S}"
    rows = [
        (w4.af0, w4.af1, w4.af2),
        (w1.iodnav, w3.crs, w3.delta_n, w1.m0),
        (w3.cuc, w1.e, w3.cus, w1.sqrt_a),
        (w1.toe, w4.cic, w2.omega0, w4.cis),
        (w2.i0, w3.crc, w2.omega, w3.omega_dot),
        (w2.idot, DATA_SOURCES_INAV_E1B, eph.gps_week, 0.0),
        (sisa_m(w3.sisa), rinex_health(eph), w5.bgd_e1_e5a, w5.bgd_e1_e5b),
        (math.floor(eph.received_tow), 0.0, 0.0, 0.0),
    ]
    lines = [head + "".join(_number(v) for v in rows[0])]
    lines += ["    " + "".join(_number(v) for v in row) for row in rows[1:]]
    return "\n".join(lines) + "\n"


def mixed_nav(gps_nav: Path, store: EphemerisStore, out: Path) -> Path:
    """A mixed RINEX 3.04 navigation file `out`: convbin's file `gps_nav` (its header and GPS
    records) followed by a record of every Galileo ephemeris in `store`."""
    text = gps_nav.read_text()
    if not text.endswith("\n"):
        text += "\n"
    for _, sets in sorted(store.galileo.items()):
        text += "".join(galileo_record(e) for e in sets)
    out.write_text(text)
    return out


def satellite(sat: int) -> tuple[str, int]:
    """(system, PRN) of an RTKLIB satellite number ("other" for the systems not used here)."""
    if 1 <= sat <= 32:
        return "GPS", sat
    if GALILEO_FIRST_SAT <= sat < GALILEO_FIRST_SAT + 36:
        return "Galileo", sat - GALILEO_FIRST_SAT + 1
    return "other", sat


def trace_sigmas(trace: Path) -> dict[str, dict[int, float]]:
    """Observation time text -> RTKLIB satellite number -> the pseudorange sigma (m) rnx2rtkp's
    single-point solution weighted it with at its last iteration (level-4 trace lines
    `sat=NN azel=... res=... sig=...` after each `rtkpos : time=...`)."""
    out: dict[str, dict[int, float]] = {}
    current: dict[int, float] = {}
    for line in trace.read_text().splitlines():
        if line.startswith("3 rtkpos  : time="):
            current = out.setdefault(line.split("time=")[1].split(" n=")[0], {})
        elif line.startswith("4 sat=") and " sig=" in line:
            current[int(line[6:9])] = float(line.split("sig=")[1].split()[0])
    return out
