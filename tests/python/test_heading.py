"""An unknown initial heading through the FMU: the bank of heading hypotheses
(``init.heading_unknown``) runs as the core's replay does, reports its live hypotheses and
aligns, its heading error within 3 sigma of the truth; its state, saved and restored while
hypotheses are live, continues identically."""

from __future__ import annotations

import math

import numpy as np
import pytest
from emlog_ins_tools import fmu as emlog_fmu
from helpers import assert_matches, make_scenario, start

DURATION = 900.0


@pytest.fixture(scope="module")
def unknown_scenario(tools_bin, tmp_path_factory):
    """900 s of the paper's trajectory from a uniformly drawn initial heading (the filter told
    it knows nothing of it)."""
    return make_scenario(tools_bin, tmp_path_factory.mktemp("unknown"), 31, DURATION, sets=("init.heading_unknown=1",))


def test_the_bank_runs_in_the_fmu_as_in_the_core_and_aligns(package, unknown_scenario):
    sc = unknown_scenario
    assert sc.params["init.heading_unknown"] in (True, 1, 1.0)
    with start(package, sc) as inst:
        got = emlog_fmu.run_inputs(inst, sc.inputs)
    assert_matches(got, sc.ref_outputs(package.outputs), package.outputs, "unknown heading")
    col = {n: i for i, n in enumerate(package.outputs)}
    hyp = got[:, col["kf.heading_hypotheses"]]
    assert hyp[0] == 36, hyp[0]
    assert hyp[-1] < hyp[0]
    assert np.all(np.diff(hyp) <= 0), "hypotheses are only ever dropped"
    # The heading error against the truth, within 3 sigma from 300 s on.
    names, truth = emlog_fmu.read_table(sc.dir / "truth.csv")
    true_heading = truth[:, names.index("heading")]
    err = np.angle(np.exp(1j * (got[:, col["nav.heading"]] - true_heading)))
    sigma = got[:, col["sigma.heading"]]
    t = sc.inputs[:, 0] + sc.inputs[:, 1]
    late = t >= 300.0
    assert np.all(np.abs(err[late]) < 3.0 * sigma[late]), float(np.max(np.abs(err[late]) / sigma[late]))
    assert abs(err[-1]) < math.radians(3.0)
    # Aligned means the heading sigma is below align.heading_sigma.
    aligned = got[:, col["kf.aligned"]]
    limit = float(sc.params.get("align.heading_sigma", math.radians(1.0)))
    assert np.array_equal(aligned != 0.0, sigma < limit)


def test_a_state_with_live_hypotheses_is_saved_and_restored(package, unknown_scenario):
    sc = unknown_scenario
    n = 3000  # 60 s: hypotheses still live
    with start(package, sc, name="a") as a, start(package, sc, name="b") as b:
        emlog_fmu.run_inputs(a, sc.inputs[:n], record=False)
        col = package.outputs.index("kf.heading_hypotheses")
        assert a.outputs()[col] > 1
        blob = a.snapshot()
        b.set_state(b.deserialize(blob))
        rest = sc.inputs[n : n + 1500]
        got_a = emlog_fmu.run_inputs(a, rest)
        got_b = emlog_fmu.run_inputs(b, rest)
    assert np.array_equal(got_a, got_b)
