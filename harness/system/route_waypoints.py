"""The paper's route as waypoints in a local plane, and positions in that plane.

The truth flight (`harness.truth.route`) holds a heading for a time; a guidance needs a path.
Each straight leg is flown at the nominal ground speed for its duration; each turn leg's time
is split half along the heading before it, half along the one after, so a corner waypoint lies
where the two straight lines meet and the path's length is the route's duration times the
speed. The plane is the tangent plane at the route's start (north, east in metres, from the
WGS84 radii of curvature there): over the route's ~30 km it maps truth and navigation alike,
so a cross-track error measured in it is the same for both to millimetres.
"""

from __future__ import annotations

import math

import numpy as np

from harness.scoring.errors import radii
from harness.truth.route import Leg


def waypoints(route: tuple[Leg, ...], speed_mps: float) -> np.ndarray:
    """(n, 2) corner points (north, east) in metres from the start, the start first."""
    points = [np.zeros(2)]
    carry = np.zeros(2)  # the half turn not yet laid down

    def along(heading_deg: float, distance: float) -> np.ndarray:
        h = math.radians(heading_deg)
        return distance * np.array([math.cos(h), math.sin(h)])

    heading = route[0].heading_deg
    for leg in route:
        if leg.kind == "straight":
            heading = leg.heading_deg
            carry = carry + along(heading, speed_mps * leg.duration_s)
        else:
            carry = carry + along(heading, 0.5 * speed_mps * leg.duration_s)
            points.append(points[-1] + carry)
            heading = leg.heading_deg
            carry = along(heading, 0.5 * speed_mps * leg.duration_s)
    points.append(points[-1] + carry)
    return np.array(points)


class LocalPlane:
    """North/east metres from an origin (deg) by the radii of curvature at the origin."""

    def __init__(self, lat0_deg: float, lon0_deg: float, alt0_m: float = 0.0) -> None:
        self.lat0, self.lon0 = math.radians(lat0_deg), math.radians(lon0_deg)
        rm, rn = radii(self.lat0)
        self.k_north = float(rm) + alt0_m
        self.k_east = (float(rn) + alt0_m) * math.cos(self.lat0)

    def to_plane(self, lat_rad, lon_rad) -> np.ndarray:
        """(..., 2) north, east (m) of positions in radians."""
        n = (np.asarray(lat_rad) - self.lat0) * self.k_north
        e = (np.asarray(lon_rad) - self.lon0) * self.k_east
        return np.stack([n, e], axis=-1)

    def to_plane_floats(self, lat_rad: float, lon_rad: float) -> tuple[float, float]:
        """`to_plane` of one position, in plain floats (the same operations)."""
        return (lat_rad - self.lat0) * self.k_north, (lon_rad - self.lon0) * self.k_east


def cross_track(points: np.ndarray, segment, position: np.ndarray) -> np.ndarray:
    """Signed distance (m, positive right of the direction of travel) of `position` (..., 2)
    from the line through segment `segment` (...,) of the waypoint polyline."""
    seg = np.asarray(segment)
    a, b = points[seg], points[seg + 1]
    d = b - a
    unit = d / np.linalg.norm(d, axis=-1, keepdims=True)
    r = np.asarray(position) - a
    # right of travel in (north, east): cross(unit, r) with north x east pointing down
    return unit[..., 0] * r[..., 1] - unit[..., 1] * r[..., 0]
