"""mutants/tally.py: the merge of cargo-mutants runs behind the README's mutation table."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def load_tally():
    """Import mutants/tally.py (a script, not a package)."""
    spec = importlib.util.spec_from_file_location("tally", ROOT / "mutants" / "tally.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def write_run(directory: Path, outcomes: list[tuple[str, str, str]]) -> Path:
    """A cargo-mutants output directory holding `outcomes` (name, file, summary)."""
    directory.mkdir()
    rows = [{"scenario": "Baseline", "summary": "Success"}] + [
        {"scenario": {"Mutant": {"name": n, "file": f}}, "summary": s} for n, f, s in outcomes
    ]
    (directory / "outcomes.json").write_text(json.dumps({"outcomes": rows}))
    return directory


def tally(monkeypatch, capsys, *args: str) -> dict[str, list[str]]:
    """Run the script's main on `args`; the table's rows by label."""
    monkeypatch.setattr(sys, "argv", ["tally.py", *args])
    load_tally().main()
    rows = {}
    for line in capsys.readouterr().out.splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0]] = cells[1:]
    return rows


def test_a_later_run_replaces_an_earlier_outcome_and_whole_drops_moved_names(
    tmp_path, monkeypatch, capsys
):
    first = write_run(
        tmp_path / "first",
        [
            ("fmu/src/a.rs:1:1 replace f with 0", "fmu/src/a.rs", "MissedMutant"),
            ("fmu/src/a.rs:2:1 replace g with 1", "fmu/src/a.rs", "CaughtMutant"),
            ("fmu/src/b.rs:5:5 replace h with 2", "fmu/src/b.rs", "MissedMutant"),
        ],
    )
    second = write_run(
        tmp_path / "second",
        [
            ("fmu/src/a.rs:1:1 replace f with 0", "fmu/src/a.rs", "CaughtMutant"),
            ("fmu/src/b.rs:7:5 replace h with 2", "fmu/src/b.rs", "Timeout"),
        ],
    )
    rows = tally(monkeypatch, capsys, str(first), str(second))
    # a.rs: its missed mutant caught later; b.rs: both names kept (different lines).
    assert rows["`a.rs`"][:5] == ["2", "0", "0", "0", "0"]
    assert rows["`b.rs`"][:5] == ["0", "0", "1", "1", "0"]
    rows = tally(monkeypatch, capsys, str(first), str(second), "--whole", "fmu/src/b.rs")
    assert rows["`b.rs`"][:5] == ["0", "0", "0", "1", "0"]
    assert rows["**all**"][:5] == ["2", "0", "0", "1", "0"]
    assert rows["**all**"][5:] == ["100.0 %", "100.0 %"]


def test_listed_equivalents_count_apart_and_the_saved_record_tallies_the_same(
    tmp_path, monkeypatch, capsys
):
    equivalent = load_tally().equivalent_names()
    name = sorted(equivalent)[0]
    file = name.split(":")[0]
    run = write_run(
        tmp_path / "run",
        [
            (name, file, "MissedMutant"),
            (f"{file}:9999:1 replace x with y", file, "MissedMutant"),
            (f"{file}:9998:1 replace x with z", file, "Unviable"),
        ],
    )
    saved = tmp_path / "record.json"
    rows = tally(monkeypatch, capsys, str(run), "--save", str(saved))
    label = f"`{file.removeprefix('fmu/src/')}`"
    assert rows[label] == ["0", "1", "1", "0", "1", "0.0 %", "0.0 %"]
    assert tally(monkeypatch, capsys, str(saved)) == rows
