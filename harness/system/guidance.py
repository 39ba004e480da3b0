"""Waypoint guidance: the heading that brings the aircraft onto the active leg of the route.

Heading command = the leg's bearing - atan((cross-track + its integral / T_i) / lookahead), so
the aircraft converges onto the line along a path about `lookahead` long (pure-pursuit form);
the integral (T_i = 60 s, limited to 50 m, restarted on each leg, run only within 10 m of the
line) removes the offset that a
steady heading error of the autopilot leaves (lookahead x tan(error): 1.2 m measured at 400 m
without it). The next leg becomes
active when the remaining distance along the leg is the turn's anticipation R tan(dpsi / 2),
R = V^2 / (g tan 30 deg) the radius of the c172ap's 30 deg banked turn. The last leg is held
beyond its end. The position it is given (truth, or a navigation solution) is all it knows.
"""

from __future__ import annotations

import math

import numpy as np

#: Bank angle of the c172ap heading hold in a turn (deg).
BANK_DEG = 30.0
#: Integral time of the cross-track integral (s), and the largest offset it may add (m).
INTEGRAL_TIME_S, INTEGRAL_LIMIT_M = 60.0, 50.0
#: The integral runs only within this cross-track error (m), so a turn does not wind it up.
INTEGRAL_BAND_M = 10.0
#: Standard gravity (m/s^2).
G = 9.80665


class WaypointGuidance:
    """The active leg and the heading command along a waypoint polyline.

    Args:
        points: (n, 2) waypoints, north/east (m).
        speed_mps: ground speed used for the turn radius.
        lookahead_m: distance over which a cross-track error is closed.
    """

    def __init__(self, points: np.ndarray, speed_mps: float, lookahead_m: float = 400.0) -> None:
        if len(points) < 2:
            raise ValueError("a route needs at least two waypoints")
        self.points = np.asarray(points, float)
        d = np.diff(self.points, axis=0)
        self.length = np.linalg.norm(d, axis=1)
        if np.any(self.length <= 0.0):
            raise ValueError("two consecutive waypoints coincide")
        self.bearing = np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 360.0
        radius = speed_mps**2 / (G * math.tan(math.radians(BANK_DEG)))
        turn = np.radians(np.abs((np.diff(self.bearing) + 180.0) % 360.0 - 180.0))
        self.anticipation = np.append(radius * np.tan(turn / 2.0), 0.0)
        self.lookahead = lookahead_m
        self.segment = 0
        self.integral = 0.0
        # plain floats: the law runs at every step
        self._start = [tuple(float(x) for x in p) for p in self.points[:-1]]
        self._unit = [tuple(float(x) for x in v) for v in d / self.length[:, None]]
        self.length = [float(x) for x in self.length]
        self.bearing = [float(x) for x in self.bearing]
        self.anticipation = [float(x) for x in self.anticipation]

    def update(self, position, dt: float = 0.0) -> tuple[float, float]:
        """Advance the active leg for `position` (north, east; m) and the integral over `dt`
        (s); return the heading command (deg, 0..360) and the cross-track error of `position`
        from the active leg (m)."""
        north, east = float(position[0]), float(position[1])
        last = len(self.length) - 1
        while True:
            a_n, a_e = self._start[self.segment]
            u_n, u_e = self._unit[self.segment]
            along = (north - a_n) * u_n + (east - a_e) * u_e
            to_go = self.length[self.segment] - along
            if self.segment == last or to_go > self.anticipation[self.segment]:
                break
            self.segment += 1
            self.integral = 0.0
        xte = u_n * (east - a_e) - u_e * (north - a_n)  # route_waypoints.cross_track
        if abs(xte) < INTEGRAL_BAND_M:  # not while a turn's transient is being closed
            limit = INTEGRAL_LIMIT_M * INTEGRAL_TIME_S
            self.integral = min(max(self.integral + xte * dt, -limit), limit)
        steer = xte + self.integral / INTEGRAL_TIME_S
        heading = self.bearing[self.segment] - math.degrees(math.atan2(steer, self.lookahead))
        return heading % 360.0, xte
