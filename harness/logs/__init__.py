"""Readers of real sensor logs, one per format: IMU CSV, RTKLIB time tags, RTKLIB .pos.

Every reader either returns what the file says or raises `LogError` naming the file and line;
lines it can safely drop (a truncated first or last line, a duplicate record) are counted in
the returned object's `skipped`, never dropped silently.
"""

from harness.logs.errors import LogError, Skips
from harness.logs.imu_csv import ImuColumns, ImuLog, read_imu_csv
from harness.logs.rtklib_pos import PosLog, read_pos
from harness.logs.timetag import TimeTags, read_timetags

__all__ = [
    "ImuColumns",
    "ImuLog",
    "LogError",
    "PosLog",
    "Skips",
    "TimeTags",
    "read_imu_csv",
    "read_pos",
    "read_timetags",
]
