"""JSBSim truth source: fly the route, record the truth and the ideal IMU, cache the result."""

from harness.geodesy import WGS84_A, WGS84_F, geodetic_to_ecef
from harness.truth.cache import cache_path, default_cache_dir, load_or_fly
from harness.truth.jsbsim_flight import fly
from harness.truth.route import Leg, heading_change_deg, paper_route, route_duration_s
from harness.truth.settings import FlightSettings
from harness.truth.trajectory import Trajectory

__all__ = [
    "WGS84_A",
    "WGS84_F",
    "FlightSettings",
    "Leg",
    "Trajectory",
    "cache_path",
    "default_cache_dir",
    "fly",
    "geodetic_to_ecef",
    "heading_change_deg",
    "load_or_fly",
    "paper_route",
    "route_duration_s",
]
