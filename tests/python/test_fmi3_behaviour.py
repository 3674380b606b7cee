"""The FMI 3.0 FMU driven through fmpy's FMU3Slave: the paper's scenario bit for bit equal to
the FMI 2.0 FMU and to the core; every wrong-state call, bad argument and bad saved state
refused with a message and the instance unchanged; the functions of other interface types
refused; instances interleaved and in threads; saved states round trips, also across the two
FMI versions."""

from __future__ import annotations

import ctypes
import math
from collections.abc import Callable

import numpy as np
import pytest
from emlog_ins_tools import fmu as emlog_fmu
from emlog_ins_tools.fmu import Instance, InstantiateError
from emlog_ins_tools.fmu3 import Instance3
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import fmi3Boolean, fmi3Float64, fmi3ValueReference
import helpers
from helpers import assert_matches, interleaved_outputs, run_in_threads

FMI3_ERROR = 3
N_BEFORE = 300


def start3(package3, sc, name: str = "emlog3", **kw) -> Instance3:
    inst = Instance3(package3, instance_name=name, **kw)
    inst.initialize(sc.params, start=0.0, stop=sc.stop)
    return inst


def expect_refused(inst: Instance3, action: Callable[[], object], mentions: tuple[str, ...]) -> str:
    """``action`` raises FMICallException with fmi3Error, logs an error naming one of
    ``mentions``, and leaves the serialized state unchanged (:func:`helpers.expect_refused`);
    the errors logged, as one text."""
    return "\n".join(helpers.expect_refused(inst, action, mentions, fmi="fmi3"))


def raw_status(inst: Instance3, function: str, *args) -> int:
    """Calls an export directly (bypassing fmpy's wrapper) and returns its status."""
    f = getattr(inst.slave.dll, function)
    f.restype = ctypes.c_int
    return f(inst.slave.component, *args)


@pytest.fixture
def running3(package3, short_scenario):
    inst = start3(package3, short_scenario)
    emlog_fmu.run_inputs(inst, short_scenario.inputs[:N_BEFORE], record=False)
    yield inst
    inst.close()


def continue_and_compare(inst, sc, names) -> None:
    """The next N_AFTER rows give exactly the core's outputs."""
    helpers.continue_and_compare(inst, sc, names, N_BEFORE, N_AFTER)


N_AFTER = 200


# -- the paper's scenario ------------------------------------------------------------------


def test_paper_scenario_equals_the_fmi2_fmu_and_the_core_bit_for_bit(package, package3, paper_scenario):
    """All 75,000 steps of the paper's scenario: every output after every step of the FMI 3.0
    FMU has the bits of the FMI 2.0 FMU's, and of the core's replay."""
    sc = paper_scenario
    assert package3.outputs == package.outputs == sc.ref_names[1:]
    with start3(package3, sc) as i3:
        out3 = emlog_fmu.run_inputs(i3, sc.inputs)
        assert not i3.messages(1)
    inst2 = Instance(package, instance_name="emlog2")
    with inst2:
        inst2.initialize(sc.params, start=0.0, stop=sc.stop)
        out2 = emlog_fmu.run_inputs(inst2, sc.inputs)
    assert np.array_equal(out3.view(np.uint64), out2.view(np.uint64)), "FMI 3.0 and FMI 2.0 differ"
    ref = np.ascontiguousarray(sc.ref_outputs(package.outputs))
    assert np.array_equal(out3.view(np.uint64), ref.view(np.uint64)), "FMI 3.0 and the core differ"


# -- wrong states ---------------------------------------------------------------------------


def test_wrong_state_calls_are_refused(package3, short_scenario):
    sc = short_scenario
    vr = package3.vr("nav.latitude")
    with Instance3(package3) as inst:
        s = inst.slave
        # Instantiated: no step, no exit, no terminate, no get.
        for call, name in [(lambda: s.doStep(0.0, 0.02), "fmi3DoStep"),
                           (s.exitInitializationMode, "fmi3ExitInitializationMode"),
                           (s.terminate, "fmi3Terminate"),
                           (lambda: s.getFloat64([vr]), "fmi3GetFloat64")]:  # fmt: skip
            text = expect_refused(inst, call, (name,))
            assert "not allowed in state Instantiated" in text
        s.enterInitializationMode(startTime=0.0, stopTime=sc.stop)
        # Initialization Mode: no second enter, no step, no terminate.
        for call, name in [(lambda: s.enterInitializationMode(startTime=0.0), "fmi3EnterInitializationMode"),
                           (lambda: s.doStep(0.0, 0.02), "fmi3DoStep"), (s.terminate, "fmi3Terminate")]:  # fmt: skip
            text = expect_refused(inst, call, (name,))
            assert "not allowed in state Initialization Mode" in text
        s.exitInitializationMode()
        # Step Mode: no enter, no exit.
        for call, name in [(lambda: s.enterInitializationMode(startTime=0.0), "fmi3EnterInitializationMode"),
                           (s.exitInitializationMode, "fmi3ExitInitializationMode")]:  # fmt: skip
            text = expect_refused(inst, call, (name,))
            assert "not allowed in state Step Mode" in text
        inst.set_input_row(sc.inputs[0])
        s.doStep(0.0, 0.02)
        s.terminate()
        # Terminated: no step, no set, no second terminate; get works.
        for call, name in [(lambda: s.doStep(0.02, 0.02), "fmi3DoStep"), (s.terminate, "fmi3Terminate"),
                           (lambda: s.setFloat64([package3.vr("log.speed")], [1.0]), "fmi3SetFloat64")]:  # fmt: skip
            text = expect_refused(inst, call, (name,))
            assert "not allowed in state Terminated" in text
        assert math.isfinite(s.getFloat64([vr])[0])
        s.reset()
        inst.initialize(sc.params, start=0.0, stop=sc.stop)
        got = emlog_fmu.run_inputs(inst, sc.inputs[:100])
        assert_matches(got, sc.ref_outputs(package3.outputs)[:100], package3.outputs, "after reset")


@pytest.mark.parametrize(
    "function",
    ["fmi3EnterEventMode", "fmi3EnterStepMode", "fmi3EnterConfigurationMode", "fmi3ExitConfigurationMode",
     "fmi3EvaluateDiscreteStates", "fmi3EnterContinuousTimeMode"],
)  # fmt: skip
def test_event_mode_configuration_and_model_exchange_functions_are_refused(running3, function):
    expect_refused(running3, lambda: _raise(running3, function), (function,))


def _raise(inst, function, *args):
    s = raw_status(inst, function, *args)
    if s != 0:
        raise FMICallException(function, s)


def test_other_unsupported_functions_are_refused(running3):
    inst = running3
    vr = (fmi3ValueReference * 1)(inst.package.vr("nav.latitude"))
    f = (fmi3Float64 * 4)()
    b = (fmi3Boolean * 6)()
    bs = [fmi3Boolean() for _ in range(5)]
    size = ctypes.c_size_t()
    calls = [
        ("fmi3GetDirectionalDerivative", (vr, 1, vr, 1, f, 1, f, 1), "directional"),
        ("fmi3GetAdjointDerivative", (vr, 1, vr, 1, f, 1, f, 1), "adjoint"),
        ("fmi3GetOutputDerivatives", (vr, 1, (ctypes.c_int32 * 1)(1), f, 1), "output derivatives"),
        ("fmi3SetTime", (ctypes.c_double(1.0),), "Co-Simulation only"),
        ("fmi3GetNumberOfContinuousStates", (ctypes.byref(size),), "Co-Simulation only"),
        ("fmi3GetIntervalDecimal", (vr, 1, f, (ctypes.c_int * 1)()), "clocks"),
        ("fmi3GetNumberOfVariableDependencies", (ctypes.c_uint32(vr[0]), ctypes.byref(size)), "dependencies"),
        ("fmi3UpdateDiscreteStates", (*[ctypes.byref(x) for x in bs], f), "Event Mode"),
        ("fmi3ActivateModelPartition", (ctypes.c_uint32(0), ctypes.c_double(0.0)), "Scheduled Execution"),
        ("fmi3GetClock", (vr, 1, b), "Clock"),
    ]
    for function, args, why in calls:
        expect_refused(inst, lambda function=function, args=args: _raise(inst, function, *args), (why,))


# -- bad arguments ---------------------------------------------------------------------------


def test_bad_arguments_are_refused(running3, package3, short_scenario):
    inst, s = running3, running3.slave
    c = s.component
    vr = (fmi3ValueReference * 2)(package3.vr("imu.gyro_x"), package3.vr("log.speed"))
    vals = (fmi3Float64 * 2)(0.0, 1.0)
    # nValues other than nValueReferences.
    expect_refused(inst, lambda: _raise(inst, "fmi3SetFloat64", vr, 2, vals, 1), ("nValues",))
    expect_refused(inst, lambda: _raise(inst, "fmi3GetFloat64", vr, 2, vals, 3), ("nValues",))
    # NULL arrays with elements announced.
    expect_refused(inst, lambda: _raise(inst, "fmi3GetFloat64", None, 2, vals, 2), ("valueReferences",))
    expect_refused(inst, lambda: _raise(inst, "fmi3SetFloat64", vr, 2, None, 2), ("values",))
    # Unknown value references, value references of another type, types without variables.
    expect_refused(inst, lambda: s.getFloat64([987654]), ("987654",))
    expect_refused(inst, lambda: s.getFloat64([package3.vr("kf.updates")]), ("kf.updates",))
    expect_refused(inst, lambda: s.setBoolean([package3.vr("imu.gyro_x")], [True]), ("imu.gyro_x", "Float64"))
    expect_refused(inst, lambda: s.getInt64([package3.vr("kf.updates")]), ("Int64",))
    expect_refused(inst, lambda: s.getFloat32([0]), ("Float32",))
    expect_refused(inst, lambda: s.getString([0]), ("String",))
    expect_refused(inst, lambda: s.getInt32([package3.vr("time")]), ("time",))
    # time, outputs and (after initialization) parameters cannot be set.
    expect_refused(inst, lambda: s.setFloat64([package3.vr("time")], [1.0]), ("independent",))
    expect_refused(inst, lambda: s.setFloat64([package3.vr("nav.latitude")], [0.5]), ("nav.latitude",))
    expect_refused(inst, lambda: s.setFloat64([package3.vr("kf.period")], [1.0]), ("kf.period",))
    # Bad inputs: a fix value out of range always; an IMU value under input.policy = 1 (strict;
    # the default substitutes in the step, test_input_policy.py).
    expect_refused(inst, lambda: s.setFloat64([package3.vr("fix.sigma")], [math.nan]), ("fix.sigma",))
    strict3 = Instance3(package3, instance_name="strict3")
    with strict3:
        strict3.initialize({**short_scenario.params, "input.policy": 1}, start=0.0, stop=short_scenario.stop)
        expect_refused(
            strict3, lambda: strict3.slave.setFloat64([package3.vr("imu.gyro_z")], [math.nan]), ("imu.gyro_z",)
        )
    # fmi3DoStep: NULL result pointers, bad step size, wrong communication point, past the stop.
    t = inst.time()
    out = [fmi3Boolean() for _ in range(3)]
    last = fmi3Float64()
    args = (*[ctypes.byref(x) for x in out], ctypes.byref(last))
    for k, name in enumerate(["eventHandlingNeeded", "terminateSimulation", "earlyReturn", "lastSuccessfulTime"]):
        a = list(args)
        a[k] = None
        expect_refused(
            inst, lambda a=a: _raise(inst, "fmi3DoStep", ctypes.c_double(t), ctypes.c_double(0.02), 1, *a), (name,)
        )
    expect_refused(inst, lambda: s.doStep(t, 0.0), ("communicationStepSize",))
    expect_refused(inst, lambda: s.doStep(t, math.nan), ("communicationStepSize",))
    expect_refused(inst, lambda: s.doStep(t + 1.0, 0.02), ("currentCommunicationPoint",))
    expect_refused(inst, lambda: s.doStep(t, short_scenario.stop), ("stop",))
    assert c == s.component
    continue_and_compare(inst, short_scenario, package3.outputs)


def test_bad_experiment_is_refused(package3):
    with Instance3(package3) as inst:
        s = inst.slave
        expect_refused(inst, lambda: s.enterInitializationMode(startTime=math.inf), ("startTime",))
        expect_refused(inst, lambda: s.enterInitializationMode(startTime=1.0, stopTime=0.5), ("stopTime",))
        expect_refused(inst, lambda: s.enterInitializationMode(tolerance=-1.0), ("tolerance",))
        s.enterInitializationMode(startTime=0.0)
        s.setFloat64([package3.vr("kf.period")], [-1.0])
        expect_refused(inst, s.exitInitializationMode, ("kf.period",))


def test_instantiation_refusals_give_null_with_a_reason(package3):
    with pytest.raises(InstantiateError) as e:
        Instance3(package3, guid="{00000000-0000-0000-0000-000000000000}")
    assert any("instantiationToken" in r.message and r.status == FMI3_ERROR for r in e.value.log)
    with pytest.raises(InstantiateError) as e:
        Instance3(package3, event_mode_used=True)
    assert any("eventModeUsed" in r.message for r in e.value.log)
    with Instance3(package3, instance_name="probe") as inst:
        s = inst.slave
        for f in ("fmi3InstantiateModelExchange",):
            n = len(inst.log)
            r = s.fmi3InstantiateModelExchange(b"me", package3.guid.encode(), b"", False, True, None, s.logMessage)
            assert not r and any("Co-Simulation only" in x.message for x in inst.log[n:]), f


# -- saved states ----------------------------------------------------------------------------


@pytest.mark.parametrize("corruption", ["truncated", "bad_magic", "trailing", "checksum", "empty"])
def test_bad_serialized_state_is_refused(running3, corruption):
    blob = running3.snapshot()
    bad = {
        "truncated": blob[: len(blob) // 2],
        "bad_magic": bytes([blob[0] ^ 0xFF]) + blob[1:],
        "trailing": blob + b"\x00" * 8,
        "checksum": blob[:-1] + bytes([blob[-1] ^ 1]),
        "empty": b"",
    }[corruption]
    expect_refused(running3, lambda: running3.deserialize(bad), ("refused", "serializedState"))


def test_serialize_round_trips_and_states_move_between_the_versions(package, package3, short_scenario):
    """A state saved half-way continues bit-identically: restored in the same instance, in a
    new FMI 3.0 instance, and in an FMI 2.0 instance (and an FMI 2.0 state in an FMI 3.0
    instance): one format, one GUID."""
    sc = short_scenario
    half = len(sc.inputs) // 2
    with start3(package3, sc, "a") as a:
        emlog_fmu.run_inputs(a, sc.inputs[:half], record=False)
        blob = a.snapshot()
        st = a.get_state()
        tail = emlog_fmu.run_inputs(a, sc.inputs[half:])
        a.set_state(st)
        assert a.serialize(st) == blob == a.snapshot()
        a.free_state(st)
        again = emlog_fmu.run_inputs(a, sc.inputs[half:])
    assert np.array_equal(tail, again)
    with Instance3(package3, instance_name="b") as b:
        st = b.deserialize(blob)
        b.set_state(st)
        b.free_state(st)
        assert b.snapshot() == blob
        assert np.array_equal(emlog_fmu.run_inputs(b, sc.inputs[half:]), tail)
    with Instance(package, instance_name="c2") as c2:
        st = c2.deserialize(blob)
        c2.set_state(st)
        c2.free_state(st)
        assert np.array_equal(emlog_fmu.run_inputs(c2, sc.inputs[half:]), tail)
        blob2 = c2.snapshot()
    with Instance3(package3, instance_name="d") as d:
        st = d.deserialize(blob2)
        d.set_state(st)
        d.free_state(st)
        assert d.snapshot() == blob2 and d.time() == pytest.approx(sc.stop)


# -- instances --------------------------------------------------------------------------------


def test_two_instances_interleaved(package3, short_scenario, other_scenario):
    a_sc, b_sc = short_scenario, other_scenario
    n = 2000
    names = package3.outputs
    with start3(package3, a_sc, "a") as a, start3(package3, b_sc, "b") as b:
        out_a, out_b = interleaved_outputs(a, b, a_sc, b_sc, n)
    assert_matches(out_a, a_sc.ref_outputs(names)[:n], names, "instance a")
    assert_matches(out_b, b_sc.ref_outputs(names)[:n], names, "instance b")


def test_instances_in_threads(package3, short_scenario, other_scenario):
    scenarios = [short_scenario, other_scenario, short_scenario, other_scenario]
    results = run_in_threads(lambda sc, name: start3(package3, sc, name), scenarios)
    for k, sc in enumerate(scenarios):
        assert_matches(results[k], sc.ref_outputs(package3.outputs), package3.outputs, f"thread {k}")
