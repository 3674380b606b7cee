"""``emlog_ins_tools.fmpy_input``: the input table is an aligned structured array with the
Boolean inputs as Booleans; under ``fmpy.simulate_fmu`` fmpy's default ``output_interval``
(longer than the IMU period for a long run) makes the FMU warn once, the IMU period does not."""

from __future__ import annotations

import numpy as np
import pytest
from emlog_ins_tools.fmpy_input import input_table, imu_period
from fmpy import simulate_fmu

G0 = 9.80665


def stationary_imu(duration: float, rate: float):
    """A level, stationary IMU with a small changing gyro signal, and no log."""
    t = np.arange(round(duration * rate)) / rate
    wiggle = 1e-4 * np.sin(2 * np.pi * 0.05 * t)
    cols = {
        "imu.gyro_x": wiggle,
        "imu.gyro_y": -wiggle,
        "imu.gyro_z": 0.5 * wiggle,
        "imu.accel_x": np.zeros_like(t),
        "imu.accel_y": np.zeros_like(t),
        "imu.accel_z": np.full_like(t, -G0),
        "log.speed": np.zeros_like(t),
        "log.valid": np.zeros_like(t),
    }
    return t, cols


def test_the_table_is_aligned_with_boolean_inputs():
    t, cols = stationary_imu(1.0, 50.0)
    table = input_table(t, cols)
    assert table.dtype.isalignedstruct
    assert table.dtype.names == ("time", *cols)
    assert table.dtype["log.valid"] == np.bool_ and not table["log.valid"].any()
    for name in table.dtype.names:
        offset = table.dtype.fields[name][1]
        if table.dtype[name] == np.float64:
            assert offset % 8 == 0, name
    assert np.array_equal(table["time"], t)
    assert imu_period(t) == pytest.approx(0.02)
    # The packed dtype a user writes by hand is not aligned.
    packed = np.dtype([("time", np.float64), ("log.valid", np.bool_), ("log.speed", np.float64)])
    assert packed.fields["log.speed"][1] % 8 != 0


def test_bad_tables_are_refused_with_a_reason():
    t, cols = stationary_imu(1.0, 50.0)
    with pytest.raises(ValueError, match="increasing"):
        input_table(t[::-1], cols)
    with pytest.raises(ValueError, match="shape"):
        input_table(t, {"imu.gyro_x": t[:-1]})
    with pytest.raises(ValueError, match="finite"):
        input_table(np.array([0.0, np.nan]), {})
    with pytest.raises(ValueError, match="separately"):
        input_table(t, {"time": t})


def run(fmu_path, t, cols, **kw):
    messages = []

    def logger(component, instance_name, status, category, message):
        messages.append((status, message.decode()))

    dt = imu_period(t)
    simulate_fmu(
        str(fmu_path),
        start_time=0.0,
        stop_time=float(t[-1] + dt),
        input=input_table(t, cols),
        output=["kf.updates", "nav.heading"],
        logger=logger,
        **kw,
    )
    return messages


def test_fmpys_default_interval_warns_once_and_the_imu_period_does_not(fmu_path):
    # 120 s: fmpy's default output_interval is 0.02 s doubled to 0.16 s (<= 1000 steps).
    t, cols = stationary_imu(120.0, 50.0)
    default = run(fmu_path, t, cols)
    warnings = [m for s, m in default if s == 1]
    assert len(warnings) == 1, default
    assert "0.16 s" in warnings[0] and "output_interval" in warnings[0], warnings[0]
    assert not [m for s, m in default if s >= 2], default
    right = run(fmu_path, t, cols, output_interval=imu_period(t))
    assert not [m for s, m in right if s >= 1], right
