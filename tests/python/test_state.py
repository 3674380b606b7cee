"""FMU state: get/set and serialize/deserialize round-trips continue bit-identically;
fmi2Reset starts over; a corrupt serialized state is refused."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from emlog_ins_tools import fmu as emlog_fmu
from emlog_ins_tools.fmu import Instance
from fmpy.fmi1 import FMICallException
from helpers import assert_matches, start

FMI2_ERROR = 3


def _run(inst, rows):
    return emlog_fmu.run_inputs(inst, rows)


def test_get_and_set_state_continues_bit_identically(package, short_scenario):
    sc = short_scenario
    half = len(sc.inputs) // 2
    names = package.outputs
    with start(package, sc) as inst:
        _run(inst, sc.inputs[:half])
        state = inst.get_state()
        first = _run(inst, sc.inputs[half:])
        inst.set_state(state)
        second = _run(inst, sc.inputs[half:])
        # The same state handle can be restored again, and reused by fmi2GetFMUstate.
        inst.set_state(state)
        third = _run(inst, sc.inputs[half:])
        inst.free_state(state)
    assert np.array_equal(first, second) and np.array_equal(first, third)
    assert_matches(first, sc.ref_outputs(names)[half:], names, "continued run")


def test_get_state_reuses_a_given_state(package, short_scenario):
    """fmi2GetFMUstate with a non-NULL state overwrites it (FMI 2.0 §2.1.8)."""
    sc = short_scenario
    n = 1000
    with start(package, sc) as inst:
        state = inst.get_state()  # at t = 0
        _run(inst, sc.inputs[:n])
        blob_n = inst.snapshot()
        inst.slave.fmi2GetFMUstate(inst.slave.component, ctypes.byref(state))  # reuse: now at t_n
        assert inst.serialize(state) == blob_n
        after = _run(inst, sc.inputs[n : 2 * n])
        inst.set_state(state)
        again = _run(inst, sc.inputs[n : 2 * n])
        inst.free_state(state)
    assert np.array_equal(after, again)


def test_serialized_state_continues_bit_identically_in_a_new_instance(package, short_scenario):
    """A state serialized at the half-way point, deserialized into another instance (set up
    with the default parameters: the state carries the configuration), continues exactly
    like the original; serializing the restored state gives back the same bytes."""
    sc = short_scenario
    half = len(sc.inputs) // 2
    names = package.outputs
    with start(package, sc, "original") as a:
        _run(a, sc.inputs[:half])
        blob = a.snapshot()
        tail_a = _run(a, sc.inputs[half:])
    assert len(blob) > 0
    with Instance(package, instance_name="restored") as b:
        b.initialize(None, start=0.0, stop=sc.stop)
        state = b.deserialize(blob)
        b.set_state(state)
        assert b.serialize(state) == blob
        assert b.snapshot() == blob
        b.free_state(state)
        tail_b = _run(b, sc.inputs[half:])
    assert np.array_equal(tail_a, tail_b)
    assert_matches(tail_b, sc.ref_outputs(names)[half:], names, "restored run")


def test_serialized_state_restores_an_earlier_point_in_the_same_instance(package, short_scenario):
    sc = short_scenario
    n = 1500
    with start(package, sc) as inst:
        _run(inst, sc.inputs[:n])
        blob = inst.snapshot()
        first = _run(inst, sc.inputs[n : 2 * n])
        state = inst.deserialize(blob)
        inst.set_state(state)
        inst.free_state(state)
        second = _run(inst, sc.inputs[n : 2 * n])
    assert np.array_equal(first, second)


@pytest.mark.parametrize("corruption", ["truncated", "bad_magic", "flipped_length", "empty_tail"])
def test_corrupt_serialized_state_is_refused(package, short_scenario, corruption):
    sc = short_scenario
    with start(package, sc) as inst:
        _run(inst, sc.inputs[:500])
        blob = inst.snapshot()
        if corruption == "truncated":
            bad = blob[: len(blob) // 2]
        elif corruption == "bad_magic":
            bad = bytes([blob[0] ^ 0xFF]) + blob[1:]
        elif corruption == "flipped_length":
            bad = blob + b"\x00" * 8
        else:
            bad = blob[:4]
        n_log = len(inst.log)
        with pytest.raises(FMICallException) as e:
            inst.deserialize(bad)
        assert e.value.status == FMI2_ERROR
        errors = [r for r in inst.log[n_log:] if r.status >= FMI2_ERROR]
        assert errors, "no message logged for the refused state"
        assert inst.snapshot() == blob


def test_reset_starts_over(package, short_scenario, other_scenario):
    """After fmi2Reset an instance is as new: set up again (with the same or with other
    parameters) it gives exactly the core's run."""
    names = package.outputs
    with start(package, short_scenario) as inst:
        _run(inst, short_scenario.inputs[:2000])
        inst.slave.reset()
        inst.initialize(short_scenario.params, start=0.0, stop=short_scenario.stop)
        again = _run(inst, short_scenario.inputs)
        assert_matches(again, short_scenario.ref_outputs(names), names, "after reset")
        inst.slave.reset()
        inst.initialize(other_scenario.params, start=0.0, stop=other_scenario.stop)
        other = _run(inst, other_scenario.inputs)
        assert_matches(other, other_scenario.ref_outputs(names), names, "after reset, other parameters")


def test_reset_after_terminate(package, short_scenario):
    names = package.outputs
    with start(package, short_scenario) as inst:
        _run(inst, short_scenario.inputs[:100])
        inst.slave.terminate()
        inst.slave.reset()
        inst.initialize(short_scenario.params, start=0.0, stop=short_scenario.stop)
        again = _run(inst, short_scenario.inputs[:300])
    assert_matches(again, short_scenario.ref_outputs(names)[:300], names, "after terminate and reset")
