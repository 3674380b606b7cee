"""Soak test of the packaged FMU (skipped unless ``EMLOG_INS_SOAK=1``; run by ``tools/soak``).

24 h of simulated time at 50 Hz (4.32 million ``fmi2DoStep`` calls) through
``target/fmu/EmLogIns.fmu`` with fmpy's FMU2Slave (the project's :class:`emlog_ins_tools.fmu.Instance`
wrapper). The inputs are synthesized on the fly in one-hour chunks with numpy (24 h of CSV
would be ~600 MB): a vehicle running north at 4.572 m/s (15 ft/s, the paper's speed) on the
WGS-84 ellipsoid, level, from 37° N, with the exact kinematic IMU signals of that motion
(earth rate, transport rate, Coriolis, gravity at the current latitude), constant gyro,
accelerometer and log errors plus white noise, a 10-minute log outage every 6 hours and a
log outlier burst every hour. The FMU's INS starts misaligned (heading 1°, roll and pitch
0.3°).

Checked at every step: the step is accepted and every output (real and integer) is finite.
Also: the 1-sigmas stay below bounds, the Kalman counters advance (updates every 3 s except
in outages) in every hour, the final time is 86400 s, and the position stays within a
sanity bound of the truth (the run is straight, so the log scale factor and heading are
weakly observable and the dead-reckoning error grows with the distance). ``EMLOG_INS_SOAK_HOURS`` shortens the run (e.g. 0.5 for a quick try).
"""

from __future__ import annotations

import math
import os
import time

import numpy as np
import pytest
from helpers import start

pytestmark = pytest.mark.skipif(os.environ.get("EMLOG_INS_SOAK") != "1", reason="soak test: set EMLOG_INS_SOAK=1 (tools/soak)")

RATE = 50.0  # Hz
DT = 1.0 / RATE
CHUNK = 180_000  # steps per synthesized chunk (1 h)
SPEED = 15.0 * 0.3048  # m/s, north
LAT0 = math.radians(37.0)
LON0 = math.radians(127.0)

# WGS-84 and the earth rate (as in the core's earth model).
A = 6_378_137.0
E2 = 6.694_379_990_14e-3
OMEGA = 7.292_115e-5

# Injected sensor errors.
GYRO_BIAS = np.array([2.0, -1.5, 3.0]) * math.radians(1.0) / 3600.0  # rad/s
ACCEL_BIAS = np.array([3e-4, -2e-4, 0.0]) * 9.80665  # m/s²
GYRO_NOISE = 0.3 * math.radians(1.0) / 3600.0 / math.sqrt(DT)  # rad/s per sample (0.3 °/h/√Hz)
ACCEL_NOISE = 3e-5 * 9.80665 / math.sqrt(DT)  # m/s² per sample
LOG_SCALE = 0.02
LOG_BIAS = 0.1  # m/s
LOG_NOISE = 0.1  # m/s


def meridian_radius(lat: np.ndarray) -> np.ndarray:
    return A * (1.0 - E2) / (1.0 - E2 * np.sin(lat) ** 2) ** 1.5


def gravity(lat: np.ndarray) -> np.ndarray:
    """Somigliana normal gravity on the ellipsoid [m/s²]."""
    s2 = np.sin(lat) ** 2
    return 9.780_325_335_9 * (1.0 + 0.001_931_852_652_41 * s2) / np.sqrt(1.0 - E2 * s2)


def latitude(t: np.ndarray) -> np.ndarray:
    """Latitude of the vehicle running north at SPEED from LAT0 (first-order in the change of
    the meridian radius, which is enough over 400 km)."""
    r0 = meridian_radius(np.array(LAT0))
    lat1 = LAT0 + SPEED * t / r0
    r1 = meridian_radius(0.5 * (LAT0 + lat1))
    return LAT0 + SPEED * t / r1


def chunk_inputs(k0: int, n: int, rng: np.random.Generator) -> np.ndarray:
    """Inputs of steps k0 … k0+n−1: columns gyro x/y/z, accel x/y/z, log speed, log valid.
    Each sample is the mid-interval value of the exact signals of the motion."""
    t = (np.arange(k0, k0 + n) + 0.5) * DT
    lat = latitude(t)
    rm = meridian_radius(lat)
    # Body = NED (level, heading north). ω_ib = ω_ie + ω_en; f = (2ω_ie + ω_en) × v − g.
    w_n = OMEGA * np.cos(lat)
    w_d = -OMEGA * np.sin(lat)
    rho_e = -SPEED / rm
    out = np.empty((n, 8))
    out[:, 0] = w_n
    out[:, 1] = rho_e
    out[:, 2] = w_d
    out[:, 3] = 0.0
    out[:, 4] = -2.0 * OMEGA * np.sin(lat) * SPEED
    out[:, 5] = SPEED**2 / rm - gravity(lat)
    out[:, 0:3] += GYRO_BIAS + GYRO_NOISE * rng.standard_normal((n, 3))
    out[:, 3:6] += ACCEL_BIAS + ACCEL_NOISE * rng.standard_normal((n, 3))
    out[:, 6] = (1.0 + LOG_SCALE) * SPEED + LOG_BIAS + LOG_NOISE * rng.standard_normal(n)
    secs = t % 21_600.0
    outage = (secs >= 7_200.0) & (secs < 7_800.0)  # 10 min every 6 h
    burst = (t % 3_600.0 >= 1_800.0) & (t % 3_600.0 < 1_806.0)  # 6 s of +5 m/s every hour
    out[burst, 6] += 5.0
    out[:, 7] = np.where(outage, 0.0, 1.0)
    return out


def test_soak_24h_at_50hz_through_fmpy(package):
    hours = float(os.environ.get("EMLOG_INS_SOAK_HOURS", "24"))
    steps = int(round(hours * 3600.0 * RATE))
    duration = steps * DT
    params = {
        "init.latitude": LAT0,
        "init.longitude": LON0,
        "init.v_north": SPEED,
        "init.roll": math.radians(0.3),
        "init.pitch": math.radians(-0.3),
        "init.heading": math.radians(1.0),
    }
    inst = start(package, _Sc(params, duration), name="soak", logging_on=False)
    names = package.outputs
    idx = {n: i for i, n in enumerate(names)}
    sigma_idx = [i for n, i in idx.items() if n.startswith("sigma.")]
    sigma0 = None
    out = np.empty(len(names))
    max_sigma = np.zeros(len(sigma_idx))
    rng = np.random.default_rng(20240601)
    updates_at_hour: list[float] = []
    t0 = time.perf_counter()
    tc = 0.0
    try:
        inst.outputs_into(out)
        assert np.isfinite(out).all()
        sigma0 = out[sigma_idx].copy()
        k = 0
        while k < steps:
            n = min(CHUNK, steps - k)
            x = chunk_inputs(k, n, rng)
            for j in range(n):
                row = x[j]
                inst.set_inputs(row[0:7], (row[7] != 0.0,))  # gyro, accel, log speed; log valid
                inst.do_step(tc, DT)  # raises on any status but OK / Warning
                tc = (k + j + 1) * DT  # the FMU's time, as it accumulates (no drift)
                inst.outputs_into(out)
                if not np.isfinite(out).all():
                    bad = [names[i] for i in np.flatnonzero(~np.isfinite(out))]
                    raise AssertionError(f"non-finite outputs at t = {tc} s: {bad}")
                np.maximum(max_sigma, out[sigma_idx], out=max_sigma)
            k += n
            updates_at_hour.append(out[idx["kf.updates"]])
            err = (out[idx["nav.latitude"]] - latitude(np.array(tc))) * meridian_radius(np.array(LAT0))
            print(
                f"soak: t = {tc:8.0f} s, kf.updates {out[idx['kf.updates']]:.0f}, "
                f"kf.rejected {out[idx['kf.rejected']]:.0f}, north error {float(err):8.1f} m, "
                f"sigma.heading {out[idx['sigma.heading']]:.2e} rad, "
                f"wall {time.perf_counter() - t0:6.1f} s",
                flush=True,
            )
        wall = time.perf_counter() - t0
        final_time = inst.slave.getRealStatus(2)  # fmi2LastSuccessfulTime
        snapshot = inst.snapshot()
    finally:
        inst.close()
    print(f"soak: {steps} steps ({duration:.0f} s simulated) in {wall:.1f} s wall ({steps / wall:.0f} steps/s)")
    assert abs(final_time - duration) <= 1e-6 * duration
    assert len(snapshot) > 0
    # Kalman updates every 3 s outside the outages (10 min in every 6 h): ≥ 90 % of them.
    expected = duration / 3.0 * (1.0 - 600.0 / 21_600.0)
    updates = out[idx["kf.updates"]]
    assert updates >= 0.9 * expected, f"only {updates} of ~{expected:.0f} updates"
    # Counters advanced in every hour.
    assert all(b > a for a, b in zip(updates_at_hour, updates_at_hour[1:])), updates_at_hour
    # 1-sigmas bounded: never above 10× their initial value (or 10 m/s for the velocity,
    # whose initial sigma is 0) — but for the position's, which without fixes grow with the
    # distance run (checked below against the position error).
    position = np.array([names[i].startswith("sigma.position_") for i in sigma_idx])
    bound = np.maximum(10.0 * sigma0, 10.0)
    over = (max_sigma > bound) & ~position
    assert not over.any(), {names[i]: m for i, m, o in zip(sigma_idx, max_sigma, over) if o}
    # Position: a sanity bound only. On a straight run without position fixes the log's
    # scale-factor error (2 %) is unobservable and a heading error cannot be told from a
    # cross-track sea current (the filter estimates one), so the dead-reckoning error grows
    # with the distance: 24 h gave 31 km after 395 km (8 %: 8.7 km along track, the scale
    # factor; the rest across, ~4° of heading absorbed as current, within 2 sigma.heading).
    # 20 % + 2 km still catches a filter that diverges or stops integrating.
    lat_err = abs(out[idx["nav.latitude"]] - float(latitude(np.array(duration)))) * A
    lon_err = abs(out[idx["nav.longitude"]] - LON0) * A * math.cos(LAT0)
    err = math.hypot(lat_err, lon_err)
    sigma_h = out[idx["sigma.position_horizontal"]]
    print(
        f"soak: final position error {err:.0f} m after {SPEED * duration / 1000:.0f} km, "
        f"sigma.position_horizontal {sigma_h:.0f} m"
    )
    assert err < 0.2 * SPEED * duration + 2000.0
    # The position sigma tells the truth about it: the error within 3 sigma, the sigma
    # within the same sanity bound.
    assert err <= 3.0 * sigma_h, (err, sigma_h)
    assert max_sigma[position].max() < 0.2 * SPEED * duration + 2000.0


class _Sc:
    """The minimum of a helpers.Scenario that :func:`helpers.start` needs."""

    def __init__(self, params: dict[str, float], stop: float):
        self.params = params
        self.stop = stop
