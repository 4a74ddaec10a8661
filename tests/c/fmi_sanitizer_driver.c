/* Drives one vesselfmu FMU binary, FMI 2.0 or FMI 3.0, through its API (Co-Simulation, and Model Exchange
 * where the model has it), for running under AddressSanitizer, LeakSanitizer and UBSan
 * (tests/fmi/test_sanitizers.py builds it and runs it on both binaries of every model).
 *
 *     fmi_sanitizer_driver <path-to-.so> <guid> <vr_fixed_parameter> <vr_input> <vr_state_output> nx=<n>
 *                          [array=<vr>:<count>]
 *
 * <vr_input> is a Real input, which the driver varies by schedule; an FMU without inputs (a
 * disturbance generator) is given seed=<vr> instead, its Integer seed parameter, and a schedule
 * then selects the seed. <n> is the number of continuous states of Model Exchange, 0 for a model
 * that is for co-simulation only. array=<vr>:<count> (FMI 3.0) names a Float64 array parameter, its
 * start values not all equal, which the driver sets and reads whole.
 *
 * It tells the standard by the binary's symbols and makes every call through fmi_standard.h, so that each
 * scenario is written once; the FMI 2.0 names stand for the FMI 3.0 function that does the same. A scenario
 * of one standard only (input derivatives, fmi2GetBooleanStatus: FMI 2.0; arrays: FMI 3.0) is skipped for
 * the other, with a line "sanitizer driver: skipped [<scenario>]: <why>". FMI 3.0 instances are made with
 * loggingOn = fmi3True, since FMI 3.0 logs errors only then; the scenario "loggingOn off" makes one with
 * fmi3False and checks that it never calls logMessage (FMI 2.0: that it still logs its errors).
 *
 * The binary is loaded with dlopen() and every function is reached through dlsym(), as an FMI
 * importer does. Every call's status is checked; any unexpected result prints a message and
 * exits non-zero. Calls expected to fail must return Error AND log an error line naming the
 * FMI function; calls expected to succeed must log no error. On success the last line is
 * "sanitizer driver: N checks passed". */
#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi_standard.h"

/* ---- the standard of the binary, and the host its instances log to ---- */

static const fmi_standard *S;
static fmi_host host;
static int logging_on; /* what every instance but the quiet one is made with */

/* ---- command line ---- */

static const char *guid;
static unsigned vr_param, vr_input, vr_output, vr_array;
static int has_input;      /* 0: vr_input is the seed parameter of an FMU without inputs */
static size_t nx;          /* continuous states of Model Exchange; 0: Co-Simulation only */
static size_t array_count; /* elements of the array parameter; 0: none given */
static double input_base;  /* the input's start value, read from the FMU */
static double param_value; /* the fixed parameter's start value, read from the FMU */

/* ---- bookkeeping and failure ---- */

static unsigned long checks_passed;
static int log_calls, error_messages;
static char last_error[2048];
static const char *section_name = "setup";

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3), noreturn))
#endif
static void fail(int line, const char *format, ...)
{
    va_list args;
    fprintf(stderr, "FAIL [%s] (driver line %d): ", section_name, line);
    va_start(args, format);
    vfprintf(stderr, format, args);
    va_end(args);
    fputc('\n', stderr);
    if (error_messages > 0) fprintf(stderr, "  last FMU error log line: %s\n", last_error);
    fprintf(stderr, "sanitizer driver: FAILED after %lu checks passed\n", checks_passed);
    exit(1);
}

/* Counts every log call and the error messages, prints the errors to stderr; other messages are not printed. */
static void logger(void *environment, fmi_status status, const char *message)
{
    (void)environment;
    log_calls++;
    if (status == FMI_ERROR || status == FMI_FATAL) {
        error_messages++;
        snprintf(last_error, sizeof last_error, "%s", message);
        fprintf(stderr, "[FMU %s] %s\n", fmi_status_name(S, status), message);
    }
}

static void check(int condition, int line, const char *what)
{
    if (!condition) fail(line, "%s", what);
    checks_passed++;
}
#define CHECK(condition, what) check((condition) != 0, __LINE__, (what))

static void skipped(const char *scenario, const char *why)
{
    printf("sanitizer driver: skipped [%s]: %s\n", scenario, why);
}

static void expect_ok(fmi_status got, int mark, const char *what, int line)
{
    if (got != FMI_OK) fail(line, "%s returned %s, expected OK", what, fmi_status_name(S, got));
    if (error_messages != mark) fail(line, "%s returned OK but logged an error", what);
    checks_passed++;
}

/* Error, and a new error log line that names the function. */
static void expect_error(fmi_status got, int mark, const char *function, const char *what, int line)
{
    if (got != FMI_ERROR) fail(line, "%s returned %s, expected Error", what, fmi_status_name(S, got));
    if (error_messages == mark) fail(line, "%s returned Error without logging an error", what);
    if (!strstr(last_error, function))
        fail(line, "%s: the error log line does not name %s: \"%s\"", what, function, last_error);
    checks_passed++;
}

#define EXPECT_OK(call)                                    \
    do {                                                   \
        int mark_ = error_messages;                        \
        fmi_status status_ = (call);                       \
        expect_ok(status_, mark_, #call, __LINE__);        \
    } while (0)

/* `function`: the fmi_call whose name the error line must give */
#define EXPECT_ERROR(call, function)                                      \
    do {                                                                  \
        int mark_ = error_messages;                                       \
        fmi_status status_ = (call);                                      \
        expect_error(status_, mark_, S->name[function], #call, __LINE__); \
    } while (0)

/* Bitwise equality of two arrays of doubles; on a difference, tells where. */
static void expect_same(const double *a, const double *b, size_t n, const char *what, int line)
{
    size_t i;
    if (memcmp(a, b, n * sizeof(double)) != 0) {
        for (i = 0; i < n && memcmp(&a[i], &b[i], sizeof(double)) == 0; i++) continue;
        fail(line, "%s: not bitwise identical, first difference at index %lu: %a vs %a", what, (unsigned long)i,
             a[i], b[i]);
    }
    checks_passed++;
}
#define EXPECT_SAME(a, b, n, what) expect_same((a), (b), (n), (what), __LINE__)

/* ---- the experiment: 200 steps of 0.05 s to stopTime = 10 s ---- */

#define N_STEPS 200
#define H 0.05
#define STOP_TIME 10.0
#define SAVE_AT 100 /* the FMU state is saved after this many steps */
#define N_CONT 10   /* steps taken again after restoring it */

static double communication_point(int k) { return (double)k * H; }

static double magnitude(double x) { return x < 0.0 ? -x : x; }

/* The input at step k: a triangle wave (period 40 steps) around the input's start value, with
 * phase and amplitude depending on the schedule. Plain arithmetic, so that the driver needs no
 * libm beyond what the sanitizer runtime brings. */
static double input_at(int schedule, int k)
{
    double amplitude = input_base != 0.0 ? 0.5 * magnitude(input_base) : 1.0;
    int phase = (k + 13 * schedule) % 40;
    double wave = magnitude((double)phase - 20.0) / 10.0 - 1.0; /* in [-1, 1] */
    return input_base + amplitude * (1.0 + 0.5 * schedule) * wave;
}

static void *instantiate_as(const char *name, int model_exchange)
{
    void *c = S->instantiate(&host, name, model_exchange, guid, logging_on);
    if (!c)
        fail(__LINE__, "%s(\"%s\") returned NULL", S->name[model_exchange ? FMI_INSTANTIATE_MODEL_EXCHANGE
                                                                           : FMI_INSTANTIATE_CO_SIMULATION], name);
    checks_passed++;
    return c;
}

static void *instantiate(const char *name) { return instantiate_as(name, 0); }

/* The experiment (start 0, stop 10), in fmi2SetupExperiment or in fmi3EnterInitializationMode. */
static void enter_initialization(void *c)
{
    if (S->setup_experiment) EXPECT_OK(S->setup_experiment(c, 0.0, 1, STOP_TIME));
    EXPECT_OK(S->enter_initialization(c, 0.0, 1, STOP_TIME));
}

/* Into stepComplete; an FMU without inputs gets the seed of the schedule. */
static void bring_up_with(void *c, int schedule)
{
    if (!has_input) {
        const int seed = 1 + schedule;
        EXPECT_OK(S->set_integer(c, &vr_input, 1, &seed, 1));
    }
    enter_initialization(c);
    EXPECT_OK(S->exit_initialization(c));
}

static void bring_up(void *c) { bring_up_with(c, 0); }

static double last_step_time; /* FMI 3.0: the lastSuccessfulTime of the last step; FMI 2.0: NaN */

/* One communication step k: set the input, step, read the state output (finite). */
static double step(void *c, int schedule, int k)
{
    double u = input_at(schedule, k), y = NAN;
    if (has_input) EXPECT_OK(S->set_real(c, &vr_input, 1, &u, 1));
    EXPECT_OK(S->do_step(c, communication_point(k), H, &last_step_time));
    EXPECT_OK(S->get_real(c, &vr_output, 1, &y, 1));
    CHECK(isfinite(y), "the state output is finite after a step");
    return y;
}

/* The state `state` of instance `from`, serialized and deserialized by instance `into`: a new state of it. */
static void *through_bytes(void *from, void *state, void *into)
{
    void *made = NULL;
    size_t size = 0;
    unsigned char *bytes;
    EXPECT_OK(S->serialized_size(from, state, &size));
    bytes = (unsigned char *)malloc(size);
    CHECK(bytes != NULL, "malloc for the serialized state");
    EXPECT_OK(S->serialize(from, state, bytes, size));
    EXPECT_OK(S->deserialize(into, bytes, size, &made));
    CHECK(made != NULL && made != state, "fmi2DeSerializeFMUstate made a new state");
    free(bytes);
    return made;
}

typedef struct {
    double y[N_STEPS];                 /* the state output after each of the 200 steps */
    double y_restored[N_CONT];         /* the continuation after setFMUstate(saved) */
    double y_deserialized[N_CONT];     /* the continuation after setFMUstate(deSerialize(serialize(saved))) */
} trajectory;

/* The normal lifecycle, up to and including fmi2Terminate (not fmi2FreeInstance). */
static void full_lifecycle(void *c, int schedule, trajectory *t)
{
    void *saved = NULL, *copy = NULL;
    int terminated = 0;
    double last_time = -1.0, y_now = NAN;
    int k;

    memset(t, 0, sizeof *t);
    bring_up_with(c, schedule);
    for (k = 0; k < N_STEPS; k++) {
        t->y[k] = step(c, schedule, k);
        if (k + 1 == SAVE_AT) EXPECT_OK(S->get_state(c, &saved));
    }
    CHECK(saved != NULL, "fmi2GetFMUstate gave a state");
    CHECK(memcmp(&t->y[0], &t->y[N_STEPS - 1], sizeof(double)) != 0, "the state output moves during the run");
    if (S->get_terminated) {
        EXPECT_OK(S->get_terminated(c, &terminated));
        CHECK(terminated, "fmi2Terminated is true at stopTime");
    }
    if (S->get_last_successful_time) EXPECT_OK(S->get_last_successful_time(c, &last_time));
    else last_time = last_step_time;
    CHECK(magnitude(last_time - STOP_TIME) < 1e-9, "the last successful time is stopTime after the run");

    /* Restore the state saved after SAVE_AT steps: the output is back, the continuation repeats. */
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_OK(S->get_real(c, &vr_output, 1, &y_now, 1));
    EXPECT_SAME(&y_now, &t->y[SAVE_AT - 1], 1, "state output right after fmi2SetFMUstate");
    for (k = 0; k < N_CONT; k++) t->y_restored[k] = step(c, schedule, SAVE_AT + k);
    EXPECT_SAME(t->y_restored, &t->y[SAVE_AT], N_CONT, "continuation after fmi2SetFMUstate vs the original run");

    /* Serialize the saved state, deserialize it into a new state, set that, continue again. */
    copy = through_bytes(c, saved, c);
    EXPECT_OK(S->set_state(c, copy));
    for (k = 0; k < N_CONT; k++) t->y_deserialized[k] = step(c, schedule, SAVE_AT + k);
    EXPECT_SAME(t->y_deserialized, t->y_restored, N_CONT,
                "continuation after a deserialized state vs after the original saved state");

    EXPECT_OK(S->free_state(c, &saved));
    CHECK(saved == NULL, "fmi2FreeFMUstate sets the state to NULL");
    EXPECT_OK(S->free_state(c, &copy));
    CHECK(copy == NULL, "fmi2FreeFMUstate sets the state to NULL");
    EXPECT_OK(S->terminate(c));
}

/* ---- the individual sections ---- */

static void read_start_values(void)
{
    void *c = instantiate("probe");
    enter_initialization(c);
    if (has_input) EXPECT_OK(S->get_real(c, &vr_input, 1, &input_base, 1));
    EXPECT_OK(S->get_real(c, &vr_param, 1, &param_value, 1));
    CHECK(isfinite(input_base) && isfinite(param_value), "start values are finite");
    S->free_instance(c); /* freeing in initialization mode is allowed */
}

static void test_instantiate_refusals(void)
{
    const fmi_bad_instantiation *bad;
    void *c;
    size_t i;
    int mark;
    section_name = "instantiate refusals";

    for (i = 0; i < S->n_bad_instantiations; i++) {
        bad = &S->bad_instantiations[i];
        mark = error_messages;
        c = S->instantiate_badly(i, &host, guid);
        if (bad->legal_for_model_exchange && nx > 0) { /* the model has Model Exchange */
            if (!c) fail(__LINE__, "instantiation with %s returned NULL", bad->what);
            S->free_instance(c);
        } else if (c) {
            fail(__LINE__, "instantiation with %s returned an instance", bad->what);
        } else if (bad->logged && (error_messages == mark || !strstr(last_error, "Instantiate"))) {
            fail(__LINE__, "instantiation with %s returned NULL without an error line naming the function", bad->what);
        }
        checks_passed++;
    }
    c = S->instantiate(&host, "no guid", 0, NULL, logging_on);
    CHECK(c == NULL, "instantiation with a NULL GUID returns NULL");
}

static void test_lifecycle_and_reset(trajectory *first)
{
    trajectory *again = (trajectory *)malloc(sizeof *again);
    void *c;
    CHECK(again != NULL, "malloc");

    section_name = "normal lifecycle";
    c = instantiate("lifecycle");
    full_lifecycle(c, 0, first);

    section_name = "reset and rerun";
    EXPECT_OK(S->reset(c));
    full_lifecycle(c, 0, again);
    EXPECT_SAME(again->y, first->y, N_STEPS, "trajectory after fmi2Reset vs the first run");
    EXPECT_SAME(again->y_restored, first->y_restored, N_CONT, "restored continuation after fmi2Reset");
    EXPECT_SAME(again->y_deserialized, first->y_deserialized, N_CONT, "deserialized continuation after fmi2Reset");
    S->free_instance(c);

    section_name = "fresh instance";
    c = instantiate("fresh");
    full_lifecycle(c, 0, again);
    EXPECT_SAME(again->y, first->y, N_STEPS, "trajectory of a fresh instance vs the first run");
    S->free_instance(c);
    free(again);
}

static void test_state_machine_errors(void)
{
    void *c = instantiate("state machine");
    double value = NAN, changed, time = NAN;
    section_name = "doStep before initialization";
    EXPECT_ERROR(S->do_step(c, 0.0, H, &time), FMI_DO_STEP);
    /* Now in the error state: the next calls are refused, fmi2Reset continues. */
    if (S->setup_experiment) EXPECT_ERROR(S->setup_experiment(c, 0.0, 1, STOP_TIME), FMI_SETUP_EXPERIMENT);
    EXPECT_ERROR(S->enter_initialization(c, 0.0, 1, STOP_TIME), FMI_ENTER_INITIALIZATION);
    EXPECT_OK(S->reset(c));
    enter_initialization(c);
    EXPECT_ERROR(S->do_step(c, 0.0, H, &time), FMI_DO_STEP); /* in initialization mode */
    EXPECT_OK(S->reset(c));

    section_name = "fixed parameter after initialization";
    EXPECT_OK(S->set_real(c, &vr_param, 1, &param_value, 1)); /* allowed before initialization */
    bring_up(c);
    changed = param_value != 0.0 ? param_value * 1.5 : 1.0;
    EXPECT_ERROR(S->set_real(c, &vr_param, 1, &changed, 1), FMI_SET_REAL);
    EXPECT_OK(S->get_real(c, &vr_param, 1, &value, 1));
    EXPECT_SAME(&value, &param_value, 1, "a refused fmi2SetReal leaves the fixed parameter unchanged");
    EXPECT_OK(S->reset(c));

    section_name = "doStep after terminate";
    bring_up(c);
    EXPECT_OK(S->terminate(c));
    EXPECT_ERROR(S->do_step(c, 0.0, H, &time), FMI_DO_STEP); /* after terminate */
    EXPECT_OK(S->reset(c));
    S->free_instance(c);
}

static void test_step_arguments(void)
{
    void *c = instantiate("step arguments");
    double time = NAN;
    int k;
    section_name = "doStep arguments";

    bring_up(c);
    EXPECT_ERROR(S->do_step(c, 0.0, 0.0, &time), FMI_DO_STEP); /* h = 0 */
    EXPECT_OK(S->reset(c));
    bring_up(c);
    EXPECT_ERROR(S->do_step(c, 0.0, -1.0, &time), FMI_DO_STEP); /* h = -1 */
    EXPECT_OK(S->reset(c));
    bring_up(c);
    EXPECT_ERROR(S->do_step(c, 0.0, NAN, &time), FMI_DO_STEP); /* h = NaN */
    EXPECT_OK(S->reset(c));
    bring_up(c);
    EXPECT_ERROR(S->do_step(c, 0.0, INFINITY, &time), FMI_DO_STEP); /* h = inf */
    EXPECT_OK(S->reset(c));
    bring_up(c);
    EXPECT_ERROR(S->do_step(c, 0.0, 2.0 * STOP_TIME, &time), FMI_DO_STEP); /* past stopTime */
    EXPECT_OK(S->reset(c));

    /* currentCommunicationPoint not the FMU's time: ahead, behind, NaN. */
    bring_up(c);
    for (k = 0; k < 3; k++) (void)step(c, 0, k);
    EXPECT_ERROR(S->do_step(c, communication_point(3) + 0.5, H, &time), FMI_DO_STEP);
    EXPECT_OK(S->reset(c));
    bring_up(c);
    for (k = 0; k < 3; k++) (void)step(c, 0, k);
    EXPECT_ERROR(S->do_step(c, communication_point(2), H, &time), FMI_DO_STEP);
    EXPECT_OK(S->reset(c));
    bring_up(c);
    EXPECT_ERROR(S->do_step(c, NAN, H, &time), FMI_DO_STEP);
    EXPECT_OK(S->reset(c));

    /* After all these refusals and resets the instance still runs normally. */
    bring_up(c);
    for (k = 0; k < 5; k++) (void)step(c, 0, k);
    EXPECT_OK(S->terminate(c));
    S->free_instance(c);
}

static void test_nan_input(const trajectory *first)
{
    void *c;
    void *saved = NULL;
    double before = NAN, after = NAN, nan_value = NAN, y, time = NAN;
    const int k0 = 20;
    int k;
    section_name = "NaN input";
    if (!has_input) {
        skipped(section_name, "the model has no inputs");
        return;
    }

    c = instantiate("nan input");
    bring_up(c);
    for (k = 0; k < k0; k++) (void)step(c, 0, k);
    EXPECT_OK(S->get_state(c, &saved));
    EXPECT_OK(S->get_real(c, &vr_output, 1, &before, 1));
    CHECK(isfinite(before), "the state output is finite before the NaN input");
    EXPECT_ERROR(S->set_real(c, &vr_input, 1, &nan_value, 1), FMI_SET_REAL); /* refused where it enters */
    EXPECT_ERROR(S->do_step(c, communication_point(k0), H, &time), FMI_DO_STEP);
    EXPECT_OK(S->get_real(c, &vr_output, 1, &after, 1)); /* getters work in the error state */
    CHECK(isfinite(after), "the state output is still finite after the refused input");
    EXPECT_SAME(&after, &before, 1, "the state output keeps its previous value after the refused input");
    EXPECT_ERROR(S->do_step(c, communication_point(k0), H, &time), FMI_DO_STEP); /* still in error */

    /* fmi2SetFMUstate leads out of the error state; the run then continues as if nothing happened. */
    EXPECT_OK(S->set_state(c, saved));
    y = step(c, 0, k0);
    EXPECT_SAME(&y, &first->y[k0], 1, "the step after recovering with fmi2SetFMUstate vs the first run");
    EXPECT_OK(S->free_state(c, &saved));
    EXPECT_OK(S->terminate(c));
    S->free_instance(c);
}

static void test_corrupted_serialization(void)
{
    void *c = instantiate("corrupted state");
    void *saved = NULL, *target = NULL, *kept;
    unsigned char *bytes, *bad;
    size_t size = 0;
    int k;
    section_name = "corrupted serialized state";

    bring_up(c);
    for (k = 0; k < 7; k++) (void)step(c, 0, k);
    EXPECT_OK(S->get_state(c, &saved));
    EXPECT_OK(S->serialized_size(c, saved, &size));
    CHECK(size > 2, "the serialized state has a size");
    bytes = (unsigned char *)malloc(size);
    bad = (unsigned char *)malloc(size);
    CHECK(bytes != NULL && bad != NULL, "malloc");
    EXPECT_OK(S->serialize(c, saved, bytes, size));

    /* One byte flipped in the middle (inside the data block). */
    memcpy(bad, bytes, size);
    bad[size / 2] = (unsigned char)(bad[size / 2] ^ 0x5a);
    EXPECT_ERROR(S->deserialize(c, bad, size, &target), FMI_DESERIALIZE);
    CHECK(target == NULL, "a refused fmi2DeSerializeFMUstate makes no state");
    EXPECT_OK(S->reset(c));

    /* Truncated by one byte, and by half. */
    EXPECT_ERROR(S->deserialize(c, bytes, size - 1, &target), FMI_DESERIALIZE);
    CHECK(target == NULL, "a refused fmi2DeSerializeFMUstate makes no state");
    EXPECT_OK(S->reset(c));
    EXPECT_ERROR(S->deserialize(c, bytes, size / 2, &target), FMI_DESERIALIZE);
    CHECK(target == NULL, "a refused fmi2DeSerializeFMUstate makes no state");
    EXPECT_OK(S->reset(c));

    /* A flipped byte in the header (magic) and in the trailing checksum. */
    memcpy(bad, bytes, size);
    bad[0] = (unsigned char)(bad[0] ^ 0x01);
    EXPECT_ERROR(S->deserialize(c, bad, size, &target), FMI_DESERIALIZE);
    EXPECT_OK(S->reset(c));
    memcpy(bad, bytes, size);
    bad[size - 1] = (unsigned char)(bad[size - 1] ^ 0x01);
    EXPECT_ERROR(S->deserialize(c, bad, size, &target), FMI_DESERIALIZE);
    CHECK(target == NULL, "a refused fmi2DeSerializeFMUstate makes no state");
    EXPECT_OK(S->reset(c));

    /* Serializing into a buffer that is too small is refused too. */
    EXPECT_ERROR(S->serialize(c, saved, bad, size - 1), FMI_SERIALIZE);
    EXPECT_OK(S->reset(c));

    /* The intact bytes still deserialize. FMUstate is an output only (FMI 2.0 section 2.1.8):
     * passing a live state makes a second one and leaves the first intact. */
    EXPECT_OK(S->deserialize(c, bytes, size, &target));
    CHECK(target != NULL, "fmi2DeSerializeFMUstate made a state");
    kept = target;
    EXPECT_OK(S->deserialize(c, bytes, size, &target));
    CHECK(target != NULL && target != kept, "fmi2DeSerializeFMUstate makes a new state each time");
    EXPECT_OK(S->set_state(c, kept));
    EXPECT_OK(S->set_state(c, target)); /* also leaves the instantiated state for stepComplete */
    (void)step(c, 0, 7);

    EXPECT_OK(S->free_state(c, &kept));
    EXPECT_OK(S->free_state(c, &target));
    EXPECT_OK(S->free_state(c, &saved));
    EXPECT_OK(S->terminate(c));
    S->free_instance(c);
    free(bad);
    free(bytes);
}

/* Call i of those with a NULL pointer where an array or result is expected, or (FMI 3.0) with an nValues
 * that does not match the value references: each must give Error. Returns the call made, FMI_N_CALLS when the
 * standard has no such call, -1 past the last. */
static int null_call(int i, void *c, void *state, unsigned char *bytes, size_t size, fmi_status *status)
{
    unsigned vr = has_input ? vr_input : vr_output;
    double real[2] = {1.0, 1.0};
    int integer = 1, boolean = 1;
    const char *string = "x";
    void *out = NULL;
    size_t n = 0;
    switch (i) {
    case 0: *status = S->get_real(c, NULL, 1, real, 1); return FMI_GET_REAL;
    case 1: *status = S->get_real(c, &vr, 1, NULL, 1); return FMI_GET_REAL;
    case 2: *status = S->set_real(c, NULL, 1, real, 1); return FMI_SET_REAL;
    case 3: *status = S->set_real(c, &vr, 1, NULL, 1); return FMI_SET_REAL;
    case 4: *status = S->get_integer(c, NULL, 1, &integer, 1); return FMI_GET_INTEGER;
    case 5: *status = S->get_integer(c, &vr, 1, NULL, 1); return FMI_GET_INTEGER;
    case 6: *status = S->set_integer(c, NULL, 1, &integer, 1); return FMI_SET_INTEGER;
    case 7: *status = S->set_integer(c, &vr, 1, NULL, 1); return FMI_SET_INTEGER;
    case 8: *status = S->get_boolean(c, NULL, 1, &boolean, 1); return FMI_GET_BOOLEAN;
    case 9: *status = S->get_boolean(c, &vr, 1, NULL, 1); return FMI_GET_BOOLEAN;
    case 10: *status = S->set_boolean(c, NULL, 1, &boolean, 1); return FMI_SET_BOOLEAN;
    case 11: *status = S->set_boolean(c, &vr, 1, NULL, 1); return FMI_SET_BOOLEAN;
    case 12: *status = S->get_string(c, NULL, 1, &string, 1); return FMI_GET_STRING;
    case 13: *status = S->get_string(c, &vr, 1, NULL, 1); return FMI_GET_STRING;
    case 14: *status = S->set_string(c, NULL, 1, &string, 1); return FMI_SET_STRING;
    case 15: *status = S->set_string(c, &vr, 1, NULL, 1); return FMI_SET_STRING;
    case 16: *status = S->get_real(c, NULL, 3, NULL, 3); return FMI_GET_REAL;
    case 17: *status = S->set_real(c, NULL, 3, NULL, 3); return FMI_SET_REAL;
    case 18: *status = S->set_debug_logging(c, 1, 2, NULL); return FMI_SET_DEBUG_LOGGING;
    case 19: *status = S->get_state(c, NULL); return FMI_GET_STATE;
    case 20: *status = S->set_state(c, NULL); return FMI_SET_STATE;
    case 21: *status = S->free_state(c, NULL); return FMI_FREE_STATE;
    case 22: *status = S->serialized_size(c, NULL, &n); return FMI_SERIALIZED_SIZE;
    case 23: *status = S->serialized_size(c, state, NULL); return FMI_SERIALIZED_SIZE;
    case 24: *status = S->serialize(c, NULL, bytes, size); return FMI_SERIALIZE;
    case 25: *status = S->serialize(c, state, NULL, size); return FMI_SERIALIZE;
    case 26: *status = S->deserialize(c, NULL, size, &out); return FMI_DESERIALIZE;
    case 27: *status = S->deserialize(c, bytes, size, NULL); return FMI_DESERIALIZE;
    case 28:
        if (!S->get_last_successful_time) return FMI_N_CALLS;
        *status = S->get_last_successful_time(c, NULL);
        return FMI_GET_REAL_STATUS;
    case 29:
        if (!S->get_terminated) return FMI_N_CALLS;
        *status = S->get_terminated(c, NULL);
        return FMI_GET_TERMINATED;
    case 30: /* one scalar, no value for it */
        if (!S->arrays) return FMI_N_CALLS;
        *status = S->get_real(c, &vr_output, 1, real, 0);
        return FMI_GET_REAL;
    case 31: /* one scalar, two values */
        if (!S->arrays) return FMI_N_CALLS;
        *status = S->set_real(c, &vr, 1, real, 2);
        return FMI_SET_REAL;
    default: return -1;
    }
}

static void test_null_arguments(void)
{
    void *c = instantiate("null arguments");
    void *state = NULL;
    unsigned char *bytes;
    fmi_status status;
    double real = 0.0, time = NAN;
    size_t size = 0;
    int i, mark, function;
    section_name = "NULL arguments";

    bring_up(c);
    EXPECT_OK(S->get_state(c, &state));
    EXPECT_OK(S->serialized_size(c, state, &size));
    bytes = (unsigned char *)malloc(size);
    CHECK(bytes != NULL, "malloc");
    EXPECT_OK(S->serialize(c, state, bytes, size));

    for (i = 0;; i++) {
        EXPECT_OK(S->reset(c));
        bring_up(c); /* each call from stepComplete, not from the error state of the previous one */
        mark = error_messages;
        status = FMI_OK;
        function = null_call(i, c, state, bytes, size, &status);
        if (function < 0) break;
        if (function == FMI_N_CALLS) continue;
        expect_error(status, mark, S->name[function], S->name[function], __LINE__);
    }

    /* nvr = 0 with NULL arrays is a legal empty call. */
    EXPECT_OK(S->get_real(c, NULL, 0, NULL, 0));
    EXPECT_OK(S->set_real(c, NULL, 0, NULL, 0));
    EXPECT_OK(S->get_integer(c, NULL, 0, NULL, 0));
    EXPECT_OK(S->set_boolean(c, NULL, 0, NULL, 0));

    /* A NULL instance is refused by every function, without a crash (there is no logger to call). */
    CHECK(S->do_step(NULL, 0.0, H, &time) == FMI_ERROR, "fmi2DoStep(NULL) returns Error");
    CHECK(S->get_real(NULL, &vr_output, 1, &real, 1) == FMI_ERROR, "fmi2GetReal(NULL instance) returns Error");
    if (S->setup_experiment)
        CHECK(S->setup_experiment(NULL, 0.0, 1, STOP_TIME) == FMI_ERROR, "fmi2SetupExperiment(NULL) returns Error");
    CHECK(S->enter_initialization(NULL, 0.0, 1, STOP_TIME) == FMI_ERROR,
          "fmi2EnterInitializationMode(NULL) returns Error");
    CHECK(S->reset(NULL) == FMI_ERROR, "fmi2Reset(NULL) returns Error");
    CHECK(S->set_state(NULL, state) == FMI_ERROR, "fmi2SetFMUstate(NULL instance) returns Error");
    S->free_instance(NULL);
    checks_passed++;

    EXPECT_OK(S->free_state(c, &state));
    EXPECT_OK(S->terminate(c));
    S->free_instance(c);
    free(bytes);
}

static void test_two_instances(const trajectory *first)
{
    static double solo[N_STEPS], ya[N_STEPS], yb[N_STEPS], cont[N_CONT];
    void *a, *b;
    void *saved_a = NULL, *in_b = NULL;
    int k;
    section_name = "two instances";

    /* Schedule 1 alone, for reference. */
    a = instantiate("solo");
    bring_up_with(a, 1);
    for (k = 0; k < N_STEPS; k++) solo[k] = step(a, 1, k);
    EXPECT_OK(S->terminate(a));
    S->free_instance(a);

    /* Both alive, stepped alternately with different inputs; b also traces every call. */
    a = instantiate("A");
    b = instantiate("B");
    EXPECT_OK(S->set_debug_logging(b, 1, 0, NULL));
    bring_up(a);
    bring_up_with(b, 1);
    for (k = 0; k < N_STEPS; k++) {
        ya[k] = step(a, 0, k);
        yb[k] = step(b, 1, k);
        if (k + 1 == SAVE_AT) EXPECT_OK(S->get_state(a, &saved_a));
    }
    EXPECT_SAME(ya, first->y, N_STEPS, "instance A next to B vs one instance alone");
    EXPECT_SAME(yb, solo, N_STEPS, "instance B next to A vs one instance alone");

    /* A state serialized by A restores in B and continues as A did. */
    in_b = through_bytes(a, saved_a, b);
    EXPECT_OK(S->set_state(b, in_b));
    for (k = 0; k < N_CONT; k++) cont[k] = step(b, 0, SAVE_AT + k);
    EXPECT_SAME(cont, first->y_restored, N_CONT, "A's serialized state continued in B vs A's continuation");

    EXPECT_OK(S->free_state(a, &saved_a));
    EXPECT_OK(S->free_state(b, &in_b));
    EXPECT_OK(S->terminate(a));
    S->free_instance(a);
    /* b lives on after a is freed. */
    (void)step(b, 0, SAVE_AT + N_CONT);
    EXPECT_OK(S->terminate(b));
    S->free_instance(b);
}

/* ---- loggingOn off: FMI 3.0 never calls logMessage (section 2.3.1), FMI 2.0 still logs its errors ---- */

static void test_logging_off(void)
{
    void *c, *state = NULL, *refused = NULL;
    unsigned char bad[8] = {0};
    double nan_value = NAN, time = NAN, y = NAN;
    const int calls = log_calls;
    int k, mark, step_logged;
    section_name = "loggingOn off";

    c = S->instantiate(&host, "quiet", 0, guid, 0);
    CHECK(c != NULL, "an instance made with loggingOn off");
    if (!has_input) {
        const int seed = 1;
        CHECK(S->set_integer(c, &vr_input, 1, &seed, 1) == FMI_OK, "the seed is set");
    }
    if (S->setup_experiment) CHECK(S->setup_experiment(c, 0.0, 1, STOP_TIME) == FMI_OK, "the experiment is set up");
    CHECK(S->enter_initialization(c, 0.0, 1, STOP_TIME) == FMI_OK, "initialization begins");
    CHECK(S->exit_initialization(c) == FMI_OK, "initialization ends");
    for (k = 0; k < 5; k++) CHECK(S->do_step(c, communication_point(k), H, &time) == FMI_OK, "a step");
    CHECK(S->get_real(c, &vr_output, 1, &y, 1) == FMI_OK && isfinite(y), "the output is read");
    CHECK(S->get_state(c, &state) == FMI_OK, "an FMU state");
    /* Refused calls, each from stepComplete. */
    mark = error_messages;
    CHECK(S->do_step(c, communication_point(5), 0.0, &time) == FMI_ERROR, "a step of h = 0 is refused");
    step_logged = error_messages > mark && strstr(last_error, S->name[FMI_DO_STEP]) != NULL;
    CHECK(S->set_state(c, state) == FMI_OK, "fmi2SetFMUstate leads out of the error state");
    CHECK(S->deserialize(c, bad, sizeof bad, &refused) == FMI_ERROR && refused == NULL,
          "eight zero bytes are no serialized state");
    CHECK(S->set_state(c, state) == FMI_OK, "fmi2SetFMUstate leads out of the error state");
    if (has_input) CHECK(S->set_real(c, &vr_input, 1, &nan_value, 1) == FMI_ERROR, "a NaN input is refused");
    CHECK(S->free_state(c, &state) == FMI_OK, "the state is freed");
    S->free_instance(c);

    if (S->errors_logged_when_logging_off) {
        CHECK(step_logged, "with loggingOn = fmi2False a refusal is logged all the same, naming the function");
    } else {
        if (log_calls != calls)
            fail(__LINE__, "an instance made with loggingOn = fmi3False called logMessage %d times", log_calls - calls);
        checks_passed++;
    }
}

/* ---- arrays (FMI 3.0): a value reference names a whole array, nValues counts its elements ---- */

static void test_array_parameter(void)
{
    double *start, *set, *got;
    unsigned both[2];
    void *c;
    size_t i, n = array_count;
    section_name = "array parameter";
    if (!S->arrays) {
        skipped(section_name, "FMI 2.0 has no arrays");
        return;
    }
    if (n == 0) {
        skipped(section_name, "the model has no array parameter");
        return;
    }
    start = (double *)calloc(n + 1, sizeof(double));
    set = (double *)calloc(n + 1, sizeof(double));
    got = (double *)calloc(n + 2, sizeof(double));
    CHECK(start && set && got, "calloc");

    c = instantiate("array");
    enter_initialization(c);
    EXPECT_OK(S->get_real(c, &vr_array, 1, start, n));
    for (i = 0; i < n; i++) CHECK(isfinite(start[i]), "the array's start values are finite");
    for (i = 0; i < n; i++) set[i] = start[(i + 1) % n]; /* rotated: another array, if not all equal */
    CHECK(memcmp(set, start, n * sizeof(double)) != 0, "the rotated array differs from the start values");
    EXPECT_OK(S->set_real(c, &vr_array, 1, set, n));
    EXPECT_OK(S->get_real(c, &vr_array, 1, got, n));
    EXPECT_SAME(got, set, n, "the array read whole after it was set whole");
    /* With a scalar after it: nValues is the elements of both. */
    both[0] = vr_array;
    both[1] = vr_param;
    EXPECT_OK(S->get_real(c, both, 2, got, n + 1));
    EXPECT_SAME(got, set, n, "the array read next to a scalar");
    EXPECT_SAME(&got[n], &param_value, 1, "the scalar read after the array");

    /* A wrong nValues is refused and changes nothing. */
    EXPECT_ERROR(S->set_real(c, &vr_array, 1, start, n - 1), FMI_SET_REAL);
    EXPECT_OK(S->get_real(c, &vr_array, 1, got, n)); /* reads work in the error state */
    EXPECT_SAME(got, set, n, "the array after a refused set of n - 1 values");
    EXPECT_OK(S->reset(c));
    EXPECT_OK(S->get_real(c, &vr_array, 1, got, n));
    EXPECT_SAME(got, start, n, "fmi3Reset gives the array its start values back");
    enter_initialization(c);
    EXPECT_OK(S->set_real(c, &vr_array, 1, set, n));
    EXPECT_ERROR(S->set_real(c, both, 2, start, n), FMI_SET_REAL); /* one short of array and scalar */
    EXPECT_OK(S->get_real(c, &vr_array, 1, got, n));
    EXPECT_SAME(got, set, n, "the array after a refused set of one value too few");
    EXPECT_OK(S->reset(c));
    enter_initialization(c);
    EXPECT_ERROR(S->set_real(c, &vr_array, 1, got, n + 1), FMI_SET_REAL);
    EXPECT_OK(S->reset(c));
    enter_initialization(c);
    EXPECT_ERROR(S->get_real(c, &vr_array, 1, got, n - 1), FMI_GET_REAL);
    EXPECT_OK(S->reset(c));
    enter_initialization(c);
    EXPECT_ERROR(S->get_real(c, &vr_array, 1, got, n + 1), FMI_GET_REAL);
    EXPECT_OK(S->reset(c));
    enter_initialization(c);
    EXPECT_ERROR(S->get_real(c, &vr_array, 1, got, 1), FMI_GET_REAL); /* as if it were a scalar */
    S->free_instance(c);
    free(start), free(set), free(got);
}

/* ---- input derivatives: first-order hold of the input over the next step, part of the FMU state ---- */

/* Step k with the input and its slope towards the next step's value. */
static double slope_step(void *c, int k)
{
    const double u = input_at(0, k), slope = (input_at(0, k + 1) - u) / H;
    const int order = 1;
    double y = NAN, time = NAN;
    EXPECT_OK(S->set_real(c, &vr_input, 1, &u, 1));
    EXPECT_OK(S->set_input_derivatives(c, &vr_input, 1, &order, &slope));
    EXPECT_OK(S->do_step(c, communication_point(k), H, &time));
    EXPECT_OK(S->get_real(c, &vr_output, 1, &y, 1));
    CHECK(isfinite(y), "the state output is finite after a step with an input derivative");
    return y;
}

static void test_input_derivatives(void)
{
    double run[N_CONT], again[N_CONT], slope = 1.0, nan_value = NAN, dy = NAN, time = NAN;
    int order = 1, second = 2;
    void *saved = NULL, *copy = NULL;
    void *c;
    int k;
    section_name = "input derivatives";
    if (!S->set_input_derivatives) {
        skipped(section_name, "FMI 3.0 has no input derivatives");
        return;
    }
    if (!has_input || nx == 0) {
        c = instantiate("no input derivatives");
        bring_up(c);
        EXPECT_ERROR(S->set_input_derivatives(c, &vr_input, 1, &order, &slope), FMI_SET_INPUT_DERIVATIVES);
        S->free_instance(c);
        return;
    }
    c = instantiate("input derivatives");
    bring_up(c);
    for (k = 0; k < SAVE_AT; k++) (void)step(c, 0, k);
    /* A derivative set but not yet used is part of the FMU state. */
    EXPECT_OK(S->set_input_derivatives(c, &vr_input, 1, &order, &slope));
    EXPECT_OK(S->get_state(c, &saved));
    EXPECT_OK(S->do_step(c, communication_point(SAVE_AT), H, &time));
    for (k = 1; k < N_CONT; k++) run[k] = slope_step(c, SAVE_AT + k);
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_OK(S->do_step(c, communication_point(SAVE_AT), H, &time));
    for (k = 1; k < N_CONT; k++) again[k] = slope_step(c, SAVE_AT + k);
    EXPECT_SAME(&again[1], &run[1], N_CONT - 1, "steps with input derivatives after fmi2SetFMUstate");
    copy = through_bytes(c, saved, c);
    EXPECT_OK(S->set_state(c, copy));
    EXPECT_OK(S->do_step(c, communication_point(SAVE_AT), H, &time));
    for (k = 1; k < N_CONT; k++) again[k] = slope_step(c, SAVE_AT + k);
    EXPECT_SAME(&again[1], &run[1], N_CONT - 1, "steps with input derivatives after a deserialized state");

    EXPECT_OK(S->get_output_derivatives(c, &vr_output, 1, &order, &dy, 1));
    CHECK(isfinite(dy), "the derivative of the state output is finite");
    EXPECT_ERROR(S->set_input_derivatives(c, &vr_input, 1, &second, &slope), FMI_SET_INPUT_DERIVATIVES);
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_ERROR(S->set_input_derivatives(c, &vr_input, 1, &order, &nan_value), FMI_SET_INPUT_DERIVATIVES);
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_ERROR(S->set_input_derivatives(c, &vr_output, 1, &order, &slope), FMI_SET_INPUT_DERIVATIVES);
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_ERROR(S->get_output_derivatives(c, &vr_output, 1, &second, &dy, 1), FMI_GET_OUTPUT_DERIVATIVES);
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_ERROR(S->set_input_derivatives(c, NULL, 1, &order, &slope), FMI_SET_INPUT_DERIVATIVES);
    EXPECT_OK(S->free_state(c, &saved));
    EXPECT_OK(S->free_state(c, &copy));
    S->free_instance(c);
}

/* ---- Model Exchange: the driver is the solver (explicit Euler), FMI 2.0 section 3, FMI 3.0 section 3 ---- */

#define ME_H 0.01
#define ME_STEPS 300
#define ME_SAVE_AT 150

typedef struct {
    double x[ME_STEPS]; /* the first continuous state after each Euler step */
    double y[ME_STEPS]; /* the state output */
    int events;         /* step events the FMU asked for */
} me_trajectory;

/* Event Mode: the event iteration, until the FMU needs no new discrete states; then Continuous-Time Mode. */
static void event_iteration(void *c)
{
    fmi_event_info info;
    int iterations = 0;
    do {
        EXPECT_OK(S->update_discrete_states(c, &info));
        CHECK(!info.terminate && !info.nominals_changed && !info.next_time_defined,
              "fmi2NewDiscreteStates asks for no termination, new nominals or time event");
        CHECK(++iterations < 100, "the event iteration ends");
    } while (info.needed);
    EXPECT_OK(S->enter_continuous_time_mode(c));
}

static void bring_up_me(void *c)
{
    enter_initialization(c);
    EXPECT_OK(S->exit_initialization(c));
    event_iteration(c);
}

/* One Euler step k from t = k ME_H: the derivatives (twice, bitwise the same), the new state (set and read
 * back bitwise), the input of the schedule, and the step event the FMU may ask for. */
static void me_step(void *c, int k, me_trajectory *t, double *x, double *dx, double *again)
{
    double u = input_at(0, k), y = NAN;
    int enter_event = 0, terminate = 1;
    size_t i;
    EXPECT_OK(S->set_time(c, (double)k * ME_H));
    if (has_input) EXPECT_OK(S->set_real(c, &vr_input, 1, &u, 1));
    EXPECT_OK(S->get_continuous_states(c, x, nx));
    EXPECT_OK(S->get_derivatives(c, dx, nx));
    EXPECT_OK(S->get_derivatives(c, again, nx));
    EXPECT_SAME(again, dx, nx, "fmi2GetDerivatives called twice at one state");
    for (i = 0; i < nx; i++) x[i] += ME_H * dx[i];
    EXPECT_OK(S->set_time(c, (double)(k + 1) * ME_H));
    EXPECT_OK(S->set_continuous_states(c, x, nx));
    EXPECT_OK(S->get_continuous_states(c, again, nx));
    EXPECT_SAME(again, x, nx, "fmi2GetContinuousStates after fmi2SetContinuousStates");
    EXPECT_OK(S->completed_integrator_step(c, &enter_event, &terminate));
    CHECK(!terminate, "fmi2CompletedIntegratorStep asks for no termination");
    if (enter_event) {
        t->events++;
        EXPECT_OK(S->enter_event_mode(c));
        event_iteration(c);
        EXPECT_OK(S->get_continuous_states(c, x, nx));
    }
    EXPECT_OK(S->get_real(c, &vr_output, 1, &y, 1));
    CHECK(isfinite(y), "the state output is finite after an Euler step");
    t->x[k] = x[0];
    t->y[k] = y;
}

static void test_model_exchange(void)
{
    me_trajectory *run, *again;
    double *x, *dx, *work, nan_value = NAN, time = NAN;
    void *saved = NULL, *copy = NULL, *refused = NULL;
    fmi_event_info info;
    int flag = 0;
    void *c, *cs;
    unsigned char *bytes;
    size_t size = 0, i;
    int k;
    if (nx == 0) {
        skipped("Model Exchange", "the model is for co-simulation only");
        return;
    }
    run = (me_trajectory *)calloc(1, sizeof *run);
    again = (me_trajectory *)calloc(1, sizeof *again);
    x = (double *)calloc(nx + 1, sizeof(double));
    dx = (double *)calloc(nx + 1, sizeof(double));
    work = (double *)calloc(nx + 1, sizeof(double));
    CHECK(run && again && x && dx && work, "calloc");

    section_name = "Model Exchange lifecycle";
    c = instantiate_as("model exchange", 1);
    if (S->version == 2) { /* FMI 3.0 reads the nominals from Initialization Mode on only */
        EXPECT_OK(S->get_nominals(c, work, nx));
        for (i = 0; i < nx; i++) CHECK(work[i] == 1.0, "the nominal of every continuous state is 1");
    }
    bring_up_me(c);
    EXPECT_OK(S->get_nominals(c, work, nx));
    for (i = 0; i < nx; i++) CHECK(work[i] == 1.0, "the nominal of every continuous state is 1");
    EXPECT_OK(S->get_event_indicators(c, NULL, 0));
    for (k = 0; k < ME_STEPS; k++) {
        me_step(c, k, run, x, dx, work);
        if (k + 1 == ME_SAVE_AT) EXPECT_OK(S->get_state(c, &saved));
    }
    CHECK(memcmp(&run->y[0], &run->y[ME_STEPS - 1], sizeof(double)) != 0, "the state output moves");

    section_name = "Model Exchange FMU state";
    EXPECT_OK(S->set_state(c, saved));
    for (k = ME_SAVE_AT; k < ME_STEPS; k++) me_step(c, k, again, x, dx, work);
    EXPECT_SAME(&again->x[ME_SAVE_AT], &run->x[ME_SAVE_AT], ME_STEPS - ME_SAVE_AT,
                "continuation after fmi2SetFMUstate");
    EXPECT_SAME(&again->y[ME_SAVE_AT], &run->y[ME_SAVE_AT], ME_STEPS - ME_SAVE_AT, "its output");
    EXPECT_OK(S->serialized_size(c, saved, &size));
    bytes = (unsigned char *)malloc(size);
    CHECK(bytes != NULL, "malloc");
    EXPECT_OK(S->serialize(c, saved, bytes, size));
    EXPECT_OK(S->deserialize(c, bytes, size, &copy));
    EXPECT_OK(S->set_state(c, copy));
    for (k = ME_SAVE_AT; k < ME_STEPS; k++) me_step(c, k, again, x, dx, work);
    EXPECT_SAME(&again->y[ME_SAVE_AT], &run->y[ME_SAVE_AT], ME_STEPS - ME_SAVE_AT,
                "continuation after a deserialized state");

    section_name = "Model Exchange refusals";
    /* A Co-Simulation instance refuses a Model Exchange state and the Model Exchange functions. */
    cs = instantiate("co-simulation");
    EXPECT_ERROR(S->deserialize(cs, bytes, size, &refused), FMI_DESERIALIZE);
    EXPECT_OK(S->reset(cs));
    EXPECT_ERROR(S->get_derivatives(cs, dx, nx), FMI_GET_DERIVATIVES);
    S->free_instance(cs);
    free(bytes);
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_ERROR(S->get_continuous_states(c, x, nx - 1), FMI_GET_CONTINUOUS_STATES);
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_ERROR(S->get_derivatives(c, NULL, nx), FMI_GET_DERIVATIVES);
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_ERROR(S->get_event_indicators(c, x, 1), FMI_GET_EVENT_INDICATORS);
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_OK(S->get_continuous_states(c, x, nx));
    x[nx - 1] = nan_value;
    EXPECT_ERROR(S->set_continuous_states(c, x, nx), FMI_SET_CONTINUOUS_STATES);
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_ERROR(S->do_step(c, 0.0, H, &time), FMI_DO_STEP);
    EXPECT_OK(S->set_state(c, saved));
    EXPECT_ERROR(S->update_discrete_states(c, &info), FMI_UPDATE_DISCRETE_STATES); /* in Continuous-Time Mode */
    EXPECT_OK(S->set_state(c, saved));
    if (S->get_terminated) {
        EXPECT_ERROR(S->get_terminated(c, &flag), FMI_GET_TERMINATED);
        EXPECT_OK(S->set_state(c, saved));
    }
    EXPECT_OK(S->get_continuous_states(c, x, nx));
    EXPECT_OK(S->enter_event_mode(c));
    EXPECT_ERROR(S->set_continuous_states(c, x, nx), FMI_SET_CONTINUOUS_STATES); /* in Event Mode */
    EXPECT_OK(S->reset(c));
    EXPECT_ERROR(S->completed_integrator_step(c, &flag, &flag), FMI_COMPLETED_INTEGRATOR_STEP);
    EXPECT_OK(S->reset(c));

    section_name = "Model Exchange after a reset";
    bring_up_me(c);
    for (k = 0; k < ME_SAVE_AT; k++) me_step(c, k, again, x, dx, work);
    EXPECT_SAME(again->y, run->y, ME_SAVE_AT, "the run after fmi2Reset vs the first run");
    EXPECT_OK(S->terminate(c));
    EXPECT_OK(S->get_derivatives(c, dx, nx)); /* allowed after termination */
    EXPECT_OK(S->free_state(c, &saved));
    EXPECT_OK(S->free_state(c, &copy));
    S->free_instance(c);
    free(run), free(again), free(x), free(dx), free(work);
}

static int parse_vr(const char *text, unsigned *vr)
{
    char *end;
    unsigned long v = strtoul(text, &end, 10);
    if (!*text || *end || v > 0xffffffffUL) return 0;
    *vr = (unsigned)v;
    return 1;
}

/* array=<vr>:<count> */
static int parse_array(const char *text)
{
    char *end;
    unsigned long v, n;
    if (strncmp(text, "array=", 6) != 0) return 0;
    v = strtoul(text + 6, &end, 10);
    if (end == text + 6 || *end != ':' || v > 0xffffffffUL) return 0;
    n = strtoul(end + 1, &end, 10);
    if (*end || n < 2) return 0;
    vr_array = (unsigned)v;
    array_count = n;
    return 1;
}

int main(int argc, char **argv)
{
    void *library;
    trajectory *first;
    const char *missing = NULL;
    unsigned states = 0;

    has_input = argc > 4 && strncmp(argv[4], "seed=", 5) != 0;
    if ((argc != 7 && argc != 8) || !parse_vr(argv[3], &vr_param) ||
        !parse_vr(argv[4] + (has_input ? 0 : 5), &vr_input) || !parse_vr(argv[5], &vr_output) ||
        strncmp(argv[6], "nx=", 3) != 0 || !parse_vr(argv[6] + 3, &states) || (argc == 8 && !parse_array(argv[7]))) {
        fprintf(stderr, "usage: %s <path-to-.so> <guid> <vr_fixed_parameter> <vr_input>|seed=<vr> <vr_state_output> "
                "nx=<continuous states> [array=<vr>:<count>]\n", argc > 0 ? argv[0] : "fmi_sanitizer_driver");
        return 2;
    }
    nx = states;
    guid = argv[2];
    library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!library) fail(__LINE__, "dlopen(%s): %s", argv[1], dlerror());
    S = fmi_standard_load(library, &missing);
    if (!S) fail(__LINE__, "dlsym(%s): %s", missing, dlerror());
    fmi_host_init(&host, NULL, logger);
    logging_on = !S->errors_logged_when_logging_off;
    printf("sanitizer driver: FMI %d.0\n", S->version);
    CHECK(strcmp(S->get_version(), S->version == 3 ? "3.0" : "2.0") == 0, "the version is the standard's");
    if (S->get_types_platform)
        CHECK(strcmp(S->get_types_platform(), "default") == 0, "fmi2GetTypesPlatform is \"default\"");

    first = (trajectory *)malloc(sizeof *first);
    CHECK(first != NULL, "malloc");
    read_start_values();
    test_instantiate_refusals();
    test_lifecycle_and_reset(first);
    test_state_machine_errors();
    test_step_arguments();
    test_nan_input(first);
    test_corrupted_serialization();
    test_null_arguments();
    test_two_instances(first);
    test_logging_off();
    test_array_parameter();
    test_input_derivatives();
    test_model_exchange();
    free(first);

    /* The library stays loaded: LeakSanitizer runs at exit and symbolizes leaks only in modules
     * still mapped. */
    printf("sanitizer driver: %lu checks passed\n", checks_passed);
    return 0;
}
