"""Simulated GNSS outages: windows in which the FMU gets no fix.

Two ways to write them (times in seconds after the first GNSS fix):
- `START:LENGTH:GAP`: outages of LENGTH seconds starting at START, START + GAP, START + 2 GAP,
  ... (GAP is start to start: "15 s outages every 45 s, the first 40 s in" is `40:15:45`);
- `A-B,C-D`: explicit windows [A, B), [C, D).
An outage is scored only if the log has a reference fix after its end; the others are kept in
`Outages.cut` and reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Outages:
    """Outage windows in absolute time (GPST s), sorted and disjoint.

    Attributes:
        windows: (K, 2) start and end of each outage.
        spec: the text they came from (for the report).
    """

    windows: np.ndarray
    spec: str

    def inside(self, t: np.ndarray) -> np.ndarray:
        """Boolean: each time lies in an outage."""
        t = np.asarray(t)
        hit = np.zeros(t.shape, dtype=bool)
        for a, b in self.windows:
            hit |= (t >= a) & (t < b)
        return hit


def parse_outages(spec: str, first_fix: float, last_fix: float) -> Outages:
    """Outages from `spec` (see the module doc), relative to `first_fix`, up to `last_fix`."""
    spec = spec.strip()
    if not spec or spec.lower() == "off":
        return Outages(np.zeros((0, 2)), "off")
    windows: list[tuple[float, float]] = []
    try:
        if ":" in spec:
            start, length, gap = (float(x) for x in spec.split(":"))
            if not (length > 0 and gap > length and start >= 0):
                raise ValueError("need LENGTH > 0, GAP > LENGTH, START >= 0")
            t = start
            while first_fix + t < last_fix:
                windows.append((t, t + length))
                t += gap
        else:
            for part in spec.split(","):
                a, b = (float(x) for x in part.split("-"))
                if not b > a >= 0:
                    raise ValueError(f"window {part!r} must have 0 <= start < end")
                windows.append((a, b))
    except ValueError as e:
        raise ValueError(f"outage spec {spec!r}: {e} (START:LENGTH:GAP or A-B,C-D)") from e
    w = np.array(sorted(windows)) + first_fix
    if len(w) > 1 and np.any(w[1:, 0] < w[:-1, 1]):
        raise ValueError(f"outage spec {spec!r}: windows overlap")
    return Outages(w, spec)
