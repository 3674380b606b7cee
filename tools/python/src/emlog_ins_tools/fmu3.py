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

from pathlib import Path

from fmpy.fmi3 import (
    FMU3Slave,
    fmi3Boolean,
    fmi3Float64,
    fmi3Int32,
    fmi3ValueReference,
)

from .fmu import Fmi, InstanceBase, LogRecord, PackageBase, _decode

#: Where FMI 3.0 puts the Linux x86-64 binary.
PLATFORM_DIR = "x86_64-linux"

FMI3 = Fmi(
    real="Float64",
    integer="Int32",
    c_real=fmi3Float64,
    c_integer=fmi3Int32,
    c_boolean=fmi3Boolean,
    c_vr=fmi3ValueReference,
    slave=FMU3Slave,
    instantiate="fmi3InstantiateCoSimulation",
    get_state="getFMUState",
    set_state="setFMUState",
    free_state="freeFMUState",
    serialize="serializeFMUState",
    deserialize="deserializeFMUState",
)


class Package3(PackageBase):
    """An extracted FMI 3.0 FMU and its model description, indexed by variable name."""

    fmi = FMI3

    def __init__(self, fmu_path: str | Path, unzipdir: str | Path | None = None):
        super().__init__(fmu_path, unzipdir)
        self.independent = self._names("independent")

    def _check_version(self) -> None:
        if not self.md.fmiVersion.startswith("3."):
            raise ValueError(f"{self.fmu_path} is FMI {self.md.fmiVersion}, not FMI 3.0")

    def _token(self) -> str:
        return self.md.instantiationToken


class Instance3(InstanceBase):
    """One FMI 3.0 Co-Simulation instance of an extracted :class:`Package3`."""

    fmi = FMI3

    def __init__(
        self,
        package: Package3,
        instance_name: str = "emlog",
        guid: str | None = None,
        logging_on: bool = True,
        event_mode_used: bool = False,
    ):
        super().__init__(package, instance_name, guid, logging_on=logging_on, event_mode_used=event_mode_used)

    def _instantiate(self, logging_on: bool, event_mode_used: bool) -> None:
        log, instance_name = self.log, self.instance_name

        def record(env, status, category, message):  # pragma: no cover - called from C
            log.append(LogRecord(instance_name, int(status), _decode(category), _decode(message)))

        self.slave.instantiate(loggingOn=logging_on, eventModeUsed=event_mode_used, logMessage=record)

    def _set_reals(self, c, vr, values) -> None:
        self.slave.fmi3SetFloat64(c, vr, len(values), values, len(values))

    def _set_booleans(self, c, vr, values) -> None:
        self.slave.fmi3SetBoolean(c, vr, len(values), values, len(values))

    def _get_reals(self, c, vr, values) -> None:
        self.slave.fmi3GetFloat64(c, vr, len(values), values, len(values))

    def _get_integers(self, c, vr, values) -> None:
        self.slave.fmi3GetInt32(c, vr, len(values), values, len(values))

    def _get_booleans(self, c, vr, values) -> None:
        self.slave.fmi3GetBoolean(c, vr, len(values), values, len(values))

    def initialize(self, params: dict[str, float] | None = None, start: float = 0.0, stop: float | None = None) -> None:
        """Parameters, then enter (with the experiment's times) and exit Initialization Mode."""
        if params:
            self.set_parameters(params)
        self.slave.enterInitializationMode(startTime=start, stopTime=stop)
        self.slave.exitInitializationMode()

    def do_step(self, t: float, h: float) -> tuple[bool, bool, bool, float]:
        """fmi3DoStep(t, h): (eventHandlingNeeded, terminateSimulation, earlyReturn,
        lastSuccessfulTime)."""
        return self.slave.doStep(t, h)

    def time(self) -> float:
        """The independent variable ``time`` (the current communication point)."""
        return self.slave.getFloat64([self.package.vr(self.package.independent[0])])[0]


__all__ = ["PLATFORM_DIR", "Instance3", "Package3"]
