"""The error every reader raises, and the tally of what it skipped."""

from __future__ import annotations

from collections import Counter
from pathlib import Path


class LogError(ValueError):
    """A log that cannot be read without guessing: names the file and, where known, the line."""

    def __init__(self, path: str | Path, message: str, line: int | None = None) -> None:
        where = f"{path}:{line}" if line is not None else f"{path}"
        super().__init__(f"{where}: {message}")
        self.path = Path(path)
        self.line = line


class Skips(Counter):
    """Reason -> number of lines or records skipped, with the first line of each reason."""

    def __init__(self) -> None:
        super().__init__()
        self.first: dict[str, int] = {}

    def add(self, reason: str, line: int) -> None:
        """Count one skipped line for `reason`."""
        self[reason] += 1
        self.first.setdefault(reason, line)

    def describe(self) -> list[str]:
        """One readable line per reason."""
        return [f"{n} x {r} (first at line {self.first[r]})" for r, n in sorted(self.items())]
