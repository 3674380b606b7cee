"""The input table of ``fmpy.simulate_fmu`` for the EmLogIns FMU, built the right way.

Two things make a hand-written table slow or wrong under fmpy:

* a structured array with a Boolean column (``log.valid``, ``fix.valid``, one byte) packed
  after the float64 columns leaves the later fields unaligned, and fmpy's input lookup on an
  unaligned ``time`` field is much slower (quadratic in the length of the run); an aligned
  dtype (``np.dtype(fields, align=True)``) avoids it;
* for Co-Simulation ``simulate_fmu`` ignores ``step_size``: the communication step is
  ``output_interval``, which by default is the DefaultExperiment's step doubled until the run
  has at most 1000 steps (1.28 s for a 1200 s run). The FMU holds each IMU sample over the
  whole step, so pass ``output_interval`` = the IMU period (:func:`imu_period`).

Usage::

    import numpy as np, fmpy
    from emlog_ins_tools.fmpy_input import input_table, imu_period

    table = input_table(t, {"imu.gyro_x": wx, ..., "log.speed": v, "log.valid": ok})
    dt = imu_period(t)
    result = fmpy.simulate_fmu("EmLogIns.fmu", start_time=t[0], stop_time=t[-1] + dt,
                               output_interval=dt, input=table, output=["nav.heading"])
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

#: The FMU's Boolean inputs: a column of one of these names becomes a Boolean field (true
#: where the value is not 0); every other column a float64 field.
BOOLEAN_INPUTS = ("log.valid", "fix.valid", "log.lateral_valid")


def input_table(time: ArrayLike, columns: Mapping[str, ArrayLike], booleans=BOOLEAN_INPUTS) -> np.ndarray:
    """The structured array for ``simulate_fmu(..., input=...)``: a float64 ``time`` field
    followed by one field per column (in ``columns``' order), the Boolean inputs ``booleans``
    as ``np.bool_`` and the others as float64, in an aligned dtype.

    ``time`` must be one-dimensional, finite and strictly increasing; every column must have
    its length. Values are not checked otherwise (a NaN ``log.speed`` with ``log.valid`` false
    is a usual "no reading")."""
    t = np.asarray(time, dtype=np.float64)
    if t.ndim != 1 or len(t) == 0:
        raise ValueError("time must be a non-empty one-dimensional array")
    if not np.isfinite(t).all():
        raise ValueError("time must be finite")
    if len(t) > 1 and not (np.diff(t) > 0).all():
        raise ValueError("time must be strictly increasing")
    if "time" in columns:
        raise ValueError("'time' is given separately, not as a column")
    fields = [("time", np.float64)]
    values = {}
    for name, col in columns.items():
        a = np.asarray(col)
        if a.shape != t.shape:
            raise ValueError(f"column {name!r} has shape {a.shape}, time has {t.shape}")
        if name in booleans:
            fields.append((name, np.bool_))
            values[name] = a != 0
        else:
            fields.append((name, np.float64))
            values[name] = a.astype(np.float64)
    table = np.zeros(len(t), dtype=np.dtype(fields, align=True))
    table["time"] = t
    for name, a in values.items():
        table[name] = a
    return table


def imu_period(time: ArrayLike) -> float:
    """The IMU's sample period of the sample times ``time`` (the median spacing), the
    ``output_interval`` to give ``simulate_fmu``."""
    t = np.asarray(time, dtype=np.float64)
    if t.ndim != 1 or len(t) < 2:
        raise ValueError("at least two sample times are needed")
    dt = float(np.median(np.diff(t)))
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError("the sample times are not increasing")
    return dt
