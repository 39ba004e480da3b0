"""The sensor FMU's integer parameters mapped to the harness's error models."""

from __future__ import annotations

from harness.gnss import GnssConfig
from harness.sensors import LEVELS, ImuErrorModel
from harness.study.aided import imu_model
from harness.study.tight import DEGRADED

#: `imu_grade` codes: 0 = the Table II errors of `imu_level` (with navigation-grade noise, as the
#: study's aided runs), then the harness's named grades.
GRADE_CODES = (None, "navigation", "tactical", "industrial", "consumer")

#: `coverage` codes: 0 = every satellite above the mask, 1 = the paper's degraded coverage.
COVERAGE_CODES = ("full", "degraded")


def imu_for(level: int, grade: int) -> ImuErrorModel:
    """The IMU error model of the codes (ValueError naming the code when out of range)."""
    if not 0 <= level < len(LEVELS):
        raise ValueError(f"imu_level {level} outside 0..{len(LEVELS) - 1} ({', '.join(LEVELS)})")
    if not 0 <= grade < len(GRADE_CODES):
        raise ValueError(f"imu_grade {grade} outside 0..{len(GRADE_CODES) - 1}")
    return imu_model(LEVELS[level], GRADE_CODES[grade])


def gnss_for(coverage: int) -> GnssConfig:
    """The GNSS settings of a coverage code (the default error budget)."""
    if not 0 <= coverage < len(COVERAGE_CODES):
        raise ValueError(f"coverage {coverage} outside 0..{len(COVERAGE_CODES) - 1}")
    return GnssConfig(schedule=DEGRADED) if coverage == 1 else GnssConfig()
