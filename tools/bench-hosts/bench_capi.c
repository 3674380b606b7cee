/*
 * bench_capi.c: times the emlog-ins filter through its C ABI (emlog_ins_step) over a whole
 * simulated scenario, for tools/bench.
 *
 *     bench_capi INPUTS.csv PARAMS.txt [REPEATS [MAX_SAMPLES]]
 *
 * INPUTS.csv is the simulator's (emlog-ins-tools simulate), read into memory before anything
 * is timed; PARAMS.txt has "name value" lines (dotted parameter names, SI units), the
 * scenario's filter configuration. Each repeat creates a filter (emlog_ins_new), feeds it every
 * sample with one emlog_ins_step call (dt = the row's dt), and destroys it; only that loop is
 * timed (CLOCK_MONOTONIC). REPEATS defaults to 5; the best is the figure of merit. MAX_SAMPLES
 * (default: all) limits the samples, e.g. for a profile under valgrind.
 *
 * Prints one JSON object: samples, simulated seconds, per-repeat times, best and median, and
 * the final solution's position and heading (all repeats must agree: the filter is
 * deterministic).
 *
 * Build: cc -O2 -std=c99 -I capi/include tools/bench-hosts/bench_capi.c target/release/libemlog_ins.a \
 *            -lpthread -ldl -lm
 */
#include "bench_common.h"

#include "emlog_ins.h"

#include <inttypes.h>

static int apply_param(void *ctx, const char *name, double value) {
    EmLogInsStatus st = emlog_ins_config_set((EmLogInsConfig *)ctx, name, value);
    if (st != EMLOG_INS_OK) {
        fprintf(stderr, "bench_capi: %s: %s\n", name, emlog_ins_status_message(st));
        return -1;
    }
    return 0;
}

int main(int argc, char **argv) {
    BenchSample *rows = NULL;
    size_t n = 0;
    size_t k;
    int repeats = 5;
    int r;
    double times[64];
    double sim_seconds = 0.0;
    EmLogInsSolution first;
    EmLogInsConfig cfg = emlog_ins_config_default();
    if (argc < 3 || argc > 5) {
        fprintf(stderr, "usage: bench_capi INPUTS.csv PARAMS.txt [REPEATS [MAX_SAMPLES]]\n");
        return 2;
    }
    if (emlog_ins_check_abi(EMLOG_INS_API_VERSION, sizeof(EmLogInsConfig),
                            sizeof(EmLogInsSolution)) != EMLOG_INS_OK) {
        fprintf(stderr, "bench_capi: header and library do not match\n");
        return 1;
    }
    if (argc >= 4) {
        repeats = atoi(argv[3]);
        if (repeats < 1 || repeats > 64) {
            fprintf(stderr, "bench_capi: REPEATS must be in 1..64\n");
            return 2;
        }
    }
    if (bench_read_inputs(argv[1], &rows, &n) != 0 ||
        bench_read_params(argv[2], apply_param, &cfg) != 0) {
        return 1;
    }
    if (argc >= 5) {
        size_t max = (size_t)strtoull(argv[4], NULL, 10);
        if (max > 0 && max < n) {
            n = max;
        }
    }
    for (k = 0; k < n; ++k) {
        sim_seconds += rows[k].dt;
    }
    memset(&first, 0, sizeof first);
    for (r = 0; r < repeats; ++r) {
        EmLogIns *ins = NULL;
        EmLogInsSolution sol;
        EmLogInsStatus st = emlog_ins_new(&cfg, &ins);
        double t0;
        double t1;
        if (st != EMLOG_INS_OK) {
            fprintf(stderr, "bench_capi: emlog_ins_new: %s\n", emlog_ins_status_message(st));
            return 1;
        }
        t0 = bench_now();
        for (k = 0; k < n; ++k) {
            const BenchSample *s = &rows[k];
            st = emlog_ins_step(ins, s->dt, s->gyro, s->accel, s->log_speed, s->log_valid != 0);
            if (st != EMLOG_INS_OK) {
                fprintf(stderr, "bench_capi: emlog_ins_step at row %zu: %s (%s)\n", k,
                        emlog_ins_status_message(st), emlog_ins_last_error(ins));
                return 1;
            }
        }
        t1 = bench_now();
        times[r] = t1 - t0;
        sol.struct_size = sizeof sol;
        st = emlog_ins_solution(ins, &sol);
        emlog_ins_free(ins);
        if (st != EMLOG_INS_OK) {
            fprintf(stderr, "bench_capi: emlog_ins_solution: %s\n", emlog_ins_status_message(st));
            return 1;
        }
        if (r == 0) {
            first = sol;
        } else if (memcmp(&first.nav, &sol.nav, sizeof sol.nav) != 0) {
            fprintf(stderr, "bench_capi: repeat %d gave a different solution\n", r);
            return 1;
        }
    }
    printf("{\"program\": \"bench_capi\", \"inputs\": \"%s\", \"samples\": %zu, "
           "\"simulated_s\": %.9g, \"repeats\": %d, ",
           argv[1], n, sim_seconds, repeats);
    bench_print_times(stdout, times, repeats);
    printf(", \"final\": {\"time\": %.17g, \"latitude\": %.17g, \"longitude\": %.17g, "
           "\"heading\": %.17g, \"updates\": %" PRIu64 "}}\n",
           first.time, first.nav.latitude, first.nav.longitude, first.nav.heading,
           first.kf.updates);
    free(rows);
    return 0;
}
