"""GNSS solutions and reference trajectories as text with declared columns.

Not every receiver or data set writes RTKLIB's `.pos`: the KF-GINS and Awesome-GINS data sets
give their GNSS solution as seven columns (GPS seconds of week, latitude, longitude, height and
three sigmas: no velocity) and their reference as `truth.nav` (week, seconds, position,
velocity NED, attitude). The data set's config names each column (`_` for one to ignore):

- `time` (s, required): the time of the fix. With a `week` column it is seconds of that GPS
  week, made Unix-style GPST; without one it is taken as it is, so it must be on the IMU log's
  scale (Unix-style GPST, or seconds of the week when the IMU log is stamped so too).
- `lat`, `lon` (deg), `height` (m, ellipsoidal): required.
- `sd_n`, `sd_e`, `sd_u` (m): optional 1-sigma, all three or none.
- `vn`, `ve` and one of `vd` or `vu` (m/s): optional, all three or none; without them the
  solution is position-only. `sd_vn`, `sd_ve`, `sd_vu` (m/s): optional, all three or none.
- `q`: optional quality flag (RTKLIB's: 1 fixed, 2 float, 5 single); without it every line is 1.

Columns are separated by commas or by white space (`delimiter`). Bad input is handled as in
`rtklib_pos`: an unparsable line raises `LogError` naming it (after `header_lines`, and lines
starting with `%` or `#`), a repeated time is skipped and counted, a time going backwards raises.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.logs.errors import LogError, Skips
from harness.logs.rtklib_pos import GPS_EPOCH, PosLog

#: Names a column may have.
KNOWN = {
    "_", "time", "week", "lat", "lon", "height", "sd_n", "sd_e", "sd_u",
    "vn", "ve", "vd", "vu", "sd_vn", "sd_ve", "sd_vu", "q",
}  # fmt: skip
#: Column groups that come all together or not at all.
TOGETHER = (("sd_n", "sd_e", "sd_u"), ("sd_vn", "sd_ve", "sd_vu"))
#: Delimiters a config may name.
DELIMITERS = {",": ",", "whitespace": None}


@dataclass(frozen=True)
class SolutionColumns:
    """How to read a solution as text: one name per column, `header_lines` to skip, and the
    `delimiter` (`,` or `whitespace`)."""

    names: tuple[str, ...]
    header_lines: int = 0
    delimiter: str = "whitespace"

    def check(self, where: str) -> None:
        """Raise ValueError naming `where` if the columns cannot describe a solution."""
        unknown = sorted(set(self.names) - KNOWN)
        if unknown:
            raise ValueError(f"{where}: unknown columns {unknown} (known: {sorted(KNOWN)})")
        named = [n for n in self.names if n != "_"]
        twice = sorted({n for n in named if named.count(n) > 1})
        if twice:
            raise ValueError(f"{where}: columns {twice} named more than once")
        missing = [n for n in ("time", "lat", "lon", "height") if n not in self.names]
        if missing:
            raise ValueError(f"{where}: columns lack {missing}")
        vertical = [n for n in ("vd", "vu") if n in self.names]
        velocity = ("vn", "ve", *vertical)
        has = [n in self.names for n in ("vn", "ve")] + [len(vertical) == 1]
        if any(has) and not all(has) or len(vertical) > 1:
            raise ValueError(f"{where}: velocity columns {velocity} must be vn, ve and vd or vu")
        for group in TOGETHER:
            if 0 < sum(n in self.names for n in group) < len(group):
                raise ValueError(f"{where}: columns {group} come all together or not at all")
        if self.delimiter not in DELIMITERS:
            known = sorted(DELIMITERS)
            raise ValueError(f"{where}: delimiter {self.delimiter!r} is not one of {known}")


def read_solution_text(path: str | Path, columns: SolutionColumns) -> PosLog:
    """Read a solution described by `columns`; raise `LogError` on what cannot be trusted."""
    path = Path(path)
    columns.check(str(path))
    names = columns.names
    rows: list[list[float]] = []
    numbers: list[int] = []
    skipped = Skips()
    with path.open(encoding="ascii", errors="replace") as f:
        for number, text in enumerate(f, start=1):
            text = text.strip()
            if number <= columns.header_lines or not text or text[0] in "%#":
                continue
            fields = [x.strip() for x in text.split(DELIMITERS[columns.delimiter])]
            try:
                if len(fields) != len(names):
                    raise ValueError(f"{len(fields)} fields, expected {len(names)}")
                values = [float(x) for x, n in zip(fields, names, strict=True) if n != "_"]
                if not all(np.isfinite(values)):
                    raise ValueError("a non-finite value")
            except ValueError as e:
                msg = f"cannot read solution line ({e}): {text[:60]!r}"
                raise LogError(path, msg, number) from e
            rows.append(values)
            numbers.append(number)
    if not rows:
        raise LogError(path, "no solution lines")
    used = [n for n in names if n != "_"]
    a = np.array(rows)
    col = {n: a[:, used.index(n)] for n in used}
    t = col["time"] + (GPS_EPOCH + 604800.0 * col["week"] if "week" in col else 0.0)
    keep = np.ones(len(t), bool)
    for k in range(1, len(t)):
        if t[k] < t[k - 1]:
            raise LogError(path, f"time {t[k]} goes back from {t[k - 1]}", numbers[k])
        if t[k] == t[k - 1]:
            keep[k] = False
            skipped.add("repeated epoch", numbers[k])
    nan = np.full(len(t), np.nan)

    def three(*keys: str) -> np.ndarray:
        return np.column_stack([col.get(k, nan) for k in keys])

    vu = col["vu"] if "vu" in col else -col["vd"] if "vd" in col else nan
    log = PosLog(
        path=path,
        time=t,
        lat=col["lat"],
        lon=col["lon"],
        height=col["height"],
        q=col["q"].astype(int) if "q" in col else np.ones(len(t), int),
        sd=three("sd_n", "sd_e", "sd_u"),
        vel=np.column_stack([col.get("vn", nan), col.get("ve", nan), vu]),
        sd_vel=three("sd_vn", "sd_ve", "sd_vu"),
        skipped=skipped,
    )
    return log.select(keep)
