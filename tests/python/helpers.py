"""Helpers of the FMU tests (shared by conftest.py and the test modules).

The tools under test are the installed package ``emlog_ins_tools`` (tools/python, installed
editable into .venv by tools/venv). Variable names come from the FMU's model description
(:func:`model`), which builds the FMU first when needed: test modules that parametrize over
the FMU's variables read it at collection time."""

from __future__ import annotations

import functools
import json
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from emlog_ins_tools import fmu as emlog_fmu
from emlog_ins_tools import model_description
from emlog_ins_tools.fmu import Instance, Package

ROOT = Path(__file__).resolve().parents[2]

TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
FMU = TARGET / "fmu" / "EmLogIns.fmu"
FMU3 = TARGET / "fmu" / "fmi3" / "EmLogIns.fmu"
SO = TARGET / "release" / "libemlog_ins_fmu.so"
TOOLS = TARGET / "release" / "emlog-ins-tools"

#: The paper's scenario: seed and duration of tools/run-paper.
PAPER_SEED = 1
PAPER_DURATION = 1500.0


@dataclass
class Scenario:
    """A simulated scenario and the core crate's replay of it."""

    dir: Path
    inputs: np.ndarray  # (n, 2 + inputs): time, dt, every input of the FMU (model() order)
    params: dict[str, float]  # the filter's parameters by dotted name
    scenario: dict  # scenario.json
    ref_names: list[str]  # replay columns: time + every output (the core's OUTPUTS order)
    ref: np.ndarray  # (n, 1 + n_outputs): the core's outputs after each step

    @property
    def stop(self) -> float:
        return float(self.scenario["duration_s"])

    def ref_outputs(self, names: list[str]) -> np.ndarray:
        """The reference outputs in the order of ``names``."""
        idx = {n: i for i, n in enumerate(self.ref_names)}
        return self.ref[:, [idx[n] for n in names]]


def run(cmd: list[str | Path], **kw) -> subprocess.CompletedProcess:
    return subprocess.run([str(c) for c in cmd], check=True, cwd=ROOT, **kw)


@functools.cache
def built_fmu() -> Path:
    """target/fmu/EmLogIns.fmu, from the current sources (tools/build-fmu, once a session:
    cargo makes it a ~1 s no-op when nothing changed, and the packaging is byte-reproducible)."""
    run([ROOT / "tools" / "build-fmu"], stdout=subprocess.DEVNULL)
    assert FMU.is_file(), f"{FMU} was not built"
    assert FMU3.is_file(), f"{FMU3} was not built"
    assert SO.stat().st_mtime <= FMU.stat().st_mtime
    return FMU


@functools.cache
def model() -> model_description.ModelDescription:
    """The model description of the built FMU: the variable names and units of the tests."""
    return model_description.read(built_fmu())


def json_exact(x: float) -> float:
    """``x`` rounded to 15 significant digits: a number whose shortest decimal form every
    JSON reader turns back into exactly the same double.

    Why: ``emlog-ins-tools replay`` reads its parameters with serde_json's default
    (best-effort) float parser, which is off by one ulp for some 17-digit numbers (seen:
    init.v_north = 4.0643608215497276 read as 4.064360821549728), while Python's json is
    exact. One ulp in the initial velocity shows up as ~1e-9 relative in outputs near zero
    (pitch ~1e-8 rad). With at most 15 digits (significand < 2^53) and a decimal exponent
    of at most 22, serde_json's fast path is a single correctly rounded operation, so the FMU
    (fed through Python) and the core (fed through serde_json) get bit-identical parameters.
    The change to the scenario is below 5e-16 relative."""
    y = float(f"{x:.15g}")
    if y != 0.0 and abs(y) < 1e-8:
        raise ValueError(f"{x!r}: too small for an exactly parsed 15-digit decimal")
    return y


def make_scenario(
    tools_bin: Path,
    out: Path,
    seed: int,
    duration: float,
    sets: tuple[str, ...] = (),
    fixes: tuple[str, ...] = (),
    fix_sigma: float | None = None,
) -> Scenario:
    """Simulates a scenario into ``out`` (with position fixes on the schedules ``fixes``,
    ``START:END:PERIOD``, when given) and replays it with the core; the scenario's
    parameters are first made exactly readable by both sides (:func:`json_exact`)."""
    cmd: list[str | Path] = [tools_bin, "simulate", "--out", out, "--seed", str(seed), "--duration", f"{duration:g}"]
    for s in sets:
        cmd += ["--set", s]
    for f in fixes:
        cmd += ["--fix", f]
    if fix_sigma is not None:
        cmd += ["--fix-sigma", f"{fix_sigma!r}"]
    run(cmd, stdout=subprocess.DEVNULL)
    path = out / "scenario.json"
    scenario = emlog_fmu.read_scenario(path)
    scenario["parameters"] = {k: json_exact(v) for k, v in scenario["parameters"].items()}
    path.write_text(json.dumps(scenario, indent=2) + "\n")
    run(
        [
            tools_bin,
            "replay",
            "--inputs",
            out / "inputs.csv",
            "--params",
            out / "scenario.json",
            "--out",
            out / "replay.csv",
        ],
        stdout=subprocess.DEVNULL,
    )
    scenario = emlog_fmu.read_scenario(out / "scenario.json")
    names, ref = emlog_fmu.read_table(out / "replay.csv")
    columns = emlog_fmu.TIME_COLUMNS + tuple(model().names("input"))
    inputs = emlog_fmu.read_inputs(out / "inputs.csv", columns)
    return Scenario(out, inputs, scenario["parameters"], scenario, names, ref)


def start(package: Package, sc: Scenario, name: str = "emlog", **kw) -> Instance:
    """A new instance, set up for ``sc`` (parameters, start 0, stop = its duration) and
    initialized."""
    inst = Instance(package, instance_name=name, **kw)
    inst.initialize(sc.params, start=0.0, stop=sc.stop)
    return inst


def assert_matches(actual: np.ndarray, expected: np.ndarray, names: list[str], what: str = "") -> None:
    """|a − b| ≤ 1e-9·max(|a|, |b|) (floor 1e-300 for exact zeros) on every element."""
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    tol = np.maximum(1e-9 * np.maximum(np.abs(actual), np.abs(expected)), 1e-300)
    diff = np.abs(actual - expected)
    bad = ~(diff <= tol)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise AssertionError(
            f"{what}: {int(bad.sum())} values differ; first at row {i}, {names[j]}: "
            f"{actual[i, j]!r} != {expected[i, j]!r}"
        )
