"""The paper's degraded-coverage experiment on the real log: satellites withheld from the FMU so
that only n (3, 2, 1, 0) remain for a window, tight coupling against loose coupling on the
FMU's own fix (which has none below four satellites, so it coasts on the INS) and INS-only;
the error at the window's end against the RTK fixes.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.gnss.channels import CoverageWindow
from harness.gnss_raw.channels import plan_channels
from harness.gnss_raw.drops import DropCounter
from harness.gnss_raw.pipeline import FrontEnd
from harness.gnss_raw.reference import PosFile
from harness.gnss_raw.tight import coupled_run

#: Window start (s after the first epoch) and length (s): walking, inside the RTK-fixed span.
WINDOW_START_S, WINDOW_LENGTH_S = 60.0, 20.0


def withheld(fe: FrontEnd, window: CoverageWindow) -> FrontEnd:
    """The front end with satellites withheld in `window` (the highest kept)."""
    plan = plan_channels(fe.epochs, math.radians(fe.mask_deg), DropCounter(), (window,))
    return dataclasses.replace(fe, plan=plan)


@dataclass(frozen=True)
class WindowResult:
    """Horizontal error (m) at the window's end, its largest inside the window, and the drift
    over the window (|error at the end - error at the start|, which takes out the bias that
    the GNSS-only fix already has before the window)."""

    mode: int
    n_sats: int
    end_error: float
    max_error: float
    drift: float


def window_errors(run, ref: PosFile, tow0: float, start: float, length: float) -> tuple[float, ...]:
    """Horizontal error at the last fixed reference epoch of the window, the largest in it, and
    the drift |e_end - e_start| (m)."""
    ned = run.errors_at(ref, tow0 + start, tow0 + start + length)
    h = np.hypot(ned[:, 0], ned[:, 1])
    return float(h[-1]), float(h.max()), float(np.hypot(*(ned[-1, :2] - ned[0, :2])))


def run_windows(
    fmu: str | Path,
    fe: FrontEnd,
    dataset: str | Path,
    ref: PosFile,
    counts: tuple[int, ...] = (3, 2, 1, 0),
    modes: tuple[int, ...] = (3, 2),
    start: float = WINDOW_START_S,
    length: float = WINDOW_LENGTH_S,
) -> list[WindowResult]:
    """One run per satellite count and mode, one window each."""
    out = []
    tow0 = float(fe.epochs[0].tow)
    for n in counts:
        degraded = withheld(fe, CoverageWindow(start, start + length, n))
        for mode in modes:
            run = coupled_run(fmu, degraded, dataset, mode)
            out.append(WindowResult(mode, n, *window_errors(run, ref, tow0, start, length)))
    return out
