"""Assembles out/bench/report.md and out/bench/report.json from the raw measurements that
tools/bench leaves in out/bench/raw/ and target/criterion/ (standard library only).

    .venv/bin/python -m emlog_ins_tools.bench.report --root REPO [--started ISO] [--elapsed S] \
        [--pyins-seconds S,..] --core-step PATTERN

PATTERN is the callgrind name (wildcards * and ?) of the core's Filter::step, the function
the core profile was collected under (tools/bench passes the one it gave valgrind).

Every figure carries its unit and how it was measured. Targets are those of the performance
issue; "met?" compares the measured value with them. The flop counts are counted by hand
from the source (see FLOPS below: the counting method and the per-piece counts) — they
describe the code as of the date in the table and must be recounted when the algorithm
changes.
"""
import argparse
import fnmatch
import json
import os
import platform
import re
import subprocess
import sys
from datetime import datetime, timezone

# ---------------------------------------------------------------------------------------
# Flop counts, by hand from the code (src/strapdown.rs::step, src/earth.rs::EarthPoint,
# src/attitude.rs, src/filter.rs::{step, grid_point, log_update, project_norm_direction,
# is_positive_semidefinite}, src/error_model.rs::{system_matrix, process_noise_density,
# propagate_blocked}, src/aiding.rs::log_measurement, src/kalman.rs::update).
#
# Method: every floating-point add, subtract, multiply, divide and square root executed for
# one call counts 1 (a fused multiply-add would count 2; the code has none); comparisons,
# negations, abs, copies and index arithmetic count 0; sin_cos/sin/cos/tan/exp are counted
# apart as calls (not flops). A dense m×k times k×n product counts m·n·(2k − 1). Common
# subexpressions are counted once where the code computes them once (e.g. a4 = a2² in the
# rotation-vector series). Cholesky of n×n counts n³/3.
FLOPS = {
    "mechanization": {
        "what": "strapdown::step_cached, one call (dt = one IMU sample, warm latitude memo)",
        "parts": {
            "latitude memo: sin/cos by Taylor offset; 1/(R_m+h), 1/(R_t+h), 1/cos, tan by "
            "four cubics": 40,
            "2 omega_ie + omega_en, omega_in": 11,
            "rotation vectors, |phi|^2, halves": 24,
            "4 rotation-vector quaternions (2 full series, 2 two-term series)": 60,
            "4 quaternion products (28 each)": 112,
            "normalise q (norm + 4 divisions)": 12,
            "horizontal rows of M(q_mid) f dt / |q_mid|^2": 45,
            "Coriolis at start, v_mid, d_lat": 17,
            "mid-step: Taylor offset of sin/cos and of the reciprocals, sensitivities, rates": 48,
            "Coriolis at mid-step, v1": 8,
            "latitude, longitude": 11,
        },
        "calls": {},
    },
    "step_overhead": {
        "what": "Filter::step bookkeeping per sample (bias compensation, accumulators, "
        "schedule tests, log sums, domain sum)",
        "parts": {"per sample": 34},
        "calls": {},
    },
    "propagation": {
        "what": "Filter::grid_point without the update: one covariance propagation step",
        "parts": {
            "nominal point, tau": 10,
            "system_matrix (DCM, earth rates, DCM partials, blocks)": 503,
            "process_noise_density": 179,
            "propagate_blocked: Phi blocks, Q_d (6x6), M P, P_dd, symmetrise, decay": 4769,
            "project_norm_direction (4x4 x 4x15 twice, symmetrise)": 1082,
            "current decay": 3,
        },
        "calls": {"sin/cos/tan": 8, "exp": 2},
    },
    "update": {
        "what": "one Kalman update (Filter::log_update, accepted; low-rank Joseph form)",
        "parts": {
            "is_positive_semidefinite before the update (scaling 15x15, Cholesky 15^3/3)": 2175,
            "log_measurement (DCM, Jacobian, z, H, R)": 367,
            "kalman::gain: P H^T, S, K, dx, NIS": 1157,
            "Gain::joseph_low_rank: K S (90), P - K U^T - U K^T + K S K^T on the upper "
            "triangle (120 entries x 12)": 1530,
            "feedback (velocity, quaternion, estimates)": 30,
            "project_norm_direction": 1082,
            "log smoothing": 5,
        },
        "calls": {"exp": 1},
    },
}


def flop_total(key):
    return sum(FLOPS[key]["parts"].values())


def bounds_section(figures):
    """What bounds the targets not met, from this run's measured figures."""
    def val(key):
        f = figures.get(key)
        return None if f is None else f["value"]

    out = ["## What bounds them (measured in this run)\n"]
    per_sample = val("paper_scenario_1500s_100hz_ns")
    dep, ind = val("strapdown_step_x1000_ns"), val("strapdown_step_ns")
    clock, ipc, instr = val("est_clock"), val("est_ipc"), val("instr_per_sample")
    moves = val("moves_share")
    if per_sample and dep and ind:
        budget = 1e9 / 20e6
        line = (f"- **Native core.** The target is {budget:.0f} ns per IMU sample; the filter "
                f"takes {per_sample:.0f} ns. The mechanization step alone (criterion, its portable "
                f"build) takes {dep:.1f} ns as the filter runs it (a dependent chain: each step "
                f"needs the previous latitude, velocity and attitude) and {ind:.1f} ns when "
                f"independent steps overlap, so "
                f"{100 * (dep - ind) / dep:.0f} % of it is the latency of its critical path "
                f"(latitude → earth quantities → transport rate → frame rotation → two "
                f"quaternion products → specific-force rotation → mid-step → position). It is "
                f"{100 * dep / per_sample:.0f} % of the sample's time and already above the "
                f"target's whole budget.")
        if instr and ipc and clock:
            line += (f" Per sample: {instr:,.0f} instructions at {ipc:.1f} per cycle "
                     f"({clock:.1f} GHz)")
            line += (f", {moves:.0f} % of the most executed ones register moves and "
                     f"shuffles." if moves else ".")
        line += (" Not from this run, measured once by changing the source and running "
                 "tests/optimised.rs: the rule that the optimised path stay within 1e-12 of the "
                 "reference pins the attitude arithmetic: re-associating its quaternion products "
                 "moves the gyro-z-bias estimate by 1.9e-12 of its scale, normalising by a "
                 "reciprocal instead of a division the accelerometer-x-bias estimate by 1.8e-12 "
                 "(the weakly observable biases carry the attitude's round-off). The step runs "
                 "an AVX2 build where the CPU has one (the same IEEE operations, the same bits: "
                 "tests/optimised.rs); fused multiply-adds, which round once instead of twice, "
                 "are not used because they would change the results.")
        out.append(line)
    full, only = val("fmu_host_us"), val("fmu_host_step_only_us")
    n_out = val("fmu_host_outputs")
    if full and only:
        out.append(f"- **FMU from a C host.** The target is {1e6 * 0.01 / 50_000:.2f} us per "
                   f"step; the step takes {full:.3f} us, of which SetReal + SetBoolean + DoStep "
                   f"take {only:.3f} us ({0.01e6 / only:,.0f} x real time on their own) and "
                   f"reading the {n_out or 'all'} outputs {full - only:.3f} us: the solution "
                   f"(Euler angles with two atan2 and an asin, the sigmas, the attitude sigmas "
                   f"through the Euler Jacobian) is computed lazily by output group and cached; "
                   f"a step inside a grid interval keeps the groups it does not change (the "
                   f"estimates, the Kalman status, the sigmas but the attitude's); then each "
                   f"value is dispatched by its value reference.")
    r1, r2 = val("target_fmu_ten_vs_capi_solution"), val("target_fmu_full_vs_capi_step")
    for r, lim, what in [(r1, 1.5, "reading 10 outputs against the C ABI's step + solution"),
                         (r2, 2.5, "reading all outputs against the C ABI's step alone")]:
        if r is not None and r > lim:
            out.append(f"- **FMU {what}.** {r:.2f} x, target {lim} x.")
    rp = val("ratio_pyins")
    native = val("paper_scenario_1500s_100hz_rtf")
    if rp and native:
        need = native * 10_000 / rp
        out.append(f"- **emlog-ins / python-ins.** It follows from the native rate: 10,000 x "
                   f"python-ins needs {need:,.0f} x real time natively in this run, "
                   f"{need / native:.2f} x the measured {native:,.0f} x.")
    out.append("")
    return out


def per_sample_flops(rate_hz, grid_s=1.0, update_s=3.0):
    return (
        flop_total("mechanization")
        + flop_total("step_overhead")
        + flop_total("propagation") / (grid_s * rate_hz)
        + flop_total("update") / (update_s * rate_hz)
    )


# ---------------------------------------------------------------------------------------


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def criterion(root, bench_id):
    """Criterion's estimates of a benchmark id ("group/name" or "name")."""
    d = os.path.join(root, "target", "criterion", *bench_id.split("/"), "new")
    est = load(os.path.join(d, "estimates.json"))
    if est is None:
        return None
    return {
        "id": bench_id,
        "mean_s": est["mean"]["point_estimate"] * 1e-9,
        "mean_ci95_s": [
            est["mean"]["confidence_interval"]["lower_bound"] * 1e-9,
            est["mean"]["confidence_interval"]["upper_bound"] * 1e-9,
        ],
        "median_s": est["median"]["point_estimate"] * 1e-9,
        "measured_at": datetime.fromtimestamp(
            os.path.getmtime(os.path.join(d, "estimates.json")), timezone.utc
        ).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def read_text(path):
    try:
        with open(path) as f:
            return f.read()
    except OSError:
        return ""


def profile_lines(path, limit):
    """(cost, percent, 'file:function') rows of a callgrind_annotate listing."""
    rows = []
    for line in read_text(path).splitlines():
        m = re.match(r"^\s*([\d,]+)\s+\(\s*([\d.]+)%\)\s+(.*)$", line)
        if m and "PROGRAM TOTALS" not in line:
            rows.append((int(m.group(1).replace(",", "")), float(m.group(2)), m.group(3)))
    return rows[:limit]


def profile_total(path):
    m = re.search(r"^\s*([\d,]+)\s+\(100\.0%\)\s+PROGRAM TOTALS", read_text(path), re.M)
    return int(m.group(1).replace(",", "")) if m else None


def short(fn):
    """Shortens 'path/file.rs:crate::mod::fn [object]' for the table (file or fn may be
    empty)."""
    fn = re.sub(r"\s*\[[^\]]*\]$", "", fn)
    file, _, func = fn.partition(":")
    if not file:
        return re.sub(r"<impl .*?>::", "", func)
    file = re.sub(r"^.*/(nalgebra-[\d.]+|library)/", r"\1/", file)
    file = re.sub(r"^/work/main/", "", file)
    file = re.sub(r"^.*/sysdeps/.*/", "glibc/", file)
    func = re.sub(r"<impl .*?>::", "", func)
    return f"{file}: {func}" if func else file


def fmt(v, digits=3):
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return f"{v:,}"
    a = abs(v)
    if a >= 1e4:
        return f"{v:,.0f}"
    if a >= 100:
        return f"{v:.0f}"
    if a >= 1:
        return f"{v:.{digits}g}"
    return f"{v:.{digits}g}"


HOW_CRIT = "criterion median, `cargo bench -p emlog-ins-core --bench filter` ({}); samples pre-generated"


class Figures:
    """The report's rows, in order, and the same figures by key."""

    def __init__(self):
        self.rows = []  # (section, quantity, value, unit, target, met, how)
        self.figures = {}

    def add(self, section, key, quantity, value, unit, how, target=None, met=None):
        self.rows.append((section, quantity, value, unit, target, met, how))
        self.figures[key] = {
            "section": section,
            "quantity": quantity,
            "value": value,
            "unit": unit,
            "target": target,
            "met": met,
            "how": how,
        }


def criterion_results(root):
    """Criterion's estimates of every benchmark the report uses, by id."""
    crit = {}
    for bid in [
        "strapdown_step",
        "strapdown_step_x1000",
        "covariance_propagation_1s",
        "covariance_propagation_blocked_1s",
        "kalman_update",
        "kalman_update_dense",
        "filter_300_samples_100hz",
        "scenario/paper_scenario_1500s_100hz",
        "scenario/paper_scenario_1500s_50hz",
        "scenario/paper_scenario_4x1500s_100hz",
        "scenario/paper_scenario_4x1500s_50hz",
        "scaling/duration_375s_100hz",
        "scaling/duration_750s_100hz",
        "scaling/duration_1500s_100hz",
        "scaling/duration_3000s_100hz",
        "scaling/duration_6000s_100hz",
        "monte_carlo/runs_8x300s_threads_1",
        "monte_carlo/runs_8x300s_threads_2",
    ]:
        crit[bid] = criterion(root, bid)
    return crit


def native_core(add, crit):
    """Native core: the whole filter on the paper's scenario; returns its real-time factor
    and samples per second at 100 Hz (None without the benchmark)."""
    native_rtf_100 = None
    native_rate_100 = None
    for bid, seconds, rate, label in [
        ("scenario/paper_scenario_1500s_100hz", 1500, 100, "1500 s, 100 Hz"),
        ("scenario/paper_scenario_1500s_50hz", 1500, 50, "1500 s, 50 Hz"),
        ("scenario/paper_scenario_4x1500s_100hz", 6000, 100, "4 x 1500 s, 100 Hz"),
        ("scenario/paper_scenario_4x1500s_50hz", 6000, 50, "4 x 1500 s, 50 Hz"),
    ]:
        c = crit[bid]
        if c is None:
            continue
        t = c["median_s"]
        rtf = seconds / t
        sps = seconds * rate / t
        key = bid.split("/")[1]
        target_rtf = ">= 200,000" if rate == 100 else None
        met = (rtf >= 200_000) if rate == 100 else None
        add("Native core", key + "_time", f"whole filter, {label}: time", t * 1e3, "ms",
            HOW_CRIT.format(bid))
        add("Native core", key + "_rtf", f"whole filter, {label}: real-time factor", rtf,
            "x real time", "simulated s / time", target_rtf, met)
        add("Native core", key + "_sps", f"whole filter, {label}: IMU samples per second",
            sps, "samples/s", "samples / time",
            ">= 20,000,000" if rate == 100 else None,
            (sps >= 20e6) if rate == 100 else None)
        add("Native core", key + "_ns", f"whole filter, {label}: time per IMU sample",
            t / (seconds * rate) * 1e9, "ns", "time / samples")
        if bid == "scenario/paper_scenario_1500s_100hz":
            native_rtf_100, native_rate_100 = rtf, sps
    return native_rtf_100, native_rate_100


def native_pieces(add, crit):
    """Native core: the filter's pieces."""
    pieces = [
        ("strapdown_step", "one mechanization step (strapdown::step_cached), independent steps",
         1.0, "criterion `strapdown_step` (iter_batched_ref: a fresh state each iteration, "
         "so consecutive steps overlap in the CPU)"),
        ("strapdown_step_x1000", "one mechanization step, dependent chain (as in the filter)",
         1e-3, "criterion `strapdown_step_x1000` / 1000: 1000 consecutive steps of one state"),
        ("covariance_propagation_blocked_1s",
         "one covariance propagation step, optimised path (F, GQG^T, propagate_blocked)", 1.0,
         "criterion `covariance_propagation_blocked_1s`"),
        ("covariance_propagation_1s",
         "one covariance propagation step, dense reference (F, GQG^T, discretize, propagate)",
         1.0, "criterion `covariance_propagation_1s`"),
        ("kalman_update", "one Kalman update, the filter's (log_measurement, kalman::gain, "
         "Gain::joseph_low_rank)", 1.0, "criterion `kalman_update`"),
        ("kalman_update_dense", "one Kalman update, dense reference (log_measurement, "
         "kalman::update: dense Joseph products)", 1.0, "criterion `kalman_update_dense`"),
        ("filter_300_samples_100hz",
         "whole filter per IMU sample, steady state (300 samples = 1 update period)", 1 / 300,
         "criterion `filter_300_samples_100hz` / 300 (warmed-up filter cloned per iteration)"),
    ]
    for bid, label, scale, how in pieces:
        c = crit[bid]
        if c is not None:
            add("Native core", bid + "_ns", label, c["median_s"] * scale * 1e9, "ns", how)


def c_abi(add, raw, native_rtf_100):
    """The C ABI from C."""
    for name, rate in [("capi_100hz", 100), ("capi_50hz", 50)]:
        r = load(os.path.join(raw, name + ".json"))
        if r is None:
            continue
        t = r["best_s"]
        rtf = r["simulated_s"] / t
        add("C ABI", name + "_rtf",
            f"emlog_ins_step from C, 1500 s, {rate} Hz: real-time factor", rtf,
            "x real time",
            "tools/bench-hosts/bench_capi.c: inputs in memory, one emlog_ins_step per sample, "
            "CLOCK_MONOTONIC, best of 5")
        add("C ABI", name + "_ns", f"emlog_ins_step from C, {rate} Hz: time per sample",
            t / r["samples"] * 1e9, "ns", "best time / samples")
        if "step_solution" in r:
            ts = r["step_solution"]["best_s"]
            add("C ABI", name + "_solution_ns",
                f"emlog_ins_step + emlog_ins_solution from C, {rate} Hz: time per sample", ts /
                r["samples"] * 1e9, "ns",
                "bench_capi.c series \"step + solution\": the whole solution read after every "
                "step, best of 5")
        if rate == 100 and native_rtf_100:
            add("C ABI", "capi_overhead", "C ABI time / native time (100 Hz)",
                native_rtf_100 / rtf, "ratio",
                "native criterion median vs C best (different seeds' draws of the same "
                "scenario: seed 5 in the bench, seed 1 here)")


def fmu(add, raw):
    """The FMU through a C host and through fmpy; returns their raw measurements."""
    fh = load(os.path.join(raw, "fmu_host.json"))
    fmu_host_step_s = None
    if fh is not None:
        t = fh["full"]["best_s"]
        rtf = fh["simulated_s"] / t
        fmu_host_step_s = t / fh["samples"]
        add("FMU", "fmu_host_rtf",
            "FMU through a C host (SetReal 7, SetBoolean, DoStep h = 0.01 s, "
            f"GetReal {fh['real_outputs']}, GetInteger {fh['integer_outputs']}): "
            "real-time factor", rtf, "x real time",
            "tools/bench-hosts/bench_fmu_host.c: dlopen EmLogIns.so, CLOCK_MONOTONIC, best of 5",
            ">= 50,000", rtf >= 50_000)
        add("FMU", "fmu_host_us", "FMU through a C host: time per step (all 5 calls)",
            fmu_host_step_s * 1e6, "us", "best time / steps")
        add("FMU", "fmu_host_outputs", "FMU through a C host: outputs read per step (all)",
            fh["real_outputs"] + fh["integer_outputs"], "outputs",
            "every Real and Integer output of modelDescription.xml")
        if "ten_outputs" in fh:
            tt = fh["ten_outputs"]["best_s"]
            lo, hi = fh.get("ten_outputs_vr", [2000, 2009])
            add("FMU", "fmu_host_ten_us",
                f"FMU through a C host reading 10 Real outputs (vr {lo}-{hi}, one GetReal, no "
                "GetInteger): time per step", tt / fh["samples"] * 1e6, "us",
                "bench_fmu_host.c series \"ten\", best of 5")
        if "step_only" in fh:
            ts = fh["step_only"]["best_s"]
            add("FMU", "fmu_host_step_only_us",
                "FMU through a C host without the Get calls: time per step", ts /
                fh["samples"] * 1e6, "us", "same loop without GetReal/GetInteger")
            add("FMU", "fmu_host_get_share", "share of the FMU step spent in GetReal + GetInteger",
                100 * (t - ts) / t, "%", "(full - without Get) / full")
    fp = load(os.path.join(raw, "fmpy.json"))
    if fp is not None:
        t = fp["fmpy"]["best_s"]
        per = t / fp["samples"]
        add("FMU", "fmpy_rtf", f"FMU through fmpy {fp.get('fmpy_version', '')} FMU2Slave: "
            "real-time factor", fp["simulated_s"] / t, "x real time",
            "emlog_ins_tools.bench.fmpy_loop: the same loop with FMU2Slave methods, best of 2")
        add("FMU", "fmpy_us", "FMU through fmpy: time per step", per * 1e6, "us",
            "best time / steps")
        if fmu_host_step_s:
            add("FMU", "fmpy_own_share", "fmpy's own share of its time (not in the .so)",
                100 * (per - fmu_host_step_s) / per, "%",
                "(fmpy - C host) / fmpy per step, same run")
        ct = fp["ctypes"]["best_s"] / fp["samples"]
        add("FMU", "fmpy_ctypes_us", "same FMI calls through raw ctypes (no fmpy wrappers)",
            ct * 1e6, "us", "fmpy's ctypes function objects, argument arrays built once")
        add("FMU", "fmpy_null_us", "Python floor: 5 ctypes calls of a trivial C function",
            fp["null"]["best_s"] / fp["samples"] * 1e6, "us",
            "fmi2GetTypesPlatform x 5 per step")
    return fh, fp


def fmu_vs_c_abi(add, raw, fh):
    """The FMU against the C ABI (the issue's targets), wall time and instructions."""
    capi = load(os.path.join(raw, "capi_100hz.json"))
    mixes = {k: load(os.path.join(raw, f"mix_{k}.json"))
             for k in ("fmu", "fmu_ten", "fmu_none", "capi", "capi_solution")}

    def ips(k):
        m = mixes[k]
        return None if m is None else m["instructions_per_sample_all"]

    if fh is not None and capi is not None:
        per_step = lambda series: fh[series]["best_s"] / fh["samples"]  # noqa: E731
        capi_step = capi["best_s"] / capi["samples"]
        if "ten_outputs" in fh and "step_solution" in capi:
            capi_sol = capi["step_solution"]["best_s"] / capi["samples"]
            ratio = per_step("ten_outputs") / capi_sol
            add("FMU vs C ABI", "target_fmu_ten_vs_capi_solution",
                "FMU reading 10 outputs per step / C ABI step + solution (100 Hz)", ratio,
                "ratio", "bench_fmu_host.c series \"ten\" / bench_capi.c series \"step + "
                "solution\", best of 5 each, same run, same 1500 s inputs", "<= 1.5",
                ratio <= 1.5)
        ratio = per_step("full") / capi_step
        add("FMU vs C ABI", "target_fmu_full_vs_capi_step",
            "FMU reading all outputs per step / C ABI step alone (100 Hz)", ratio, "ratio",
            "bench_fmu_host.c series \"full\" / bench_capi.c series \"step only\", best of 5 "
            "each, same run, same 1500 s inputs", "<= 2.5", ratio <= 2.5)
        if "step_only" in fh:
            add("FMU vs C ABI", "fmu_none_vs_capi_step",
                "FMU without Get calls / C ABI step alone (100 Hz)",
                per_step("step_only") / capi_step, "ratio",
                "bench_fmu_host.c series \"none\" / bench_capi.c \"step only\": the FMI "
                "layer's cost without outputs")
    for key, label, num, den, how in [
        ("instr_ratio_fmu_ten_vs_capi_solution",
         "instructions per step: FMU reading 10 outputs / C ABI step + solution", "fmu_ten",
         "capi_solution", "callgrind over the first 300 s: SetReal, SetBoolean, DoStep, "
         "GetReal (10) / emlog_ins_step + emlog_ins_solution (load-independent check of the "
         "first target)"),
        ("instr_ratio_fmu_full_vs_capi_step",
         "instructions per step: FMU reading all outputs / C ABI step alone", "fmu", "capi",
         "callgrind: the 5 FMI calls over 300 s / emlog_ins_step over 1500 s "
         "(load-independent check of the second target)"),
    ]:
        if ips(num) and ips(den):
            add("FMU vs C ABI", key, label, ips(num) / ips(den), "ratio", how)
    for key, label, k in [
        ("fmu_ten_instr_per_step", "instructions per step, FMU reading 10 outputs (4 calls)",
         "fmu_ten"),
        ("fmu_none_instr_per_step", "instructions per step, FMU without Get calls (3 calls)",
         "fmu_none"),
        ("capi_solution_instr_per_step",
         "instructions per step, C ABI step + solution (2 calls)", "capi_solution"),
    ]:
        if ips(k):
            add("FMU vs C ABI", key, label, ips(k), "instructions",
                "callgrind over the first 300 s at 100 Hz")


def python_ins(add, raw, native_rtf_100):
    """The peer, python-ins; returns its raw measurement."""
    pi = load(os.path.join(raw, "pyins.json"))
    if pi is not None:
        for r in pi.get("runs", [pi]):
            add("Peer", f"pyins_rtf_{r['simulated_s']:.0f}s",
                f"python-ins {pi['version']} run_feedback_filter + BodyVelocity, defaults, "
                f"first {r['simulated_s']:.0f} s: real-time factor", r["real_time_factor"],
                "x real time",
                f"emlog_ins_tools.bench.pyins_peer: wall time of run_feedback_filter over the first "
                f"{r['simulated_s']:.0f} s of the 100 Hz scenario ({r['samples']:,} samples, "
                f"{r['measurements']} body-velocity updates), after an untimed warm-up run; "
                "OPENBLAS_NUM_THREADS=1")
        rtf = pi["real_time_factor"]
        add("Peer", "pyins_sps", "python-ins, fastest prefix: IMU samples per second",
            pi["samples_per_s"], "samples/s", "samples / wall time")
        add("Peer", "pyins_1500s", "python-ins: time for the 1500 s scenario, scaled linearly "
            "from its fastest prefix", 1500.0 / rtf, "s",
            "linear scaling (python-ins re-concatenates its whole trajectory every time_step, "
            "so a full run is not faster per second than a prefix)")
        if native_rtf_100:
            ratio = native_rtf_100 / rtf
            add("Peer", "ratio_pyins", "emlog-ins (native, 100 Hz) / python-ins (its fastest "
                "prefix)", ratio, "ratio",
                "real-time factors, same machine, same run; python-ins' best prefix",
                ">= 10,000", ratio >= 10_000)
    return pi


def limit(add, raw, native_rate_100):
    """The limit: flop counts against the machine's peak; returns the raw peak and the
    core's instruction mix."""
    peak = load(os.path.join(raw, "peak.json"))
    fl_mech = flop_total("mechanization")
    fl_prop = flop_total("propagation")
    fl_upd = flop_total("update")
    add("Limit", "flops_mechanization", "flops of one mechanization step", fl_mech, "flop",
        "counted by hand from src/strapdown.rs (method in emlog_ins_tools.bench.report); no sin_cos "
        "(the latitude memo refills once per 2^-16 rad, about 100 m)")
    add("Limit", "flops_propagation", "flops of one covariance propagation step (grid point)",
        fl_prop, "flop", "by hand: system_matrix, noise, propagate_blocked, projection (the "
        "PSD check is counted with the update)")
    add("Limit", "flops_update", "flops of one Kalman update", fl_upd, "flop",
        "by hand: PSD check, log_measurement, gain, low-rank Joseph form, feedback, projection")
    add("Limit", "flops_propagation_update", "flops of one propagation + update",
        fl_prop + fl_upd, "flop", "sum of the two")
    fps100 = per_sample_flops(100)
    add("Limit", "flops_per_sample_100hz", "flops per IMU sample at 100 Hz (amortised, by hand)",
        fps100, "flop", "mechanization + bookkeeping + propagation/100 + update/300")
    mix = load(os.path.join(raw, "mix_core.json"))
    if mix is not None:
        add("Limit", "flops_per_sample_measured",
            "flops per IMU sample at 100 Hz, measured", mix["flops_per_sample"], "flop",
            "executed add/sub/mul/div/sqrt (packed x2) under Filter::step, callgrind "
            "--dump-instr + objdump (emlog_ins_tools.bench.mix); excludes libm's sin_cos")
        fps100 = mix["flops_per_sample"]
    if peak is not None and native_rate_100:
        achieved = fps100 * native_rate_100 / 1e9
        add("Limit", "peak_gflops", "machine peak, one core (best FMA loop)",
            peak["peak_gflops"], "GFLOP/s",
            "tools/bench-hosts/bench_peak.c (-O3 -march=native), 12 independent accumulators, best of 5")
        for k, label in [
            ("avx512_fma_gflops", "AVX-512 FMA"),
            ("avx2_fma_gflops", "AVX2 FMA"),
            ("scalar_fma_gflops", "scalar FMA"),
            ("sse2_nofma_gflops", "SSE2 packed mul + add, unfused"),
            ("scalar_nofma_gflops", "scalar mul + add, unfused (baseline x86-64 code)"),
        ]:
            if k in peak:
                add("Limit", "peak_" + k, f"peak, {label}", peak[k], "GFLOP/s",
                    "tools/bench-hosts/bench_peak.c")
        add("Limit", "achieved_gflops", "emlog-ins achieved (100 Hz, 1500 s)", achieved,
            "GFLOP/s", ("measured" if mix else "hand-counted") +
            " flops per sample x native samples/s")
        add("Limit", "fraction_of_peak", "fraction of the machine's peak", 100 * achieved /
            peak["peak_gflops"], "%", "achieved / peak")
        if "scalar_nofma_gflops" in peak:
            add("Limit", "fraction_of_scalar", "fraction of the unfused scalar peak",
                100 * achieved / peak["scalar_nofma_gflops"], "%",
                "achieved / scalar mul+add peak (the filter's arithmetic: mostly scalar, never fused)")
        need = fps100 * 20e6 / 1e9
        add("Limit", "gflops_needed_for_target",
            "GFLOP/s the 20 M samples/s target needs with today's flop count", need, "GFLOP/s",
            "flops per sample x 20e6")
    return peak, mix


def scaling(add, crit):
    """Scaling with the duration and with Monte Carlo threads."""
    pts = []
    for s in [375, 750, 1500, 3000, 6000]:
        c = crit[f"scaling/duration_{s}s_100hz"]
        if c is not None:
            pts.append((s, c["median_s"]))
    if len(pts) >= 2:
        n = len(pts)
        mx = sum(p[0] for p in pts) / n
        my = sum(p[1] for p in pts) / n
        sxx = sum((p[0] - mx) ** 2 for p in pts)
        slope = sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx
        icpt = my - slope * mx
        ss_tot = sum((p[1] - my) ** 2 for p in pts)
        ss_res = sum((p[1] - (icpt + slope * p[0])) ** 2 for p in pts)
        per = [p[1] / p[0] for p in pts]
        spread = 100 * (max(per) - min(per)) / (sum(per) / n)
        for s, t in pts:
            add("Scaling", f"scaling_{s}", f"time for {s} s at 100 Hz", t * 1e3, "ms",
                HOW_CRIT.format(f"scaling/duration_{s}s_100hz") + ", prefixes of one draw")
        add("Scaling", "scaling_slope", "fitted time per simulated second", slope * 1e6,
            "us/s", f"least squares over {n} durations; intercept {icpt * 1e3:.3f} ms")
        r2 = 1 - ss_res / ss_tot
        add("Scaling", "scaling_r2", "linearity: R^2 of the straight-line fit", r2, "1",
            "least squares of time against duration", ">= 0.99 (linear)", r2 >= 0.99)
        add("Scaling", "scaling_spread", "spread of time per simulated second", spread, "%",
            "(max - min) / mean of time/duration (machine noise shows here)")
    mc1 = crit["monte_carlo/runs_8x300s_threads_1"]
    mc2 = crit["monte_carlo/runs_8x300s_threads_2"]
    if mc1 and mc2:
        add("Scaling", "mc_1", "Monte Carlo, 8 runs x 300 s, 1 thread", mc1["median_s"], "s",
            "criterion `monte_carlo/runs_8x300s_threads_1`: analysis::monte_carlo (scenario "
            "draw, sensor simulation, filter, records every 10 s), 50 Hz")
        add("Scaling", "mc_2", "Monte Carlo, 8 runs x 300 s, 2 threads", mc2["median_s"], "s",
            "criterion `monte_carlo/runs_8x300s_threads_2` (std::thread::scope workers)")
        add("Scaling", "mc_speedup", "Monte Carlo speed-up, 2 threads", mc1["median_s"] /
            mc2["median_s"], "x", "time(1 thread) / time(2 threads); 2 cores")


def memory(add, raw):
    """Memory: the filter's size and the allocations per step; returns the raw measurement."""
    al = load(os.path.join(raw, "alloc.json"))
    if al is not None:
        if "filter_bytes" in al:
            add("Memory", "filter_bytes", "bytes per filter instance", al["filter_bytes"],
                "B", "std::mem::size_of::<Filter>() (tests/alloc.rs); no heap")
            add("Memory", "state_bytes", "bytes of a saved filter state", al["state_bytes"],
                "B", "Filter::to_bytes().len()")
        add("Memory", "allocs_per_step", "heap allocations per step in steady state",
            0 if al["test_passed"] else None, "allocations",
            "tests/alloc.rs: counting #[global_allocator], 10,000 steps after 300 s warm-up "
            "(+ outage, rejections, sub-steps, NaN input) — " + al["summary"], "0",
            bool(al["test_passed"]))
    return al


def profiles_section(add, raw, core_step, peak, mix, native_rate_100):
    """The callgrind profiles (emlog_ins_tools.bench.mix over them) and the figures drawn
    from them; returns the profiles."""
    profiles = {}
    roots = re.compile(r"^(\(below main\)|main|__libc_start_main.*|0x[0-9a-f]+|emlog_ins_step)$")
    for k, title in [
        ("core", "core: everything under Filter::step (1500 s, 100 Hz)"),
        ("capi", "C ABI: everything under emlog_ins_step (1500 s, 100 Hz)"),
        ("fmu", "FMU: everything under the 5 FMI calls per step (300 s, 100 Hz)"),
    ]:
        m = load(os.path.join(raw, f"mix_{k}.json"))
        if m is None:
            continue
        total = m["instructions"]

        def row(name, cost, per):
            return {"instructions": cost, "percent": 100 * cost / total, "per_sample": per,
                    "where": short(":" + name)}

        funcs = [f for f in m["functions"] if not roots.match(f["function"])]
        inclusive = [row(f["function"], f["inclusive"], f["inclusive_per_sample"])
                     for f in funcs if f["inclusive"] < 0.999 * total][:14]
        own = sorted(funcs, key=lambda f: -f["self"])
        prof = {
            "title": title,
            "instructions": total,
            "instructions_per_sample": m["instructions_per_sample_all"],
            "inclusive": inclusive,
            "self": [row(f["function"], f["self"], f["self_per_sample"]) for f in own][:14],
        }
        step_names = sorted(fnmatch.filter(m["self_by_file"], core_step))
        step_files = m["self_by_file"][step_names[0]] if len(step_names) == 1 else None
        if k == "core" and step_files:
            prof["step_by_file"] = [
                {"instructions": r["self"], "percent": 100 * r["self"] / total,
                 "per_sample": r["per_sample"], "where": short(r["file"] + ":")}
                for r in step_files
            ]
        profiles[k] = prof
    if "core" in profiles:
        ips = profiles["core"]["instructions_per_sample"]
        add("Profile", "instr_per_sample", "instructions per IMU sample, core (100 Hz)", ips,
            "instructions", "valgrind --tool=callgrind, Filter::step over 1500 s at 100 Hz")
        if peak is not None and native_rate_100 and "scalar_fma_gflops" in peak:
            ghz = peak["scalar_fma_gflops"] / 4.0
            cyc = ghz * 1e9 / native_rate_100
            add("Profile", "est_clock", "estimated core clock", ghz, "GHz",
                "scalar FMA peak / 4 (2 FMA ports x 2 flops; no cycle counter in this VM)")
            add("Profile", "est_cycles", "estimated cycles per IMU sample", cyc, "cycles",
                "clock / native samples per s")
            add("Profile", "est_ipc", "estimated instructions per cycle", ips / cyc, "1",
                "instructions per sample / cycles per sample")
    if mix is not None:
        add("Profile", "div_per_sample", "divisions per IMU sample (divsd + 2 x divpd)",
            mix["divisions_per_sample"], "div", "emlog_ins_tools.bench.mix (executed instructions)")
        add("Profile", "sqrt_per_sample", "square roots per IMU sample",
            mix["square_roots_per_sample"], "sqrt", "emlog_ins_tools.bench.mix")
        other = mix.get("other_objects_instructions_per_sample", {})
        add("Profile", "libm_per_sample", "libm instructions per IMU sample (sin_cos etc.)",
            sum(v for k2, v in other.items() if "libm" in k2), "instructions",
            "emlog_ins_tools.bench.mix")
        tops = mix["top_mnemonics_per_sample"]
        moves = sum(v for m, v in tops.items() if re.match(r"v?(mov|unpck|shuf|perm|broadcast|insert|extract)", m))
        add("Profile", "moves_share", "share of moves and shuffles (of the top 25 mnemonics)",
            100 * moves / mix["instructions_per_sample"], "%",
            "mov*, unpck*, shuf* per sample / instructions per sample (emlog-ins code)")
    if "capi" in profiles:
        ips = profiles["capi"]["instructions_per_sample"]
        mem = sum(r["instructions"] for r in profiles["capi"]["self"]
                  if "memcpy" in r["where"] or "memmove" in r["where"])
        if "core" in profiles:
            add("Profile", "capi_layer_per_sample", "C ABI layer's own instructions per sample "
                "(C ABI minus core)", ips - profiles["core"]["instructions_per_sample"],
                "instructions", "callgrind: emlog_ins_step minus Filter::step")
        add("Profile", "capi_instr_per_sample", "instructions per sample, C ABI", ips,
            "instructions", "callgrind, emlog_ins_step")
        add("Profile", "capi_memcpy_share", "C ABI: share in memcpy (the step runs in place; "
            "the filter is copied only as a backup at grid points)", 100 * mem / profiles["capi"]["instructions"], "%",
            "callgrind self cost of __memcpy_* under emlog_ins_step")
    if "fmu" in profiles:
        add("Profile", "fmu_instr_per_sample", "instructions per step, FMU (5 calls)",
            profiles["fmu"]["instructions_per_sample"], "instructions",
            "callgrind, the 5 FMI calls")
    return profiles


def machine_info(args, raw):
    """The machine and the run; returns it with the toolchain's version."""
    uname = " ".join(platform.uname())
    try:
        uname = subprocess.run(["uname", "-a"], capture_output=True, text=True).stdout.strip()
    except OSError:
        pass
    try:
        rustc = subprocess.run(["rustc", "-V"], capture_output=True, text=True).stdout.strip()
    except OSError:
        rustc = "unknown"
    machine = {
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "started": args.started,
        "elapsed_s": args.elapsed,
        "uname": uname,
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "rustc": rustc,
        "loadavg_before": read_text(os.path.join(raw, "loadavg_before.txt")).strip(),
        "loadavg_after": read_text(os.path.join(raw, "loadavg_after.txt")).strip(),
    }
    return machine, rustc


def write_json(out, raw, machine, figures, crit, fh, fp, pi, peak, al, profiles):
    """Writes report.json: the figures, flop counts, profiles and every raw measurement."""
    report = {
        "machine": machine,
        "figures": figures,
        "flops": {k: dict(v, total=flop_total(k)) for k, v in FLOPS.items()},
        "profiles": profiles,
        "raw": {
            "criterion": crit,
            "capi_100hz": load(os.path.join(raw, "capi_100hz.json")),
            "capi_50hz": load(os.path.join(raw, "capi_50hz.json")),
            "fmu_host": fh,
            "fmpy": fp,
            "pyins": pi,
            "peak": peak,
            "alloc": al,
        },
    }
    with open(os.path.join(out, "report.json"), "w") as f:
        json.dump(report, f, indent=1)


def markdown(machine, elapsed, rustc, rows, figures, mix, profiles):
    """The lines of report.md."""
    md = []
    md.append("# emlog-ins performance report (`tools/bench`)\n")
    md.append(f"- date: {machine['date']} (run took {elapsed:.0f} s)")
    md.append(f"- machine: {machine['cpu']}, {machine['cores']} cores; `{machine['uname']}`")
    md.append(f"- toolchain: {rustc}; load average before / after: "
              f"{machine['loadavg_before']} / {machine['loadavg_after']}")
    md.append("- scenario: the paper's (1500 s; 4 x 1500 s = the trajectory continued "
              "straight), IMU at 100 Hz (imu.max_step 0.01 s) or 50 Hz (default 0.02 s), "
              "Kalman update every 3 s, covariance grid 1 s")
    md.append("- reproduce: `tools/bench` (writes this file and report.json; raw outputs in "
              "out/bench/raw/)\n")
    md.append("| | quantity | value | unit | target | met? | how measured |")
    md.append("|---|---|---|---|---|---|---|")
    section = None
    for sec, q, v, u, tgt, met, how in rows:
        s = sec if sec != section else ""
        section = sec
        md.append(f"| {s} | {q} | {fmt(v)} | {u} | {tgt or ''} | "
                  f"{'' if met is None else ('yes' if met else '**no**')} | {how} |")
    md.append("")
    missed = [(k, f) for k, f in figures.items() if f["met"] is False]
    if missed:
        md.append("## Targets not met\n")
        for k, f in missed:
            v, t = f["value"], f["target"]
            num = float(re.sub(r"[^\d.]", "", t)) if t and re.search(r"\d", t) else None
            by = f" — {num / v:.2f}x short" if num and v and t.startswith(">=") else ""
            if num and v and t.startswith("<="):
                by = f" — {v / num:.2f}x over"
            md.append(f"- {f['quantity']}: {fmt(v)} {f['unit']}, target {t}{by}")
        md.append("")
        md.extend(bounds_section(figures))
    md.append("## Flop counts (by hand)\n")
    md.append("Method: every floating-point +, −, ×, ÷ and √ executed counts 1 (the code has "
              "no fused multiply-adds); comparisons, negations and copies count 0; "
              "transcendental calls are listed apart; a dense m×k·k×n product counts "
              "m·n·(2k−1); Cholesky n³/3. Per-sample flops at R Hz = mechanization + "
              "bookkeeping + propagation/R + update/(3R).\n")
    for k, v in FLOPS.items():
        md.append(f"**{k}** — {v['what']}: **{flop_total(k):,} flop**"
                  + (" + " + ", ".join(f"{n} {c}" for c, n in v["calls"].items())
                     if v["calls"] else ""))
        md.append("")
        for part, n in v["parts"].items():
            md.append(f"- {part}: {n:,}")
        md.append("")
    if mix is not None:
        md.append("## Executed instruction mix, core (emlog_ins_tools.bench.mix)\n")
        md.append("Per IMU sample at 100 Hz: "
                  + ", ".join(f"`{m}` {v:g}" for m, v in mix["top_mnemonics_per_sample"].items())
                  + ".\n")
    if profiles:
        md.append("## Instruction profiles (valgrind --tool=callgrind)\n")
        md.append("Shares are of all instructions under the profiled entry point; functions "
                  "inlined into a caller count as the caller (the last table splits "
                  "Filter::step's own code by the source file it was inlined from).\n")
        for k, p in profiles.items():
            md.append(f"### {p['title']}\n")
            md.append(f"{p['instructions']:,} instructions, "
                      f"{p['instructions_per_sample']:,.0f} per sample.\n")
            for key, label in [
                ("inclusive", "Inclusive (a function and what it calls)"),
                ("self", "Self (a function's own instructions)"),
                ("step_by_file", "Filter::step's own instructions by source file"),
            ]:
                if key not in p:
                    continue
                md.append(f"{label}:\n")
                md.append("| instructions | share | per sample | function |")
                md.append("|---|---|---|---|")
                for r in p[key]:
                    md.append(f"| {r['instructions']:,} | {r['percent']:.1f} % | "
                              f"{r['per_sample']:,.0f} | `{r['where']}` |")
                md.append("")
    return md


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True)
    ap.add_argument("--started", default="")
    ap.add_argument("--elapsed", type=float, default=float("nan"))
    ap.add_argument("--pyins-seconds", default="")
    ap.add_argument("--core-step", required=True)
    args = ap.parse_args()
    root = args.root
    out = os.path.join(root, "out", "bench")
    raw = os.path.join(out, "raw")

    fig = Figures()
    add = fig.add
    crit = criterion_results(root)
    native_rtf_100, native_rate_100 = native_core(add, crit)
    native_pieces(add, crit)
    c_abi(add, raw, native_rtf_100)
    fh, fp = fmu(add, raw)
    fmu_vs_c_abi(add, raw, fh)
    pi = python_ins(add, raw, native_rtf_100)
    peak, mix = limit(add, raw, native_rate_100)
    scaling(add, crit)
    al = memory(add, raw)
    profiles = profiles_section(add, raw, args.core_step, peak, mix, native_rate_100)

    machine, rustc = machine_info(args, raw)
    write_json(out, raw, machine, fig.figures, crit, fh, fp, pi, peak, al, profiles)
    md = markdown(machine, args.elapsed, rustc, fig.rows, fig.figures, mix, profiles)
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md[: 8 + len(fig.rows)]))


if __name__ == "__main__":
    sys.exit(main())
