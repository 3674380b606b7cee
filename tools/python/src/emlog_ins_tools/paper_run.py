"""The paper's scenario through EmLogIns.fmu (the Python half of ``tools/run-paper``).

Usage::

    .venv/bin/python -m emlog_ins_tools.paper_run --fmu target/fmu/EmLogIns.fmu \
        --scenario out/paper/scenario --out out/paper [--no-figures]

Reads ``SCENARIO/inputs.csv``, ``truth.csv`` and ``scenario.json`` (written by
``emlog-ins-tools simulate``), drives the FMU with fmpy's ``FMU2Slave`` — instantiate,
setupExperiment(0, duration), every parameter of scenario.json's "parameters" by name,
enter/exit initialization, then per row: the 8 inputs, doStep(time, dt), every output — and
writes into OUT:

* ``timeseries.csv``: ``time`` (end of each step, s) and every output of the FMU, SI;
* ``summary.json``: the contract of the core's ``paper`` command — ``estimation_percent``
  at 500 s and 1200 s from the FMU's ``sigma.*`` outputs, ``paper``, ``assumptions``;
* the figures (:mod:`emlog_ins_tools.plots`);

and prints the table against the paper.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from . import fmu as emlog_fmu
from . import model_description
from .fmu import Instance, Package

# The summary's keys, the paper's figures, the percentage rule and the table are those of the
# core and of the CLI's ``paper`` command (src/analysis.rs: SUMMARY_KEYS, PAPER_PERCENT,
# estimation_percent; tools/cli/src/commands.rs: paper, round3, paper_table), repeated here
# until the CLI can compute them from an FMU run's time series (see tools/README.md, "Left").


#: The estimation-percentage keys of the paper's summary (the core's ``analysis::SUMMARY_KEYS``).
SUMMARY_KEYS = (
    "gyro_bias_x",
    "gyro_bias_y",
    "gyro_bias_z",
    "accel_bias_x",
    "accel_bias_y",
    "current_north",
    "current_east",
    "log_scale_factor",
    "log_bias",
    "roll",
    "pitch",
    "heading",
)
#: The paper's only numbers (the core's ``analysis::PAPER_PERCENT``): (key, time [s], percent).
PAPER_PERCENT = (
    ("gyro_bias_x", 500, 90.0),
    ("gyro_bias_y", 500, 90.0),
    ("current_north", 500, 50.0),
    ("current_east", 500, 50.0),
    ("accel_bias_x", 500, 33.0),
    ("accel_bias_y", 500, 33.0),
    ("gyro_bias_z", 500, 10.0),
    ("gyro_bias_z", 1200, 50.0),
)


def estimation_percent(
    times: np.ndarray,
    outputs: np.ndarray,
    names: Sequence[str],
    sigma0: np.ndarray,
    at: Iterable[float] = (500.0, 1200.0),
) -> dict[str, dict[str, float]]:
    """100·(1 − σ(t)/σ(0)) of every :data:`SUMMARY_KEYS` quantity from the ``sigma.*``
    outputs, at the recorded time nearest each of ``at`` (rounded to 0.001 %, like the
    core's ``paper`` command)."""
    idx = {n: i for i, n in enumerate(names)}
    res: dict[str, dict[str, float]] = {}
    for t in at:
        if not (times[0] - 1.0 <= t <= times[-1] + 1.0):
            raise ValueError(f"the run covers {times[0]:g}..{times[-1]:g} s, not t = {t:g} s (use --duration >= 1200)")
        k = int(np.argmin(np.abs(times - t)))
        m = {}
        for key in SUMMARY_KEYS:
            j = idx[f"sigma.{key}"]
            pct = 100.0 * (1.0 - outputs[k, j] / sigma0[j])
            m[key] = round(pct * 1000.0) / 1000.0
        res[f"{t:g}"] = m
    return res


def paper_percent() -> dict[str, dict[str, float]]:
    """The paper's figures as a summary.json "paper" object."""
    res: dict[str, dict[str, float]] = {"500": {}, "1200": {}}
    for key, t, p in PAPER_PERCENT:
        res[str(t)][key] = p
    return res


def paper_table(summary: dict) -> str:
    """The table 'quantity / paper 500 / ours 500 / paper 1200 / ours 1200' of a summary."""

    def cell(src: str, t: str, k: str) -> str:
        v = summary.get(src, {}).get(t, {}).get(k)
        return "-" if v is None else f"{v:.1f}"

    lines = [
        "Estimation 100*(1 - sigma(t)/sigma(0)) [%], the paper's scenario through EmLogIns.fmu",
        f"{'quantity':<18} {'paper 500':>10} {'ours 500':>10} {'paper 1200':>10} {'ours 1200':>10}",
    ]
    for k in SUMMARY_KEYS:
        lines.append(
            f"{k:<18} {cell('paper', '500', k):>10} {cell('estimation_percent', '500', k):>10} "
            f"{cell('paper', '1200', k):>10} {cell('estimation_percent', '1200', k):>10}"
        )
    return "\n".join(lines) + "\n"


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


def run(fmu: Path, scenario_dir: Path, out_dir: Path, figures: bool = True) -> dict:
    """Runs the scenario through the FMU and writes OUT; returns the summary."""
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
    summary = {
        "estimation_percent": estimation_percent(times, outputs, names, sigma0),
        "paper": paper_percent(),
        "assumptions": {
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
        },
    }
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")

    if figures:
        from . import plots

        truth_names, truth = emlog_fmu.read_table(scenario_dir / "truth.csv")
        plots.make_figures(out_dir, package, times, outputs, sigma0, truth_names, truth, scenario, summary)
    print(f"FMU run: {len(inputs)} steps of {summary['assumptions']['step_size_s']:g} s in {wall:.1f} s (fmpy)")
    return summary


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", type=Path, required=True, help="EmLogIns.fmu")
    ap.add_argument("--scenario", type=Path, required=True, help="directory written by emlog-ins-tools simulate")
    ap.add_argument("--out", type=Path, required=True, help="output directory (out/paper)")
    ap.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    a = ap.parse_args(argv)
    try:
        summary = run(a.fmu, a.scenario, a.out, figures=not a.no_figures)
    except (OSError, ValueError, KeyError) as e:
        print(f"paper_run: {e}", file=sys.stderr)
        return 2
    print(paper_table(summary), end="")
    print(f"wrote {a.out / 'summary.json'}, {a.out / 'timeseries.csv'}" + ("" if a.no_figures else " and the figures"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
