"""The data set's logs read, timed in GPST and checked against each other."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from harness.logs import ImuLog, LogError, PosLog, read_imu_csv, read_pos, read_timetags
from harness.logs.solution_text import read_solution_text
from harness.logs.timetag import ClockFit, fit_clock, tagged_offsets
from harness.replay.config import ConfigError, ReplayConfig, SolutionSource


@dataclass
class Sources:
    """The logs of one replay.

    Attributes:
        imu: the IMU samples (sensor axes, SI).
        imu_gpst: (N,) GPST of each sample (Unix-style s), time offset applied.
        clock: the sensor-clock fit, when the times came from a tag file.
        gnss: the fixes fed to the FMU (quality-filtered, inside the IMU's span).
        reference: the reference solution (quality-filtered).
        notes: what was skipped or corrected, one line each, for the report.
    """

    imu: ImuLog
    imu_gpst: np.ndarray
    clock: ClockFit | None
    gnss: PosLog
    reference: PosLog
    notes: list[str] = field(default_factory=list)


def receiver_velocity(g: PosLog, what: str) -> np.ndarray:
    """The solution's NED velocities (m/s), or a `ConfigError` naming `what` needs them when
    the solution has none (a position-only receiver; the FMU itself does without)."""
    if np.isnan(g.vel).any():
        raise ConfigError(f"{what} needs the receiver's velocities; {g.path.name} has none")
    return g.vel * [1.0, 1.0, -1.0]


def read_solution(src: SolutionSource) -> PosLog:
    """The solution file of `src`, in its format."""
    if src.columns is None:
        return read_pos(src.file)
    return read_solution_text(src.file, src.columns)


def _gpst(cfg: ReplayConfig, imu: ImuLog, notes: list[str]) -> tuple[np.ndarray, ClockFit | None]:
    if cfg.imu.timetag is None:
        return imu.time + cfg.imu.time_offset, None
    tags = read_timetags(cfg.imu.timetag)
    offsets, note = tagged_offsets(tags, imu.end_offset, imu.line, imu.path.stat().st_size)
    notes.append(f"{tags.path.name}: {note}")
    clock = fit_clock(imu.time, tags.arrival(offsets), tags.path)
    notes.append(
        f"{tags.path.name}: sensor clock {1e6 * (clock.rate - 1):+.1f} ppm against GPST, "
        f"arrival latency median {1e3 * clock.latency_median:.1f} ms, "
        f"max {1e3 * clock.latency_max:.1f} ms"
    )
    return clock(imu.time) + cfg.imu.time_offset, clock


def _check_gaps(imu: ImuLog, t: np.ndarray, max_gap: float) -> None:
    dt = np.diff(t)
    long = np.flatnonzero(dt > max_gap)
    if len(long):
        k = long[0]
        raise LogError(
            imu.path,
            f"{dt[k]:.3f} s without IMU samples before this line (max_gap {max_gap} s; "
            f"{len(long)} such gaps)",
            int(imu.line[k + 1]),
        )


def load_sources(cfg: ReplayConfig, gnss: PosLog | None = None) -> Sources:
    """Read every log of `cfg`; raise `LogError` on what cannot be trusted. `gnss` replaces the
    data set's position solution (every epoch of it is used: `replay --raw`)."""
    notes: list[str] = []
    imu = read_imu_csv(cfg.imu.file, cfg.imu.columns)
    notes += [f"{imu.path.name}: skipped {s}" for s in imu.skipped.describe()]
    t, clock = _gpst(cfg, imu, notes)
    _check_gaps(imu, t, cfg.imu.max_gap)
    pos = read_solution(cfg.gnss) if gnss is None else gnss
    notes += [f"{pos.path.name}: skipped {s}" for s in pos.skipped.describe()]
    used = np.isin(pos.q, cfg.gnss.quality) if gnss is None else np.ones(len(pos.q), bool)
    inside = (pos.time > t[0]) & (pos.time < t[-1])
    if not np.any(used & inside):
        raise LogError(
            pos.path,
            f"no fix of quality {list(cfg.gnss.quality)} within the IMU log's span "
            f"(GNSS {pos.time[0]:.3f}-{pos.time[-1]:.3f}, IMU {t[0]:.3f}-{t[-1]:.3f} GPST s)",
        )
    for what, n in (
        ("of another quality", int(np.sum(~used))),
        ("outside the IMU's span", int(np.sum(used & ~inside))),
    ):
        if n:
            notes.append(f"{pos.path.name}: {n} fixes {what} not fed")
    ref = read_solution(cfg.reference)
    ref = ref.select(np.isin(ref.q, cfg.reference.quality))
    if not len(ref.time):
        raise LogError(cfg.reference.file, f"no epoch of quality {list(cfg.reference.quality)}")
    return Sources(imu, t, clock, pos.select(used & inside), ref, notes)
