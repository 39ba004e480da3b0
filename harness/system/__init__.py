"""A system co-simulation: JSBSim aircraft, sensors and guidance as FMUs around GpsIns, an SSP
package that wires them, and a master (`gpsins cosim`) that steps them in order."""
