"""The paper's scenario through the FMU with fmpy (emlog_ins_tools.paper_run, the Python half
of tools/run-paper) against the core crate's own run of the same inputs."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from emlog_ins_tools import fmu as emlog_fmu
from emlog_ins_tools import paper_run as paper_module
from helpers import PAPER_DURATION, assert_matches, start

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: The estimation-percentage keys of summary.json, in the table's order (the contract).
SUMMARY_KEYS = (
    "gyro_bias_x", "gyro_bias_y", "gyro_bias_z", "accel_bias_x", "accel_bias_y", "current_north",
    "current_east", "log_scale_factor", "log_bias", "roll", "pitch", "heading",
)  # fmt: skip
FIGURES = (
    "fig1_roll_sigma.png",
    "fig2_pitch_sigma.png",
    "fig3_heading_sigma.png",
    "attitude_error_3sigma.png",
    "sensor_errors_3sigma.png",
    "estimation_percent.png",
    "position_error_3sigma.png",
)


@pytest.fixture(scope="module")
def paper_run(fmu_path, tools_bin, paper_scenario, tmp_path_factory):
    """emlog_ins_tools.paper_run on the full 1500 s paper scenario (75,000 steps), with the figures."""
    out = tmp_path_factory.mktemp("paper_out")
    t0 = time.perf_counter()
    summary = paper_module.run(fmu_path, paper_scenario.dir, out, figures=True, tools=tools_bin)
    return out, summary, time.perf_counter() - t0


def test_paper_scenario_through_the_fmu_matches_the_core_run(paper_run, paper_scenario):
    """Every output after every one of the 75,000 steps of the full 1500 s scenario agrees
    with the core's replay to 1e-9 relative (bit-identical in practice)."""
    out, _, _ = paper_run
    names, data = emlog_fmu.read_table(out / "timeseries.csv")
    sc = paper_scenario
    assert names == sc.ref_names, "timeseries.csv columns are not time + the core's OUTPUTS"
    assert len(data) == len(sc.inputs) == int(round(PAPER_DURATION * 50))
    assert_matches(data, sc.ref, names, "FMU vs core replay")
    assert data[-1, 0] == pytest.approx(PAPER_DURATION, abs=1e-9)


def test_paper_summary_follows_the_contract(paper_run, paper_scenario, package, tools_bin, tmp_path):
    out, summary, _ = paper_run
    text = (out / "summary.json").read_text()
    on_disk = json.loads(text)
    assert on_disk == json.loads(json.dumps(summary))
    assert text == json.dumps(on_disk, indent=2) + "\n", "summary.json is json.dumps(..., indent=2)"
    assert list(on_disk) == ["estimation_percent", "paper", "assumptions"]
    keys = set(SUMMARY_KEYS)
    assert list(on_disk["estimation_percent"]) == ["500", "1200"]
    for t in ("500", "1200"):
        assert tuple(on_disk["estimation_percent"][t]) == SUMMARY_KEYS
    assert on_disk["paper"] == {
        "500": {"gyro_bias_x": 90.0, "gyro_bias_y": 90.0, "current_north": 50.0, "current_east": 50.0,
                "accel_bias_x": 33.0, "accel_bias_y": 33.0, "gyro_bias_z": 10.0},
        "1200": {"gyro_bias_z": 50.0},
    }  # fmt: skip
    a = on_disk["assumptions"]
    assert a["seed"] == 1 and a["guid"] == package.guid
    assert a["parameters"] == paper_scenario.params
    assert a["fmu_log_warnings_and_errors"] == []

    # The percentages are 100(1 - sigma(t)/sigma(0)) of the core's own sigma at t, with
    # sigma(0) the FMU's sigma after initialization, which is the configured initial sigma.
    sc = paper_scenario
    with start(package, sc) as inst:
        sigma0 = dict(zip(package.outputs, inst.outputs(), strict=True))
    p = sc.params
    for key, par in (("roll", "sigma0.roll"), ("pitch", "sigma0.pitch"), ("heading", "sigma0.heading"),
                     ("gyro_bias_z", "sigma0.gyro_bias"), ("accel_bias_x", "sigma0.accel_bias"),
                     ("log_scale_factor", "sigma0.log_scale_factor"), ("log_bias", "sigma0.log_bias"),
                     ("current_north", "sigma0.current")):  # fmt: skip
        assert sigma0[f"sigma.{key}"] == pytest.approx(p[par], rel=1e-6), key
    ref_t = sc.ref[:, 0]
    col = {n: i for i, n in enumerate(sc.ref_names)}
    for t in (500, 1200):
        k = int(np.argmin(np.abs(ref_t - t)))
        assert abs(ref_t[k] - t) < 1e-6
        for key in keys:
            expect = 100.0 * (1.0 - sc.ref[k, col[f"sigma.{key}"]] / sigma0[f"sigma.{key}"])
            assert on_disk["estimation_percent"][str(t)][key] == pytest.approx(expect, abs=1e-3), (t, key)
    # The CLI's summarize on the run's time series and these sigma(0) gives the same
    # percentages, and its table prints every key against the paper.
    sigma0_csv = tmp_path / "sigma0.csv"
    paper_module.write_timeseries(sigma0_csv, np.zeros(1), package.outputs, np.array([[sigma0[n] for n in package.outputs]]))
    again = tmp_path / "summary.json"
    table = paper_module.summarize(tools_bin, out / "timeseries.csv", sigma0_csv, again)
    redone = json.loads(again.read_text())
    assert redone["estimation_percent"] == on_disk["estimation_percent"]
    assert redone["paper"] == on_disk["paper"] and "assumptions" not in redone
    lines = table.splitlines()
    assert lines[0].endswith(", " + paper_module.TITLE)
    assert lines[1].split() == ["quantity", "paper", "500", "ours", "500", "paper", "1200", "ours", "1200"]
    assert [line.split()[0] for line in lines[2:]] == list(SUMMARY_KEYS)


def test_paper_figures_are_written(paper_run):
    out, _, _ = paper_run
    for name in FIGURES:
        data = (out / name).read_bytes()
        assert data.startswith(PNG_SIGNATURE), name
        assert len(data) > 20_000, f"{name} is suspiciously small"


def test_the_fmu_loop_is_fast(paper_run):
    """75,000 fmpy steps (8 inputs set, a step, 42 outputs read each) well under a minute."""
    _, summary, total = paper_run
    assert summary["assumptions"]["fmu_loop_wall_time_s"] < 30.0
    assert total < 60.0
