"""Unix-style GPST seconds (GPST calendar time counted from 1970 as if UTC) and back."""

from __future__ import annotations

import datetime as dt


def gpst_text(seconds: float) -> str:
    """`2025/08/28 17:30:39.749` for Unix-style GPST seconds."""
    t = dt.datetime(1970, 1, 1) + dt.timedelta(seconds=seconds)
    return t.strftime("%Y/%m/%d %H:%M:%S.") + f"{t.microsecond // 1000:03d}"
