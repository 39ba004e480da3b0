"""Drive the FMU with FMPy's FMU2Slave: at most one set call per type per step, one get call
per type.

The per-step calls go straight to FMPy's ctypes bindings with value and reference arrays
prepared once, so the harness adds as little as possible to the FMU's own cost. FMI inputs keep
their value until set again, so a step sets only what changed: the inputs that change at (almost)
every step (the IMU) always, and the held ones (GNSS channels, counters, flags) together, at the
steps where one of them changes. The FMU sees exactly the values of setting everything.
"""

from __future__ import annotations

import ctypes
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, fmi2, read_model_description
from fmpy.fmi2 import FMU2Slave

from harness.cosim.inputs import StepInputs
from harness.interface import interface
from harness.progress import Progress

#: FMI status codes.
FMI_OK, FMI_WARNING, FMI_ERROR = 0, 1, 3


class FmuError(RuntimeError):
    """The FMU refused a call; the message carries what it logged."""


@dataclass
class CosimRun:
    """Result of one co-simulation.

    Attributes:
        t: (N+1,) output times (s).
        outputs: name -> (N+1,) values; row 0 is read after initialization.
        warnings: number of steps that returned fmi2Warning.
        log: messages the FMU logged (status, category, text).
    """

    t: np.ndarray
    outputs: dict[str, np.ndarray]
    warnings: int = 0
    log: list[tuple[int, str, str]] = field(default_factory=list)

    def __getitem__(self, name: str) -> np.ndarray:
        """Output series by name."""
        return self.outputs[name]


class _Group:
    """Value references and a reusable ctypes buffer for variables of one FMI type."""

    def __init__(self, vrs: list[int], ctype: type) -> None:
        self.n = len(vrs)
        self.vr = (ctypes.c_uint * self.n)(*vrs)
        self.buf = (ctype * self.n)()
        self.view = np.ctypeslib.as_array(self.buf) if self.n else np.zeros(0)


class _Feed:
    """The inputs of one FMI type over the run, and which of them each step must set.

    Columns that change at more than half of the steps are "fast" and set at every step; the
    others are held and set, with the fast ones in the same call, only at the steps where one
    of them changes (and at the first). A NaN compares unequal to itself, so it is always sent.
    """

    def __init__(self, names: list[str], columns: list[np.ndarray], group, ctype: type) -> None:
        data = np.column_stack(columns)
        n = len(data)
        differs = np.ones((n, data.shape[1]), dtype=bool)
        if n > 1:
            differs[1:] = data[1:] != data[:-1]
        fast = differs[1:].mean(axis=0) > 0.5 if n > 1 else np.ones(data.shape[1], dtype=bool)
        self.everything = group(names, ctype)
        self.fast = group([m for m, f in zip(names, fast, strict=True) if f], ctype)
        self.data = data
        self.data_fast = data[:, fast]
        self.set_all = differs[:, ~fast].any(axis=1)
        self.set_all[0] = True

    def group_at(self, k: int) -> _Group | None:
        """The group to set at step k with its buffer filled, or None when nothing changed."""
        if self.set_all[k]:
            self.everything.view[:] = self.data[k]
            return self.everything
        if self.fast.n:
            self.fast.view[:] = self.data_fast[k]
            return self.fast
        return None


def _variables(md: object) -> dict[str, object]:
    return {v.name: v for v in md.modelVariables}


def _extracted(fmu_path: str | Path) -> tuple[object, str, bool]:
    md = read_model_description(str(fmu_path))
    return md, extract(str(fmu_path), unzipdir=tempfile.mkdtemp(prefix="gpsins-fmu-")), True


def run_fmu(
    fmu_path: str | Path,
    params: dict[str, float | int | bool],
    inputs: StepInputs,
    outputs: tuple[str, ...] | None = None,
    start_time: float = 0.0,
    progress: bool = False,
    label: str = "co-simulation",
    logging: bool = False,
) -> CosimRun:
    """Run the FMU over every step of `inputs` with `params`; return the output histories
    (`outputs`, default every output the FMU declares). With `logging` every category is
    logged (the events: alignment, learned vehicle frame, ...), else warnings and errors."""
    inputs.check()
    if outputs is None:
        outputs = interface(fmu_path).outputs()
    md, unzipdir, owned = _extracted(fmu_path)
    variables = _variables(md)
    for name in list(params) + list(outputs):
        if name not in variables:
            raise KeyError(f"{fmu_path}: no variable named {name!r}")
    log: list[tuple[int, str, str]] = []
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="gpsins",
    )
    try:
        return _simulate(
            slave, md, variables, params, inputs, outputs, start_time, log, progress, label, logging
        )
    finally:
        if getattr(slave, "component", None):
            slave.freeInstance()  # only after a failure: a completed run has freed it
        if owned:
            shutil.rmtree(unzipdir, ignore_errors=True)


def _check(status: int, what: str, log: list[tuple[int, str, str]]) -> None:
    if status > FMI_WARNING:
        detail = "; ".join(m for s, _, m in log if s >= FMI_ERROR) or "no message logged"
        raise FmuError(f"{what} returned status {status}: {detail}")


def _simulate(
    slave, md, variables, params, inputs, outputs, start_time, log, progress, label, logging
) -> CosimRun:
    def logger(_env: object, _name: bytes, status: int, category: bytes, message: bytes) -> None:
        log.append((status, category.decode(errors="replace"), message.decode(errors="replace")))

    callbacks = fmi2.fmi2CallbackFunctions()
    callbacks.logger = fmi2.fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmi2.calloc)
    callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmi2.free)
    slave.instantiate(loggingOn=logging, callbacks=callbacks)
    dll, comp = slave.dll, slave.component
    _check(dll.fmi2SetupExperiment(comp, 0, 0.0, start_time, 0, 0.0), "fmi2SetupExperiment", log)
    _check(dll.fmi2EnterInitializationMode(comp), "fmi2EnterInitializationMode", log)
    for name, value in params.items():
        v = variables[name]
        vr = (ctypes.c_uint * 1)(v.valueReference)
        if v.type == "Real":
            status = dll.fmi2SetReal(comp, vr, 1, (ctypes.c_double * 1)(float(value)))
        elif v.type == "Integer":
            status = dll.fmi2SetInteger(comp, vr, 1, (ctypes.c_int * 1)(int(value)))
        else:
            status = dll.fmi2SetBoolean(comp, vr, 1, (ctypes.c_int * 1)(int(bool(value))))
        _check(status, f"setting {name}={value}", log)
    _check(dll.fmi2ExitInitializationMode(comp), "fmi2ExitInitializationMode", log)

    def group(names: list[str], ctype: type) -> _Group:
        return _Group([variables[n].valueReference for n in names], ctype)

    in_names = {
        "Real": list(inputs.real),
        "Integer": list(inputs.integer),
        "Boolean": list(inputs.boolean),
    }
    out_names = {
        t: [n for n in outputs if variables[n].type == t] for t in ("Real", "Integer", "Boolean")
    }
    ctypes_of = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int}
    data_of = {"Real": inputs.real, "Integer": inputs.integer, "Boolean": inputs.boolean}
    feeds = {
        t: _Feed(in_names[t], [data_of[t][n] for n in in_names[t]], group, ctypes_of[t])
        for t in in_names
        if in_names[t]
    }
    outs = {t: group(out_names[t], ctypes_of[t]) for t in ("Real", "Integer", "Boolean")}
    setters = {
        "Real": dll.fmi2SetReal,
        "Integer": dll.fmi2SetInteger,
        "Boolean": dll.fmi2SetBoolean,
    }
    getters = {
        "Real": dll.fmi2GetReal,
        "Integer": dll.fmi2GetInteger,
        "Boolean": dll.fmi2GetBoolean,
    }
    n = inputs.n_steps
    hist = {t: np.zeros((n + 1, outs[t].n)) for t in outs}
    active_in = [(setters[t], feed) for t, feed in feeds.items()]
    active_out = [t for t in outs if outs[t].n]

    def read(k: int) -> None:
        for t in active_out:
            g = outs[t]
            _check(getters[t](comp, g.vr, g.n, g.buf), "get", log)
            hist[t][k] = g.view

    read(0)
    warnings = 0
    bar = Progress(n, label, enabled=progress)
    t = start_time
    times = inputs.times
    h = inputs.dt
    do_step = dll.fmi2DoStep
    for k in range(n):
        for setter, feed in active_in:
            g = feed.group_at(k)
            if g is not None:
                _check(setter(comp, g.vr, g.n, g.buf), "set", log)
        if times is not None:  # variable steps: each from its own point
            t, h = float(times[k]), float(times[k + 1] - times[k])
        status = do_step(comp, t, h, 1)
        if status == FMI_WARNING:
            warnings += 1
        _check(status, f"doStep at t={t}", log)
        t = start_time + (k + 1) * inputs.dt
        read(k + 1)
        bar.update(k + 1)
    bar.close()
    _check(dll.fmi2Terminate(comp), "fmi2Terminate", log)
    slave.freeInstance()
    slave.component = None
    result = {}
    for typ in outs:
        for i, name in enumerate(out_names[typ]):
            result[name] = hist[typ][:, i]
    return CosimRun(t=inputs.points(start_time), outputs=result, warnings=warnings, log=log)
