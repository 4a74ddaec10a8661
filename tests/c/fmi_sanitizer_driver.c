/* Drives one vesselfmu FMU binary through the FMI 2.0 API (Co-Simulation, and Model Exchange where the
 * model has it), for running under AddressSanitizer, LeakSanitizer and UBSan (tests/fmi/test_sanitizers.py
 * builds and runs it).
 *
 *     fmi_sanitizer_driver <path-to-.so> <guid> <vr_fixed_parameter> <vr_input> <vr_state_output> nx=<n>
 *
 * <vr_input> is a Real input, which the driver varies by schedule; an FMU without inputs (a
 * disturbance generator) is given seed=<vr> instead, its Integer seed parameter, and a schedule
 * then selects the seed. <n> is the number of continuous states of Model Exchange, 0 for a model
 * that is for co-simulation only.
 *
 * Where the model has Model Exchange it also has input derivatives (first-order hold), which the driver
 * gives and restores with FMU states.
 *
 * The binary is loaded with dlopen() and every function is reached through dlsym(), as an FMI
 * importer does. Every call's fmi2Status is checked; any unexpected result prints a message and
 * exits non-zero. Calls expected to fail must return fmi2Error AND log an error line naming the
 * FMI function; calls expected to succeed must log no error. On success the last line is
 * "sanitizer driver: N checks passed". */
#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi_api.h"

/* ---- the FMI functions, found with dlsym (fmi_api.c) ---- */

static fmi2_api F;

/* ---- command line ---- */

static const char *guid;
static fmi2ValueReference vr_param, vr_input, vr_output;
static int has_input;              /* 0: vr_input is the seed parameter of an FMU without inputs */
static size_t nx;                  /* continuous states of Model Exchange; 0: Co-Simulation only */
static double input_base;  /* the input's start value, read from the FMU */
static double param_value; /* the fixed parameter's start value, read from the FMU */

/* ---- bookkeeping and failure ---- */

static unsigned long checks_passed;
static int error_messages;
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

/* Counts error messages, prints them to stderr; other messages (logCalls) are not printed. */
static void logger(fmi2ComponentEnvironment env, fmi2String instance_name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    char text[2048];
    va_list args;
    (void)env;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "(null message)", args);
    va_end(args);
    if (status == fmi2Error || status == fmi2Fatal) {
        error_messages++;
        snprintf(last_error, sizeof last_error, "%s", text);
        fprintf(stderr, "[FMU %s] %s %s: %s\n", fmi2_status_name(status), instance_name ? instance_name : "(null)",
                category ? category : "(null)", text);
    }
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static void check(int condition, int line, const char *what)
{
    if (!condition) fail(line, "%s", what);
    checks_passed++;
}
#define CHECK(condition, what) check((condition) != 0, __LINE__, (what))

static void expect_ok(fmi2Status got, int mark, const char *what, int line)
{
    if (got != fmi2OK) fail(line, "%s returned %s, expected fmi2OK", what, fmi2_status_name(got));
    if (error_messages != mark) fail(line, "%s returned fmi2OK but logged an error", what);
    checks_passed++;
}

/* fmi2Error, and a new error log line that names the function. */
static void expect_error(fmi2Status got, int mark, const char *function, const char *what, int line)
{
    if (got != fmi2Error) fail(line, "%s returned %s, expected fmi2Error", what, fmi2_status_name(got));
    if (error_messages == mark) fail(line, "%s returned fmi2Error without logging an error", what);
    if (!strstr(last_error, function))
        fail(line, "%s: the error log line does not name %s: \"%s\"", what, function, last_error);
    checks_passed++;
}

#define EXPECT_OK(call)                                    \
    do {                                                   \
        int mark_ = error_messages;                        \
        fmi2Status status_ = (call);                       \
        expect_ok(status_, mark_, #call, __LINE__);        \
    } while (0)

#define EXPECT_ERROR(call, function)                               \
    do {                                                           \
        int mark_ = error_messages;                                \
        fmi2Status status_ = (call);                               \
        expect_error(status_, mark_, (function), #call, __LINE__); \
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

static fmi2Component instantiate(const char *name)
{
    fmi2Component c = F.instantiate(name, fmi2CoSimulation, guid, "", &callbacks, fmi2False, fmi2False);
    if (!c) fail(__LINE__, "fmi2Instantiate(\"%s\") returned NULL", name);
    checks_passed++;
    return c;
}

/* setupExperiment(start 0, stop 10), enterInitializationMode, exitInitializationMode */
/* Into stepComplete; an FMU without inputs gets the seed of the schedule. */
static void bring_up_with(fmi2Component c, int schedule)
{
    EXPECT_OK(F.setupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, STOP_TIME));
    if (!has_input) {
        const fmi2Integer seed = 1 + schedule;
        EXPECT_OK(F.setInteger(c, &vr_input, 1, &seed));
    }
    EXPECT_OK(F.enterInitializationMode(c));
    EXPECT_OK(F.exitInitializationMode(c));
}

static void bring_up(fmi2Component c) { bring_up_with(c, 0); }

/* One communication step k: set the input, step, read the state output (finite). */
static double step(fmi2Component c, int schedule, int k)
{
    double u = input_at(schedule, k), y = NAN;
    if (has_input) EXPECT_OK(F.setReal(c, &vr_input, 1, &u));
    EXPECT_OK(F.doStep(c, communication_point(k), H, fmi2False));
    EXPECT_OK(F.getReal(c, &vr_output, 1, &y));
    CHECK(isfinite(y), "the state output is finite after a step");
    return y;
}

/* The state `state` of instance `from`, serialized and deserialized by instance `into`: a new state of it. */
static fmi2FMUstate through_bytes(fmi2Component from, fmi2FMUstate state, fmi2Component into)
{
    fmi2FMUstate made = NULL;
    size_t size = 0;
    fmi2Byte *bytes;
    EXPECT_OK(F.serializedFMUstateSize(from, state, &size));
    bytes = (fmi2Byte *)malloc(size);
    CHECK(bytes != NULL, "malloc for the serialized state");
    EXPECT_OK(F.serializeFMUstate(from, state, bytes, size));
    EXPECT_OK(F.deSerializeFMUstate(into, bytes, size, &made));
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
static void full_lifecycle(fmi2Component c, int schedule, trajectory *t)
{
    fmi2FMUstate saved = NULL, copy = NULL;
    fmi2Boolean terminated = fmi2False;
    fmi2Real last_time = -1.0, y_now = NAN;
    int k;

    memset(t, 0, sizeof *t);
    bring_up_with(c, schedule);
    for (k = 0; k < N_STEPS; k++) {
        t->y[k] = step(c, schedule, k);
        if (k + 1 == SAVE_AT) EXPECT_OK(F.getFMUstate(c, &saved));
    }
    CHECK(saved != NULL, "fmi2GetFMUstate gave a state");
    CHECK(memcmp(&t->y[0], &t->y[N_STEPS - 1], sizeof(double)) != 0, "the state output moves during the run");
    EXPECT_OK(F.getBooleanStatus(c, fmi2Terminated, &terminated));
    CHECK(terminated == fmi2True, "fmi2Terminated is true at stopTime");
    EXPECT_OK(F.getRealStatus(c, fmi2LastSuccessfulTime, &last_time));
    CHECK(magnitude(last_time - STOP_TIME) < 1e-9, "fmi2LastSuccessfulTime is stopTime after the run");

    /* Restore the state saved after SAVE_AT steps: the output is back, the continuation repeats. */
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_OK(F.getReal(c, &vr_output, 1, &y_now));
    EXPECT_SAME(&y_now, &t->y[SAVE_AT - 1], 1, "state output right after fmi2SetFMUstate");
    for (k = 0; k < N_CONT; k++) t->y_restored[k] = step(c, schedule, SAVE_AT + k);
    EXPECT_SAME(t->y_restored, &t->y[SAVE_AT], N_CONT, "continuation after fmi2SetFMUstate vs the original run");

    /* Serialize the saved state, deserialize it into a new state, set that, continue again. */
    copy = through_bytes(c, saved, c);
    EXPECT_OK(F.setFMUstate(c, copy));
    for (k = 0; k < N_CONT; k++) t->y_deserialized[k] = step(c, schedule, SAVE_AT + k);
    EXPECT_SAME(t->y_deserialized, t->y_restored, N_CONT,
                "continuation after a deserialized state vs after the original saved state");

    EXPECT_OK(F.freeFMUstate(c, &saved));
    CHECK(saved == NULL, "fmi2FreeFMUstate sets the state to NULL");
    EXPECT_OK(F.freeFMUstate(c, &copy));
    CHECK(copy == NULL, "fmi2FreeFMUstate sets the state to NULL");
    EXPECT_OK(F.terminate(c));
}

/* ---- the individual sections ---- */

static void read_start_values(void)
{
    fmi2Component c = instantiate("probe");
    EXPECT_OK(F.setupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, STOP_TIME));
    EXPECT_OK(F.enterInitializationMode(c));
    if (has_input) EXPECT_OK(F.getReal(c, &vr_input, 1, &input_base));
    EXPECT_OK(F.getReal(c, &vr_param, 1, &param_value));
    CHECK(isfinite(input_base) && isfinite(param_value), "start values are finite");
    F.freeInstance(c); /* freeing in initialization mode is allowed */
}

static void test_instantiate_refusals(void)
{
    fmi2Component c;
    int mark;
    section_name = "instantiate refusals";

    mark = error_messages;
    c = F.instantiate("wrong guid", fmi2CoSimulation, "{00000000-0000-0000-0000-000000000000}", "", &callbacks,
                      fmi2False, fmi2False);
    CHECK(c == NULL, "fmi2Instantiate with a wrong GUID returns NULL");
    CHECK(error_messages > mark && strstr(last_error, "fmi2Instantiate") != NULL,
          "fmi2Instantiate with a wrong GUID logs an error naming fmi2Instantiate");

    if (nx == 0) {
        mark = error_messages;
        c = F.instantiate("model exchange", fmi2ModelExchange, guid, "", &callbacks, fmi2False, fmi2False);
        CHECK(c == NULL, "fmi2Instantiate for Model Exchange of a Co-Simulation-only FMU returns NULL");
        CHECK(error_messages > mark && strstr(last_error, "fmi2Instantiate") != NULL,
              "fmi2Instantiate for Model Exchange of a Co-Simulation-only FMU logs an error naming it");
    }

    c = F.instantiate("no guid", fmi2CoSimulation, NULL, "", &callbacks, fmi2False, fmi2False);
    CHECK(c == NULL, "fmi2Instantiate with a NULL GUID returns NULL");
    c = F.instantiate(NULL, fmi2CoSimulation, guid, "", &callbacks, fmi2False, fmi2False);
    CHECK(c == NULL, "fmi2Instantiate with a NULL instance name returns NULL");
    c = F.instantiate("no callbacks", fmi2CoSimulation, guid, "", NULL, fmi2False, fmi2False);
    CHECK(c == NULL, "fmi2Instantiate with NULL callbacks returns NULL");
}

static void test_lifecycle_and_reset(trajectory *first)
{
    trajectory *again = (trajectory *)malloc(sizeof *again);
    fmi2Component c;
    CHECK(again != NULL, "malloc");

    section_name = "normal lifecycle";
    c = instantiate("lifecycle");
    full_lifecycle(c, 0, first);

    section_name = "reset and rerun";
    EXPECT_OK(F.reset(c));
    full_lifecycle(c, 0, again);
    EXPECT_SAME(again->y, first->y, N_STEPS, "trajectory after fmi2Reset vs the first run");
    EXPECT_SAME(again->y_restored, first->y_restored, N_CONT, "restored continuation after fmi2Reset");
    EXPECT_SAME(again->y_deserialized, first->y_deserialized, N_CONT, "deserialized continuation after fmi2Reset");
    F.freeInstance(c);

    section_name = "fresh instance";
    c = instantiate("fresh");
    full_lifecycle(c, 0, again);
    EXPECT_SAME(again->y, first->y, N_STEPS, "trajectory of a fresh instance vs the first run");
    F.freeInstance(c);
    free(again);
}

static void test_state_machine_errors(void)
{
    fmi2Component c = instantiate("state machine");
    double value = NAN, changed;
    section_name = "doStep before initialization";
    EXPECT_ERROR(F.doStep(c, 0.0, H, fmi2False), "fmi2DoStep");
    /* Now in the error state: the next call is refused, fmi2Reset continues. */
    EXPECT_ERROR(F.setupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, STOP_TIME), "fmi2SetupExperiment");
    EXPECT_OK(F.reset(c));
    EXPECT_OK(F.setupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, STOP_TIME));
    EXPECT_OK(F.enterInitializationMode(c));
    EXPECT_ERROR(F.doStep(c, 0.0, H, fmi2False), "fmi2DoStep"); /* in initialization mode */
    EXPECT_OK(F.reset(c));

    section_name = "fixed parameter after initialization";
    EXPECT_OK(F.setReal(c, &vr_param, 1, &param_value)); /* allowed before initialization */
    bring_up(c);
    changed = param_value != 0.0 ? param_value * 1.5 : 1.0;
    EXPECT_ERROR(F.setReal(c, &vr_param, 1, &changed), "fmi2SetReal");
    EXPECT_OK(F.getReal(c, &vr_param, 1, &value));
    EXPECT_SAME(&value, &param_value, 1, "a refused fmi2SetReal leaves the fixed parameter unchanged");
    EXPECT_OK(F.reset(c));

    section_name = "doStep after terminate";
    bring_up(c);
    EXPECT_OK(F.terminate(c));
    EXPECT_ERROR(F.doStep(c, 0.0, H, fmi2False), "fmi2DoStep"); /* after terminate */
    EXPECT_OK(F.reset(c));
    F.freeInstance(c);
}

static void test_step_arguments(void)
{
    fmi2Component c = instantiate("step arguments");
    int k;
    section_name = "doStep arguments";

    bring_up(c);
    EXPECT_ERROR(F.doStep(c, 0.0, 0.0, fmi2False), "fmi2DoStep"); /* h = 0 */
    EXPECT_OK(F.reset(c));
    bring_up(c);
    EXPECT_ERROR(F.doStep(c, 0.0, -1.0, fmi2False), "fmi2DoStep"); /* h = -1 */
    EXPECT_OK(F.reset(c));
    bring_up(c);
    EXPECT_ERROR(F.doStep(c, 0.0, NAN, fmi2False), "fmi2DoStep"); /* h = NaN */
    EXPECT_OK(F.reset(c));
    bring_up(c);
    EXPECT_ERROR(F.doStep(c, 0.0, INFINITY, fmi2False), "fmi2DoStep"); /* h = inf */
    EXPECT_OK(F.reset(c));
    bring_up(c);
    EXPECT_ERROR(F.doStep(c, 0.0, 2.0 * STOP_TIME, fmi2False), "fmi2DoStep"); /* past stopTime */
    EXPECT_OK(F.reset(c));

    /* currentCommunicationPoint not the FMU's time: ahead, behind, NaN. */
    bring_up(c);
    for (k = 0; k < 3; k++) (void)step(c, 0, k);
    EXPECT_ERROR(F.doStep(c, communication_point(3) + 0.5, H, fmi2False), "fmi2DoStep");
    EXPECT_OK(F.reset(c));
    bring_up(c);
    for (k = 0; k < 3; k++) (void)step(c, 0, k);
    EXPECT_ERROR(F.doStep(c, communication_point(2), H, fmi2False), "fmi2DoStep");
    EXPECT_OK(F.reset(c));
    bring_up(c);
    EXPECT_ERROR(F.doStep(c, NAN, H, fmi2False), "fmi2DoStep");
    EXPECT_OK(F.reset(c));

    /* After all these refusals and resets the instance still runs normally. */
    bring_up(c);
    for (k = 0; k < 5; k++) (void)step(c, 0, k);
    EXPECT_OK(F.terminate(c));
    F.freeInstance(c);
}

static void test_nan_input(const trajectory *first)
{
    fmi2Component c = instantiate("nan input");
    fmi2FMUstate saved = NULL;
    double before = NAN, after = NAN, nan_value = NAN, y;
    const int k0 = 20;
    int k;
    section_name = "NaN input";
    if (!has_input) {
        printf("sanitizer driver: no inputs, so no NaN input to refuse\n");
        F.freeInstance(c);
        return;
    }

    bring_up(c);
    for (k = 0; k < k0; k++) (void)step(c, 0, k);
    EXPECT_OK(F.getFMUstate(c, &saved));
    EXPECT_OK(F.getReal(c, &vr_output, 1, &before));
    CHECK(isfinite(before), "the state output is finite before the NaN input");
    EXPECT_ERROR(F.setReal(c, &vr_input, 1, &nan_value), "fmi2SetReal"); /* refused where it enters */
    EXPECT_ERROR(F.doStep(c, communication_point(k0), H, fmi2False), "fmi2DoStep");
    EXPECT_OK(F.getReal(c, &vr_output, 1, &after)); /* getters work in the error state */
    CHECK(isfinite(after), "the state output is still finite after the refused input");
    EXPECT_SAME(&after, &before, 1, "the state output keeps its previous value after the refused input");
    EXPECT_ERROR(F.doStep(c, communication_point(k0), H, fmi2False), "fmi2DoStep"); /* still in error */

    /* fmi2SetFMUstate leads out of the error state; the run then continues as if nothing happened. */
    EXPECT_OK(F.setFMUstate(c, saved));
    y = step(c, 0, k0);
    EXPECT_SAME(&y, &first->y[k0], 1, "the step after recovering with fmi2SetFMUstate vs the first run");
    EXPECT_OK(F.freeFMUstate(c, &saved));
    EXPECT_OK(F.terminate(c));
    F.freeInstance(c);
}

static void test_corrupted_serialization(void)
{
    fmi2Component c = instantiate("corrupted state");
    fmi2FMUstate saved = NULL, target = NULL, kept;
    fmi2Byte *bytes, *bad;
    size_t size = 0;
    int k;
    section_name = "corrupted serialized state";

    bring_up(c);
    for (k = 0; k < 7; k++) (void)step(c, 0, k);
    EXPECT_OK(F.getFMUstate(c, &saved));
    EXPECT_OK(F.serializedFMUstateSize(c, saved, &size));
    CHECK(size > 2, "the serialized state has a size");
    bytes = (fmi2Byte *)malloc(size);
    bad = (fmi2Byte *)malloc(size);
    CHECK(bytes != NULL && bad != NULL, "malloc");
    EXPECT_OK(F.serializeFMUstate(c, saved, bytes, size));

    /* One byte flipped in the middle (inside the data block). */
    memcpy(bad, bytes, size);
    bad[size / 2] = (fmi2Byte)(bad[size / 2] ^ 0x5a);
    EXPECT_ERROR(F.deSerializeFMUstate(c, bad, size, &target), "fmi2DeSerializeFMUstate");
    CHECK(target == NULL, "a refused fmi2DeSerializeFMUstate makes no state");
    EXPECT_OK(F.reset(c));

    /* Truncated by one byte, and by half. */
    EXPECT_ERROR(F.deSerializeFMUstate(c, bytes, size - 1, &target), "fmi2DeSerializeFMUstate");
    CHECK(target == NULL, "a refused fmi2DeSerializeFMUstate makes no state");
    EXPECT_OK(F.reset(c));
    EXPECT_ERROR(F.deSerializeFMUstate(c, bytes, size / 2, &target), "fmi2DeSerializeFMUstate");
    CHECK(target == NULL, "a refused fmi2DeSerializeFMUstate makes no state");
    EXPECT_OK(F.reset(c));

    /* A flipped byte in the header (magic) and in the trailing checksum. */
    memcpy(bad, bytes, size);
    bad[0] = (fmi2Byte)(bad[0] ^ 0x01);
    EXPECT_ERROR(F.deSerializeFMUstate(c, bad, size, &target), "fmi2DeSerializeFMUstate");
    EXPECT_OK(F.reset(c));
    memcpy(bad, bytes, size);
    bad[size - 1] = (fmi2Byte)(bad[size - 1] ^ 0x01);
    EXPECT_ERROR(F.deSerializeFMUstate(c, bad, size, &target), "fmi2DeSerializeFMUstate");
    CHECK(target == NULL, "a refused fmi2DeSerializeFMUstate makes no state");
    EXPECT_OK(F.reset(c));

    /* Serializing into a buffer that is too small is refused too. */
    EXPECT_ERROR(F.serializeFMUstate(c, saved, bad, size - 1), "fmi2SerializeFMUstate");
    EXPECT_OK(F.reset(c));

    /* The intact bytes still deserialize. FMUstate is an output only (FMI 2.0 section 2.1.8):
     * passing a live state makes a second one and leaves the first intact. */
    EXPECT_OK(F.deSerializeFMUstate(c, bytes, size, &target));
    CHECK(target != NULL, "fmi2DeSerializeFMUstate made a state");
    kept = target;
    EXPECT_OK(F.deSerializeFMUstate(c, bytes, size, &target));
    CHECK(target != NULL && target != kept, "fmi2DeSerializeFMUstate makes a new state each time");
    EXPECT_OK(F.setFMUstate(c, kept));
    EXPECT_OK(F.setFMUstate(c, target)); /* also leaves the instantiated state for stepComplete */
    (void)step(c, 0, 7);

    EXPECT_OK(F.freeFMUstate(c, &kept));
    EXPECT_OK(F.freeFMUstate(c, &target));
    EXPECT_OK(F.freeFMUstate(c, &saved));
    EXPECT_OK(F.terminate(c));
    F.freeInstance(c);
    free(bad);
    free(bytes);
}

/* Calls with a NULL pointer where an array or result is expected; each must give fmi2Error. */
static const char *null_call(int i, fmi2Component c, fmi2FMUstate state, fmi2Byte *bytes, size_t size,
                             fmi2Status *status)
{
    fmi2ValueReference vr = has_input ? vr_input : vr_output;
    fmi2Real real = 1.0;
    fmi2Integer integer = 1;
    fmi2Boolean boolean = fmi2True;
    fmi2String string = "x";
    fmi2FMUstate out = NULL;
    size_t n = 0;
    switch (i) {
    case 0: *status = F.getReal(c, NULL, 1, &real); return "fmi2GetReal";
    case 1: *status = F.getReal(c, &vr, 1, NULL); return "fmi2GetReal";
    case 2: *status = F.setReal(c, NULL, 1, &real); return "fmi2SetReal";
    case 3: *status = F.setReal(c, &vr, 1, NULL); return "fmi2SetReal";
    case 4: *status = F.getInteger(c, NULL, 1, &integer); return "fmi2GetInteger";
    case 5: *status = F.getInteger(c, &vr, 1, NULL); return "fmi2GetInteger";
    case 6: *status = F.setInteger(c, NULL, 1, &integer); return "fmi2SetInteger";
    case 7: *status = F.setInteger(c, &vr, 1, NULL); return "fmi2SetInteger";
    case 8: *status = F.getBoolean(c, NULL, 1, &boolean); return "fmi2GetBoolean";
    case 9: *status = F.getBoolean(c, &vr, 1, NULL); return "fmi2GetBoolean";
    case 10: *status = F.setBoolean(c, NULL, 1, &boolean); return "fmi2SetBoolean";
    case 11: *status = F.setBoolean(c, &vr, 1, NULL); return "fmi2SetBoolean";
    case 12: *status = F.getString(c, NULL, 1, &string); return "fmi2GetString";
    case 13: *status = F.getString(c, &vr, 1, NULL); return "fmi2GetString";
    case 14: *status = F.setString(c, NULL, 1, &string); return "fmi2SetString";
    case 15: *status = F.setString(c, &vr, 1, NULL); return "fmi2SetString";
    case 16: *status = F.getReal(c, NULL, 3, NULL); return "fmi2GetReal";
    case 17: *status = F.setReal(c, NULL, 3, NULL); return "fmi2SetReal";
    case 18: *status = F.setDebugLogging(c, fmi2True, 2, NULL); return "fmi2SetDebugLogging";
    case 19: *status = F.getFMUstate(c, NULL); return "fmi2GetFMUstate";
    case 20: *status = F.setFMUstate(c, NULL); return "fmi2SetFMUstate";
    case 21: *status = F.freeFMUstate(c, NULL); return "fmi2FreeFMUstate";
    case 22: *status = F.serializedFMUstateSize(c, NULL, &n); return "fmi2SerializedFMUstateSize";
    case 23: *status = F.serializedFMUstateSize(c, state, NULL); return "fmi2SerializedFMUstateSize";
    case 24: *status = F.serializeFMUstate(c, NULL, bytes, size); return "fmi2SerializeFMUstate";
    case 25: *status = F.serializeFMUstate(c, state, NULL, size); return "fmi2SerializeFMUstate";
    case 26: *status = F.deSerializeFMUstate(c, NULL, size, &out); return "fmi2DeSerializeFMUstate";
    case 27: *status = F.deSerializeFMUstate(c, bytes, size, NULL); return "fmi2DeSerializeFMUstate";
    case 28: *status = F.getRealStatus(c, fmi2LastSuccessfulTime, NULL); return "fmi2GetRealStatus";
    case 29: *status = F.getBooleanStatus(c, fmi2Terminated, NULL); return "fmi2GetBooleanStatus";
    default: return NULL;
    }
}

static void test_null_arguments(void)
{
    fmi2Component c = instantiate("null arguments");
    fmi2FMUstate state = NULL;
    fmi2Byte *bytes;
    fmi2Status status;
    fmi2Real real = 0.0;
    const char *function;
    size_t size = 0;
    int i, mark;
    section_name = "NULL arguments";

    bring_up(c);
    EXPECT_OK(F.getFMUstate(c, &state));
    EXPECT_OK(F.serializedFMUstateSize(c, state, &size));
    bytes = (fmi2Byte *)malloc(size);
    CHECK(bytes != NULL, "malloc");
    EXPECT_OK(F.serializeFMUstate(c, state, bytes, size));

    for (i = 0;; i++) {
        EXPECT_OK(F.reset(c));
        bring_up(c); /* each call from stepComplete, not from the error state of the previous one */
        mark = error_messages;
        status = fmi2OK;
        function = null_call(i, c, state, bytes, size, &status);
        if (!function) break;
        expect_error(status, mark, function, function, __LINE__);
    }

    /* nvr = 0 with NULL arrays is a legal empty call. */
    EXPECT_OK(F.getReal(c, NULL, 0, NULL));
    EXPECT_OK(F.setReal(c, NULL, 0, NULL));
    EXPECT_OK(F.getInteger(c, NULL, 0, NULL));
    EXPECT_OK(F.setBoolean(c, NULL, 0, NULL));

    /* A NULL instance is refused by every function, without a crash (there is no logger to call). */
    CHECK(F.doStep(NULL, 0.0, H, fmi2False) == fmi2Error, "fmi2DoStep(NULL) returns fmi2Error");
    CHECK(F.getReal(NULL, &vr_output, 1, &real) == fmi2Error, "fmi2GetReal(NULL instance) returns fmi2Error");
    CHECK(F.setupExperiment(NULL, fmi2False, 0.0, 0.0, fmi2True, STOP_TIME) == fmi2Error,
          "fmi2SetupExperiment(NULL) returns fmi2Error");
    CHECK(F.reset(NULL) == fmi2Error, "fmi2Reset(NULL) returns fmi2Error");
    CHECK(F.setFMUstate(NULL, state) == fmi2Error, "fmi2SetFMUstate(NULL instance) returns fmi2Error");
    F.freeInstance(NULL);
    checks_passed++;

    EXPECT_OK(F.freeFMUstate(c, &state));
    EXPECT_OK(F.terminate(c));
    F.freeInstance(c);
    free(bytes);
}

static void test_two_instances(const trajectory *first)
{
    static double solo[N_STEPS], ya[N_STEPS], yb[N_STEPS], cont[N_CONT];
    fmi2Component a, b;
    fmi2FMUstate saved_a = NULL, in_b = NULL;
    int k;
    section_name = "two instances";

    /* Schedule 1 alone, for reference. */
    a = instantiate("solo");
    bring_up_with(a, 1);
    for (k = 0; k < N_STEPS; k++) solo[k] = step(a, 1, k);
    EXPECT_OK(F.terminate(a));
    F.freeInstance(a);

    /* Both alive, stepped alternately with different inputs; b also traces every call. */
    a = instantiate("A");
    b = instantiate("B");
    EXPECT_OK(F.setDebugLogging(b, fmi2True, 0, NULL));
    bring_up(a);
    bring_up_with(b, 1);
    for (k = 0; k < N_STEPS; k++) {
        ya[k] = step(a, 0, k);
        yb[k] = step(b, 1, k);
        if (k + 1 == SAVE_AT) EXPECT_OK(F.getFMUstate(a, &saved_a));
    }
    EXPECT_SAME(ya, first->y, N_STEPS, "instance A next to B vs one instance alone");
    EXPECT_SAME(yb, solo, N_STEPS, "instance B next to A vs one instance alone");

    /* A state serialized by A restores in B and continues as A did. */
    in_b = through_bytes(a, saved_a, b);
    EXPECT_OK(F.setFMUstate(b, in_b));
    for (k = 0; k < N_CONT; k++) cont[k] = step(b, 0, SAVE_AT + k);
    EXPECT_SAME(cont, first->y_restored, N_CONT, "A's serialized state continued in B vs A's continuation");

    EXPECT_OK(F.freeFMUstate(a, &saved_a));
    EXPECT_OK(F.freeFMUstate(b, &in_b));
    EXPECT_OK(F.terminate(a));
    F.freeInstance(a);
    /* b lives on after a is freed. */
    (void)step(b, 0, SAVE_AT + N_CONT);
    EXPECT_OK(F.terminate(b));
    F.freeInstance(b);
}

/* ---- input derivatives: first-order hold of the input over the next step, part of the FMU state ---- */

/* Step k with the input and its slope towards the next step's value. */
static double slope_step(fmi2Component c, int k)
{
    const double u = input_at(0, k), slope = (input_at(0, k + 1) - u) / H;
    const fmi2Integer order = 1;
    double y = NAN;
    EXPECT_OK(F.setReal(c, &vr_input, 1, &u));
    EXPECT_OK(F.setRealInputDerivatives(c, &vr_input, 1, &order, &slope));
    EXPECT_OK(F.doStep(c, communication_point(k), H, fmi2False));
    EXPECT_OK(F.getReal(c, &vr_output, 1, &y));
    CHECK(isfinite(y), "the state output is finite after a step with an input derivative");
    return y;
}

static void test_input_derivatives(void)
{
    double run[N_CONT], again[N_CONT], slope = 1.0, nan_value = NAN, dy = NAN;
    fmi2Integer order = 1, second = 2;
    fmi2FMUstate saved = NULL, copy = NULL;
    fmi2Component c;
    int k;
    section_name = "input derivatives";
    if (!has_input || nx == 0) {
        c = instantiate("no input derivatives");
        bring_up(c);
        EXPECT_ERROR(F.setRealInputDerivatives(c, &vr_input, 1, &order, &slope), "fmi2SetRealInputDerivatives");
        F.freeInstance(c);
        return;
    }
    c = instantiate("input derivatives");
    bring_up(c);
    for (k = 0; k < SAVE_AT; k++) (void)step(c, 0, k);
    /* A derivative set but not yet used is part of the FMU state. */
    EXPECT_OK(F.setRealInputDerivatives(c, &vr_input, 1, &order, &slope));
    EXPECT_OK(F.getFMUstate(c, &saved));
    EXPECT_OK(F.doStep(c, communication_point(SAVE_AT), H, fmi2False));
    for (k = 1; k < N_CONT; k++) run[k] = slope_step(c, SAVE_AT + k);
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_OK(F.doStep(c, communication_point(SAVE_AT), H, fmi2False));
    for (k = 1; k < N_CONT; k++) again[k] = slope_step(c, SAVE_AT + k);
    EXPECT_SAME(&again[1], &run[1], N_CONT - 1, "steps with input derivatives after fmi2SetFMUstate");
    copy = through_bytes(c, saved, c);
    EXPECT_OK(F.setFMUstate(c, copy));
    EXPECT_OK(F.doStep(c, communication_point(SAVE_AT), H, fmi2False));
    for (k = 1; k < N_CONT; k++) again[k] = slope_step(c, SAVE_AT + k);
    EXPECT_SAME(&again[1], &run[1], N_CONT - 1, "steps with input derivatives after a deserialized state");

    EXPECT_OK(F.getRealOutputDerivatives(c, &vr_output, 1, &order, &dy));
    CHECK(isfinite(dy), "the derivative of the state output is finite");
    EXPECT_ERROR(F.setRealInputDerivatives(c, &vr_input, 1, &second, &slope), "fmi2SetRealInputDerivatives");
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_ERROR(F.setRealInputDerivatives(c, &vr_input, 1, &order, &nan_value), "fmi2SetRealInputDerivatives");
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_ERROR(F.setRealInputDerivatives(c, &vr_output, 1, &order, &slope), "fmi2SetRealInputDerivatives");
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_ERROR(F.getRealOutputDerivatives(c, &vr_output, 1, &second, &dy), "fmi2GetRealOutputDerivatives");
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_ERROR(F.setRealInputDerivatives(c, NULL, 1, &order, &slope), "fmi2SetRealInputDerivatives");
    EXPECT_OK(F.freeFMUstate(c, &saved));
    EXPECT_OK(F.freeFMUstate(c, &copy));
    F.freeInstance(c);
}

/* ---- Model Exchange: the driver is the solver (explicit Euler), FMI 2.0 section 3 ---- */

#define ME_H 0.01
#define ME_STEPS 300
#define ME_SAVE_AT 150

typedef struct {
    double x[ME_STEPS]; /* the first continuous state after each Euler step */
    double y[ME_STEPS]; /* the state output */
    int events;         /* step events the FMU asked for */
} me_trajectory;

static fmi2Component instantiate_me(const char *name)
{
    fmi2Component c = F.instantiate(name, fmi2ModelExchange, guid, "", &callbacks, fmi2False, fmi2False);
    if (!c) fail(__LINE__, "fmi2Instantiate(\"%s\", fmi2ModelExchange) returned NULL", name);
    checks_passed++;
    return c;
}

/* Event Mode: the event iteration, until the FMU needs no new discrete states; then Continuous-Time Mode. */
static void event_iteration(fmi2Component c)
{
    fmi2EventInfo info;
    int iterations = 0;
    do {
        EXPECT_OK(F.newDiscreteStates(c, &info));
        CHECK(info.terminateSimulation == fmi2False && info.nominalsOfContinuousStatesChanged == fmi2False &&
                  info.nextEventTimeDefined == fmi2False,
              "fmi2NewDiscreteStates asks for no termination, new nominals or time event");
        CHECK(++iterations < 100, "the event iteration ends");
    } while (info.newDiscreteStatesNeeded);
    EXPECT_OK(F.enterContinuousTimeMode(c));
}

static void bring_up_me(fmi2Component c)
{
    EXPECT_OK(F.setupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, STOP_TIME));
    EXPECT_OK(F.enterInitializationMode(c));
    EXPECT_OK(F.exitInitializationMode(c));
    event_iteration(c);
}

/* One Euler step k from t = k ME_H: the derivatives (twice, bitwise the same), the new state (set and read
 * back bitwise), the input of the schedule, and the step event the FMU may ask for. */
static void me_step(fmi2Component c, int k, me_trajectory *t, double *x, double *dx, double *again)
{
    double u = input_at(0, k), y = NAN;
    fmi2Boolean enter_event = fmi2False, terminate = fmi2True;
    size_t i;
    EXPECT_OK(F.setTime(c, (double)k * ME_H));
    if (has_input) EXPECT_OK(F.setReal(c, &vr_input, 1, &u));
    EXPECT_OK(F.getContinuousStates(c, x, nx));
    EXPECT_OK(F.getDerivatives(c, dx, nx));
    EXPECT_OK(F.getDerivatives(c, again, nx));
    EXPECT_SAME(again, dx, nx, "fmi2GetDerivatives called twice at one state");
    for (i = 0; i < nx; i++) x[i] += ME_H * dx[i];
    EXPECT_OK(F.setTime(c, (double)(k + 1) * ME_H));
    EXPECT_OK(F.setContinuousStates(c, x, nx));
    EXPECT_OK(F.getContinuousStates(c, again, nx));
    EXPECT_SAME(again, x, nx, "fmi2GetContinuousStates after fmi2SetContinuousStates");
    EXPECT_OK(F.completedIntegratorStep(c, fmi2True, &enter_event, &terminate));
    CHECK(terminate == fmi2False, "fmi2CompletedIntegratorStep asks for no termination");
    if (enter_event) {
        t->events++;
        EXPECT_OK(F.enterEventMode(c));
        event_iteration(c);
        EXPECT_OK(F.getContinuousStates(c, x, nx));
    }
    EXPECT_OK(F.getReal(c, &vr_output, 1, &y));
    CHECK(isfinite(y), "the state output is finite after an Euler step");
    t->x[k] = x[0];
    t->y[k] = y;
}

static void test_model_exchange(void)
{
    me_trajectory *run = (me_trajectory *)calloc(1, sizeof *run), *again = (me_trajectory *)calloc(1, sizeof *again);
    double *x = (double *)calloc(nx + 1, sizeof(double)), *dx = (double *)calloc(nx + 1, sizeof(double));
    double *work = (double *)calloc(nx + 1, sizeof(double)), nan_value = NAN;
    fmi2FMUstate saved = NULL, copy = NULL, refused = NULL;
    fmi2EventInfo info;
    fmi2Boolean flag = fmi2False;
    fmi2Component c, cs;
    fmi2Byte *bytes;
    size_t size = 0, i;
    int k;
    if (nx == 0) {
        printf("sanitizer driver: Co-Simulation only, no Model Exchange to drive\n");
        free(run), free(again), free(x), free(dx), free(work);
        return;
    }
    CHECK(run && again && x && dx && work, "calloc");

    section_name = "Model Exchange lifecycle";
    c = instantiate_me("model exchange");
    EXPECT_OK(F.getNominalsOfContinuousStates(c, work, nx));
    for (i = 0; i < nx; i++) CHECK(work[i] == 1.0, "the nominal of every continuous state is 1");
    bring_up_me(c);
    EXPECT_OK(F.getEventIndicators(c, NULL, 0));
    for (k = 0; k < ME_STEPS; k++) {
        me_step(c, k, run, x, dx, work);
        if (k + 1 == ME_SAVE_AT) EXPECT_OK(F.getFMUstate(c, &saved));
    }
    CHECK(memcmp(&run->y[0], &run->y[ME_STEPS - 1], sizeof(double)) != 0, "the state output moves");

    section_name = "Model Exchange FMU state";
    EXPECT_OK(F.setFMUstate(c, saved));
    for (k = ME_SAVE_AT; k < ME_STEPS; k++) me_step(c, k, again, x, dx, work);
    EXPECT_SAME(&again->x[ME_SAVE_AT], &run->x[ME_SAVE_AT], ME_STEPS - ME_SAVE_AT,
                "continuation after fmi2SetFMUstate");
    EXPECT_SAME(&again->y[ME_SAVE_AT], &run->y[ME_SAVE_AT], ME_STEPS - ME_SAVE_AT, "its output");
    EXPECT_OK(F.serializedFMUstateSize(c, saved, &size));
    bytes = (fmi2Byte *)malloc(size);
    CHECK(bytes != NULL, "malloc");
    EXPECT_OK(F.serializeFMUstate(c, saved, bytes, size));
    EXPECT_OK(F.deSerializeFMUstate(c, bytes, size, &copy));
    EXPECT_OK(F.setFMUstate(c, copy));
    for (k = ME_SAVE_AT; k < ME_STEPS; k++) me_step(c, k, again, x, dx, work);
    EXPECT_SAME(&again->y[ME_SAVE_AT], &run->y[ME_SAVE_AT], ME_STEPS - ME_SAVE_AT,
                "continuation after a deserialized state");

    section_name = "Model Exchange refusals";
    /* A Co-Simulation instance refuses a Model Exchange state and the Model Exchange functions. */
    cs = instantiate("co-simulation");
    EXPECT_ERROR(F.deSerializeFMUstate(cs, bytes, size, &refused), "fmi2DeSerializeFMUstate");
    EXPECT_OK(F.reset(cs));
    EXPECT_ERROR(F.getDerivatives(cs, dx, nx), "fmi2GetDerivatives");
    F.freeInstance(cs);
    free(bytes);
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_ERROR(F.getContinuousStates(c, x, nx - 1), "fmi2GetContinuousStates");
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_ERROR(F.getDerivatives(c, NULL, nx), "fmi2GetDerivatives");
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_ERROR(F.getEventIndicators(c, x, 1), "fmi2GetEventIndicators");
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_OK(F.getContinuousStates(c, x, nx));
    x[nx - 1] = nan_value;
    EXPECT_ERROR(F.setContinuousStates(c, x, nx), "fmi2SetContinuousStates");
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_ERROR(F.doStep(c, 0.0, H, fmi2False), "fmi2DoStep");
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_ERROR(F.newDiscreteStates(c, &info), "fmi2NewDiscreteStates"); /* in Continuous-Time Mode */
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_ERROR(F.getBooleanStatus(c, fmi2Terminated, &flag), "fmi2GetBooleanStatus");
    EXPECT_OK(F.setFMUstate(c, saved));
    EXPECT_OK(F.getContinuousStates(c, x, nx));
    EXPECT_OK(F.enterEventMode(c));
    EXPECT_ERROR(F.setContinuousStates(c, x, nx), "fmi2SetContinuousStates"); /* in Event Mode */
    EXPECT_OK(F.reset(c));
    EXPECT_ERROR(F.completedIntegratorStep(c, fmi2True, &flag, &flag), "fmi2CompletedIntegratorStep");
    EXPECT_OK(F.reset(c));

    section_name = "Model Exchange after a reset";
    bring_up_me(c);
    for (k = 0; k < ME_SAVE_AT; k++) me_step(c, k, again, x, dx, work);
    EXPECT_SAME(again->y, run->y, ME_SAVE_AT, "the run after fmi2Reset vs the first run");
    EXPECT_OK(F.terminate(c));
    EXPECT_OK(F.getDerivatives(c, dx, nx)); /* allowed after termination */
    EXPECT_OK(F.freeFMUstate(c, &saved));
    EXPECT_OK(F.freeFMUstate(c, &copy));
    F.freeInstance(c);
    free(run), free(again), free(x), free(dx), free(work);
}

static int parse_vr(const char *text, fmi2ValueReference *vr)
{
    char *end;
    unsigned long v = strtoul(text, &end, 10);
    if (!*text || *end || v > 0xffffffffUL) return 0;
    *vr = (fmi2ValueReference)v;
    return 1;
}

int main(int argc, char **argv)
{
    void *library;
    trajectory *first;

    fmi2ValueReference states = 0;
    has_input = argc > 4 && strncmp(argv[4], "seed=", 5) != 0;
    if (argc != 7 || !parse_vr(argv[3], &vr_param) || !parse_vr(argv[4] + (has_input ? 0 : 5), &vr_input) ||
        !parse_vr(argv[5], &vr_output) || strncmp(argv[6], "nx=", 3) != 0 || !parse_vr(argv[6] + 3, &states)) {
        fprintf(stderr, "usage: %s <path-to-.so> <guid> <vr_fixed_parameter> <vr_input>|seed=<vr> <vr_state_output> "
                "nx=<continuous states>\n", argc > 0 ? argv[0] : "fmi_sanitizer_driver");
        return 2;
    }
    nx = states;
    guid = argv[2];
    library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!library) fail(__LINE__, "dlopen(%s): %s", argv[1], dlerror());
    {
        const char *missing = fmi2_api_load(library, &F);
        if (missing) fail(__LINE__, "dlsym(%s): %s", missing, dlerror());
    }
    CHECK(strcmp(F.getVersion(), fmi2Version) == 0, "fmi2GetVersion is \"2.0\"");
    CHECK(strcmp(F.getTypesPlatform(), fmi2TypesPlatform) == 0, "fmi2GetTypesPlatform is \"default\"");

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
    test_input_derivatives();
    test_model_exchange();
    free(first);

    /* The library stays loaded: LeakSanitizer runs at exit and symbolizes leaks only in modules
     * still mapped. */
    printf("sanitizer driver: %lu checks passed\n", checks_passed);
    return 0;
}
