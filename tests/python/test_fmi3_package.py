"""The FMI 3.0 FMU (target/fmu/fmi3/EmLogIns.fmu): archive, reproducibility, the binary's
exports, fmpy's validation and simulation, and its model description against the FMI 2.0
one (the same table: names, units, display units, descriptions, starts, ranges, value
references; FMI 3.0 types and rules)."""

from __future__ import annotations

import ctypes
import stat
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
from emlog_ins_tools import fmu_package
from emlog_ins_tools.fmu import without_fix
from fmpy.validation import validate_fmu
from helpers import input_signals, result_columns, simulate_rows

#: Every function of fmi3Functions.h (FMI 3.0.2): an FMU binary exports them all, whatever
#: interface types it supports.
FMI3_FUNCTIONS = (
    "fmi3GetVersion", "fmi3SetDebugLogging", "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation", "fmi3InstantiateScheduledExecution", "fmi3FreeInstance",
    "fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3EnterEventMode",
    "fmi3Terminate", "fmi3Reset",
    "fmi3GetFloat32", "fmi3GetFloat64", "fmi3GetInt8", "fmi3GetUInt8", "fmi3GetInt16",
    "fmi3GetUInt16", "fmi3GetInt32", "fmi3GetUInt32", "fmi3GetInt64", "fmi3GetUInt64",
    "fmi3GetBoolean", "fmi3GetString", "fmi3GetBinary", "fmi3GetClock",
    "fmi3SetFloat32", "fmi3SetFloat64", "fmi3SetInt8", "fmi3SetUInt8", "fmi3SetInt16",
    "fmi3SetUInt16", "fmi3SetInt32", "fmi3SetUInt32", "fmi3SetInt64", "fmi3SetUInt64",
    "fmi3SetBoolean", "fmi3SetString", "fmi3SetBinary", "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies", "fmi3GetVariableDependencies",
    "fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState", "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState", "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode", "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal", "fmi3GetIntervalFraction", "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction", "fmi3SetIntervalDecimal", "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal", "fmi3SetShiftFraction", "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode", "fmi3CompletedIntegratorStep", "fmi3SetTime",
    "fmi3SetContinuousStates", "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators",
    "fmi3GetContinuousStates", "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode", "fmi3GetOutputDerivatives", "fmi3DoStep",
    "fmi3ActivateModelPartition",
)  # fmt: skip

#: FMI 2.0 type → FMI 3.0 type.
TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}


def _xml(path: Path) -> ET.Element:
    with zipfile.ZipFile(path) as zf:
        return ET.fromstring(zf.read("modelDescription.xml"))


def test_fmpy_validate_reports_no_problem(fmu3_path):
    problems = validate_fmu(str(fmu3_path))
    assert problems == [], "\n".join(problems)


def test_archive_follows_the_distribution_rules_and_is_reproducible(fmu3_path, tmp_path):
    with zipfile.ZipFile(fmu3_path) as zf:
        infos = zf.infolist()
        names = [i.filename for i in infos]
        assert zf.testzip() is None
        zf.extractall(tmp_path / "stage")
    assert {"modelDescription.xml", "binaries/x86_64-linux/EmLogIns.so", "documentation/index.html"} <= set(names)
    assert not any(n.startswith("binaries/linux64/") for n in names)
    for i in infos:
        mode = i.external_attr >> 16
        assert stat.S_ISREG(mode) and i.date_time == fmu_package.FIXED_DATE_TIME, i.filename
        assert not i.filename.endswith("/") and not i.filename.startswith(("/", ".")), i.filename
    assert names == sorted(names)
    again = tmp_path / "again.fmu"
    token = fmu_package.write_fmu(tmp_path / "stage", again)
    assert again.read_bytes() == fmu3_path.read_bytes()
    assert token == _xml(fmu3_path).get("instantiationToken")


def test_both_fmus_carry_the_same_binary_and_token(fmu_path, fmu3_path):
    with zipfile.ZipFile(fmu_path) as a, zipfile.ZipFile(fmu3_path) as b:
        assert a.read("binaries/linux64/EmLogIns.so") == b.read("binaries/x86_64-linux/EmLogIns.so")
    guid = _xml(fmu_path).get("guid")
    assert guid and _xml(fmu3_path).get("instantiationToken") == guid


def test_binary_exports_every_fmi3_function(package3):
    lib = ctypes.CDLL(str(Path(package3.unzipdir) / "binaries" / "x86_64-linux" / "EmLogIns.so"))
    missing = [f for f in FMI3_FUNCTIONS if not hasattr(lib, f)]
    assert not missing, f"missing exports: {missing}"
    lib.fmi3GetVersion.restype = ctypes.c_char_p
    assert lib.fmi3GetVersion() == b"3.0"


def test_model_description_is_the_fmi2_table_in_fmi3_form(package, package3):
    md2, md3 = package.md, package3.md
    assert md3.fmiVersion == "3.0"
    cs = md3.coSimulation
    assert cs is not None and cs.modelIdentifier == "EmLogIns"
    assert md3.modelExchange is None and md3.scheduledExecution is None
    root = _xml(package3.fmu_path)
    flags = root.find("CoSimulation").attrib
    for k, v in [("canGetAndSetFMUState", "true"), ("canSerializeFMUState", "true"),
                 ("canHandleVariableCommunicationStepSize", "true"), ("hasEventMode", "false"),
                 ("providesIntermediateUpdate", "false"), ("canBeInstantiatedOnlyOncePerProcess", "false"),
                 ("needsExecutionTool", "false"), ("providesDirectionalDerivatives", "false")]:  # fmt: skip
        assert flags[k] == v, k
    assert [c.get("name") for c in root.iterfind("LogCategories/Category")] == [
        c.get("name") for c in _xml(package.fmu_path).iterfind("LogCategories/Category")
    ]
    de2, de3 = md2.defaultExperiment, md3.defaultExperiment
    assert (de3.startTime, de3.stopTime, de3.stepSize) == (de2.startTime, de2.stopTime, de2.stepSize)

    # The independent variable, then exactly the FMI 2.0 variables in the same order.
    v3 = md3.modelVariables
    assert [v.name for v in v3 if v.causality == "independent"] == ["time"]
    time = package3.var("time")
    assert time.type == "Float64" and time.variability == "continuous" and time.start is None
    table3 = [v for v in v3 if v.causality != "independent"]
    assert [v.name for v in table3] == [v.name for v in md2.modelVariables]
    for a, b in zip(md2.modelVariables, table3, strict=True):
        assert TYPES[a.type] == b.type, a.name
        for attr in ("valueReference", "causality", "variability", "initial", "description", "unit",
                     "displayUnit", "min", "max", "start"):  # fmt: skip
            assert getattr(a, attr) == getattr(b, attr), f"{a.name}.{attr}"
    assert time.valueReference not in {v.valueReference for v in table3}

    # Units and display units: the same definitions.
    def units(md):
        return {u.name: sorted((d.name, d.factor) for d in u.displayUnits) for u in md.unitDefinitions}

    assert units(md3) == units(md2)

    # Model structure: every output, and every output as an initial unknown depending on the
    # parameters only (by value reference in FMI 3.0).
    outputs = [v for v in table3 if v.causality == "output"]
    assert [u.variable.name for u in md3.outputs] == [v.name for v in outputs]
    assert all(u.dependencies == [] for u in md3.outputs)
    assert [u.variable.name for u in md3.initialUnknowns] == [v.name for v in outputs]
    params = {v.name for v in table3 if v.causality == "parameter"}
    for u in md3.initialUnknowns:
        assert {d.name for d in u.dependencies} == params


def test_documentation_is_inside_with_fmi3_names(package3):
    html = (Path(package3.unzipdir) / "documentation" / "index.html").read_text()
    for v in package3.md.modelVariables:
        assert v.name in html, v.name
    assert "FMI 3.0 Co-Simulation" in html and "fmi3DoStep" in html
    assert "fmi2" not in html
    assert package3.guid in html


def test_simulate_fmu_runs_it_like_the_fmi2_fmu(fmu_path, fmu3_path, package, short_scenario):
    """fmpy's own master runs both FMUs on the same input table: the same results."""
    sc = short_scenario
    n = 1500  # 30 s
    rows = sc.inputs[:n]
    # The table's inputs: a log-only scenario has no fix columns (the fix inputs keep their
    # start values: fix.valid false).
    signals = input_signals(package, rows, without_fix(package.inputs))
    results = []
    for path in (fmu_path, fmu3_path):
        messages = []
        result = simulate_rows(path, sc, rows, signals, package.outputs, lambda *a, m=messages: m.append(a))
        assert len(result) == n + 1
        results.append(result_columns(result, package.outputs))
    assert np.isfinite(results[1]).all()
    assert np.array_equal(results[0], results[1])
    assert results[1][-1, package.outputs.index("kf.updates")] > 0
