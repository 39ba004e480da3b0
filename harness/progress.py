"""Progress bars on stderr for long work: tqdm (replacing a hand-written bar), silent when
disabled; on a non-terminal it redraws at most every 10 s, so logs stay short."""

from __future__ import annotations

import sys

from tqdm import tqdm


class Progress:
    """Report `done / total` of a labelled piece of work."""

    def __init__(self, total: int, label: str, enabled: bool = True) -> None:
        tty = sys.stderr.isatty()
        self._bar = tqdm(
            total=max(int(total), 1),
            desc=label,
            disable=not enabled,
            file=sys.stderr,
            mininterval=1.0 if tty else 10.0,
            leave=True,
            dynamic_ncols=tty,
        )

    def update(self, done: int) -> None:
        """Move the bar to `done`."""
        self._bar.update(done - self._bar.n)

    def close(self) -> None:
        """Finish the bar."""
        self._bar.close()
