"""Physical constants of the GNSS simulation (IS-GPS-200 and WGS84 values)."""

#: Speed of light in vacuum (m/s), IS-GPS-200.
C = 299792458.0
#: Earth's gravitational constant GM (m^3/s^2), WGS84 value used by IS-GPS-200.
GM = 3.986005e14
#: WGS84 Earth rotation rate (rad/s), IS-GPS-200.
OMEGA_E = 7.2921151467e-5
#: Number of receiver channels.
N_CHANNELS = 12
