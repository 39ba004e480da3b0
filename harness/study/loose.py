"""The paper's section V.A: loosely coupled (closed loop) and uncoupled (open loop) integration
against the stand-alone INS, a GNSS outage, an outlier fix, and ZUPT at rest."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from harness.cosim import imu_only
from harness.gnss import CoverageWindow, GnssConfig, simulate_gnss
from harness.report import figures
from harness.report.page import table_html
from harness.scenario import RunResult, aided_inputs, run_and_score
from harness.scoring.errors import radii
from harness.sensors import LEVELS, ImuErrorModel
from harness.study.aided import GNSS_SEED, IMU_SEED, AidedCase, filter_params, run_case
from harness.study.parallel import parallel_map
from harness.study.synthetic import at_rest
from harness.truth import Trajectory

#: The mid-flight GNSS outage (s from the start).
OUTAGE = (300.0, 360.0)
#: The epoch (s) of the multipath-like jump, and its size (m, north).
JUMP_AT, JUMP_M = 420.0, 50.0


def level_runs(fmu: str | Path, tr: Trajectory, progress: bool = False) -> list[RunResult]:
    """INS, uncoupled and loosely coupled runs at each Table II level on the same data."""
    calls = [
        ((fmu, tr, AidedCase(level, mode)), {"labels": {"section": "lc"}})
        for level in LEVELS
        for mode in ("INS", "UC", "LC")
    ]
    return parallel_map(run_case, calls)


def outage_run(fmu: str | Path, tr: Trajectory) -> RunResult:
    """Loosely coupled, High errors, with no satellites during `OUTAGE`."""
    gnss = GnssConfig(schedule=(CoverageWindow(OUTAGE[0], OUTAGE[1], 0),))
    return run_case(
        fmu,
        tr,
        AidedCase("high", "LC", gnss),
        name="lc_high_outage",
        labels={"section": "lc", "case": "outage_60s"},
    )


def jump_runs(fmu: str | Path, tr: Trajectory) -> tuple[RunResult, RunResult, float]:
    """Loosely coupled on an external PVT stream with one fix moved `JUMP_M` north, with the gate
    on (5 sigma) and off; also returns the time of the corrupted fix."""
    sim = simulate_gnss(tr, GnssConfig(), seed=GNSS_SEED)
    pvt = sim.pvt
    k = int(np.argmin(np.abs(pvt.t - JUMP_AT)))
    rm, _ = radii(np.radians(pvt.lat[k]))
    lat = pvt.lat.copy()
    lat[k] += np.degrees(JUMP_M / (rm + pvt.alt[k]))
    bad = dataclasses.replace(sim, pvt=dataclasses.replace(pvt, lat=lat))
    case = AidedCase("high", "LC", source="pvt")
    # The external receiver's own error figures (its PVT comes from the same least squares).
    pvt_sd = {
        "gps_pos_sd": 1.0,
        "gps_alt_sd": 1.5,
        "gps_vel_sd": 0.1,
        "gps_pos_bias_sd": 4.0,
        "gps_pos_bias_tau": 1800.0,
    }
    on = run_case(
        fmu,
        tr,
        case,
        name="lc_jump_gate5",
        gnss_sim=bad,
        extra={**pvt_sd, "gate_sigma": 5.0},
        labels={"section": "lc", "case": "jump_gate_on"},
    )
    off = run_case(
        fmu,
        tr,
        case,
        name="lc_jump_gate0",
        gnss_sim=bad,
        extra={**pvt_sd, "gate_sigma": 0.0},
        labels={"section": "lc", "case": "jump_gate_off"},
    )
    return on, off, float(pvt.t[k])


#: A poor IMU and poor initialization for the open- versus closed-loop comparison.
LARGE_ERRORS = ImuErrorModel(
    gyro_bias_dph=(20.0, -15.0, 25.0),
    accel_bias_ug=(3000.0, -2000.0, 2500.0),
    gyro_arw_dpsh=0.1,
    accel_vrw_mpsh=0.05,
)


def open_vs_closed(fmu: str | Path, tr: Trajectory) -> tuple[RunResult, RunResult]:
    """Uncoupled (open loop) against loosely coupled (closed loop) with large IMU errors and a 2 deg
    tilt / 5 deg heading initial error: the open loop linearizes about a drifting INS."""
    out = LARGE_ERRORS.apply(tr.dtheta, tr.dvel, tr.dt_imu, np.random.default_rng(IMU_SEED))
    sim = simulate_gnss(tr, GnssConfig(), seed=GNSS_SEED)
    base = filter_params(tr, "high", GnssConfig())
    base.update(LARGE_ERRORS.fmu_parameters())
    base.update(
        {
            "init_roll": base["init_roll"] + 2.0,
            "init_yaw": base["init_yaw"] + 5.0,
            "init_att_sd": 2.0,
            "init_yaw_sd": 5.0,
        }
    )
    inputs = aided_inputs(tr, out.dtheta, out.dvel, sim, fmu=fmu)
    res = []
    for mode, code in (("UC", 1), ("LC", 2)):
        res.append(
            run_and_score(
                fmu,
                tr,
                f"{mode.lower()}_large_errors",
                {**base, "mode": code},
                inputs,
                labels={"section": "lc", "case": "large_errors", "level": "large", "mode": mode},
            )
        )
    return res[0], res[1]


#: A tactical-grade IMU for the ZUPT scenario.
ZUPT_IMU = ImuErrorModel(
    gyro_bias_dph=(1.0, -1.0, 0.5),
    accel_bias_ug=(500.0, -300.0, 200.0),
    gyro_arw_dpsh=0.1,
    accel_vrw_mpsh=0.03,
)


def zupt_runs(fmu: str | Path, seconds: float = 300.0) -> tuple[Trajectory, RunResult, RunResult]:
    """A vehicle at rest (a taxiing aircraft at a stop, a land vehicle at a light), tactical IMU,
    no GNSS: loosely coupled mode with the zupt input set, and without it (pure coasting)."""
    tr = at_rest(32.9, 13.2, 10.0, (0.5, -0.8, 60.0), seconds)
    out = ZUPT_IMU.apply(tr.dtheta, tr.dvel, tr.dt_imu, np.random.default_rng(IMU_SEED))
    params = {
        "mode": 2,
        "gravity_model": 0,
        "init_lat": 32.9,
        "init_lon": 13.2,
        "init_alt": 10.0,
        "init_roll": 0.5,
        "init_pitch": -0.8,
        "init_yaw": 60.0,
        "init_pos_sd": 1.0,
        "init_vel_sd": 0.05,
        "init_att_sd": 0.05,
        "init_yaw_sd": 0.5,
        **ZUPT_IMU.fmu_parameters(),
    }
    inputs = imu_only(out.dtheta, out.dvel, tr.dt_imu, fmu=fmu)
    with_zupt = dataclasses.replace(inputs, boolean={"zupt": np.ones(tr.n_steps, bool)})
    z = run_and_score(
        fmu,
        tr,
        "zupt_on",
        params,
        with_zupt,
        labels={"section": "lc", "case": "zupt", "mode": "LC"},
    )
    c = run_and_score(
        fmu,
        tr,
        "zupt_off",
        params,
        inputs,
        labels={"section": "lc", "case": "no_zupt", "mode": "LC"},
    )
    return tr, z, c


def _series(r: RunResult) -> dict[str, np.ndarray]:
    e = r.errors
    return {
        "horizontal (m)": e.horizontal,
        "v north (m/s)": e.vel_ned[:, 0],
        "v east (m/s)": e.vel_ned[:, 1],
        "roll (deg)": e.att[:, 0],
        "pitch (deg)": e.att[:, 1],
        "yaw (deg)": e.att[:, 2],
    }


def run_section(
    fmu: str | Path, tr: Trajectory, out: Path, progress: bool = False
) -> tuple[list[RunResult], list[tuple[str, str, list[str]]]]:
    """Every run of the section, and its page sections (figures written into `out`)."""
    runs = level_runs(fmu, tr, progress)
    by = {(r.labels["mode"], r.labels["level"]): r for r in runs}
    t = runs[0].errors.t
    ins, uc, lc = by[("INS", "high")], by[("UC", "high")], by[("LC", "high")]
    figures.error_histories(
        out / "lc_errors_high.png",
        t,
        {"INS": _series(ins), "LC": _series(lc)},
        "INS and loosely coupled INS/GPS errors, High errors of Table II (paper Figs. 18-20)",
    )
    figures.error_histories(
        out / "lc_vs_uc_high.png",
        t,
        {"UC (open loop)": _series(uc), "LC (closed loop)": _series(lc)},
        "Uncoupled and loosely coupled, High errors",
    )
    figures.bars(
        out / "lc_rmse_levels.png",
        list(LEVELS),
        {
            m: [by[(m, lv)].figures["rmse_horizontal"][0] for lv in LEVELS]
            for m in ("INS", "UC", "LC")
        },
        "RMSE horizontal (m)",
        "RMSE horizontal position, INS vs uncoupled vs loosely coupled (paper Fig. 21)",
        log=True,
    )
    outage = outage_run(fmu, tr)
    on, off, t_jump = jump_runs(fmu, tr)
    uc_big, lc_big = open_vs_closed(fmu, tr)
    rest, z_on, z_off = zupt_runs(fmu)
    figures.error_histories(
        out / "lc_outage.png",
        t,
        {"LC, 60 s outage": _series(outage), "LC": _series(lc)},
        f"GNSS outage {OUTAGE[0]:.0f}-{OUTAGE[1]:.0f} s: coasting and recovery",
    )
    figures.error_histories(
        out / "lc_jump.png",
        t,
        {"gate 5 sigma": _series(on), "gate off": _series(off)},
        f"A {JUMP_M:.0f} m jump on the fix at t = {t_jump:.0f} s",
    )
    figures.error_histories(
        out / "lc_open_closed.png",
        t,
        {"UC (open loop)": _series(uc_big), "LC (closed loop)": _series(lc_big)},
        "Large IMU errors: open loop against closed loop",
    )
    figures.error_histories(
        out / "zupt.png",
        rest.t,
        {"ZUPT": _series(z_on), "no aiding": _series(z_off)},
        "Vehicle at rest, tactical IMU: ZUPT bounds the velocity error",
    )
    all_runs = runs + [outage, on, off, uc_big, lc_big, z_on, z_off]
    keys = (
        "rmse_horizontal",
        "max_horizontal",
        "rmse_vn",
        "rmse_ve",
        "rmse_roll",
        "rmse_pitch",
        "rmse_yaw",
    )
    table = table_html(
        ["run", "mode", "level"] + list(keys),
        [
            [r.name, r.labels.get("mode", ""), r.labels.get("level", "")]
            + [r.figures[k][0] for k in keys]
            for r in all_runs
        ],
    )
    in_outage = (t >= OUTAGE[0]) & (t < OUTAGE[1])
    after = (t >= OUTAGE[1] + 30) & (t < OUTAGE[1] + 90)
    h_out = np.max(outage.errors.horizontal[in_outage])
    h_after = np.sqrt(np.mean(outage.errors.horizontal[after] ** 2))
    text = (
        "<p>The same corrupted increments (Table II errors + navigation-grade noise) and the "
        "same simulated GNSS raw measurements feed every mode; LC and UC fuse the FMU's own "
        "least-squares fix (the paper's step 1). The filter has the paper's 18 states.</p>"
        f"<p>Outage: max horizontal error in the outage {h_out:.1f} m, RMS 30-90 s after it "
        f"{h_after:.1f} m. Jump: gate on, {int(on.run['meas_rejected'][-1])} scalars rejected, "
        f"max horizontal error {np.max(on.errors.horizontal):.1f} m; gate off, "
        f"{np.max(off.errors.horizontal):.1f} m. ZUPT at rest: max velocity error "
        f"{np.max(np.abs(z_on.errors.vel_ned)):.4f} m/s (without: "
        f"{np.max(np.abs(z_off.errors.vel_ned)):.2f} m/s).</p>" + table
    )
    figs = [
        "lc_errors_high.png",
        "lc_vs_uc_high.png",
        "lc_rmse_levels.png",
        "lc_outage.png",
        "lc_jump.png",
        "lc_open_closed.png",
        "zupt.png",
    ]
    return all_runs, [("Loosely coupled and uncoupled integration (paper section V.A)", text, figs)]
