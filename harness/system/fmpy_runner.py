"""The SSP package run by FMPy's own SSP runner (`fmpy.ssp.simulation.simulate_ssp`).

FMPy's runner reads and validates the SSD but does not apply its ParameterBindings (it takes a
`parameter_set` argument instead), so the bindings are read back from the SSD and passed as
one set named `component.parameter`. It steps every FMU on the previous step's outputs (Jacobi)
and gets and sets every connector one value at a time, so data take one step per FMU on the
path (aircraft -> sensors -> GpsIns: GpsIns sees each IMU interval two steps late) and the
first steps see zeros; `gpsins cosim`'s master has neither (see `master.py`).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd


def bound_parameters(ssp: str | Path) -> ParameterSet:
    """Every component's ParameterBinding values, as one set named `component.parameter`."""
    ssd = read_ssd(str(ssp))  # validates against the SSP 1.0 schema
    out = ParameterSet(name="bindings")
    for comp in ssd.system.elements:
        for binding in comp.parameterBindings:
            for values in binding.parameterValues:
                for p in values.parameters:
                    if p.type == "Boolean":
                        raise ValueError(f"{ssp}: FMPy sets Boolean parameter {p.name} wrongly")
                    name = f"{comp.name}.{p.name}"
                    out.parameters.append(Parameter(name=name, type=p.type, value=p.value))
    return out


def run_with_fmpy(ssp: str | Path, n_steps: int, step: float) -> tuple[np.ndarray, float]:
    """Run `n_steps` steps of the package with FMPy; return its result table and wall time."""
    wall = time.perf_counter()
    # stop half a step early: FMPy's `while time < stop_time` accumulates the step in floats
    result = simulate_ssp(
        str(ssp),
        stop_time=(n_steps - 0.5) * step,
        step_size=step,
        parameter_set=bound_parameters(ssp),
    )
    return result, time.perf_counter() - wall
