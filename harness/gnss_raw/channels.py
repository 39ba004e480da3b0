"""The FMU's 12 channels filled from the corrected measurements of each epoch.

The rule is the simulator's (`harness.gnss.channels.assign_channels`), so real and simulated
runs choose alike: satellites at or above the elevation mask are candidates; at most 12, the
highest in elevation, are tracked; a satellite tracked at the previous epoch keeps its channel,
a new one takes the lowest free channel. Every candidate left out is counted as a drop.
"""

from __future__ import annotations

import numpy as np

from harness.gnss.channels import CoverageWindow, assign_channels
from harness.gnss.constants import N_CHANNELS
from harness.gnss_raw.drops import DropCounter
from harness.gnss_raw.observations import EpochMeasurements, SatMeasurement

#: GPS PRNs 1..32 index the elevation table.
N_PRN = 32


def plan_channels(
    epochs: list[EpochMeasurements],
    mask_rad: float,
    drops: DropCounter,
    schedule: tuple[CoverageWindow, ...] = (),
    t0: float | None = None,
) -> list[list[SatMeasurement | None]]:
    """Per epoch, the measurement on each of the 12 channels (None: channel empty).

    `schedule` withholds satellites as in the simulator (times in s from `t0`, default the
    first epoch); withheld satellites are not counted as drops.
    """
    el = np.full((len(epochs), N_PRN), -np.inf)
    for k, em in enumerate(epochs):
        for s in em.sats:
            el[k, s.prn - 1] = s.elevation
    t = np.array([em.tow for em in epochs]) - (t0 if t0 is not None else epochs[0].tow)
    plan = assign_channels(t, el, mask_rad, schedule, N_CHANNELS)
    free = assign_channels(t, el, mask_rad, (), N_CHANNELS)
    out = []
    for k, em in enumerate(epochs):
        by_prn = {s.prn: s for s in em.sats}
        below = sum(1 for s in em.sats if s.elevation < mask_rad)
        drops.drop("below elevation mask", below)
        over = sum(1 for s in em.sats if s.elevation >= mask_rad) - int((free[k] >= 0).sum())
        drops.drop("over channel count", over)
        out.append([by_prn[i + 1] if i >= 0 else None for i in plan[k]])
    return out
