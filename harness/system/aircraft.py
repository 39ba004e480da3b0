"""The JSBSim aircraft stepped one communication interval at a time, as an FMU needs it.

It is `harness.truth.jsbsim_flight` cut into steps: the same start (trim, integrators,
autopilot), the same pre-roll, the same property samples after every JSBSim step and the same
trapezoid of the specific force and inertial rate over each interval, so commanding the leg
headings at the leg times reproduces `fly()` bit for bit (tests/python/test_system_cosim.py).
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass

import numpy as np

from harness.truth import FlightSettings
from harness.truth.jsbsim_flight import (
    FT,
    _check_local_frame,
    _n_jsbsim_steps,
    _Recorder,
    _run_steps,
    _start,
)

#: Gains of the airspeed hold: throttle per kt of error, and per kt s of its integral. From
#: 100 to 90 kt it holds the mean within 1 kt, with a +-2.5 kt phugoid that the altitude hold
#: (elevator) and the throttle share (tests/python/test_system_cosim.py).
SPEED_KP, SPEED_KI = 0.1, 0.002

#: Knot in m/s (exact).
KT = 1852.0 / 3600.0


@dataclass
class AircraftState:
    """The truth at one instant (the `Trajectory` conventions: rad, m, m/s, body FRD to NED)."""

    t: float
    lat: float
    lon: float
    alt: float
    v_ned: np.ndarray
    euler: np.ndarray


def _trapezoid(samples: list[tuple[float, ...]], dt: float) -> tuple[list[float], list[float]]:
    """The increments of `jsbsim_flight._build` over one interval, in plain floats: the same
    operations in the same order (force = F / m * ft, then 0.5 dt (a + b) summed step by step,
    as numpy sums a short non-contiguous axis), so the result is the same bit for bit."""
    half = 0.5 * dt
    dvel, dtheta = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    prev = samples[0]
    f_prev = [prev[i] / prev[3] * FT for i in range(3)]
    for j, cur in enumerate(samples[1:]):
        f_cur = [cur[i] / cur[3] * FT for i in range(3)]
        for i in range(3):
            a = half * (f_prev[i] + f_cur[i])
            b = half * (prev[4 + i] + cur[4 + i])
            dvel[i] = a if j == 0 else dvel[i] + a
            dtheta[i] = b if j == 0 else dtheta[i] + b
        prev, f_prev = cur, f_cur
    return dtheta, dvel


class Aircraft:
    """JSBSim's aircraft with its autopilot, advanced by `step(h)` in whole JSBSim steps.

    Args:
        settings: the flight's start (position, altitude, speed, first heading, rates); its
            route gives only the first leg's heading.
    """

    def __init__(self, settings: FlightSettings) -> None:
        self.settings = settings
        self._dir = tempfile.TemporaryDirectory(prefix="gpsins-aircraft-")
        self.fdm = _start(settings, self._dir.name)
        self._recorder = _Recorder(self.fdm)
        manager = self.fdm.get_property_manager()
        self._heading = manager.get_node("ap/heading_setpoint")
        self._altitude = manager.get_node("ap/altitude_setpoint")
        self._throttle = manager.get_node("fcs/throttle-cmd-norm")
        self._vtrue = manager.get_node("velocities/vtrue-fps")
        self.trim_throttle = self._throttle.get_double_value()
        self._speed_integral = 0.0
        _run_steps(self.fdm, _n_jsbsim_steps(settings, settings.pre_roll_s), None)
        _check_local_frame(self.fdm)
        self.t_start = float(self.fdm["simulation/sim-time-sec"])
        self._recorder.sample_imu()
        self._recorder.sample_state()

    @property
    def dt_jsbsim(self) -> float:
        """JSBSim's integration step (s)."""
        return 1.0 / self.settings.jsbsim_rate_hz

    def state(self) -> AircraftState:
        """The truth now (time from the end of the pre-roll)."""
        s = self._recorder.states[-1]
        return AircraftState(
            t=s[0] - self.t_start,
            lat=s[1],
            lon=s[2],
            alt=s[3] * FT,
            v_ned=np.array(s[4:7]) * FT,
            euler=np.array(s[7:10]),
        )

    def truth_values(self) -> tuple[float, ...]:
        """lat, lon (rad), alt (m), vn, ve, vd (m/s), roll, pitch, yaw (rad) now, as floats
        converted exactly as `state()` and `jsbsim_flight._build` convert them."""
        s = self._recorder.states[-1]
        return (s[1], s[2], s[3] * FT, s[4] * FT, s[5] * FT, s[6] * FT, s[7], s[8], s[9])

    def command(self, heading_deg: float, altitude_ft: float, speed_kt: float = 0.0) -> None:
        """Set the autopilot's heading and altitude setpoints; `speed_kt` > 0 holds that true
        airspeed with the throttle (a PI law), 0 keeps the trimmed throttle as `fly()` does."""
        self._heading.set_double_value(heading_deg)
        self._altitude.set_double_value(altitude_ft)
        self._speed_kt = speed_kt

    def step(self, h: float) -> tuple[list[float], list[float]]:
        """Fly `h` seconds (a whole number of JSBSim steps, >= 1) and return the ideal IMU
        increments over them: angle (rad, w.r.t. inertial space) and velocity (m/s), body axes
        x, y, z (plain floats: this runs at every communication step)."""
        n = round(h * self.settings.jsbsim_rate_hz)
        if n < 1 or abs(n * self.dt_jsbsim - h) > 1e-9:
            raise ValueError(f"step {h} s is not a whole number of JSBSim steps")
        if getattr(self, "_speed_kt", 0.0) > 0.0:
            self._hold_speed(h)
        rec = self._recorder
        rec.imu_samples = rec.imu_samples[-1:]
        rec.states = rec.states[-1:]
        _run_steps(self.fdm, n, rec.sample_imu)
        rec.sample_state()
        return _trapezoid(rec.imu_samples, self.dt_jsbsim)

    def _hold_speed(self, h: float) -> None:
        """One PI update of the throttle towards the commanded true airspeed."""
        error = self._speed_kt - self._vtrue.get_double_value() * FT / KT
        self._speed_integral = float(np.clip(self._speed_integral + error * h, -200.0, 200.0))
        throttle = self.trim_throttle + SPEED_KP * error + SPEED_KI * self._speed_integral
        self._throttle.set_double_value(float(np.clip(throttle, 0.0, 1.0)))

    def close(self) -> None:
        """Release JSBSim and its output folder."""
        self.fdm = None
        self._dir.cleanup()
