"""`gpsins replay`: a data set's real logs through the FMU, scored against its reference.

Example:
    python -m harness replay data/walk_0827 --outage 40:15:45 --out report
    python -m harness replay data/walk_0827 --outage off
    python -m harness replay data/walk_0827 --raw data/walk_0827/gnss_1730.ubx
    python -m harness replay data/walk_0827 --raw walk.obs --nav walk.nav
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

from harness.gnss_raw.pipeline import DEFAULT_MASK_DEG
from harness.interface import add_fmu_argument
from harness.logs import LogError
from harness.replay.config import ConfigError, load_config


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the `replay` command to the harness CLI."""
    p = subparsers.add_parser("replay", help="a real sensor log through the FMU, scored")
    p.add_argument("dataset", help="a data set folder (with replay.toml) or its .toml")
    add_fmu_argument(p)
    p.add_argument(
        "--estimate-offset",
        action="store_true",
        help="estimate the IMU's time offset against GNSS time from the data "
        "(harness.time_offset) and run with it as imu_time_offset",
    )
    p.add_argument(
        "--outage",
        default=None,
        help="START:LENGTH:GAP (s after the first fix, GAP start to start), A-B,C-D windows, "
        "or off (default: the config's [outages] spec)",
    )
    p.add_argument("--seconds", type=float, default=None, help="replay only the first seconds")
    p.add_argument("--runner", choices=("fmpy", "hil"), default="fmpy", help="FMPy or gpsins-hil")
    p.add_argument(
        "--outside",
        choices=("off", "on", "auto"),
        default="off",
        help="development fallback for an FMU without imu_mount_* or align=2: rotate and align "
        "in the harness (on), or only what the FMU cannot do (auto); the report says so",
    )
    p.add_argument(
        "--reference-quality",
        default=None,
        help="Q flags of the reference, e.g. 1,2 (default: the config's [reference] quality)",
    )
    p.add_argument(
        "--check-mounting",
        action="store_true",
        help="only test the config's imu_mount_* against the data (rest, yaw rate, heading)",
    )
    p.add_argument(
        "--learn-mounting",
        action="store_true",
        help="only replay the log with nhc=2 and print the imu_mount_* that put the body on the "
        "vehicle frame the FMU learned (a land vehicle's boresight; roll stays as told)",
    )
    p.add_argument(
        "--raw",
        default=None,
        metavar="UBX|OBS",
        help="a raw u-blox log (RXM-RAWX/SFRBX), or with --nav a RINEX 3 observation file, in "
        "place of the data set's position solution: tightly coupled (mode 3) on its "
        "pseudoranges and Doppler, same scoring and report",
    )
    p.add_argument(
        "--nav",
        default=None,
        metavar="NAV",
        help="with --raw: the RINEX 3 navigation file of the RINEX observation file given to --raw",
    )
    p.add_argument(
        "--causal",
        action="store_true",
        help="with --raw: an ephemeris only from its reception on (real time), not from "
        "anywhere in the log (post-processing)",
    )
    from harness.gnss_raw.cli import add_iono_arguments

    add_iono_arguments(p)
    p.add_argument("--out", default="report", help="folder for the figures and JSON")
    p.set_defaults(func=cmd_replay)
    return p


def cmd_replay(args: argparse.Namespace) -> int:
    """Run, score, print the figures and write the report section."""
    from harness.replay.report import write_report
    from harness.replay.run import run_replay
    from harness.replay.score import score

    if not Path(args.fmu).is_file():
        raise SystemExit(f"error: FMU {args.fmu} not found; build it with `make fmu`")
    if args.causal and not args.raw:
        raise SystemExit("error: --causal applies to --raw only")
    if (args.iono != "auto" or args.no_iono_smoothing) and not args.raw:
        raise SystemExit("error: --iono and --no-iono-smoothing apply to --raw only")
    if args.nav and not args.raw:
        raise SystemExit("error: --nav applies to --raw (a RINEX observation file) only")
    try:
        cfg = load_config(args.dataset)
        if args.reference_quality:
            q = tuple(int(x) for x in args.reference_quality.split(","))
            cfg = replace(cfg, reference=replace(cfg.reference, quality=q))
        if args.check_mounting:
            from harness.replay.mounting import check_mounting

            print(json.dumps(check_mounting(cfg), indent=1))
            return 0
        if args.learn_mounting:
            from harness.replay.mounting import learn_mounting

            print(json.dumps(learn_mounting(cfg, args.fmu), indent=1))
            return 0
        from harness.replay.outside import PARTS, missing_features

        if args.estimate_offset:
            offset = estimate_offset(cfg)
            print(f"note: IMU time offset estimated from the data: {offset:+.3f} s")
            cfg = replace(cfg, parameters={**cfg.parameters, "imu_time_offset": round(offset, 3)})
        outside = {"off": frozenset(), "on": PARTS}.get(args.outside)
        if outside is None:
            outside = missing_features(args.fmu)
        raw = None
        if args.raw:
            from harness.replay.raw import read_raw

            mask = float(cfg.parameters.get("elevation_mask", DEFAULT_MASK_DEG))
            raw = read_raw(
                args.raw,
                mask,
                args.causal,
                nav=args.nav,
                iono=args.iono,
                smoothing=not args.no_iono_smoothing,
            )
        replay = run_replay(cfg, args.fmu, args.outage, args.seconds, args.runner, outside, raw)
    except (ConfigError, LogError, ValueError) as e:
        raise SystemExit(f"error: {e}") from e
    s = score(replay)
    for note in replay.notes:
        print(f"note: {note}")
    figures = {k: v for k, (v, _) in s.figures.items()}
    figures["outage_ends_h"] = [round(float(h), 4) for h in s.ends[:, 1]]
    print(json.dumps(figures, indent=1))
    page = write_report(args.out, replay, s)
    print(f"report: {page}")
    return 0


def estimate_offset(cfg) -> float:
    """The IMU's time offset against GNSS time of the data set `cfg` (s, positive when the IMU's
    stamps are late), from its IMU samples and its receiver's velocities. It needs manoeuvres
    the receiver's rate resolves (turns, starts, stops); a walker's steps, faster than half a
    4 Hz receiver's rate, are not: check the estimate against what the log's clock says."""
    import numpy as np

    from harness.replay.sources import load_sources, receiver_velocity
    from harness.time_offset import imu_offset

    src = load_sources(cfg)
    t = src.imu_gpst
    dvel = src.imu.accel[:-1] * np.diff(t)[:, None]
    g = src.gnss
    v_ned = receiver_velocity(g, "--estimate-offset")
    # The receiver's velocities are `gps_vel_latency` older than its fixes' time tags.
    latency = float(cfg.parameters.get("gps_vel_latency", 0.0))
    return imu_offset(t, dvel, g.time - latency, v_ned)
