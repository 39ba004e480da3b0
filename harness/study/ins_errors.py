"""The INS error study: every Table II case, free-inertial, on the truth route (paper sec. III.B).

Each of the 15 cases (each error alone at Low, Medium and High, then all errors together at
each level) is run through the FMU in free-inertial mode (mode 0) with JSBSim's gravity model
(gravity_model 1): the case's IMU errors are applied to the true increments and its
initialization errors to the `init_*` parameters.
"""

from __future__ import annotations

from pathlib import Path

from harness.cosim import imu_only
from harness.scenario import RunResult, run_and_score
from harness.sensors import ErrorCase, all_cases, apply_init_errors
from harness.study.parallel import parallel_map
from harness.truth import Trajectory

#: Seed of the first case's IMU errors; case i uses BASE_SEED + i. Table II's errors are
#: deterministic constants, so the seed only matters for a base model with random parts.
BASE_SEED = 2014


def run_name(case: ErrorCase) -> str:
    """The run's unique name, e.g. "ins_gyro_bias_high"."""
    return f"ins_{case.name}_{case.level}"


def case_params(tr: Trajectory, case: ErrorCase) -> dict[str, float]:
    """FMU parameters of a case: free inertial, JSBSim gravity, init_* with the case's errors."""
    return {"mode": 0, "gravity_model": 1, **apply_init_errors(tr.at(0), case.init)}


def error_case_run(
    fmu: str | Path, tr: Trajectory, case: ErrorCase, seed: int, progress: bool = False
) -> RunResult:
    """Run one Table II case INS-only on `tr` and score it against the truth."""
    imu = case.imu.apply(tr.dtheta, tr.dvel, tr.dt_imu, rng=seed)
    labels = {"section": "ins", "case": case.name, "level": case.level, "mode": "INS"}
    return run_and_score(
        fmu,
        tr,
        run_name(case),
        case_params(tr, case),
        inputs=imu_only(imu.dtheta, imu.dvel, tr.dt_imu, fmu=fmu),
        labels=labels,
        progress=progress,
    )


def error_runs(
    fmu: str | Path, tr: Trajectory, cases: list[ErrorCase] | None = None, progress: bool = False
) -> list[tuple[ErrorCase, RunResult]]:
    """Run every case (default: the 15 of `all_cases()`), in order; return (case, result) pairs."""
    cases = all_cases() if cases is None else cases
    calls = [((fmu, tr, case, BASE_SEED + i), {}) for i, case in enumerate(cases)]
    return list(zip(cases, parallel_map(error_case_run, calls), strict=True))
