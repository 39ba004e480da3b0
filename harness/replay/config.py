"""The per-data-set config of `gpsins replay` (TOML, read with tomllib).

A data set is a folder holding its logs and a `replay.toml` (see `data/walk_0827/replay.toml`,
documented line by line). Tables:

- `[imu]`: `file`, `columns` (one name per CSV column; `ax ay az gx gy gz time` required, or
  `dvx dvy dvz dtx dty dtz time` for increments), `accel_unit` (`g`, `m/s^2`; increments `m/s`),
  `gyro_unit` (`deg/s`, `rad/s`; increments `rad`, `deg`), `time_unit` (`ms`, `s`),
  `header_lines`, `skip_bad_lines`, `delimiter` (`,`, `whitespace`, or `f64`: binary doubles,
  KF-GINS's `.bin`); `timetag` (an RTKLIB `.tag` file: GPST from the tags; without it the time
  column is GPST in Unix-style seconds, or seconds of the GPS week when every log of the data
  set is stamped so); `time_offset` (s added
  to the IMU's GPST); `max_gap` (s: a longer gap between samples is an error); `start` (the
  replay begins at the first sample at or after it, on the logs' time scale: KF-GINS's
  `starttime`, where its given initial state holds).
- `[gnss]`: `file` (RTKLIB .pos; or, with `format = "columns"`, text whose `columns` are named
  as `harness.logs.solution_text` says, with `header_lines` and `delimiter`), `quality` (the Q
  flags fed to the FMU), `sigmas` (feed each fix's own sigmas as `gps_sd_h`, `gps_sd_alt`,
  `gps_sd_vel`). A solution without velocities is fed position-only (`gps_vel_valid` false):
  the FMU fuses the positions and takes the in-motion alignment's track from their
  displacement.
- `[reference]`: `file` (RTKLIB .pos, or `format = "columns"` as for `[gnss]`) and `quality`
  (the Q flags trusted as truth).
- `[outages]`: the default plan, `spec = "START:LENGTH:GAP"` (see `outages.py`).
- `[fmu.parameters]`: FMU parameters by name, each checked against the FMU's own
  modelDescription.xml before the run.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from harness.logs import ImuColumns
from harness.logs.solution_text import SolutionColumns


class ConfigError(ValueError):
    """A config that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class ImuSource:
    """Where the IMU samples come from and how to time them."""

    file: Path
    columns: ImuColumns
    timetag: Path | None = None
    time_offset: float = 0.0
    max_gap: float = 0.05
    start: float | None = None


@dataclass(frozen=True)
class SolutionSource:
    """A GNSS solution file (RTKLIB .pos, or text with declared `columns`) and the quality
    flags taken from it."""

    file: Path
    quality: tuple[int, ...]
    sigmas: bool = True
    columns: SolutionColumns | None = None


@dataclass(frozen=True)
class ReplayConfig:
    """One data set: logs, FMU parameters and the default outage plan."""

    path: Path
    name: str
    imu: ImuSource
    gnss: SolutionSource
    reference: SolutionSource
    parameters: dict[str, Any] = field(default_factory=dict)
    outages: str = ""


def _take(table: dict, key: str, kind: type | tuple, where: str, default: Any = ...) -> Any:
    if key not in table:
        if default is ...:
            raise ConfigError(f"{where}: missing key {key!r}")
        return default
    value = table[key]
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is not bool):
        raise ConfigError(f"{where}: {key} = {value!r} is not {kind}")
    return value


def _known(table: dict, keys: set[str], where: str) -> None:
    unknown = sorted(set(table) - keys)
    if unknown:
        raise ConfigError(f"{where}: unknown keys {unknown} (known: {sorted(keys)})")


def _solution(table: dict, root: Path, where: str, default_q: list[int]) -> SolutionSource:
    keys = {"file", "quality", "sigmas", "format", "columns", "header_lines", "delimiter"}
    _known(table, keys, where)
    quality = tuple(_take(table, "quality", list, where, default_q))
    if not quality or not all(isinstance(q, int) for q in quality):
        raise ConfigError(f"{where}: quality must be a list of integer Q flags")
    form = _take(table, "format", str, where, "rtklib")
    columns = None
    if form == "columns":
        columns = SolutionColumns(
            names=tuple(_take(table, "columns", list, where)),
            header_lines=_take(table, "header_lines", int, where, 0),
            delimiter=_take(table, "delimiter", str, where, "whitespace"),
        )
        try:
            columns.check(where)
        except ValueError as e:
            raise ConfigError(str(e)) from e
    elif form != "rtklib":
        raise ConfigError(f"{where}: format {form!r} is not 'rtklib' or 'columns'")
    else:
        extra = sorted({"columns", "header_lines", "delimiter"} & set(table))
        if extra:
            raise ConfigError(f"{where}: {extra} need format = 'columns'")
    return SolutionSource(
        file=root / _take(table, "file", str, where),
        quality=quality,
        sigmas=_take(table, "sigmas", bool, where, True),
        columns=columns,
    )


def load_config(path: str | Path) -> ReplayConfig:
    """Read and check a data set's replay.toml (files relative to its folder)."""
    path = Path(path)
    if path.is_dir():
        path = path / "replay.toml"
    try:
        doc = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise ConfigError(f"{path}: {e}") from e
    root = path.parent
    _known(doc, {"name", "about", "imu", "gnss", "reference", "outages", "fmu"}, str(path))
    imu_t = _take(doc, "imu", dict, str(path))
    w = f"{path} [imu]"
    _known(
        imu_t,
        {
            "file",
            "columns",
            "accel_unit",
            "gyro_unit",
            "time_unit",
            "header_lines",
            "skip_bad_lines",
            "timetag",
            "time_offset",
            "max_gap",
            "delimiter",
            "start",
        },
        w,
    )
    columns = ImuColumns(
        names=tuple(_take(imu_t, "columns", list, w)),
        accel_unit=_take(imu_t, "accel_unit", str, w, "m/s^2"),
        gyro_unit=_take(imu_t, "gyro_unit", str, w, "rad/s"),
        time_unit=_take(imu_t, "time_unit", str, w, "s"),
        header_lines=_take(imu_t, "header_lines", int, w, 0),
        skip_bad_lines=_take(imu_t, "skip_bad_lines", bool, w, False),
        delimiter=_take(imu_t, "delimiter", str, w, ","),
    )
    try:
        columns.check(w)
    except ValueError as e:
        raise ConfigError(str(e)) from e
    tag = _take(imu_t, "timetag", str, w, "")
    start = _take(imu_t, "start", (int, float), w, None)
    imu = ImuSource(
        file=root / _take(imu_t, "file", str, w),
        columns=columns,
        timetag=root / tag if tag else None,
        time_offset=float(_take(imu_t, "time_offset", (int, float), w, 0.0)),
        max_gap=float(_take(imu_t, "max_gap", (int, float), w, 0.05)),
        start=None if start is None else float(start),
    )
    if not imu.max_gap > 0:
        raise ConfigError(f"{w}: max_gap must be positive")
    fmu_t = _take(doc, "fmu", dict, str(path), {})
    _known(fmu_t, {"parameters"}, f"{path} [fmu]")
    params = _take(fmu_t, "parameters", dict, f"{path} [fmu]", {})
    for k, v in params.items():
        if not isinstance(v, int | float | bool):
            raise ConfigError(f"{path} [fmu.parameters]: {k} = {v!r} is not a number or boolean")
    out_t = _take(doc, "outages", dict, str(path), {})
    _known(out_t, {"spec"}, f"{path} [outages]")
    return ReplayConfig(
        path=path,
        name=_take(doc, "name", str, str(path), root.name),
        imu=imu,
        gnss=_solution(_take(doc, "gnss", dict, str(path)), root, f"{path} [gnss]", [1, 2]),
        reference=_solution(
            _take(doc, "reference", dict, str(path)), root, f"{path} [reference]", [1]
        ),
        parameters=dict(params),
        outages=_take(out_t, "spec", str, f"{path} [outages]", ""),
    )


def check_against_fmu(names: list[str], model_variables: dict[str, Any], kind: str, where: str):
    """Raise ConfigError listing every name the FMU does not have as a `kind` variable
    (`parameter` or `input`)."""
    missing = [n for n in names if n not in model_variables]
    wrong = [n for n in names if n in model_variables and model_variables[n].causality != kind]
    if missing or wrong:
        parts = []
        if missing:
            parts.append(f"the FMU has no variable {missing}")
        if wrong:
            parts.append(f"{wrong} are not {kind}s of the FMU")
        raise ConfigError(f"{where}: " + "; ".join(parts) + " (is the FMU older than the config?)")
