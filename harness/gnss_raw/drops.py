"""Why a raw observation did not reach the FMU: one counter per reason, over a whole log."""

from __future__ import annotations

from collections import Counter

#: The reasons, in the order the checks are made.
REASONS = (
    "system not used",  # SBAS, BeiDou, ...: none of the systems used (GPS, Galileo by default)
    # GPS other than L1 C/A, Galileo other than E1 (or its second E1 signal): no channel's
    # measurement (a second frequency used for the ionosphere is counted here too)
    "signal not used",
    "pseudorange invalid",  # the receiver's prValid flag is clear
    "no second frequency",  # --iono dual: the satellite has no valid second code
    "no ephemeris",
    "ephemeris not yet received",  # real-time (causal) use only
    "unhealthy",
    "outside fit interval",
    "no position yet",  # fewer than four usable satellites for the first position
    "below elevation mask",
    "over channel count",  # more satellites than the FMU's 12 channels
)


class DropCounter(Counter):
    """Counts of dropped observations by reason (one of `REASONS`)."""

    def drop(self, reason: str, n: int = 1) -> None:
        """Count `n` observations dropped for `reason`."""
        if reason not in REASONS:
            raise ValueError(f"unknown drop reason {reason!r}")
        if n:
            self[reason] += n

    def table(self) -> list[tuple[str, int]]:
        """(reason, count) for every reason with a count, in check order."""
        return [(r, self[r]) for r in REASONS if self[r]]
