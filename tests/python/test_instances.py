"""Instances are independent: interleaved in one thread, and in threads of their own."""

from __future__ import annotations

import numpy as np
from helpers import assert_matches, interleaved_outputs, run_in_threads, start


def test_two_instances_interleaved_step_by_step(package, short_scenario, other_scenario):
    """Two instances with different parameters and inputs, stepped alternately, each give
    exactly the core's run of their own scenario."""
    a_sc, b_sc = short_scenario, other_scenario
    n = min(len(a_sc.inputs), len(b_sc.inputs))
    names = package.outputs
    with start(package, a_sc, "a") as a, start(package, b_sc, "b") as b:
        out_a, out_b = interleaved_outputs(a, b, a_sc, b_sc, n)
    assert_matches(out_a, a_sc.ref_outputs(names)[:n], names, "instance a")
    assert_matches(out_b, b_sc.ref_outputs(names)[:n], names, "instance b")
    assert not np.array_equal(out_a, out_b)


def test_instances_in_threads(package, short_scenario, other_scenario):
    """Four instances (two per scenario) run at the same time in four threads, each on its
    own; every one matches the core's run."""
    scenarios = [short_scenario, other_scenario, short_scenario, other_scenario]
    results = run_in_threads(lambda sc, name: start(package, sc, name), scenarios)
    names = package.outputs
    for k, sc in enumerate(scenarios):
        assert_matches(results[k], sc.ref_outputs(names), names, f"thread {k}")
