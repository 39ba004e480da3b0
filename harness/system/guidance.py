"""Waypoint guidance: the heading that brings the aircraft onto the active leg of the route.

Heading command = the leg's bearing - atan(cross-track / lookahead), so the aircraft converges
onto the line along a path about `lookahead` long (pure-pursuit form); the next leg becomes
active when the remaining distance along the leg is the turn's anticipation R tan(dpsi / 2),
R = V^2 / (g tan 30 deg) the radius of the c172ap's 30 deg banked turn. The last leg is held
beyond its end. The position it is given (truth, or a navigation solution) is all it knows.
"""

from __future__ import annotations

import math

import numpy as np

#: Bank angle of the c172ap heading hold in a turn (deg).
BANK_DEG = 30.0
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
        # plain floats: the law runs at every step
        self._start = [tuple(float(x) for x in p) for p in self.points[:-1]]
        self._unit = [tuple(float(x) for x in v) for v in d / self.length[:, None]]
        self.length = [float(x) for x in self.length]
        self.bearing = [float(x) for x in self.bearing]
        self.anticipation = [float(x) for x in self.anticipation]

    def update(self, position) -> tuple[float, float]:
        """Advance the active leg for `position` (north, east; m); return the heading command
        (deg, 0..360) and the cross-track error of `position` from the active leg (m)."""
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
        xte = u_n * (east - a_e) - u_e * (north - a_n)  # route_waypoints.cross_track
        heading = self.bearing[self.segment] - math.degrees(math.atan2(xte, self.lookahead))
        return heading % 360.0, xte
