"""Drives the FMI 3.0 EmLogIns.fmu (``target/fmu/fmi3/EmLogIns.fmu``) through fmpy's
``FMU3Slave``: the FMI 3.0 counterpart of :mod:`emlog_ins_tools.fmu`, with the same interface
where the two standards agree, so that :func:`emlog_ins_tools.fmu.run_inputs` runs an input
table through either.

* :class:`Package3` extracts an FMU and indexes its model description by variable name
  (inputs, parameters and outputs in model-description order; the independent variable
  ``time`` is none of them).
* :class:`Instance3` is one FMI 3.0 Co-Simulation instance with its own log
  (:attr:`Instance3.log`, :class:`emlog_ins_tools.fmu.LogRecord`; FMI 3.0's logger has no
  instance name, so it is the instance's). A failing call raises
  ``fmpy.fmi1.FMICallException`` (``.status`` is the fmi3Status); a NULL from
  ``fmi3InstantiateCoSimulation`` raises :class:`emlog_ins_tools.fmu.InstantiateError`.

Units are SI throughout, as in the FMU's interface.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi3 import (
    FMU3Slave,
    fmi3Boolean,
    fmi3Float64,
    fmi3Int32,
    fmi3LogMessageCallback,
    fmi3ValueReference,
)

from .fmu import TIME_COLUMNS, InstantiateError, LogRecord, _decode, row_layouts, without_fix

#: Where FMI 3.0 puts the Linux x86-64 binary.
PLATFORM_DIR = "x86_64-linux"


class Package3:
    """An extracted FMI 3.0 FMU and its model description, indexed by variable name."""

    def __init__(self, fmu_path: str | Path, unzipdir: str | Path | None = None):
        self.fmu_path = Path(fmu_path)
        self.md = read_model_description(str(self.fmu_path))
        if not self.md.fmiVersion.startswith("3."):
            raise ValueError(f"{self.fmu_path} is FMI {self.md.fmiVersion}, not FMI 3.0")
        self.unzipdir = str(extract(str(self.fmu_path), unzipdir=unzipdir))
        self.guid = self.md.instantiationToken
        self.model_identifier = self.md.coSimulation.modelIdentifier
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.outputs = [v.name for v in self.md.modelVariables if v.causality == "output"]
        self.inputs = [v.name for v in self.md.modelVariables if v.causality == "input"]
        self.parameters = [v.name for v in self.md.modelVariables if v.causality == "parameter"]
        self.independent = [v.name for v in self.md.modelVariables if v.causality == "independent"]
        self.real_inputs = [n for n in self.inputs if self.variables[n].type == "Float64"]
        self.boolean_inputs = [n for n in self.inputs if self.variables[n].type == "Boolean"]
        other = [n for n in self.inputs if n not in self.real_inputs and n not in self.boolean_inputs]
        if other:
            raise ValueError(f"inputs of unsupported type: {other}")
        self.input_columns = TIME_COLUMNS + tuple(self.inputs)
        self.input_columns_without_fix = without_fix(self.input_columns)

    def var(self, name: str):
        """The model variable called ``name``."""
        try:
            return self.variables[name]
        except KeyError:
            raise KeyError(f"{self.fmu_path.name} has no variable {name!r}") from None

    def vr(self, name: str) -> int:
        """The value reference of ``name``."""
        return self.var(name).valueReference


class Instance3:
    """One FMI 3.0 Co-Simulation instance of an extracted :class:`Package3`."""

    def __init__(
        self,
        package: Package3,
        instance_name: str = "emlog",
        guid: str | None = None,
        logging_on: bool = True,
        event_mode_used: bool = False,
    ):
        self.package = package
        self.instance_name = instance_name
        self.log: list[LogRecord] = []
        log = self.log

        def record(env, status, category, message):  # pragma: no cover - called from C
            log.append(LogRecord(instance_name, int(status), _decode(category), _decode(message)))

        self.slave = FMU3Slave(
            guid=package.guid if guid is None else guid,
            unzipDirectory=package.unzipdir,
            modelIdentifier=package.model_identifier,
            instanceName=instance_name,
        )
        try:
            self.slave.instantiate(loggingOn=logging_on, eventModeUsed=event_mode_used, logMessage=record)
        except Exception as e:  # fmpy raises a bare Exception when instantiation gives NULL
            self.slave.freeLibrary()
            raise InstantiateError(f"fmi3InstantiateCoSimulation returned NULL ({e})", list(self.log)) from None
        self._closed = False
        p = package
        self._layouts = row_layouts(p, fmi3Float64, fmi3Boolean, fmi3ValueReference)
        real_out = [n for n in p.outputs if p.var(n).type == "Float64"]
        int_out = [n for n in p.outputs if p.var(n).type == "Int32"]
        other = [n for n in p.outputs if n not in real_out and n not in int_out]
        if other:
            raise ValueError(f"outputs of unsupported type: {other}")
        index = {n: i for i, n in enumerate(p.outputs)}
        self._real_idx = np.array([index[n] for n in real_out], dtype=np.intp)
        self._int_idx = np.array([index[n] for n in int_out], dtype=np.intp)
        self._real_vr = (fmi3ValueReference * len(real_out))(*[p.vr(n) for n in real_out])
        self._real_val = (fmi3Float64 * len(real_out))()
        self._int_vr = (fmi3ValueReference * len(int_out))(*[p.vr(n) for n in int_out])
        self._int_val = (fmi3Int32 * len(int_out))()
        self._real_np = np.ctypeslib.as_array(self._real_val)
        self._int_np = np.ctypeslib.as_array(self._int_val)

    # -- lifetime ------------------------------------------------------------------------

    def close(self) -> None:
        """Frees the instance (fmi3FreeInstance) and unloads the library; idempotent."""
        if not getattr(self, "_closed", True):
            self._closed = True
            self.slave.freeInstance()

    def __enter__(self) -> Instance3:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- set-up --------------------------------------------------------------------------

    def set_parameters(self, params: dict[str, float]) -> None:
        """Sets parameters by name (Float64, Int32 or Boolean variables)."""
        for name, value in params.items():
            v = self.package.var(name)
            if v.type == "Float64":
                self.slave.setFloat64([v.valueReference], [float(value)])
            elif v.type == "Int32":
                self.slave.setInt32([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.slave.setBoolean([v.valueReference], [bool(value)])
            else:
                raise ValueError(f"parameter {name} has unsupported type {v.type}")

    def initialize(self, params: dict[str, float] | None = None, start: float = 0.0, stop: float | None = None) -> None:
        """Parameters, then enter (with the experiment's times) and exit Initialization Mode."""
        if params:
            self.set_parameters(params)
        self.slave.enterInitializationMode(startTime=start, stopTime=stop)
        self.slave.exitInitializationMode()

    # -- stepping ------------------------------------------------------------------------

    def set_input_row(self, row: Sequence[float]) -> None:
        """Sets the inputs from an ``inputs.csv`` row, with or without the fix columns (a
        Boolean is true when its column is not 0)."""
        lay = self._layouts.get(len(row))
        if lay is None:
            raise ValueError(f"an inputs row of {len(row)} columns matches no input layout ({sorted(self._layouts)})")
        c = self.slave.component
        v = lay.real_val
        v[:] = lay.real_cols(row)
        self.slave.fmi3SetFloat64(c, lay.real_vr, len(v), v, len(v))
        b = lay.bool_val
        for k, i in enumerate(lay.bool_cols):
            b[k] = row[i] != 0.0
        self.slave.fmi3SetBoolean(c, lay.bool_vr, len(b), b, len(b))

    def do_step(self, t: float, h: float) -> tuple[bool, bool, bool, float]:
        """fmi3DoStep(t, h): (eventHandlingNeeded, terminateSimulation, earlyReturn,
        lastSuccessfulTime)."""
        return self.slave.doStep(t, h)

    def outputs(self) -> np.ndarray:
        """Every output, in :attr:`Package3.outputs` order, as float64 (integers exact)."""
        out = np.empty(len(self.package.outputs))
        self.outputs_into(out)
        return out

    def outputs_into(self, out: np.ndarray) -> None:
        """Fills ``out`` with every output."""
        c = self.slave.component
        n = len(self._real_idx)
        self.slave.fmi3GetFloat64(c, self._real_vr, n, self._real_val, n)
        out[self._real_idx] = self._real_np
        if len(self._int_idx):
            m = len(self._int_idx)
            self.slave.fmi3GetInt32(c, self._int_vr, m, self._int_val, m)
            out[self._int_idx] = self._int_np

    def time(self) -> float:
        """The independent variable ``time`` (the current communication point)."""
        return self.slave.getFloat64([self.package.vr(self.package.independent[0])])[0]

    # -- FMU state -----------------------------------------------------------------------

    def get_state(self):
        """fmi3GetFMUState (a new state; free it with :meth:`free_state`)."""
        return self.slave.getFMUState()

    def set_state(self, state) -> None:
        """fmi3SetFMUState."""
        self.slave.setFMUState(state)

    def free_state(self, state) -> None:
        """fmi3FreeFMUState."""
        self.slave.freeFMUState(state)

    def serialize(self, state) -> bytes:
        """fmi3SerializedFMUStateSize + fmi3SerializeFMUState."""
        return self.slave.serializeFMUState(state)

    def deserialize(self, blob: bytes):
        """fmi3DeserializeFMUState into a new state."""
        return self.slave.deserializeFMUState(blob)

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


__all__ = ["PLATFORM_DIR", "Instance3", "Package3"]
