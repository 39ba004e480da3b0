"""The Python side of the Rust HIL runner `gpsins-hil`: sensor logs from scenarios, the UDP
packet format, and helpers that run the binary (which itself contains no Python)."""

from harness.hil.binary import ReplayResult, hil_binary, replay
from harness.hil.log import write_sensor_log
from harness.hil.packets import NavPacket, decode_nav, nav_struct, sensor_packets, sensor_struct
from harness.hil.udp import Bridge, Peer

__all__ = [
    "Bridge",
    "NavPacket",
    "Peer",
    "ReplayResult",
    "decode_nav",
    "hil_binary",
    "nav_struct",
    "replay",
    "sensor_packets",
    "sensor_struct",
    "write_sensor_log",
]
