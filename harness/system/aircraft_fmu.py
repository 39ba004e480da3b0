"""The aircraft FMU (pythonfmu script): JSBSim's c172x with its c172ap autopilot.

At a communication point t the autopilot takes the commands, JSBSim flies [t, t+h] in whole
steps of its own rate (6 per 10 ms step at 600 Hz; at least 4 are required), and the outputs
are the truth at t+h and the ideal IMU increments over [t, t+h], integrated by the trapezoid of
JSBSim's own specific force and inertial rate after each of its steps. Time 0 is the end of the
pre-roll, as in `harness.truth`.
"""

from __future__ import annotations

import dataclasses

from harness.system import aircraft as model
from harness.system.fmu_base import DeclaredSlave
from harness.truth import FlightSettings, Leg

#: Fewest JSBSim steps per communication step.
MIN_SUBSTEPS = 4

_TRUTH = (
    ("lat", "rad", "geodetic latitude (WGS84)"),
    ("lon", "rad", "longitude"),
    ("alt", "m", "ellipsoidal height"),
    ("vn", "m/s", "north velocity w.r.t. Earth"),
    ("ve", "m/s", "east velocity"),
    ("vd", "m/s", "down velocity"),
    ("roll", "rad", "roll, body FRD w.r.t. NED, Z-Y-X"),
    ("pitch", "rad", "pitch"),
    ("yaw", "rad", "yaw (true heading of the body x axis)"),
)
_IMU = tuple(
    (
        f"dtheta_{a}",
        "rad",
        f"ideal angle increment about body {a} over [t, t+h], w.r.t. inertial space",
    )
    for a in "xyz"
) + tuple(
    (f"dvel_{a}", "m/s", f"ideal specific-force increment along body {a} over [t, t+h]")
    for a in "xyz"
)


class Aircraft(DeclaredSlave):
    """JSBSim c172x + c172ap as an FMI 2.0 co-simulation slave."""

    description = "JSBSim c172x with the c172ap autopilot: truth and ideal IMU increments"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        d = FlightSettings()
        self.parameter("lat0", d.lat_deg, "deg", "initial latitude (start of the pre-roll)")
        self.parameter("lon0", d.lon_deg, "deg", "initial longitude")
        self.parameter("alt0", d.alt_ft, "ft", "initial height (held by the autopilot)")
        self.parameter("airspeed0", d.airspeed_kt, "kt", "initial true airspeed (trim)")
        self.parameter("heading0", d.route[0].heading_deg, "deg", "heading of the pre-roll")
        self.parameter("pre_roll", d.pre_roll_s, "s", "settling flight before time 0")
        self.parameter("jsbsim_rate", d.jsbsim_rate_hz, "", "JSBSim steps per second (Hz)")
        self.real_input("heading_cmd", d.route[0].heading_deg, "deg", "heading setpoint")
        self.real_input("altitude_cmd", d.alt_ft, "ft", "altitude setpoint")
        self.real_input("speed_cmd", 0.0, "kt", "true airspeed setpoint; 0 = trimmed throttle")
        for name, unit, text in _TRUTH:
            self.output(name, 0.0, unit, f"true {text} at t+h")
        for name, unit, text in _IMU:
            self.output(name, 0.0, unit, text)
        self._aircraft = None

    def settings(self) -> FlightSettings:
        """The truth settings these parameters stand for."""
        return dataclasses.replace(
            FlightSettings(),
            lat_deg=self.lat0,
            lon_deg=self.lon0,
            alt_ft=self.alt0,
            airspeed_kt=self.airspeed0,
            route=(Leg("straight", self.heading0, 1.0),),
            pre_roll_s=self.pre_roll,
            jsbsim_rate_hz=int(self.jsbsim_rate),
            imu_rate_hz=1,
        )

    def exit_initialization_mode(self) -> None:
        """Trim, fly the pre-roll and publish the truth at time 0."""
        self._aircraft = model.Aircraft(self.settings())
        self._publish()

    def _publish(self) -> None:
        (
            self.lat,
            self.lon,
            self.alt,
            self.vn,
            self.ve,
            self.vd,
            self.roll,
            self.pitch,
            self.yaw,
        ) = self._aircraft.truth_values()

    def do_step(self, current_time: float, step_size: float) -> bool:
        """Fly [t, t+h] on the commands set at t."""
        if round(step_size * self.jsbsim_rate) < MIN_SUBSTEPS:
            raise ValueError(f"step {step_size} s is under {MIN_SUBSTEPS} JSBSim steps")
        self._aircraft.command(self.heading_cmd, self.altitude_cmd, self.speed_cmd)
        dtheta, dvel = self._aircraft.step(step_size)
        self.dtheta_x, self.dtheta_y, self.dtheta_z = dtheta
        self.dvel_x, self.dvel_y, self.dvel_z = dvel
        self._publish()
        return True

    def terminate(self) -> None:
        """Release JSBSim."""
        if self._aircraft is not None:
            self._aircraft.close()
            self._aircraft = None
