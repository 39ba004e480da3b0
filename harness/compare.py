"""`python -m harness compare A B`: do two summaries give the same numbers to N digits?

For changes that must not move accuracy (speed work, refactoring): every number of two
`summary.json` files (the study's or a Monte Carlo campaign's) is compared at `--digits`
significant digits, wall and CPU times left out. Rows of the study are matched by their run,
case, level, mode and metric, not by their position. Prints how many numbers differ and the
largest relative change; exits 1 when any differs or the two do not hold the same numbers.

    python -m harness compare before/summary.json report/summary.json [--digits 3]
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Iterator
from pathlib import Path

#: Keys of measurements of the machine, not of the navigation (left out of the comparison):
#: those containing one of these words, and the FMU's identity and timing blocks.
MACHINE_WORDS = ("wall", "cpu", "startup", "fmu_s")
MACHINE_BLOCKS = ("fmu", "timing")
#: What identifies a row of the study's table.
ROW_KEY = ("run", "case", "level", "mode", "metric")


def is_row(x) -> bool:
    """A row of the study's table (identified by ROW_KEY, not by its position)."""
    return isinstance(x, dict) and "metric" in x and "value" in x


def numbers(x, path: str = "") -> Iterator[tuple[str, float]]:
    """Every number below `x` with its path; rows keyed by their identity."""
    if isinstance(x, dict):
        if is_row(x):
            yield from numbers(x["value"], path + "/" + "/".join(str(x.get(k)) for k in ROW_KEY))
            return
        for k, v in x.items():
            if k not in MACHINE_BLOCKS and not any(w in k for w in MACHINE_WORDS):
                yield from numbers(v, f"{path}/{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from numbers(v, path if is_row(v) else f"{path}[{i}]")
    elif isinstance(x, (int, float)) and not isinstance(x, bool):
        yield path, float(x)


def same_to_digits(a: float, b: float, digits: int) -> bool:
    """`a` and `b` printed with `digits` significant digits are the same (NaN equals NaN)."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return f"{a:.{digits}g}" == f"{b:.{digits}g}"


def compare(before: dict, after: dict, digits: int = 3) -> dict:
    """The comparison: counts, the numbers that differ, the largest relative change."""
    a, b = dict(numbers(before)), dict(numbers(after))
    common = [k for k in a if k in b]
    differ = [(k, a[k], b[k]) for k in common if not same_to_digits(a[k], b[k], digits)]
    worst, where = 0.0, None
    for k in common:
        x, y = a[k], b[k]
        if math.isfinite(x) and math.isfinite(y) and x != y:
            rel = abs(x - y) / max(abs(x), abs(y))
            if rel > worst:
                worst, where = rel, k
    return {
        "numbers": len(common),
        "differ": differ,
        "only_before": sorted(set(a) - set(b)),
        "only_after": sorted(set(b) - set(a)),
        "worst_relative": worst,
        "worst_at": where,
    }


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the `compare` command to the harness CLI."""
    p = subparsers.add_parser(
        "compare", help="do two summary.json files give the same numbers to N digits?"
    )
    p.add_argument("before", type=Path)
    p.add_argument("after", type=Path)
    p.add_argument("--digits", type=int, default=3, help="significant digits (default 3)")
    p.set_defaults(func=main)
    return p


def main(args: argparse.Namespace) -> int:
    """Print the comparison; 1 when a number differs or is missing on one side."""
    if not 1 <= args.digits <= 17:
        raise SystemExit(f"compare: --digits must be 1 to 17, not {args.digits}")
    loaded = []
    for path in (args.before, args.after):
        try:
            loaded.append(json.loads(path.read_text()))
        except (OSError, json.JSONDecodeError) as e:
            raise SystemExit(f"compare: cannot read {path}: {e}") from None
    r = compare(*loaded, digits=args.digits)
    print(
        f"{r['numbers']} numbers, {len(r['differ'])} differ at {args.digits} digits; "
        f"largest relative change {r['worst_relative']:.2g}"
        + (f" ({r['worst_at']})" if r["worst_at"] else "")
    )
    for k, x, y in r["differ"]:
        print(f"  {k}: {x!r} -> {y!r}")
    for side in ("only_before", "only_after"):
        for k in r[side]:
            print(f"  {side.replace('_', ' ')}: {k}")
    return 1 if r["differ"] or r["only_before"] or r["only_after"] else 0
