"""The sensor FMU (pythonfmu script): the harness's IMU error model and GNSS simulator.

Inputs are the aircraft FMU's outputs. doStep(t, h) outputs the measured IMU increments of
[t, t+h] (`imu_*`) and, when t is a GNSS epoch, that epoch's raw channels (`gnss_epoch`,
`svK_*`) and receiver PVT (`gps_*`) from the truth at t (the aircraft's output of the previous
step, or of initialization); between epochs they hold. So GpsIns, stepped after it over the
same [t, t+h], gets exactly the inputs of the harness's replay. The random draws depend on the
run length: `n_steps` and `step` must be the run's.
"""

from __future__ import annotations

import numpy as np

from harness.gnss.constants import N_CHANNELS
from harness.system.fmu_base import DeclaredSlave
from harness.system.gnss_stream import GnssStream
from harness.system.imu_stream import ImuStream
from harness.system.sensor_models import gnss_for, imu_for

_TRUTH = ("lat", "lon", "alt", "vn", "ve", "vd", "roll", "pitch", "yaw")
_TRUTH_UNITS = ("rad", "rad", "m", "m/s", "m/s", "m/s", "rad", "rad", "rad")
_INCREMENTS = ("dtheta_x", "dtheta_y", "dtheta_z", "dvel_x", "dvel_y", "dvel_z")
_IMU_OUT = tuple(f"imu_{n}" for n in _INCREMENTS)


def channel_outputs() -> list[tuple[str, object, str]]:
    """(name, start, unit) of the raw-measurement outputs, in the contract's order."""
    out: list[tuple[str, object, str]] = [("gnss_epoch", 0, "")]
    for k in range(1, N_CHANNELS + 1):
        out += [(f"sv{k}_valid", False, ""), (f"sv{k}_prn", 0, "")]
        out += [(f"sv{k}_pr", 0.0, "m"), (f"sv{k}_prr", 0.0, "m/s")]
        out += [(f"sv{k}_{a}", 0.0, "m") for a in "xyz"]
        out += [(f"sv{k}_v{a}", 0.0, "m/s") for a in "xyz"]
    return out


#: The receiver PVT outputs (loose coupling inputs of GpsIns).
PVT_OUTPUTS = (
    ("gps_fix", 0, ""),
    ("gps_lat", 0.0, "deg"),
    ("gps_lon", 0.0, "deg"),
    ("gps_alt", 0.0, "m"),
    ("gps_vn", 0.0, "m/s"),
    ("gps_ve", 0.0, "m/s"),
    ("gps_vd", 0.0, "m/s"),
)


class Sensors(DeclaredSlave):
    """IMU errors and GNSS measurements of the harness, seeded by parameters."""

    description = "IMU error model and GNSS simulator of the GpsIns harness"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.parameter("imu_seed", 11, "", "seed of the IMU error draws")
        self.parameter("gnss_seed", 22, "", "seed of the GNSS clock and error draws")
        self.parameter("imu_level", 2, "", "Table II level: 0 low, 1 medium, 2 high")
        self.parameter("imu_grade", 0, "", "0 Table II level; 1..4 navigation..consumer grade")
        self.parameter("coverage", 0, "", "0 full sky, 1 the paper's degraded coverage")
        self.parameter("gps_pvt", 1, "", "1: also solve the receiver PVT (gps_*)")
        self.parameter("n_steps", 63000, "", "communication steps of the run (the draws)")
        self.parameter("step", 0.01, "s", "communication step = IMU interval")
        for name, unit in zip(_TRUTH, _TRUTH_UNITS, strict=True):
            self.real_input(name, 0.0, unit, f"true {name} at t+h (from the aircraft)")
        for name in _INCREMENTS:
            unit = "rad" if name.startswith("dtheta") else "m/s"
            self.real_input(name, 0.0, unit, "ideal increment over [t, t+h]")
        for name in _IMU_OUT:
            unit = "rad" if "dtheta" in name else "m/s"
            self.output(name, 0.0, unit, "measured increment over [t, t+h]")
        for name, start, unit in channel_outputs() + list(PVT_OUTPUTS):
            self.output(name, start, unit, "GNSS, held between epochs")
        self._k = 0

    def _truth(self) -> tuple[float, ...]:
        return tuple(getattr(self, name) for name in _TRUTH)

    @staticmethod
    def _as_state(v: tuple[float, ...]) -> dict:
        """The truth in the form of `Trajectory.at(k)`."""
        return {
            "lat": v[0],
            "lon": v[1],
            "alt": v[2],
            "v_ned": np.array(v[3:6]),
            "euler": np.array(v[6:9]),
        }

    def exit_initialization_mode(self) -> None:
        """Draw the run's errors; keep the truth at time 0 (set during initialization)."""
        self._imu = ImuStream(
            imu_for(self.imu_level, self.imu_grade), self.n_steps, self.step, self.imu_seed
        )
        self._gnss = GnssStream(gnss_for(self.coverage), self.gnss_seed, self.n_steps, self.step)
        self._truth_at_t = self._truth()
        self._gyro_before = None
        self._k = 0

    def do_step(self, current_time: float, step_size: float) -> bool:
        """Measure interval k = [t, t+h] and, at an epoch, the GNSS at t."""
        k = self._k
        dtheta = [self.dtheta_x, self.dtheta_y, self.dtheta_z]
        dvel = [self.dvel_x, self.dvel_y, self.dvel_z]
        m_theta, m_vel = self._imu.apply(k, dtheta, dvel)
        self.imu_dtheta_x, self.imu_dtheta_y, self.imu_dtheta_z = m_theta
        self.imu_dvel_x, self.imu_dvel_y, self.imu_dvel_z = m_vel
        gyro = [d / self.step for d in dtheta]  # Trajectory.gyro = dtheta / dt
        before = gyro if self._gyro_before is None else self._gyro_before
        epoch = self._gnss.epoch_at(k)
        if epoch is not None and self._connected(self._truth_at_t):
            truth = self._as_state(self._truth_at_t)
            values = self._gnss.measure(
                epoch, truth, np.array(before), np.array(gyro), self.gps_pvt == 1
            )
            for name, value in values.items():
                setattr(self, name, value)
        self._gyro_before = gyro
        self._truth_at_t = self._truth()
        self._k = k + 1
        return True

    @staticmethod
    def _connected(truth: tuple[float, ...]) -> bool:
        """False for the all-zero start values: a master that did not pass the aircraft's
        initial outputs during initialization (FMPy's SSP runner) gets no epoch at time 0."""
        return any(v != 0.0 for v in truth[2:6])
