"""Instances are independent: interleaved in one thread, and in threads of their own."""

from __future__ import annotations

import threading

import numpy as np
from emlog_ins_tools import fmu as emlog_fmu
from helpers import assert_matches, start


def test_two_instances_interleaved_step_by_step(package, short_scenario, other_scenario):
    """Two instances with different parameters and inputs, stepped alternately, each give
    exactly the core's run of their own scenario."""
    a_sc, b_sc = short_scenario, other_scenario
    n = min(len(a_sc.inputs), len(b_sc.inputs))
    names = package.outputs
    out_a, out_b = np.empty((n, len(names))), np.empty((n, len(names)))
    with start(package, a_sc, "a") as a, start(package, b_sc, "b") as b:
        for i in range(n):
            ra, rb = a_sc.inputs[i], b_sc.inputs[i]
            a.set_input_row(ra)
            b.set_input_row(rb)
            a.do_step(ra[0], ra[1])
            b.do_step(rb[0], rb[1])
            a.outputs_into(out_a[i])
            b.outputs_into(out_b[i])
    assert_matches(out_a, a_sc.ref_outputs(names)[:n], names, "instance a")
    assert_matches(out_b, b_sc.ref_outputs(names)[:n], names, "instance b")
    assert not np.array_equal(out_a, out_b)


def test_instances_in_threads(package, short_scenario, other_scenario):
    """Four instances (two per scenario) run at the same time in four threads, each on its
    own; every one matches the core's run."""
    scenarios = [short_scenario, other_scenario, short_scenario, other_scenario]
    results: list[np.ndarray | None] = [None] * len(scenarios)
    errors: list[BaseException] = []
    barrier = threading.Barrier(len(scenarios))

    def work(k: int) -> None:
        try:
            sc = scenarios[k]
            with start(package, sc, f"thread{k}") as inst:
                barrier.wait(timeout=30)
                results[k] = emlog_fmu.run_inputs(inst, sc.inputs)
        except BaseException as e:  # reported below, in the main thread
            errors.append(e)
            barrier.abort()

    threads = [threading.Thread(target=work, args=(k,)) for k in range(len(scenarios))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads), "a thread hung"
    assert not errors, errors
    names = package.outputs
    for k, sc in enumerate(scenarios):
        assert_matches(results[k], sc.ref_outputs(names), names, f"thread {k}")
