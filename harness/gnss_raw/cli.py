"""`gpsins gnss-raw`: a u-blox log (or a RINEX 3 observation and navigation pair, `--rinex`)
through the front end and the FMU's GNSS-only fix, scored against the RTK reference beside
RTKLIB's single-point solution of the same log with the same ionosphere model: Klobuchar for
`--iono klobuchar`, else the dual-frequency (ionosphere-free code) one, the Klobuchar one
shown too."""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from harness.gnss_raw import rtklib
from harness.gnss_raw.dual_frequency import MODES
from harness.gnss_raw.gnss_only import fmu_gnss_fixes
from harness.gnss_raw.pipeline import DEFAULT_MASK_DEG, front_end
from harness.gnss_raw.reference import read_pos
from harness.gnss_raw.scoring import score
from harness.interface import add_fmu_argument


def cmd_gnss_raw(args: argparse.Namespace) -> int:
    """Run the front end, the FMU and (if installed) RTKLIB; print the comparison."""
    systems = tuple(name.strip() for name in args.systems.split(","))
    source, nav = (args.rinex[0], args.rinex[1]) if args.rinex else (args.ubx, None)
    try:
        fe = front_end(
            source,
            args.mask,
            causal=args.causal,
            systems=systems,
            nav=nav,
            iono=args.iono,
            smoothing=not args.no_iono_smoothing,
        )
    except ValueError as err:
        raise SystemExit(f"error: {err}") from err
    for line in fe.report():
        print(line, file=sys.stderr if line.startswith("read problem") else sys.stdout)
    fixes = fmu_gnss_fixes(args.fmu, fe)
    print(f"FMU GNSS-only fixes: {int(fixes.valid.sum())} of {len(fixes.tow)} epochs")
    spp = None
    others = {}
    if not args.no_rtklib:
        if not rtklib.available():
            raise SystemExit("error: RTKLIB not found (apt-get install rtklib) or use --no-rtklib")
        with tempfile.TemporaryDirectory() as tmp:
            if args.rinex:  # RTKLIB reads the same pair
                obs, nav = (Path(p) for p in args.rinex)
            else:
                obs, nav = rtklib.to_rinex(args.ubx, tmp)
                if "Galileo" in fe.systems:  # convbin decodes no Galileo ephemeris: add ours
                    nav = rtklib.mixed_nav(nav, fe.store, Path(tmp) / "mixed.nav")
            out = Path(tmp) / "spp.pos"
            klobuchar = read_pos(rtklib.spp(obs, nav, out, args.mask, systems=fe.systems))
            spp = klobuchar
            if args.iono != "klobuchar":  # the yardstick of the same model: iono-free codes
                out = Path(tmp) / "spp_dual.pos"
                spp = read_pos(rtklib.spp(obs, nav, out, args.mask, systems=fe.systems, dual=True))
                others["rnx2rtkp SPP, Klobuchar"] = klobuchar
                if "Galileo" in fe.systems:
                    print(
                        "note: rnx2rtkp 2.4.3 combines Galileo E1 with E5b only: its"
                        " dual-frequency solution has no Galileo satellite without E5b"
                    )
    if not args.ref:
        return 0
    ref = read_pos(args.ref)
    qualities = tuple(int(q) for q in args.ref_quality.split(","))
    print(f"reference: {args.ref}, epochs of quality {list(qualities)}")
    for line in score(fe, fixes, ref, spp, qualities, others).lines():
        print(line)
    if args.tight or args.withheld:
        from harness.gnss_raw.tight import coupled_run

        names = {3: "TC (mode 3)", 2: "LC on the FMU's fix (mode 2)", 0: "INS only (mode 0)"}
        for mode in (3, 2, 0):
            run = coupled_run(args.fmu, fe, args.dataset, mode)
            print(run.summary(ref).line(names[mode]))
            print(f"{'':28s} horizontal velocity RMSE {run.velocity_rmse(ref):.3f} m/s")
        print(f"{'FMU gnss_vn/ve (Doppler)':28s} horizontal velocity RMSE", end=" ")
        print(f"{run.velocity_rmse(ref, 'gnss'):.3f} m/s")
    if args.withheld:
        from harness.gnss_raw.withheld import WINDOW_LENGTH_S, WINDOW_START_S, run_windows

        print(
            f"withheld satellites {WINDOW_START_S:.0f}-{WINDOW_START_S + WINDOW_LENGTH_S:.0f} s"
            " after the first epoch; horizontal error vs RTK fixed (m):"
        )
        for r in run_windows(args.fmu, fe, args.dataset, ref):
            print(
                f"  {r.n_sats} satellites  {'TC' if r.mode == 3 else 'LC'}  at end"
                f" {r.end_error:6.2f}  max {r.max_error:6.2f}  drift over the window {r.drift:6.2f}"
            )
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `gnss-raw` on the main command line."""
    s = sub.add_parser(
        "gnss-raw", help="raw u-blox or RINEX log -> FMU GNSS-only fix vs RTK and RTKLIB"
    )
    s.add_argument("--ubx", default="data/walk_0827/gnss_1730.ubx", help="u-blox log")
    s.add_argument(
        "--rinex",
        nargs=2,
        metavar=("OBS", "NAV"),
        default=None,
        help="a RINEX 3 observation and navigation file instead of the u-blox log",
    )
    s.add_argument("--ref", default="data/walk_0827/gnss_1730_sf.pos", help="RTK reference .pos")
    add_fmu_argument(s)
    s.add_argument(
        "--ref-quality", default="1", help="reference qualities scored (1 fixed, 2 float): 1 or 1,2"
    )
    s.add_argument("--mask", type=float, default=DEFAULT_MASK_DEG, help="elevation mask (deg)")
    s.add_argument(
        "--systems", default="GPS,Galileo", help="systems used: GPS,Galileo (default) or GPS"
    )
    add_iono_arguments(s)
    s.add_argument("--no-rtklib", action="store_true", help="skip the rnx2rtkp comparison")
    s.add_argument(
        "--causal", action="store_true", help="an ephemeris only from its reception (real time)"
    )
    s.add_argument("--dataset", default="data/walk_0827", help="replay data set with the IMU")
    s.add_argument("--tight", action="store_true", help="also TC, LC and INS-only with the IMU")
    s.add_argument("--withheld", action="store_true", help="also the withheld-satellite windows")
    s.set_defaults(func=cmd_gnss_raw)


def add_iono_arguments(parser: argparse.ArgumentParser) -> None:
    """`--iono` and `--no-iono-smoothing` (`gnss-raw`, `replay --raw`)."""
    parser.add_argument(
        "--iono",
        choices=MODES,
        default="auto",
        help="L1 ionosphere: measured from the satellite's second frequency (GPS L2C, Galileo"
        " E5b/E5a) and carrier-smoothed where tracked, Klobuchar elsewhere (auto, default);"
        " measured only (dual: the others dropped); Klobuchar only",
    )
    parser.add_argument(
        "--no-iono-smoothing",
        action="store_true",
        help="the dual-frequency delay from the codes alone (the ionosphere-free code"
        " combination, as rnx2rtkp's dual-frequency single point solution)",
    )
