"""The manoeuvre trade study: the covariance analysis (``emlog-ins-tools covariance``, the
paper's method: the filter's covariance along the exact truth) of every cell of a grid of
trajectory (``turn.*``, ``trajectory.speed``) and filter parameters, on the same engine as the
Monte Carlo; reports the cell whose heading σ reaches the target soonest — and stays below it
to the end of the analysis — its time, the paper's own trajectory with the same parameters,
and a heat map over a 2-D grid.
"""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

import numpy as np

from . import native
from .report import heat_map
from .spec import fmt_set

ARCMIN = math.pi / 180 / 60


def covariance_cell(options: list[str]) -> dict:
    """One cell's analysis (runs on a worker)."""
    return json.loads(native.run_cli(["covariance", *options]))


def cell_options(duration: float, target: float, sets: list[tuple[str, float]], cell: dict[str, float]) -> list[str]:
    args = ["--duration", repr(duration), "--target-heading-sigma", repr(target)]
    for name, value in [*sets, *cell.items()]:
        args += ["--set", fmt_set(name, value)]
    return args


def run(
    *,
    target: float,
    grid: list[tuple[str, list[float]]],
    sets: list[tuple[str, float]],
    duration: float,
    out: Path,
    scheduler: str | None = None,
    workers: int | None = None,
    serial: bool = False,
    quiet: bool = False,
) -> dict:
    """Runs the trade study; writes plan.json, plan.md and the heat map into ``out``."""
    import itertools

    from tqdm import tqdm

    out.mkdir(parents=True, exist_ok=True)
    names = [n for n, _ in grid]
    cells = [dict(zip(names, combo)) for combo in itertools.product(*(v for _, v in grid))]
    jobs = [cell_options(duration, target, sets, c) for c in cells]
    # The paper's trajectory with the same sensors and filter: no trajectory parameter set.
    trajectory = lambda n: n.startswith("turn.") or n.startswith("trajectory.")  # noqa: E731
    paper_sets = [(n, v) for n, v in sets if not trajectory(n)]
    paper_job = cell_options(duration, target, paper_sets, {})
    start = time.perf_counter()
    bar = tqdm(total=len(jobs) + 1, unit="cell", desc="cells", disable=quiet, dynamic_ncols=True)
    results: list[dict | None] = [None] * (len(jobs) + 1)
    all_jobs = [*jobs, paper_job]
    n_workers = 1
    if serial:
        for i, j in enumerate(all_jobs):
            results[i] = covariance_cell(j)
            bar.update()
    else:
        from distributed import Client, LocalCluster, as_completed

        cluster = None
        if scheduler:
            client = Client(scheduler)
        else:
            cluster = LocalCluster(
                n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, dashboard_address=":0", silence_logs=40
            )
            client = Client(cluster)
        try:
            n_workers = len(client.nthreads())
            futures = [client.submit(covariance_cell, j, retries=3, pure=False) for j in all_jobs]
            index = {f.key: i for i, f in enumerate(futures)}
            for f in as_completed(futures):
                results[index[f.key]] = f.result()
                bar.update()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    bar.close()
    wall = time.perf_counter() - start
    paper = results[-1]
    rows = []
    for c, r in zip(cells, results[:-1]):
        rows.append({"parameters": c, "time_to_target_s": r["time_to_target_s"], "heading_sigma_rad_at": r["heading_sigma_rad_at"], "final_heading_sigma_rad": r["final_heading_sigma_rad"]})
    reached = [r for r in rows if r["time_to_target_s"] is not None]
    best = min(reached, key=lambda r: r["time_to_target_s"]) if reached else None
    order = sorted(r["time_to_target_s"] for r in reached)
    paper_t = paper["time_to_target_s"]
    paper_rank = None if paper_t is None else 1 + sum(1 for t in order if t < paper_t)
    doc = {
        "target_heading_sigma_rad": target,
        "duration_s": duration,
        "sets": [[n, v] for n, v in sets],
        "grid": [[n, list(v)] for n, v in grid],
        "cells": rows,
        "best": best,
        "cells_reaching_target": len(reached),
        "paper_trajectory": {
            "trajectory": paper["trajectory"],
            "time_to_target_s": paper_t,
            "heading_sigma_rad_at": paper["heading_sigma_rad_at"],
            "cells_faster": None if paper_t is None else paper_rank - 1,
        },
        "cli_version": native.cli_version(),
        "workers": n_workers,
        "wall_s": wall,
    }
    figures = []
    if len(grid) == 2:
        (n1, v1), (n2, v2) = grid
        g = np.full((len(v1), len(v2)), np.nan)
        for k, r in enumerate(rows):
            i, j = divmod(k, len(v2))
            if r["time_to_target_s"] is not None:
                g[i, j] = r["time_to_target_s"]
        mark = None
        pt = paper["trajectory"]
        if n1 in pt and n2 in pt and _inside(pt[n1], v1) and _inside(pt[n2], v2):
            mark = (_frac_index(pt[n2], v2), _frac_index(pt[n1], v1))
        figures.append(
            heat_map(out, g, (n1, v1), (n2, v2), f"time for the heading σ to reach {target / ARCMIN:g}′ [s] (– : not within {duration:g} s)", "figures/heatmap_time_to_target.png", mark)
        )
    doc["figures"] = figures
    (out / "plan.json").write_text(json.dumps(doc, indent=2) + "\n")
    (out / "plan.md").write_text(markdown(doc))
    return doc


def _inside(x: float, values: list[float]) -> bool:
    return min(values) <= x <= max(values)


def _frac_index(x: float, values: list[float]) -> float:
    """The fractional index of ``x`` along monotonic grid values (for the heat map's mark)."""
    idx = np.arange(len(values), dtype=float)
    v = np.asarray(values, dtype=float)
    if v[0] > v[-1]:
        v, idx = v[::-1], idx[::-1]
    return float(np.interp(x, v, idx))


def _describe(params: dict[str, float]) -> str:
    parts = []
    for n, v in params.items():
        if n.endswith(".rate"):
            parts.append(f"{n} = {v / (math.pi / 180):g} °/s")
        elif n.startswith("turn.") or n in ("trajectory.speed",):
            parts.append(f"{n} = {v:g} {'m/s' if n == 'trajectory.speed' else ('' if n == 'turn.count' else 's')}".rstrip())
        else:
            parts.append(f"{n} = {v:g}")
    return ", ".join(parts)


def markdown(doc: dict) -> str:
    """plan.md."""
    target = doc["target_heading_sigma_rad"] / ARCMIN
    lines = ["# Manoeuvre trade study", "", f"Target: heading σ ≤ {target:g}′ (covariance analysis, {doc['duration_s']:g} s)."]
    if doc["sets"]:
        lines.append("Parameters set: " + ", ".join(f"`{n}={v:g}`" for n, v in doc["sets"]) + ".")
    lines.append("")
    b = doc["best"]
    if b:
        lines.append(f"**Soonest: {_describe(b['parameters'])} — the heading σ reaches {target:g}′ at {b['time_to_target_s']:g} s** and stays below it.")
    else:
        lines.append(f"**No cell reaches {target:g}′ within {doc['duration_s']:g} s.**")
    p = doc["paper_trajectory"]
    pt = p["time_to_target_s"]
    lines += [
        "",
        f"The paper's trajectory ({_describe(p['trajectory'])}): "
        + (f"{pt:g} s; {p['cells_faster']} of {len(doc['cells'])} cells are faster." if pt is not None else f"does not reach {target:g}′ within {doc['duration_s']:g} s."),
        "",
    ]
    names = [n for n, _ in doc["grid"]]
    times = sorted({t for r in doc["cells"] for t in r["heading_sigma_rad_at"]}, key=float)
    lines += [
        "| " + " | ".join(names) + " | time to target [s] | " + " | ".join(f"σ heading at {t} s [′]" for t in times) + f" | σ heading at {doc['duration_s']:g} s [′] |",
        "|" + "---|" * (len(names) + 2 + len(times)),
    ]
    for r in doc["cells"]:
        vals = [_describe({n: r["parameters"][n]}).split(" = ")[1] for n in names]
        tt = "–" if r["time_to_target_s"] is None else f"{r['time_to_target_s']:g}"
        sig = [f"{r['heading_sigma_rad_at'][t] / ARCMIN:.1f}" for t in times]
        final = f"{r['final_heading_sigma_rad'] / ARCMIN:.1f}"
        lines.append("| " + " | ".join(vals) + f" | {tt} | " + " | ".join(sig) + f" | {final} |")
    lines.append("")
    for f in doc["figures"]:
        lines.append(f"- `{f}`")
    return "\n".join(lines) + "\n"
