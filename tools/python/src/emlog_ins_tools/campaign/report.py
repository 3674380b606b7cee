"""The aggregate of a campaign: ``report.json``, ``report.md`` and the figures.

Per grid cell, at the report times (600, 1200 and 1800 s, those the runs reach), the
percentiles of :data:`.stats.PERCENTILES` of |heading error|, |roll error|, |pitch error| and
the horizontal position error with their order-statistic confidence intervals
(:mod:`.stats`), and the consistency statistics of the Monte Carlo — computed by the command
line's ``consistency`` (``src/analysis.rs``: the one definition, the same as ``montecarlo``'s
consistency.json) from the records streamed back to it in run order.

The JSON is SI (rad, m); the Markdown shows angles in arcmin.
"""

from __future__ import annotations

import json
import math
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import native
from .engine import chunk_complete, read_failed
from .spec import Campaign, cell_dir, chunk_path
from .stats import PERCENTILES, percentile

#: The report times [s] (those within the runs' duration and on their record grid).
REPORT_TIMES = (600.0, 1200.0, 1800.0)

#: The quantities reported: (key, record column, absolute value?, unit, display unit, factor).
QUANTITIES = (
    ("heading_abs", "err_heading", "rad", "arcmin", math.pi / 180 / 60),
    ("roll_abs", "err_roll", "rad", "arcmin", math.pi / 180 / 60),
    ("pitch_abs", "err_pitch", "rad", "arcmin", math.pi / 180 / 60),
    ("position_horizontal", "err_position_horizontal", "m", "m", 1.0),
)
LABELS = {
    "heading_abs": "\\|heading error\\|",
    "roll_abs": "\\|roll error\\|",
    "pitch_abs": "\\|pitch error\\|",
    "position_horizontal": "horizontal position error",
}


@dataclass
class CellErrors:
    """The errors of one cell's runs: (runs, records) per quantity, the record times, the
    runs done in order."""

    times: np.ndarray
    runs: np.ndarray
    values: dict[str, np.ndarray]


def cell_files(campaign: Campaign, out: Path, cell: int, partial: bool = False) -> list[Path]:
    """The chunk files of a cell, in run order: all of them, or with ``partial`` those
    written so far (the runs are independent draws, so any set of whole chunks is a sample of
    the campaign)."""
    paths = [chunk_path(out, cell, first) for first, _ in campaign.chunks()]
    if partial:
        return [p for (first, count), p in zip(campaign.chunks(), paths) if chunk_complete(p, first, count)]
    missing = [p for p in paths if not p.is_file()]
    if missing:
        raise FileNotFoundError(f"{len(missing)} chunk files of cell {cell} are missing (resume the campaign): {missing[0]}")
    return paths


def read_errors(paths: list[Path]) -> CellErrors:
    """The reported errors of a cell, runs in order."""
    import pyarrow.parquet as pq

    cols = ["run", "t_s", *{c for _, c, *_ in QUANTITIES}]
    tables = [pq.read_table(p, columns=cols) for p in paths]
    run = np.concatenate([t.column("run").to_numpy() for t in tables])
    t = np.concatenate([t.column("t_s").to_numpy() for t in tables])
    runs, counts = np.unique(run, return_counts=True)
    if len(runs) == 0:
        return CellErrors(times=np.empty(0), runs=runs, values={})
    n_rec = counts[0]
    if np.any(counts != n_rec):
        raise ValueError("runs with different numbers of records")
    order = np.lexsort((t, run))
    times = t[order][:n_rec]
    values = {}
    for key, col, *_ in QUANTITIES:
        v = np.concatenate([tb.column(col).to_numpy() for tb in tables])[order].reshape(len(runs), n_rec)
        values[key] = np.abs(v)
    return CellErrors(times=times, runs=runs, values=values)


def consistency(campaign: Campaign, paths: list[Path]) -> dict:
    """``emlog-ins-tools consistency`` of a cell's runs (streamed to it in run order)."""
    import pyarrow.parquet as pq

    proc = subprocess.Popen(
        [native.cli_path(), "consistency", "--duration", repr(campaign.duration)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        header_sent = False
        for path in paths:
            table = pq.read_table(path)
            names = table.column_names[1:]
            if not header_sent:
                proc.stdin.write(native.encode_header(names))
                header_sent = True
            data = np.column_stack([table.column(n).to_numpy() for n in names]) if table.num_rows else np.empty((0, len(names)))
            run = table.column("run").to_numpy()
            failed = dict(read_failed([path]))
            starts = np.flatnonzero(np.r_[True, run[1:] != run[:-1]]) if len(run) else np.array([], dtype=int)
            bounds = list(zip(starts, [*starts[1:], len(run)]))
            frames = [(int(run[a]), native.encode_run(int(run[a]), data[a:b])) for a, b in bounds]
            frames += [(r, native.encode_failure(r, e)) for r, e in failed.items()]
            for _, frame in sorted(frames, key=lambda f: f[0]):
                proc.stdin.write(frame)
        proc.stdin.close()
        out = proc.stdout.read()
        err = proc.stderr.read()
    finally:
        rc = proc.wait()
    if rc != 0:
        raise native.NativeError(f"emlog-ins-tools consistency: {err.decode(errors='replace').strip()}")
    return json.loads(out)


def report_times(campaign: Campaign, times: np.ndarray) -> list[float]:
    """The report times the records have."""
    return [t for t in REPORT_TIMES if t <= campaign.duration + 1e-9 and np.any(np.abs(times - t) < 1e-6)]


def cell_report(campaign: Campaign, out: Path, cell: int, parameters: dict[str, float], partial: bool = False) -> tuple[dict, CellErrors]:
    """The report of one cell, and its errors (for the figures)."""
    paths = cell_files(campaign, out, cell, partial)
    errors = read_errors(paths)
    failed = read_failed(paths)
    doc = {
        "cell": cell,
        "parameters": parameters,
        "runs_done": int(len(errors.runs)),
        "runs_failed": len(failed),
        "failed": [{"run": r, "error": e} for r, e in failed[:100]],
        "percentiles": {},
        "consistency": None,
    }
    if len(errors.runs) == 0:
        return doc, errors
    for key, _, unit, *_ in QUANTITIES:
        per_time = {}
        for t in report_times(campaign, errors.times):
            k = int(np.argmin(np.abs(errors.times - t)))
            per_time[f"{t:g}"] = [percentile(errors.values[key][:, k], p).as_json() for p in PERCENTILES]
        doc["percentiles"][key] = {"unit": unit, "at_s": per_time}
    if len(errors.runs) >= 2:
        doc["consistency"] = consistency(campaign, paths)
    return doc, errors


def percentile_curves(errors: CellErrors) -> dict[str, np.ndarray]:
    """Per quantity, (len(PERCENTILES), records): the percentiles at every record time."""
    return {
        key: np.stack([np.percentile(v, p, axis=0, method="inverted_cdf") for p in PERCENTILES])
        for key, v in errors.values.items()
    }


def _fmt(x: float | None, factor: float) -> str:
    return "–" if x is None else f"{x / factor:.3g}"


def markdown(doc: dict) -> str:
    """report.md."""
    c = doc["campaign"]
    lines = [
        "# Campaign report" + (" (partial)" if doc.get("partial") else ""),
        "",
    ]
    if doc.get("partial"):
        lines += [
            f"**Partial**: the {doc['runs_total']} runs of the chunks written so far, of {doc['runs_planned']} planned "
            "(the runs are independent draws: any set of whole chunks is a sample of the campaign).",
            "",
        ]
    lines += [
        f"{doc['runs_total']} runs ({c['runs']} planned per cell, {len(doc['cells'])} cell(s)) of {c['duration']:g} s, "
        f"seed {c['seed']}, records every {c['record_every']:g} s; {doc['runs_failed']} failed. "
        f"Native code: {doc['cli_version']}.",
        "",
        "Percentiles p of the errors over the runs, with the 95 % order-statistic confidence interval "
        "[lower, upper] (– : too few runs to bound that side); angles in arcmin, position in m.",
        "",
    ]
    if c["sets"]:
        lines += ["Parameters set: " + ", ".join(f"`{n}={v:g}`" for n, v in c["sets"]), ""]
    for cell in doc["cells"]:
        params = ", ".join(f"`{n}={v:g}`" for n, v in cell["parameters"].items()) or "the defaults"
        lines += [f"## Cell {cell['cell']}: {params}", ""]
        lines += [f"{cell['runs_done']} runs done, {cell['runs_failed']} failed.", ""]
        for f in cell["failed"][:5]:
            lines.append(f"- run {f['run']} failed: {f['error']}")
        if cell["failed"]:
            lines.append("")
        if not cell["percentiles"]:
            continue
        lines += [
            "| quantity | t [s] | " + " | ".join(f"p{p:g}" for p in PERCENTILES) + " |",
            "|---|---|" + "---|" * len(PERCENTILES),
        ]
        for key, _, _, disp, factor in QUANTITIES:
            for t, ps in cell["percentiles"][key]["at_s"].items():
                cells = [f"{_fmt(p['value'], factor)} [{_fmt(p['ci_lower'], factor)}, {_fmt(p['ci_upper'], factor)}]" for p in ps]
                lines.append(f"| {LABELS[key]} [{disp}] | {t} | " + " | ".join(cells) + " |")
        lines.append("")
        cons = cell["consistency"]
        if cons:
            lines += [
                f"Consistency (the Monte Carlo's statistics, from {cons['statistics_from_s']:g} s on, at the "
                f"records' interval): rms(error/σ) within 0.7–1.4 for every group: "
                f"{'yes' if cons['rms_within_0.7_1.4'] else 'no'}; attitude and gyro-bias mean NEES within their "
                f"95 % bands: {'yes' if cons['attitude_and_gyro_nees_within_band'] else 'no'}.",
                "",
                "| group | rms(error/σ) | mean NEES at " + ", ".join(f"{a['t_s']:g}" for a in next(iter(cons["mean_nees"].values()))["at"]) + " s | 95 % band |",
                "|---|---|---|---|",
            ]
            for g, rms in cons["rms_error_over_sigma"].items():
                nees = cons["mean_nees"][g]
                means = ", ".join(f"{a['mean']:.3f}" for a in nees["at"])
                lines.append(f"| {g} | {rms:.3f} | {means} | {nees['band_95'][0]:.3f}–{nees['band_95'][1]:.3f} |")
            lines.append("")
    if doc.get("figures"):
        lines += ["## Figures", ""] + [f"- `{f}`" for f in doc["figures"]] + [""]
    return "\n".join(lines)


def figures(campaign: Campaign, out: Path, docs: list[dict], curves: list[tuple[np.ndarray, dict]]) -> list[str]:
    """The figures: the percentiles against time per cell (up to 16 cells), and, over a 2-D
    grid, a heat map of the 99.9th percentile of |heading error| at the last report time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig_dir = out / "figures"
    fig_dir.mkdir(exist_ok=True)
    written = []
    for doc, (times, cur) in zip(docs[:16], curves[:16]):
        if not cur:
            continue
        fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
        for ax, (key, _, _, disp, factor) in zip(axes.flat, QUANTITIES):
            later = times > 0  # (the position error starts at exactly 0: no log scale there)
            for i, p in enumerate(PERCENTILES):
                ax.semilogy(times[later], cur[key][i][later] / factor, label=f"p{p:g}")
            ax.set_title(LABELS[key].replace("\\", ""))
            ax.set_ylabel(disp)
            ax.grid(True, which="both", alpha=0.3)
        for ax in axes[1]:
            ax.set_xlabel("time [s]")
        axes[0, 0].legend()
        params = ", ".join(f"{n}={v:g}" for n, v in doc["parameters"].items()) or "defaults"
        fig.suptitle(f"Error percentiles over {doc['runs_done']} runs ({params})")
        fig.tight_layout()
        name = f"figures/percentiles_cell-{doc['cell']:04d}.png"
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        written.append(name)
    if len(campaign.grid) == 2 and docs and docs[0]["percentiles"]:
        (n1, v1), (n2, v2) = campaign.grid
        t = list(docs[0]["percentiles"]["heading_abs"]["at_s"])[-1]
        grid = np.full((len(v1), len(v2)), np.nan)
        for doc in docs:
            i, j = divmod(doc["cell"], len(v2))
            ps = doc["percentiles"].get("heading_abs", {}).get("at_s", {}).get(t)
            if ps:
                grid[i, j] = ps[-1]["value"] / (math.pi / 180 / 60)
        written.append(heat_map(out, grid, (n1, v1), (n2, v2), f"p99.9 of |heading error| at {t} s [arcmin]", f"figures/heatmap_heading_p99.9_{t}s.png"))
    return written


def heat_map(out: Path, grid: np.ndarray, a: tuple[str, list[float]], b: tuple[str, list[float]], title: str, name: str, mark: tuple[float, float] | None = None) -> str:
    """A heat map of ``grid`` (len(a values), len(b values)), values written in the cells."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    (n1, v1), (n2, v2) = a, b
    fig, ax = plt.subplots(figsize=(1.2 * len(v2) + 3, 0.8 * len(v1) + 2.5))
    cmap = matplotlib.colormaps["viridis_r"].with_extremes(bad="lightgrey")
    im = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto", cmap=cmap)
    ax.set_xticks(range(len(v2)), [_tick(n2, x) for x in v2])
    ax.set_yticks(range(len(v1)), [_tick(n1, x) for x in v1])
    ax.set_xlabel(_axis_label(n2))
    ax.set_ylabel(_axis_label(n1))
    for i in range(len(v1)):
        for j in range(len(v2)):
            nan = np.isnan(grid[i, j])
            txt = "–" if nan else f"{grid[i, j]:.4g}"
            ax.text(j, i, txt, ha="center", va="center", color="k" if nan else "w", fontsize=9)
    if mark is not None:
        ax.plot(*mark, marker="*", color="red", markersize=16, markeredgecolor="k", linestyle="none", label="the paper's trajectory")
        ax.legend(loc="upper right", fontsize=8)
    fig.colorbar(im, ax=ax)
    ax.set_title(title)
    fig.tight_layout()
    (out / name).parent.mkdir(exist_ok=True)
    fig.savefig(out / name, dpi=110)
    plt.close(fig)
    return name


def _is_rate(name: str) -> bool:
    return name.endswith(".rate") or name in {"noise.gyro"}


def _is_angle(name: str) -> bool:
    return name.startswith("sigma0.") and name.split(".")[1] in {"roll", "pitch", "heading"}


def _tick(name: str, x: float) -> str:
    if name.endswith(".rate"):
        return f"{x / (math.pi / 180):g}"
    if _is_angle(name):
        return f"{x / (math.pi / 180):g}"
    return f"{x:g}"


def _axis_label(name: str) -> str:
    if name.endswith(".rate"):
        return f"{name} [deg/s]"
    if _is_angle(name):
        return f"{name} [deg]"
    if name in ("turn.start", "turn.duration", "turn.gap"):
        return f"{name} [s]"
    if name == "trajectory.speed":
        return f"{name} [m/s]"
    if name == "turn.count":
        return name
    return f"{name} [SI]"


def build(campaign: Campaign, out: Path, extra: dict, partial: bool = False) -> dict:
    """Writes report.json, report.md and the figures of a complete campaign (with
    ``partial``, of the chunks written so far); returns the document."""
    docs, curves = [], []
    for c, cell in enumerate(campaign.cells()):
        doc, errors = cell_report(campaign, out, c, cell, partial)
        docs.append(doc)
        curves.append((errors.times, percentile_curves(errors) if len(errors.runs) else {}))
    doc = {
        "campaign": campaign.as_json(),
        **extra,
        "runs_total": sum(d["runs_done"] + d["runs_failed"] for d in docs),
        "runs_planned": campaign.runs * len(docs),
        "partial": partial,
        "runs_failed": sum(d["runs_failed"] for d in docs),
        "cells": docs,
    }
    doc["figures"] = figures(campaign, out, docs, curves)
    (out / "report.json").write_text(json.dumps(doc, indent=2) + "\n")
    (out / "report.md").write_text(markdown(doc))
    return doc


def cell_dirs(out: Path) -> list[Path]:
    return sorted((out / "records").glob("cell-*"))


__all__ = ["build", "cell_dir", "REPORT_TIMES"]
