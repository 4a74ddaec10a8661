/* Cost of one communication step (h = 0.05 s) of one vessel FMU, two ways:
 *
 *   (a) fmi2: the released binary build/stage/<Model>/binaries/linux64/<Model>.so, loaded with
 *       dlopen; per step fmi2SetReal of the varied inputs, fmi2DoStep, fmi2GetReal of every output.
 *   (b) plain: the same physics sources (the model's [model] physics list, rk4.c and the generated
 *       <Model>_variables.c) linked into this program and called without FMI: the inputs written
 *       into the inputs section, n = ceil(h / max_step) rk4_step calls of h / n through the
 *       model's derivatives function, each followed by its project function (if any), or for a
 *       model that moves by its exact flow one call of its advance function; then its outputs
 *       function and a copy of every output.
 *
 * The program knows no model: it reaches everything through fmu_model.h, the descriptor
 * fmu_model_definition that the linked <Model>_variables.c defines and the table model_hooks of the
 * model's physics file, so one source serves every FMU; it is compiled once per model. Both paths
 * start from the variable table's start values (the plain loop calls the model's initialize, then
 * its seed, as fmi2ExitInitializationMode does) and see the same varying inputs, so their final
 * outputs must agree bit for bit (checked and printed): the comparison is like for like.
 *
 * The inputs are offset + amplitude sin(2 pi t / period), t = k h, held over step k; each period
 * must divide 60 s, one period of the input sequence, which is tabulated before timing.
 *
 * Build (run_benchmarks.py does this, with the FMU's release flags), for example for Ship3DOF:
 *   cc -std=c99 -O2 -ffp-contract=off -I build/stage/Ship3DOF/sources benchmarks/bench_step.c \
 *      build/stage/Ship3DOF/sources/{Ship3DOF,planar_vessel,wind_load,linalg,rk4,Ship3DOF_variables}.c -ldl -lm
 * Run:
 *   bench_step SO_PATH [STEPS_PER_RUN [RUNS]] --input=NAME,OFFSET,AMPLITUDE,PERIOD ... [--start=NAME,VALUE ...]
 *              [--json]
 * --start sets a parameter's value before initialization, on both paths (for example the number of
 * components of WaveGenerator).
 */
#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2FunctionTypes.h"
#include "dopri5.h"
#include "fmu_model.h"
#include "rk4.h"

#define H 0.05               /* communication step, s */
#define INPUT_PERIOD 1200    /* the input sequence repeats every 60 s */
#define MAX_INPUTS 16
#define DEFAULT_STEPS 40000
#define DEFAULT_RUNS 11
#define WARMUP_STEPS 2000
#define MAX_RUNS 101

static void die(const char *format, ...)
{
    va_list args;
    va_start(args, format);
    fputs("bench_step: ", stderr);
    vfprintf(stderr, format, args);
    va_end(args);
    fputc('\n', stderr);
    exit(1);
}

static void *allocate(size_t count, size_t size)
{
    void *p = calloc(count ? count : 1, size ? size : 1);
    if (!p) die("out of memory");
    return p;
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static const fmu_variable *variable_named(const char *name)
{
    size_t i;
    for (i = 0; i < fmu_model_definition.n_variables; i++)
        if (strcmp(fmu_model_definition.variables[i].name, name) == 0) return &fmu_model_definition.variables[i];
    die("%s has no variable %s", fmu_model_definition.model_identifier, name);
    return NULL;
}

/* ---- the scenario: which inputs vary and how, and which outputs are read ---- */

typedef struct {
    size_t n_starts;
    const fmu_variable *start[MAX_INPUTS];
    double start_value[MAX_INPUTS];
    size_t n_inputs;
    const fmu_variable *input[MAX_INPUTS];
    double offset[MAX_INPUTS], amplitude[MAX_INPUTS], period[MAX_INPUTS];
    double *table; /* INPUT_PERIOD rows of n_inputs values: row k holds the inputs of step k (mod 1200) */
    size_t n_outputs;
    const fmu_variable **output; /* every Real output, in value-reference order */
} scenario;

/* "--input=NAME,OFFSET,AMPLITUDE,PERIOD" */
static void add_input(scenario *sc, const char *spec)
{
    char name[64];
    double offset, amplitude, period, cycles;
    int used = 0;
    const size_t j = sc->n_inputs;
    if (j == MAX_INPUTS) die("at most %d inputs", MAX_INPUTS);
    if (sscanf(spec, "%63[^,],%lf,%lf,%lf%n", name, &offset, &amplitude, &period, &used) != 4 || spec[used] != '\0')
        die("--input=%s: expected --input=NAME,OFFSET,AMPLITUDE,PERIOD", spec);
    cycles = INPUT_PERIOD * H / period;
    if (!(period > 0.0) || fabs(cycles - floor(cycles + 0.5)) > 1e-9)
        die("--input=%s: the period must divide %g s", spec, INPUT_PERIOD * H);
    sc->input[j] = variable_named(name);
    if (sc->input[j]->causality != FMU_INPUT || sc->input[j]->type != FMU_REAL) die("%s is not a Real input", name);
    sc->offset[j] = offset;
    sc->amplitude[j] = amplitude;
    sc->period[j] = period;
    sc->n_inputs++;
}

/* "--start=NAME,VALUE" */
static void add_start(scenario *sc, const char *spec)
{
    char name[64];
    double value;
    int used = 0;
    const size_t j = sc->n_starts;
    if (j == MAX_INPUTS) die("at most %d start values", MAX_INPUTS);
    if (sscanf(spec, "%63[^,],%lf%n", name, &value, &used) != 2 || spec[used] != '\0')
        die("--start=%s: expected --start=NAME,VALUE", spec);
    sc->start[j] = variable_named(name);
    if (sc->start[j]->causality != FMU_PARAMETER) die("%s is not a parameter", name);
    sc->start_value[j] = value;
    sc->n_starts++;
}

static void make_scenario(scenario *sc)
{
    const double two_pi = 6.283185307179586;
    const fmu_model *m = &fmu_model_definition;
    size_t i, j, k;
    if (sc->n_inputs == 0) die("no --input given");
    sc->table = allocate(INPUT_PERIOD * sc->n_inputs, sizeof(double));
    for (k = 0; k < INPUT_PERIOD; k++) {
        const double t = (double)k * H;
        for (j = 0; j < sc->n_inputs; j++)
            sc->table[k * sc->n_inputs + j] = sc->offset[j] + sc->amplitude[j] * sin(two_pi * t / sc->period[j]);
    }
    sc->output = allocate(m->n_variables, sizeof *sc->output);
    for (i = 0; i < m->n_variables; i++)
        if (m->variables[i].causality == FMU_OUTPUT && m->variables[i].type == FMU_REAL)
            sc->output[sc->n_outputs++] = &m->variables[i];
}

/* Substeps per communication step, computed as fmi2DoStep does. */
static size_t substeps(double h, double max_step)
{
    const double n = ceil(h / max_step * (1.0 - 1e-12));
    return n < 1.0 ? 1u : (size_t)n;
}

/* ---- (b) the plain C loop: the model's functions without the FMI layer ---- */

/* fmu_instance.c is not linked here: the model reports failures through this one instead. */
struct fmu_diagnostics {
    int failed;
};

void fmu_fail(fmu_diagnostics *diagnostics, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    fputs("bench_step: model failure: ", stderr);
    vfprintf(stderr, format, args);
    va_end(args);
    fputc('\n', stderr);
    if (diagnostics) diagnostics->failed = 1;
}

typedef struct {
    void *section[FMU_SECTION_COUNT]; /* each its own calloc block, so aligned for any member */
    void *derived;                    /* the model's private <Model>_derived, of derived_size bytes */
    double *states, *work;
    double *input[MAX_INPUTS];         /* where the varied inputs live in the inputs section */
    const double **output;             /* where each output lives (states or outputs section) */
    size_t n_inputs, n_outputs, n_states, n_substeps;
    double dt;
    fmu_diagnostics diagnostics;
} plain_model;

static double *plain_location(plain_model *pm, const fmu_variable *var)
{
    return (double *)(void *)((unsigned char *)pm->section[var->section] + var->offset);
}

static int plain_rhs(void *context, double t, const double *x, double *x_dot)
{
    plain_model *pm = (plain_model *)context;
    (void)t; /* the inputs are held over the step */
    return model_hooks.derivatives(pm->section[FMU_SECTION_PARAMETERS], pm->derived, pm->section[FMU_SECTION_INPUTS],
                                   x, x_dot, &pm->diagnostics);
}

static void plain_init(plain_model *pm, const scenario *sc)
{
    const fmu_model *m = &fmu_model_definition;
    const fmu_solver_settings *solver_settings;
    size_t i;
    int s;
    memset(pm, 0, sizeof *pm);
    for (s = 0; s < FMU_SECTION_COUNT; s++) pm->section[s] = allocate(1, m->section_size[s]);
    pm->derived = allocate(1, model_hooks.derived_size);
    solver_settings = pm->section[FMU_SECTION_SOLVER];
    pm->n_states = m->n_states;
    pm->states = pm->section[FMU_SECTION_STATES];
    pm->work = allocate(DOPRI5_WORK_VECTORS * m->n_states, sizeof(double)); /* RK4's vectors, or advance's cache */
    /* The start values, exactly as fmi2Instantiate applies them. */
    for (i = 0; i < m->n_variables; i++) {
        const fmu_variable *var = &m->variables[i];
        unsigned char *p = (unsigned char *)pm->section[var->section] + var->offset;
        if (var->type == FMU_REAL) {
            double value = var->start;
            memcpy(p, &value, sizeof value);
        } else {
            int value = (int)var->start;
            memcpy(p, &value, sizeof value);
        }
    }
    for (i = 0; i < sc->n_starts; i++) {
        unsigned char *p = (unsigned char *)pm->section[sc->start[i]->section] + sc->start[i]->offset;
        if (sc->start[i]->type == FMU_REAL) memcpy(p, &sc->start_value[i], sizeof(double));
        else {
            int value = (int)sc->start_value[i];
            memcpy(p, &value, sizeof value);
        }
    }
    /* fmi2ExitInitializationMode: initialize, then the internal states from the exact outputs. */
    if (model_hooks.initialize(pm->section[FMU_SECTION_PARAMETERS], pm->derived, &pm->diagnostics) != 0 ||
        pm->diagnostics.failed)
        die("the model's initialize refused the start values");
    if (model_hooks.seed)
        model_hooks.seed(pm->section[FMU_SECTION_PARAMETERS], pm->derived, pm->section[FMU_SECTION_OUTPUTS],
                         pm->states);
    model_hooks.outputs(pm->section[FMU_SECTION_PARAMETERS], pm->derived, pm->section[FMU_SECTION_INPUTS],
                        pm->states, pm->section[FMU_SECTION_OUTPUTS]);
    pm->n_inputs = sc->n_inputs;
    for (i = 0; i < sc->n_inputs; i++) pm->input[i] = plain_location(pm, sc->input[i]);
    pm->n_outputs = sc->n_outputs;
    pm->output = allocate(sc->n_outputs, sizeof *pm->output);
    for (i = 0; i < sc->n_outputs; i++) pm->output[i] = plain_location(pm, sc->output[i]);
    pm->n_substeps = model_hooks.advance ? 0u : substeps(H, solver_settings->max_step);
    pm->dt = H / (double)pm->n_substeps; /* as fmi2DoStep: h / n, not the literal max_step */
}

static void plain_step(plain_model *pm, const double *inputs, double *out)
{
    const fmu_model_hooks *m = &model_hooks;
    size_t k;
    for (k = 0; k < pm->n_inputs; k++) *pm->input[k] = inputs[k];
    if (m->advance && (m->advance(pm->section[FMU_SECTION_PARAMETERS], pm->derived, pm->section[FMU_SECTION_INPUTS],
                                  pm->states, H, pm->work, &pm->diagnostics) != 0 ||
                       pm->diagnostics.failed))
        die("plain loop: advance failed");
    for (k = 0; k < pm->n_substeps; k++) {
        if (rk4_step(plain_rhs, pm, pm->n_states, (double)k * pm->dt, pm->dt, pm->states, pm->work) != 0 ||
            pm->diagnostics.failed)
            die("plain loop: the derivatives failed");
        if (m->project)
            m->project(pm->section[FMU_SECTION_PARAMETERS], pm->derived, pm->section[FMU_SECTION_INPUTS], pm->states);
    }
    m->outputs(pm->section[FMU_SECTION_PARAMETERS], pm->derived, pm->section[FMU_SECTION_INPUTS], pm->states,
               pm->section[FMU_SECTION_OUTPUTS]);
    for (k = 0; k < pm->n_outputs; k++) out[k] = *pm->output[k];
}

/* ---- (a) the FMI path: the real FMU binary through dlopen ---- */

typedef struct {
    void *library;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization_mode;
    fmi2ExitInitializationModeTYPE *exit_initialization_mode;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
    fmi2Component component;
    fmi2CallbackFunctions callbacks;
    fmi2ValueReference input_vr[MAX_INPUTS];
    fmi2ValueReference *output_vr;
    size_t n_inputs, n_outputs;
} fmi_model;

static void *symbol(void *library, const char *name)
{
    void *p = dlsym(library, name);
    if (!p) die("%s: %s", name, dlerror());
    return p;
}

/* ISO C has no cast from an object pointer to a function pointer: copy the bytes instead. */
#define LOAD(fn, name)                              \
    do {                                            \
        void *p_ = symbol(fm->library, name);       \
        memcpy(&(fn), &p_, sizeof(fn));             \
    } while (0)

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    va_list args;
    (void)env;
    va_start(args, message);
    fprintf(stderr, "bench_step: [%s] %s (status %d): ", category, name, (int)status);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
}

static void check(fmi2Status status, const char *what)
{
    if (status != fmi2OK) die("%s returned status %d", what, (int)status);
}

static void fmi_init(fmi_model *fm, const char *so_path, const scenario *sc)
{
    size_t i;
    memset(fm, 0, sizeof *fm);
    fm->library = dlopen(so_path, RTLD_NOW | RTLD_LOCAL);
    if (!fm->library) die("dlopen: %s", dlerror());
    LOAD(fm->instantiate, "fmi2Instantiate");
    LOAD(fm->free_instance, "fmi2FreeInstance");
    LOAD(fm->setup_experiment, "fmi2SetupExperiment");
    LOAD(fm->enter_initialization_mode, "fmi2EnterInitializationMode");
    LOAD(fm->exit_initialization_mode, "fmi2ExitInitializationMode");
    LOAD(fm->set_real, "fmi2SetReal");
    LOAD(fm->set_integer, "fmi2SetInteger");
    LOAD(fm->get_real, "fmi2GetReal");
    LOAD(fm->do_step, "fmi2DoStep");
    fm->callbacks.logger = logger;
    fm->callbacks.allocateMemory = calloc;
    fm->callbacks.freeMemory = free;
    fm->component = fm->instantiate("bench", fmi2CoSimulation, fmu_model_definition.instantiation_token, "",
                                    &fm->callbacks, fmi2False, fmi2False);
    if (!fm->component) die("fmi2Instantiate failed (is %s built from the same sources?)", so_path);
    fm->n_inputs = sc->n_inputs;
    for (i = 0; i < sc->n_inputs; i++) fm->input_vr[i] = sc->input[i]->value_reference;
    fm->n_outputs = sc->n_outputs;
    fm->output_vr = allocate(sc->n_outputs, sizeof *fm->output_vr);
    for (i = 0; i < sc->n_outputs; i++) fm->output_vr[i] = sc->output[i]->value_reference;
    check(fm->setup_experiment(fm->component, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
    for (i = 0; i < sc->n_starts; i++) {
        const fmi2ValueReference vr = sc->start[i]->value_reference;
        const fmi2Integer value = (fmi2Integer)sc->start_value[i];
        if (sc->start[i]->type == FMU_REAL)
            check(fm->set_real(fm->component, &vr, 1, &sc->start_value[i]), "fmi2SetReal");
        else
            check(fm->set_integer(fm->component, &vr, 1, &value), "fmi2SetInteger");
    }
    check(fm->enter_initialization_mode(fm->component), "fmi2EnterInitializationMode");
    check(fm->exit_initialization_mode(fm->component), "fmi2ExitInitializationMode");
}

static void fmi_step(fmi_model *fm, long step_index, const double *inputs, double *out)
{
    const double t = (double)step_index * H;
    check(fm->set_real(fm->component, fm->input_vr, fm->n_inputs, inputs), "fmi2SetReal");
    check(fm->do_step(fm->component, t, H, fmi2True), "fmi2DoStep");
    check(fm->get_real(fm->component, fm->output_vr, fm->n_outputs, out), "fmi2GetReal");
}

/* ---- timing ---- */

static volatile double sink; /* keeps the results observable */

/* One timed run of either path: `steps` steps from *step_index on. Returns ns per step. */
static double time_run(fmi_model *fm, plain_model *pm, const scenario *sc, long *step_index, long steps,
                       double *out)
{
    double start, acc = 0.0;
    long k;
    start = now_ns();
    for (k = 0; k < steps; k++) {
        const long i = *step_index + k;
        const double *inputs = sc->table + (size_t)(i % INPUT_PERIOD) * sc->n_inputs;
        if (fm) fmi_step(fm, i, inputs, out);
        else plain_step(pm, inputs, out);
        acc += out[0];
    }
    start = (now_ns() - start) / (double)steps;
    *step_index += steps;
    sink = acc;
    return start;
}

static int compare_doubles(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct {
    double median, min, max;
} summary;

static summary summarize(double *samples, int n)
{
    summary s;
    qsort(samples, (size_t)n, sizeof *samples, compare_doubles);
    s.min = samples[0];
    s.max = samples[n - 1];
    s.median = n % 2 ? samples[n / 2] : 0.5 * (samples[n / 2 - 1] + samples[n / 2]);
    return s;
}

int main(int argc, char **argv)
{
    const char *so_path = NULL, *model = fmu_model_definition.model_identifier;
    long steps = DEFAULT_STEPS, fmi_index = 0, plain_index = 0;
    int runs = DEFAULT_RUNS, json = 0, positional = 0, i, r, identical;
    double fmi_samples[MAX_RUNS], plain_samples[MAX_RUNS], *fmi_out, *plain_out;
    size_t j;
    summary fmi, plain;
    static scenario sc;
    static fmi_model fm;
    static plain_model pm;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--json") == 0) json = 1;
        else if (strncmp(argv[i], "--input=", 8) == 0) add_input(&sc, argv[i] + 8);
        else if (strncmp(argv[i], "--start=", 8) == 0) add_start(&sc, argv[i] + 8);
        else if (positional == 0) so_path = argv[i], positional++;
        else if (positional == 1) steps = atol(argv[i]), positional++;
        else if (positional == 2) runs = atoi(argv[i]), positional++;
        else positional = -1;
    }
    if (!so_path || positional < 0 || steps < 1 || runs < 1 || runs > MAX_RUNS)
        die("usage: bench_step SO_PATH [STEPS_PER_RUN [RUNS <= %d]] --input=NAME,OFFSET,AMPLITUDE,PERIOD ... "
            "[--start=NAME,VALUE ...] [--json]", MAX_RUNS);

    make_scenario(&sc);
    fmi_init(&fm, so_path, &sc);
    plain_init(&pm, &sc);
    fmi_out = allocate(sc.n_outputs, sizeof(double));
    plain_out = allocate(sc.n_outputs, sizeof(double));

    /* Warm up caches, branch predictors and the CPU clock on both paths, then alternate runs so
     * that a drift of the machine's speed affects both alike. */
    time_run(&fm, NULL, &sc, &fmi_index, WARMUP_STEPS, fmi_out);
    time_run(NULL, &pm, &sc, &plain_index, WARMUP_STEPS, plain_out);
    for (r = 0; r < runs; r++) {
        fmi_samples[r] = time_run(&fm, NULL, &sc, &fmi_index, steps, fmi_out);
        plain_samples[r] = time_run(NULL, &pm, &sc, &plain_index, steps, plain_out);
    }
    fmi = summarize(fmi_samples, runs);
    plain = summarize(plain_samples, runs);
    /* Same number of steps with the same inputs from the same start: the same bits, or the
     * comparison is not fair. */
    identical = fmi_index == plain_index && memcmp(fmi_out, plain_out, sc.n_outputs * sizeof(double)) == 0;

    if (json) {
        printf("{\"model\": \"%s\", \"h\": %g, \"substeps\": %lu, \"steps_per_run\": %ld, \"runs\": %d, "
               "\"total_steps\": %ld, \"n_states\": %lu, \"inputs\": [",
               model, H, (unsigned long)pm.n_substeps, steps, runs, fmi_index, (unsigned long)pm.n_states);
        for (j = 0; j < sc.n_inputs; j++) printf("%s\"%s\"", j ? ", " : "", sc.input[j]->name);
        printf("], \"fmi_ns\": {\"median\": %.1f, \"min\": %.1f, \"max\": %.1f}, "
               "\"plain_ns\": {\"median\": %.1f, \"min\": %.1f, \"max\": %.1f}, \"identical\": %s, "
               "\"final_state\": {",
               fmi.median, fmi.min, fmi.max, plain.median, plain.min, plain.max, identical ? "true" : "false");
        for (j = 0; j < sc.n_outputs; j++)
            printf("%s\"%s\": [%.17g, %.17g]", j ? ", " : "", sc.output[j]->name, fmi_out[j], plain_out[j]);
        printf("}}\n");
    } else {
        printf("%s, one communication step h = %g s = %lu RK4 substeps of %g s, %lu states; %lu inputs set and "
               "%lu outputs read per step\n", model, H, (unsigned long)pm.n_substeps, pm.dt,
               (unsigned long)pm.n_states, (unsigned long)sc.n_inputs, (unsigned long)sc.n_outputs);
        printf("%d runs of %ld steps per path (after %d warm-up steps), ns per step:\n", runs, steps, WARMUP_STEPS);
        printf("  (a) fmi2 API, dlopen'ed %s: median %.1f  (min %.1f, max %.1f)\n", so_path, fmi.median, fmi.min,
               fmi.max);
        printf("  (b) plain C loop, no FMI:           median %.1f  (min %.1f, max %.1f)\n", plain.median, plain.min,
               plain.max);
        printf("  ratio (a)/(b): %.3f\n", fmi.median / plain.median);
        printf("final outputs after %ld steps bitwise identical: %s\n", fmi_index, identical ? "yes" : "NO");
        if (!identical)
            for (j = 0; j < sc.n_outputs; j++)
                printf("  %-9s fmi %.17g  plain %.17g\n", sc.output[j]->name, fmi_out[j], plain_out[j]);
    }
    fm.free_instance(fm.component);
    dlclose(fm.library);
    for (i = 0; i < FMU_SECTION_COUNT; i++) free(pm.section[i]);
    free(pm.derived);
    free(pm.work);
    free(pm.output);
    free(fm.output_vr);
    free(sc.table);
    free(sc.output);
    free(fmi_out);
    free(plain_out);
    return 0;
}
