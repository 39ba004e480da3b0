"""One replay: the data set's logs through the FMU (FMPy, or `gpsins-hil replay`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from fmpy import read_model_description

from harness.cosim import run_fmu
from harness.interface import interface
from harness.replay import outside as dev
from harness.replay.config import ConfigError, ReplayConfig, check_against_fmu
from harness.replay.outages import Outages, parse_outages
from harness.replay.raw import RawFeed, raw_parameters
from harness.replay.sources import Sources, load_sources
from harness.replay.timeline import Timeline, build_timeline

#: The output groups a replay records (solution, its sigmas, status, measurement counters).
OUTPUT_GROUPS = ("solution", "sigmas", "status", "counters")
#: What a raw replay adds: satellites used, the receiver clock and the FMU's own GNSS fix.
RAW_OUTPUT_GROUPS = ("tight_update", "clock", "gnss_fix")


@dataclass
class Replay:
    """What a replay ran and what came out.

    Attributes:
        config: the data set.
        sources: its logs.
        timeline: the communication points and inputs.
        outages: the simulated outages.
        params: the parameters given to the FMU.
        t_gpst: (N+1,) GPST of each output row.
        outputs: name -> (N+1,) values.
        notes: skips, corrections and fallbacks, for the report.
        outside: what the harness did in the FMU's stead (`mount`, `align`; empty: nothing).
    """

    config: ReplayConfig
    sources: Sources
    timeline: Timeline
    outages: Outages
    params: dict[str, Any]
    t_gpst: np.ndarray
    outputs: dict[str, np.ndarray]
    notes: list[str] = field(default_factory=list)
    outside: frozenset[str] = frozenset()


def fix_values(src: Sources, sigmas: bool) -> dict[str, np.ndarray]:
    """FMU input name -> per-fix values from the fed GNSS solution.

    A fix without a velocity (an RTKLIB solution written without "output velocity") is fed
    position-only: `gps_vel_valid` false, its velocity inputs 0 (the FMU does not read them).
    `gps_vel_valid` is fed only when a fix lacks a velocity, so a solution with velocities
    still replays on an FMU without that input.
    """
    g = src.gnss
    has_vel = ~np.isnan(g.vel).any(axis=1)
    vel = np.where(has_vel[:, None], g.vel, 0.0)
    values = {"gps_lat": g.lat, "gps_lon": g.lon, "gps_alt": g.height}
    values.update(gps_vn=vel[:, 0], gps_ve=vel[:, 1], gps_vd=-vel[:, 2])
    if not has_vel.all():
        values["gps_vel_valid"] = has_vel
    if sigmas:
        # A solution without sigmas leaves 0: the FMU's gps_*_sd parameters.
        values["gps_sd_h"] = np.nan_to_num(np.sqrt(0.5 * (g.sd[:, 0] ** 2 + g.sd[:, 1] ** 2)))
        values["gps_sd_alt"] = np.nan_to_num(g.sd[:, 2])
        sd_vel = np.sqrt(np.mean(g.sd_vel**2, axis=1))
        values["gps_sd_vel"] = np.where(np.isnan(sd_vel), 0.0, sd_vel)
    return values


def prepare(
    cfg: ReplayConfig,
    fmu: str | Path,
    outage_spec: str | None,
    seconds: float | None = None,
    outside: frozenset[str] = frozenset(),
    raw: RawFeed | None = None,
) -> tuple[Sources, Timeline, Outages, dict[str, Any], list[str]]:
    """Read, check and lay out everything a run needs; raise before the FMU is touched.

    `outside` names the FMU features the harness stands in for (`mount`, `align`; see
    `outside.py`), for development against an FMU that lacks them. `raw` feeds a raw receiver
    log's channels instead of the data set's position solution (tight coupling, `raw.py`)."""
    if raw is not None and outside:
        raise ConfigError("--raw needs an FMU with imu_mount_* and align=2 (no --outside)")
    variables = {v.name: v for v in read_model_description(str(fmu)).modelVariables}
    src = load_sources(cfg, None if raw is None else raw.track)
    notes = list(src.notes)
    params = dict(cfg.parameters)
    if raw is None:
        values = fix_values(src, cfg.gnss.sigmas)
        fix_time = src.gnss.time
    else:
        params, raw_notes = raw_parameters(params, raw.front_end.mask_deg)
        notes += raw.notes() + raw_notes
        values, fix_time = raw.values, raw.time
    gyro, accel, t = src.imu.gyro, src.imu.accel, src.imu_gpst
    if cfg.imu.start is not None:
        keep = t >= cfg.imu.start
        if keep.sum() < 2:
            raise ConfigError(f"{cfg.path} [imu]: start {cfg.imu.start} is after the IMU log")
        gyro, accel, t = gyro[keep], accel[keep], t[keep]
        notes.append(f"IMU samples before {cfg.imu.start} (the [imu] start) not used")
    if seconds is not None:
        keep = t <= t[0] + seconds
        gyro, accel, t = gyro[keep], accel[keep], t[keep]
    if outside:
        gyro, accel, note = dev.stand_in(
            outside, params, values, variables, t, gyro, accel, src.gnss
        )
        notes.append(note)
    check_against_fmu(list(params), variables, "parameter", f"{cfg.path} [fmu.parameters]")
    check_against_fmu(list(values), variables, "input", f"{cfg.path} [gnss]")
    spec = cfg.outages if outage_spec is None else outage_spec
    outages = parse_outages(spec, float(fix_time[0]), float(fix_time[-1]))
    fed = ~outages.inside(fix_time) & (fix_time > t[0]) & (fix_time < t[-1])
    imu_names = interface(fmu).names("imu_rates")
    timeline = build_timeline(
        t, gyro, accel, fix_time[fed], {k: v[fed] for k, v in values.items()}, imu_names
    )
    what = "fixes" if raw is None else "raw epochs"
    notes.append(
        f"{int(np.sum(~fed))} of {len(fed)} {what} withheld (outages, outside the IMU log)"
    )
    if raw is not None:
        # The raw channels count epochs on their own counter.
        timeline.inputs.integer["gnss_epoch"] = timeline.inputs.integer.pop("gps_fix")
    return src, timeline, outages, params, notes


def run_replay(
    cfg: ReplayConfig,
    fmu: str | Path,
    outage_spec: str | None = None,
    seconds: float | None = None,
    runner: str = "fmpy",
    outside: frozenset[str] = frozenset(),
    raw: RawFeed | None = None,
) -> Replay:
    """Run the data set through the FMU with FMPy (`runner="fmpy"`) or `gpsins-hil`; with
    `raw`, tightly coupled on a raw receiver log (see `prepare`)."""
    src, tl, outages, params, notes = prepare(cfg, fmu, outage_spec, seconds, outside, raw)
    wanted = interface(fmu).names(*OUTPUT_GROUPS, *(() if raw is None else RAW_OUTPUT_GROUPS))
    if runner == "fmpy":
        run = run_fmu(
            fmu,
            params,
            tl.inputs,
            outputs=wanted,
            start_time=float(tl.inputs.times[0]),
            logging=True,
        )
        t, outputs = run.t, run.outputs
        # The navigator's events of the steps (alignment, learned vehicle frame, gate watch) for
        # the report; not the instantiation's, which names a temporary folder.
        notes = notes + [
            f"FMU: {text}"
            for _, cat, text in run.log
            if cat == "logEvents" and text.startswith("t=")
        ]
    elif runner == "hil":
        from harness.hil import replay as hil_replay

        res = hil_replay(fmu, params, tl.inputs, outputs=wanted)
        t, outputs = res.t, res.outputs
    else:
        raise ValueError(f"runner {runner!r} is not fmpy or hil")
    return Replay(cfg, src, tl, outages, params, t + tl.origin, outputs, notes, frozenset(outside))
