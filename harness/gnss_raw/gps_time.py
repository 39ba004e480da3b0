"""GPS time: week and time of week, the 10-bit week of the navigation message, time differences
across a week boundary.

Times are kept as (week, seconds of week) so that differences of a few hours keep their
nanoseconds (a float of seconds since 1980 would round to 0.2 us).
"""

from __future__ import annotations

from harness.logs.rtklib_pos import GPS_EPOCH

#: Seconds in a GPS week.
WEEK_S = 604800.0
#: Half a week: a time difference larger than this crossed a week boundary.
HALF_WEEK_S = 302400.0


def unix_gpst(week, tow):
    """GPST as Unix-style seconds (the replay's and the logs' time scale) of GPS `week` and
    seconds of week `tow` (scalars or arrays)."""
    return week * WEEK_S + tow + GPS_EPOCH


def full_week(week_mod_1024: int, reference_week: int) -> int:
    """The full GPS week whose 10 least significant bits are `week_mod_1024`, nearest to
    `reference_week` (e.g. the receiver's full week): resolves the 1024-week rollover."""
    if not 0 <= week_mod_1024 < 1024:
        raise ValueError(f"10-bit week {week_mod_1024} out of range")
    k = round((reference_week - week_mod_1024) / 1024)
    return week_mod_1024 + 1024 * k


def seconds_between(week: int, tow: float, ref_week: int, ref_tow: float) -> float:
    """(week, tow) - (ref_week, ref_tow) in seconds."""
    return (week - ref_week) * WEEK_S + (tow - ref_tow)


def wrap_week(dt: float) -> float:
    """A time-of-week difference brought into [-half week, half week]: IS-GPS-200's rule for
    t - toe and t - toc when only seconds of week are known."""
    if dt > HALF_WEEK_S:
        return dt - WEEK_S
    if dt < -HALF_WEEK_S:
        return dt + WEEK_S
    return dt
