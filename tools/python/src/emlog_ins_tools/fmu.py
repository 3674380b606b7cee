"""Drives EmLogIns.fmu through fmpy: the one Python wrapper of the FMU, used by
:mod:`emlog_ins_tools.paper_run` (the paper run), the fmpy bench and ``tests/python``.

* :class:`Package` extracts an FMU and indexes its model description (value references,
  types, causalities) by variable name; its inputs and outputs, in model-description order,
  are the only variable names this module knows.
* :class:`Instance` is one FMI 2.0 Co-Simulation instance (``fmpy.fmi2.FMU2Slave``) with its
  own log: every message the FMU logs is kept in :attr:`Instance.log` (see :class:`LogRecord`).
  A failing FMI call raises ``fmpy.fmi1.FMICallException`` (``.status`` is the fmi2Status);
  a NULL from ``fmi2Instantiate`` raises :class:`InstantiateError`.
* :func:`read_inputs` / :func:`read_scenario` read what ``emlog-ins-tools simulate`` writes
  (an ``inputs.csv`` has the columns ``time``, ``dt`` and every input of the FMU, in
  model-description order: :attr:`Package.input_columns`); :func:`run_inputs` runs a whole
  input table through an instance.

Units are SI throughout (rad, rad/s, m/s, m/s²), as in the FMU's interface.
"""

from __future__ import annotations

import ctypes
import itertools
import json
import operator
import sys
import threading
from collections.abc import Sequence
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

from . import model_description

#: The first two columns of an ``inputs.csv``: the step's start time and its length [s]; the
#: FMU's inputs follow.
TIME_COLUMNS = ("time", "dt")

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
        #: Real and Boolean inputs in model-description order.
        self.real_inputs = [n for n in self.inputs if self.variables[n].type == "Real"]
        self.boolean_inputs = [n for n in self.inputs if self.variables[n].type == "Boolean"]
        other = [n for n in self.inputs if n not in self.real_inputs and n not in self.boolean_inputs]
        if other:
            raise ValueError(f"inputs of unsupported type: {other}")
        #: The columns of an ``inputs.csv`` for this FMU.
        self.input_columns = TIME_COLUMNS + tuple(self.inputs)
        #: Units, display units and descriptions (:mod:`emlog_ins_tools.model_description`).
        self.description = model_description.read(self.fmu_path)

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
        n_real, n_bool = len(p.real_inputs), len(p.boolean_inputs)
        self._in_vr = (fmi2ValueReference * n_real)(*[p.vr(n) for n in p.real_inputs])
        self._in_val = (fmi2Real * n_real)()
        self._bool_vr = (fmi2ValueReference * n_bool)(*[p.vr(n) for n in p.boolean_inputs])
        self._bool_val = (fmi2Boolean * n_bool)()
        # inputs.csv columns of the Real and of the Boolean inputs.
        col = {n: len(TIME_COLUMNS) + i for i, n in enumerate(p.inputs)}
        self._real_cols = _getter([col[n] for n in p.real_inputs])
        self._bool_cols = [col[n] for n in p.boolean_inputs]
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

    def set_inputs(self, reals: Sequence[float], booleans: Sequence[bool]) -> None:
        """Sets the Real inputs (:attr:`Package.real_inputs` order, SI) and the Boolean ones
        (:attr:`Package.boolean_inputs` order)."""
        self._in_val[:] = reals
        self.slave.fmi2SetReal(self.slave.component, self._in_vr, len(self._in_val), self._in_val)
        self._bool_val[:] = [1 if b else 0 for b in booleans]
        self.slave.fmi2SetBoolean(self.slave.component, self._bool_vr, len(self._bool_val), self._bool_val)

    def set_input_row(self, row: Sequence[float]) -> None:
        """Sets the inputs from an ``inputs.csv`` row (:attr:`Package.input_columns`; a
        Boolean is true when its column is not 0)."""
        c = self.slave.component
        v = self._in_val
        v[:] = self._real_cols(row)
        self.slave.fmi2SetReal(c, self._in_vr, len(v), v)
        b = self._bool_val
        for k, i in enumerate(self._bool_cols):
            b[k] = 1 if row[i] != 0.0 else 0
        self.slave.fmi2SetBoolean(c, self._bool_vr, len(b), b)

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


def _getter(idx: list[int]):
    """``row -> (row[i] for i in idx)``, as a tuple (also for one index or none)."""
    if len(idx) >= 2:
        return operator.itemgetter(*idx)
    return lambda row: tuple(row[i] for i in idx)


# ---------------------------------------------------------------------------------------
# Scenario files.


def read_inputs(path: str | Path, columns: Sequence[str] | None = None) -> np.ndarray:
    """An ``inputs.csv`` as an (n, k) float64 array. Its header must be ``columns`` when
    given (an FMU's :attr:`Package.input_columns`); it must start with :data:`TIME_COLUMNS`
    in any case."""
    path = Path(path)
    with path.open() as f:
        header = f.readline().strip().split(",")
    if columns is not None and header != list(columns):
        raise ValueError(f"{path}: header must be {','.join(columns)}, not {','.join(header)}")
    if tuple(header[: len(TIME_COLUMNS)]) != TIME_COLUMNS:
        raise ValueError(f"{path}: header must start with {','.join(TIME_COLUMNS)}, not {','.join(header)}")
    data = np.loadtxt(path, delimiter=",", skiprows=1, dtype=np.float64, ndmin=2)
    if data.shape[1] != len(header):
        raise ValueError(f"{path}: expected {len(header)} columns")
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
    """Runs every row of ``inputs`` through an initialized instance: per row, set the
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
