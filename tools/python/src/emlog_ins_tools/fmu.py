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
  model-description order: :attr:`Package.input_columns`; or, without position fixes,
  without the ``fix.*`` ones: :attr:`Package.input_columns_without_fix`);
  :func:`run_inputs` runs a whole input table through an instance (a table without the fix
  columns leaves the fix inputs at their start values: ``fix.valid`` false, no fix).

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

#: The prefix of the position fix's inputs (``fix.latitude``, ``fix.longitude``,
#: ``fix.sigma``, ``fix.valid``), which an ``inputs.csv`` without fixes omits.
FIX_PREFIX = "fix."

FMI2_STATUS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")


def without_fix(names: Sequence[str]) -> tuple[str, ...]:
    """``names`` without the position fix's inputs (:data:`FIX_PREFIX`)."""
    return tuple(n for n in names if not n.startswith(FIX_PREFIX))


def accepted_headers(columns: Sequence[str]) -> tuple[tuple[str, ...], ...]:
    """The ``inputs.csv`` headers an FMU with input columns ``columns`` runs: all of them,
    or all but the position fix's."""
    full = tuple(columns)
    return (full, without_fix(full)) if without_fix(full) != full else (full,)


class RowLayout:
    """How a row of an ``inputs.csv`` with the input columns ``inputs`` (after
    :data:`TIME_COLUMNS`) maps onto the FMU's Real and Boolean inputs: their value references,
    the ctypes arrays a setter fills, and the row's columns. ``real``, ``boolean`` and ``vr``
    are the version's ctypes types."""

    def __init__(self, package, inputs: Sequence[str], real, boolean, vr):
        col = {n: len(TIME_COLUMNS) + i for i, n in enumerate(inputs)}
        reals = [n for n in package.real_inputs if n in col]
        bools = [n for n in package.boolean_inputs if n in col]
        #: The row's length.
        self.width = len(TIME_COLUMNS) + len(inputs)
        self.real_vr = (vr * len(reals))(*[package.vr(n) for n in reals])
        self.real_val = (real * len(reals))()
        self.real_cols = _getter([col[n] for n in reals])
        self.bool_vr = (vr * len(bools))(*[package.vr(n) for n in bools])
        self.bool_val = (boolean * len(bools))()
        self.bool_cols = [col[n] for n in bools]


def row_layouts(package, real, boolean, vr) -> dict[int, RowLayout]:
    """The :class:`RowLayout` of every accepted header (:func:`accepted_headers`), by row
    length."""
    headers = accepted_headers(package.input_columns)
    layouts = [RowLayout(package, h[len(TIME_COLUMNS) :], real, boolean, vr) for h in headers]
    return {lay.width: lay for lay in layouts}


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
# What FMI 2.0 and FMI 3.0 tell apart for this wrapper, and the package and instance classes
# both versions share (:class:`Package` and :class:`Instance` here, ``Package3`` and
# ``Instance3`` in :mod:`emlog_ins_tools.fmu3`).


@dataclass(frozen=True)
class Fmi:
    """One FMI version as this wrapper sees it: its type names for the FMU's Real and Integer
    variables, the ctypes types of a value and a value reference, fmpy's slave class, the C
    function that instantiates, and the names of fmpy's FMU state calls."""

    real: str
    integer: str
    c_real: type
    c_integer: type
    c_boolean: type
    c_vr: type
    slave: type
    instantiate: str
    get_state: str
    set_state: str
    free_state: str
    serialize: str
    deserialize: str


FMI2 = Fmi(
    real="Real",
    integer="Integer",
    c_real=fmi2Real,
    c_integer=fmi2Integer,
    c_boolean=fmi2Boolean,
    c_vr=fmi2ValueReference,
    slave=FMU2Slave,
    instantiate="fmi2Instantiate",
    get_state="getFMUstate",
    set_state="setFMUstate",
    free_state="freeFMUstate",
    serialize="serializeFMUstate",
    deserialize="deSerializeFMUstate",
)


class PackageBase:
    """An extracted FMU and its model description, indexed by variable name (for the FMI
    version :attr:`fmi`)."""

    fmi: Fmi

    def __init__(self, fmu_path: str | Path, unzipdir: str | Path | None = None):
        self.fmu_path = Path(fmu_path)
        self.md = read_model_description(str(self.fmu_path))
        self._check_version()
        self.unzipdir = str(extract(str(self.fmu_path), unzipdir=unzipdir))
        self.guid = self._token()
        self.model_identifier = self.md.coSimulation.modelIdentifier
        self.variables = {v.name: v for v in self.md.modelVariables}
        #: Output names in model-description order.
        self.outputs = self._names("output")
        self.inputs = self._names("input")
        self.parameters = self._names("parameter")
        #: Real and Boolean inputs in model-description order.
        self.real_inputs = [n for n in self.inputs if self.variables[n].type == self.fmi.real]
        self.boolean_inputs = [n for n in self.inputs if self.variables[n].type == "Boolean"]
        other = [n for n in self.inputs if n not in self.real_inputs and n not in self.boolean_inputs]
        if other:
            raise ValueError(f"inputs of unsupported type: {other}")
        #: The columns of an ``inputs.csv`` for this FMU: every input (the table of inputs
        #: that ``emlog-ins-tools simulate`` writes, in model-description order).
        self.input_columns = TIME_COLUMNS + tuple(self.inputs)
        #: The columns of an ``inputs.csv`` without position fixes.
        self.input_columns_without_fix = without_fix(self.input_columns)

    def _check_version(self) -> None:
        """Raises ValueError if :attr:`md` is not of this version (no check by default)."""

    def _token(self) -> str:
        """The token an instance is instantiated with (the GUID)."""
        return self.md.guid

    def _names(self, causality: str) -> list[str]:
        return [v.name for v in self.md.modelVariables if v.causality == causality]

    def var(self, name: str):
        """The model variable called ``name`` (KeyError naming it if there is none)."""
        try:
            return self.variables[name]
        except KeyError:
            raise KeyError(f"{self.fmu_path.name} has no variable {name!r}") from None

    def vr(self, name: str) -> int:
        """The value reference of ``name``."""
        return self.var(name).valueReference


class Package(PackageBase):
    """An extracted FMI 2.0 FMU and its model description, indexed by variable name."""

    fmi = FMI2

    def __init__(self, fmu_path: str | Path, unzipdir: str | Path | None = None):
        super().__init__(fmu_path, unzipdir)
        #: Units, display units and descriptions (:mod:`emlog_ins_tools.model_description`).
        self.description = model_description.read(self.fmu_path)


class InstanceBase:
    """One Co-Simulation instance of an extracted package of the FMI version :attr:`fmi`,
    with its own log. A subclass instantiates (:meth:`_instantiate`) and makes the raw
    get and set calls (:meth:`_set_reals` and the like), whose signatures differ."""

    fmi: Fmi

    def __init__(self, package: PackageBase, instance_name: str, guid: str | None, **instantiate):
        self.package = package
        self.instance_name = instance_name
        self.log: list[LogRecord] = []
        v = self.fmi
        self.slave = v.slave(
            guid=package.guid if guid is None else guid,
            unzipDirectory=package.unzipdir,
            modelIdentifier=package.model_identifier,
            instanceName=instance_name,
        )
        try:
            self._instantiate(**instantiate)
        except Exception as e:  # fmpy raises a bare Exception when instantiation gives NULL
            self.slave.freeLibrary()
            self._unregister()
            raise InstantiateError(f"{v.instantiate} returned NULL ({e})", list(self.log)) from None
        self._closed = False
        p = package
        # The inputs.csv layouts (with and without the fix columns), by row length.
        self._layouts = row_layouts(p, v.c_real, v.c_boolean, v.c_vr)
        real_out = [n for n in p.outputs if p.var(n).type == v.real]
        int_out = [n for n in p.outputs if p.var(n).type == v.integer]
        bool_out = [n for n in p.outputs if p.var(n).type == "Boolean"]
        other = [n for n in p.outputs if n not in real_out and n not in int_out and n not in bool_out]
        if other:
            raise ValueError(f"outputs of unsupported type: {other}")
        index = {n: i for i, n in enumerate(p.outputs)}
        self._real_idx = np.array([index[n] for n in real_out], dtype=np.intp)
        self._int_idx = np.array([index[n] for n in int_out], dtype=np.intp)
        self._bool_idx = np.array([index[n] for n in bool_out], dtype=np.intp)
        self._real_vr = (v.c_vr * len(real_out))(*[p.vr(n) for n in real_out])
        self._real_val = (v.c_real * len(real_out))()
        self._int_vr = (v.c_vr * len(int_out))(*[p.vr(n) for n in int_out])
        self._int_val = (v.c_integer * len(int_out))()
        self._bool_vr = (v.c_vr * len(bool_out))(*[p.vr(n) for n in bool_out])
        self._bool_val = (v.c_boolean * len(bool_out))()
        self._real_np = np.ctypeslib.as_array(self._real_val)
        self._int_np = np.ctypeslib.as_array(self._int_val)
        self._bool_np = np.ctypeslib.as_array(self._bool_val)

    # -- what the versions do differently --------------------------------------------------

    def _instantiate(self, **kw) -> None:
        raise NotImplementedError

    def _unregister(self) -> None:
        """Forgets the instance's log routing (none by default)."""

    def _set_reals(self, c, vr, values) -> None:
        raise NotImplementedError

    def _set_booleans(self, c, vr, values) -> None:
        raise NotImplementedError

    def _get_reals(self, c, vr, values) -> None:
        raise NotImplementedError

    def _get_integers(self, c, vr, values) -> None:
        raise NotImplementedError

    def _get_booleans(self, c, vr, values) -> None:
        raise NotImplementedError

    # -- lifetime ------------------------------------------------------------------------

    def close(self) -> None:
        """Frees the instance (fmi2FreeInstance, fmi3FreeInstance) and unloads the library;
        idempotent."""
        if not getattr(self, "_closed", True):
            self._closed = True
            self.slave.freeInstance()
            self._unregister()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- set-up --------------------------------------------------------------------------

    def set_parameters(self, params: dict[str, float]) -> None:
        """Sets parameters by name (Real, Integer or Boolean variables: in FMI 3.0 Float64,
        Int32 or Boolean)."""
        convert = {self.fmi.real: float, self.fmi.integer: int, "Boolean": bool}
        for name, value in params.items():
            v = self.package.var(name)
            if v.type not in convert:
                raise ValueError(f"parameter {name} has unsupported type {v.type}")
            getattr(self.slave, f"set{v.type}")([v.valueReference], [convert[v.type](value)])

    # -- stepping ------------------------------------------------------------------------

    def set_input_row(self, row: Sequence[float]) -> None:
        """Sets the inputs from an ``inputs.csv`` row (:attr:`Package.input_columns`, or
        :attr:`Package.input_columns_without_fix`, which leaves the fix inputs as they are; a
        Boolean is true when its column is not 0)."""
        lay = self._layouts.get(len(row))
        if lay is None:
            raise ValueError(f"an inputs row of {len(row)} columns matches no input layout ({sorted(self._layouts)})")
        c = self.slave.component
        v = lay.real_val
        v[:] = lay.real_cols(row)
        self._set_reals(c, lay.real_vr, v)
        b = lay.bool_val
        for k, i in enumerate(lay.bool_cols):
            b[k] = 1 if row[i] != 0.0 else 0
        self._set_booleans(c, lay.bool_vr, b)

    def outputs(self) -> np.ndarray:
        """Every output, in :attr:`Package.outputs` order, as float64 (integers exact)."""
        out = np.empty(len(self.package.outputs))
        self.outputs_into(out)
        return out

    def outputs_into(self, out: np.ndarray) -> None:
        """Fills ``out`` (length ``len(package.outputs)``) with every output (an Integer as
        its value, a Boolean as 0.0 or 1.0)."""
        c = self.slave.component
        self._get_reals(c, self._real_vr, self._real_val)
        out[self._real_idx] = self._real_np
        if len(self._int_idx):
            self._get_integers(c, self._int_vr, self._int_val)
            out[self._int_idx] = self._int_np
        if len(self._bool_idx):
            self._get_booleans(c, self._bool_vr, self._bool_val)
            out[self._bool_idx] = self._bool_np != 0

    # -- FMU state -----------------------------------------------------------------------

    def get_state(self):
        """fmi2GetFMUstate, fmi3GetFMUState (a new state; free it with :meth:`free_state`)."""
        return getattr(self.slave, self.fmi.get_state)()

    def set_state(self, state) -> None:
        """fmi2SetFMUstate, fmi3SetFMUState."""
        getattr(self.slave, self.fmi.set_state)(state)

    def free_state(self, state) -> None:
        """fmi2FreeFMUstate, fmi3FreeFMUState."""
        getattr(self.slave, self.fmi.free_state)(state)

    def serialize(self, state) -> bytes:
        """The serialized FMU state size, then the state serialized."""
        return getattr(self.slave, self.fmi.serialize)(state)

    def deserialize(self, blob: bytes):
        """fmi2DeSerializeFMUstate, fmi3DeserializeFMUState into a new state."""
        return getattr(self.slave, self.fmi.deserialize)(blob)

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


class Instance(InstanceBase):
    """One FMI 2.0 Co-Simulation instance of an extracted :class:`Package`."""

    fmi = FMI2

    def __init__(
        self,
        package: Package,
        instance_name: str = "emlog",
        guid: str | None = None,
        logging_on: bool = True,
    ):
        super().__init__(package, instance_name, guid, logging_on=logging_on)
        self._by_reals = {len(lay.real_vr): lay for lay in self._layouts.values()}

    def _instantiate(self, logging_on: bool) -> None:
        self._key = next(_KEYS)
        with _SINKS_LOCK:
            _SINKS[self._key] = self.log
        self._cb = _callbacks(self._key)
        self.slave.instantiate(callbacks=self._cb, loggingOn=logging_on)

    def _unregister(self) -> None:
        with _SINKS_LOCK:
            _SINKS.pop(self._key, None)

    def _set_reals(self, c, vr, values) -> None:
        self.slave.fmi2SetReal(c, vr, len(values), values)

    def _set_booleans(self, c, vr, values) -> None:
        self.slave.fmi2SetBoolean(c, vr, len(values), values)

    def _get_reals(self, c, vr, values) -> None:
        self.slave.fmi2GetReal(c, vr, len(values), values)

    def _get_integers(self, c, vr, values) -> None:
        self.slave.fmi2GetInteger(c, vr, len(values), values)

    def _get_booleans(self, c, vr, values) -> None:
        self.slave.fmi2GetBoolean(c, vr, len(values), values)

    def initialize(self, params: dict[str, float] | None = None, start: float = 0.0, stop: float | None = None) -> None:
        """setupExperiment, parameters, enter and exit initialization mode."""
        self.slave.setupExperiment(startTime=start, stopTime=stop)
        if params:
            self.set_parameters(params)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def set_inputs(self, reals: Sequence[float], booleans: Sequence[bool]) -> None:
        """Sets the Real inputs (:attr:`Package.real_inputs` order, SI) and the Boolean ones
        (:attr:`Package.boolean_inputs` order): all of them, or all but the fix's."""
        lay = self._by_reals.get(len(reals))
        if lay is None or len(booleans) != len(lay.bool_vr):
            raise ValueError(f"{len(reals)} Real and {len(booleans)} Boolean inputs match no input layout")
        lay.real_val[:] = reals
        self._set_reals(self.slave.component, lay.real_vr, lay.real_val)
        lay.bool_val[:] = [1 if b else 0 for b in booleans]
        self._set_booleans(self.slave.component, lay.bool_vr, lay.bool_val)

    def do_step(self, t: float, h: float) -> None:
        """fmi2DoStep(t, h)."""
        self.slave.doStep(t, h)

    def output(self, name: str) -> float:
        """One output by name."""
        v = self.package.var(name)
        if v.type == "Integer":
            return float(self.slave.getInteger([v.valueReference])[0])
        if v.type == "Boolean":
            return float(bool(self.slave.getBoolean([v.valueReference])[0]))
        return self.slave.getReal([v.valueReference])[0]


def _getter(idx: list[int]):
    """``row -> (row[i] for i in idx)``, as a tuple (also for one index or none)."""
    if len(idx) >= 2:
        return operator.itemgetter(*idx)
    return lambda row: tuple(row[i] for i in idx)


# ---------------------------------------------------------------------------------------
# Scenario files.


def read_inputs(path: str | Path, columns: Sequence[str] | None = None) -> np.ndarray:
    """An ``inputs.csv`` as an (n, k) float64 array. Its header must be ``columns`` when
    given (an FMU's :attr:`Package.input_columns`), or ``columns`` without the position
    fix's (:func:`without_fix`); it must start with :data:`TIME_COLUMNS` in any case."""
    path = Path(path)
    with path.open() as f:
        header = f.readline().strip().split(",")
    if columns is not None and tuple(header) not in accepted_headers(columns):
        raise ValueError(
            f"{path}: header must be {','.join(columns)} (or without the {FIX_PREFIX}* columns), not {','.join(header)}"
        )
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
