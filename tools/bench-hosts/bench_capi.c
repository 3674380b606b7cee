/*
 * bench_capi.c: times the emlog-ins filter through its C ABI (emlog_ins_step) over a whole
 * simulated scenario, for tools/bench.
 *
 *     bench_capi INPUTS.csv PARAMS.txt [REPEATS [MAX_SAMPLES [step|solution]]]
 *
 * INPUTS.csv is the simulator's (emlog-ins-tools simulate), read into memory before anything
 * is timed; PARAMS.txt has "name value" lines (dotted parameter names, SI units), the
 * scenario's filter configuration. Each repeat creates a filter (emlog_ins_new), feeds it every
 * sample with one emlog_ins_step call (dt = the row's dt), and destroys it; only that loop is
 * timed (CLOCK_MONOTONIC). That is the series "step only". A second series, "step +
 * solution", does the same and reads the whole solution (emlog_ins_solution) after every
 * step, as a host that uses the filter's outputs at every sample does. REPEATS defaults to 5;
 * the best of each series is its figure of merit. MAX_SAMPLES (default, or 0: all) limits the
 * samples, e.g. for a profile under valgrind; a 5th argument runs one series alone ("step" or
 * "solution", e.g. for a profile).
 *
 * Prints one JSON object: samples, simulated seconds, for each series run ("step_only",
 * "step_solution") the per-repeat times, best and median, and the final solution's position
 * and heading (all repeats of both series must agree: the filter is deterministic). The
 * step-only series is also at the top level (times_s, best_s, median_s).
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
    double times[2][64];
    int series;
    int first_series = 0;
    int last_series = 1;
    int have_first = 0;
    double sim_seconds = 0.0;
    EmLogInsSolution first;
    EmLogInsConfig cfg = emlog_ins_config_default();
    if (argc == 6) {
        if (strcmp(argv[5], "step") == 0) {
            last_series = 0;
        } else if (strcmp(argv[5], "solution") == 0) {
            first_series = 1;
        }
    }
    if (argc < 3 || argc > 6 || (argc == 6 && first_series == 0 && last_series == 1)) {
        fprintf(stderr, "usage: bench_capi INPUTS.csv PARAMS.txt [REPEATS [MAX_SAMPLES "
                        "[step|solution]]]\n");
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
    for (series = first_series; series <= last_series; ++series) {
        for (r = 0; r < repeats; ++r) {
            EmLogIns *ins = NULL;
            EmLogInsSolution sol;
            EmLogInsStatus st = emlog_ins_new(&cfg, &ins);
            double t0;
            double t1;
            if (st != EMLOG_INS_OK) {
                fprintf(stderr, "bench_capi: emlog_ins_new: %s\n",
                        emlog_ins_status_message(st));
                return 1;
            }
            sol.struct_size = sizeof sol;
            t0 = bench_now();
            for (k = 0; k < n; ++k) {
                const BenchSample *s = &rows[k];
                st = emlog_ins_step(ins, s->dt, s->gyro, s->accel, s->log_speed,
                                    s->log_valid != 0);
                if (st == EMLOG_INS_OK && series == 1) {
                    st = emlog_ins_solution(ins, &sol);
                }
                if (st != EMLOG_INS_OK) {
                    fprintf(stderr, "bench_capi: %s at row %zu: %s (%s)\n",
                            series == 1 ? "emlog_ins_step/emlog_ins_solution" : "emlog_ins_step",
                            k, emlog_ins_status_message(st), emlog_ins_last_error(ins));
                    return 1;
                }
            }
            t1 = bench_now();
            times[series][r] = t1 - t0;
            st = emlog_ins_solution(ins, &sol);
            emlog_ins_free(ins);
            if (st != EMLOG_INS_OK) {
                fprintf(stderr, "bench_capi: emlog_ins_solution: %s\n",
                        emlog_ins_status_message(st));
                return 1;
            }
            if (!have_first) {
                first = sol;
                have_first = 1;
            } else if (memcmp(&first.nav, &sol.nav, sizeof sol.nav) != 0) {
                fprintf(stderr, "bench_capi: series %d repeat %d gave a different solution\n",
                        series, r);
                return 1;
            }
        }
    }
    printf("{\"program\": \"bench_capi\", \"inputs\": \"%s\", \"samples\": %zu, "
           "\"simulated_s\": %.9g, \"repeats\": %d, ",
           argv[1], n, sim_seconds, repeats);
    if (first_series == 0) {
        double copy[64];
        memcpy(copy, times[0], sizeof copy);
        bench_print_times(stdout, copy, repeats);
        printf(", \"step_only\": {");
        bench_print_times(stdout, times[0], repeats);
        printf("}");
    }
    if (last_series == 1) {
        printf("%s\"step_solution\": {", first_series == 0 ? ", " : "");
        bench_print_times(stdout, times[1], repeats);
        printf("}");
    }
    printf(", \"final\": {\"time\": %.17g, \"latitude\": %.17g, \"longitude\": %.17g, "
           "\"heading\": %.17g, \"updates\": %" PRIu64 "}}\n",
           first.time, first.nav.latitude, first.nav.longitude, first.nav.heading,
           first.kf.updates);
    free(rows);
    return 0;
}
