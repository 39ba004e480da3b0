"""RTKLIB (Debian package `rtklib`) as the independent yardstick: `convbin` turns the UBX log
into RINEX 3, `rnx2rtkp` computes its single-point solution with the same systems, signal,
elevation mask and models as this package (GPS L1 C/A, broadcast Klobuchar, Saastamoinen)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

#: rnx2rtkp options for a single-point solution matching this package's models.
SPP_OPTIONS = """pos1-posmode       =single
pos1-frequency     =l1
pos1-elmask        ={mask_deg}
pos1-ionoopt       ={iono}
pos1-tropopt       ={tropo}
pos1-navsys        =1
out-solformat      =llh
out-timesys        =gpst
out-timeform       =tow
"""


def available() -> bool:
    """Both RTKLIB programs are on the PATH."""
    return shutil.which("convbin") is not None and shutil.which("rnx2rtkp") is not None


def to_rinex(ubx: str | Path, out_dir: str | Path) -> tuple[Path, Path]:
    """RINEX 3.04 observation and navigation files of a UBX log (convbin)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    obs, nav = out_dir / "log.obs", out_dir / "log.nav"
    cmd = ["convbin", "-r", "ubx", "-v", "3.04", "-o", str(obs), "-n", str(nav), str(ubx)]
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
) -> Path:
    """rnx2rtkp single-point solution to `out` (`.pos`); `iono`, `tropo` False turn the
    Klobuchar and Saastamoinen models off (rnx2rtkp's own defaults are off); `trace` also
    writes `out.trace` (level 4)."""
    conf = out.with_suffix(".conf")
    iono, tropo = ("brdc" if iono else "off"), ("saas" if tropo else "off")
    conf.write_text(SPP_OPTIONS.format(mask_deg=mask_deg, iono=iono, tropo=tropo))
    cmd = ["rnx2rtkp", "-k", str(conf), "-o", str(out), str(obs), str(nav)]
    if trace:
        cmd[1:1] = ["-x", "4"]
    subprocess.run(cmd, check=True, capture_output=True)
    return out


def trace_satellites(trace: Path) -> list[tuple[str, int, tuple[float, float, float], float]]:
    """(transmission time text, PRN, ECEF position (m), clock (ns)) of every satellite that
    rnx2rtkp's level-4 trace positions (lines `sat=NN rs=x y z dts=...`, zeros skipped)."""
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
