"""The figures of the paper's run through EmLogIns.fmu (matplotlib, Agg backend).

Called by :mod:`emlog_ins_tools.paper_run`; writes into the output directory:

* ``fig1_roll_sigma.png``, ``fig2_pitch_sigma.png``, ``fig3_heading_sigma.png`` — the roll,
  pitch and heading 1σ in arcmin against time (the paper's Figures 1–3; initial 60/60/300');
* ``attitude_error_3sigma.png`` — the actual attitude error (FMU estimate − truth) with ±3σ;
* ``sensor_errors_3sigma.png`` — estimate − injected truth of every sensor-error and current
  state with ±3σ;
* ``estimation_percent.png`` — 100·(1 − σ(t)/σ(0)) of every sensor-error and current state,
  with the paper's figures marked;
* ``position_error_3sigma.png`` — the horizontal position error (FMU ``nav.latitude``,
  ``nav.longitude`` − truth, north and east in metres) with ±3σ from ``sigma.position_north``
  and ``sigma.position_east``; the position fixes applied (``kf.fix_updates``) are marked
  (without fixes it shows the log-only growth).

The vehicle's turns (|heading rate| > 0.5 °/s in the truth) are shaded in every time plot.

What is plotted comes from the FMU's model description: the attitude states are the
``sigma.*`` outputs in rad that have a ``nav.*`` output (roll, pitch, heading), the sensor-error
and current states the ``est.*`` outputs that have a ``sigma.*`` output, in model-description
order, titled by their description; each is shown in the display unit of :data:`PLOT_UNITS`
for its SI unit, else in its own display unit from the model description. The truth of an
``est.KEY`` is the truth.csv column KEY, else scenario.json's ``injected`` KEY, or element
x/y/z of ``injected`` BASE for KEY = BASE_x/_y/_z.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ARCMIN = math.pi / (180.0 * 60.0)  # rad
G0 = 9.80665  # m/s²
#: WGS-84 semi-major axis [m] and first eccentricity squared (the core's src/earth.rs).
WGS84_A = 6_378_137.0
WGS84_E2 = (1.0 / 298.257_223_563) * (2.0 - 1.0 / 298.257_223_563)

#: The figures' display units where they are not the model description's: SI unit ->
#: (label, SI per display unit). Angles in arcmin as in the paper's Figures 1-3.
PLOT_UNITS = {
    "rad": ("arcmin", ARCMIN),
    "m/s2": ("mg", G0 / 1000.0),
    "1": ("%", 0.01),
}


@dataclass(frozen=True)
class State:
    """A plotted state: its key (``sigma.KEY``), title and display unit."""

    key: str
    title: str
    unit: str
    scale: float  # SI per display unit


def _title(description: str) -> str:
    """'estimated gyro bias, body x (measured = true + bias)' -> 'gyro bias, body x'."""
    t = re.sub(r"^estimated\s+", "", description)
    return re.sub(r"\s*\(measured.*\)$", "", t).strip()


def _state(md, key: str, title: str) -> State:
    v = md[f"sigma.{key}"]
    if v.unit in PLOT_UNITS:
        unit, scale = PLOT_UNITS[v.unit]
    elif v.display_unit:
        unit, scale = v.display_unit, 1.0 / md.display_factor(v.name)
    else:
        unit, scale = v.unit or "", 1.0
    return State(key, title, unit, scale)


def attitude_states(md) -> list[State]:
    """roll, pitch, heading: the ``sigma.*`` outputs in rad with a ``nav.*`` output."""
    outputs = md.names("output")
    return [
        _state(md, n[len("sigma.") :], n[len("sigma.") :])
        for n in outputs
        if n.startswith("sigma.") and md[n].unit == "rad" and "nav." + n[len("sigma.") :] in outputs
    ]


def sensor_states(md) -> list[State]:
    """The sensor-error and current states: the ``est.*`` outputs with a ``sigma.*`` output."""
    outputs = md.names("output")
    return [
        _state(md, n[len("est.") :], _title(md[n].description))
        for n in outputs
        if n.startswith("est.") and "sigma." + n[len("est.") :] in outputs
    ]


def injected_truth(key: str, injected: dict, truth: np.ndarray, tcol: dict[str, int]):
    """The true value of ``est.KEY``: a truth.csv column, or what scenario.json injected."""
    if key in tcol:
        return truth[:, tcol[key]]
    if key in injected:
        return injected[key]
    m = re.fullmatch(r"(.+)_([xyz])", key)
    if m and m.group(1) in injected:
        return injected[m.group(1)]["xyz".index(m.group(2))]
    raise KeyError(f"no truth for est.{key} in truth.csv or scenario.json's injected values")


def _wrap_pi(x: np.ndarray) -> np.ndarray:
    return (x + np.pi) % (2.0 * np.pi) - np.pi


def position_error_ne(
    lat: np.ndarray, lon: np.ndarray, true_lat: np.ndarray, true_lon: np.ndarray, height: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The horizontal position error (estimate − truth) north and east [m]: the latitude and
    longitude differences times the WGS-84 meridian and transverse radii (+ height) at the
    true latitude, as the core's position error states δp_N, δp_E are defined."""
    s2 = np.sin(true_lat) ** 2
    d = 1.0 - WGS84_E2 * s2
    rm = WGS84_A * (1.0 - WGS84_E2) / (d * np.sqrt(d)) + height
    rt = WGS84_A / np.sqrt(d) + height
    return (lat - true_lat) * rm, _wrap_pi(lon - true_lon) * rt * np.cos(true_lat)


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
    package,
    times: np.ndarray,
    outputs: np.ndarray,
    sigma0: np.ndarray,
    truth_names: Sequence[str],
    truth: np.ndarray,
    scenario: dict,
    summary: dict,
) -> list[Path]:
    """Writes every figure of a run of ``package`` (an :class:`emlog_ins_tools.fmu.Package`:
    ``outputs`` has its outputs' columns); returns their paths."""
    out_dir = Path(out_dir)
    md = package.description
    col = {n: i for i, n in enumerate(package.outputs)}
    attitude = attitude_states(md)
    sensors = sensor_states(md)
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
    for num, st in enumerate(attitude, start=1):
        key, label = st.key, st.key.capitalize()
        fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
        s = y(f"sigma.{key}") / st.scale
        _shade(ax, spans, label=True)
        ax.plot(t_all, s, color="C0", label=f"1σ {key} error (FMU sigma.{key})")
        ax.set_xlim(0, t[-1])
        ax.set_ylim(0, s[0] * 1.05)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{key} error 1σ [{st.unit}]")
        ax.set_title(f"Figure {num}: {label} error estimation, 1σ (initial {s[0]:.0f} {st.unit})\n{src}")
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
    fig, axes = plt.subplots(len(attitude), 1, figsize=(9, 3 * len(attitude)), sharex=True, layout="constrained")
    for ax, st in zip(axes, attitude, strict=True):
        key = st.key
        err = _wrap_pi(outputs[:, col[f"nav.{key}"]] - truth[:, tcol[key]]) / st.scale
        s3 = 3.0 * outputs[:, col[f"sigma.{key}"]] / st.scale
        _shade(ax, spans, label=(st is attitude[0]))
        ax.fill_between(t, -s3, s3, color="C0", alpha=0.2, label="±3σ (FMU)")
        ax.plot(t, err, color="C3", lw=1.0, label="error = estimate − truth")
        ax.set_ylabel(f"{key} error [{st.unit}]")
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
    ncols = 3
    nrows = -(-len(sensors) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(14, 10 * nrows / 3), sharex=True, squeeze=False,
                             layout="constrained")  # fmt: skip
    for ax in axes.flat[len(sensors) :]:
        ax.set_visible(False)
    for ax, st in zip(axes.flat, sensors, strict=False):
        key, title, unit, scale = st.key, st.title, st.unit, st.scale
        err = (outputs[:, col[f"est.{key}"]] - injected_truth(key, inj, truth, tcol)) / scale
        s3 = 3.0 * outputs[:, col[f"sigma.{key}"]] / scale
        _shade(ax, spans, label=(st is sensors[0]))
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
    for k, st in enumerate(sensors):
        key, title = st.key, st.title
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

    # Horizontal position error with its +-3 sigma band (log only: the growth; with fixes:
    # the drops at each fix).
    north, east = position_error_ne(
        outputs[:, col["nav.latitude"]],
        outputs[:, col["nav.longitude"]],
        truth[:, tcol["latitude"]],
        truth[:, tcol["longitude"]],
        truth[:, tcol["height"]],
    )
    fixes = outputs[:, col["kf.fix_updates"]] if "kf.fix_updates" in col else np.zeros_like(t)
    fix_times = t[np.flatnonzero(np.diff(np.concatenate([[0.0], fixes])) > 0)]
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True, layout="constrained")
    for ax, (axis, err) in zip(axes, (("north", north), ("east", east)), strict=True):
        s3 = 3.0 * outputs[:, col[f"sigma.position_{axis}"]]
        _shade(ax, spans, label=(axis == "north"))
        ax.fill_between(t, -s3, s3, color="C0", alpha=0.2, label="±3σ (FMU sigma.position_*)")
        ax.plot(t, err, color="C3", lw=1.0, label="error = estimate − truth")
        if len(fix_times):
            ax.plot(fix_times, np.zeros_like(fix_times), "|", color="k", ms=8, label="position fix applied")
        ax.set_ylabel(f"{axis} position error [m]")
        lim = max(float(np.max(np.abs(err))), float(np.max(s3))) * 1.15 or 1.0
        ax.set_ylim(-lim, lim)
        ax.set_title(axis, loc="left", fontsize=10)
        ax.grid(True, alpha=0.4)
    axes[0].legend(loc="upper left", ncols=2, fontsize=9)
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(0, t[-1])
    what = f"{len(fix_times)} position fixes applied" if len(fix_times) else "log only, no position fix"
    fig.suptitle(f"Horizontal position error of the FMU's estimate against truth, with ±3σ\n({what}; {src})")
    save(fig, "position_error_3sigma.png")
    return written
