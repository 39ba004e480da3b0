"""One FMU instance driven through FMPy's ctypes bindings with prepared buffers.

Values go through reusable ctypes arrays (as `harness.cosim.driver` does), so a master step
costs the FMU's own calls, not Python object churn.
"""

from __future__ import annotations

import ctypes
import shutil
from pathlib import Path

import numpy as np
from fmpy import extract, fmi2, read_model_description
from fmpy.fmi2 import FMU2Slave

FMI_WARNING = 1
_CTYPES = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int}


class FmuCallError(RuntimeError):
    """An FMU returned fmi2Error or worse; the message names the FMU, the call and its log."""


class Group:
    """Variables of one FMI type with a reusable buffer (`view` is its numpy alias)."""

    def __init__(self, typ: str, vrs: list[int]) -> None:
        self.type, self.n = typ, len(vrs)
        self.vr = (ctypes.c_uint * self.n)(*vrs)
        self.buf = (_CTYPES[typ] * self.n)()
        self.view = np.ctypeslib.as_array(self.buf)


class FmuHandle:
    """An instantiated FMU: parameters, groups of variables, get/set/doStep, clean-up."""

    def __init__(self, path: str | Path, name: str) -> None:
        self.name, self.path = name, str(path)
        self.md = read_model_description(self.path)
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.unzipdir = extract(self.path)
        self.log: list[str] = []

        def logger(_env, _inst, status, _category, message):
            self.log.append(f"[{status}] {message.decode(errors='replace')}")

        self._callbacks = fmi2.fmi2CallbackFunctions()
        self._callbacks.logger = fmi2.fmi2CallbackLoggerTYPE(logger)
        self._callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmi2.calloc)
        self._callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmi2.free)
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate(callbacks=self._callbacks)
        self.dll, self.comp = self.slave.dll, self.slave.component
        self._set = {
            "Real": self.dll.fmi2SetReal,
            "Integer": self.dll.fmi2SetInteger,
            "Boolean": self.dll.fmi2SetBoolean,
        }
        self._get = {
            "Real": self.dll.fmi2GetReal,
            "Integer": self.dll.fmi2GetInteger,
            "Boolean": self.dll.fmi2GetBoolean,
        }

    def check(self, status: int, what: str) -> None:
        """Raise FmuCallError when `status` is worse than a warning."""
        if status > FMI_WARNING:
            log = "; ".join(self.log[-5:]) or "no message logged"
            raise FmuCallError(f"{self.name} ({self.path}): {what} returned {status}: {log}")

    def groups(self, names: list[str]) -> list[tuple[Group, list[int]]]:
        """One group per FMI type among `names`, with each group's positions in `names`."""
        out = []
        for typ in ("Real", "Integer", "Boolean"):
            pos = [i for i, n in enumerate(names) if self.var(n).type == typ]
            if pos:
                out.append((Group(typ, [self.var(names[i]).valueReference for i in pos]), pos))
        return out

    def var(self, name: str):
        """The model variable `name` (KeyError naming the FMU if it has none)."""
        try:
            return self.variables[name]
        except KeyError:
            raise KeyError(f"{self.name} ({self.path}) has no variable {name!r}") from None

    def set(self, g: Group) -> None:
        """Send the group's buffer."""
        self.check(self._set[g.type](self.comp, g.vr, g.n, g.buf), "set")

    def get(self, g: Group) -> None:
        """Fill the group's buffer."""
        self.check(self._get[g.type](self.comp, g.vr, g.n, g.buf), "get")

    def initialize(self, parameters: dict[str, float | int]) -> None:
        """setupExperiment, enter initialization mode and set the parameters."""
        self.check(self.dll.fmi2SetupExperiment(self.comp, 0, 0.0, 0.0, 0, 0.0), "setup")
        self.check(self.dll.fmi2EnterInitializationMode(self.comp), "enter initialization")
        names = list(parameters)
        for g, pos in self.groups(names):
            g.view[:] = [parameters[names[i]] for i in pos]
            self.set(g)

    def exit_initialization(self) -> None:
        """Leave initialization mode (the Python FMUs start their models here)."""
        self.check(self.dll.fmi2ExitInitializationMode(self.comp), "exit initialization")

    def do_step(self, t: float, h: float) -> None:
        """fmi2DoStep(t, h)."""
        self.check(self.dll.fmi2DoStep(self.comp, t, h, 1), f"doStep at t={t:.6f}")

    def close(self) -> None:
        """Terminate, free and delete the extracted files."""
        if self.comp is not None:
            self.dll.fmi2Terminate(self.comp)
            self.slave.freeInstance()
            self.comp = None
        shutil.rmtree(self.unzipdir, ignore_errors=True)
