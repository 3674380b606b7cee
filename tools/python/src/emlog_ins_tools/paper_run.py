"""The paper's scenario through EmLogIns.fmu (the Python half of ``tools/run-paper``).

Usage::

    .venv/bin/python -m emlog_ins_tools.paper_run --fmu target/fmu/EmLogIns.fmu \
        --scenario out/paper/scenario --out out/paper [--no-figures] \
        [--tools target/release/emlog-ins-tools]

Reads ``SCENARIO/inputs.csv``, ``truth.csv`` and ``scenario.json`` (written by
``emlog-ins-tools simulate``), drives the FMU with fmpy's ``FMU2Slave`` — instantiate,
setupExperiment(0, duration), every parameter of scenario.json's "parameters" by name,
enter/exit initialization, then per row: the inputs of its columns (the 8 of the IMU and the
log, and the 4 of a position fix when the scenario has them, ``simulate --fix``), doStep(time,
dt), every output — and
writes into OUT:

* ``timeseries.csv``: ``time`` (end of each step, s) and every output of the FMU, SI;
* ``summary.json``: the contract of the core's ``paper`` command — ``estimation_percent``
  at 500 s and 1200 s from the FMU's ``sigma.*`` outputs, ``paper``, ``assumptions`` —
  written by ``emlog-ins-tools summarize`` from ``timeseries.csv``, the outputs after
  initialization (σ(0)) and the assumptions of this run;
* the figures (:mod:`emlog_ins_tools.plots`);

and prints the table against the paper (the CLI's). The summary's keys, the paper's figures,
the rule 100·(1 − σ(t)/σ(0)) with its rounding and the table are the core's and the CLI's
alone (src/analysis.rs, tools/cli/src/summary.rs).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from . import fmu as emlog_fmu
from . import model_description
from .fmu import Instance, Package

#: The repository's root (this file is tools/python/src/emlog_ins_tools/paper_run.py).
ROOT = Path(__file__).resolve().parents[4]
#: The table's title after the rule (the CLI's ``summarize --title``).
TITLE = "the paper's scenario through EmLogIns.fmu"


def default_tools() -> Path:
    """The ``emlog-ins-tools`` binary as ``cargo build --release`` builds it: under
    ``CARGO_TARGET_DIR`` when it is set, else ``target/`` of the repository."""
    return Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "emlog-ins-tools"


def summarize(
    tools: Path,
    timeseries: Path,
    sigma0: Path,
    out: Path,
    assumptions: Path | None = None,
    title: str = TITLE,
) -> str:
    """``emlog-ins-tools summarize``: writes ``out`` (summary.json: the estimation percentages
    at the paper's times from the ``sigma.*`` columns, the paper's figures, ``assumptions``) and
    returns the table it prints. The summary's keys, the paper's figures, the rule
    100·(1 − σ(t)/σ(0)) and its rounding are the core's and the CLI's, not repeated here."""
    cmd = [str(tools), "summarize", "--timeseries", str(timeseries), "--sigma0", str(sigma0)]
    if assumptions is not None:
        cmd += ["--assumptions", str(assumptions)]
    cmd += ["--title", title, "--out", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise ValueError(f"{tools} summarize: {done.stderr.strip()}")
    return done.stdout


def write_timeseries(path: Path, times: np.ndarray, names: list[str], outputs: np.ndarray) -> None:
    """time + every output; %.17g round-trips every float64 exactly."""
    data = np.column_stack([times, outputs])
    np.savetxt(path, data, delimiter=",", fmt="%.17g", header="time," + ",".join(names), comments="")


def _drive(fmu: Path, unzipdir: Path, params: dict, duration: float, inputs: np.ndarray):
    """Instantiates the FMU, initializes it with ``params`` and steps it through ``inputs``;
    returns (package, sigma0, outputs, loop wall time, logged warnings and errors)."""
    package = Package(fmu, unzipdir=unzipdir)
    with Instance(package, instance_name="paper") as inst:
        try:
            inst.initialize(params, start=0.0, stop=duration)
            sigma0 = inst.outputs()
            t0 = time.perf_counter()
            outputs = emlog_fmu.run_inputs(inst, inputs)
            wall = time.perf_counter() - t0
        except Exception:
            for r in inst.log:
                if r.status >= 1:
                    print(f"FMU log: {r}", file=sys.stderr)
            raise
        errors = [str(r) for r in inst.log if r.status >= 1]
        inst.slave.terminate()
    return package, sigma0, outputs, wall, errors


def run(fmu: Path, scenario_dir: Path, out_dir: Path, figures: bool = True, tools: Path | None = None) -> dict:
    """Runs the scenario through the FMU and writes OUT, the summary with ``tools``
    (emlog-ins-tools, :func:`default_tools` by default); prints the table; returns the summary."""
    columns = emlog_fmu.TIME_COLUMNS + tuple(model_description.read(fmu).names("input"))
    inputs = emlog_fmu.read_inputs(scenario_dir / "inputs.csv", columns)
    scenario = emlog_fmu.read_scenario(scenario_dir / "scenario.json")
    params = scenario["parameters"]
    duration = float(scenario.get("duration_s", inputs[-1, 0] + inputs[-1, 1]))
    end = float(inputs[-1, 0] + inputs[-1, 1])
    if end < 1200.0 - 1e-6:
        raise ValueError(f"{scenario_dir} covers {end:g} s; the paper's figures need at least 1200 s")
    out_dir.mkdir(parents=True, exist_ok=True)

    with tempfile.TemporaryDirectory(prefix="emlogins-fmu-") as unzipdir:
        package, sigma0, outputs, wall, errors = _drive(fmu, Path(unzipdir), params, duration, inputs)
    times = inputs[:, 0] + inputs[:, 1]

    names = package.outputs
    write_timeseries(out_dir / "timeseries.csv", times, names, outputs)

    dts = np.unique(inputs[:, 1])
    assumptions = {
        "method": (
            "running filter through EmLogIns.fmu (fmpy FMU2Slave): sigma(t) is the FMU's "
            "sigma.* output along the filter's own estimate, on one seeded draw of the sensor "
            "errors and sea current, with the INS started on an initial misalignment drawn "
            "from the initial sigmas (the core's 'paper' command is a covariance analysis "
            "along the exact truth instead)"
        ),
        "sigma0": "the sigma.* outputs after fmi2ExitInitializationMode, before the first fmi2DoStep",
        "estimation": "100*(1 - sigma(t)/sigma(0)) at the step end nearest t",
        "seed": scenario.get("seed"),
        "scenario": str(scenario_dir),
        "fmu": str(fmu),
        "guid": package.guid,
        "fmpy_version": getattr(emlog_fmu.fmpy, "__version__", "?"),
        "step_size_s": 1.0 / scenario["rate_hz"] if scenario.get("rate_hz") else float(np.median(inputs[:, 1])),
        "step_size_range_s": [float(dts[0]), float(dts[-1])],
        "imu_rate_hz": scenario.get("rate_hz"),
        "steps": int(len(inputs)),
        "duration_s": duration,
        "fmu_loop_wall_time_s": round(wall, 3),
        "injected": scenario.get("injected"),
        "initial_misalignment_rad": scenario.get("initial_misalignment_rad"),
        "fmu_log_warnings_and_errors": errors,
        "parameters": params,
    }
    with tempfile.TemporaryDirectory(prefix="emlogins-summary-") as tmp:
        sigma0_csv, assumptions_json = Path(tmp) / "sigma0.csv", Path(tmp) / "assumptions.json"
        write_timeseries(sigma0_csv, inputs[:1, 0], names, sigma0[None, :])
        assumptions_json.write_text(json.dumps(assumptions, indent=2) + "\n")
        table = summarize(
            tools or default_tools(), out_dir / "timeseries.csv", sigma0_csv, out_dir / "summary.json", assumptions_json
        )
    summary = json.loads((out_dir / "summary.json").read_text())

    if figures:
        from . import plots

        truth_names, truth = emlog_fmu.read_table(scenario_dir / "truth.csv")
        plots.make_figures(out_dir, package, times, outputs, sigma0, truth_names, truth, scenario, summary)
    print(f"FMU run: {len(inputs)} steps of {summary['assumptions']['step_size_s']:g} s in {wall:.1f} s (fmpy)")
    print(table, end="")
    return summary


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", type=Path, required=True, help="EmLogIns.fmu")
    ap.add_argument("--scenario", type=Path, required=True, help="directory written by emlog-ins-tools simulate")
    ap.add_argument("--out", type=Path, required=True, help="output directory (out/paper)")
    ap.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    ap.add_argument("--tools", type=Path, default=None, help="emlog-ins-tools (default: under CARGO_TARGET_DIR or target/)")
    a = ap.parse_args(argv)
    try:
        run(a.fmu, a.scenario, a.out, figures=not a.no_figures, tools=a.tools)
    except (OSError, ValueError, KeyError) as e:
        print(f"paper_run: {e}", file=sys.stderr)
        return 2
    print(f"wrote {a.out / 'summary.json'}, {a.out / 'timeseries.csv'}" + ("" if a.no_figures else " and the figures"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
