"""Per-file tally of a cargo-mutants run, with the survivors listed in mutants/equivalent.md
counted apart: `python3 mutants/tally.py mutants.out [more.out ...]` prints a Markdown table.
Each argument is a cargo-mutants output directory or an outcomes file written by `--save`.

A later run of the same mutant (e.g. `--re` after new tests) replaces the earlier outcome;
mutants are identified by their cargo-mutants name. `--whole FILE` (repeatable) says a later
run covered FILE entirely (after its code changed, so the names moved): its earlier outcomes
are dropped. `--save FILE` writes the merged outcomes (name, file, result) to FILE, a record
that later tallies can start from (cargo-mutants' output directories are not kept).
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


def outcomes(dirs: list[str], whole: set[str]) -> dict[str, tuple[str, str]]:
    """Mutant name -> (file, summary), the last run winning; for a file in `whole`, only the
    last run that has it counts."""
    out = {}
    for d in dirs:
        run = {}
        path = Path(d) / "outcomes.json" if Path(d).is_dir() else Path(d)
        for o in json.loads(path.read_text())["outcomes"]:
            m = o["scenario"]
            if not isinstance(m, dict) or "Mutant" not in m:
                continue  # the baseline
            run[m["Mutant"]["name"]] = (m["Mutant"]["file"], o["summary"])
        covered = {f for f, _ in run.values()} & whole
        out = {k: v for k, v in out.items() if v[0] not in covered}
        out.update(run)
    return out


def main() -> None:
    """Print the table for the output directories named on the command line."""
    equivalent = equivalent_names()
    per_file: dict[str, Counter] = defaultdict(Counter)
    args, whole, save = sys.argv[1:], set(), None
    while "--whole" in args:
        i = args.index("--whole")
        whole.add(args[i + 1])
        del args[i : i + 2]
    if "--save" in args:
        i = args.index("--save")
        save = Path(args[i + 1])
        del args[i : i + 2]
    merged = outcomes(args, whole)
    if save:
        save.write_text(record(merged))
    for name, (file, summary) in merged.items():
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


def record(merged: dict[str, tuple[str, str]]) -> str:
    """The merged outcomes in the shape of cargo-mutants' outcomes.json, one mutant per line."""
    lines = [
        json.dumps({"scenario": {"Mutant": {"name": n, "file": f}}, "summary": s})
        for n, (f, s) in sorted(merged.items())
    ]
    return '{"outcomes": [\n' + ",\n".join(lines) + "\n]}\n"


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
