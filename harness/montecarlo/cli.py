"""`python -m harness montecarlo`: run a Monte Carlo campaign on Dask and write its report.

Example:
    python -m harness montecarlo --runs 50 --modes LC,TC --level medium --scenario paper \\
        --workers 2 --out report/montecarlo
    python -m harness montecarlo --runs 20 --mistune 3 --out report/mc_imu_x3   # mistuned IMU
"""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.interface import add_fmu_argument
from harness.montecarlo.config import MODES, SCENARIOS, CampaignConfig
from harness.montecarlo.mistune import SIGMAS, mistune_scales
from harness.sensors import LEVELS


def parse_modes(text: str) -> tuple[str, ...]:
    """Parse a mode list such as LC,TC, checked against `MODES`."""
    modes = tuple(m.strip().upper() for m in text.split(",") if m.strip())
    unknown = [m for m in modes if m not in MODES]
    if unknown or not modes:
        raise argparse.ArgumentTypeError(f"modes must be some of {','.join(MODES)}")
    return modes


def parse_pair(text: str) -> tuple[str, float]:
    """Parse NAME=NUMBER, e.g. gnss_pr_sd=100 -> ("gnss_pr_sd", 100.0)."""
    name, sep, factor = text.partition("=")
    try:
        value = float(factor)
    except ValueError:
        value = float("nan")
    if not sep or not name.strip() or not value == value:
        raise argparse.ArgumentTypeError(f"expected NAME=NUMBER, got {text!r}")
    return name.strip(), value


def parse_sensors(text: str) -> tuple[str, ...]:
    """Parse a sensor list such as imu,gnss, checked against `SIGMAS`."""
    sensors = tuple(s.strip().lower() for s in text.split(",") if s.strip())
    unknown = [s for s in sensors if s not in SIGMAS]
    if unknown or not sensors:
        raise argparse.ArgumentTypeError(f"sensors must be some of {','.join(SIGMAS)}")
    return sensors


def positive_factor(text: str) -> float:
    """Parse a mistuning factor: a positive finite number."""
    try:
        mistune_scales(float(text))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    return float(text)


def add_cluster_arguments(p: argparse.ArgumentParser) -> None:
    """Options shared with the gate: FMU, Dask cluster, output folder, progress."""
    add_fmu_argument(p)
    p.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    p.add_argument(
        "--scheduler", default=None, help="address of an existing scheduler, e.g. tcp://HOST:PORT"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the `montecarlo` command to the harness CLI."""
    p = subparsers.add_parser(
        "montecarlo", help="Monte Carlo campaign on Dask: RMSE spread, NEES/NIS, report"
    )
    p.add_argument("--runs", type=int, default=50, help="number of runs (default 50)")
    p.add_argument("--modes", type=parse_modes, default=("LC", "TC"), help="e.g. LC,TC")
    p.add_argument("--level", choices=LEVELS, default="medium", help="Table II level as 1-sigma")
    p.add_argument("--scenario", choices=sorted(SCENARIOS), default="paper")
    p.add_argument("--seed", type=int, default=1, help="campaign seed (default 1)")
    p.add_argument(
        "--scale",
        type=parse_pair,
        action="append",
        default=[],
        metavar="PARAM=FACTOR",
        help="multiply a tuned FMU parameter (mistuning study), repeatable",
    )
    p.add_argument(
        "--mistune",
        type=positive_factor,
        default=None,
        metavar="FACTOR",
        help="tell the filter the sensor sigmas x FACTOR of the simulated ones (e.g. 0.3, 3)",
    )
    p.add_argument(
        "--mistune-sensors",
        type=parse_sensors,
        default=("imu",),
        metavar="imu,gnss",
        help="whose sigmas --mistune scales: imu (noise, bias), gnss (pseudorange, "
        "pseudorange rate, correlated error), or both (default imu)",
    )
    p.add_argument(
        "--set",
        type=parse_pair,
        action="append",
        default=[],
        metavar="PARAM=VALUE",
        help="replace a tuned FMU parameter (e.g. a process noise floor), repeatable",
    )
    p.add_argument("--out", default="report/montecarlo", help="output folder")
    add_cluster_arguments(p)
    p.set_defaults(func=main)
    return p


def fmu_file(path: str) -> Path:
    """The FMU archive, or exit with a hint."""
    p = Path(path)
    if not p.is_file():
        raise SystemExit(f"error: FMU {p} not found; build it with `make fmu`")
    return p


def print_summary(summary: dict) -> None:
    """Print RMSE and consistency figures per mode."""
    t = summary["timing"]
    print(
        f"{t['runs']} runs on {t['workers']} workers: {t['wall_s']:.1f} s "
        f"({t['wall_per_run_s']:.2f} s per run; {t['worker_run_s_mean']:.2f} s wall and "
        f"{t['worker_cpu_s_mean']:.2f} s CPU per run on a worker; "
        f"start-up {t.get('startup_s', 0.0):.1f} s)"
    )
    for mode, s in summary["modes"].items():
        r = s["rmse"]
        print(
            f"{mode}: RMSE horizontal {r['rmse_horizontal']['mean']:.3g} +- "
            f"{r['rmse_horizontal']['sd']:.2g} m, down {r['rmse_down']['mean']:.3g} m, "
            f"yaw {r['rmse_yaw']['mean']:.3g} deg; faults {s['faults']}, "
            f"measurements refused {100 * s['rejected_fraction']:.2f} %"
        )
        for name, c in [*s["nees"].items(), ("nis_fix", s["nis_fix"])]:
            print(
                f"    {name:8s} mean {c['time_mean']:7.3f}  95 % bounds "
                f"[{c['lower']:.3f}, {c['upper']:.3f}]  inside {100 * c['fraction_inside']:5.1f} %"
            )


def campaign_scales(args: argparse.Namespace) -> tuple[tuple[str, float], ...]:
    """The --scale pairs, then those of --mistune (a parameter in both is multiplied twice)."""
    scales = tuple(args.scale)
    if args.mistune is not None:
        scales += mistune_scales(args.mistune, args.mistune_sensors)
    return scales


def main(args: argparse.Namespace) -> int:
    """Run the campaign of the command line."""
    from harness.montecarlo.campaign import run_campaign

    config = CampaignConfig(
        runs=args.runs,
        modes=args.modes,
        level=args.level,
        scenario=args.scenario,
        seed=args.seed,
        sets=tuple(args.set),
        scales=campaign_scales(args),
    )
    result = run_campaign(
        config,
        fmu_file(args.fmu),
        args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        progress=not args.quiet,
    )
    print_summary(result.summary)
    print(f"report: {result.out}/index.html")
    return 0
