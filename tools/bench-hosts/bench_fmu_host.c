/*
 * bench_fmu_host.c: a minimal FMI 2.0 Co-Simulation master that times EmLogIns.fmu over a
 * whole simulated scenario through the FMI C interface, for tools/bench.
 *
 *     bench_fmu_host FMU_DIR INPUTS.csv PARAMS.txt [REPEATS [full|ten|none]]
 *
 * FMU_DIR is the unzipped FMU (modelDescription.xml, binaries/linux64/EmLogIns.so). The host
 * dlopens the .so, resolves the FMI functions, and reads from modelDescription.xml the GUID
 * and every variable's value reference, causality and type: the 7 Real inputs (imu.gyro_x ..
 * log.speed, in the order of inputs.csv), the Boolean log.valid, the parameters by name (Real,
 * Integer or Boolean), and
 * all Real and Integer outputs. PARAMS.txt has "name value" lines (dotted parameter names, SI
 * units) set in Instantiated mode. INPUTS.csv is read into memory before anything is timed.
 *
 * Each repeat instantiates, sets up (start 0, no stop time), sets the parameters, enters and
 * exits Initialization Mode, then for every row: fmi2SetReal (7 inputs), fmi2SetBoolean
 * (log.valid), fmi2DoStep(t, h = the row's dt), fmi2GetReal (all Real outputs) and
 * fmi2GetInteger (all Integer outputs); only that loop is timed (CLOCK_MONOTONIC). That is
 * the series "full". Two more series of repeats follow: "ten", the same loop reading only
 * the first ten navigation outputs (value references 2000-2009, nav.latitude .. nav.q0, all
 * Real) in one fmi2GetReal call and no fmi2GetInteger — a host that reads a few outputs per
 * step, which the FMU serves by computing only their output group — and "none" ("step
 * only"), without any Get call, to show what reading the outputs costs. A 5th argument runs
 * that one series alone (e.g. for a profile). REPEATS defaults to 5; the best of each series
 * is its figure of merit.
 *
 * Prints one JSON object with every series run ("full", "ten_outputs", "step_only") and the
 * final outputs' position (all repeats of all series must agree).
 *
 * Build: cc -O2 -std=c99 tools/bench-hosts/bench_fmu_host.c -ldl -o bench_fmu_host
 */
#include "bench_common.h"

#include <dlfcn.h>
#include <stdarg.h>

/* ---- FMI 2.0 types (fmi2TypesPlatform.h, fmi2FunctionTypes.h) -------------------------- */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String,
                   ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*fInstantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                      const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef fmi2Status (*fSetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real,
                                       fmi2Boolean, fmi2Real);
typedef fmi2Status (*fComponent)(fmi2Component);
typedef void (*fFreeInstance)(fmi2Component);
typedef fmi2Status (*fSetReal)(fmi2Component, const fmi2ValueReference *, size_t,
                               const fmi2Real *);
typedef fmi2Status (*fSetInteger)(fmi2Component, const fmi2ValueReference *, size_t,
                                  const fmi2Integer *);
typedef fmi2Status (*fSetBoolean)(fmi2Component, const fmi2ValueReference *, size_t,
                                  const fmi2Boolean *);
typedef fmi2Status (*fGetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*fGetInteger)(fmi2Component, const fmi2ValueReference *, size_t,
                                  fmi2Integer *);
typedef fmi2Status (*fDoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);

typedef struct {
    fInstantiate instantiate;
    fSetupExperiment setup_experiment;
    fComponent enter_init;
    fComponent exit_init;
    fComponent terminate;
    fFreeInstance free_instance;
    fSetReal set_real;
    fSetInteger set_integer;
    fSetBoolean set_boolean;
    fGetReal get_real;
    fGetInteger get_integer;
    fDoStep do_step;
} Fmi;

/* ---- modelDescription.xml ------------------------------------------------------------ */
#define MAX_VARS 256
typedef struct {
    char name[128];
    unsigned vr;
    char causality[32];
    char type[16]; /* Real, Integer, Boolean */
} Var;

typedef struct {
    char guid[128];
    Var vars[MAX_VARS];
    int n;
} Model;

/* Copies the value of attribute `attr` (e.g. "name") found in [begin, end) into out. */
static int xml_attr(const char *begin, const char *end, const char *attr, char *out,
                    size_t len) {
    char key[64];
    const char *p;
    const char *q;
    snprintf(key, sizeof key, " %s=\"", attr);
    p = strstr(begin, key);
    if (p == NULL || p >= end) {
        return -1;
    }
    p += strlen(key);
    q = strchr(p, '"');
    if (q == NULL || q >= end || (size_t)(q - p) >= len) {
        return -1;
    }
    memcpy(out, p, (size_t)(q - p));
    out[q - p] = '\0';
    return 0;
}

static int read_model(const char *dir, Model *m) {
    char path[4096];
    char *xml;
    long size;
    const char *p;
    const char *fmi;
    FILE *f;
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    f = fopen(path, "rb");
    if (f == NULL) {
        perror(path);
        return -1;
    }
    fseek(f, 0, SEEK_END);
    size = ftell(f);
    fseek(f, 0, SEEK_SET);
    xml = (char *)malloc((size_t)size + 1);
    if (xml == NULL || fread(xml, 1, (size_t)size, f) != (size_t)size) {
        fclose(f);
        return -1;
    }
    fclose(f);
    xml[size] = '\0';
    fmi = strstr(xml, "<fmiModelDescription");
    if (fmi == NULL || xml_attr(fmi, strchr(fmi, '>'), "guid", m->guid, sizeof m->guid) != 0) {
        fprintf(stderr, "bench_fmu_host: no guid in %s\n", path);
        return -1;
    }
    m->n = 0;
    for (p = strstr(xml, "<ScalarVariable"); p != NULL; p = strstr(p + 1, "<ScalarVariable")) {
        const char *head_end = strchr(p, '>');
        const char *end = strstr(p, "</ScalarVariable>");
        char vr[32];
        Var *v;
        if (end == NULL || head_end == NULL || m->n == MAX_VARS) {
            break;
        }
        v = &m->vars[m->n];
        if (xml_attr(p, head_end, "name", v->name, sizeof v->name) != 0 ||
            xml_attr(p, head_end, "valueReference", vr, sizeof vr) != 0 ||
            xml_attr(p, head_end, "causality", v->causality, sizeof v->causality) != 0) {
            fprintf(stderr, "bench_fmu_host: malformed ScalarVariable in %s\n", path);
            return -1;
        }
        v->vr = (unsigned)strtoul(vr, NULL, 10);
        if (strstr(head_end, "<Real") != NULL && strstr(head_end, "<Real") < end) {
            strcpy(v->type, "Real");
        } else if (strstr(head_end, "<Integer") != NULL && strstr(head_end, "<Integer") < end) {
            strcpy(v->type, "Integer");
        } else if (strstr(head_end, "<Boolean") != NULL && strstr(head_end, "<Boolean") < end) {
            strcpy(v->type, "Boolean");
        } else {
            strcpy(v->type, "other");
        }
        m->n++;
    }
    free(xml);
    return 0;
}

static const Var *find_var(const Model *m, const char *name) {
    int k;
    for (k = 0; k < m->n; ++k) {
        if (strcmp(m->vars[k].name, name) == 0) {
            return &m->vars[k];
        }
    }
    return NULL;
}

/* ---- host callbacks ------------------------------------------------------------------- */
static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list ap;
    (void)env;
    fprintf(stderr, "[%s %d %s] ", instance ? instance : "?", (int)status,
            category ? category : "?");
    va_start(ap, message);
    vfprintf(stderr, message, ap);
    va_end(ap);
    fprintf(stderr, "\n");
}

typedef struct {
    const Model *model;
    fmi2ValueReference vr[MAX_VARS];
    fmi2Real value[MAX_VARS];
    int n;
    fmi2ValueReference int_vr[MAX_VARS];
    fmi2Integer int_value[MAX_VARS];
    int n_int;
    fmi2ValueReference bool_vr[MAX_VARS];
    fmi2Boolean bool_value[MAX_VARS];
    int n_bool;
} Params;

/* Collects one parameter of params.txt: a Real parameter is set with fmi2SetReal, an Integer
 * one (whose value must then be integral) with fmi2SetInteger, a Boolean one (value 0 or 1)
 * with fmi2SetBoolean. */
static int collect_param(void *ctx, const char *name, double value) {
    Params *p = (Params *)ctx;
    const Var *v = find_var(p->model, name);
    if (v == NULL || strcmp(v->causality, "parameter") != 0 || p->n == MAX_VARS ||
        p->n_int == MAX_VARS || p->n_bool == MAX_VARS) {
        fprintf(stderr, "bench_fmu_host: %s is not a parameter of the FMU\n", name);
        return -1;
    }
    if (strcmp(v->type, "Real") == 0) {
        p->vr[p->n] = v->vr;
        p->value[p->n] = value;
        p->n++;
        return 0;
    }
    if (strcmp(v->type, "Integer") == 0 && value == (double)(fmi2Integer)value) {
        p->int_vr[p->n_int] = v->vr;
        p->int_value[p->n_int] = (fmi2Integer)value;
        p->n_int++;
        return 0;
    }
    if (strcmp(v->type, "Boolean") == 0 && (value == 0.0 || value == 1.0)) {
        p->bool_vr[p->n_bool] = v->vr;
        p->bool_value[p->n_bool] = value != 0.0;
        p->n_bool++;
        return 0;
    }
    fprintf(stderr, "bench_fmu_host: %s = %g is neither a Real parameter nor an integral value "
            "of an Integer one nor 0 or 1 of a Boolean one\n", name, value);
    return -1;
}

#define LOAD(field, symbol)                                                         \
    do {                                                                            \
        *(void **)(&fmi.field) = dlsym(so, symbol);                                 \
        if (fmi.field == NULL) {                                                    \
            fprintf(stderr, "bench_fmu_host: %s not found: %s\n", symbol, dlerror()); \
            return 1;                                                               \
        }                                                                           \
    } while (0)

#define CHECK(call, what)                                                          \
    do {                                                                           \
        fmi2Status st_ = (call);                                                   \
        if (st_ != fmi2OK) {                                                       \
            fprintf(stderr, "bench_fmu_host: %s returned %d\n", what, (int)st_);   \
            return 1;                                                              \
        }                                                                          \
    } while (0)

static const char *INPUT_NAMES[7] = {"imu.gyro_x",  "imu.gyro_y",  "imu.gyro_z", "imu.accel_x",
                                     "imu.accel_y", "imu.accel_z", "log.speed"};

int main(int argc, char **argv) {
    static Model model;
    static Params params;
    Fmi fmi;
    fmi2CallbackFunctions callbacks;
    char path[4096];
    char resources[4200];
    void *so;
    BenchSample *rows = NULL;
    size_t n = 0;
    size_t k;
    int repeats = 5;
    int mode;
    int r;
    fmi2ValueReference in_vr[7];
    fmi2ValueReference valid_vr;
    fmi2ValueReference real_out[MAX_VARS];
    fmi2ValueReference int_out[MAX_VARS];
    fmi2ValueReference ten_out[10];
    fmi2Real real_val[MAX_VARS];
    fmi2Integer int_val[MAX_VARS];
    /* The series: 0 full (all outputs), 1 ten (vr 2000-2009), 2 none (step only). */
    static const char *SERIES[3] = {"full", "ten", "none"};
    int first_mode = 0;
    int last_mode = 2;
    int n_real_out = 0;
    int n_int_out = 0;
    double times[3][64];
    double final_lat = 0.0;
    double final_lon = 0.0;
    double sim_seconds = 0.0;
    int lat_index = -1;
    int lon_index = -1;

    if (argc == 6) {
        for (mode = 0; mode < 3; ++mode) {
            if (strcmp(argv[5], SERIES[mode]) == 0) {
                first_mode = last_mode = mode;
            }
        }
    }
    if (argc < 4 || argc > 6 || (argc == 6 && first_mode != last_mode)) {
        fprintf(stderr,
                "usage: bench_fmu_host FMU_DIR INPUTS.csv PARAMS.txt [REPEATS [full|ten|none]]\n");
        return 2;
    }
    if (argc >= 5) {
        repeats = atoi(argv[4]);
        if (repeats < 1 || repeats > 64) {
            fprintf(stderr, "bench_fmu_host: REPEATS must be in 1..64\n");
            return 2;
        }
    }
    if (read_model(argv[1], &model) != 0) {
        return 1;
    }
    for (k = 0; k < 7; ++k) {
        const Var *v = find_var(&model, INPUT_NAMES[k]);
        if (v == NULL || strcmp(v->causality, "input") != 0 || strcmp(v->type, "Real") != 0) {
            fprintf(stderr, "bench_fmu_host: no Real input %s\n", INPUT_NAMES[k]);
            return 1;
        }
        in_vr[k] = v->vr;
    }
    {
        const Var *v = find_var(&model, "log.valid");
        if (v == NULL || strcmp(v->type, "Boolean") != 0) {
            fprintf(stderr, "bench_fmu_host: no Boolean input log.valid\n");
            return 1;
        }
        valid_vr = v->vr;
    }
    for (r = 0; r < model.n; ++r) {
        const Var *v = &model.vars[r];
        if (strcmp(v->causality, "output") != 0) {
            continue;
        }
        if (strcmp(v->type, "Real") == 0) {
            if (strcmp(v->name, "nav.latitude") == 0) {
                lat_index = n_real_out;
            } else if (strcmp(v->name, "nav.longitude") == 0) {
                lon_index = n_real_out;
            }
            real_out[n_real_out++] = v->vr;
        } else if (strcmp(v->type, "Integer") == 0) {
            int_out[n_int_out++] = v->vr;
        }
    }
    if (lat_index < 0 || lon_index < 0) {
        fprintf(stderr, "bench_fmu_host: no nav.latitude/nav.longitude outputs\n");
        return 1;
    }
    for (k = 0; k < 10; ++k) {
        int found = 0;
        for (r = 0; r < model.n; ++r) {
            const Var *v = &model.vars[r];
            if (v->vr == 2000 + k && strcmp(v->causality, "output") == 0 &&
                strcmp(v->type, "Real") == 0) {
                found = 1;
            }
        }
        if (!found) {
            fprintf(stderr, "bench_fmu_host: value reference %zu is not a Real output\n",
                    2000 + k);
            return 1;
        }
        ten_out[k] = (fmi2ValueReference)(2000 + k);
    }
    params.model = &model;
    if (bench_read_params(argv[3], collect_param, &params) != 0 ||
        bench_read_inputs(argv[2], &rows, &n) != 0) {
        return 1;
    }
    for (k = 0; k < n; ++k) {
        sim_seconds += rows[k].dt;
    }

    snprintf(path, sizeof path, "%s/binaries/linux64/EmLogIns.so", argv[1]);
    so = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (so == NULL) {
        fprintf(stderr, "bench_fmu_host: dlopen %s: %s\n", path, dlerror());
        return 1;
    }
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(setup_experiment, "fmi2SetupExperiment");
    LOAD(enter_init, "fmi2EnterInitializationMode");
    LOAD(exit_init, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(set_real, "fmi2SetReal");
    LOAD(set_integer, "fmi2SetInteger");
    LOAD(set_boolean, "fmi2SetBoolean");
    LOAD(get_real, "fmi2GetReal");
    LOAD(get_integer, "fmi2GetInteger");
    LOAD(do_step, "fmi2DoStep");
    callbacks.logger = logger;
    callbacks.allocateMemory = calloc;
    callbacks.freeMemory = free;
    callbacks.stepFinished = NULL;
    callbacks.componentEnvironment = NULL;
    snprintf(resources, sizeof resources, "file://%s/resources", argv[1]);

    for (mode = first_mode; mode <= last_mode; ++mode) {
        for (r = 0; r < repeats; ++r) {
            double t = 0.0;
            double t0;
            double t1;
            fmi2Component c = fmi.instantiate("bench", fmi2CoSimulation, model.guid, resources,
                                              &callbacks, 0, 0);
            if (c == NULL) {
                fprintf(stderr, "bench_fmu_host: fmi2Instantiate failed\n");
                return 1;
            }
            CHECK(fmi.setup_experiment(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
            CHECK(fmi.set_real(c, params.vr, (size_t)params.n, params.value),
                  "fmi2SetReal(parameters)");
            CHECK(fmi.set_integer(c, params.int_vr, (size_t)params.n_int, params.int_value),
                  "fmi2SetInteger(parameters)");
            CHECK(fmi.set_boolean(c, params.bool_vr, (size_t)params.n_bool, params.bool_value),
                  "fmi2SetBoolean(parameters)");
            CHECK(fmi.enter_init(c), "fmi2EnterInitializationMode");
            CHECK(fmi.exit_init(c), "fmi2ExitInitializationMode");
            t0 = bench_now();
            for (k = 0; k < n; ++k) {
                const BenchSample *s = &rows[k];
                fmi2Real in[7];
                fmi2Boolean valid = s->log_valid != 0;
                in[0] = s->gyro[0];
                in[1] = s->gyro[1];
                in[2] = s->gyro[2];
                in[3] = s->accel[0];
                in[4] = s->accel[1];
                in[5] = s->accel[2];
                in[6] = s->log_speed;
                if (fmi.set_real(c, in_vr, 7, in) != fmi2OK ||
                    fmi.set_boolean(c, &valid_vr, 1, &valid) != fmi2OK ||
                    fmi.do_step(c, t, s->dt, 1) != fmi2OK) {
                    fprintf(stderr, "bench_fmu_host: step at row %zu failed\n", k);
                    return 1;
                }
                t += s->dt;
                if (mode == 0 &&
                    (fmi.get_real(c, real_out, (size_t)n_real_out, real_val) != fmi2OK ||
                     fmi.get_integer(c, int_out, (size_t)n_int_out, int_val) != fmi2OK)) {
                    fprintf(stderr, "bench_fmu_host: get at row %zu failed\n", k);
                    return 1;
                }
                if (mode == 1 && fmi.get_real(c, ten_out, 10, real_val) != fmi2OK) {
                    fprintf(stderr, "bench_fmu_host: get (ten) at row %zu failed\n", k);
                    return 1;
                }
            }
            t1 = bench_now();
            times[mode][r] = t1 - t0;
            CHECK(fmi.get_real(c, real_out, (size_t)n_real_out, real_val), "fmi2GetReal");
            if (mode == first_mode && r == 0) {
                final_lat = real_val[lat_index];
                final_lon = real_val[lon_index];
            } else if (real_val[lat_index] != final_lat || real_val[lon_index] != final_lon) {
                fprintf(stderr, "bench_fmu_host: mode %d repeat %d gave a different solution\n",
                        mode, r);
                return 1;
            }
            CHECK(fmi.terminate(c), "fmi2Terminate");
            fmi.free_instance(c);
        }
    }
    printf("{\"program\": \"bench_fmu_host\", \"inputs\": \"%s\", \"samples\": %zu, "
           "\"simulated_s\": %.9g, \"repeats\": %d, \"real_outputs\": %d, "
           "\"integer_outputs\": %d, \"parameters_set\": %d, \"ten_outputs_vr\": [%u, %u]",
           argv[2], n, sim_seconds, repeats, n_real_out, n_int_out, params.n + params.n_int + params.n_bool,
           ten_out[0], ten_out[9]);
    {
        static const char *KEYS[3] = {"full", "ten_outputs", "step_only"};
        for (mode = first_mode; mode <= last_mode; ++mode) {
            printf(", \"%s\": {", KEYS[mode]);
            bench_print_times(stdout, times[mode], repeats);
            printf("}");
        }
    }
    printf(", \"final\": {\"latitude\": %.17g, \"longitude\": %.17g}}\n", final_lat, final_lon);
    dlclose(so);
    free(rows);
    return 0;
}
