"""Times EmLogIns.fmu driven by fmpy (``fmpy.fmi2.FMU2Slave``) over a simulated scenario.

    .venv/bin/python -m emlog_ins_tools.bench.fmpy_loop FMU_DIR INPUTS.csv PARAMS.txt [REPEATS [MAX_SAMPLES]]

The same loop as tools/bench-hosts/bench_fmu_host.c: for every row of INPUTS.csv (read into
memory first) ``setReal`` of the Real inputs, ``setBoolean`` of the Boolean one (log.valid), ``doStep(t, h = the row's
dt)``, ``getReal`` of every Real output and ``getInteger`` of every Integer output. PARAMS.txt
has "name value" lines (dotted parameter names, SI units). FMU_DIR is the unzipped FMU.

Three loops are timed (time.perf_counter, best of REPEATS, default 2):

* ``fmpy``: through FMU2Slave's methods, as a user of fmpy writes it;
* ``ctypes``: the same FMI calls through fmpy's own ctypes function objects with the argument
  arrays built once, i.e. without fmpy's per-call wrappers (array construction, status check,
  call logging hook) — what is left is the Python loop, ctypes' FFI, and the FMU itself;
* ``null``: the same number of Python-to-C calls to a C function that does nothing of note
  (``fmi2GetTypesPlatform``, which returns a static string): the Python/ctypes floor.

Prints one JSON object. The time spent inside the .so is measured by the C host in the same
run (tools/bench puts the two side by side): fmpy's own share = fmpy − C host.
"""
import ctypes
import json
import sys
import time

from fmpy.fmi2 import FMU2Slave

from .. import fmu as emlog_fmu
from .. import model_description


#: The dual-axis log's inputs, which the bench's host does not connect.
LATERAL_LOG = ("log.speed_lateral", "log.lateral_valid")


def read_inputs(path, columns, max_samples):
    data = emlog_fmu.read_inputs(path, columns)
    return data[:max_samples] if max_samples else data


def read_params(path):
    params = {}
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].split()
            if line:
                params[line[0]] = float(line[1])
    return params


def main():
    if not 4 <= len(sys.argv) <= 6:
        raise SystemExit(__doc__)
    fmu_dir, inputs_path, params_path = sys.argv[1:4]
    repeats = int(sys.argv[4]) if len(sys.argv) > 4 else 2
    max_samples = int(sys.argv[5]) if len(sys.argv) > 5 else 0
    md = model_description.read(fmu_dir)
    guid, ident = md.guid, md.model_identifier
    # The bench's scenario has no position fixes (its inputs.csv has every other input); its
    # host connects the IMU and a single-axis log: the fix and lateral log inputs keep their
    # start values.
    columns = emlog_fmu.TIME_COLUMNS + tuple(emlog_fmu.without_fix(md.names("input")))
    data = read_inputs(inputs_path, columns, max_samples)

    def table(names):
        return tuple(n for n in emlog_fmu.without_fix(names) if n not in LATERAL_LOG)
    params = read_params(params_path)
    real_in = table(md.names("input", "Real"))
    bool_in = table(md.names("input", "Boolean"))
    in_vr = [md[n].value_reference for n in real_in]
    valid_vr = [md[n].value_reference for n in bool_in]
    if len(valid_vr) != 1:
        raise SystemExit(f"expected one Boolean input, not {bool_in}")
    real_out = [md[n].value_reference for n in md.names("output", "Real")]
    int_out = [md[n].value_reference for n in md.names("output", "Integer")]
    # The final value compared between the loops (and reported).
    lat_index = md.names("output", "Real").index("nav.latitude")
    # Real parameters through setReal, Integer ones (imu.input, kf.max_rejections, ...) through
    # setInteger, Boolean ones (init.heading_unknown) through setBoolean: the FMU refuses a
    # parameter set through another type's setter.
    par_vr = [md[n].value_reference for n in params if md[n].type == "Real"]
    par_val = [v for n, v in params.items() if md[n].type == "Real"]
    int_par_vr = [md[n].value_reference for n in params if md[n].type == "Integer"]
    int_par_val = [int(v) for n, v in params.items() if md[n].type == "Integer"]
    bool_par_vr = [md[n].value_reference for n in params if md[n].type == "Boolean"]
    bool_par_val = [bool(v) for n, v in params.items() if md[n].type == "Boolean"]
    other = [n for n in params if md[n].type not in ("Real", "Integer", "Boolean")]
    if other:
        raise SystemExit(f"parameters neither Real, Integer nor Boolean: {other}")
    real_cols = [columns.index(n) for n in real_in]
    valid_col = columns.index(bool_in[0])
    rows_inputs = [[float(r[j]) for j in real_cols] for r in data]
    rows_valid = [[int(r[valid_col] != 0.0)] for r in data]
    rows_dt = [float(r[1]) for r in data]
    n = len(rows_dt)

    slave = FMU2Slave(
        guid=guid, unzipDirectory=fmu_dir, modelIdentifier=ident, instanceName="bench"
    )

    def start():
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.setReal(par_vr, par_val)
        slave.setInteger(int_par_vr, int_par_val)
        slave.setBoolean(bool_par_vr, bool_par_val)
        slave.enterInitializationMode()
        slave.exitInitializationMode()

    def stop():
        slave.terminate()
        slave.freeInstance()

    def loop_fmpy():
        t = 0.0
        out = None
        for k in range(n):
            slave.setReal(in_vr, rows_inputs[k])
            slave.setBoolean(valid_vr, rows_valid[k])
            slave.doStep(t, rows_dt[k])
            t += rows_dt[k]
            out = slave.getReal(real_out)
            slave.getInteger(int_out)
        return out[lat_index]

    f = slave._functions
    set_real, set_bool = f["fmi2SetReal"], f["fmi2SetBoolean"]
    do_step, get_real, get_int = f["fmi2DoStep"], f["fmi2GetReal"], f["fmi2GetInteger"]
    null_call = f["fmi2GetTypesPlatform"]

    def loop_ctypes():
        c = slave.component
        vr_in = (ctypes.c_uint * len(in_vr))(*in_vr)
        vr_valid = (ctypes.c_uint * 1)(*valid_vr)
        vr_real = (ctypes.c_uint * len(real_out))(*real_out)
        vr_int = (ctypes.c_uint * len(int_out))(*int_out)
        val_in = (ctypes.c_double * len(in_vr))()
        n_in = len(in_vr)
        val_valid = (ctypes.c_int * 1)()
        val_real = (ctypes.c_double * len(real_out))()
        val_int = (ctypes.c_int * len(int_out))()
        n_real, n_int = len(real_out), len(int_out)
        t = 0.0
        for k in range(n):
            val_in[:] = rows_inputs[k]
            val_valid[0] = rows_valid[k][0]
            if (
                set_real(c, vr_in, n_in, val_in)
                or set_bool(c, vr_valid, 1, val_valid)
                or do_step(c, t, rows_dt[k], 1)
                or get_real(c, vr_real, n_real, val_real)
                or get_int(c, vr_int, n_int, val_int)
            ):
                raise SystemExit(f"an FMI call failed at row {k}")
            t += rows_dt[k]
        return val_real[lat_index]

    def loop_null():
        for _ in range(n):
            null_call()
            null_call()
            null_call()
            null_call()
            null_call()

    result = {"program": "bench_fmpy", "inputs": inputs_path, "samples": n,
              "simulated_s": float(sum(rows_dt)), "repeats": repeats,
              "calls_per_step": 5, "real_outputs": len(real_out),
              "integer_outputs": len(int_out)}
    finals = []
    for name, loop, needs_instance in [
        ("fmpy", loop_fmpy, True),
        ("ctypes", loop_ctypes, True),
        ("null", loop_null, False),
    ]:
        times = []
        for _ in range(repeats):
            if needs_instance:
                start()
            t0 = time.perf_counter()
            final = loop()
            times.append(time.perf_counter() - t0)
            if needs_instance:
                finals.append(final)
                stop()
        result[name] = {"times_s": times, "best_s": min(times)}
    if len(set(finals)) != 1:
        raise SystemExit(f"the loops gave different final latitudes: {finals}")
    result["final"] = {"latitude": finals[0]}
    import fmpy

    result["fmpy_version"] = fmpy.__version__
    result["python"] = sys.version.split()[0]
    print(json.dumps(result))


if __name__ == "__main__":
    main()
