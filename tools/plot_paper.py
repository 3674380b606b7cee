"""The figures of the paper's run through EmLogIns.fmu (matplotlib, Agg backend).

Called by ``tools/fmu_run.py``; writes into the output directory:

* ``fig1_roll_sigma.png``, ``fig2_pitch_sigma.png``, ``fig3_heading_sigma.png`` — the roll,
  pitch and heading 1σ in arcmin against time (the paper's Figures 1–3; initial 60/60/300');
* ``attitude_error_3sigma.png`` — the actual attitude error (FMU estimate − truth) with ±3σ;
* ``sensor_errors_3sigma.png`` — estimate − injected truth of every sensor-error and current
  state with ±3σ;
* ``estimation_percent.png`` — 100·(1 − σ(t)/σ(0)) of every sensor-error and current state,
  with the paper's figures marked.

The vehicle's turns (|heading rate| > 0.5 °/s in the truth) are shaded in every time plot.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ARCMIN = math.pi / (180.0 * 60.0)  # rad
DEG_PER_HOUR = math.pi / 180.0 / 3600.0  # rad/s
G0 = 9.80665  # m/s²
MILLI_G = G0 / 1000.0  # m/s²

#: Sensor-error and current states: (key, title, unit label, SI per display unit).
SENSOR_STATES = (
    ("gyro_bias_x", "gyro bias x", "deg/h", DEG_PER_HOUR),
    ("gyro_bias_y", "gyro bias y", "deg/h", DEG_PER_HOUR),
    ("gyro_bias_z", "gyro bias z", "deg/h", DEG_PER_HOUR),
    ("accel_bias_x", "accelerometer bias x", "mg", MILLI_G),
    ("accel_bias_y", "accelerometer bias y", "mg", MILLI_G),
    ("log_scale_factor", "log scale-factor error", "%", 0.01),
    ("log_bias", "log bias", "m/s", 1.0),
    ("current_north", "sea current north", "m/s", 1.0),
    ("current_east", "sea current east", "m/s", 1.0),
)


def _wrap_pi(x: np.ndarray) -> np.ndarray:
    return (x + np.pi) % (2.0 * np.pi) - np.pi


def _turns(t: np.ndarray, heading: np.ndarray, threshold_deg_s: float = 0.5) -> list[tuple[float, float]]:
    rate = np.gradient(np.unwrap(heading), t)
    turning = np.abs(rate) > math.radians(threshold_deg_s)
    spans = []
    start = None
    for i, on in enumerate(turning):
        if on and start is None:
            start = t[i]
        elif not on and start is not None:
            spans.append((start, t[i]))
            start = None
    if start is not None:
        spans.append((start, t[-1]))
    return spans


def _shade(ax, spans, label: bool) -> None:
    for k, (a, b) in enumerate(spans):
        ax.axvspan(a, b, color="0.85", zorder=0, label="turn" if (label and k == 0) else None)


def make_figures(
    out_dir: Path,
    times: np.ndarray,
    names: Sequence[str],
    outputs: np.ndarray,
    sigma0: np.ndarray,
    truth_names: Sequence[str],
    truth: np.ndarray,
    scenario: dict,
    summary: dict,
) -> list[Path]:
    """Writes every figure; returns their paths."""
    out_dir = Path(out_dir)
    col = {n: i for i, n in enumerate(names)}
    tcol = {n: i for i, n in enumerate(truth_names)}
    if len(truth) != len(times) or not np.allclose(truth[:, tcol["time"]], times, rtol=0, atol=1e-6):
        raise ValueError("truth.csv and the FMU run are not on the same time grid")
    t = times
    t_all = np.concatenate([[0.0], t])
    spans = _turns(t, truth[:, tcol["heading"]])
    seed = scenario.get("seed")
    src = f"EmLogIns.fmu via fmpy, seed {seed}"
    written = []

    def y(name: str, with_initial: bool = True) -> np.ndarray:
        v = outputs[:, col[name]]
        return np.concatenate([[sigma0[col[name]]], v]) if with_initial else v

    def save(fig, name: str) -> None:
        p = out_dir / name
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)

    # Figures 1-3: attitude 1-sigma in arcmin.
    for num, (key, label) in enumerate((("roll", "Roll"), ("pitch", "Pitch"), ("heading", "Heading")), start=1):
        fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
        s = y(f"sigma.{key}") / ARCMIN
        _shade(ax, spans, label=True)
        ax.plot(t_all, s, color="C0", label=f"1σ {key} error (FMU sigma.{key})")
        ax.set_xlim(0, t[-1])
        ax.set_ylim(0, s[0] * 1.05)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{key} error 1σ [arcmin]")
        ax.set_title(f"Figure {num}: {label} error estimation, 1σ (initial {s[0]:.0f} arcmin)\n{src}")
        ax.grid(True, alpha=0.4)
        for tt in (500.0, 1200.0):
            k = int(np.argmin(np.abs(t - tt)))
            ax.plot([t[k]], [s[k + 1]], "o", color="C3")
            ax.annotate(
                f"{s[k + 1]:.2f}' at {tt:.0f} s",
                (t[k], s[k + 1]),
                textcoords="offset points",
                xytext=(6, 10),
                fontsize=9,
            )
        ax.legend(loc="upper right")
        save(fig, f"fig{num}_{key}_sigma.png")

    # Actual attitude error with its +-3 sigma band.
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True, layout="constrained")
    for ax, key in zip(axes, ("roll", "pitch", "heading"), strict=True):
        err = _wrap_pi(outputs[:, col[f"nav.{key}"]] - truth[:, tcol[key]]) / ARCMIN
        s3 = 3.0 * outputs[:, col[f"sigma.{key}"]] / ARCMIN
        _shade(ax, spans, label=(key == "roll"))
        ax.fill_between(t, -s3, s3, color="C0", alpha=0.2, label="±3σ (FMU)")
        ax.plot(t, err, color="C3", lw=1.0, label="error = estimate − truth")
        ax.set_ylabel(f"{key} error [arcmin]")
        lim = max(np.max(np.abs(err[len(err) // 10 :])), np.max(s3[len(s3) // 10 :])) * 1.3
        ax.set_ylim(-lim, lim)
        ax.set_title(f"{key}", loc="left", fontsize=10)
        ax.grid(True, alpha=0.4)
    axes[0].legend(loc="upper right", ncols=3, fontsize=9)
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(0, t[-1])
    fig.suptitle(f"Attitude error of the FMU's estimate against truth, with ±3σ ({src})")
    save(fig, "attitude_error_3sigma.png")

    # Sensor errors and current: estimate - injected truth.
    inj = scenario.get("injected", {})
    truth_value = {
        "gyro_bias_x": inj["gyro_bias"][0],
        "gyro_bias_y": inj["gyro_bias"][1],
        "gyro_bias_z": inj["gyro_bias"][2],
        "accel_bias_x": inj["accel_bias"][0],
        "accel_bias_y": inj["accel_bias"][1],
        "log_scale_factor": inj["log_scale_factor"],
        "log_bias": inj["log_bias"],
        "current_north": truth[:, tcol["current_north"]],
        "current_east": truth[:, tcol["current_east"]],
    }
    fig, axes = plt.subplots(3, 3, figsize=(14, 10), sharex=True, layout="constrained")
    for ax, (key, title, unit, scale) in zip(axes.flat, SENSOR_STATES, strict=True):
        err = (outputs[:, col[f"est.{key}"]] - truth_value[key]) / scale
        s3 = 3.0 * outputs[:, col[f"sigma.{key}"]] / scale
        _shade(ax, spans, label=(key == "gyro_bias_x"))
        ax.fill_between(t, -s3, s3, color="C0", alpha=0.2, label="±3σ (FMU)")
        ax.plot(t, err, color="C3", lw=1.0, label="estimate − truth")
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(f"error [{unit}]")
        ax.grid(True, alpha=0.4)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
        ax.set_xlim(0, t[-1])
    axes[0, 0].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"Sensor-error and current estimates against the injected truth, with ±3σ ({src})")
    save(fig, "sensor_errors_3sigma.png")

    # Estimation percentage of every sensor-error and current state.
    fig, ax = plt.subplots(figsize=(10, 6), layout="constrained")
    _shade(ax, spans, label=True)
    paper = summary.get("paper", {})
    colour = {}
    for k, (key, title, _, _) in enumerate(SENSOR_STATES):
        colour[key] = f"C{k}"
        s = y(f"sigma.{key}")
        pct = 100.0 * (1.0 - s / s[0])
        ax.plot(t_all, pct, color=colour[key], lw=1.4, label=title)
    # The paper's points: states that share a figure (gyro x/y, accel x/y, current N/E) are
    # drawn side by side, each in its state's colour, and labelled once.
    for tt, points in paper.items():
        groups: dict[float, list[str]] = {}
        for key, p in points.items():
            if key in colour:
                groups.setdefault(p, []).append(key)
        for p, keys in groups.items():
            for j, key in enumerate(keys):
                x = float(tt) + 14.0 * (j - (len(keys) - 1) / 2)
                ax.plot([x], [p], marker="*", ms=13, color=colour[key], mec="k", mew=0.6, ls="none", zorder=5)
            right = float(tt) < 0.6 * t[-1]
            ax.annotate(f"paper {p:g} %", (float(tt), p), textcoords="offset points", xytext=(16 if right else -16, -4),
                        ha="left" if right else "right", fontsize=8, color="0.2")  # fmt: skip
    ax.plot(
        [], [], marker="*", ms=13, color="w", mec="k", mew=0.6, ls="none", label="paper (Yu & Jeon), state's colour"
    )
    ax.axvline(500, color="0.5", ls=":", lw=1)
    ax.axvline(1200, color="0.5", ls=":", lw=1)
    ax.set_xlim(0, t[-1])
    ax.set_ylim(-5, 100)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("estimation 100·(1 − σ(t)/σ(0)) [%]")
    ax.set_title(f"Estimation of the sensor errors and sea current ({src})")
    ax.grid(True, alpha=0.4)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=9)
    save(fig, "estimation_percent.png")
    return written
