"""IMU sensor errors, initialization errors, Table II cases and a synthetic stationary IMU."""

from harness.geodesy import (
    OMEGA_IE,
    WGS84_A,
    WGS84_F,
    earth_rate_ned,
    geodetic_to_ecef,
    radii_of_curvature,
)
from harness.sensors.gauss_markov import gauss_markov
from harness.sensors.grades import GRADES, NAVIGATION_NOISE, ideal
from harness.sensors.gravity import GRAVITY_MODELS, gravity_ned, j2_gravity_ecef, normal_gravity
from harness.sensors.imu_errors import ImuErrorModel, ImuOutput
from harness.sensors.init_errors import InitErrors, apply_init_errors
from harness.sensors.quantize import quantize_increments
from harness.sensors.rotation import body_to_ned, euler_rates_to_body_rate, wrap_deg
from harness.sensors.stationary import Disturbance, StationaryImu, stationary_imu
from harness.sensors.table2 import (
    ALL_ERRORS,
    ERRORS,
    LEVELS,
    PAPER_FIGURES,
    TABLE_II,
    ErrorCase,
    PaperFigure,
    all_cases,
    all_errors_case,
    single_error_cases,
)
from harness.sensors.triad import TriadErrors, TriadOutput, corrupt_triad
from harness.sensors.units import (
    ARCSEC,
    DEG_PER_H,
    DEG_PER_SQRT_H,
    G0,
    MICRO_G,
    MPS_PER_SQRT_H,
    MRAD,
    PPM,
)

__all__ = [
    "ALL_ERRORS",
    "ARCSEC",
    "DEG_PER_H",
    "DEG_PER_SQRT_H",
    "ERRORS",
    "G0",
    "GRADES",
    "NAVIGATION_NOISE",
    "GRAVITY_MODELS",
    "LEVELS",
    "MICRO_G",
    "MPS_PER_SQRT_H",
    "MRAD",
    "OMEGA_IE",
    "PAPER_FIGURES",
    "PPM",
    "TABLE_II",
    "WGS84_A",
    "WGS84_F",
    "Disturbance",
    "ErrorCase",
    "ImuErrorModel",
    "ImuOutput",
    "InitErrors",
    "PaperFigure",
    "StationaryImu",
    "TriadErrors",
    "TriadOutput",
    "all_cases",
    "all_errors_case",
    "apply_init_errors",
    "body_to_ned",
    "corrupt_triad",
    "earth_rate_ned",
    "euler_rates_to_body_rate",
    "gauss_markov",
    "geodetic_to_ecef",
    "gravity_ned",
    "ideal",
    "j2_gravity_ecef",
    "normal_gravity",
    "quantize_increments",
    "radii_of_curvature",
    "single_error_cases",
    "stationary_imu",
    "wrap_deg",
]
