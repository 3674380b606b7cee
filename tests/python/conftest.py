"""Fixtures of the FMU tests: the packaged FMU, the tools binary, simulated scenarios and the
core crate's own run of each (``emlog-ins-tools replay``), to compare the FMU against."""

from __future__ import annotations

from pathlib import Path

import pytest
from emlog_ins_tools.fmu3 import Package3
from helpers import FMU3, PAPER_DURATION, PAPER_SEED, TOOLS, Package, Scenario, built_fmu, make_scenario, run


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    """target/fmu/EmLogIns.fmu, from the current sources.

    tools/build-fmu is always called once a session (:func:`helpers.built_fmu`): the FMU and
    the tools binary of :func:`tools_bin` must be built from the same core, or the comparisons
    with the core's run would compare two versions of the filter."""
    return built_fmu()


@pytest.fixture(scope="session")
def tools_bin() -> Path:
    """The emlog-ins-tools binary (cargo keeps it in step with the core)."""
    run(["cargo", "build", "--release", "--quiet", "-p", "emlog-ins-tools"])
    assert TOOLS.is_file()
    return TOOLS


@pytest.fixture(scope="session")
def package(fmu_path, tmp_path_factory) -> Package:
    """The FMU, extracted once for the session."""
    return Package(fmu_path, unzipdir=tmp_path_factory.mktemp("fmu"))


@pytest.fixture(scope="session")
def fmu3_path() -> Path:
    """target/fmu/fmi3/EmLogIns.fmu (built by the same tools/build-fmu call as the FMI 2.0 one)."""
    built_fmu()
    return FMU3


@pytest.fixture(scope="session")
def package3(fmu3_path, tmp_path_factory) -> Package3:
    """The FMI 3.0 FMU, extracted once for the session."""
    return Package3(fmu3_path, unzipdir=tmp_path_factory.mktemp("fmu3"))


@pytest.fixture(scope="session")
def short_scenario(tools_bin, tmp_path_factory) -> Scenario:
    """120 s of the paper's scenario at 50 Hz (seed 7): 6000 steps, two log-update periods in
    the first turn."""
    return make_scenario(tools_bin, tmp_path_factory.mktemp("short"), seed=7, duration=120.0)


@pytest.fixture(scope="session")
def other_scenario(tools_bin, tmp_path_factory) -> Scenario:
    """A different 120 s scenario: another seed and another Kalman period (so a second
    instance has other parameters as well as other inputs)."""
    return make_scenario(tools_bin, tmp_path_factory.mktemp("other"), seed=8, duration=120.0, sets=("kf.period=1.5",))


@pytest.fixture(scope="session")
def paper_scenario(tools_bin, tmp_path_factory) -> Scenario:
    """The paper's scenario exactly as tools/run-paper simulates it (seed 1, 1500 s)."""
    return make_scenario(tools_bin, tmp_path_factory.mktemp("paper"), seed=PAPER_SEED, duration=PAPER_DURATION)


@pytest.fixture(scope="session")
def fix_scenario(tools_bin, tmp_path_factory) -> Scenario:
    """120 s with position fixes (seed 9): GNSS every 1 s for the first 30 s, then a USBL-like
    fix every 10 s from 60 s to 90 s, each held in inputs.csv until the next; σ 5 m."""
    return make_scenario(
        tools_bin, tmp_path_factory.mktemp("fixes"), seed=9, duration=120.0, fixes=("0:30:1", "60:90:10"), fix_sigma=5.0
    )
