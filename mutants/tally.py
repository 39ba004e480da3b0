"""Per-file tally of a cargo-mutants run, with the survivors listed in mutants/equivalent.md
counted apart: `python3 mutants/tally.py mutants.out [more.out ...]` prints a Markdown table.

A later run of the same mutant (e.g. `--re` after new tests, or a re-run of a changed file)
replaces the earlier outcome; mutants are identified by their cargo-mutants name.
"""

import json
import re
import sys
from collections import Counter, defaultdict
from pathlib import Path

EQUIVALENT = Path(__file__).with_name("equivalent.md")


def equivalent_names() -> set[str]:
    """`file:line:col mutation` of every mutant listed as equivalent."""
    names = set()
    for line in EQUIVALENT.read_text().splitlines():
        m = re.match(r"- `([^`]+)` (.+?): ", line)
        if m:
            names.add(f"{m.group(1)}: {m.group(2).replace('`', '')}")
    return names


def outcomes(dirs: list[str]) -> dict[str, tuple[str, str]]:
    """Mutant name -> (file, summary), the last run winning."""
    out = {}
    for d in dirs:
        for o in json.loads((Path(d) / "outcomes.json").read_text())["outcomes"]:
            m = o["scenario"]
            if not isinstance(m, dict) or "Mutant" not in m:
                continue  # the baseline
            out[m["Mutant"]["name"]] = (m["Mutant"]["file"], o["summary"])
    return out


def main() -> None:
    """Print the table for the output directories named on the command line."""
    equivalent = equivalent_names()
    per_file: dict[str, Counter] = defaultdict(Counter)
    for name, (file, summary) in outcomes(sys.argv[1:]).items():
        kind = {
            "CaughtMutant": "caught",
            "MissedMutant": "missed",
            "Unviable": "unviable",
            "Timeout": "timeout",
        }.get(summary, summary)
        if kind == "missed" and name in equivalent:
            kind = "equivalent"
        per_file[file][kind] += 1
    cols = ["caught", "equivalent", "missed", "timeout", "unviable"]
    print("| file | " + " | ".join(cols) + " | caught of viable | of non-equivalent |")
    print("|---|" + "---|" * (len(cols) + 2))
    total = Counter()
    for file in sorted(per_file):
        total.update(per_file[file])
        print(row(f"`{file.removeprefix('fmu/src/')}`", per_file[file], cols))
    print(row("**all**", total, cols))


def row(label: str, c: Counter, cols: list[str]) -> str:
    """One table row: the counts and the caught shares (a timeout counts as caught)."""
    caught = c["caught"] + c["timeout"]
    viable = caught + c["missed"] + c["equivalent"]
    share = f"{100 * caught / viable:.1f} %" if viable else "-"
    strict = (
        f"{100 * caught / (viable - c['equivalent']):.1f} %" if viable > c["equivalent"] else "-"
    )
    return f"| {label} | " + " | ".join(str(c[k]) for k in cols) + f" | {share} | {strict} |"


if __name__ == "__main__":
    main()
