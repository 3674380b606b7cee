/*
 * paper.c: runs the emlog-ins navigation filter through its C API over IMU and log samples
 * (the paper's first 600 s, as written by the core's simulator) and prints the final
 * solution as "name value" lines.
 *
 *     paper INPUTS.csv PARAMS.txt [T_END]
 *
 * INPUTS.csv has a header naming its columns, among them
 *     time,dt,imu.gyro_x,imu.gyro_y,imu.gyro_z,imu.accel_x,imu.accel_y,imu.accel_z,log.speed,log.valid
 * in any order (other columns, such as a position fix's, are ignored), and one sample per row, held over [time, time + dt] (SI units: s, rad/s, m/s^2, m/s;
 * log.valid 0 or 1). PARAMS.txt has one parameter per line, "name value" or "name=value"
 * with the dotted parameter name (init.latitude ...) and the value in SI units; '#' starts a
 * comment. Rows with time >= T_END (default 600 s) are not used.
 *
 * Halfway through, the example saves the filter state, destroys the filter and restores the
 * state into a new one, to show (and test) that a restored filter continues identically.
 *
 * Build (static):  cc -std=c99 -I capi/include paper.c target/release/libemlog_ins.a \
 *                     -lpthread -ldl -lm
 */
#include "emlog_ins.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define N_COLUMNS 10
#define MAX_COLUMNS 64

/* The columns the example uses, in the order of v[] below. */
static const char *const COLUMNS[N_COLUMNS] = {
    "time",        "dt",          "imu.gyro_x",  "imu.gyro_y", "imu.gyro_z",
    "imu.accel_x", "imu.accel_y", "imu.accel_z", "log.speed",  "log.valid"};

/* Prints why a call failed; returns 1 (the exit status). */
static int fail(const char *what, EmLogInsStatus status, const EmLogIns *ins) {
    fprintf(stderr, "paper: %s: %s", what, emlog_ins_status_message(status));
    if (ins != NULL) {
        fprintf(stderr, " (%s)", emlog_ins_last_error(ins));
    }
    fprintf(stderr, "\n");
    return 1;
}

static void strip_eol(char *s) {
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r')) {
        s[--n] = '\0';
    }
}

/* Applies every "name value" line of the file at `path` to `cfg`; 0 on success. */
static int read_params(const char *path, EmLogInsConfig *cfg) {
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
        char *p;
        char *end;
        double value;
        int n;
        EmLogInsStatus st;
        lineno++;
        p = strchr(line, '#');
        if (p != NULL) {
            *p = '\0';
        }
        for (p = line; *p != '\0'; ++p) {
            if (*p == '=') {
                *p = ' ';
            }
        }
        n = sscanf(line, "%255s %255s", name, text);
        if (n <= 0) {
            continue; /* blank line */
        }
        value = strtod(text, &end);
        if (n != 2 || end == text || *end != '\0') {
            fprintf(stderr, "%s:%d: expected \"name value\"\n", path, lineno);
            fclose(f);
            return -1;
        }
        st = emlog_ins_config_set(cfg, name, value);
        if (st != EMLOG_INS_OK) {
            fprintf(stderr, "%s:%d: %s: %s\n", path, lineno, name,
                    emlog_ins_status_message(st));
            fclose(f);
            return -1;
        }
    }
    fclose(f);
    return 0;
}

/* Parses one CSV row of N_COLUMNS numbers; 0 on success. */
/* Finds the column of each name of COLUMNS in the header `line` (modified): at[k] is the
 * header position of COLUMNS[k]; returns the number of header columns, or -1 (a name
 * missing, or more than MAX_COLUMNS columns). */
static int parse_header(char *line, int at[N_COLUMNS]) {
    int n = 0;
    int k;
    char *name = strtok(line, ",");
    for (k = 0; k < N_COLUMNS; ++k) {
        at[k] = -1;
    }
    while (name != NULL) {
        if (n == MAX_COLUMNS) {
            return -1;
        }
        for (k = 0; k < N_COLUMNS; ++k) {
            if (strcmp(name, COLUMNS[k]) == 0) {
                at[k] = n;
            }
        }
        ++n;
        name = strtok(NULL, ",");
    }
    for (k = 0; k < N_COLUMNS; ++k) {
        if (at[k] < 0) {
            return -1;
        }
    }
    return n;
}

/* Reads the `n` numbers of a row and picks the used ones into v (COLUMNS order); 0 on
 * success. */
static int parse_row(const char *line, int n, const int at[N_COLUMNS], double v[N_COLUMNS]) {
    double all[MAX_COLUMNS];
    const char *p = line;
    int k;
    for (k = 0; k < n; ++k) {
        char *end;
        all[k] = strtod(p, &end);
        if (end == p) {
            return -1;
        }
        if (k < n - 1) {
            if (*end != ',') {
                return -1;
            }
            p = end + 1;
        } else if (*end != '\0') {
            return -1;
        }
    }
    for (k = 0; k < N_COLUMNS; ++k) {
        v[k] = all[at[k]];
    }
    return 0;
}

/* Saves the filter's state, destroys the filter and restores the state into a new one. */
static int checkpoint(EmLogIns **ins) {
    size_t size = 0;
    size_t written = 0;
    uint8_t *buf;
    EmLogInsConfig cfg = emlog_ins_config_default();
    EmLogInsStatus st = emlog_ins_state_size(*ins, &size);
    if (st != EMLOG_INS_OK) {
        return fail("emlog_ins_state_size", st, *ins);
    }
    buf = (uint8_t *)malloc(size);
    if (buf == NULL) {
        fprintf(stderr, "paper: out of memory\n");
        return 1;
    }
    st = emlog_ins_save_state(*ins, buf, size, &written);
    if (st != EMLOG_INS_OK) {
        free(buf);
        return fail("emlog_ins_save_state", st, *ins);
    }
    emlog_ins_free(*ins);
    *ins = NULL;
    /* Any valid configuration will do: the saved state carries its own. */
    st = emlog_ins_new(&cfg, ins);
    if (st == EMLOG_INS_OK) {
        st = emlog_ins_load_state(*ins, buf, written);
    }
    free(buf);
    if (st != EMLOG_INS_OK) {
        return fail("restoring the state", st, *ins);
    }
    return 0;
}

static void print_solution(const EmLogInsSolution *s) {
    const EmLogInsNav *n = &s->nav;
    const EmLogInsEstimates *e = &s->est;
    const EmLogInsSigma *g = &s->sigma;
    const EmLogInsKf *k = &s->kf;
    printf("time %.17g\n", s->time);
    printf("nav.latitude %.17g\n", n->latitude);
    printf("nav.longitude %.17g\n", n->longitude);
    printf("nav.height %.17g\n", n->height);
    printf("nav.v_north %.17g\n", n->v_north);
    printf("nav.v_east %.17g\n", n->v_east);
    printf("nav.v_down %.17g\n", n->v_down);
    printf("nav.roll %.17g\n", n->roll);
    printf("nav.pitch %.17g\n", n->pitch);
    printf("nav.heading %.17g\n", n->heading);
    printf("nav.q0 %.17g\n", n->q[0]);
    printf("nav.q1 %.17g\n", n->q[1]);
    printf("nav.q2 %.17g\n", n->q[2]);
    printf("nav.q3 %.17g\n", n->q[3]);
    printf("est.accel_bias_x %.17g\n", e->accel_bias_x);
    printf("est.accel_bias_y %.17g\n", e->accel_bias_y);
    printf("est.gyro_bias_x %.17g\n", e->gyro_bias_x);
    printf("est.gyro_bias_y %.17g\n", e->gyro_bias_y);
    printf("est.gyro_bias_z %.17g\n", e->gyro_bias_z);
    printf("est.log_scale_factor %.17g\n", e->log_scale_factor);
    printf("est.log_bias %.17g\n", e->log_bias);
    printf("est.current_north %.17g\n", e->current_north);
    printf("est.current_east %.17g\n", e->current_east);
    printf("sigma.v_north %.17g\n", g->v_north);
    printf("sigma.v_east %.17g\n", g->v_east);
    printf("sigma.roll %.17g\n", g->roll);
    printf("sigma.pitch %.17g\n", g->pitch);
    printf("sigma.heading %.17g\n", g->heading);
    printf("sigma.accel_bias_x %.17g\n", g->accel_bias_x);
    printf("sigma.accel_bias_y %.17g\n", g->accel_bias_y);
    printf("sigma.gyro_bias_x %.17g\n", g->gyro_bias_x);
    printf("sigma.gyro_bias_y %.17g\n", g->gyro_bias_y);
    printf("sigma.gyro_bias_z %.17g\n", g->gyro_bias_z);
    printf("sigma.log_scale_factor %.17g\n", g->log_scale_factor);
    printf("sigma.log_bias %.17g\n", g->log_bias);
    printf("sigma.current_north %.17g\n", g->current_north);
    printf("sigma.current_east %.17g\n", g->current_east);
    printf("sigma.position_north %.17g\n", g->position_north);
    printf("sigma.position_east %.17g\n", g->position_east);
    printf("sigma.position_horizontal %.17g\n", g->position_horizontal);
    printf("kf.updates %" PRIu64 "\n", k->updates);
    printf("kf.rejected %" PRIu64 "\n", k->rejected);
    printf("kf.consecutive_rejections %" PRIu64 "\n", k->consecutive_rejections);
    printf("kf.repairs %" PRIu64 "\n", k->repairs);
    printf("kf.status %d\n", (int)k->status);
    printf("kf.innovation_north %.17g\n", k->innovation_north);
    printf("kf.innovation_east %.17g\n", k->innovation_east);
    printf("kf.nis %.17g\n", k->nis);
    printf("kf.fix_updates %" PRIu64 "\n", k->fix_updates);
    printf("kf.fix_rejected %" PRIu64 "\n", k->fix_rejected);
    printf("kf.bad_inputs %" PRIu64 "\n", k->bad_inputs);
    printf("kf.heading_hypotheses %" PRIu64 "\n", k->heading_hypotheses);
    printf("kf.aligned %d\n", k->aligned ? 1 : 0);
}

int main(int argc, char **argv) {
    static const double bad_gyro[3] = {0.0, 0.0, 1e9};
    static const double zero[3] = {0.0, 0.0, 0.0};
    char line[1024];
    double t_end = 600.0;
    double v[N_COLUMNS];
    int at[N_COLUMNS];
    int n_columns = 0;
    long row = 0;
    int checkpointed = 0;
    FILE *csv;
    EmLogIns *ins = NULL;
    EmLogInsConfig cfg;
    EmLogInsSolution sol;
    EmLogInsStatus st;

    if (argc < 3 || argc > 4) {
        fprintf(stderr, "usage: %s INPUTS.csv PARAMS.txt [T_END]\n", argv[0]);
        return 2;
    }
    if (argc == 4) {
        t_end = strtod(argv[3], NULL);
    }
    st = EMLOG_INS_CHECK_ABI();
    if (st != EMLOG_INS_OK) {
        fprintf(stderr, "paper: header API %d, library API %" PRIu32 " (%s): %s\n",
                EMLOG_INS_API_VERSION, emlog_ins_api_version(), emlog_ins_version_string(),
                emlog_ins_status_message(st));
        return 1;
    }

    cfg = emlog_ins_config_default();
    if (read_params(argv[2], &cfg) != 0) {
        return 1;
    }
    st = emlog_ins_new(&cfg, &ins);
    if (st != EMLOG_INS_OK) {
        char why[256];
        emlog_ins_config_validate(&cfg, why, sizeof why);
        fprintf(stderr, "paper: emlog_ins_new: %s (%s)\n", emlog_ins_status_message(st), why);
        return 1;
    }

    /* A sample beyond imu.max_gyro is refused and leaves the filter as it was. */
    st = emlog_ins_step(ins, 0.02, bad_gyro, zero, 0.0, false);
    if (st != EMLOG_INS_ERROR_OUT_OF_RANGE) {
        int rc = fail("an implausible sample was not refused", st, ins);
        emlog_ins_free(ins);
        return rc;
    }

    csv = fopen(argv[1], "r");
    if (csv == NULL) {
        perror(argv[1]);
        emlog_ins_free(ins);
        return 1;
    }
    if (fgets(line, sizeof line, csv) == NULL ||
        (strip_eol(line), (n_columns = parse_header(line, at)) < 0)) {
        fprintf(stderr,
                "%s: the header must name the columns time, dt, imu.gyro_x ... imu.accel_z, "
                "log.speed and log.valid (at most %d columns)\n",
                argv[1], MAX_COLUMNS);
        fclose(csv);
        emlog_ins_free(ins);
        return 1;
    }
    while (fgets(line, sizeof line, csv) != NULL) {
        row++;
        strip_eol(line);
        if (parse_row(line, n_columns, at, v) != 0) {
            fprintf(stderr, "%s: row %ld: expected %d numbers\n", argv[1], row, n_columns);
            fclose(csv);
            emlog_ins_free(ins);
            return 1;
        }
        if (v[0] >= t_end) {
            break;
        }
        if (!checkpointed && v[0] >= 0.5 * t_end) {
            checkpointed = 1;
            if (checkpoint(&ins) != 0) {
                fclose(csv);
                emlog_ins_free(ins);
                return 1;
            }
        }
        st = emlog_ins_step(ins, v[1], &v[2], &v[5], v[8], v[9] != 0.0);
        if (st != EMLOG_INS_OK) {
            fprintf(stderr, "%s: row %ld: ", argv[1], row);
            fclose(csv);
            fail("emlog_ins_step", st, ins);
            emlog_ins_free(ins);
            return 1;
        }
    }
    fclose(csv);

    sol.struct_size = (uint32_t)sizeof sol;
    st = emlog_ins_solution(ins, &sol);
    if (st != EMLOG_INS_OK) {
        fail("emlog_ins_solution", st, ins);
        emlog_ins_free(ins);
        return 1;
    }
    print_solution(&sol);
    emlog_ins_free(ins);
    return 0;
}
