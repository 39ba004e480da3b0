"""`gpsins cosim`'s master: the system's FMUs stepped in data-flow order (Gauss-Seidel).

Per communication step [t, t+h]: the aircraft flies on the guidance's commands, the sensors
corrupt its increments (and measure the GNSS at t), GpsIns integrates them, the guidance steers
by the new position. Each FMU thus gets at t exactly what the harness's replay gives it, with
no step of delay (FMPy's SSP runner steps every FMU on the previous step's outputs). GNSS
channels are passed on when their counter `gnss_epoch` changes (the contract's rule), every
other connection at every step.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness.progress import Progress
from harness.system.description import (
    INCREMENTS,
    TRUTH,
    Connection,
    Scenario,
    aircraft_parameters,
    describe,
)
from harness.system.fmu_handle import FmuHandle, Group

#: GpsIns outputs recorded at every step.
NAV_OUTPUTS = (
    "nav_lat",
    "nav_lon",
    "nav_alt",
    "nav_vn",
    "nav_ve",
    "nav_vd",
    "nav_roll",
    "nav_pitch",
    "nav_yaw",
    "nav_sd_n",
    "nav_sd_e",
    "nav_sd_d",
    "sats_used",
)
#: Guidance outputs recorded at every step.
GUIDANCE_OUTPUTS = ("heading_cmd", "xte", "segment")


@dataclass
class SystemRun:
    """The histories of one system run, at the N+1 communication points (row 0: time 0).

    Attributes:
        scenario: what was run.
        t: (N+1,) time (s).
        truth: aircraft outputs by name (truth at each point; increments of the interval
            ending there, row 0 zero).
        nav: GpsIns outputs by name.
        guidance: guidance outputs by name.
        imu: (N, 6) the measured increments the sensors gave GpsIns.
        wall_s, cpu_s: wall-clock and process CPU time of the stepping loop (s).
        total_wall_s, total_cpu_s: the same for the whole run: FMU loading, JSBSim's trim and
            pre-roll, initialization and the loop (s).
    """

    scenario: Scenario
    t: np.ndarray
    truth: dict[str, np.ndarray]
    nav: dict[str, np.ndarray]
    guidance: dict[str, np.ndarray]
    imu: np.ndarray
    wall_s: float = 0.0
    cpu_s: float = 0.0
    total_wall_s: float = 0.0
    total_cpu_s: float = 0.0
    log: list[str] = field(default_factory=list)


class _Link:
    """The connections into one component, one set call per FMI type; the source values are
    read once per step into each source's `_Outputs` and copied from there."""

    def __init__(self, sources: dict[str, _Outputs], dst: FmuHandle, pairs: list[Connection]):
        self.sources = {pairs[i].source for i in range(len(pairs))}
        self.dst = dst
        self.parts = []
        for g_dst, pos in dst.groups([c.target_var for c in pairs]):
            pieces = []
            for src in sorted({pairs[i].source for i in pos}):
                mine = [j for j, i in enumerate(pos) if pairs[i].source == src]
                names = [pairs[pos[j]].source_var for j in mine]
                g_src, index = sources[src].locate(names)
                if g_src.type != g_dst.type:
                    raise TypeError(f"{src} -> {dst.name}: {names} differ in FMI type")
                pieces.append((np.array(mine), g_src, index))
            self.parts.append((g_dst, pieces))

    def transfer(self) -> None:
        """Write the targets from the last values read."""
        for g_dst, pieces in self.parts:
            for mine, g_src, index in pieces:
                g_dst.view[mine] = g_src.view[index]
            self.dst.set(g_dst)


class _Outputs:
    """The outputs of one component that anything reads, fetched with one call per type."""

    def __init__(self, handle: FmuHandle, names: list[str]) -> None:
        self.handle, self.names = handle, list(dict.fromkeys(names))
        self.parts = handle.groups(self.names)

    def locate(self, names: list[str]):
        """(group, index array) of `names`, which must share one FMI type."""
        found = []
        for g, pos in self.parts:
            own = [self.names[i] for i in pos]
            if all(n in own for n in names):
                found.append((g, np.array([own.index(n) for n in names])))
        if not found:
            raise TypeError(f"{self.handle.name}: {names} are not outputs of one FMI type")
        return found[0]

    def read(self) -> None:
        """Fetch every value."""
        for g, _ in self.parts:
            self.handle.get(g)

    def locate_all(self, names: list[str]) -> list[tuple[Group, np.ndarray, np.ndarray]]:
        """For each group: (group, its indices of `names`, their positions in `names`)."""
        out = []
        for g, pos in self.parts:
            own = [self.names[i] for i in pos]
            mine = [j for j, n in enumerate(names) if n in own]
            if mine:
                out.append((g, np.array([own.index(names[j]) for j in mine]), np.array(mine)))
        return out

    @staticmethod
    def store(row: np.ndarray, columns) -> None:
        """Copy the last values read into `row` at the positions of `locate_all`."""
        for g, index, pos in columns:
            row[pos] = g.view[index]


def _open(fmus: dict[str, Path], names: list[tuple[str, str]]) -> dict[str, FmuHandle]:
    handles: dict[str, FmuHandle] = {}
    try:
        for name, fmu in names:
            handles[name] = FmuHandle(fmus[fmu], name)
    except Exception:
        for h in handles.values():
            h.close()
        raise
    return handles


def run_system(scenario: Scenario, fmus: dict[str, Path], progress: bool = False) -> SystemRun:
    """Run `scenario` with the FMU files `fmus` (by file name: Aircraft.fmu, Sensors.fmu,
    gpsins.fmu, Guidance.fmu)."""
    order = [
        ("aircraft", "Aircraft.fmu"),
        ("sensors", "Sensors.fmu"),
        ("gpsins", "gpsins.fmu"),
        ("guidance", "Guidance.fmu"),
    ]
    wall, cpu = time.perf_counter(), time.process_time()
    h = _open(fmus, order)
    try:
        run = _run(scenario, h, [n for n, _ in order], progress)
    finally:
        for handle in h.values():
            handle.close()
    run.total_wall_s, run.total_cpu_s = time.perf_counter() - wall, time.process_time() - cpu
    return run


def _initial_truth(values: dict[str, float]) -> dict:
    """The aircraft's outputs at time 0 in the form of `Trajectory.at(0)`."""
    return {
        "lat": values["lat"],
        "lon": values["lon"],
        "alt": values["alt"],
        "v_ned": np.array([values["vn"], values["ve"], values["vd"]]),
        "euler": np.array([values["roll"], values["pitch"], values["yaw"]]),
    }


def _is_gnss(c: Connection) -> bool:
    """A GNSS channel connection (passed on when the epoch counter changes)."""
    return c.target == "gpsins" and (c.target_var == "gnss_epoch" or c.target_var[:2] == "sv")


def _run(s: Scenario, h: dict[str, FmuHandle], order: list[str], progress: bool) -> SystemRun:
    air = h["aircraft"]
    air.initialize(aircraft_parameters(s.flight))
    air.exit_initialization()
    truth_names = list(TRUTH + INCREMENTS)
    air_out = _Outputs(air, truth_names)
    air_out.read()
    ((truth_g, _),) = air_out.parts
    desc = describe(s, _initial_truth(dict(zip(truth_names, truth_g.view, strict=True))))
    params = {c.name: c.parameters for c in desc.components}
    normal = [c for c in desc.connections if not _is_gnss(c)]
    gnss = [c for c in desc.connections if _is_gnss(c)]
    recorded = {
        "aircraft": [],
        "sensors": [f"imu_{x}" for x in INCREMENTS] + ["gnss_epoch"],
        "gpsins": list(NAV_OUTPUTS),
        "guidance": list(GUIDANCE_OUTPUTS),
    }
    outs = {"aircraft": air_out}
    for name in order[1:]:
        read = recorded[name] + [c.source_var for c in normal if c.source == name]
        outs[name] = _Outputs(h[name], read)
    gnss_out = _Outputs(h["sensors"], [c.source_var for c in gnss])
    into: dict[str, list[_Link]] = {n: [] for n in order}
    for dst in order:
        cs = [c for c in normal if c.target == dst]
        if cs:
            into[dst].append(_Link(outs, h[dst], cs))
    gnss_link = _Link({"sensors": gnss_out}, h["gpsins"], gnss)
    for name in order[1:]:
        h[name].initialize(params[name])
        for link in into[name]:
            if link.sources == {"aircraft"}:
                link.transfer()  # the truth at time 0 (the sensors measure the GNSS there)
        h[name].exit_initialization()
    for name in order[1:]:
        outs[name].read()

    n, dt = s.n_steps, s.step
    epoch_g, epoch_i = outs["sensors"].locate(["gnss_epoch"])
    columns = {name: outs[name].locate_all(recorded[name]) for name in order[1:]}
    hist = {name: np.zeros((n + 1, len(recorded[name]))) for name in order[1:]}
    truth = np.zeros((n + 1, truth_g.n))
    truth[0] = truth_g.view
    for name in order[1:]:
        outs[name].store(hist[name][0], columns[name])
    last_epoch = -1
    bar = Progress(n, f"system {s.mode}", enabled=progress)
    wall, cpu = time.perf_counter(), time.process_time()
    for k in range(n):
        t = k * dt
        for name in order:
            for link in into[name]:
                link.transfer()
            if name == "gpsins" and epoch_g.view[epoch_i[0]] != last_epoch:
                last_epoch = int(epoch_g.view[epoch_i[0]])
                gnss_out.read()
                gnss_link.transfer()
            h[name].do_step(t, dt)
            outs[name].read()
        truth[k + 1] = truth_g.view
        for name in order[1:]:
            outs[name].store(hist[name][k + 1], columns[name])
        bar.update(k + 1)
    bar.close()
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    nav, gd, imu = hist["gpsins"], hist["guidance"], hist["sensors"][1:, :6]
    return SystemRun(
        scenario=s,
        t=np.arange(n + 1) * dt,
        truth={m: truth[:, i] for i, m in enumerate(truth_names)},
        nav={m: nav[:, i] for i, m in enumerate(NAV_OUTPUTS)},
        guidance={m: gd[:, i] for i, m in enumerate(GUIDANCE_OUTPUTS)},
        imu=imu,
        wall_s=wall,
        cpu_s=cpu,
        log=[m for x in h.values() for m in x.log],
    )
