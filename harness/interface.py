"""The FMU's variables as its own modelDescription.xml declares them: names, types and causality
through FMPy's `read_model_description`, and each variable's group (the model-level vendor
annotation `<VendorAnnotations><Tool name="gpsins"><Groups><Variable name=".." group=".."/>` the
variable table writes). The harness asks here for
"the IMU increments" or "every output" instead of keeping lists of names of its own."""

from __future__ import annotations

import argparse
import functools
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

from fmpy import read_model_description

#: The FMU `make fmu` builds in this checkout (an absolute path, whatever the working folder).
DEFAULT_FMU = Path(__file__).resolve().parent.parent / "target" / "fmu" / "gpsins.fmu"

#: The vendor-annotation tool name the variable table writes its groups under.
TOOL = "gpsins"


@dataclass(frozen=True)
class Variable:
    """One variable: name, FMI type ("Real", "Integer", "Boolean"), causality, group."""

    name: str
    type: str
    causality: str
    value_reference: int
    group: str


@dataclass(frozen=True)
class Interface:
    """Every variable of an FMU, in modelDescription order."""

    variables: tuple[Variable, ...]

    def names(self, *groups: str) -> tuple[str, ...]:
        """Names of the variables of `groups`, group after group, each in table order."""
        known = {v.group for v in self.variables}
        unknown = [g for g in groups if g not in known]
        if unknown:
            raise KeyError(f"no variable group {', '.join(unknown)}; the FMU has {sorted(known)}")
        return tuple(v.name for g in groups for v in self.variables if v.group == g)

    def outputs(self) -> tuple[str, ...]:
        """Every output, in table order."""
        return tuple(v.name for v in self.variables if v.causality == "output")

    def type_of(self, name: str) -> str:
        """FMI type of a variable."""
        return self[name].type

    def __getitem__(self, name: str) -> Variable:
        """A variable by name; KeyError naming it if the FMU has none."""
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(f"the FMU has no variable named {name!r}")


def _model_description_text(fmu: Path) -> bytes:
    if fmu.is_dir():
        return (fmu / "modelDescription.xml").read_bytes()
    with zipfile.ZipFile(fmu) as z:
        return z.read("modelDescription.xml")


def _groups(xml: bytes) -> dict[str, str]:
    tool = ElementTree.fromstring(xml).find(f"VendorAnnotations/Tool[@name='{TOOL}']/Groups")
    if tool is None:
        return {}
    return {v.get("name"): v.get("group") for v in tool.iter("Variable")}


@functools.cache
def _read(fmu: Path, mtime_ns: int) -> Interface:
    md = read_model_description(str(fmu))
    groups = _groups(_model_description_text(fmu))
    missing = [v.name for v in md.modelVariables if v.name not in groups]
    if missing:
        raise ValueError(f"{fmu}: variables without a {TOOL} group annotation: {missing[:5]}")
    return Interface(
        tuple(
            Variable(v.name, v.type, v.causality, v.valueReference, groups[v.name])
            for v in md.modelVariables
        )
    )


def add_fmu_argument(parser: argparse.ArgumentParser) -> None:
    """The `--fmu` option every command takes, with its absolute default."""
    parser.add_argument(
        "--fmu",
        default=str(DEFAULT_FMU),
        help="the FMU archive to run (default: %(default)s, the one `make fmu` builds here)",
    )


def interface(fmu: str | Path = DEFAULT_FMU) -> Interface:
    """The variables of the FMU at `fmu` (archive or extracted folder), read once per build."""
    p = Path(fmu).resolve()
    if not p.exists():
        raise FileNotFoundError(f"FMU {p} not found; build it with `make fmu`")
    return _read(p, p.stat().st_mtime_ns)
