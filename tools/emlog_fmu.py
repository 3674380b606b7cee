"""Drives EmLogIns.fmu through fmpy: the one Python wrapper of the FMU, used by
``tools/fmu_run.py`` (the paper run) and by ``tests/python``.

* :class:`Package` extracts an FMU and indexes its model description (value references,
  types, causalities) by variable name.
* :class:`Instance` is one FMI 2.0 Co-Simulation instance (``fmpy.fmi2.FMU2Slave``) with its
  own log: every message the FMU logs is kept in :attr:`Instance.log` (see :class:`LogRecord`).
  A failing FMI call raises ``fmpy.fmi1.FMICallException`` (``.status`` is the fmi2Status);
  a NULL from ``fmi2Instantiate`` raises :class:`InstantiateError`.
* :func:`read_inputs` / :func:`read_scenario` read what ``emlog-ins-tools simulate`` writes;
  :func:`run_inputs` runs a whole input table through an instance.

Units are SI throughout (rad, rad/s, m/s, m/s²), as in the FMU's interface.
"""

from __future__ import annotations

import ctypes
import itertools
import json
import sys
import threading
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2Boolean,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Integer,
    fmi2Real,
    fmi2ValueReference,
)

#: The real inputs of the FMU, in the order of the core's ``Filter::step`` arguments.
INPUT_REALS = (
    "imu.gyro_x",
    "imu.gyro_y",
    "imu.gyro_z",
    "imu.accel_x",
    "imu.accel_y",
    "imu.accel_z",
    "log.speed",
)
#: The Boolean input.
INPUT_VALID = "log.valid"
#: The columns of an ``inputs.csv`` (as written by ``emlog-ins-tools simulate``).
INPUT_COLUMNS = ("time", "dt") + INPUT_REALS + (INPUT_VALID,)
#: The estimation-percentage keys of the paper's summary (the core's ``analysis::SUMMARY_KEYS``).
SUMMARY_KEYS = (
    "gyro_bias_x",
    "gyro_bias_y",
    "gyro_bias_z",
    "accel_bias_x",
    "accel_bias_y",
    "current_north",
    "current_east",
    "log_scale_factor",
    "log_bias",
    "roll",
    "pitch",
    "heading",
)
#: The paper's only numbers (the core's ``analysis::PAPER_PERCENT``): (key, time [s], percent).
PAPER_PERCENT = (
    ("gyro_bias_x", 500, 90.0),
    ("gyro_bias_y", 500, 90.0),
    ("current_north", 500, 50.0),
    ("current_east", 500, 50.0),
    ("accel_bias_x", 500, 33.0),
    ("accel_bias_y", 500, 33.0),
    ("gyro_bias_z", 500, 10.0),
    ("gyro_bias_z", 1200, 50.0),
)

FMI2_STATUS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")


class InstantiateError(Exception):
    """``fmi2Instantiate`` returned NULL; :attr:`log` holds what the FMU logged."""

    def __init__(self, message: str, log: list[LogRecord]):
        super().__init__(message)
        self.log = log


@dataclass(frozen=True)
class LogRecord:
    """One call of the FMU's logger callback (message already printf-formatted)."""

    instance_name: str
    status: int
    category: str
    message: str

    def __str__(self) -> str:
        label = FMI2_STATUS[self.status] if 0 <= self.status < len(FMI2_STATUS) else str(self.status)
        return f"[{label}] {self.instance_name} {self.category}: {self.message}"


# ---------------------------------------------------------------------------------------
# Logging. fmpy's native proxy (fmpy.logging.addLoggerProxy) formats the FMU's printf-style
# message and forwards it to ONE process-wide Python callback; the proxy keeps a single
# global target. So every instance uses the same dispatcher below, and the instance is told
# apart by its componentEnvironment (a key into _SINKS).

_SINKS: dict[int, list[LogRecord]] = {}
_SINKS_LOCK = threading.Lock()
_KEYS = itertools.count(1)


def _decode(b: bytes | None) -> str:
    return "" if b is None else b.decode("utf-8", errors="replace")


@fmi2CallbackLoggerTYPE
def _dispatch(env, instance_name, status, category, message):  # pragma: no cover - called from C
    rec = LogRecord(_decode(instance_name), int(status), _decode(category), _decode(message))
    with _SINKS_LOCK:
        sink = _SINKS.get(env or 0)
    if sink is not None:
        sink.append(rec)
    else:
        print(f"(unrouted FMU log) {rec}", file=sys.stderr)


def _callbacks(key: int) -> fmi2CallbackFunctions:
    from fmpy.logging import addLoggerProxy

    cb = fmi2CallbackFunctions()
    cb.logger = _dispatch
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
    cb.componentEnvironment = key
    addLoggerProxy(ctypes.byref(cb))
    return cb


# ---------------------------------------------------------------------------------------


class Package:
    """An extracted FMU and its model description, indexed by variable name."""

    def __init__(self, fmu_path: str | Path, unzipdir: str | Path | None = None):
        self.fmu_path = Path(fmu_path)
        self.md = read_model_description(str(self.fmu_path))
        self.unzipdir = str(extract(str(self.fmu_path), unzipdir=unzipdir))
        self.guid = self.md.guid
        self.model_identifier = self.md.coSimulation.modelIdentifier
        self.variables = {v.name: v for v in self.md.modelVariables}
        #: Output names in model-description order.
        self.outputs = [v.name for v in self.md.modelVariables if v.causality == "output"]
        self.inputs = [v.name for v in self.md.modelVariables if v.causality == "input"]
        self.parameters = [v.name for v in self.md.modelVariables if v.causality == "parameter"]

    def var(self, name: str):
        """The model variable called ``name`` (KeyError naming it if there is none)."""
        try:
            return self.variables[name]
        except KeyError:
            raise KeyError(f"{self.fmu_path.name} has no variable {name!r}") from None

    def vr(self, name: str) -> int:
        """The value reference of ``name``."""
        return self.var(name).valueReference


class Instance:
    """One Co-Simulation instance of an extracted :class:`Package`."""

    def __init__(
        self,
        package: Package,
        instance_name: str = "emlog",
        guid: str | None = None,
        logging_on: bool = True,
    ):
        self.package = package
        self.log: list[LogRecord] = []
        self._key = next(_KEYS)
        with _SINKS_LOCK:
            _SINKS[self._key] = self.log
        self.slave = FMU2Slave(
            guid=package.guid if guid is None else guid,
            unzipDirectory=package.unzipdir,
            modelIdentifier=package.model_identifier,
            instanceName=instance_name,
        )
        self._cb = _callbacks(self._key)
        try:
            self.slave.instantiate(callbacks=self._cb, loggingOn=logging_on)
        except Exception as e:  # fmpy raises a bare Exception when fmi2Instantiate gives NULL
            self.slave.freeLibrary()
            self._unregister()
            raise InstantiateError(f"fmi2Instantiate returned NULL ({e})", list(self.log)) from None
        self._closed = False
        p = package
        self._in_vr = (fmi2ValueReference * 7)(*[p.vr(n) for n in INPUT_REALS])
        self._in_val = (fmi2Real * 7)()
        self._valid_vr = (fmi2ValueReference * 1)(p.vr(INPUT_VALID))
        self._valid_val = (fmi2Boolean * 1)()
        real_out = [n for n in p.outputs if p.var(n).type == "Real"]
        int_out = [n for n in p.outputs if p.var(n).type == "Integer"]
        other = [n for n in p.outputs if n not in real_out and n not in int_out]
        if other:
            raise ValueError(f"outputs of unsupported type: {other}")
        index = {n: i for i, n in enumerate(p.outputs)}
        self._real_idx = np.array([index[n] for n in real_out], dtype=np.intp)
        self._int_idx = np.array([index[n] for n in int_out], dtype=np.intp)
        self._real_vr = (fmi2ValueReference * len(real_out))(*[p.vr(n) for n in real_out])
        self._real_val = (fmi2Real * len(real_out))()
        self._int_vr = (fmi2ValueReference * len(int_out))(*[p.vr(n) for n in int_out])
        self._int_val = (fmi2Integer * len(int_out))()
        self._real_np = np.ctypeslib.as_array(self._real_val)
        self._int_np = np.ctypeslib.as_array(self._int_val)

    # -- lifetime ------------------------------------------------------------------------

    def _unregister(self) -> None:
        with _SINKS_LOCK:
            _SINKS.pop(self._key, None)

    def close(self) -> None:
        """Frees the instance (fmi2FreeInstance) and unloads the library; idempotent."""
        if not getattr(self, "_closed", True):
            self._closed = True
            self.slave.freeInstance()
            self._unregister()

    def __enter__(self) -> Instance:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- set-up --------------------------------------------------------------------------

    def set_parameters(self, params: dict[str, float]) -> None:
        """Sets parameters by name (Real, Integer or Boolean variables)."""
        for name, value in params.items():
            v = self.package.var(name)
            if v.type == "Real":
                self.slave.setReal([v.valueReference], [float(value)])
            elif v.type == "Integer":
                self.slave.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.slave.setBoolean([v.valueReference], [bool(value)])
            else:
                raise ValueError(f"parameter {name} has unsupported type {v.type}")

    def initialize(self, params: dict[str, float] | None = None, start: float = 0.0, stop: float | None = None) -> None:
        """setupExperiment, parameters, enter and exit initialization mode."""
        self.slave.setupExperiment(startTime=start, stopTime=stop)
        if params:
            self.set_parameters(params)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    # -- stepping ------------------------------------------------------------------------

    def set_inputs(self, gyro: Sequence[float], accel: Sequence[float], log_speed: float, log_valid: bool) -> None:
        """Sets the 7 real inputs (rad/s, m/s², m/s) and ``log.valid``."""
        v = self._in_val
        v[0], v[1], v[2] = gyro[0], gyro[1], gyro[2]
        v[3], v[4], v[5] = accel[0], accel[1], accel[2]
        v[6] = log_speed
        self.slave.fmi2SetReal(self.slave.component, self._in_vr, 7, v)
        self._valid_val[0] = 1 if log_valid else 0
        self.slave.fmi2SetBoolean(self.slave.component, self._valid_vr, 1, self._valid_val)

    def set_input_row(self, row: Sequence[float]) -> None:
        """Sets the inputs from an ``inputs.csv`` row (:data:`INPUT_COLUMNS`)."""
        self.set_inputs(row[2:5], row[5:8], row[8], row[9] != 0.0)

    def do_step(self, t: float, h: float) -> None:
        """fmi2DoStep(t, h)."""
        self.slave.doStep(t, h)

    def outputs(self) -> np.ndarray:
        """Every output, in :attr:`Package.outputs` order, as float64 (integers exact)."""
        out = np.empty(len(self.package.outputs))
        self.outputs_into(out)
        return out

    def outputs_into(self, out: np.ndarray) -> None:
        """Fills ``out`` (length ``len(package.outputs)``) with every output."""
        c = self.slave.component
        self.slave.fmi2GetReal(c, self._real_vr, len(self._real_idx), self._real_val)
        out[self._real_idx] = self._real_np
        if len(self._int_idx):
            self.slave.fmi2GetInteger(c, self._int_vr, len(self._int_idx), self._int_val)
            out[self._int_idx] = self._int_np

    def output(self, name: str) -> float:
        """One output by name."""
        v = self.package.var(name)
        if v.type == "Integer":
            return float(self.slave.getInteger([v.valueReference])[0])
        return self.slave.getReal([v.valueReference])[0]

    # -- FMU state -----------------------------------------------------------------------

    def get_state(self):
        """fmi2GetFMUstate (a new state; free it with :meth:`free_state`)."""
        return self.slave.getFMUstate()

    def set_state(self, state) -> None:
        """fmi2SetFMUstate."""
        self.slave.setFMUstate(state)

    def free_state(self, state) -> None:
        """fmi2FreeFMUstate."""
        self.slave.freeFMUstate(state)

    def serialize(self, state) -> bytes:
        """fmi2SerializedFMUstateSize + fmi2SerializeFMUstate."""
        return self.slave.serializeFMUstate(state)

    def deserialize(self, blob: bytes):
        """fmi2DeSerializeFMUstate into a new state."""
        return self.slave.deSerializeFMUstate(blob)

    def snapshot(self) -> bytes:
        """The serialized current state (the state handle is freed again)."""
        st = self.get_state()
        try:
            return self.serialize(st)
        finally:
            self.free_state(st)

    # -- log -----------------------------------------------------------------------------

    def messages(self, min_status: int = 0) -> list[str]:
        """The logged messages with status >= ``min_status``."""
        return [r.message for r in self.log if r.status >= min_status]


# ---------------------------------------------------------------------------------------
# Scenario files.


def read_inputs(path: str | Path) -> np.ndarray:
    """An ``inputs.csv`` as an (n, 10) float64 array with columns :data:`INPUT_COLUMNS`."""
    path = Path(path)
    with path.open() as f:
        header = f.readline().strip()
    if header != ",".join(INPUT_COLUMNS):
        raise ValueError(f"{path}: header must be {','.join(INPUT_COLUMNS)}, not {header}")
    data = np.loadtxt(path, delimiter=",", skiprows=1, dtype=np.float64, ndmin=2)
    if data.shape[1] != len(INPUT_COLUMNS):
        raise ValueError(f"{path}: expected {len(INPUT_COLUMNS)} columns")
    return data


def read_table(path: str | Path) -> tuple[list[str], np.ndarray]:
    """A numeric CSV with a header line (truth.csv, a replay output): (names, data)."""
    path = Path(path)
    with path.open() as f:
        names = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, dtype=np.float64, ndmin=2)
    return names, data


def read_scenario(path: str | Path) -> dict:
    """A ``scenario.json`` (its "parameters" are the filter's configuration by dotted name)."""
    return json.loads(Path(path).read_text())


def run_inputs(inst: Instance, inputs: np.ndarray, record: bool = True) -> np.ndarray | None:
    """Runs every row of ``inputs`` through an initialized instance: per row, set the 8
    inputs and ``doStep(time, dt)``. Returns the (n, n_outputs) outputs after each step
    (``None`` if not ``record``)."""
    n_out = len(inst.package.outputs)
    out = np.empty((len(inputs), n_out)) if record else None
    set_row = inst.set_input_row
    step = inst.slave.doStep
    for i, row in enumerate(inputs.tolist()):
        set_row(row)
        step(row[0], row[1])
        if record:
            inst.outputs_into(out[i])
    return out


def estimation_percent(
    times: np.ndarray,
    outputs: np.ndarray,
    names: Sequence[str],
    sigma0: np.ndarray,
    at: Iterable[float] = (500.0, 1200.0),
) -> dict[str, dict[str, float]]:
    """100·(1 − σ(t)/σ(0)) of every :data:`SUMMARY_KEYS` quantity from the ``sigma.*``
    outputs, at the recorded time nearest each of ``at`` (rounded to 0.001 %, like the
    core's ``paper`` command)."""
    idx = {n: i for i, n in enumerate(names)}
    res: dict[str, dict[str, float]] = {}
    for t in at:
        if not (times[0] - 1.0 <= t <= times[-1] + 1.0):
            raise ValueError(f"the run covers {times[0]:g}..{times[-1]:g} s, not t = {t:g} s (use --duration >= 1200)")
        k = int(np.argmin(np.abs(times - t)))
        m = {}
        for key in SUMMARY_KEYS:
            j = idx[f"sigma.{key}"]
            pct = 100.0 * (1.0 - outputs[k, j] / sigma0[j])
            m[key] = round(pct * 1000.0) / 1000.0
        res[f"{t:g}"] = m
    return res


def paper_percent() -> dict[str, dict[str, float]]:
    """The paper's figures as a summary.json "paper" object."""
    res: dict[str, dict[str, float]] = {"500": {}, "1200": {}}
    for key, t, p in PAPER_PERCENT:
        res[str(t)][key] = p
    return res


def paper_table(summary: dict) -> str:
    """The table 'quantity / paper 500 / ours 500 / paper 1200 / ours 1200' of a summary."""

    def cell(src: str, t: str, k: str) -> str:
        v = summary.get(src, {}).get(t, {}).get(k)
        return "-" if v is None else f"{v:.1f}"

    lines = [
        "Estimation 100*(1 - sigma(t)/sigma(0)) [%], the paper's scenario through EmLogIns.fmu",
        f"{'quantity':<18} {'paper 500':>10} {'ours 500':>10} {'paper 1200':>10} {'ours 1200':>10}",
    ]
    for k in SUMMARY_KEYS:
        lines.append(
            f"{k:<18} {cell('paper', '500', k):>10} {cell('estimation_percent', '500', k):>10} "
            f"{cell('paper', '1200', k):>10} {cell('estimation_percent', '1200', k):>10}"
        )
    return "\n".join(lines) + "\n"
