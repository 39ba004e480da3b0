"""The one description of the system: components, their parameters, and the connections.

Both the SSP package (`ssp.py`) and the harness's own master (`master.py`) are built from it,
so what another SSP tool runs is what `gpsins cosim` runs.

    guidance --heading/altitude/speed--> aircraft --truth, ideal IMU--> sensors
    sensors --imu_*, gnss_epoch, svK_*--> gpsins --nav_lat/lon--> guidance
    aircraft --true lat/lon--> guidance            (used when guidance.source = 0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from harness.gnss.constants import N_CHANNELS
from harness.sensors import LEVELS
from harness.study.aided import MODES, filter_params
from harness.system.sensor_models import COVERAGE_CODES, GRADE_CODES, gnss_for
from harness.truth import FlightSettings

#: The aircraft's truth outputs, which the sensors take under the same names.
TRUTH = ("lat", "lon", "alt", "vn", "ve", "vd", "roll", "pitch", "yaw")
INCREMENTS = ("dtheta_x", "dtheta_y", "dtheta_z", "dvel_x", "dvel_y", "dvel_z")


def channel_names() -> list[str]:
    """The raw-measurement variables of the contract, `gnss_epoch` first."""
    names = ["gnss_epoch"]
    for k in range(1, N_CHANNELS + 1):
        names += [f"sv{k}_valid", f"sv{k}_prn", f"sv{k}_pr", f"sv{k}_prr"]
        names += [f"sv{k}_{a}" for a in "xyz"] + [f"sv{k}_v{a}" for a in "xyz"]
    return names


@dataclass(frozen=True)
class Scenario:
    """One system run.

    Attributes:
        mode: GpsIns mode by the paper's name (INS, UC, LC, TC).
        source: guidance steers by 0 the truth, 1 the navigation solution.
        coverage: 0 full sky, 1 the paper's degraded-coverage schedule.
        level, grade: the IMU errors (Table II level, or a named grade; see sensor_models).
        duration_s: flown time after the pre-roll (s); the paper's route is 630 s.
        step: communication step = IMU interval (s).
        imu_seed, gnss_seed: the sensors' seeds (the study's by default).
        flight: the aircraft's start and rates (the truth flight's settings).
    """

    mode: str = "TC"
    source: int = 1
    coverage: int = 1
    level: str = "high"
    grade: str | None = "tactical"
    duration_s: float = 630.0
    step: float = 0.01
    imu_seed: int = 11
    gnss_seed: int = 22
    flight: FlightSettings = field(default_factory=FlightSettings)

    @property
    def n_steps(self) -> int:
        """Communication steps of the run."""
        return round(self.duration_s / self.step)


@dataclass(frozen=True)
class Component:
    """One FMU of the system: its name in the system, its FMU file name, its parameters."""

    name: str
    fmu: str
    parameters: dict[str, float | int]


@dataclass(frozen=True)
class Connection:
    """Output `source_var` of component `source` drives input `target_var` of `target`."""

    source: str
    source_var: str
    target: str
    target_var: str


@dataclass(frozen=True)
class SystemDescription:
    """Components in stepping order, and connections."""

    components: tuple[Component, ...]
    connections: tuple[Connection, ...]
    step: float
    stop_time: float


class _Start:
    """The initial truth in the shape `filter_params` reads (`at(0)`)."""

    def __init__(self, state: dict) -> None:
        self.state = state

    def at(self, _k: int) -> dict:
        return self.state


def aircraft_parameters(f: FlightSettings) -> dict[str, float | int]:
    """The aircraft FMU's parameters for a truth flight's settings."""
    return {
        "lat0": f.lat_deg,
        "lon0": f.lon_deg,
        "alt0": f.alt_ft,
        "airspeed0": f.airspeed_kt,
        "heading0": f.route[0].heading_deg,
        "pre_roll": f.pre_roll_s,
        "jsbsim_rate": f.jsbsim_rate_hz,
    }


def describe(s: Scenario, initial_truth: dict) -> SystemDescription:
    """The system for scenario `s`; `initial_truth` (lat, lon, alt, v_ned, euler at time 0, as
    `Trajectory.at(0)`) sets GpsIns's initial state (with the level's initial errors) and the
    route's start point."""
    if s.mode not in MODES:
        raise ValueError(f"mode {s.mode!r} is not one of {', '.join(MODES)}")
    f = s.flight
    aircraft = aircraft_parameters(f)
    sensors = {
        "imu_seed": s.imu_seed,
        "gnss_seed": s.gnss_seed,
        "imu_level": LEVELS.index(s.level),
        "imu_grade": GRADE_CODES.index(s.grade),
        "coverage": s.coverage,
        "gps_pvt": 0,  # GpsIns fuses its own fix from the raw channels, as in the study
        "n_steps": s.n_steps,
        "step": s.step,
    }
    gnss = gnss_for(s.coverage)
    gpsins = {"mode": MODES[s.mode], **filter_params(_Start(initial_truth), s.level, gnss, s.grade)}
    guidance = {
        "source": s.source,
        "start_lat": math.degrees(initial_truth["lat"]),
        "start_lon": math.degrees(initial_truth["lon"]),
        "altitude": f.alt_ft,
        "speed": f.airspeed_kt,
        "straight_time": f.route[0].duration_s if len(f.route) > 1 else 180.0,
        "turn_time": f.route[1].duration_s if len(f.route) > 1 else 45.0,
    }
    components = (
        Component("aircraft", "Aircraft.fmu", aircraft),
        Component("sensors", "Sensors.fmu", sensors),
        Component("gpsins", "gpsins.fmu", gpsins),
        Component("guidance", "Guidance.fmu", guidance),
    )
    links = [Connection("aircraft", n, "sensors", n) for n in TRUTH + INCREMENTS]
    links += [Connection("sensors", f"imu_{n}", "gpsins", f"imu_{n}") for n in INCREMENTS]
    links += [Connection("sensors", n, "gpsins", n) for n in channel_names()]
    links += [Connection("gpsins", f"nav_{n}", "guidance", f"nav_{n}") for n in ("lat", "lon")]
    links += [Connection("aircraft", n, "guidance", f"true_{n}") for n in ("lat", "lon")]
    links += [
        Connection("guidance", f"{n}_cmd", "aircraft", f"{n}_cmd")
        for n in ("heading", "altitude", "speed")
    ]
    return SystemDescription(components, tuple(links), s.step, s.n_steps * s.step)


__all__ = ["COVERAGE_CODES", "Scenario", "SystemDescription", "describe"]
