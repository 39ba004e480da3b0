"""What the three Python FMUs share: variables declared with units, causality, variability and
start value, and a model description with its UnitDefinitions (pythonfmu writes neither unit).

Every FMU class here builds in a second (`pythonfmu build`), so nothing heavy happens before
`exit_initialization_mode`.
"""

from __future__ import annotations

import math
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

#: The units the FMUs use, as (SI base-unit exponents, factor to the base unit).
UNITS = {
    "m": ({"m": 1}, 1.0),
    "ft": ({"m": 1}, 0.3048),
    "s": ({"s": 1}, 1.0),
    "m/s": ({"m": 1, "s": -1}, 1.0),
    "kt": ({"m": 1, "s": -1}, 1852.0 / 3600.0),
    "rad": ({"rad": 1}, 1.0),
    "deg": ({"rad": 1}, math.pi / 180.0),
    "Hz": ({"s": -1}, 1.0),
}


class _UnitReal(Real):
    """A Real whose XML carries its unit."""

    def __init__(self, name: str, unit: str | None, **kwargs) -> None:
        super().__init__(name, **kwargs)
        self.unit = unit

    def to_xml(self) -> Element:
        element = super().to_xml()
        if self.unit:
            element.find("Real").set("unit", self.unit)
        return element


class DeclaredSlave(Fmi2Slave):
    """An Fmi2Slave with helpers that declare each variable fully, and UnitDefinitions."""

    author = "GpsIns harness"
    license = "MIT"

    def parameter(self, name: str, start: float | int, unit: str = "", description: str = ""):
        """A fixed parameter (Real, or Integer when `start` is an int), set to `start`."""
        setattr(self, name, start)
        kw = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        if isinstance(start, int):
            self.register_variable(Integer(name, description=description, **kw))
        else:
            self.register_variable(_UnitReal(name, unit, description=description, **kw))

    def real_input(self, name: str, start: float, unit: str = "", description: str = "") -> None:
        """A continuous Real input."""
        setattr(self, name, float(start))
        self.register_variable(
            _UnitReal(
                name,
                unit,
                description=description,
                causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous,
            )
        )

    def output(self, name: str, start: float | int | bool, unit: str = "", description: str = ""):
        """An output (Real continuous, Integer or Boolean discrete), `start` until computed."""
        setattr(self, name, start)
        if isinstance(start, bool):
            var = Boolean(
                name,
                description=description,
                causality=Fmi2Causality.output,
                variability=Fmi2Variability.discrete,
            )
        elif isinstance(start, int):
            var = Integer(
                name,
                description=description,
                causality=Fmi2Causality.output,
                variability=Fmi2Variability.discrete,
            )
        else:
            var = _UnitReal(
                name,
                unit,
                description=description,
                causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous,
            )
        self.register_variable(var)

    # pythonfmu's get/set check each variable's class with an ABC isinstance and call a lambda
    # per value; at every step of a 63,000-step run that is most of an FMU's cost. These look
    # the attribute up in a table per type (built once) and refuse other types the same way.
    def _table(self, cls: type) -> dict[int, str]:
        tables = self.__dict__.get("_vr_tables")
        if tables is None:
            tables = {
                c: {
                    vr: v.local_name
                    for vr, v in self.vars.items()
                    if type(v) is c or (c is Real and isinstance(v, Real))
                }
                for c in (Real, Integer, Boolean)
            }
            self._vr_tables = tables
        return tables[cls]

    def _names(self, cls: type, vrs) -> list[str]:
        table = self._table(cls)
        try:
            return [table[vr] for vr in vrs]
        except KeyError as e:
            raise TypeError(
                f"Variable with valueReference={e.args[0]} is not of type {cls.__name__}!"
            ) from None

    def get_real(self, vrs):
        """Values of Real variables."""
        return [float(getattr(self, n)) for n in self._names(Real, vrs)]

    def get_integer(self, vrs):
        """Values of Integer variables."""
        return [int(getattr(self, n)) for n in self._names(Integer, vrs)]

    def get_boolean(self, vrs):
        """Values of Boolean variables."""
        return [bool(getattr(self, n)) for n in self._names(Boolean, vrs)]

    def set_real(self, vrs, values) -> None:
        """Set Real variables."""
        for n, value in zip(self._names(Real, vrs), values, strict=False):
            setattr(self, n, value)

    def set_integer(self, vrs, values) -> None:
        """Set Integer variables."""
        for n, value in zip(self._names(Integer, vrs), values, strict=False):
            setattr(self, n, value)

    def set_boolean(self, vrs, values) -> None:
        """Set Boolean variables."""
        for n, value in zip(self._names(Boolean, vrs), values, strict=False):
            setattr(self, n, value)

    def to_xml(self, model_options: dict | None = None) -> Element:
        """pythonfmu's model description with UnitDefinitions and the InitialUnknowns."""
        root = super().to_xml(model_options or {})
        used = sorted({v.unit for v in self.vars.values() if getattr(v, "unit", None)})
        if used:
            units = Element("UnitDefinitions")
            for name in used:
                exponents, factor = UNITS[name]
                unit = SubElement(units, "Unit", name=name)
                base = {k: str(v) for k, v in exponents.items()}
                if factor != 1.0:
                    base["factor"] = repr(factor)
                SubElement(unit, "BaseUnit", base)
            position = list(root).index(root.find("CoSimulation")) + 1
            root.insert(position, units)
        # FMI 2.0: every output whose start is calculated is an initial unknown.
        structure = root.find("ModelStructure")
        outputs = structure.find("Outputs")
        if outputs is not None:
            initial = SubElement(structure, "InitialUnknowns")
            for unknown in outputs:
                SubElement(initial, "Unknown", index=unknown.get("index"))
        return root
