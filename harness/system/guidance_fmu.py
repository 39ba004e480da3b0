"""The guidance FMU (pythonfmu script): waypoint guidance on the paper's route.

`source` chooses the position it steers by: 0 the truth (aircraft outputs, rad), 1 the GpsIns
navigation solution (`nav_lat`, `nav_lon`, deg). The route is the truth flight's (leg
durations and headings) laid out from the start point at `speed`. Outputs hold the commands
for the aircraft's next step and the cross-track error the guidance sees.
"""

from __future__ import annotations

import math

from harness.system.fmu_base import DeclaredSlave
from harness.system.guidance import WaypointGuidance
from harness.system.route_waypoints import LocalPlane, waypoints
from harness.truth import FlightSettings, paper_route
from harness.truth.jsbsim_flight import FT

_KT = 1852.0 / 3600.0


class Guidance(DeclaredSlave):
    """Heading, altitude and speed commands that follow the route's waypoints."""

    description = "Waypoint guidance on the paper's route, on the truth or the navigation"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        d = FlightSettings()
        self.parameter("source", 1, "", "position steered by: 0 truth, 1 navigation")
        self.parameter("start_lat", d.lat_deg, "deg", "route start latitude (time 0)")
        self.parameter("start_lon", d.lon_deg, "deg", "route start longitude")
        self.parameter("altitude", d.alt_ft, "ft", "altitude to hold")
        self.parameter("speed", d.airspeed_kt, "kt", "nominal ground speed of the route")
        self.parameter("straight_time", 180.0, "s", "duration of each straight leg")
        self.parameter("turn_time", 45.0, "s", "duration of each turn leg")
        self.parameter("lookahead", 400.0, "m", "distance to close a cross-track error")
        self.real_input("true_lat", 0.0, "rad", "true latitude")
        self.real_input("true_lon", 0.0, "rad", "true longitude")
        self.real_input("nav_lat", 0.0, "deg", "navigation latitude")
        self.real_input("nav_lon", 0.0, "deg", "navigation longitude")
        self.output("heading_cmd", float(paper_route()[0].heading_deg), "deg", "heading setpoint")
        self.output("altitude_cmd", d.alt_ft, "ft", "altitude setpoint")
        self.output("speed_cmd", 0.0, "kt", "airspeed setpoint (0: trimmed throttle)")
        self.output("xte", 0.0, "m", "cross-track error of the steered position")
        self.output("segment", 0, "", "active leg of the waypoint route (0-based)")

    def exit_initialization_mode(self) -> None:
        """Lay out the route from the start point."""
        if self.source not in (0, 1):
            raise ValueError(f"source {self.source} must be 0 (truth) or 1 (navigation)")
        speed = self.speed * _KT
        route = paper_route(self.straight_time, self.turn_time)
        self.plane = LocalPlane(self.start_lat, self.start_lon, self.altitude * FT)
        self.law = WaypointGuidance(waypoints(route, speed), speed, self.lookahead)
        self.altitude_cmd = float(self.altitude)

    def do_step(self, current_time: float, step_size: float) -> bool:
        """Steer by the position given at t."""
        if self.source == 0:
            lat, lon = self.true_lat, self.true_lon
        else:
            lat, lon = math.radians(self.nav_lat), math.radians(self.nav_lon)
        heading, xte = self.law.update(self.plane.to_plane_floats(lat, lon), step_size)
        self.heading_cmd, self.xte, self.segment = float(heading), xte, int(self.law.segment)
        return True
