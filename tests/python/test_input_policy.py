"""``input.policy`` = 0 (substitute, the default) under fmpy's own master: one 20 rad/s gyro
sample and a NaN log reading while valid do not end a ``simulate_fmu`` run; the FMU warns,
counts the steps in ``kf.bad_inputs`` and carries on. Under 1 (strict) the same run stops
with fmi2Error."""

from __future__ import annotations

import numpy as np
import pytest
from emlog_ins_tools.fmpy_input import imu_period, input_table
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

G0 = 9.80665


def inputs(duration: float = 20.0, rate: float = 50.0):
    t = np.arange(round(duration * rate)) / rate
    n = len(t)
    cols = {
        "imu.gyro_x": np.zeros(n),
        "imu.gyro_y": np.zeros(n),
        "imu.gyro_z": np.zeros(n),
        "imu.accel_x": np.zeros(n),
        "imu.accel_y": np.zeros(n),
        "imu.accel_z": np.full(n, -G0),
        "log.speed": np.full(n, 4.572),
        "log.valid": np.ones(n),
    }
    cols["imu.gyro_z"][500] = 20.0  # one spike, twice imu.max_gyro
    cols["log.speed"][700] = np.nan  # a bad reading flagged valid
    return t, cols


def run(fmu_path, start_values):
    t, cols = inputs()
    messages = []

    def logger(component, instance_name, status, category, message):
        messages.append((status, message.decode()))

    dt = imu_period(t)
    result = simulate_fmu(
        str(fmu_path),
        start_time=0.0,
        stop_time=float(t[-1] + dt),
        output_interval=dt,
        start_values=start_values,
        input=input_table(t, cols),
        output=["kf.bad_inputs", "kf.updates", "nav.heading"],
        logger=logger,
    )
    return result, messages


def test_a_bad_sample_is_substituted_and_the_run_goes_on(fmu_path):
    result, messages = run(fmu_path, {})
    warnings = [m for s, m in messages if s == 1]
    # (fmpy interpolates the table at its communication points: 20 within rounding.)
    assert any("imu.gyro_z = 19.99" in m or "imu.gyro_z = 20" in m for m in warnings), warnings
    assert any("log.speed = nan" in m.lower() for m in warnings), warnings
    assert not [m for s, m in messages if s >= 2], messages
    # fmpy may sample the table's spike into more than one step (it interpolates the inputs
    # at its own communication points); every substituted step counts.
    assert result["kf.bad_inputs"][-1] >= 2
    assert result["kf.updates"][-1] > 0
    assert np.isfinite(result["nav.heading"]).all()


def test_strict_stops_at_the_bad_sample(fmu_path):
    with pytest.raises(FMICallException):
        run(fmu_path, {"input.policy": 1})
