"""`python -m harness compare`: the same numbers to N digits, machine timings left out."""

from __future__ import annotations

import json

from harness.cli import main
from harness.compare import compare, same_to_digits


def row(run: str, metric: str, value: float) -> dict:
    """A row of the study's table."""
    return {"run": run, "case": "c", "level": "l", "mode": "LC", "metric": metric, "value": value}


def summary(north: float, wall: float, rows_reversed: bool = False) -> dict:
    """A small study summary: two rows, a wall time, a machine timing block."""
    rows = [row("a", "rmse_north", north), row("a", "rmse_east", 2.0)]
    return {
        "meta": {"wall_s": wall, "truth_wall_s": wall, "duration_s": 630.0},
        "timing": {"worker_run_s_mean": wall},
        "modes": {"LC": {"fmu_s_mean": wall, "nees": [1.0, 3.0]}},
        "rows": rows[::-1] if rows_reversed else rows,
    }


def test_digits_are_significant_digits():
    assert same_to_digits(9.2034, 9.2049, 3)
    assert not same_to_digits(9.204, 9.206, 3)
    assert not same_to_digits(9.204, 9.214, 3)
    assert same_to_digits(1.23e-9, 1.234e-9, 3)
    assert same_to_digits(float("nan"), float("nan"), 3)
    assert not same_to_digits(float("nan"), 1.0, 3)


def test_timings_are_left_out_and_rows_matched_by_identity():
    r = compare(summary(9.2001, 40.0), summary(9.2002, 81.0, rows_reversed=True))
    # rmse_north, rmse_east, duration_s, the two NEES: no wall or worker timing.
    assert r["numbers"] == 5
    assert r["differ"] == []
    assert r["worst_at"] == "/rows/a/c/l/LC/rmse_north"
    assert abs(r["worst_relative"] - 1e-4 / 9.2002) < 1e-12


def test_a_moved_number_and_a_missing_one_fail_the_command(tmp_path, capsys):
    before, after = tmp_path / "before.json", tmp_path / "after.json"
    before.write_text(json.dumps(summary(9.20, 40.0)))
    after.write_text(json.dumps(summary(9.21, 40.0)))
    assert main(["compare", str(before), str(after)]) == 1
    assert "rmse_north: 9.2 -> 9.21" in capsys.readouterr().out
    assert main(["compare", str(before), str(after), "--digits", "2"]) == 0
    moved = summary(9.20, 40.0)
    moved["rows"].pop()
    after.write_text(json.dumps(moved))
    assert main(["compare", str(before), str(after)]) == 1
    assert "only before: /rows/a/c/l/LC/rmse_east" in capsys.readouterr().out


def test_an_unreadable_file_is_a_clear_error(tmp_path):
    good = tmp_path / "good.json"
    good.write_text(json.dumps(summary(1.0, 1.0)))
    missing = tmp_path / "missing.json"
    try:
        main(["compare", str(good), str(missing)])
    except SystemExit as e:
        assert "cannot read" in str(e) and "missing.json" in str(e)
    else:
        raise AssertionError("a missing file must stop the command")
