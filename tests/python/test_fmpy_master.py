"""The FMU under fmpy's own co-simulation master (``fmpy.simulate_fmu``), as a user of the
FMU would run it: validation, start values, input table, default logging."""

from __future__ import annotations

import numpy as np
from emlog_ins_tools.fmu import without_fix
from helpers import assert_near_the_core, input_signals, result_columns, simulate_rows


def test_simulate_fmu_runs_the_scenario(fmu_path, package, short_scenario):
    sc = short_scenario
    n = 3000  # 60 s
    rows = sc.inputs[:n]
    # The table's inputs: a log-only scenario has no fix columns (the fix inputs keep their
    # start values: fix.valid false).
    signals = input_signals(package, rows, without_fix(package.inputs))
    messages = []

    def logger(component, instance_name, status, category, message):
        messages.append((status, message.decode()))

    result = simulate_rows(fmu_path, sc, rows, signals, package.outputs, logger)
    assert not [m for s, m in messages if s >= 3], messages
    assert len(result) == n + 1  # t = 0 and after every step
    out = result_columns(result, package.outputs)[1:]
    assert np.isfinite(out).all()
    ref = sc.ref_outputs(package.outputs)[:n]
    assert_near_the_core(out, ref, package.outputs)
    assert result["kf.updates"][-1] == ref[-1, package.outputs.index("kf.updates")] > 0
