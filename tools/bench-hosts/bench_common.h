/*
 * bench_common.h: shared helpers of the C benchmark programs run by tools/bench
 * (bench_capi.c, bench_fmu_host.c): reading the simulator's inputs.csv into memory before
 * anything is timed, reading "name value" parameter files, a monotonic clock.
 *
 * Header-only (static functions) so that each benchmark is one `cc` command.
 */
#ifndef EMLOG_INS_BENCH_COMMON_H
#define EMLOG_INS_BENCH_COMMON_H

#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* The first columns of inputs.csv (emlog-ins-tools simulate writes every input in the order of
 * the core's table of inputs: the IMU's and the log's first); later columns are ignored. */
#define BENCH_N_COLUMNS 10
static const char BENCH_HEADER[] =
    "time,dt,imu.gyro_x,imu.gyro_y,imu.gyro_z,imu.accel_x,imu.accel_y,imu.accel_z,"
    "log.speed,log.valid";

/* One input sample: held over [time, time + dt]; SI units. */
typedef struct {
    double time;
    double dt;
    double gyro[3];
    double accel[3];
    double log_speed;
    int log_valid;
} BenchSample;

/* Seconds on the monotonic clock. */
static double bench_now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void bench_strip_eol(char *s) {
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r')) {
        s[--n] = '\0';
    }
}

/*
 * Reads every row of inputs.csv at `path` into a malloc'ed array (stored in *out, count in
 * *n). Returns 0 on success; prints the reason and returns -1 otherwise.
 */
static int bench_read_inputs(const char *path, BenchSample **out, size_t *n) {
    char line[1024];
    size_t cap = 1 << 16;
    size_t count = 0;
    long lineno = 1;
    BenchSample *rows;
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        perror(path);
        return -1;
    }
    if (fgets(line, sizeof line, f) == NULL) {
        fprintf(stderr, "%s: empty file\n", path);
        fclose(f);
        return -1;
    }
    bench_strip_eol(line);
    if (strncmp(line, BENCH_HEADER, sizeof BENCH_HEADER - 1) != 0 ||
        (line[sizeof BENCH_HEADER - 1] != '\0' && line[sizeof BENCH_HEADER - 1] != ',')) {
        fprintf(stderr, "%s: unexpected header \"%s\"\n", path, line);
        fclose(f);
        return -1;
    }
    rows = (BenchSample *)malloc(cap * sizeof *rows);
    if (rows == NULL) {
        fclose(f);
        return -1;
    }
    while (fgets(line, sizeof line, f) != NULL) {
        double v[BENCH_N_COLUMNS];
        const char *p = line;
        int k;
        lineno++;
        bench_strip_eol(line);
        if (line[0] == '\0') {
            continue;
        }
        for (k = 0; k < BENCH_N_COLUMNS; ++k) {
            char *end;
            v[k] = strtod(p, &end);
            if (end == p || (k < BENCH_N_COLUMNS - 1 && *end != ',') ||
                (k == BENCH_N_COLUMNS - 1 && *end != '\0' && *end != ',')) {
                fprintf(stderr, "%s:%ld: bad row\n", path, lineno);
                free(rows);
                fclose(f);
                return -1;
            }
            p = end + 1;
        }
        if (count == cap) {
            BenchSample *bigger;
            cap *= 2;
            bigger = (BenchSample *)realloc(rows, cap * sizeof *rows);
            if (bigger == NULL) {
                free(rows);
                fclose(f);
                return -1;
            }
            rows = bigger;
        }
        rows[count].time = v[0];
        rows[count].dt = v[1];
        rows[count].gyro[0] = v[2];
        rows[count].gyro[1] = v[3];
        rows[count].gyro[2] = v[4];
        rows[count].accel[0] = v[5];
        rows[count].accel[1] = v[6];
        rows[count].accel[2] = v[7];
        rows[count].log_speed = v[8];
        rows[count].log_valid = v[9] != 0.0;
        count++;
    }
    fclose(f);
    *out = rows;
    *n = count;
    return 0;
}

/*
 * Calls `apply(ctx, name, value)` for every "name value" line of the file at `path` ('#'
 * starts a comment). Returns 0 on success, -1 on a malformed line or a failed `apply`.
 */
static int bench_read_params(const char *path, int (*apply)(void *, const char *, double),
                             void *ctx) {
    char line[512];
    int lineno = 0;
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        perror(path);
        return -1;
    }
    while (fgets(line, sizeof line, f) != NULL) {
        char name[256];
        char text[256];
        char *hash;
        char *end;
        int n;
        lineno++;
        hash = strchr(line, '#');
        if (hash != NULL) {
            *hash = '\0';
        }
        n = sscanf(line, "%255s %255s", name, text);
        if (n <= 0) {
            continue;
        }
        if (n != 2) {
            fprintf(stderr, "%s:%d: expected \"name value\"\n", path, lineno);
            fclose(f);
            return -1;
        }
        {
            double value = strtod(text, &end);
            if (end == text || *end != '\0' || apply(ctx, name, value) != 0) {
                fprintf(stderr, "%s:%d: cannot apply %s = %s\n", path, lineno, name, text);
                fclose(f);
                return -1;
            }
        }
    }
    fclose(f);
    return 0;
}

static int bench_cmp_double(const void *a, const void *b) {
    double x = *(const double *)a;
    double y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Prints `"key": [t0, t1, ...], "best_s": min, "median_s": median` (sorts `t` in place). */
static void bench_print_times(FILE *out, double *t, int n) {
    int k;
    fprintf(out, "\"times_s\": [");
    for (k = 0; k < n; ++k) {
        fprintf(out, "%s%.9g", k ? ", " : "", t[k]);
    }
    fprintf(out, "]");
    qsort(t, (size_t)n, sizeof *t, bench_cmp_double);
    fprintf(out, ", \"best_s\": %.9g, \"median_s\": %.9g", t[0], t[n / 2]);
}

#endif /* EMLOG_INS_BENCH_COMMON_H */
