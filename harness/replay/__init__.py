"""`gpsins replay`: real sensor logs through the FMU, with simulated outages, scored against a
reference solution. `config` reads a data set's replay.toml, `sources` its logs, `timeline`
lays out the communication points, `run` drives the FMU (FMPy or gpsins-hil), `score` and
`report` give the figures."""
