"""Command line: `python -m harness <command>` (also installed as `gpsins`)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from harness.interface import add_fmu_argument


def _fmu(path: str) -> Path:
    p = Path(path)
    if not p.is_file():
        raise SystemExit(f"error: FMU {p} not found; build it with `make fmu`")
    return p


def cmd_trajectory(args: argparse.Namespace) -> int:
    """Fly (or load from the cache) the paper's route and describe it."""
    from harness.truth import cache_path, load_or_fly

    t0 = time.perf_counter()
    tr = load_or_fly(progress=True)
    print(f"truth: {tr.n_steps} IMU steps, {tr.duration_s:.0f} s, {cache_path(None)}")
    print(f"loaded/flown in {time.perf_counter() - t0:.1f} s")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """Run the error-free free-inertial case and print its figures."""
    from harness.study.ins_free import error_free_figures, error_free_run
    from harness.truth import load_or_fly

    tr = load_or_fly(progress=True)
    r = error_free_run(_fmu(args.fmu), tr, progress=True)
    out = Path(args.out)
    error_free_figures(out, tr, r)
    for k, (v, u) in r.figures.items():
        print(f"{k:18s} {v:12.6g} {u}")
    return 0


def print_table(header: list[str], rows: list[list[object]], title: str | None = None) -> None:
    """Print a table with right-aligned columns, floats to 4 significant digits."""

    def text(c: object) -> str:
        return f"{c:.4g}" if isinstance(c, float) else str(c)

    cells = [[text(c) for c in row] for row in rows]
    widths = [max([len(h), 10] + [len(r[i]) for r in cells]) for i, h in enumerate(header)]
    if title:
        print(f"\n{title}")
    print("  ".join(f"{h:>{w}}" for h, w in zip(header, widths, strict=True)))
    for row in cells:
        print("  ".join(f"{c:>{w}}" for c, w in zip(row, widths, strict=True)))


def cmd_study(args: argparse.Namespace) -> int:
    """Run the whole paper study and write the report folder."""
    from harness.study import run_study

    digest = run_study(_fmu(args.fmu), args.out, progress=not args.quiet)
    print_table(digest["header"], digest["table"])
    for title, header, rows in digest.get("tables", []):
        print_table(header, rows, title)
    print(f"report: {digest['out']}/index.html  ({digest['wall_s']:.1f} s)")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    p = argparse.ArgumentParser(prog="gpsins", description=__doc__)
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("trajectory", help="fly or load the JSBSim truth of the paper's route")
    s.set_defaults(func=cmd_trajectory)
    s = sub.add_parser("run", help="one error-free free-inertial run with figures")
    add_fmu_argument(s)
    s.add_argument("--out", default="report/run")
    s.set_defaults(func=cmd_run)
    s = sub.add_parser("study", help="the paper study: all sections, summary.json, report page")
    add_fmu_argument(s)
    s.add_argument("--out", default="report")
    s.add_argument("--quiet", action="store_true", help="no progress bars")
    s.set_defaults(func=cmd_study)
    from harness.montecarlo import cli as mc_cli
    from harness.montecarlo import gate as mc_gate

    mc_cli.add_parser(sub)
    mc_gate.add_parser(sub)
    from harness import bench, compare
    from harness.hil import cli as hil_cli

    bench.add_parser(sub)
    compare.add_parser(sub)
    hil_cli.add_parser(sub)
    from harness.system import cosim_cli

    cosim_cli.add_parser(sub)
    from harness.gnss_raw import cli as gnss_raw_cli

    gnss_raw_cli.add_parser(sub)
    from harness.replay import cli as replay_cli

    replay_cli.add_parser(sub)
    args = p.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
