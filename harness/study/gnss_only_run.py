"""A GNSS-only run: the FMU flown on the truth with the simulated raw channels, its GNSS-only
fixes, the harness solver's fixes of the same measurements, and their errors.

The FMU computes its GNSS-only fix in every mode; mode 0 (free inertial) keeps the run free of
any filter, with the truth's ideal IMU so the INS (the solver's starting point) stays on track.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.cosim import CosimRun, imu_only, run_fmu
from harness.cosim.held import held_inputs, merge
from harness.fmu_params import gnss_params
from harness.gnss import GnssConfig, RawMeasurements, simulate_raw
from harness.interface import interface
from harness.scenario import exact_init_params
from harness.scoring import NavErrors
from harness.study.gnss_fixes import (
    GnssFixes,
    fix_difference,
    fix_errors,
    fmu_fixes,
    sigma_uere,
    solver_fixes,
)
from harness.truth import Trajectory

#: Seed of the GNSS errors: the study's (the aided runs fuse the same realization).
GNSS_SEED = 22

#: Besides the `gnss_fix` group, the outputs read from the FMU in a GNSS-only run.
RUN_EXTRA_OUTPUTS = ("nav_status", "meas_rejected")


@dataclass(eq=False)
class GnssOnlyRun:
    """The outcome of one GNSS-only run.

    Attributes:
        config: the GNSS simulation settings.
        seed: the seed of its errors.
        raw: the raw measurements fed to the FMU.
        run: the co-simulation.
        fmu: the FMU's fixes at every solved epoch.
        solver: the harness solver's fixes at the same epochs.
        errors: errors of the FMU's valid fixes against the antenna truth.
        sigma_uere: RMS pseudorange error of the simulation over the channels used (m).
        diff_pos, diff_vel: per-epoch distance FMU - harness solver, position (m) and velocity
            (m/s), at the epochs both solved.
    """

    config: GnssConfig
    seed: int
    raw: RawMeasurements
    run: CosimRun
    fmu: GnssFixes
    solver: GnssFixes
    errors: NavErrors
    sigma_uere: float
    diff_pos: np.ndarray
    diff_vel: np.ndarray


def gnss_only_params(tr: Trajectory, config: GnssConfig) -> dict[str, float]:
    """FMU parameters: free inertial from the exact initial state, JSBSim's gravity, and the
    pseudorange error model, mask and lever arm of the GNSS simulation."""
    return {"mode": 0, "gravity_model": 1, **exact_init_params(tr), **gnss_params(config)}


def run_raw(
    fmu: str | Path,
    tr: Trajectory,
    raw: RawMeasurements,
    config: GnssConfig,
    outputs: tuple[str, ...] | None = None,
    progress: bool = False,
) -> CosimRun:
    """Run the FMU on the truth's ideal IMU with the raw channels `raw` (held between epochs),
    its parameters from `config`."""
    inputs = merge(
        tr.dt_imu,
        imu_only(tr.dtheta, tr.dvel, tr.dt_imu, fmu=fmu),
        held_inputs(tr.n_steps, raw.index, raw.fmu_inputs()),
    )
    params = gnss_only_params(tr, config)
    if outputs is None:
        outputs = (*interface(fmu).names("gnss_fix"), *RUN_EXTRA_OUTPUTS)
    return run_fmu(fmu, params, inputs, outputs=outputs, progress=progress, label="GNSS only")


def analyse(raw: RawMeasurements, config: GnssConfig, seed: int, run: CosimRun) -> GnssOnlyRun:
    """The fixes, errors and cross-check of a finished run."""
    fmu = fmu_fixes(run, raw)
    p = gnss_params(config)
    solver = solver_fixes(raw, fmu.epoch, p["gnss_pr_sd"], p["gnss_pr_bias_sd"])
    both = fmu.valid & solver.valid
    diff_pos, diff_vel = fix_difference(fmu.select(both), solver.select(both))
    return GnssOnlyRun(
        config=config,
        seed=seed,
        raw=raw,
        run=run,
        fmu=fmu,
        solver=solver,
        errors=fix_errors(fmu.select(fmu.valid), raw),
        sigma_uere=sigma_uere(raw, fmu.epoch[fmu.valid]),
        diff_pos=diff_pos,
        diff_vel=diff_vel,
    )


def run_gnss_only(
    fmu: str | Path,
    tr: Trajectory,
    config: GnssConfig | None = None,
    seed: int = GNSS_SEED,
    progress: bool = False,
) -> GnssOnlyRun:
    """Simulate the GNSS of `tr` (default error budget unless `config`), run the FMU on its raw
    channels and analyse its GNSS-only fixes."""
    config = config or GnssConfig()
    raw = simulate_raw(tr, config, seed=seed)
    return analyse(raw, config, seed, run_raw(fmu, tr, raw, config, progress=progress))
