"""GNSS simulation: nominal GPS constellation, receiver clock, error budget, raw measurements,
an independent least-squares solver and the receiver PVT stream."""

from harness.geodesy import (
    body_to_ned_matrix,
    ecef_to_geodetic,
    ecef_to_ned_matrix,
    elevation_azimuth,
    geodetic_to_ecef,
    rotate_z,
)
from harness.gnss.antenna import antenna_states
from harness.gnss.channels import CoverageWindow, assign_channels, satellite_limit
from harness.gnss.clock import ClockModel, clock_process_noise, simulate_clock
from harness.gnss.config import GnssConfig
from harness.gnss.constants import GM, N_CHANNELS, OMEGA_E, C
from harness.gnss.constellation import Constellation, nominal_constellation, visible
from harness.gnss.errors import GnssErrorModel, iono_obliquity, simulate_errors, tropo_mapping
from harness.gnss.least_squares import FixStatus, LsqFix, dops, solve_fix
from harness.gnss.light_time import LightTimeSolution, range_rate, solve_light_time
from harness.gnss.measurements import RawMeasurements, gnss_epoch_indices, simulate_raw
from harness.gnss.pvt import PvtStream, pvt_from_raw
from harness.gnss.simulate import GnssSimulation, simulate_gnss
from harness.gnss.truth_input import TruthArrays, TruthLike

__all__ = [
    "C",
    "GM",
    "N_CHANNELS",
    "OMEGA_E",
    "ClockModel",
    "Constellation",
    "CoverageWindow",
    "FixStatus",
    "GnssConfig",
    "GnssErrorModel",
    "GnssSimulation",
    "LightTimeSolution",
    "LsqFix",
    "PvtStream",
    "RawMeasurements",
    "TruthArrays",
    "TruthLike",
    "antenna_states",
    "assign_channels",
    "body_to_ned_matrix",
    "clock_process_noise",
    "dops",
    "ecef_to_geodetic",
    "ecef_to_ned_matrix",
    "elevation_azimuth",
    "geodetic_to_ecef",
    "gnss_epoch_indices",
    "iono_obliquity",
    "nominal_constellation",
    "pvt_from_raw",
    "range_rate",
    "rotate_z",
    "satellite_limit",
    "simulate_clock",
    "simulate_errors",
    "simulate_gnss",
    "solve_fix",
    "solve_light_time",
    "simulate_raw",
    "tropo_mapping",
    "visible",
]
