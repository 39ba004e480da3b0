"""One Monte Carlo run, executed on a Dask worker: draw the errors, simulate the sensors, run
the FMU in every mode of the campaign, and score it against the truth."""

from __future__ import annotations

import os
import socket
import time
from dataclasses import dataclass, field

import numpy as np

from harness.cosim import run_fmu
from harness.fmu_params import gnss_params
from harness.gnss import GnssConfig, simulate_gnss
from harness.interface import interface
from harness.montecarlo.config import MODES, CampaignConfig
from harness.montecarlo.draws import LevelSigmas, draw_run
from harness.montecarlo.fix_nis import fix_nis
from harness.montecarlo.fmu_blob import FmuBlob
from harness.scenario import aided_inputs, score
from harness.scoring import metrics
from harness.sensors import apply_init_errors
from harness.truth import Trajectory

#: The group of the FMU's 1-sigma outputs, in the column order of the error series (pos NED,
#: vel NED, att).
SD_GROUP = "sigmas"

#: FMU status code of a fault.
STATUS_FAULT = 3


@dataclass
class ModeOutcome:
    """The result of one run in one mode.

    Attributes:
        figures: name -> (value, unit), the RMSE and maxima of `harness.scoring.metrics`.
        t: (K,) times of the stored series (s), every `stride_s` from 0; with the 1 s GNSS
            interval these are the GNSS epochs, before the epoch's update.
        err: (K, 9) navigation error: position NED (m), velocity NED (m/s), roll/pitch/yaw (deg).
        sd: (K, 9) the filter's 1-sigma of the same (the `nav_sd_*` outputs).
        nis_t: (m,) times of the GNSS epochs (s).
        nis: (m,) the GNSS-fix NIS proxy at each epoch (`harness.montecarlo.fix_nis`).
        fmu_s: wall time of the co-simulation (s).
        faults: output epochs with `nav_status` 3.
        accepted, rejected: scalar measurements fused / refused by the innovation gate or as
            invalid over the run (`meas_accepted`, `meas_rejected` at the end).
    """

    figures: dict[str, tuple[float, str]]
    t: np.ndarray
    err: np.ndarray
    sd: np.ndarray
    nis_t: np.ndarray
    nis: np.ndarray
    fmu_s: float
    faults: int
    accepted: int
    rejected: int


@dataclass
class RunOutcome:
    """The result of one run in every mode of the campaign.

    Attributes:
        run: run index.
        modes: mode name -> its outcome.
        run_s: wall time of the whole run on the worker (s).
        cpu_s: CPU time of the worker process for the run (s); unlike `run_s`, hardly
            affected by other load on the machine.
        worker: host and process id of the worker that ran it.
    """

    run: int
    modes: dict[str, ModeOutcome] = field(default_factory=dict)
    run_s: float = 0.0
    cpu_s: float = 0.0
    worker: str = ""


def fmu_parameters(
    config: CampaignConfig, mode: str, init_params: dict[str, float]
) -> dict[str, float]:
    """The FMU parameters of one run: tuning matched to the simulated errors, then the
    campaign's `sets` and `scales`."""
    sigmas = LevelSigmas.of_level(config.level, config.yaw_sd_deg, config.pos_sd_m)
    params = {
        "mode": MODES[mode],
        "gravity_model": 1,
        **init_params,
        **sigmas.fmu_parameters(),
        **gnss_params(GnssConfig()),
    }
    params.update(config.sets)
    for name, factor in config.scales:
        if name not in params:
            raise KeyError(f"cannot scale {name!r}: not a tuned parameter ({sorted(params)})")
        params[name] *= factor
    return params


def run_job(run: int, config: CampaignConfig, truth: Trajectory, fmu: FmuBlob) -> RunOutcome:
    """Run number `run` of the campaign `config` on `truth` (the Dask task)."""
    start, cpu = time.perf_counter(), time.process_time()
    sigmas = LevelSigmas.of_level(config.level, config.yaw_sd_deg, config.pos_sd_m)
    draw = draw_run(config.seed, run, sigmas)
    imu = sigmas.imu_model().apply(truth.dtheta, truth.dvel, truth.dt_imu, draw.imu_seed)
    gnss_config = GnssConfig()
    gnss = simulate_gnss(truth, gnss_config, seed=draw.gnss_seed)
    path = fmu.local_path()
    inputs = aided_inputs(truth, imu.dtheta, imu.dvel, gnss, raw=True, fmu=path)
    init_params = apply_init_errors(truth.at(0), draw.init)
    stride = max(int(round(config.stride_s / truth.dt_imu)), 1)
    outcome = RunOutcome(run=run, worker=f"{socket.gethostname()}:{os.getpid()}")
    for mode in config.modes:
        t0 = time.perf_counter()
        result = run_fmu(path, fmu_parameters(config, mode, init_params), inputs)
        fmu_s = time.perf_counter() - t0
        errors = score(truth, result)
        err = np.column_stack([errors.pos_ned, errors.vel_ned, errors.att])
        sd = np.column_stack([result[name] for name in interface(path).names(SD_GROUP)])
        nis_t, nis = fix_nis(result, gnss.raw, gnss_config)
        outcome.modes[mode] = ModeOutcome(
            figures=metrics(errors),
            t=errors.t[::stride],
            err=err[::stride],
            sd=sd[::stride],
            nis_t=nis_t,
            nis=nis,
            fmu_s=fmu_s,
            faults=int(np.sum(result["nav_status"] == STATUS_FAULT)),
            accepted=int(result["meas_accepted"][-1]),
            rejected=int(result["meas_rejected"][-1]),
        )
    outcome.run_s = time.perf_counter() - start
    outcome.cpu_s = time.process_time() - cpu
    return outcome
