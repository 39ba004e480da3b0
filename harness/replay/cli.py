"""`gpsins replay`: a data set's real logs through the FMU, scored against its reference.

Example:
    python -m harness replay data/walk_0827 --outage 40:15:45 --out report
    python -m harness replay data/walk_0827 --outage off
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

from harness.logs import LogError
from harness.replay.config import ConfigError, load_config

DEFAULT_FMU = Path("target/fmu/gpsins.fmu")


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the `replay` command to the harness CLI."""
    p = subparsers.add_parser("replay", help="a real sensor log through the FMU, scored")
    p.add_argument("dataset", help="a data set folder (with replay.toml) or its .toml")
    p.add_argument("--fmu", default=str(DEFAULT_FMU), help="FMU archive (default %(default)s)")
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
    try:
        cfg = load_config(args.dataset)
        if args.reference_quality:
            q = tuple(int(x) for x in args.reference_quality.split(","))
            cfg = replace(cfg, reference=replace(cfg.reference, quality=q))
        if args.check_mounting:
            from harness.replay.mounting import check_mounting

            print(json.dumps(check_mounting(cfg), indent=1))
            return 0
        from harness.replay.outside import PARTS, missing_features

        outside = {"off": frozenset(), "on": PARTS}.get(args.outside)
        if outside is None:
            outside = missing_features(args.fmu)
        replay = run_replay(cfg, args.fmu, args.outage, args.seconds, args.runner, outside)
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
