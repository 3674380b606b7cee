"""Position fixes through the FMU (pytest + fmpy): the inputs ``fix.latitude``,
``fix.longitude``, ``fix.sigma``, ``fix.valid`` in both model descriptions; the apply-once rule
(a held fix applied once, a changed fix again, ``fix.valid`` false nothing) equal to the core's
replay of the same inputs; a fix 2 km off gated (``kf.fix_rejected`` 1, the navigation
solution unchanged, no FMI error); the last fix applied surviving a saved state; bad fix
values refused when set; FMI 3.0 and fmpy's own master alike."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from emlog_ins_tools import fmu as emlog_fmu
from emlog_ins_tools.fmu3 import Instance3
from emlog_ins_tools.plots import position_error_ne
from fmpy.fmi1 import FMICallException
from helpers import assert_matches, assert_near_the_core, input_signals, result_columns, simulate_rows, start

FMI2_ERROR = 3
FIX_REALS = ("fix.latitude", "fix.longitude", "fix.sigma")
#: name -> (value reference, FMI 2.0 type, FMI 3.0 type, unit, start)
FIX_INPUTS = {
    "fix.latitude": (8, "Real", "Float64", "rad", 0.0),
    "fix.longitude": (9, "Real", "Float64", "rad", 0.0),
    "fix.sigma": (10, "Real", "Float64", "m", 5.0),
    "fix.valid": (11, "Boolean", "Boolean", None, False),
}


def _fix_columns(package) -> list[int]:
    """The columns of fix.latitude, fix.longitude, fix.sigma, fix.valid in a row."""
    cols = list(package.input_columns)
    return [cols.index(n) for n in (*FIX_REALS, "fix.valid")]


def set_fix(inst, lat: float, lon: float, sigma: float, valid: bool) -> None:
    p = inst.package
    inst.slave.setReal([p.vr(n) for n in FIX_REALS], [lat, lon, sigma])
    inst.slave.setBoolean([p.vr("fix.valid")], [valid])


def truth_at(sc, k: int) -> tuple[float, float, float]:
    """The true latitude, longitude and height at the end of row ``k``."""
    names, truth = emlog_fmu.read_table(sc.dir / "truth.csv")
    col = {n: i for i, n in enumerate(names)}
    return tuple(float(truth[k, col[n]]) for n in ("latitude", "longitude", "height"))


def offset(lat: float, lon: float, h: float, north: float, east: float) -> tuple[float, float]:
    """``north``, ``east`` metres from (lat, lon) (WGS-84 radii)."""
    a = np.array
    dn, de = position_error_ne(a([lat + 1e-6]), a([lon + 1e-6]), a([lat]), a([lon]), a([h]))
    return lat + north * 1e-6 / float(dn[0]), lon + east * 1e-6 / float(de[0])


def counter(inst, name: str) -> int:
    return int(inst.output(name))


# -- the model descriptions ----------------------------------------------------------------


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_the_fix_inputs_are_in_both_model_descriptions(package, package3, version):
    p = package if version == "2.0" else package3
    raw = {
        sv.get("name"): sv
        for sv in ET.parse(Path(p.unzipdir) / "modelDescription.xml").getroot().find("ModelVariables")
    }
    # After the existing inputs, which keep their value references.
    assert p.inputs[:8] == list(emlog_fmu.without_fix(p.inputs))[:8]
    assert p.inputs[8:12] == list(FIX_INPUTS)
    assert p.vr("log.valid") == 7
    for name, (vr, t2, t3, unit, start_value) in FIX_INPUTS.items():
        v = p.var(name)
        assert (v.valueReference, v.type, v.causality) == (vr, t2 if version == "2.0" else t3, "input"), name
        # Discrete: a host holds a fix between its instants (fmpy does not interpolate it).
        assert v.variability == "discrete", name
        if unit is not None:
            assert v.unit == unit, name
        got = v.start in ("true", "1", True) if t2 == "Boolean" else float(v.start)
        assert got == start_value, name
        assert name in raw, name
    lat = p.var("fix.latitude")
    assert float(lat.min) == -float(lat.max) and math.isclose(math.degrees(float(lat.max)), 89.5)
    assert float(p.var("fix.longitude").max) == math.pi
    assert "applied once" in p.var("fix.valid").description
    assert "end of that step" in p.var("fix.valid").description


# -- the apply-once rule, against the core -------------------------------------------------


def test_a_fix_scenario_through_the_fmu_is_the_cores_replay(package, fix_scenario):
    """simulate --fix writes the fix columns; the FMU applies each held fix once, as the
    core's replay does (the same shared rule): every output after every step matches."""
    sc = fix_scenario
    assert sc.inputs.shape[1] == len(package.input_columns) == 16
    with start(package, sc) as inst:
        got = emlog_fmu.run_inputs(inst, sc.inputs)
    assert_matches(got, sc.ref_outputs(package.outputs), package.outputs, "fix scenario")
    k = package.outputs.index("kf.fix_updates")
    # 31 GNSS fixes (0..30 s) and 4 USBL fixes held 10 s each: 35 applied, each once.
    assert got[-1, k] == 35
    assert got[-1, package.outputs.index("kf.fix_rejected")] == 0
    # The held USBL fix at 60 s is applied at the end of its first step only.
    t = sc.inputs[:, 0] + sc.inputs[:, 1]
    steps = np.flatnonzero(np.diff(got[:, k]) > 0) + 1
    assert np.isclose(t[steps[-4:]], [60.0, 70.0, 80.0, 90.0], atol=1e-9).all()
    sn = package.outputs.index("sigma.position_north")
    # The position sigma drops to the order of the fix sigma at the fixes.
    assert got[np.argmin(np.abs(t - 30.0)), sn] < 5.0


def test_a_held_fix_is_applied_once_a_changed_one_again_and_an_invalid_one_never(package, short_scenario):
    sc = short_scenario
    rows = sc.inputs
    with start(package, sc) as inst:
        emlog_fmu.run_inputs(inst, rows[:500], record=False)
        lat, lon, h = truth_at(sc, 499)
        a = offset(lat, lon, h, 3.0, -2.0)
        set_fix(inst, *a, 5.0, True)
        emlog_fmu.run_inputs(inst, rows[500:700], record=False)
        assert counter(inst, "kf.fix_updates") == 1  # held over 200 steps: once
        lat, lon, h = truth_at(sc, 699)
        b = offset(lat, lon, h, -1.0, 2.0)
        set_fix(inst, *b, 5.0, True)
        emlog_fmu.run_inputs(inst, rows[700:800], record=False)
        assert counter(inst, "kf.fix_updates") == 2  # changed: again
        set_fix(inst, *b, 4.0, True)  # only sigma changed: a new fix
        emlog_fmu.run_inputs(inst, rows[800:810], record=False)
        assert counter(inst, "kf.fix_updates") == 3
        set_fix(inst, *a, 5.0, False)  # new values but not valid: nothing
        emlog_fmu.run_inputs(inst, rows[810:900], record=False)
        assert counter(inst, "kf.fix_updates") == 3
        assert not inst.messages(FMI2_ERROR)

    # fix.valid false throughout, whatever the values: exactly the run without fixes.
    with start(package, sc) as inst:
        set_fix(inst, *a, 5.0, False)
        got = emlog_fmu.run_inputs(inst, rows[:600])
    assert_matches(got, sc.ref_outputs(package.outputs)[:600], package.outputs, "fix.valid false")


def test_a_fix_two_kilometres_off_is_gated_and_changes_no_navigation_output(package, short_scenario):
    sc = short_scenario
    rows = sc.inputs
    with start(package, sc) as inst:
        emlog_fmu.run_inputs(inst, rows[:1000], record=False)
        lat, lon, h = truth_at(sc, 1000)
        set_fix(inst, *offset(lat, lon, h, 2000.0, 0.0), 5.0, True)
        got = emlog_fmu.run_inputs(inst, rows[1000:1400])
        assert not inst.messages(FMI2_ERROR), "a gated fix is not an FMI error"
    names = package.outputs
    ref = sc.ref_outputs(names)[1000:1400]
    assert got[-1, names.index("kf.fix_rejected")] == 1  # held 400 steps: counted once
    assert got[-1, names.index("kf.fix_updates")] == 0
    assert got[0, names.index("kf.status")] == 5
    same = [n for n in names if n.startswith(("nav.", "est.", "sigma."))]
    idx = [names.index(n) for n in same]
    assert_matches(got[:, idx], ref[:, [names.index(n) for n in same]], same, "after a gated fix")


def test_the_last_fix_applied_survives_a_saved_state(package, short_scenario):
    sc = short_scenario
    rows = sc.inputs
    with start(package, sc) as inst:
        emlog_fmu.run_inputs(inst, rows[:300], record=False)
        lat, lon, h = truth_at(sc, 300)
        fix = (*offset(lat, lon, h, 2.0, 2.0), 5.0)
        set_fix(inst, *fix, True)
        emlog_fmu.run_inputs(inst, rows[300:301], record=False)
        assert counter(inst, "kf.fix_updates") == 1
        blob = inst.snapshot()
        want = emlog_fmu.run_inputs(inst, rows[301:600])
        # Restored (from the serialized bytes), the same values set again: not applied again.
        st = inst.deserialize(blob)
        inst.set_state(st)
        inst.free_state(st)
        set_fix(inst, *fix, True)
        again = emlog_fmu.run_inputs(inst, rows[301:600])
        assert np.array_equal(again, want)
        assert counter(inst, "kf.fix_updates") == 1
    # In another instance, likewise; the held fix comes with the state.
    with start(package, sc, name="other") as other:
        st = other.deserialize(blob)
        other.set_state(st)
        other.free_state(st)
        assert other.slave.getBoolean([package.vr("fix.valid")]) == [True]
        assert other.slave.getReal([package.vr(n) for n in FIX_REALS]) == list(fix)
        assert np.array_equal(emlog_fmu.run_inputs(other, rows[301:600]), want)


@pytest.mark.parametrize(
    "name,value,why",
    [
        ("fix.latitude", math.nan, "not finite"),
        ("fix.latitude", 1.6, "plausible range"),
        ("fix.longitude", -math.inf, "not finite"),
        ("fix.longitude", 3.2, "plausible range"),
        ("fix.sigma", 0.0, "must be positive"),
        ("fix.sigma", -5.0, "must be positive"),
        ("fix.sigma", 2e5, "plausible range"),
    ],
)
def test_a_bad_fix_value_is_refused_when_set_and_changes_nothing(package, short_scenario, name, value, why):
    sc = short_scenario
    with start(package, sc) as inst:
        emlog_fmu.run_inputs(inst, sc.inputs[:100], record=False)
        before = inst.snapshot()
        n_log = len(inst.log)
        with pytest.raises(FMICallException) as e:
            inst.slave.setReal([package.vr(name)], [value])
        assert e.value.status == FMI2_ERROR
        msgs = [r.message for r in inst.log[n_log:] if r.status >= FMI2_ERROR]
        assert len(msgs) == 1 and name in msgs[0] and why in msgs[0], msgs
        assert inst.snapshot() == before
        got = emlog_fmu.run_inputs(inst, sc.inputs[100:200])
    assert_matches(got, sc.ref_outputs(package.outputs)[100:200], package.outputs, "after the refusal")


# -- FMI 3.0 and fmpy's master ---------------------------------------------------------------


def test_the_fmi3_fmu_applies_the_fixes_bit_for_bit_like_the_fmi2_fmu(package, package3, fix_scenario):
    sc = fix_scenario
    with start(package, sc) as inst:
        two = emlog_fmu.run_inputs(inst, sc.inputs)
    with Instance3(package3, instance_name="fix3") as inst3:
        inst3.initialize(sc.params, start=0.0, stop=sc.stop)
        three = emlog_fmu.run_inputs(inst3, sc.inputs)
    assert package3.outputs == package.outputs
    assert np.array_equal(two, three)


def test_simulate_fmu_holds_the_fixes_and_applies_each_once(fmu_path, package, fix_scenario):
    """fmpy's own master with the fix columns in its input table: the fix inputs are
    discrete, so fmpy holds them (no interpolation) and each fix is applied once."""
    sc = fix_scenario
    n = 4000  # 80 s
    rows = sc.inputs[:n]
    signals = input_signals(package, rows, package.inputs)
    messages = []
    result = simulate_rows(fmu_path, sc, rows, signals, package.outputs, lambda *a, m=messages: m.append(a))
    assert not [m for m in messages if m[2] >= FMI2_ERROR], messages
    ref = sc.ref_outputs(package.outputs)[:n]
    k = package.outputs.index("kf.fix_updates")
    assert result["kf.fix_updates"][-1] == ref[-1, k] == 34
    out = result_columns(result, package.outputs)[1:]
    assert_near_the_core(out, ref, package.outputs)


def test_the_position_error_of_the_figure_is_in_metres():
    lat, lon = math.radians(37.0), math.radians(127.0)
    north, east = offset(lat, lon, 0.0, 100.0, -50.0)
    dn, de = position_error_ne(np.array([north]), np.array([east]), np.array([lat]), np.array([lon]), np.array([0.0]))
    assert abs(dn[0] - 100.0) < 1e-3 and abs(de[0] + 50.0) < 1e-3
