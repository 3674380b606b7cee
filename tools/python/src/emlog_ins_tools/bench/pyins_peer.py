"""Times the peer a user would pick instead of emlog-ins: python-ins (``pyins``) on the
paper's scenario, for tools/bench.

    PYTHONPATH=tools/python/src out/bench/venv-pyins/bin/python -m emlog_ins_tools.bench.pyins_peer INPUTS.csv SCENARIO.json SECONDS[,S2...] \
        [--with-bias-states]

Runs ``pyins.filters.run_feedback_filter`` (pyins' feedback, i.e. extended, Kalman filter
with its strapdown integrator) over the first SECONDS of the simulator's samples (the whole
file when SECONDS covers it; a comma-separated list runs each prefix in turn, to show how
its cost grows with the duration), aided by ``pyins.measurements.BodyVelocity`` at every
``kf.period`` (the log's forward speed as body-x velocity, 0 on body y and z, 1-sigma
``noise.log``): the same IMU data and the same aiding schedule as emlog-ins.

Conversion of the inputs: each row of inputs.csv is a rate held over [time, time + dt], so
pyins' increments (indexed by their end time) are ``theta = gyro * dt`` and ``dv = accel * dt``
(exact for held rates; pyins' own coning/sculling terms vanish for them). Both use body x
forward, y starboard, z down and NED; pyins takes degrees for angles. Initial solution: the
scenario's filter configuration (init.*); initial sigmas: sigma0.velocity, sigma0.roll
(level), sigma0.heading (azimuth), and 10 m of position (pyins estimates position; emlog-ins
does not).

Settings: pyins' defaults (``time_step=0.1`` s covariance propagation, ``with_altitude=True``,
default gyro and accelerometer models, i.e. no sensor-error states: a 9-state filter). With
``--with-bias-states`` the sensor models get bias states (sigma0.gyro_bias,
sigma0.accel_bias) and white noise (noise.gyro, noise.accel): 15 states (emlog-ins has 17).

tools/bench runs it with OPENBLAS_NUM_THREADS=1 (single-threaded like emlog-ins; with
OpenBLAS' default threads it is up to 3 times slower when the other core is busy, and no
faster on a quiet machine). Only the call of run_feedback_filter is timed (time.perf_counter), after an untimed warm-up
run over the first 30 s (numba compiles pyins' integrator on its first calls). Prints one JSON object
with the wall time, the simulated time, the real-time factor, and the final position (so that
a run that failed to navigate shows).
"""
import json
import math
import sys
import time
import warnings
from importlib import metadata

import numpy as np
import pandas as pd
from pyins import filters, inertial_sensor, measurements

DEG = 180.0 / math.pi
# Simulated seconds of the untimed warm-up run.
WARM_UP_S = 30.0


def main():
    # sigma0.velocity = 0 makes pyins' reported sigmas sqrt(-tiny) now and then.
    warnings.simplefilter("ignore", RuntimeWarning)
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    with_bias = "--with-bias-states" in sys.argv[1:]
    if len(args) != 3:
        raise SystemExit(__doc__)
    inputs_path, scenario_path = args[0], args[1]
    prefixes = [float(x) for x in args[2].split(",")]
    with open(scenario_path) as f:
        par = json.load(f)["parameters"]
    data = np.loadtxt(inputs_path, delimiter=",", skiprows=1, ndmin=2)
    end = data[:, 0] + data[:, 1]
    t_end = end
    dt = data[:, 1]

    def run(until):
        """Runs pyins over the samples ending by `until` [s]; returns (result, wall s)."""
        keep = t_end <= until * (1 + 1e-12)
        increments = pd.DataFrame(
            {
                "dt": dt[keep],
                "theta_x": data[keep, 2] * dt[keep],
                "theta_y": data[keep, 3] * dt[keep],
                "theta_z": data[keep, 4] * dt[keep],
                "dv_x": data[keep, 5] * dt[keep],
                "dv_y": data[keep, 6] * dt[keep],
                "dv_z": data[keep, 7] * dt[keep],
            },
            index=pd.Index(t_end[keep], name="time"),
        )
        meas = pd.DataFrame(
            {
                "VX": data[keep & at_update, 8],
                "VY": np.zeros((keep & at_update).sum()),
                "VZ": np.zeros((keep & at_update).sum()),
            },
            index=pd.Index(t_end[keep & at_update], name="time"),
        )
        body_velocity = measurements.BodyVelocity(meas, par["noise.log"])
        t0 = time.perf_counter()
        result = filters.run_feedback_filter(
            initial,
            10.0,
            par["sigma0.velocity"],
            par["sigma0.roll"] * DEG,
            par["sigma0.heading"] * DEG,
            increments,
            measurements=[body_velocity],
            **kwargs,
        )
        return result, time.perf_counter() - t0

    # Body-velocity measurements at the update times k * kf.period, from the log reading of
    # the sample that ends there (the reading emlog-ins' update uses), when it is valid.
    period = par["kf.period"]
    k_end = np.round(t_end / period)
    at_update = (np.abs(t_end - k_end * period) < 1e-9) & (k_end > 0) & (data[:, 9] != 0)
    initial = pd.Series(
        {
            "lat": par["init.latitude"] * DEG,
            "lon": par["init.longitude"] * DEG,
            "alt": par["init.height"],
            "VN": par["init.v_north"],
            "VE": par["init.v_east"],
            "VD": 0.0,
            "roll": par["init.roll"] * DEG,
            "pitch": par["init.pitch"] * DEG,
            "heading": par["init.heading"] * DEG,
        },
        name=0.0,
    )
    kwargs = {}
    if with_bias:
        kwargs["gyro_model"] = inertial_sensor.EstimationModel(
            bias_sd=par["sigma0.gyro_bias"], noise=par["noise.gyro"]
        )
        kwargs["accel_model"] = inertial_sensor.EstimationModel(
            bias_sd=par["sigma0.accel_bias"], noise=par["noise.accel"]
        )

    # Warm-up (not timed): numba compiles pyins' integrator on its first calls (one
    # specialisation per argument layout met), scipy and pandas load lazily.
    run(min([WARM_UP_S] + prefixes))
    runs = []
    for seconds in prefixes:
        result, wall = run(seconds)
        n = int((t_end <= seconds * (1 + 1e-12)).sum())
        simulated = float(t_end[n - 1])
        last = result.trajectory.iloc[-1]
        runs.append(
            {
                "samples": n,
                "measurements": int((at_update & (t_end <= simulated)).sum()),
                "simulated_s": simulated,
                "wall_s": wall,
                "real_time_factor": simulated / wall,
                "samples_per_s": n / wall,
                "final": {
                    "lat_deg": float(last["lat"]),
                    "lon_deg": float(last["lon"]),
                    "heading_deg": float(last["heading"]),
                },
            }
        )
    # The headline: python-ins' fastest rate (its cost per step grows with the duration).
    best = max(runs, key=lambda r: r["real_time_factor"])
    n_states = 9 + (6 if with_bias else 0)
    print(
        json.dumps(
            dict(
                {
                    "program": "bench_pyins",
                    "package": "python-ins",
                    "version": metadata.version("python-ins"),
                    "numpy": np.__version__,
                    "pandas": pd.__version__,
                    "python": sys.version.split()[0],
                    "settings": "defaults (time_step 0.1 s, with_altitude, default sensor "
                    "models)"
                    if not with_bias
                    else "defaults + gyro/accel bias states and noise from the scenario",
                    "states": n_states,
                    "runs": runs,
                },
                **best,
            )
        )
    )


if __name__ == "__main__":
    main()
