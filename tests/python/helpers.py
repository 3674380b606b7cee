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
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from emlog_ins_tools import fmu as emlog_fmu
from emlog_ins_tools import model_description
from emlog_ins_tools.fmu import Instance, InstanceBase, Package
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

ROOT = Path(__file__).resolve().parents[2]

#: fmi2Error and fmi3Error.
FMI_ERROR = 3

TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
FMU = TARGET / "fmu" / "EmLogIns.fmu"
FMU3 = TARGET / "fmu" / "fmi3" / "EmLogIns.fmu"
#: The FMU's binary as shipped (tools/build-dist, called by tools/build-fmu).
SO = TARGET / "x86_64-unknown-linux-gnu" / "dist" / "libemlog_ins_fmu.so"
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


def expect_refused(
    inst: InstanceBase, action: Callable[[], object], mentions: tuple[str, ...], fmi: str = "fmi2"
) -> list[str]:
    """Runs ``action``, which must raise FMICallException with ``fmi``'s Error status (fmi2Error,
    fmi3Error), log an error that mentions one of ``mentions``, and leave the serialized state
    unchanged; returns the errors logged."""
    before = inst.snapshot()
    n_log = len(inst.log)
    with pytest.raises(FMICallException) as e:
        action()
    assert e.value.status == FMI_ERROR, f"{e.value} (expected {fmi}Error)"
    msgs = [r.message for r in inst.log[n_log:] if r.status >= FMI_ERROR]
    assert msgs, f"no error message was logged for {e.value}"
    text = "\n".join(msgs)
    assert any(m in text for m in mentions), f"the logged error does not name any of {mentions}: {text!r}"
    assert inst.snapshot() == before, "the refused call changed the FMU state"
    return msgs


def continue_and_compare(inst: InstanceBase, sc: Scenario, names: list[str], first: int, n: int) -> None:
    """The ``n`` rows of ``sc`` from row ``first`` on give exactly the core's outputs."""
    rows = sc.inputs[first : first + n]
    got = emlog_fmu.run_inputs(inst, rows)
    assert_matches(got, sc.ref_outputs(names)[first : first + n], names, "after the refused call")


def interleaved_outputs(a: InstanceBase, b: InstanceBase, a_sc: Scenario, b_sc: Scenario, n: int):
    """Steps the initialized instances ``a`` and ``b`` alternately through the first ``n``
    rows of their scenarios' inputs; the outputs of each after every step."""
    names = a.package.outputs
    out_a, out_b = np.empty((n, len(names))), np.empty((n, len(names)))
    for i in range(n):
        ra, rb = a_sc.inputs[i], b_sc.inputs[i]
        a.set_input_row(ra)
        b.set_input_row(rb)
        a.do_step(ra[0], ra[1])
        b.do_step(rb[0], rb[1])
        a.outputs_into(out_a[i])
        b.outputs_into(out_b[i])
    return out_a, out_b


def run_in_threads(start_instance: Callable[[Scenario, str], InstanceBase], scenarios: list[Scenario]) -> list[np.ndarray]:
    """Runs every scenario at the same time, each in a thread of its own on its own instance
    (``start_instance(scenario, name)``, initialized); their outputs. No thread hangs or
    fails."""
    results: list[np.ndarray | None] = [None] * len(scenarios)
    errors: list[BaseException] = []
    barrier = threading.Barrier(len(scenarios))

    def work(k: int) -> None:
        try:
            sc = scenarios[k]
            with start_instance(sc, f"thread{k}") as inst:
                barrier.wait(timeout=30)
                results[k] = emlog_fmu.run_inputs(inst, sc.inputs)
        except BaseException as e:  # reported below, in the main thread
            errors.append(e)
            barrier.abort()

    threads = [threading.Thread(target=work, args=(k,)) for k in range(len(scenarios))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads), "a thread hung"
    assert not errors, errors
    return results


# -- fmpy's own master -----------------------------------------------------------------------


def input_signals(package, rows: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """The input table of ``simulate_fmu`` for the inputs.csv rows ``rows`` whose inputs are
    ``names`` (in that order): the time, and each input (a Boolean true when its column is
    not 0)."""

    def is_boolean(name: str) -> bool:
        return package.var(name).type == "Boolean"

    dtype = [("time", np.float64)] + [(name, np.bool_ if is_boolean(name) else np.float64) for name in names]
    signals = np.zeros(len(rows), dtype=dtype)
    signals["time"] = rows[:, 0]
    for k, name in enumerate(names):
        col = rows[:, len(emlog_fmu.TIME_COLUMNS) + k]
        signals[name] = col != 0.0 if is_boolean(name) else col
    return signals


def simulate_rows(path: Path, sc: Scenario, rows: np.ndarray, signals: np.ndarray, outputs: list[str], logger):
    """fmpy's own master (``simulate_fmu``, the FMU validated) over ``rows``: from 0 to the end
    of the last row's step, in steps of 0.02 s, with ``sc``'s parameters as start values and
    the input table ``signals``."""
    return simulate_fmu(
        str(path),
        validate=True,
        start_time=0.0,
        stop_time=float(rows[-1, 0] + rows[-1, 1]),
        step_size=0.02,
        output_interval=0.02,
        start_values=sc.params,
        input=signals,
        output=outputs,
        logger=logger,
    )


def result_columns(result, names: list[str]) -> np.ndarray:
    """The columns ``names`` of a ``simulate_fmu`` result as float64."""
    return np.column_stack([result[name].astype(np.float64) for name in names])


def assert_near_the_core(out: np.ndarray, ref: np.ndarray, names: list[str]) -> None:
    """Every output within 1e-6 of its column's scale of the core's run: fmpy samples the input
    table at its own communication points (start + k·h), which differ from the table's times
    by rounding, so the comparison is to a column scale, not bits."""
    scale = np.max(np.abs(ref), axis=0) + 1e-300
    err = np.max(np.abs(out - ref), axis=0) / scale
    worst = int(np.argmax(err))
    assert err[worst] < 1e-6, f"{names[worst]} differs from the core's run by {err[worst]:.3g} of its scale"
