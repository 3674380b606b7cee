"""The FMU under fmpy's own co-simulation master (``fmpy.simulate_fmu``), as a user of the
FMU would run it: validation, start values, input table, default logging."""

from __future__ import annotations

import numpy as np
from emlog_ins_tools.fmu import TIME_COLUMNS, without_fix
from fmpy import simulate_fmu


def test_simulate_fmu_runs_the_scenario(fmu_path, package, short_scenario):
    sc = short_scenario
    n = 3000  # 60 s
    rows = sc.inputs[:n]
    # The table's inputs: a log-only scenario has no fix columns (the fix inputs keep their
    # start values: fix.valid false).
    names = without_fix(package.inputs)
    dtype = [("time", np.float64)] + [
        (name, np.bool_ if package.var(name).type == "Boolean" else np.float64) for name in names
    ]
    signals = np.zeros(n, dtype=dtype)
    signals["time"] = rows[:, 0]
    for k, name in enumerate(names):
        col = rows[:, len(TIME_COLUMNS) + k]
        signals[name] = col != 0.0 if package.var(name).type == "Boolean" else col
    messages = []

    def logger(component, instance_name, status, category, message):
        messages.append((status, message.decode()))

    result = simulate_fmu(
        str(fmu_path),
        validate=True,
        start_time=0.0,
        stop_time=float(rows[-1, 0] + rows[-1, 1]),
        step_size=0.02,
        output_interval=0.02,
        start_values=sc.params,
        input=signals,
        output=package.outputs,
        logger=logger,
    )
    assert not [m for s, m in messages if s >= 3], messages
    assert len(result) == n + 1  # t = 0 and after every step
    out = np.column_stack([result[name].astype(np.float64) for name in package.outputs])[1:]
    assert np.isfinite(out).all()
    ref = sc.ref_outputs(package.outputs)[:n]
    # fmpy samples the input table at its own communication points (start + k·h), which
    # differ from the table's times by rounding, so compare to a column scale, not bits.
    scale = np.max(np.abs(ref), axis=0) + 1e-300
    err = np.max(np.abs(out - ref), axis=0) / scale
    worst = int(np.argmax(err))
    assert err[worst] < 1e-6, f"{package.outputs[worst]} differs from the core's run by {err[worst]:.3g} of its scale"
    assert result["kf.updates"][-1] == ref[-1, package.outputs.index("kf.updates")] > 0
