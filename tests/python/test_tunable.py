"""The tunable parameters (the noise densities ``noise.*`` and the gate ``kf.gate``) change
between steps in both FMI versions: a change takes effect at the next update (the process
noise at the next covariance propagation, a grid point up to it) and not before; a fixed
parameter stays refused between steps."""

from __future__ import annotations

import numpy as np
import pytest
from emlog_ins_tools import fmu as emlog_fmu
from emlog_ins_tools.fmu import Instance
from emlog_ins_tools.fmu3 import Instance3
from fmpy.fmi1 import FMICallException

N_BEFORE = 300


def started(pkg, cls, sc, name):
    inst = cls(pkg, instance_name=name)
    inst.initialize(sc.params, start=0.0, stop=sc.stop)
    emlog_fmu.run_inputs(inst, sc.inputs[:N_BEFORE], record=False)
    return inst


@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("name,new", [("noise.log", 3.0), ("noise.gyro", 1e-4), ("kf.gate", 0.1)])
def test_a_tuned_parameter_takes_effect_at_the_next_update(package, package3, short_scenario, version, name, new):
    sc = short_scenario
    pkg, cls = (package, Instance) if version == "2.0" else (package3, Instance3)
    updates = pkg.outputs.index("kf.updates")
    with started(pkg, cls, sc, "tuned") as tuned, started(pkg, cls, sc, "plain") as plain:
        tuned.set_parameters({name: new})
        u0 = plain.outputs()[updates]
        rows = sc.inputs[N_BEFORE:]
        a = emlog_fmu.run_inputs(tuned, rows)
        b = emlog_fmu.run_inputs(plain, rows)
        assert not tuned.messages(1), tuned.messages(1)
        # The first update after the change; the log noise and the gate act there, the
        # process noise at the first covariance propagation (a grid point, at most 1 s apart)
        # up to it: nothing changes at once, and the change shows by the update.
        first = int(np.argmax(b[:, updates] > u0))
        assert first > 0, "no update in the rows after the change, or one at once"
        differ = np.flatnonzero(np.any(a.view(np.uint64) != b.view(np.uint64), axis=1))
        assert len(differ) > 0, "no effect"
        if name.startswith("noise.") and name != "noise.log":
            assert 0 < differ[0] <= first, (differ[0], first)
        else:
            assert differ[0] == first, (differ[0], first)
        if name == "kf.gate":
            rejected = pkg.outputs.index("kf.rejected")
            assert a[first, rejected] == b[first, rejected] + 1


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_a_fixed_parameter_is_refused_between_steps(package, package3, short_scenario, version):
    pkg, cls = (package, Instance) if version == "2.0" else (package3, Instance3)
    with started(pkg, cls, short_scenario, "fixed") as inst:
        before = inst.snapshot()
        with pytest.raises(FMICallException):
            inst.set_parameters({"kf.period": 2.0})
        assert any("kf.period" in m and "fixed" in m for m in inst.messages(3))
        with pytest.raises(FMICallException):
            inst.set_parameters({"kf.max_rejections": 3})
        assert inst.snapshot() == before
