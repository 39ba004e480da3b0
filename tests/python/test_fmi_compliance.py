"""FMI 2.0 compliance of the real .fmu through FMPy's low-level FMU2Slave API.

The same contract the Rust tests check over libloading, seen by an independent importer:
misuse answers fmi2Error (FMPy raises FMICallException) and fmi2Reset recovers, a refused
input is a logged fmi2Warning, log categories are honoured, a message containing '%' reaches
FMPy's printf-style logger proxy verbatim, and an FMU state serialized by FMPy continues
bit-identically in a fresh instance while a corrupted one is refused.
"""

from __future__ import annotations

import math
from ctypes import byref

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2CoSimulation,
    fmi2ModelExchange,
)
from fmpy.logging import addLoggerProxy

from harness.geodesy import GAMMA_E, OMEGA_IE, SOMIGLIANA_E2, SOMIGLIANA_K
from harness.interface import interface

DT = 0.01
LAT = 45.0


def at_rest() -> list[float]:
    lat = math.radians(LAT)
    w = OMEGA_IE
    s2 = math.sin(lat) ** 2
    g = GAMMA_E * (1 + SOMIGLIANA_K * s2) / math.sqrt(1 - SOMIGLIANA_E2 * s2)
    return [w * math.cos(lat) * DT, 0.0, -w * math.sin(lat) * DT, 0.0, 0.0, -g * DT]


@pytest.fixture(scope="module")
def unzipped(fmu_path, tmp_path_factory):
    d = tmp_path_factory.mktemp("fmu")
    extract(str(fmu_path), str(d))
    return d, read_model_description(str(fmu_path))


class Host:
    """One FMPy slave with a logger that records what FMPy's native proxy formatted."""

    def __init__(self, unzipped, name: str = "compliance", logging_on: bool = False):
        d, md = unzipped
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        variables = interface(d)
        self.imu = variables.names("imu_increments")
        self.state_names = variables.names("solution", "sigmas")
        self.messages: list[tuple[int, str, str]] = []

        def record(_env, _name, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(record)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(lambda n, s: None)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(lambda p: None)
        # FMPy's own C proxy expands the message as a printf format before Python sees it.
        addLoggerProxy(byref(cb))
        self._keep = (cb, record)
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=str(d),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(callbacks=cb, loggingOn=logging_on)

    def start(self, mode: int = 0, t0: float = 0.0) -> None:
        self.fmu.setupExperiment(startTime=t0)
        self.fmu.enterInitializationMode()
        self.fmu.setReal([self.vr["init_lat"]], [LAT])
        self.fmu.setInteger([self.vr["mode"]], [mode])
        self.fmu.exitInitializationMode()

    def step(self, t: float, imu: list[float] | None = None) -> None:
        self.fmu.setReal([self.vr[n] for n in self.imu], imu or at_rest())
        self.fmu.doStep(t, DT)

    def state(self) -> list[float]:
        return self.fmu.getReal([self.vr[n] for n in self.state_names])

    def errors(self, needle: str = "") -> list[str]:
        return [m for s, c, m in self.messages if s == 3 and c == "logStatusError" and needle in m]

    def close(self) -> None:
        self.fmu.freeInstance()


def expect_error(host: Host, call, *args, needle: str = "") -> None:
    """`call` must answer fmi2Error with a message, and fmi2Reset must recover."""
    before = len(host.messages)
    with pytest.raises(FMICallException) as e:
        call(*args)
    assert e.value.status == 3, e.value
    new = [m for s, c, m in host.messages[before:] if s == 3]
    assert new and all(needle in m for m in new[:1]), host.messages[before:]
    host.fmu.reset()


def test_every_parameter_declares_a_range_and_the_log_categories_are_declared(unzipped):
    _, md = unzipped
    params = [v for v in md.modelVariables if v.causality == "parameter"]
    assert len(params) >= 40
    for v in params:
        assert v.min is not None and v.max is not None, v.name
        assert float(v.min) <= float(v.start) <= float(v.max), v.name
    assert [c.name for c in md.logCategories] == [
        "logEvents",
        "logStatusWarning",
        "logStatusError",
        "logAll",
    ]
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert md.coSimulation.canHandleVariableCommunicationStepSize


def test_misuse_answers_fmi2_error_with_a_message_and_reset_recovers(unzipped):
    h = Host(unzipped)
    vr = h.vr
    expect_error(h, h.fmu.doStep, 0.0, DT, needle="fmi2DoStep")
    expect_error(h, h.fmu.getReal, [vr["nav_lat"]], needle="fmi2GetReal")
    expect_error(h, h.fmu.exitInitializationMode, needle="fmi2ExitInitializationMode")
    h.start()
    expect_error(h, h.fmu.setReal, [vr["nav_lat"]], [1.0], needle="output")
    h.start()
    expect_error(h, h.fmu.setReal, [vr["init_lat"]], [10.0], needle="fixed")
    h.start()
    expect_error(h, h.fmu.getReal, [999_999], needle="999999")
    h.start()
    expect_error(h, h.fmu.getInteger, [vr["nav_lat"]], needle="nav_lat")
    for step in (-DT, 0.0, math.nan, math.inf):
        h.start()
        expect_error(h, h.fmu.doStep, 0.0, step, needle="fmi2DoStep")
    h.start()
    expect_error(h, h.fmu.doStep, 5.0, DT, needle="communication point")
    h.start()
    expect_error(h, h.fmu.setupExperiment, None, 0.0, needle="fmi2SetupExperiment")
    h.start()
    expect_error(h, h.fmu.cancelStep, needle="fmi2CancelStep")
    # After all that the instance runs normally.
    h.start()
    for k in range(10):
        h.step(k * DT)
    assert all(math.isfinite(x) for x in h.state())
    h.fmu.terminate()
    h.close()


def test_out_of_range_parameter_is_refused_with_name_and_declared_range(unzipped):
    h = Host(unzipped)
    h.fmu.setupExperiment(startTime=0.0)
    h.fmu.enterInitializationMode()
    h.fmu.setReal([h.vr["init_lat"]], [95.0])
    with pytest.raises(FMICallException):
        h.fmu.exitInitializationMode()
    assert h.errors("init_lat") and "[-90, 90]" in h.errors("init_lat")[0], h.messages
    h.close()


def test_model_exchange_and_a_wrong_guid_are_refused(unzipped):
    # The binary has no model-exchange functions (FMPy's FMU2Model cannot even load it), so
    # ask the co-simulation binary for a model-exchange instance directly.
    h = Host(unzipped, "me")
    cb = h._keep[0]
    uri = (unzipped[0] / "resources").as_uri().encode()
    guid = h.md.guid.encode()
    assert h.fmu.fmi2Instantiate(b"me", fmi2ModelExchange, guid, uri, byref(cb), 0, 0) is None
    assert h.fmu.fmi2Instantiate(b"g", fmi2CoSimulation, b"{0}", uri, byref(cb), 0, 0) is None
    assert any("co-simulation" in m for m in h.errors()), h.messages
    assert any("GUID" in m for m in h.errors()), h.messages
    h.close()


def test_a_refused_input_is_a_logged_warning_and_changes_nothing(unzipped):
    clean, poisoned = Host(unzipped, "clean"), Host(unzipped, "poisoned")
    for h in (clean, poisoned):
        h.start()
    for k in range(200):
        clean.step(k * DT)
        imu = at_rest()
        if k == 100:
            imu[5] = math.nan
        poisoned.step(k * DT, imu)
        if k == 100:
            assert poisoned.fmu.getInteger([poisoned.vr["nav_status"]]) == [3]
            warnings = [m for s, c, m in poisoned.messages if s == 1 and c == "logStatusWarning"]
            assert warnings and "refused" in warnings[-1], poisoned.messages
    assert poisoned.state() == clean.state()
    assert poisoned.fmu.getInteger([poisoned.vr["imu_refused"]]) == [1]
    clean.close()
    poisoned.close()


def test_log_categories_switch_individually_and_unknown_is_an_error(unzipped):
    h = Host(unzipped)
    h.start()
    assert not [m for _, c, m in h.messages if c == "logEvents"], "events off by default"
    h.fmu.reset()
    h.fmu.setDebugLogging(True, ["logEvents"])
    h.start()
    assert any("initialized" in m for _, c, m in h.messages if c == "logEvents")
    h.fmu.setDebugLogging(False, ["logStatusError"])
    n = len(h.messages)
    with pytest.raises(FMICallException):
        h.fmu.doStep(7.0, DT)
    assert not [m for s, _, m in h.messages[n:] if s == 3], "errors switched off"
    h.fmu.reset()
    h.fmu.setDebugLogging(True, ["logStatusError"])
    with pytest.raises(FMICallException):
        h.fmu.setDebugLogging(True, ["noSuchCategory"])
    assert h.errors("noSuchCategory")
    h.close()


def test_percent_signs_reach_a_printf_style_logger_verbatim(unzipped):
    h = Host(unzipped, "pct", logging_on=True)
    with pytest.raises(FMICallException):
        h.fmu.setDebugLogging(True, ["100%s%d%n"])
    assert any('"100%s%d%n"' in m for m in h.errors()), h.messages
    h.close()


def test_fmu_state_serialized_by_fmpy_continues_bit_identically_elsewhere(unzipped):
    a = Host(unzipped, "a")
    a.start(mode=0)
    for k in range(150):
        a.step(k * DT, [x * (1 + 1e-3 * math.sin(k)) for x in at_rest()])
    state = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(state)
    a.fmu.freeFMUstate(state)
    expected = []
    for k in range(150, 250):
        a.step(k * DT)
        expected.append(a.state())

    b = Host(unzipped, "b")
    restored = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(restored)
    got = []
    for k in range(150, 250):
        b.step(k * DT)
        got.append(b.state())
    assert got == expected
    b.fmu.freeFMUstate(restored)

    c = Host(unzipped, "c")
    bad = bytearray(blob)
    bad[len(bad) // 2] ^= 0x01
    with pytest.raises(FMICallException):
        c.fmu.deSerializeFMUstate(bytes(bad))
    assert c.errors("corrupted"), c.messages
    with pytest.raises(FMICallException):
        Host(unzipped, "d").fmu.deSerializeFMUstate(blob[:40])
    for h in (a, b, c):
        h.close()
