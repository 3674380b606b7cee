"""The fault behaviours of the filter, through the FMU: innovation gating, coasting without
log, the recovery rule's status, and out-of-range IMU samples."""

from __future__ import annotations

import numpy as np
import pytest
from emlog_ins_tools.fmu import Instance
from helpers import start

STATUS_NORMAL, STATUS_COASTING, STATUS_REJECTED, STATUS_INFLATED = 0, 1, 2, 3
STATUS_LOG_INCONSISTENT = 7


def _update_row(inputs: np.ndarray, t: float) -> int:
    """Index of the input row whose hold interval ends at ``t``."""
    ends = inputs[:, 0] + inputs[:, 1]
    return int(np.argmin(np.abs(ends - t)))


def _run(inst, inputs):
    for row in inputs:
        inst.set_input_row(row)
        inst.do_step(row[0], row[1])


def test_a_log_outlier_is_rejected_by_the_gate(package, short_scenario):
    inputs = short_scenario.inputs.copy()
    k = _update_row(inputs, 60.0)
    inputs[k, 8] += 10.0 * short_scenario.params["noise.log"]
    with start(package, short_scenario, "outlier") as inst:
        _run(inst, inputs[:k])
        before = (inst.output("kf.updates"), inst.output("kf.rejected"))
        _run(inst, inputs[k : k + 1])
        assert inst.output("kf.status") == STATUS_REJECTED
        assert inst.output("kf.rejected") == before[1] + 1
        assert inst.output("kf.updates") == before[0]
        assert inst.output("kf.nis") > short_scenario.params["kf.gate"]
        # The next updates are normal again.
        _run(inst, inputs[k + 1 : _update_row(inputs, 66.0) + 1])
        assert inst.output("kf.status") == STATUS_NORMAL
        assert inst.output("kf.updates") == before[0] + 2


def test_without_log_the_filter_coasts_and_its_sigmas_grow(package, short_scenario):
    inputs = short_scenario.inputs.copy()
    a, b = _update_row(inputs, 60.0), _update_row(inputs, 90.0)
    inputs[a + 1 : b + 1, 9] = 0.0
    with start(package, short_scenario, "coast") as inst:
        _run(inst, inputs[: a + 1])
        updates, sigma = inst.output("kf.updates"), inst.output("sigma.v_east")
        _run(inst, inputs[a + 1 : b + 1])
        assert inst.output("kf.status") == STATUS_COASTING
        assert inst.output("kf.updates") == updates
        assert inst.output("sigma.v_east") > sigma
        _run(inst, inputs[b + 1 :])
        assert inst.output("kf.status") == STATUS_NORMAL
        assert inst.output("kf.updates") > updates


def test_the_recovery_rule_reports_its_status(package, short_scenario):
    """A log that disagrees by 2 m/s from 30 s on (explained by a log bias and current within
    kf.plausibility prior sigmas): rejections, then after kf.max_rejections (or a multiple,
    refused as inconsistent, status 7, in between) the recovery rule (status 3), then normal
    updates."""
    inputs = short_scenario.inputs.copy()
    inputs[inputs[:, 0] >= 30.0, 8] += 2.0
    params = dict(short_scenario.params, **{"kf.max_rejections": 5})
    seen = []
    with Instance(package, instance_name="recovery") as inst:
        inst.initialize(params, start=0.0, stop=short_scenario.stop)
        last = (0, 0)
        for row in inputs:
            inst.set_input_row(row)
            inst.do_step(row[0], row[1])
            now = (inst.output("kf.updates"), inst.output("kf.rejected"))
            if now != last:
                seen.append(int(inst.output("kf.status")))
                last = now
    first_rejection = seen.index(STATUS_REJECTED)
    assert seen[first_rejection : first_rejection + 5] == [STATUS_REJECTED] * 5
    assert STATUS_INFLATED in seen[first_rejection:]
    recovered = seen.index(STATUS_INFLATED, first_rejection)
    assert set(seen[first_rejection + 5 : recovered]) <= {STATUS_LOG_INCONSISTENT}
    assert seen[-1] == STATUS_NORMAL


@pytest.mark.parametrize("vr_name, value", [("imu.gyro_z", 20.0), ("imu.accel_x", -500.0)])
def test_an_absurd_imu_sample_is_refused_and_changes_nothing(package, short_scenario, vr_name, value):
    """Under input.policy = 1 (strict); the default substitutes (test_input_policy.py)."""
    sc = short_scenario
    with Instance(package, instance_name="absurd") as inst:
        inst.initialize({**sc.params, "input.policy": 1}, start=0.0, stop=sc.stop)
        _run(inst, short_scenario.inputs[:100])
        before = inst.snapshot()
        with pytest.raises(Exception):
            inst.slave.setReal([package.vr(vr_name)], [value])
        assert inst.snapshot() == before
        assert any(vr_name in m for m in inst.messages())
