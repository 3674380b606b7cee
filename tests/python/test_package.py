"""The packaged FMU: archive rules, reproducibility, the binary's exports, the model
description's contract, and the two validators (fmpy and fmutool)."""

from __future__ import annotations

import ctypes
import os
import stat
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from emlog_ins_tools import fmu_package
from helpers import ROOT, TARGET

#: The 34 functions an FMI 2.0 Co-Simulation binary must export (25 common + 9 CS).
FMI2_CS_FUNCTIONS = (
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal", "fmi2GetInteger",
    "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep",
    "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
)  # fmt: skip

INPUTS = {
    "imu.gyro_x": ("Real", "rad/s", 0.0),
    "imu.gyro_y": ("Real", "rad/s", 0.0),
    "imu.gyro_z": ("Real", "rad/s", 0.0),
    "imu.accel_x": ("Real", "m/s2", 0.0),
    "imu.accel_y": ("Real", "m/s2", 0.0),
    "imu.accel_z": ("Real", "m/s2", -9.80665),
    "log.speed": ("Real", "m/s", None),
    "log.valid": ("Boolean", None, False),
    "fix.latitude": ("Real", "rad", 0.0),
    "fix.longitude": ("Real", "rad", 0.0),
    "fix.sigma": ("Real", "m", 5.0),
    "fix.valid": ("Boolean", None, False),
    "log.speed_lateral": ("Real", "m/s", 0.0),
    "log.lateral_valid": ("Boolean", None, False),
}
#: Integer outputs that must be there (counters and the status; others may be added: every
#: Integer output is a unitless kf.* quantity, every other output a Real with a unit).
INTEGER_OUTPUTS = {"kf.updates", "kf.rejected", "kf.status"}
#: The Integer parameters.
INTEGER_PARAMETERS = {"kf.max_rejections", "imu.input", "kf.reacquire_rejections", "input.policy"}
#: The Boolean parameters and outputs (no unit, min or max in FMI).
BOOLEAN_PARAMETERS = {"init.heading_unknown"}
BOOLEAN_OUTPUTS = {"kf.aligned"}


def test_archive_follows_the_fmi_distribution_rules(fmu_path):
    with zipfile.ZipFile(fmu_path) as zf:
        infos = zf.infolist()
        names = [i.filename for i in infos]
        assert zf.testzip() is None
    assert {"modelDescription.xml", "binaries/linux64/EmLogIns.so", "documentation/index.html"} <= set(names)
    for i in infos:
        n = i.filename
        assert i.compress_type in (zipfile.ZIP_DEFLATED, zipfile.ZIP_STORED), n
        assert "\\" not in n and not n.startswith("/"), n
        assert not any(part.startswith(".") for part in n.split("/")), n
        assert not n.endswith("/"), f"directory entry {n}"
        mode = i.external_attr >> 16
        assert not stat.S_ISLNK(mode), f"{n} is a link"
        assert stat.S_ISREG(mode), f"{n} is not a regular file"
        assert i.date_time == fmu_package.FIXED_DATE_TIME, n
    assert names == sorted(names)
    assert len(names) == len(set(names))


def test_archive_bytes_are_a_function_of_its_contents(fmu_path, tmp_path):
    """Extracting the FMU and packaging it again gives the same bytes: fixed timestamps,
    permissions and entry order, nothing from the build machine."""
    stage = tmp_path / "stage"
    with zipfile.ZipFile(fmu_path) as zf:
        zf.extractall(stage)
    again = tmp_path / "again.fmu"
    guid = fmu_package.write_fmu(stage, again)
    assert again.read_bytes() == fmu_path.read_bytes()
    root = ET.fromstring((stage / "modelDescription.xml").read_bytes())
    assert guid == root.get("guid")


def test_packager_refuses_links_and_hidden_files(fmu_path, tmp_path):
    stage = tmp_path / "stage"
    with zipfile.ZipFile(fmu_path) as zf:
        zf.extractall(stage)
    (stage / "documentation" / ".hidden").write_text("x")
    with pytest.raises(fmu_package.PackagingError, match=r"\.hidden"):
        fmu_package.write_fmu(stage, tmp_path / "a.fmu")
    (stage / "documentation" / ".hidden").unlink()
    os.symlink("index.html", stage / "documentation" / "link.html")
    with pytest.raises(fmu_package.PackagingError, match="link"):
        fmu_package.write_fmu(stage, tmp_path / "b.fmu")
    assert not (tmp_path / "a.fmu").exists() and not (tmp_path / "b.fmu").exists()


def _write_model_description(out: Path) -> str:
    exe = TARGET / "release" / "write-model-description"
    if exe.is_file():
        cmd = [str(exe), str(out)]
    else:
        cmd = ["cargo", "run", "--release", "--quiet", "-p", "emlog-ins-model-description",
               "--bin", "write-model-description", "--", str(out)]  # fmt: skip
    return subprocess.run(cmd, check=True, cwd=ROOT, capture_output=True, text=True).stdout


def test_model_description_and_guid_are_reproducible(fmu_path, tmp_path):
    """Writing the model description twice gives the same bytes and GUID, and they are
    the packaged ones."""
    a, b = tmp_path / "a", tmp_path / "b"
    out_a, out_b = _write_model_description(a), _write_model_description(b)
    xml_a = (a / "modelDescription.xml").read_bytes()
    assert xml_a == (b / "modelDescription.xml").read_bytes()
    assert (a / "documentation" / "index.html").read_bytes() == (b / "documentation" / "index.html").read_bytes()
    guid = ET.fromstring(xml_a).get("guid")
    assert guid and guid in out_a and guid in out_b
    with zipfile.ZipFile(fmu_path) as zf:
        assert zf.read("modelDescription.xml") == xml_a
        assert zf.read("documentation/index.html") == (a / "documentation" / "index.html").read_bytes()


def test_binary_exports_all_34_functions(package):
    lib = ctypes.CDLL(str(Path(package.unzipdir) / "binaries" / "linux64" / "EmLogIns.so"))
    missing = [f for f in FMI2_CS_FUNCTIONS if not hasattr(lib, f)]
    assert not missing, f"missing exports: {missing}"
    lib.fmi2GetVersion.restype = ctypes.c_char_p
    lib.fmi2GetTypesPlatform.restype = ctypes.c_char_p
    assert lib.fmi2GetVersion() == b"2.0"
    assert lib.fmi2GetTypesPlatform() == b"default"


def test_fmpy_validate_reports_no_problem(fmu_path):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(fmu_path))
    assert problems == [], "\n".join(problems)


def test_fmutool_check_reports_compliant(fmu_path):
    fmutool = Path(sys.executable).parent / "fmutool"
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    p = subprocess.run(
        [str(fmutool), "-input", str(fmu_path), "-check"], capture_output=True, text=True, env=env, timeout=120
    )
    out = p.stdout + p.stderr
    assert p.returncode == 0, out
    assert "This FMU seems to be compliant with FMI-2.0" in out, out
    assert "No semantic error against the FMI-2 standard" in out, out
    assert "ERROR" not in out, out


def test_model_description_contract(package, short_scenario):
    md = package.md
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.coSimulation.modelIdentifier == "EmLogIns"
    assert md.modelExchange is None
    cs = md.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert not cs.canBeInstantiatedOnlyOncePerProcess
    assert not cs.needsExecutionTool

    # The raw attributes (fmpy fills in defaults for missing ones).
    raw = {
        sv.get("name"): sv.attrib
        for sv in ET.parse(Path(package.unzipdir) / "modelDescription.xml").iter("ScalarVariable")
    }

    # Inputs: names, types, units, start values (no `initial` on an input).
    assert sorted(package.inputs) == sorted(INPUTS)
    for name, (typ, unit, start) in INPUTS.items():
        v = package.var(name)
        assert v.type == typ, name
        assert "initial" not in raw[name], name
        if unit is not None:
            assert v.unit == unit, name
        if start is not None:
            got = v.start in ("true", "1", True) if typ == "Boolean" else float(v.start)
            assert got == start, f"{name} start {v.start!r}"

    # Parameters: exactly the core's, initial exact, with a start value; fixed except the
    # tunable noise densities and gate; Real with a unit, or Integer (no unit in FMI).
    assert set(package.parameters) == set(short_scenario.params)
    for name in package.parameters:
        v = package.var(name)
        tunable = name.startswith("noise.") or name == "kf.gate"
        assert v.variability == ("tunable" if tunable else "fixed"), name
        assert v.initial == "exact" and v.start is not None, name
        if name in INTEGER_PARAMETERS:
            assert v.type == "Integer" and v.unit is None, name
        elif name in BOOLEAN_PARAMETERS:
            assert v.type == "Boolean" and v.unit is None and v.start in ("false", False), name
        else:
            assert v.type == "Real" and v.unit is not None, name

    # Outputs: exactly the core's OUTPUTS, in its order; Integer for the counters and status
    # (kf.*, aid.*.used/refused/status; no unit), Real with a unit for everything else.
    assert package.outputs == short_scenario.ref_names[1:]
    integers = {n for n in package.outputs if package.var(n).type == "Integer"}
    assert integers >= INTEGER_OUTPUTS
    booleans = {n for n in package.outputs if package.var(n).type == "Boolean"}
    assert booleans == BOOLEAN_OUTPUTS
    for name in package.outputs:
        v = package.var(name)
        if name in integers:
            assert name.startswith(("kf.", "aid.")) and v.unit is None, name
        elif name in booleans:
            assert name.startswith("kf.") and v.unit is None and v.variability == "discrete", name
        else:
            assert v.type == "Real" and v.unit is not None, name
        assert raw[name].get("initial", "calculated") == "calculated" and v.start is None, name
    assert len(md.outputs) == len(package.outputs)

    # Every variable has its own value reference; every unit used is defined.
    vrs = [v.valueReference for v in md.modelVariables]
    assert len(vrs) == len(set(vrs))
    units = {u.name for u in md.unitDefinitions}
    assert {v.unit for v in md.modelVariables if v.unit} <= units


def test_documentation_lists_the_interface_with_units(package):
    html = (Path(package.unzipdir) / "documentation" / "index.html").read_text()
    for v in package.md.modelVariables:
        assert v.name in html, v.name
    for unit in ("rad/s", "m/s2", "m/s", "rad"):
        assert unit in html, unit
