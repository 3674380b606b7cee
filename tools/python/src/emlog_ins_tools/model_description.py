"""The FMU's interface as its ``modelDescription.xml`` states it: every variable with its
value reference, causality, type, unit, display unit and description, and the unit
definitions (display-unit factors). Standard library only.

This is where the Python tools get every variable name and unit from — the FMU (``.fmu``),
an unzipped FMU or a staging directory (``target/fmu/staging``), or the XML file itself — so
that nothing on the Python side retypes the interface.

    python -m emlog_ins_tools.model_description target/fmu/EmLogIns.fmu [CAUSALITY]

prints the variables (name, causality, type, unit), optionally of one causality.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

#: The file inside an FMU.
FILE_NAME = "modelDescription.xml"
#: The FMI 2.0 scalar-variable types.
TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")


class ModelDescriptionError(ValueError):
    """Not a well-formed FMI 2.0 model description (or none was found)."""


@dataclass(frozen=True)
class Variable:
    """One ``ScalarVariable``."""

    name: str
    value_reference: int
    causality: str
    variability: str
    type: str
    description: str
    unit: str | None
    display_unit: str | None
    start: str | None


@dataclass(frozen=True)
class ModelDescription:
    """A parsed ``modelDescription.xml``."""

    guid: str
    model_identifier: str | None
    variables: tuple[Variable, ...]
    #: ``{(unit, display unit): (factor, offset)}``: display = factor · value + offset.
    display_units: dict[tuple[str, str], tuple[float, float]]

    def __getitem__(self, name: str) -> Variable:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(f"the model description has no variable {name!r}")

    def __contains__(self, name: str) -> bool:
        return any(v.name == name for v in self.variables)

    def names(self, causality: str | None = None, type: str | None = None) -> list[str]:
        """Variable names in model-description order, of one causality and/or type."""
        return [
            v.name
            for v in self.variables
            if (causality is None or v.causality == causality) and (type is None or v.type == type)
        ]

    def display_factor(self, name: str, display_unit: str | None = None) -> float:
        """The factor from ``name``'s unit to ``display_unit`` (default: the variable's own
        display unit; 1 without one). Offsets are refused (none of the FMU's units has one)."""
        v = self[name]
        du = display_unit or v.display_unit
        if du is None or du == v.unit:
            return 1.0
        try:
            factor, offset = self.display_units[(v.unit, du)]
        except KeyError:
            raise KeyError(f"{name}: unit {v.unit!r} has no display unit {du!r}") from None
        if offset != 0.0:
            raise ValueError(f"{name}: display unit {du!r} has an offset")
        return factor


def parse(xml: bytes | str, source: str = FILE_NAME) -> ModelDescription:
    """Parses the text of a ``modelDescription.xml``."""
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as e:
        raise ModelDescriptionError(f"{source}: not well-formed XML: {e}") from e
    if root.tag != "fmiModelDescription" or root.get("fmiVersion") != "2.0":
        raise ModelDescriptionError(f"{source}: not an FMI 2.0 model description")
    guid = root.get("guid")
    if not guid:
        raise ModelDescriptionError(f"{source}: no guid attribute")
    cs = root.find("CoSimulation")
    ident = cs.get("modelIdentifier") if cs is not None else None
    display_units = {}
    for unit in root.iterfind("UnitDefinitions/Unit"):
        for du in unit.iterfind("DisplayUnit"):
            display_units[(unit.get("name"), du.get("name"))] = (
                float(du.get("factor", "1")),
                float(du.get("offset", "0")),
            )
    variables = []
    for sv in root.iterfind("ModelVariables/ScalarVariable"):
        typed = next((c for c in sv if c.tag in TYPES), None)
        if typed is None:
            raise ModelDescriptionError(f"{source}: variable {sv.get('name')!r} has no type element")
        variables.append(
            Variable(
                name=sv.get("name"),
                value_reference=int(sv.get("valueReference")),
                causality=sv.get("causality", "local"),
                variability=sv.get("variability", "continuous"),
                type=typed.tag,
                description=sv.get("description", ""),
                unit=typed.get("unit"),
                display_unit=typed.get("displayUnit"),
                start=typed.get("start"),
            )
        )
    return ModelDescription(guid, ident, tuple(variables), display_units)


def read(path: str | Path) -> ModelDescription:
    """The model description of an FMU (``.fmu``), of a directory holding one (an unzipped
    FMU, ``target/fmu/staging``), or of a ``modelDescription.xml``."""
    path = Path(path)
    if path.is_dir():
        path = path / FILE_NAME
    if not path.is_file():
        raise ModelDescriptionError(f"{path}: no such file")
    if zipfile.is_zipfile(path):
        with zipfile.ZipFile(path) as z:
            try:
                return parse(z.read(FILE_NAME), f"{path}!{FILE_NAME}")
            except KeyError:
                raise ModelDescriptionError(f"{path} has no {FILE_NAME}") from None
    return parse(path.read_bytes(), str(path))


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if not 1 <= len(args) <= 2:
        print("usage: python -m emlog_ins_tools.model_description FMU|DIR|XML [CAUSALITY]", file=sys.stderr)
        return 2
    try:
        md = read(args[0])
    except ModelDescriptionError as e:
        print(f"model_description: {e}", file=sys.stderr)
        return 1
    for v in md.variables:
        if len(args) == 1 or v.causality == args[1]:
            print(f"{v.name}\t{v.causality}\t{v.type}\t{v.unit or ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
