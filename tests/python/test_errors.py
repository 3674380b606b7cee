"""Bad inputs and wrong call sequences: each is refused with fmi2Error and a logged message
that names the variable (or argument), and leaves the instance exactly as it was — the
serialized FMU state before equals the state after, and the run then continues exactly like
the core's."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from emlog_ins_tools import fmu as emlog_fmu
from emlog_ins_tools.fmu import Instance, InstantiateError
from fmpy.fmi1 import FMICallException
import helpers
from helpers import assert_matches, expect_refused, model


def start(package, sc, name: str = "emlog", **kw) -> Instance:
    """An instance set up for ``sc`` under ``input.policy`` = 1 (strict: a bad input is
    refused; the default 0 substitutes, tests/python/test_input_policy.py)."""
    inst = Instance(package, instance_name=name, **kw)
    inst.initialize({**sc.params, "input.policy": 1}, start=0.0, stop=sc.stop)
    return inst

FMI2_ERROR = 3
N_BEFORE = 300  # steps run before the bad call (6 s: two log updates)
N_AFTER = 300  # steps run after it, compared with the core's run

#: The FMU's Real inputs but the position fix's and the lateral log's (model-description
#: order: the columns of a log-only inputs.csv after time, dt); the fix's refusals:
#: test_fixes.py; the lateral reading's: test_a_bad_lateral_reading_is_refused.
LATERAL = ("log.speed_lateral", "log.lateral_valid")
REAL_INPUTS = [n for n in emlog_fmu.without_fix(model().names("input", "Real")) if n not in LATERAL]
INPUTS = [n for n in emlog_fmu.without_fix(model().names("input")) if n not in LATERAL]
#: The Real inputs whose description bounds them by a parameter ("|value| <= imu.max_gyro"),
#: with that parameter.
BOUNDED = [
    (name, m.group(1))
    for name in REAL_INPUTS
    if (m := re.search(r"<=\s*([A-Za-z_][\w.]*)", model()[name].description))
]


def _limit(package, name: str) -> float:
    """The start value of the limit parameter ``name``."""
    return float(package.var(name).start)


def _column(name: str) -> int:
    """The inputs.csv column of input ``name``."""
    return len(emlog_fmu.TIME_COLUMNS) + INPUTS.index(name)


def continue_and_compare(inst, sc, names) -> None:
    """The next N_AFTER rows give exactly the core's outputs."""
    helpers.continue_and_compare(inst, sc, names, N_BEFORE, N_AFTER)


@pytest.fixture
def running(package, short_scenario):
    """An instance N_BEFORE steps into the short scenario."""
    inst = start(package, short_scenario)
    emlog_fmu.run_inputs(inst, short_scenario.inputs[:N_BEFORE], record=False)
    yield inst
    inst.close()


def _bad_row(sc, name: str, value: float) -> list[float]:
    row = sc.inputs[N_BEFORE].tolist()
    row[_column(name)] = value
    return row


# -- inputs ------------------------------------------------------------------------------


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("name", REAL_INPUTS)
def test_non_finite_input_is_refused(running, package, short_scenario, name, value):
    sc = short_scenario
    row = _bad_row(sc, name, value)

    def step():
        running.set_input_row(row)
        running.do_step(row[0], row[1])

    expect_refused(running, step, (name,))
    continue_and_compare(running, sc, package.outputs)


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, "beyond"])
def test_a_bad_lateral_reading_is_refused(running, package, short_scenario, value):
    """log.speed_lateral is checked like log.speed (finite, |value| <= log.max_speed) when it
    is set, valid or not: refused, the instance unchanged, the run continues exactly."""
    assert re.search(r"<=\s*log\.max_speed", package.var("log.speed_lateral").description)
    if value == "beyond":
        value = -2.0 * _limit(package, "log.max_speed")
    vr = package.vr("log.speed_lateral")
    expect_refused(running, lambda: running.slave.setReal([vr], [value]), ("log.speed_lateral",))
    continue_and_compare(running, short_scenario, package.outputs)


def test_the_imu_inputs_state_their_bounds():
    """The gyro and accelerometer inputs name their limit parameter in their description."""
    assert len(BOUNDED) >= 6, BOUNDED


@pytest.mark.parametrize("k", range(len(BOUNDED)), ids=[name for name, _ in BOUNDED])
def test_imu_sample_beyond_its_range_is_refused(running, package, short_scenario, k):
    sc = short_scenario
    name, limit_name = BOUNDED[k]
    sign = 1 if k % 2 == 0 else -1
    row = _bad_row(sc, name, sign * 2.0 * _limit(package, limit_name))

    def step():
        running.set_input_row(row)
        running.do_step(row[0], row[1])

    expect_refused(running, step, (name,))
    continue_and_compare(running, sc, package.outputs)


def test_input_just_inside_its_range_is_accepted(package, short_scenario):
    """The range check is not over-eager: a sample at 0.99 of the limit is stepped."""
    sc = short_scenario
    name, limit_name = BOUNDED[0]
    with start(package, sc) as inst:
        row = sc.inputs[0].tolist()
        row[_column(name)] = 0.99 * _limit(package, limit_name)
        inst.set_input_row(row)
        inst.do_step(row[0], row[1])
        assert not [r for r in inst.log if r.status >= FMI2_ERROR]


# -- DoStep arguments and the stop time ----------------------------------------------------


@pytest.mark.parametrize("h", [0.0, -0.02, math.nan, math.inf], ids=["zero", "negative", "nan", "inf"])
def test_bad_step_size_is_refused(running, package, short_scenario, h):
    sc = short_scenario
    row = sc.inputs[N_BEFORE]

    running.set_input_row(row)  # valid inputs, held before the refused step

    def step():
        running.do_step(row[0], h)

    expect_refused(running, step, ("communicationStepSize", "step size"))
    continue_and_compare(running, sc, package.outputs)


def test_wrong_communication_point_is_refused(running, package, short_scenario):
    sc = short_scenario
    row = sc.inputs[N_BEFORE]

    running.set_input_row(row)  # valid inputs, held before the refused step

    def step():
        running.do_step(row[0] + 1.0, row[1])

    expect_refused(running, step, ("currentCommunicationPoint",))
    continue_and_compare(running, sc, package.outputs)


def test_step_past_the_stop_time_is_refused(package, short_scenario):
    sc = short_scenario
    n = 200
    stop = float(sc.inputs[n - 1, 0] + sc.inputs[n - 1, 1])  # 4 s
    with Instance(package) as inst:
        inst.initialize(sc.params, start=0.0, stop=stop)
        got = emlog_fmu.run_inputs(inst, sc.inputs[:n])  # the last step ends exactly at the stop time
        assert_matches(got, sc.ref_outputs(package.outputs)[:n], package.outputs, "up to the stop time")
        row = sc.inputs[n]
        inst.set_input_row(row)

        def step():
            inst.do_step(row[0], row[1])

        expect_refused(inst, step, ("stop",))

        def big_step():
            inst.do_step(row[0], 1e6)

        expect_refused(inst, big_step, ("stop",))


def test_step_that_overshoots_the_stop_time_from_the_middle_is_refused(running, package, short_scenario):
    sc = short_scenario
    row = sc.inputs[N_BEFORE]

    running.set_input_row(row)  # valid inputs, held before the refused step

    def step():
        running.do_step(row[0], sc.stop)  # would end at t + stop > stop

    expect_refused(running, step, ("stop",))
    continue_and_compare(running, sc, package.outputs)


# -- value references and causalities ---------------------------------------------------


UNKNOWN_VR = 987654


@pytest.mark.parametrize("call", ["getReal", "setReal", "getInteger", "setInteger", "getBoolean", "setBoolean"])
def test_unknown_value_reference_is_refused(running, package, short_scenario, call):
    fn = getattr(running.slave, call)
    value = {"setReal": [1.0], "setInteger": [1], "setBoolean": [True]}.get(call)
    expect_refused(
        running, (lambda: fn([UNKNOWN_VR], value)) if value else (lambda: fn([UNKNOWN_VR])), (str(UNKNOWN_VR),)
    )
    continue_and_compare(running, short_scenario, package.outputs)


def test_value_reference_of_another_type_is_refused(running, package, short_scenario):
    """An Integer output's value reference is not a Real variable; a Real one not Boolean."""
    vr_int = package.vr("kf.updates")
    vr_real = package.vr("imu.gyro_x")
    expect_refused(running, lambda: running.slave.getReal([vr_int]), ("kf.updates",))
    expect_refused(running, lambda: running.slave.setBoolean([vr_real], [True]), ("imu.gyro_x",))
    continue_and_compare(running, short_scenario, package.outputs)


def test_parameter_set_after_initialization_is_refused(package, short_scenario):
    sc = short_scenario
    vr = package.vr("kf.period")
    with start(package, sc) as inst:
        # In step-complete mode before the first step ...
        expect_refused(inst, lambda: inst.slave.setReal([vr], [1.0]), ("kf.period",))
        assert inst.slave.getReal([vr]) == [sc.params["kf.period"]]
        emlog_fmu.run_inputs(inst, sc.inputs[:N_BEFORE], record=False)
        # ... and after some steps.
        expect_refused(inst, lambda: inst.slave.setReal([vr], [1.0]), ("kf.period",))
        assert inst.slave.getReal([vr]) == [sc.params["kf.period"]]
        continue_and_compare(inst, sc, package.outputs)


def test_output_cannot_be_set(running, package, short_scenario):
    vr = package.vr("nav.latitude")
    expect_refused(running, lambda: running.slave.setReal([vr], [0.5]), ("nav.latitude",))
    vr = package.vr("kf.status")
    expect_refused(running, lambda: running.slave.setInteger([vr], [0]), ("kf.status",))
    continue_and_compare(running, short_scenario, package.outputs)


@pytest.mark.parametrize("value", [math.nan, -1.0], ids=["nan", "out_of_range"])
def test_invalid_parameter_value_is_refused(package, short_scenario, value):
    """An invalid parameter is refused when it is set or when initialization ends, naming it;
    the instance does not enter step mode with it."""
    vr = package.vr("kf.period")
    with Instance(package) as inst:
        inst.slave.setupExperiment(startTime=0.0, stopTime=short_scenario.stop)
        with pytest.raises(FMICallException) as e:
            inst.slave.setReal([vr], [value])
            inst.slave.enterInitializationMode()
            inst.slave.exitInitializationMode()
        assert e.value.status == FMI2_ERROR
        text = "\n".join(inst.messages(FMI2_ERROR))
        assert "kf.period" in text, text
        with pytest.raises(FMICallException):
            inst.do_step(0.0, 0.02)


# -- call sequences --------------------------------------------------------------------------


def test_do_step_before_initialization_is_refused(package):
    with Instance(package) as inst:
        inst.slave.setupExperiment(startTime=0.0, stopTime=10.0)
        expect_refused(inst, lambda: inst.do_step(0.0, 0.02), ("DoStep",))
        inst.slave.enterInitializationMode()
        expect_refused(inst, lambda: inst.do_step(0.0, 0.02), ("DoStep",))
        inst.slave.exitInitializationMode()
        inst.do_step(0.0, 0.02)


def test_do_step_after_terminate_is_refused(running, short_scenario):
    running.slave.terminate()
    row = short_scenario.inputs[N_BEFORE]
    expect_refused(running, lambda: running.do_step(row[0], row[1]), ("DoStep",))


def test_errors_are_logged_with_logging_off(package, short_scenario):
    """Errors are logged even when the instance was created with loggingOn = false."""
    sc = short_scenario
    inst = Instance(package, logging_on=False)
    with inst:
        inst.initialize({**sc.params, "input.policy": 1}, start=0.0, stop=sc.stop)
        name = REAL_INPUTS[0]
        row = _bad_row(sc, name, math.nan)
        expect_refused(inst, lambda: (inst.set_input_row(row), inst.do_step(row[0], row[1])), (name,))


# -- instantiation ---------------------------------------------------------------------------


def test_guid_mismatch_gives_null_with_a_logged_reason(package):
    with pytest.raises(InstantiateError) as e:
        Instance(package, guid="{00000000-0000-0000-0000-000000000000}")
    log = e.value.log
    assert log, "fmi2Instantiate returned NULL without logging why"
    text = "\n".join(r.message for r in log)
    assert "guid" in text.lower(), text
    assert any(r.status >= FMI2_ERROR for r in log)
    # The package is still usable: the right GUID instantiates.
    with Instance(package) as inst:
        assert inst.slave.component


def test_model_exchange_and_empty_name_give_null(package):
    """fmi2Instantiate refuses fmi2ModelExchange (a CS-only FMU) and an empty instance name."""
    import ctypes

    from fmpy.fmi2 import fmi2CoSimulation, fmi2ModelExchange

    with Instance(package, instance_name="probe") as inst:
        s = inst.slave
        uri = f"file://{package.unzipdir}/resources".encode()
        n_log = len(inst.log)
        c = s.fmi2Instantiate(b"me", fmi2ModelExchange, package.guid.encode(), uri, ctypes.byref(inst._cb), 0, 1)
        assert not c
        c = s.fmi2Instantiate(b"", fmi2CoSimulation, package.guid.encode(), uri, ctypes.byref(inst._cb), 0, 1)
        assert not c
        assert len([r for r in inst.log[n_log:] if r.status >= FMI2_ERROR]) >= 2


def test_instances_do_not_share_a_log(package, short_scenario):
    sc = short_scenario
    with start(package, sc, "good") as good, start(package, sc, "bad") as bad:
        name = REAL_INPUTS[3]
        row = _bad_row(sc, name, math.inf)
        with pytest.raises(FMICallException):
            bad.set_input_row(row)
            bad.do_step(row[0], row[1])
        good.set_input_row(sc.inputs[0])
        good.do_step(sc.inputs[0, 0], sc.inputs[0, 1])
        assert any(name in m for m in bad.messages(FMI2_ERROR))
        assert not good.messages(FMI2_ERROR)
        assert all(r.instance_name == "bad" for r in bad.log if r.status >= FMI2_ERROR)
        assert np.isfinite(good.outputs()).all()
