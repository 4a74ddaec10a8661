/* A seeded, reproducible fuzzer of the FMI 2.0 or FMI 3.0 API (Co-Simulation and Model Exchange) of one vesselfmu
 * FMU binary built with AddressSanitizer and UBSan (tests/fmi/test_fuzzer.py builds it and runs it on every FMU,
 * both standards). It tells the standard by the binary's symbols and makes every call through fmi_standard.h, so
 * that each scenario and oracle below is written once: the FMI 2.0 names stand for the FMI 3.0 function that
 * does the same (fmi2GetReal for fmi3GetFloat64, fmi2SetupExperiment for the experiment that
 * fmi3EnterInitializationMode takes, fmi2LastSuccessfulTime for fmi3DoStep's lastSuccessfulTime). FMI 3.0
 * instances are made with loggingOn = fmi3True, as its errors are logged only then.
 *
 *     fmi_fuzzer <binary.so> <variables.txt> [--seed N] [--seconds S] [--threads T] [--instances N]
 *                [--hang-seconds S] [--scenario NAME] [--replay SEED:CASE] [--trace]
 *
 * <variables.txt> describes the FMU as its modelDescription.xml does, one fact a line:
 *     guid {...}
 *     default_step 0.05
 *     start_time 0
 *     variable <vr> <R|I|B> <causality> <variability> <initial> <min> <max> <start> <name>
 *     model_exchange <number of continuous states>      (0, or absent: Co-Simulation only)
 *     state <vr>          a continuous state of Model Exchange, in the order of the state vector
 *     derivative <vr>     the variable der(x) of a continuous state
 *     array <vr> <n>      FMI 3.0: the variable of <vr> is an array of n elements (<vr> its first's)
 *
 * The run is a series of cases. Case k of seed s runs from its own random stream, derived from (s, k)
 * alone, so `--replay s:k` repeats it call for call (with --trace, printing every call). Each of
 * --threads threads runs its own cases on its own instances (FMI 2.0 allows instances in different
 * threads), until --seconds have passed. A case is one of these scenarios:
 *   sequence     random legal and illegal call sequences on one to three instances, with bad values
 *                (NaN, Inf, huge, denormal, out of range, wrong types and value references, NULL arrays)
 *   corrupt      a serialized state with bytes flipped, or NaN/Inf/huge values written into a field,
 *                checksum recomputed (FNV-1a, as the layer writes it), or damaged in its header
 *   round_trip   states taken in every instance state, also with settings the layer refuses only when
 *                initialization ends, serialized and deserialized in the same and another instance
 *   foreign      one instance handed the FMU state of another
 *   extreme_time start times from -1e300 to 1e300, step sizes from the smallest denormal to DBL_MAX
 *   settings     solver settings and model parameters far from their defaults, then default steps
 *   many         up to --instances instances at once, stepped in turn, compared with one run alone
 *   model_exchange  random legal and illegal call sequences of the Model Exchange state machine (event
 *                and continuous-time mode, times, states of the right and the wrong length, NaN states,
 *                step events, FMU states), stepped by an Euler solver of the fuzzer's own
 *   quiet        FMI 3.0: a sequence on instances made with loggingOn = fmi3False (in FMI 2.0, a sequence)
 *
 * In every scenario, FMI 3.0 also gets arrays as a whole (nValues the element count), with a wrong nValues,
 * and by the value reference of an element other than the first (refused), and the functions no vesselfmu FMU
 * provides and the types no variable has (Float32 ... UInt64, String, Binary, Clock: refused).
 *
 * Oracles (each violation is a finding, printed with its reproducer and the last calls of its case):
 *   - no sanitizer report, no crash (the sanitizer's death callback prints the cases that were running);
 *   - no hang: a call still running after --hang-seconds of wall time ends the run; a call that takes
 *     more than a second of its thread's CPU time is a finding (a DoStep of the default step must never);
 *   - every status is OK, Warning, Discard or Error; a call the state machine or its
 *     arguments forbid returns Error; Error comes with a logged line that names the function,
 *     and OK with none;
 *   - a call that returns OK never leaves NaN or Inf in an output (after initialization every
 *     output; before it, the outputs the FMU calculates);
 *   - what the layer serialized it deserializes again, in the same and in another instance, and the
 *     restored instance reads back the values it had;
 *   - fmi2LastSuccessfulTime is t + h, later than t, after a DoStep(t, h) that returned OK;
 *   - Model Exchange: fmi2GetDerivatives gives the same bits twice at one state, finite when OK;
 *     fmi2GetContinuousStates gives back what fmi2SetContinuousStates set; nominals are positive;
 *   - an FMU state is refused by an instance that did not make it;
 *   - FMI 3.0: an instance made with loggingOn = fmi3False, and not given fmi3SetDebugLogging, never calls
 *     logMessage (FMI 3.0 section 2.3.1);
 *   - instances do not disturb one another.
 *
 * Output: a block per finding, "FINDING <n> [<oracle>] ...", then the last line
 * "fuzzer: <cases> cases, <calls> calls, <findings> findings in <seconds> s". Exit status 0 when
 * nothing was found, 1 with findings, 2 on a usage or setup error. */
#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <sanitizer/common_interface_defs.h>

#include "fmi_standard.h"

/* ---- what the fuzzer knows of the serialized state (fmu_src/shared/fmu_instance.c): header, clock, checksum ---- */

#define SERIAL_HEADER 96u   /* magic[16] | version u32 | byte order u32 | token[64] | block size u64 */
#define CLOCK_TIME 0u       /* offsets in the block: the clock header comes first */
#define CLOCK_STOP 8u
#define CLOCK_LAST_SUCCESSFUL 16u
#define CLOCK_NEXT_STEP 24u
#define CLOCK_STOP_DEFINED 32u
#define CLOCK_TERMINATED 36u
#define CLOCK_PHASE 40u
#define CLOCK_INITIALIZED 44u
#define CLOCK_SIZE 48u

/* The instance states of FMI 2.0 sections 3.2.3 and 4.2.4, as the layer numbers them in its clock. */
enum {
    INSTANTIATED = 1, INITIALIZATION = 2, STEP_COMPLETE = 4, TERMINATED = 8, ERROR_STATE = 16, EVENT_MODE = 32,
    CONTINUOUS_TIME = 64, UNKNOWN = 0
};
#define RUNNING (STEP_COMPLETE | EVENT_MODE | CONTINUOUS_TIME) /* after initialization, before termination */

#define SLOW_CALL_SECONDS 1.0 /* of the calling thread's CPU time */
#define MAX_CASE_INSTANCES 3
#define MAX_STATES 6
#define TRACE_LINES 40
#define TRACE_WIDTH 240
#define PRINTED_PER_ORACLE 3

/* ---- the FMU's variables ---- */

enum { PARAMETER, INPUT, OUTPUT, LOCAL };

typedef struct {
    char name[96];
    unsigned vr;
    char type; /* 'R', 'I' or 'B' */
    int causality;
    int exact; /* initial="exact": a start value that may be set before initialization ends */
    double min, max, start;
    long offset; /* byte offset in the serialized state, -1 where not found */
    int state;      /* a continuous state of Model Exchange */
    int derivative; /* der(x) of one: computed when read */
    size_t count;   /* its values: an FMI 3.0 array's elements (named by the first's value reference), else 1 */
} variable;

typedef struct {
    char guid[128];
    double default_step, start_time;
    variable *v;
    size_t n;
    unsigned *reals; /* every Real, in table order */
    size_t n_reals;
    const variable **real_value; /* the variable of each value the Reals take, n_real_values of them */
    size_t n_real_values;
    unsigned *outputs; /* every Real output */
    size_t n_outputs;
    const variable **output_value; /* the variable of each value the outputs take */
    size_t n_output_values;
    size_t *inputs, n_inputs;         /* indices of the Real inputs */
    size_t *parameters, n_parameters; /* indices of the Real and Integer parameters */
    long seed, solver, max_step, rtol, atol; /* indices of these parameters, or -1 */
    unsigned unknown_vr;   /* a value reference no variable has */
    size_t state_size;               /* of a serialized state */
    size_t nx;                       /* continuous states of Model Exchange; 0: Co-Simulation only */
} model;

static model M;
static const fmi_standard *S; /* the standard of the binary: its calls and their names */
static const char *program_path = "fmi_fuzzer", *binary_path, *variables_path;
static double hang_seconds = 120.0;
static int only_scenario = -1; /* --scenario: every case runs this one */

/* ---- a random stream per case (splitmix64) ---- */

typedef struct {
    uint64_t s;
} rng;

static uint64_t next_random(rng *r)
{
    uint64_t z = (r->s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static unsigned below(rng *r, unsigned n) { return (unsigned)(next_random(r) % n); }
static double uniform(rng *r) { return (double)(next_random(r) >> 11) * 0x1.0p-53; }
static int chance(rng *r, double p) { return uniform(r) < p; }

static uint64_t case_seed(uint64_t seed, unsigned long index)
{
    rng r;
    r.s = seed ^ (0xd1b54a32d192ed03ull * (uint64_t)(index + 1));
    return next_random(&r);
}

/* ---- time ---- */

static double seconds_of(clockid_t clock)
{
    struct timespec t;
    clock_gettime(clock, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double wall_now(void) { return seconds_of(CLOCK_MONOTONIC); }

/* ---- workers: a thread each, with its logger, trace and the call in progress ---- */

typedef struct {
    int id;
    pthread_t thread;
    clockid_t cpu_clock;
    fmi_host host; /* its log lines come to logger() */
    uint64_t seed;
    unsigned long case_index;
    const char *scenario;
    int echo; /* print every call as it is made (--trace) */
    /* the logger's view */
    int errors;
    unsigned long lines; /* every line logged */
    int quiet;           /* the case's instances have logging off: the FMU must log nothing at all (FMI 3.0) */
    char last_error[1024];
    /* the last calls of the running case, a ring; and the call in progress, for the watchdog */
    pthread_mutex_t lock;
    char trace[TRACE_LINES][TRACE_WIDTH];
    unsigned long calls_in_case;
    int in_call;
    double call_wall, call_cpu;
    int slow_reported;
    /* totals */
    unsigned long cases, calls;
    int abandoned; /* a case left instances unfreed on purpose, after a finding that corrupts them */
} worker;

static worker *workers;
static int n_workers;
static pthread_mutex_t print_lock = PTHREAD_MUTEX_INITIALIZER;

/* Findings, counted by oracle; the first few of each are printed in full. */
typedef struct {
    char oracle[64];
    unsigned long count;
} finding_kind;

static finding_kind finding_kinds[64];
static int n_finding_kinds;
static unsigned long total_findings;

static void print_reproducer(const worker *w)
{
    printf("  reproducer: %s %s %s%s%s --replay %llu:%lu --trace\n", program_path, binary_path, variables_path,
           only_scenario >= 0 ? " --scenario " : "", only_scenario >= 0 ? w->scenario : "",
           (unsigned long long)w->seed, w->case_index);
}

static void print_trace(const worker *w)
{
    unsigned long first = w->calls_in_case > TRACE_LINES ? w->calls_in_case - TRACE_LINES : 0, k;
    fprintf(stdout, "  calls of the case (%s%lu):\n", first ? "the last of " : "", w->calls_in_case);
    for (k = first; k < w->calls_in_case; k++) fprintf(stdout, "    %s\n", w->trace[k % TRACE_LINES]);
}

/* Called with w->lock held (the trace is stable). */
static void report_locked(worker *w, const char *oracle, const char *message)
{
    int i, print;
    pthread_mutex_lock(&print_lock);
    for (i = 0; i < n_finding_kinds && strcmp(finding_kinds[i].oracle, oracle) != 0; i++) continue;
    if (i == n_finding_kinds && n_finding_kinds < (int)(sizeof finding_kinds / sizeof finding_kinds[0])) {
        snprintf(finding_kinds[i].oracle, sizeof finding_kinds[i].oracle, "%s", oracle);
        finding_kinds[i].count = 0;
        n_finding_kinds++;
    }
    print = i < n_finding_kinds && finding_kinds[i].count++ < PRINTED_PER_ORACLE;
    total_findings++;
    if (print) {
        fprintf(stdout, "FINDING %lu [%s] case %llu:%lu (%s, thread %d): %s\n", total_findings, oracle,
                (unsigned long long)w->seed, w->case_index, w->scenario, w->id, message);
        print_reproducer(w);
        print_trace(w);
        fflush(stdout);
    }
    pthread_mutex_unlock(&print_lock);
}

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void finding(worker *w, const char *oracle, const char *format, ...)
{
    char message[1024];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    pthread_mutex_lock(&w->lock);
    report_locked(w, oracle, message);
    pthread_mutex_unlock(&w->lock);
}

static void logger(void *environment, fmi_status status, const char *text)
{
    worker *w = (worker *)environment;
    w->lines++;
    if (status == FMI_ERROR || status == FMI_FATAL) {
        w->errors++;
        snprintf(w->last_error, sizeof w->last_error, "%s", text);
    }
    if (w->echo) printf("      log %s: %s\n", fmi_status_name(S, status), text);
}

/* ---- one FMI call: traced, timed, and judged ---- */

enum { MUST_OK, MUST_FAIL, EITHER };

typedef struct {
    worker *w;
    const char *function;
    int errors_before;
    unsigned long lines_before;
    unsigned long line;
} call;

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static void begin(worker *w, call *k, const char *function, const char *format, ...)
{
    char arguments[TRACE_WIDTH];
    va_list args;
    va_start(args, format);
    vsnprintf(arguments, sizeof arguments, format, args);
    va_end(args);
    k->w = w;
    k->function = function;
    k->errors_before = w->errors;
    k->lines_before = w->lines;
    pthread_mutex_lock(&w->lock);
    k->line = w->calls_in_case++;
    if (snprintf(w->trace[k->line % TRACE_LINES], TRACE_WIDTH, "%s(%s)", function, arguments) < 0)
        w->trace[k->line % TRACE_LINES][0] = '\0';
    if (w->echo) printf("    %s\n", w->trace[k->line % TRACE_LINES]);
    w->in_call = 1;
    w->slow_reported = 0;
    w->call_wall = wall_now();
    w->call_cpu = seconds_of(CLOCK_THREAD_CPUTIME_ID);
    pthread_mutex_unlock(&w->lock);
    w->calls++;
}

static void append_to_line(worker *w, unsigned long line, const char *text)
{
    char *l = w->trace[line % TRACE_LINES];
    size_t used = strlen(l);
    if (used + 1 < TRACE_WIDTH) snprintf(l + used, TRACE_WIDTH - used, "%s", text);
}

/* The end of a call whose result is not a status (instantiation, fmi2FreeInstance, fmi3FreeInstance). */
static double end_untimed(call *k, const char *result)
{
    worker *w = k->w;
    double cpu;
    pthread_mutex_lock(&w->lock);
    w->in_call = 0;
    cpu = seconds_of(CLOCK_THREAD_CPUTIME_ID) - w->call_cpu;
    append_to_line(w, k->line, result);
    if (w->echo) printf("     %s\n", result);
    if (cpu > SLOW_CALL_SECONDS && !w->slow_reported) {
        char message[256];
        snprintf(message, sizeof message, "%s took %.2f s of CPU time (more than %.1f s)", k->function, cpu,
                 SLOW_CALL_SECONDS);
        report_locked(w, "slow call", message);
    }
    pthread_mutex_unlock(&w->lock);
    return cpu;
}

static int is_status(fmi_status s) { return s == FMI_OK || s == FMI_WARNING || s == FMI_DISCARD || s == FMI_ERROR; }

static fmi_status end(call *k, fmi_status status, int expectation)
{
    worker *w = k->w;
    char result[64];
    snprintf(result, sizeof result, " -> %s", fmi_status_name(S, status));
    end_untimed(k, result);
    if (!is_status(status)) {
        finding(w, "bad status", "%s returned %s (%d)", k->function, fmi_status_name(S, status), (int)status);
        return status;
    }
    if (w->quiet) {
        if (w->lines != k->lines_before)
            finding(w, "logged with logging off", "%s called logMessage (\"%s\"), but the instance was made with "
                    "loggingOn = fmi3False and fmi3SetDebugLogging was not called", k->function, w->last_error);
    } else if (status == FMI_ERROR) {
        if (w->errors == k->errors_before)
            finding(w, "silent error", "%s returned %s without logging an error", k->function,
                    fmi_status_name(S, status));
        else if (!strstr(w->last_error, k->function))
            finding(w, "error names another function", "%s returned %s; its log line \"%s\" does not name it",
                    k->function, fmi_status_name(S, status), w->last_error);
    } else if (w->errors != k->errors_before) {
        finding(w, "error logged on success", "%s returned %s but logged the error \"%s\"", k->function,
                fmi_status_name(S, status), w->last_error);
    }
    if (expectation == MUST_FAIL && status != FMI_ERROR)
        finding(w, "forbidden call accepted", "%s returned %s where the standard asks for %s", k->function,
                fmi_status_name(S, status), fmi_status_name(S, FMI_ERROR));
    if (expectation == MUST_OK && status != FMI_OK)
        finding(w, "legal call refused", "%s returned %s (log: \"%s\")", k->function, fmi_status_name(S, status),
                w->errors != k->errors_before ? w->last_error : "");
    return status;
}

/* ---- the fuzzer's model of each instance and of the FMU states it made ---- */

typedef struct {
    void *s;
    int phase, initialized, stop_defined;
    double time, stop;
    double *values; /* every Real as read right after the state was taken, or NULL */
} state_record;

typedef struct {
    void *c;
    char label;
    int me; /* instantiated for Model Exchange */
    int phase;
    int initialized; /* left fmi2ExitInitializationMode since the last reset: every output is computed */
    int stop_defined;
    double time, stop;
    /* FMI 3.0: the experiment the next fmi3EnterInitializationMode starts, as setup() chose it */
    int experiment_stop_defined;
    double experiment_start, experiment_stop;
    state_record states[MAX_STATES];
    int n_states;
} instance;

typedef struct {
    worker *w;
    rng r;
    instance inst[MAX_CASE_INSTANCES];
    int n;
    int abandon; /* stop now and leave the instances be: a finding has corrupted them */
    char next_label;
} fuzz_case;

static const char *phase_name(int p)
{
    switch (p) {
    case INSTANTIATED: return "instantiated";
    case INITIALIZATION: return "initializationMode";
    case STEP_COMPLETE: return "stepComplete";
    case TERMINATED: return "terminated";
    case ERROR_STATE: return "error";
    case EVENT_MODE: return "eventMode";
    case CONTINUOUS_TIME: return "continuousTimeMode";
    default: return "unknown";
    }
}

static int known_phase(int p)
{
    return p == INSTANTIATED || p == INITIALIZATION || p == STEP_COMPLETE || p == TERMINATED || p == ERROR_STATE ||
           p == EVENT_MODE || p == CONTINUOUS_TIME;
}

/* What a call whose phase rule is `allowed` may return in the instance's state. */
static int in_phase(const instance *in, int allowed)
{
    if (in->phase == UNKNOWN) return EITHER;
    return (in->phase & allowed) ? EITHER : MUST_FAIL;
}

static void after(instance *in, fmi_status status)
{
    if (status == FMI_ERROR) in->phase = ERROR_STATE;
}

static const variable *find(unsigned vr)
{
    size_t i;
    for (i = 0; i < M.n; i++)
        if (M.v[i].vr == vr) return &M.v[i];
    return NULL;
}

static int settable(const variable *v, int phase)
{
    if (phase & (INSTANTIATED | INITIALIZATION)) return v->exact || v->causality == INPUT;
    if (phase & (STEP_COMPLETE | EVENT_MODE)) return v->causality == INPUT;
    /* Continuous-Time Mode: the continuous inputs and the continuous states (FMI 2.0 section 3.2.3) */
    if (phase & CONTINUOUS_TIME) return v->type == 'R' && (v->causality == INPUT || v->state);
    return 0;
}

static void free_record(state_record *r)
{
    free(r->values);
    r->values = NULL;
}

static void drop_state(instance *in, int k)
{
    free_record(&in->states[k]);
    in->states[k] = in->states[--in->n_states];
}

/* ---- values ---- */

static double clamp(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

/* A value a user could mean: near the start value, inside the declared range. */
static double plausible(rng *r, const variable *v)
{
    const double spread = 0.2 * (fabs(v->start) + 1.0);
    return clamp(v->start + spread * (2.0 * uniform(r) - 1.0), v->min, v->max);
}

static double bad_real(rng *r, const variable *v)
{
    switch (below(r, 22)) {
    case 0: return NAN;
    case 1: return copysign(NAN, -1.0);
    case 2: return INFINITY;
    case 3: return -INFINITY;
    case 4: return DBL_MAX;
    case 5: return -DBL_MAX;
    case 6: return 1e300;
    case 7: return -1e300;
    case 8: return ldexp(1.0, -1074); /* the smallest denormal */
    case 9: return -ldexp(1.0, -1074);
    case 10: return 1e-310;
    case 11: return DBL_MIN;
    case 12: return 0.0;
    case 13: return -0.0;
    case 14: return isfinite(v->min) ? nextafter(v->min, -INFINITY) : -1e12;
    case 15: return isfinite(v->max) ? nextafter(v->max, INFINITY) : 1e12;
    case 16: return isfinite(v->min) ? v->min : -1e6;
    case 17: return isfinite(v->max) ? v->max : 1e6;
    case 18: return -v->start;
    case 19: return v->start * 1e6;
    case 20: return v->start * 1e-6;
    default: return ldexp(2.0 * uniform(r) - 1.0, (int)below(r, 2000) - 1000);
    }
}

static double any_real(rng *r, const variable *v, double p_bad)
{
    return chance(r, p_bad) ? bad_real(r, v) : plausible(r, v);
}

static int any_integer(rng *r, const variable *v)
{
    const double lo = isfinite(v->min) ? v->min : -1000.0, hi = isfinite(v->max) ? v->max : 1000.0;
    switch (below(r, 10)) {
    case 0: return INT_MIN;
    case 1: return INT_MAX;
    case 2: return -1;
    case 3: return 0;
    case 4: return lo > INT_MIN ? (int)lo - 1 : INT_MIN;
    case 5: return hi < INT_MAX ? (int)hi + 1 : INT_MAX;
    default: return (int)clamp(floor(lo + (hi - lo + 1.0) * uniform(r)), lo, hi);
    }
}

/* ---- the serialized state ---- */

static uint64_t fnv1a(const unsigned char *data, size_t size)
{
    uint64_t h = 14695981039346656037ull;
    size_t i;
    for (i = 0; i < size; i++) {
        h ^= data[i];
        h *= 1099511628211ull;
    }
    return h;
}

static void write_checksum(unsigned char *bytes, size_t size)
{
    const uint64_t h = fnv1a(bytes, size - 8);
    memcpy(bytes + size - 8, &h, 8);
}

static double read_double(const unsigned char *bytes, size_t offset)
{
    double x;
    memcpy(&x, bytes + offset, sizeof x);
    return x;
}

static int read_int(const unsigned char *bytes, size_t offset)
{
    int x;
    memcpy(&x, bytes + offset, sizeof x);
    return x;
}

/* ---- the calls, each with what the standard and the layer let it return ---- */

static worker *W(fuzz_case *fc) { return fc->w; }

/* A Co-Simulation instance, or (me = 1) a Model Exchange one. */
static int instantiate_as(fuzz_case *fc, instance *in, int me)
{
    call k;
    void *c;
    char name[32];
    snprintf(name, sizeof name, "%c", fc->next_label);
    /* FMI 3.0 logs nothing with loggingOn = fmi3False, not even an error: on, but for the quiet cases */
    const int logging_on = S->version == 3 && !W(fc)->quiet;
    const char *function = S->name[me ? FMI_INSTANTIATE_MODEL_EXCHANGE : FMI_INSTANTIATE_CO_SIMULATION];
    snprintf(name, sizeof name, "%c", fc->next_label);
    begin(W(fc), &k, function, "\"%s\", %s, logging %s", name, me ? "Model Exchange" : "Co-Simulation",
          logging_on ? "on" : "off");
    c = S->instantiate(&W(fc)->host, name, me, M.guid, logging_on);
    end_untimed(&k, c ? " -> an instance" : " -> NULL");
    if (!c) {
        finding(W(fc), "legal call refused", "%s returned NULL for a valid instantiation token", function);
        return 0;
    }
    memset(in, 0, sizeof *in);
    in->c = c;
    in->me = me;
    in->label = fc->next_label;
    fc->next_label = fc->next_label == 'Z' ? 'a' : fc->next_label == 'z' ? 'A' : (char)(fc->next_label + 1);
    in->phase = INSTANTIATED;
    return 1;
}

static void release(fuzz_case *fc, instance *in)
{
    call k;
    int s;
    begin(W(fc), &k, S->name[FMI_FREE_INSTANCE], "%c", in->label);
    S->free_instance(in->c);
    end_untimed(&k, "");
    for (s = 0; s < in->n_states; s++) free_record(&in->states[s]);
    in->n_states = 0;
    in->c = NULL;
}

static int instantiate(fuzz_case *fc, instance *in) { return instantiate_as(fc, in, 0); }

static instance *add_instance_as(fuzz_case *fc, int me)
{
    if (fc->n >= MAX_CASE_INSTANCES || !instantiate_as(fc, &fc->inst[fc->n], me)) return NULL;
    return &fc->inst[fc->n++];
}

static instance *add_instance(fuzz_case *fc) { return add_instance_as(fc, 0); }

static void free_instance(fuzz_case *fc, int i)
{
    release(fc, &fc->inst[i]);
    fc->inst[i] = fc->inst[--fc->n];
}

/* The experiment: fmi2SetupExperiment; in FMI 3.0 the arguments of the next fmi3EnterInitializationMode. */
static fmi_status setup(fuzz_case *fc, instance *in, double start, int stop_defined, double stop)
{
    call k;
    fmi_status s;
    int expectation = in_phase(in, INSTANTIATED);
    if (!S->setup_experiment) {
        in->experiment_start = start;
        in->experiment_stop_defined = stop_defined;
        in->experiment_stop = stop;
        return FMI_OK;
    }
    begin(W(fc), &k, S->name[FMI_SETUP_EXPERIMENT], "%c, start %.17g, stop %s%.17g", in->label, start,
          stop_defined ? "" : "(undefined) ", stop);
    s = end(&k, S->setup_experiment(in->c, start, stop_defined, stop), expectation);
    after(in, s);
    if (s == FMI_OK) {
        in->time = start;
        in->stop_defined = stop_defined;
        in->stop = stop_defined ? stop : 0.0;
    }
    return s;
}

/* A call that only moves the instance from one state to the next (`allowed`: the states it may be made in,
 * 0 for all of them). Every such function of the API has this type. */
typedef fmi_status phase_change(void *);

static fmi_status change_phase(fuzz_case *fc, instance *in, const char *function, phase_change *f, int allowed,
                               int to)
{
    call k;
    fmi_status s;
    const int expectation = allowed ? in_phase(in, allowed) : MUST_OK;
    begin(W(fc), &k, function, "%c", in->label);
    s = end(&k, f(in->c), expectation);
    after(in, s);
    if (s == FMI_OK) in->phase = to;
    return s;
}

static fmi_status enter_initialization(fuzz_case *fc, instance *in)
{
    call k;
    fmi_status s;
    const int expectation = in_phase(in, INSTANTIATED);
    if (S->setup_experiment)
        begin(W(fc), &k, S->name[FMI_ENTER_INITIALIZATION], "%c", in->label);
    else
        begin(W(fc), &k, S->name[FMI_ENTER_INITIALIZATION], "%c, start %.17g, stop %s%.17g", in->label,
              in->experiment_start, in->experiment_stop_defined ? "" : "(undefined) ", in->experiment_stop);
    s = end(&k, S->enter_initialization(in->c, in->experiment_start, in->experiment_stop_defined,
                                        in->experiment_stop), expectation);
    after(in, s);
    if (s != FMI_OK) return s;
    in->phase = INITIALIZATION;
    if (!S->setup_experiment) {
        in->time = in->experiment_start;
        in->stop_defined = in->experiment_stop_defined;
        in->stop = in->experiment_stop_defined ? in->experiment_stop : 0.0;
    }
    return s;
}

static void check_outputs(fuzz_case *fc, instance *in, const char *after_what);

static fmi_status exit_initialization(fuzz_case *fc, instance *in)
{
    const fmi_status s = change_phase(fc, in, S->name[FMI_EXIT_INITIALIZATION], S->exit_initialization,
                                      INITIALIZATION, in->me ? EVENT_MODE : STEP_COMPLETE);
    if (s == FMI_OK) {
        in->initialized = 1;
        check_outputs(fc, in, S->name[FMI_EXIT_INITIALIZATION]);
    }
    return s;
}

static fmi_status terminate(fuzz_case *fc, instance *in)
{
    return change_phase(fc, in, S->name[FMI_TERMINATE], S->terminate, RUNNING, TERMINATED);
}

static fmi_status reset(fuzz_case *fc, instance *in)
{
    const fmi_status s = change_phase(fc, in, S->name[FMI_RESET], S->reset, 0, INSTANTIATED);
    if (s == FMI_OK) {
        in->initialized = 0;
        in->time = 0.0;
        in->stop_defined = 0;
        in->stop = 0.0;
        in->experiment_start = in->experiment_stop = 0.0;
        in->experiment_stop_defined = 0;
    }
    return s;
}

/* Reads every Real output; each one read with OK must be finite. */
static void check_outputs(fuzz_case *fc, instance *in, const char *after_what)
{
    double *y;
    call k;
    fmi_status s;
    size_t i;
    int expectation;
    if (M.n_outputs == 0 || !(in->phase & (INITIALIZATION | RUNNING | TERMINATED | ERROR_STATE))) return;
    /* Pure reads after initialization; in Initialization Mode a read computes the outputs, which may fail, and
     * so in Model Exchange at the states and inputs the master set. Before initialization has ended (also in
     * the error state it may end in) a state holds its start value as set, judged only at
     * ExitInitializationMode, which the FMU refuses to read out when it is not finite. */
    expectation = in->phase == INITIALIZATION || in->me || !in->initialized ? EITHER : MUST_OK;
    y = (double *)malloc(M.n_output_values * sizeof(double));
    if (!y) return;
    begin(W(fc), &k, S->name[FMI_GET_REAL], "%c, the %lu outputs", in->label, (unsigned long)M.n_outputs);
    s = end(&k, S->get_real(in->c, M.outputs, M.n_outputs, y, M.n_output_values), expectation);
    after(in, s);
    if (s == FMI_OK)
        for (i = 0; i < M.n_output_values; i++) {
            const variable *v = M.output_value[i];
            if (!isfinite(y[i])) {
                finding(W(fc), "non-finite output", "output %s = %g read with OK (instance %c, %s, after %s)",
                        v->name, y[i], in->label, phase_name(in->phase), after_what);
                break;
            }
        }
    free(y);
}

static fmi_status do_step(fuzz_case *fc, instance *in, double t, double h)
{
    call k;
    fmi_status s;
    double last = NAN;
    int expectation = in_phase(in, STEP_COMPLETE);
    const double tolerance = 1e-6 * (1.0 + fabs(in->time));
    if (expectation == EITHER && in->phase != UNKNOWN) {
        if (!(h > 0.0) || !isfinite(h) || !isfinite(t) || !(fabs(t - in->time) <= tolerance)) expectation = MUST_FAIL;
        else if (in->stop_defined && t + h > in->stop + 1e-9 * (1.0 + fabs(in->stop))) expectation = MUST_FAIL;
    }
    begin(W(fc), &k, S->name[FMI_DO_STEP], "%c, %.17g, %.17g", in->label, t, h);
    s = end(&k, S->do_step(in->c, t, h, &last), expectation);
    after(in, s);
    if (s != FMI_OK) return s;
    if (S->get_last_successful_time) {
        begin(W(fc), &k, S->name[FMI_GET_REAL_STATUS], "%c, fmi2LastSuccessfulTime", in->label);
        s = end(&k, S->get_last_successful_time(in->c, &last), MUST_OK);
        after(in, s);
    }
    if (s == FMI_OK && !(last == t + h && last > t))
        finding(W(fc), "time stands still",
                "%s(%.17g, %.17g) returned OK, but the last successful time is %.17g (t + h = %.17g)",
                S->name[FMI_DO_STEP], t, h, last, t + h);
    in->time = t + h;
    check_outputs(fc, in, S->name[FMI_DO_STEP]);
    return FMI_OK;
}

/* The Real outputs into y, read as a step left them (1 if they could be). */
static int read_outputs(fuzz_case *fc, instance *in, double *y)
{
    call k;
    fmi_status s;
    begin(W(fc), &k, S->name[FMI_GET_REAL], "%c, the %lu outputs", in->label, (unsigned long)M.n_outputs);
    s = end(&k, S->get_real(in->c, M.outputs, M.n_outputs, y, M.n_output_values), MUST_OK);
    after(in, s);
    return s == FMI_OK;
}

/* Every Real value, as it reads now (NULL if it cannot be read in this state). */
static double *read_all_reals(fuzz_case *fc, instance *in)
{
    double *values;
    call k;
    fmi_status s;
    if (!(in->phase & (RUNNING | TERMINATED | ERROR_STATE))) return NULL;
    values = (double *)malloc((M.n_real_values + 1) * sizeof(double));
    if (!values) return NULL;
    begin(W(fc), &k, S->name[FMI_GET_REAL], "%c, all %lu Reals", in->label, (unsigned long)M.n_reals);
    s = end(&k, S->get_real(in->c, M.reals, M.n_reals, values, M.n_real_values),
            in->me || !in->initialized ? EITHER : MUST_OK); /* as check_outputs says */
    after(in, s);
    if (s != FMI_OK) {
        free(values);
        return NULL;
    }
    return values;
}

static state_record *get_state(fuzz_case *fc, instance *in, int reuse)
{
    call k;
    fmi_status s;
    state_record *r;
    void *state;
    int slot;
    if (reuse && in->n_states > 0) {
        slot = (int)below(&fc->r, (unsigned)in->n_states);
    } else {
        if (in->n_states >= MAX_STATES) return NULL;
        slot = in->n_states;
    }
    state = slot < in->n_states ? in->states[slot].s : NULL;
    begin(W(fc), &k, S->name[FMI_GET_STATE], "%c, %s", in->label, state ? "its own state again" : "&NULL");
    s = end(&k, S->get_state(in->c, &state), EITHER);
    after(in, s);
    if (s != FMI_OK) return NULL;
    if (slot == in->n_states) {
        in->n_states++;
        in->states[slot].values = NULL;
    }
    r = &in->states[slot];
    free_record(r);
    r->s = state;
    r->phase = in->phase;
    r->initialized = in->initialized;
    r->time = in->time;
    r->stop_defined = in->stop_defined;
    r->stop = in->stop;
    r->values = read_all_reals(fc, in);
    return r;
}

/* Restoring a state brings back the values the instance had when it was taken. */
static void set_state(fuzz_case *fc, instance *in, int slot)
{
    call k;
    fmi_status s;
    const state_record *r = &in->states[slot];
    begin(W(fc), &k, S->name[FMI_SET_STATE], "%c, its state %d", in->label, slot);
    s = end(&k, S->set_state(in->c, r->s), MUST_OK);
    after(in, s);
    if (s != FMI_OK) return;
    in->phase = r->phase;
    in->initialized = r->initialized;
    in->time = r->time;
    in->stop_defined = r->stop_defined;
    in->stop = r->stop;
    if (r->values) {
        double *now = read_all_reals(fc, in);
        size_t i;
        if (now && memcmp(now, r->values, M.n_real_values * sizeof(double)) != 0) {
            for (i = 0; i < M.n_real_values && memcmp(&now[i], &r->values[i], sizeof(double)) == 0; i++) continue;
            finding(W(fc), "restored state differs", "after %s %s (value %lu of the Reals) reads %a, it read %a when "
                    "taken", S->name[FMI_SET_STATE], M.real_value[i]->name, (unsigned long)i, now[i], r->values[i]);
        }
        free(now);
    }
    check_outputs(fc, in, S->name[FMI_SET_STATE]);
}

static void free_state(fuzz_case *fc, instance *in, int slot)
{
    call k;
    fmi_status s;
    void *state = in->states[slot].s;
    begin(W(fc), &k, S->name[FMI_FREE_STATE], "%c, its state %d", in->label, slot);
    s = end(&k, S->free_state(in->c, &state), MUST_OK);
    after(in, s);
    if (s == FMI_OK) {
        if (state != NULL)
            finding(W(fc), "legal call refused", "%s left the pointer non-NULL", S->name[FMI_FREE_STATE]);
        drop_state(in, slot);
    }
}

/* The serialized bytes of a state of `in` (NULL when refused). */
static unsigned char *serialize(fuzz_case *fc, instance *in, int slot)
{
    call k;
    fmi_status s;
    size_t size = 0;
    unsigned char *bytes;
    begin(W(fc), &k, S->name[FMI_SERIALIZED_SIZE], "%c, its state %d", in->label, slot);
    s = end(&k, S->serialized_size(in->c, in->states[slot].s, &size), MUST_OK);
    after(in, s);
    if (s != FMI_OK) return NULL;
    if (size != M.state_size) {
        finding(W(fc), "legal call refused", "%s gave %lu bytes, earlier %lu", S->name[FMI_SERIALIZED_SIZE],
                (unsigned long)size, (unsigned long)M.state_size);
        return NULL;
    }
    bytes = (unsigned char *)malloc(size);
    if (!bytes) return NULL;
    begin(W(fc), &k, S->name[FMI_SERIALIZE], "%c, its state %d, %lu bytes", in->label, slot, (unsigned long)size);
    s = end(&k, S->serialize(in->c, in->states[slot].s, bytes, size), MUST_OK);
    after(in, s);
    if (s != FMI_OK) {
        free(bytes);
        return NULL;
    }
    return bytes;
}

/* Deserializes bytes into a new state of `in`, described by `r` (its values may be NULL). With
 * expectation READ_BACK the bytes are what the layer serialized: refusing them is a finding of its own. */
enum { READ_BACK = EITHER + 1 };

static state_record *deserialize(fuzz_case *fc, instance *in, const unsigned char *bytes, size_t size,
                                 const state_record *r, int expectation, const char *what)
{
    call k;
    fmi_status s;
    void *state = NULL;
    state_record described = *r, *made;
    /* `r` may be a record of `in`, which making room below can move or free: keep a copy. */
    described.values = NULL;
    if (r->values && (described.values = (double *)malloc(M.n_real_values * sizeof(double))) != NULL)
        memcpy(described.values, r->values, M.n_real_values * sizeof(double));
    if (in->n_states >= MAX_STATES) free_state(fc, in, 0);
    begin(W(fc), &k, S->name[FMI_DESERIALIZE], "%c, %s, %lu bytes", in->label, what, (unsigned long)size);
    s = end(&k, S->deserialize(in->c, bytes, size, &state),
            expectation == READ_BACK ? EITHER : expectation);
    after(in, s);
    if (s != FMI_OK && expectation == READ_BACK)
        finding(W(fc), "serialized state not read back",
                "%s refused the bytes %s wrote for a state taken in %s (log: \"%s\")", S->name[FMI_DESERIALIZE],
                S->name[FMI_SERIALIZE], phase_name(described.phase), W(fc)->last_error);
    if (s != FMI_OK) {
        if (state != NULL) finding(W(fc), "state made on refusal", "a refused deserialization made a state");
        free(described.values);
        return NULL;
    }
    if (in->n_states >= MAX_STATES) { /* the oldest could not be freed: keep its record, forget the new one's */
        free(described.values);
        return NULL;
    }
    made = &in->states[in->n_states++];
    *made = described;
    made->s = state;
    return made;
}

/* ---- setting and getting values ---- */

/* A variable to set in this state: mostly one the state lets be set, sometimes any. */
static const variable *pick_variable(fuzz_case *fc, const instance *in, char type)
{
    size_t i, tries;
    for (tries = 0; tries < 50; tries++) {
        const variable *v = &M.v[below(&fc->r, (unsigned)M.n)];
        if (v->type != type && chance(&fc->r, 0.9)) continue;
        if (!settable(v, in->phase) && chance(&fc->r, 0.9)) continue;
        return v;
    }
    for (i = 0; i < M.n; i++)
        if (M.v[i].type == type) return &M.v[i];
    return &M.v[0];
}

static void describe_values(char *text, size_t size, const unsigned *vr, const double *value,
                            const int *integer, size_t n)
{
    size_t i, used = 0;
    text[0] = '\0';
    for (i = 0; i < n && used + 1 < size; i++) {
        const variable *v = find(vr[i]);
        int written = integer ? snprintf(text + used, size - used, "%s%u %s = %d", i ? ", " : "", (unsigned)vr[i],
                                         v ? v->name : "(unknown)", integer[i])
                              : snprintf(text + used, size - used, "%s%u %s = %.17g", i ? ", " : "",
                                         (unsigned)vr[i], v ? v->name : "(unknown)", value[i]);
        if (written < 0) break;
        used += (size_t)written;
    }
}

/* The expectation of a Set call of `type` on these references in the instance's state. */
static int set_expectation(const instance *in, const unsigned *vr, size_t n, char type)
{
    size_t i;
    int expectation = in_phase(in, INSTANTIATED | INITIALIZATION | RUNNING);
    if (expectation != EITHER || in->phase == UNKNOWN) return expectation;
    for (i = 0; i < n; i++) {
        const variable *v = find(vr[i]);
        if (!v || v->type != type || !settable(v, in->phase)) return MUST_FAIL;
    }
    return EITHER;
}

/* How many values the references take: an array its elements (FMI 3.0), anything else one. */
static size_t values_of(const unsigned *vr, size_t n)
{
    size_t i, total = 0;
    for (i = 0; i < n; i++) {
        const variable *v = find(vr[i]);
        total += v ? v->count : 1;
    }
    return total;
}

/* A variable's value reference, now and then one no variable has or (FMI 3.0) an array's element other than
 * its first, which FMI 3.0 does not name: both refused. */
static unsigned some_reference(fuzz_case *fc, const variable *v, double p_unknown)
{
    if (chance(&fc->r, p_unknown)) return M.unknown_vr;
    if (v->count > 1 && chance(&fc->r, 0.05)) return v->vr + 1 + below(&fc->r, (unsigned)(v->count - 1));
    return v->vr;
}

/* The nValues of an FMI 3.0 call: mostly the right one; FMI 2.0 has none. */
static size_t some_value_count(fuzz_case *fc, size_t right)
{
    if (!S->arrays || chance(&fc->r, 0.95)) return right;
    return chance(&fc->r, 0.5) || right == 0 ? right + 1 : right - 1;
}

static const char *type_call(char type, int set)
{
    if (type == 'I') return S->name[set ? FMI_SET_INTEGER : FMI_GET_INTEGER];
    if (type == 'B') return S->name[set ? FMI_SET_BOOLEAN : FMI_GET_BOOLEAN];
    return S->name[set ? FMI_SET_REAL : FMI_GET_REAL];
}

/* A Set call of one to three variables of `type` (Real, Integer or Boolean), mostly ones the state lets be set;
 * an array takes all its elements. No vesselfmu FMU has a Boolean: every Boolean reference is refused. */
static void set_values(fuzz_case *fc, instance *in, char type, double p_bad)
{
    const variable *picked[3];
    unsigned vr[3];
    double *real;
    int *integer;
    char text[TRACE_WIDTH];
    size_t n = 1 + below(&fc->r, 3), i, j, total, n_values, v_index = 0;
    call k;
    fmi_status s;
    int expectation;
    for (i = 0; i < n; i++) {
        picked[i] = pick_variable(fc, in, type);
        vr[i] = some_reference(fc, picked[i], 0.03);
    }
    total = values_of(vr, n);
    n_values = some_value_count(fc, total);
    real = (double *)calloc(total + 2, sizeof(double));
    integer = (int *)calloc(total + 2, sizeof(int));
    if (!real || !integer) goto done;
    for (i = 0; i < n; i++) {
        const variable *v = find(vr[i]);
        for (j = 0; j < (v ? v->count : 1); j++, v_index++) {
            real[v_index] = any_real(&fc->r, picked[i], p_bad);
            integer[v_index] = type == 'B' ? (int)below(&fc->r, 3) : any_integer(&fc->r, picked[i]);
        }
    }
    expectation = set_expectation(in, vr, n, type);
    if (n_values != total && in->phase != UNKNOWN) expectation = MUST_FAIL;
    describe_values(text, sizeof text, vr, real, type == 'R' ? NULL : integer, n);
    begin(W(fc), &k, type_call(type, 1), "%c, %s%s", in->label, text, n_values != total ? ", a wrong nValues" : "");
    if (type == 'I') s = S->set_integer(in->c, vr, n, integer, n_values);
    else if (type == 'B') s = S->set_boolean(in->c, vr, n, integer, n_values);
    else s = S->set_real(in->c, vr, n, real, n_values);
    s = end(&k, s, expectation);
    after(in, s);
done:
    free(real);
    free(integer);
}

static void get_values(fuzz_case *fc, instance *in)
{
    const variable *v = &M.v[below(&fc->r, (unsigned)M.n)];
    const unsigned vr = some_reference(fc, v, 0.05);
    const variable *found = find(vr);
    const size_t right = found ? found->count : 1, n_values = some_value_count(fc, right);
    const int before = S->reads_when_instantiated ? INSTANTIATED | INITIALIZATION : INITIALIZATION;
    int expectation = in_phase(in, before | RUNNING | TERMINATED | ERROR_STATE);
    const char type = "RIB"[below(&fc->r, 3)];
    double *real = (double *)calloc(right + 2, sizeof(double));
    int *integer = (int *)calloc(right + 2, sizeof(int));
    size_t i;
    call k;
    fmi_status s;
    if (!real || !integer) goto done;
    if (expectation == EITHER && in->phase != UNKNOWN) {
        if (!found || found->type != type || n_values != right) expectation = MUST_FAIL;
        /* A derivative is computed when read, at a state where the model may not give one, and so are
         * Model Exchange's outputs at the states and inputs the master set; before initialization has ended an
         * output or local may hold a start value not yet judged, which is refused when it is not finite. */
        else if (!(in->phase & before) && !found->derivative && !in->me &&
                 (in->initialized || (found->causality != OUTPUT && found->causality != LOCAL)))
            expectation = MUST_OK;
    }
    begin(W(fc), &k, type_call(type, 0), "%c, %u %s%s", in->label, (unsigned)vr, found ? found->name : "(unknown)",
          n_values != right ? ", a wrong nValues" : "");
    if (type == 'R') s = S->get_real(in->c, &vr, 1, real, n_values);
    else if (type == 'I') s = S->get_integer(in->c, &vr, 1, integer, n_values);
    else s = S->get_boolean(in->c, &vr, 1, integer, n_values);
    s = end(&k, s, expectation);
    after(in, s);
    for (i = 0; s == FMI_OK && type == 'R' && found && (found->causality == OUTPUT || found->derivative) &&
                i < right; i++)
        if (!isfinite(real[i])) {
            finding(W(fc), "non-finite output", "%s = %g (element %lu) read with OK (instance %c, %s)", found->name,
                    real[i], (unsigned long)i, in->label, phase_name(in->phase));
            break;
        }
done:
    free(real);
    free(integer);
}

/* Calls with a NULL array or result where the count says there is one: each must be refused. */
static void null_arguments(fuzz_case *fc, instance *in)
{
    const unsigned vr[2] = {M.v[0].vr, M.v[0].vr};
    const size_t count = M.v[0].count;
    double real = 0.0;
    size_t size = 0;
    void *none = NULL;
    const unsigned which = below(&fc->r, S->get_last_successful_time ? 12 : 11);
    call k;
    fmi_status s;
    static const fmi_call calls[] = {FMI_GET_REAL, FMI_GET_REAL, FMI_SET_REAL, FMI_SET_REAL, FMI_GET_INTEGER,
                                     FMI_SET_INTEGER, FMI_SET_DEBUG_LOGGING, FMI_GET_STATE, FMI_SET_STATE,
                                     FMI_SERIALIZED_SIZE, FMI_DESERIALIZE, FMI_GET_REAL_STATUS};
    begin(W(fc), &k, S->name[calls[which]], "%c, a NULL argument (variant %u)", in->label, which);
    switch (which) {
    case 0: s = S->get_real(in->c, NULL, 1, &real, 1); break;
    case 1: s = S->get_real(in->c, vr, 1, NULL, count); break;
    case 2: s = S->set_real(in->c, NULL, 1, &real, 1); break;
    case 3: s = S->set_real(in->c, vr, 1, NULL, count); break;
    case 4: s = S->get_integer(in->c, vr, 2, NULL, 2 * count); break;
    case 5: s = S->set_integer(in->c, NULL, 2, NULL, 2); break;
    case 6: s = S->set_debug_logging(in->c, 1, 2, NULL); break;
    case 7: s = S->get_state(in->c, NULL); break;
    case 8: s = S->set_state(in->c, NULL); break;
    case 9: s = S->serialized_size(in->c, NULL, &size); break;
    case 10: s = S->deserialize(in->c, NULL, M.state_size, &none); break;
    default: s = S->get_last_successful_time(in->c, NULL); break;
    }
    s = end(&k, s, MUST_FAIL);
    after(in, s);
}

/* FMI 3.0 turns error messages off with the category logStatusError (or all categories): the fuzzer keeps them
 * on, as its oracles read them; the quiet cases test logging off. */
static void debug_logging(fuzz_case *fc, instance *in)
{
    static const char *const names[] = {"logStatusError", "logStatusWarning", "logCalls", "logEverything", ""};
    const char *chosen[2];
    size_t n = below(&fc->r, 3), i;
    const int on = (int)below(&fc->r, 2);
    const int keep_errors = S->version == 3 && !on;
    call k;
    fmi_status s;
    if (keep_errors && n == 0) n = 1;
    for (i = 0; i < n; i++) chosen[i] = names[(keep_errors ? 1 : 0) + below(&fc->r, keep_errors ? 4 : 5)];
    begin(W(fc), &k, S->name[FMI_SET_DEBUG_LOGGING], "%c, %s, %lu categories%s%s", in->label, on ? "on" : "off",
          (unsigned long)n, n ? ": " : "", n ? chosen[0] : "");
    s = end(&k, S->set_debug_logging(in->c, on, n, chosen), EITHER);
    after(in, s);
}

static void status_query(fuzz_case *fc, instance *in)
{
    const int expectation = in_phase(in, STEP_COMPLETE | TERMINATED);
    size_t which;
    int kind;
    call k;
    fmi_status s;
    if (S->n_status_queries == 0) return;
    which = below(&fc->r, (unsigned)S->n_status_queries);
    kind = (int)below(&fc->r, 4);
    begin(W(fc), &k, S->status_queries[which], "%c, kind %d", in->label, kind);
    s = end(&k, S->query_status(which, in->c, kind), expectation);
    after(in, s);
}

/* Capabilities no vesselfmu FMU declares, and the types no variable has: each call is refused. */
static void unprovided(fuzz_case *fc, instance *in)
{
    const size_t which = below(&fc->r, (unsigned)S->n_unprovided);
    const variable *v = &M.v[below(&fc->r, (unsigned)M.n)];
    call k;
    fmi_status s;
    begin(W(fc), &k, S->unprovided[which], "%c, %u %s", in->label, (unsigned)v->vr, v->name);
    s = end(&k, S->call_unprovided(which, in->c, v->vr), MUST_FAIL);
    after(in, s);
}

/* The derivatives of inputs (first-order hold over the next step; FMI 2.0 only) and of the Real outputs:
 * order 1 of a model integrated by a solver (which has Model Exchange too); any other order, variable or value,
 * and every such call of a generator, is refused. */
static void input_or_output_derivative(fuzz_case *fc, instance *in)
{
    const int input = S->set_input_derivatives && chance(&fc->r, 0.6);
    const variable *v = input && M.n_inputs && chance(&fc->r, 0.8) ? &M.v[M.inputs[below(&fc->r, (unsigned)M.n_inputs)]]
                                                                  : &M.v[below(&fc->r, (unsigned)M.n)];
    const int order = chance(&fc->r, 0.85) ? 1 : (int)below(&fc->r, 4) - 1;
    double value = chance(&fc->r, 0.9) ? 0.1 * (fabs(v->start) + 1.0) * (2.0 * uniform(&fc->r) - 1.0)
                                       : bad_real(&fc->r, v);
    const int fine = M.nx > 0 && order == 1 && v->type == 'R';
    call k;
    fmi_status s;
    int expectation;
    if (input) {
        expectation = in_phase(in, INSTANTIATED | INITIALIZATION | STEP_COMPLETE);
        if (expectation == EITHER && in->phase != UNKNOWN)
            expectation = fine && v->causality == INPUT && isfinite(value) ? MUST_OK : MUST_FAIL;
        begin(W(fc), &k, S->name[FMI_SET_INPUT_DERIVATIVES], "%c, %u %s, order %d, %.17g", in->label,
              (unsigned)v->vr, v->name, order, value);
        s = end(&k, S->set_input_derivatives(in->c, &v->vr, 1, &order, &value), expectation);
    } else {
        /* computed at the current state, where the model may have none: either, but finite when OK */
        expectation = in_phase(in, INITIALIZATION | STEP_COMPLETE | TERMINATED | ERROR_STATE);
        if (expectation == EITHER && in->phase != UNKNOWN && !(fine && v->causality == OUTPUT))
            expectation = MUST_FAIL;
        begin(W(fc), &k, S->name[FMI_GET_OUTPUT_DERIVATIVES], "%c, %u %s, order %d", in->label, (unsigned)v->vr,
              v->name, order);
        s = end(&k, S->get_output_derivatives(in->c, &v->vr, 1, &order, &value, 1), expectation);
        if (s == FMI_OK && !isfinite(value))
            finding(W(fc), "non-finite output", "the derivative of output %s = %g read with OK", v->name, value);
    }
    after(in, s);
}

/* An instantiation with something wrong: NULL, and (where there is a logger) a line naming the function. */
static void bad_instantiation(fuzz_case *fc)
{
    const size_t which = below(&fc->r, (unsigned)S->n_bad_instantiations);
    const fmi_bad_instantiation *bad = &S->bad_instantiations[which];
    const char *function = S->name[FMI_INSTANTIATE_CO_SIMULATION];
    const int legal = bad->legal_for_model_exchange && M.nx > 0;
    void *c;
    call k;
    const int errors = W(fc)->errors;
    begin(W(fc), &k, function, "%s", bad->what);
    c = S->instantiate_badly(which, &W(fc)->host, M.guid);
    end_untimed(&k, c ? " -> an instance" : " -> NULL");
    if (c && legal) { /* a model with Model Exchange: a legal instantiation */
        S->free_instance(c);
    } else if (c) {
        finding(W(fc), "forbidden call accepted", "instantiation with %s returned an instance", bad->what);
        S->free_instance(c);
    } else if (legal) {
        finding(W(fc), "legal call refused", "instantiation for Model Exchange returned NULL (log: \"%s\")",
                W(fc)->last_error);
    } else if (bad->logged && (W(fc)->errors == errors || !strstr(W(fc)->last_error, "Instantiate"))) {
        finding(W(fc), "silent error", "instantiation with %s returned NULL without a log line naming the function",
                bad->what);
    }
}

/* ---- FMU states across instances ---- */

/* Another instance handed a state of `owner`: it must refuse, whatever it is asked to do with it. */
static void foreign_state(fuzz_case *fc, instance *owner, instance *other)
{
    const int slot = (int)below(&fc->r, (unsigned)owner->n_states);
    void *state = owner->states[slot].s;
    const unsigned which = below(&fc->r, 5);
    static const fmi_call calls[] = {FMI_SET_STATE, FMI_FREE_STATE, FMI_SERIALIZED_SIZE, FMI_SERIALIZE,
                                     FMI_GET_STATE};
    unsigned char *buffer = (unsigned char *)malloc(M.state_size);
    size_t size = 0;
    call k;
    fmi_status s;
    if (!buffer) return;
    begin(W(fc), &k, S->name[calls[which]], "%c, a state of %c", other->label, owner->label);
    switch (which) {
    case 0: s = S->set_state(other->c, state); break;
    case 1: s = S->free_state(other->c, &state); break;
    case 2: s = S->serialized_size(other->c, state, &size); break;
    case 3: s = S->serialize(other->c, state, buffer, M.state_size); break;
    default: s = S->get_state(other->c, &state); break;
    }
    s = end(&k, s, EITHER);
    after(other, s);
    free(buffer);
    if (s != FMI_ERROR) {
        finding(W(fc), "foreign FMU state accepted",
                "instance %c accepted a state that instance %c made: %s returned %s", other->label, owner->label,
                S->name[calls[which]], fmi_status_name(S, s));
        fc->abandon = 1; /* the instances' bookkeeping may now be corrupt: freeing them could crash */
    }
}

/* ---- bringing an instance into a state ---- */

/* Sets a variable, every element of an array to the same value. */
static fmi_status set_one(fuzz_case *fc, instance *in, const variable *v, double value)
{
    call k;
    fmi_status s = FMI_FATAL;
    const int expectation = set_expectation(in, &v->vr, 1, v->type);
    const int integer = (int)clamp(value, (double)INT_MIN, (double)INT_MAX);
    double *reals = (double *)malloc(v->count * sizeof(double));
    int *integers = (int *)malloc(v->count * sizeof(int));
    size_t j;
    if (!reals || !integers) goto done;
    for (j = 0; j < v->count; j++) {
        reals[j] = value;
        integers[j] = integer;
    }
    if (v->type == 'I') {
        begin(W(fc), &k, S->name[FMI_SET_INTEGER], "%c, %u %s = %d", in->label, (unsigned)v->vr, v->name, integer);
        s = end(&k, S->set_integer(in->c, &v->vr, 1, integers, v->count), expectation);
    } else {
        begin(W(fc), &k, S->name[FMI_SET_REAL], "%c, %u %s = %.17g", in->label, (unsigned)v->vr, v->name, value);
        s = end(&k, S->set_real(in->c, &v->vr, 1, reals, v->count), expectation);
    }
    after(in, s);
done:
    free(reals);
    free(integers);
    return s;
}

/* The input schedule of the many-instances scenario and of the normal steps: smooth, in range. */
static void set_inputs(fuzz_case *fc, instance *in, int schedule, int step)
{
    size_t j;
    for (j = 0; j < M.n_inputs && in->phase != ERROR_STATE; j++) {
        const variable *v = &M.v[M.inputs[j]];
        const double value = v->start + 0.1 * (fabs(v->start) + 1.0) * sin(0.7 * step + 1.3 * schedule + (double)j);
        set_one(fc, in, v, clamp(value, v->min, v->max));
    }
}

static void random_settings(fuzz_case *fc, instance *in, int count, double p_bad)
{
    int i;
    for (i = 0; i < count && in->phase != ERROR_STATE; i++) {
        const variable *v = &M.v[M.parameters[below(&fc->r, (unsigned)M.n_parameters)]];
        set_one(fc, in, v, v->type == 'I' ? (double)any_integer(&fc->r, v) : any_real(&fc->r, v, p_bad));
    }
}

/* One of: instantiated, initializationMode, stepComplete (with or without steps), terminated, error;
 * settings before initialization may be ones the layer refuses when initialization ends. */
static int random_phase(fuzz_case *fc, instance *in, double p_bad)
{
    const unsigned target = below(&fc->r, 6);
    int k, steps;
    setup(fc, in, M.start_time, 0, 0.0);
    random_settings(fc, in, (int)below(&fc->r, 4), p_bad);
    if (target == 0) return in->phase;
    enter_initialization(fc, in);
    if (target == 1) return in->phase;
    exit_initialization(fc, in);
    steps = target == 2 ? 0 : (int)below(&fc->r, 6);
    for (k = 0; k < steps && in->phase == STEP_COMPLETE; k++) {
        set_inputs(fc, in, 0, k);
        do_step(fc, in, in->time, M.default_step);
    }
    if (target == 4 && in->phase == STEP_COMPLETE) terminate(fc, in);
    if (target == 5) do_step(fc, in, in->time, -1.0); /* refused: the error state */
    return in->phase;
}

static void bring_up(fuzz_case *fc, instance *in, double start)
{
    setup(fc, in, start, 0, 0.0);
    enter_initialization(fc, in);
    exit_initialization(fc, in);
}

/* ---- the scenarios ---- */

static double extreme_time(rng *r)
{
    static const double times[] = {0.0, 1e17, -1e17, 1e300, -1e300, 9007199254740992.0, 4503599627370496.0,
                                   1e9, 1e12, -5.5, 1e-300, 5e-324};
    return chance(r, 0.1) ? M.start_time : times[below(r, sizeof times / sizeof times[0])];
}

static double extreme_step(rng *r)
{
    static const double steps[] = {5e-324, 1e-310, 1e-300, 2.2250738585072014e-308, 1e-15, 2.220446049250313e-16,
                                   1e17, 1e300, 1.7976931348623157e308, 0.0, -0.0, -1.0};
    const unsigned which = below(r, 16);
    if (which < sizeof steps / sizeof steps[0]) return steps[which];
    if (which == 12) return INFINITY;
    if (which == 13) return NAN;
    if (which == 14) return M.default_step * (0.01 + 10.0 * uniform(r));
    return M.default_step;
}

/* Out of the error state: a state of its own, or a reset. */
static void recover(fuzz_case *fc, instance *in)
{
    if (in->n_states && chance(&fc->r, 0.5)) set_state(fc, in, (int)below(&fc->r, (unsigned)in->n_states));
    else reset(fc, in);
}

static void scenario_sequence(fuzz_case *fc)
{
    int calls = 20 + (int)below(&fc->r, 140), c;
    add_instance(fc);
    if (chance(&fc->r, 0.5)) add_instance(fc);
    for (c = 0; c < calls && !fc->abandon; c++) {
        instance *in;
        unsigned op;
        if (fc->n == 0) {
            add_instance(fc);
            continue;
        }
        in = &fc->inst[below(&fc->r, (unsigned)fc->n)];
        if (chance(&fc->r, 0.45)) { /* the natural next call, so that runs get somewhere */
            switch (in->phase) {
            case INSTANTIATED: setup(fc, in, chance(&fc->r, 0.8) ? M.start_time : extreme_time(&fc->r), 0, 0.0);
                enter_initialization(fc, in); break;
            case INITIALIZATION: exit_initialization(fc, in); break;
            case STEP_COMPLETE: set_inputs(fc, in, 0, c);
                do_step(fc, in, in->time, chance(&fc->r, 0.8) ? M.default_step : extreme_step(&fc->r)); break;
            case ERROR_STATE: recover(fc, in); break;
            default: reset(fc, in); break;
            }
            continue;
        }
        op = below(&fc->r, 26);
        switch (op) {
        case 0: setup(fc, in, extreme_time(&fc->r), (int)below(&fc->r, 2), in->time + 100.0 * uniform(&fc->r)); break;
        case 1: enter_initialization(fc, in); break;
        case 2: exit_initialization(fc, in); break;
        case 3: case 4: do_step(fc, in, chance(&fc->r, 0.9) ? in->time : in->time + 1.0 + fabs(in->time),
                                extreme_step(&fc->r)); break;
        case 5: terminate(fc, in); break;
        case 6: reset(fc, in); break;
        case 7: case 8: set_values(fc, in, 'R', 0.4); break;
        case 9: set_values(fc, in, 'I', 0.4); break;
        case 10: if (chance(&fc->r, 0.3)) set_values(fc, in, 'B', 0.0); else unprovided(fc, in); break;
        case 11: get_values(fc, in); break;
        case 12: check_outputs(fc, in, "a random sequence"); break;
        case 13: null_arguments(fc, in); break;
        case 14: if (!W(fc)->quiet) debug_logging(fc, in); break;
        case 15: status_query(fc, in); break;
        case 16: if (chance(&fc->r, 0.3)) unprovided(fc, in); else input_or_output_derivative(fc, in); break;
        case 17: get_state(fc, in, chance(&fc->r, 0.3)); break;
        case 18: if (in->n_states) set_state(fc, in, (int)below(&fc->r, (unsigned)in->n_states)); break;
        case 19: if (in->n_states) free_state(fc, in, (int)below(&fc->r, (unsigned)in->n_states)); break;
        case 20: case 21:
            if (in->n_states) {
                const int slot = (int)below(&fc->r, (unsigned)in->n_states);
                unsigned char *bytes = serialize(fc, in, slot);
                instance *to = &fc->inst[below(&fc->r, (unsigned)fc->n)];
                if (bytes) deserialize(fc, to, bytes, M.state_size, &in->states[slot], READ_BACK, "its own bytes");
                free(bytes);
            }
            break;
        case 22:
            if (fc->n > 1 && in->n_states) foreign_state(fc, in, &fc->inst[in == &fc->inst[0] ? 1 : 0]);
            break;
        case 23: if (fc->n < MAX_CASE_INSTANCES) add_instance(fc); break;
        case 24: if (fc->n > 1) free_instance(fc, (int)(in - fc->inst)); break;
        default: if (!W(fc)->quiet) bad_instantiation(fc); break;
        }
    }
}

/* FMI 3.0: the random sequences on instances made with loggingOn = fmi3False and no fmi3SetDebugLogging, during
 * which the FMU must not call logMessage at all (FMI 3.0 section 2.3.1); errors are then known by their status
 * alone. FMI 2.0 logs its errors whatever loggingOn says: there the case is a sequence like the others. */
static void scenario_quiet(fuzz_case *fc)
{
    W(fc)->quiet = !S->errors_logged_when_logging_off;
    scenario_sequence(fc);
    W(fc)->quiet = 0;
}

/* Writes a value the layer should never take into the serialized bytes, or damages them otherwise.
 * Returns the expectation of deserializing them; describes the change in `what`. */
static int mutate(fuzz_case *fc, unsigned char *bytes, size_t *size, char *what, size_t what_size)
{
    static const double specials[] = {NAN, INFINITY, -INFINITY, 1e308, -1e308, 1.7976931348623157e308, 5e-324,
                                      -1e-310, 0.0, -0.0, 1e17, -1e300};
    const size_t block = M.state_size - 8 - SERIAL_HEADER;
    double special = specials[below(&fc->r, sizeof specials / sizeof specials[0])];
    const unsigned kind = below(&fc->r, 10);
    size_t offset;
    if (chance(&fc->r, 0.2)) special = ldexp(2.0 * uniform(&fc->r) - 1.0, (int)below(&fc->r, 2100) - 1050);
    switch (kind) {
    case 0: case 1: case 2: { /* a variable's value: an input, a calculated output, a state, a parameter */
        const unsigned wanted = below(&fc->r, 5);
        size_t tries;
        for (tries = 0; tries < 400; tries++) {
            const variable *v = &M.v[below(&fc->r, (unsigned)M.n)];
            const unsigned role = v->causality == INPUT ? 0 : v->causality == OUTPUT ? (v->exact ? 2 : 1) : 3;
            if (v->offset < 0 || (role != wanted && wanted < 4 && tries < 300)) continue;
            offset = (size_t)v->offset;
            if (wanted == 4) { /* next to a known value: the internal states follow the state variables */
                offset += 8 * (1 + below(&fc->r, 6));
                if (offset + 8 > *size - 8) continue;
                memcpy(bytes + offset, &special, sizeof special);
                snprintf(what, what_size, "the double %lu bytes after %s = %g", (unsigned long)(offset - v->offset),
                         v->name, special);
            } else if (v->type == 'I') {
                const int value = (int)next_random(&fc->r);
                memcpy(bytes + offset, &value, sizeof value);
                snprintf(what, what_size, "%s = %d", v->name, value);
            } else {
                memcpy(bytes + offset, &special, sizeof special);
                snprintf(what, what_size, "%s = %g", v->name, special);
            }
            write_checksum(bytes, *size);
            return EITHER;
        }
        return mutate(fc, bytes, size, what, what_size); /* no variable was found in the bytes: another kind */
    }
    case 3: case 4: /* any double of the block */
        offset = SERIAL_HEADER + 8 * below(&fc->r, (unsigned)(block / 8));
        memcpy(bytes + offset, &special, sizeof special);
        snprintf(what, what_size, "the double at byte %lu = %g", (unsigned long)offset, special);
        write_checksum(bytes, *size);
        return EITHER;
    case 5: { /* the clock */
        static const unsigned fields[] = {CLOCK_TIME, CLOCK_STOP, CLOCK_LAST_SUCCESSFUL, CLOCK_NEXT_STEP,
                                          CLOCK_STOP_DEFINED, CLOCK_TERMINATED, CLOCK_PHASE, CLOCK_INITIALIZED};
        const unsigned field = fields[below(&fc->r, 8)];
        if (field < CLOCK_STOP_DEFINED) {
            memcpy(bytes + SERIAL_HEADER + field, &special, sizeof special);
            snprintf(what, what_size, "the clock's double at %u = %g", field, special);
        } else {
            static const int values[] = {0, 1, 2, 3, 4, 8, 16, 32, -1, INT_MAX};
            const int value = values[below(&fc->r, sizeof values / sizeof values[0])];
            memcpy(bytes + SERIAL_HEADER + field, &value, sizeof value);
            snprintf(what, what_size, "the clock's int at %u = %d", field, value);
        }
        write_checksum(bytes, *size);
        return EITHER;
    }
    case 6: { /* random bytes of the block */
        const unsigned n = 1 + below(&fc->r, 8);
        unsigned i;
        for (i = 0; i < n; i++)
            bytes[SERIAL_HEADER + below(&fc->r, (unsigned)block)] ^= (unsigned char)(1 + below(&fc->r, 255));
        snprintf(what, what_size, "%u bytes of the block flipped", n);
        write_checksum(bytes, *size);
        return EITHER;
    }
    case 7: /* the header: magic, version, byte order, token or size */
        offset = below(&fc->r, SERIAL_HEADER);
        bytes[offset] ^= (unsigned char)(1 + below(&fc->r, 255));
        snprintf(what, what_size, "header byte %lu flipped", (unsigned long)offset);
        write_checksum(bytes, *size);
        return MUST_FAIL;
    case 8: /* a flipped byte and the checksum left alone */
        offset = below(&fc->r, (unsigned)(*size - 8));
        bytes[offset] ^= (unsigned char)(1 + below(&fc->r, 255));
        snprintf(what, what_size, "byte %lu flipped, checksum not updated", (unsigned long)offset);
        return MUST_FAIL;
    default: /* a wrong size */
        *size = chance(&fc->r, 0.5) ? *size - 1 - below(&fc->r, 16) : below(&fc->r, 64);
        snprintf(what, what_size, "%lu of its %lu bytes", (unsigned long)*size, (unsigned long)M.state_size);
        return MUST_FAIL;
    }
}

/* What a crafted state claims: its clock as written, and initialized if it claims a state after
 * initialization (then every output must read finite). */
static void describe_crafted(const unsigned char *bytes, state_record *claimed)
{
    const int phase = read_int(bytes, SERIAL_HEADER + CLOCK_PHASE);
    memset(claimed, 0, sizeof *claimed);
    claimed->phase = known_phase(phase) ? phase : UNKNOWN;
    claimed->initialized = phase == STEP_COMPLETE || phase == TERMINATED ||
                           read_int(bytes, SERIAL_HEADER + CLOCK_INITIALIZED) == 1;
    claimed->time = read_double(bytes, SERIAL_HEADER + CLOCK_TIME);
    claimed->stop = read_double(bytes, SERIAL_HEADER + CLOCK_STOP);
    claimed->stop_defined = read_int(bytes, SERIAL_HEADER + CLOCK_STOP_DEFINED) != 0;
}

static void scenario_corrupt(fuzz_case *fc)
{
    instance *a = add_instance(fc), *b, *to;
    state_record *r, claimed, *made;
    unsigned char *bytes;
    size_t size = M.state_size;
    char what[160];
    int expectation, slot;
    if (!a) return;
    b = chance(&fc->r, 0.4) ? add_instance(fc) : NULL;
    if (b) bring_up(fc, b, M.start_time);
    random_phase(fc, a, 0.2);
    r = get_state(fc, a, 0);
    if (!r) return;
    slot = (int)(r - a->states);
    bytes = serialize(fc, a, slot);
    if (!bytes) return;
    expectation = mutate(fc, bytes, &size, what, sizeof what);
    describe_crafted(bytes, &claimed);
    to = b && chance(&fc->r, 0.5) ? b : a;
    made = deserialize(fc, to, bytes, size, &claimed, expectation, what);
    free(bytes);
    if (!made || fc->abandon) return;
    set_state(fc, to, (int)(made - to->states));
    if (to->phase == STEP_COMPLETE) do_step(fc, to, to->time, M.default_step);
    /* What the layer took in, it writes and reads back like any other state. */
    r = get_state(fc, to, 0);
    if (r && (bytes = serialize(fc, to, (int)(r - to->states))) != NULL) {
        deserialize(fc, to, bytes, M.state_size, r, READ_BACK, "the bytes of the state restored from crafted ones");
        free(bytes);
    }
}

static void scenario_round_trip(fuzz_case *fc)
{
    instance *a = add_instance(fc), *b = add_instance(fc);
    state_record *r;
    unsigned char *bytes;
    state_record *in_a, *in_b;
    int slot;
    if (!a || !b) return;
    random_phase(fc, a, 0.5);
    if (chance(&fc->r, 0.5)) random_phase(fc, b, 0.0);
    r = get_state(fc, a, 0);
    if (!r) return;
    slot = (int)(r - a->states);
    bytes = serialize(fc, a, slot);
    if (!bytes) return;
    in_a = deserialize(fc, a, bytes, M.state_size, &a->states[slot], READ_BACK, "its own bytes");
    in_b = deserialize(fc, b, bytes, M.state_size, &a->states[slot], READ_BACK, "the bytes of A's state");
    free(bytes);
    if (in_a) set_state(fc, a, (int)(in_a - a->states));
    if (in_b) set_state(fc, b, (int)(in_b - b->states));
    if (a->phase == STEP_COMPLETE) do_step(fc, a, a->time, M.default_step);
    if (b->phase == STEP_COMPLETE) do_step(fc, b, b->time, M.default_step);
}

static void scenario_foreign(fuzz_case *fc)
{
    instance *a = add_instance(fc), *b = add_instance(fc);
    int k;
    if (!a || !b) return;
    if (chance(&fc->r, 0.7)) bring_up(fc, a, M.start_time);
    if (chance(&fc->r, 0.7)) bring_up(fc, b, M.start_time);
    for (k = 0; k < 1 + (int)below(&fc->r, 3); k++) get_state(fc, a, 0);
    if (chance(&fc->r, 0.5)) get_state(fc, b, 0);
    if (a->n_states) foreign_state(fc, a, b);
}

static void scenario_extreme_time(fuzz_case *fc)
{
    instance *a = add_instance(fc);
    const double start = extreme_time(&fc->r);
    int k;
    if (!a) return;
    setup(fc, a, start, chance(&fc->r, 0.3), start + M.default_step * (double)below(&fc->r, 100));
    enter_initialization(fc, a);
    exit_initialization(fc, a);
    for (k = 0; k < 1 + (int)below(&fc->r, 5) && a->phase == STEP_COMPLETE; k++)
        do_step(fc, a, a->time, chance(&fc->r, 0.5) ? M.default_step : extreme_step(&fc->r));
    if (a->phase == STEP_COMPLETE) get_state(fc, a, 0);
}

static void scenario_settings(fuzz_case *fc)
{
    static const double max_steps[] = {1e-300, 1e-200, 1e-12, 1e-9, 1e-7, 1e-6, 1e-5, 1e-3, 0.5, 1e300, 5e-324};
    static const double tolerances[] = {1e-300, 1e-100, 1e-20, 1e-16, 1e-15, 1e-14, 1e-12, 1e-3, 1.0, 1e10, 5e-324};
    static const double factors[] = {0.0, -1.0, 1e-9, 1e-8, 1e-6, 1e-3, 1e3, 1e6, 1e12};
    instance *a = add_instance(fc);
    int k;
    if (!a) return;
    setup(fc, a, M.start_time, 0, 0.0);
    if (M.solver >= 0) set_one(fc, a, &M.v[M.solver], 1.0 + below(&fc->r, 2));
    if (M.max_step >= 0 && chance(&fc->r, 0.7))
        set_one(fc, a, &M.v[M.max_step], max_steps[below(&fc->r, sizeof max_steps / sizeof max_steps[0])]);
    if (M.rtol >= 0 && chance(&fc->r, 0.5))
        set_one(fc, a, &M.v[M.rtol], tolerances[below(&fc->r, sizeof tolerances / sizeof tolerances[0])]);
    if (M.atol >= 0 && chance(&fc->r, 0.5))
        set_one(fc, a, &M.v[M.atol], tolerances[below(&fc->r, sizeof tolerances / sizeof tolerances[0])]);
    for (k = 0; k < (int)below(&fc->r, 4); k++) {
        const variable *v = &M.v[M.parameters[below(&fc->r, (unsigned)M.n_parameters)]];
        if (v->type == 'R') set_one(fc, a, v, v->start * factors[below(&fc->r, sizeof factors / sizeof factors[0])]);
    }
    enter_initialization(fc, a);
    exit_initialization(fc, a);
    for (k = 0; k < 3 && a->phase == STEP_COMPLETE; k++) {
        set_inputs(fc, a, 0, k);
        do_step(fc, a, a->time, M.default_step);
    }
}

/* Into stepComplete; a generator (an FMU with a seed) gets the seed of its schedule. */
static void bring_up_seeded(fuzz_case *fc, instance *in, unsigned schedule)
{
    setup(fc, in, M.start_time, 0, 0.0);
    if (M.seed >= 0) set_one(fc, in, &M.v[M.seed], 1.0 + schedule);
    enter_initialization(fc, in);
    exit_initialization(fc, in);
}

/* Up to max_instances instances alive at once, stepped in turn, each with its own inputs (or seed);
 * a few of them are then run again alone: the results must be the same to the bit. */
static void scenario_many(fuzz_case *fc, unsigned max_instances)
{
    const unsigned n = 2 + below(&fc->r, max_instances > 2 ? max_instances - 1 : 1);
    const int steps = 4;
    instance *all = (instance *)calloc(n, sizeof *all);
    double *y = (double *)calloc((size_t)n * (M.n_output_values + 1), sizeof(double));
    unsigned i, made = 0, check;
    int k;
    if (!all || !y) goto done;
    for (made = 0; made < n && instantiate(fc, &all[made]); made++) bring_up_seeded(fc, &all[made], made);
    for (k = 0; k < steps; k++)
        for (i = 0; i < made; i++)
            if (all[i].phase == STEP_COMPLETE) {
                set_inputs(fc, &all[i], (int)i, k);
                do_step(fc, &all[i], all[i].time, M.default_step);
            }
    for (i = 0; i < made; i++)
        if (all[i].phase == STEP_COMPLETE) read_outputs(fc, &all[i], &y[(size_t)i * M.n_output_values]);
    for (check = 0; check < 2 && made > 0; check++) {
        instance alone;
        double *mine = (double *)calloc(M.n_output_values + 1, sizeof(double));
        i = below(&fc->r, made);
        if (!mine) break;
        if (all[i].phase == STEP_COMPLETE && instantiate(fc, &alone)) {
            bring_up_seeded(fc, &alone, i);
            for (k = 0; k < steps && alone.phase == STEP_COMPLETE; k++) {
                set_inputs(fc, &alone, (int)i, k);
                do_step(fc, &alone, alone.time, M.default_step);
            }
            if (alone.phase == STEP_COMPLETE && read_outputs(fc, &alone, mine)) {
                if (memcmp(mine, &y[(size_t)i * M.n_output_values], M.n_output_values * sizeof(double)) != 0)
                    finding(W(fc), "instances interfere",
                            "instance %u of %u alive at once ends with other outputs than the same run alone", i, made);
            }
            release(fc, &alone);
        }
        free(mine);
    }
done:
    for (i = 0; i < made; i++) release(fc, &all[i]);
    free(all);
    free(y);
}

/* ---- Model Exchange: the fuzzer is the solver ---- */

static fmi_status enter_event_mode(fuzz_case *fc, instance *in)
{
    return change_phase(fc, in, S->name[FMI_ENTER_EVENT_MODE], S->enter_event_mode, EVENT_MODE | CONTINUOUS_TIME,
                        EVENT_MODE);
}

static fmi_status enter_continuous_time_mode(fuzz_case *fc, instance *in)
{
    return change_phase(fc, in, S->name[FMI_ENTER_CONTINUOUS_TIME_MODE], S->enter_continuous_time_mode, EVENT_MODE,
                        CONTINUOUS_TIME);
}

/* One fmi2NewDiscreteStates or fmi3UpdateDiscreteStates; returns 1 while the FMU needs another. */
static int new_discrete_states(fuzz_case *fc, instance *in)
{
    call k;
    fmi_status s;
    fmi_event_info info;
    begin(W(fc), &k, S->name[FMI_UPDATE_DISCRETE_STATES], "%c", in->label);
    /* The model's projection runs at the states the master set, where it may have no finite result: either. */
    s = end(&k, S->update_discrete_states(in->c, &info), in_phase(in, EVENT_MODE));
    after(in, s);
    if (s != FMI_OK) return 0;
    if (info.terminate != 0 || info.nominals_changed != 0 || info.next_time_defined != 0 ||
        (info.needed != 0 && info.needed != 1) || (info.values_changed != 0 && info.values_changed != 1))
        finding(W(fc), "bad event info", "%s: terminate %d, nominals changed %d, time event %d, needed %d, values "
                "changed %d", S->name[FMI_UPDATE_DISCRETE_STATES], info.terminate, info.nominals_changed,
                info.next_time_defined, info.needed, info.values_changed);
    return info.needed == 1;
}

/* The event iteration, then Continuous-Time Mode; an iteration that does not end is a finding. */
static void event_iteration(fuzz_case *fc, instance *in)
{
    int n = 0;
    while (in->phase == EVENT_MODE && new_discrete_states(fc, in))
        if (++n == 100) {
            finding(W(fc), "endless event iteration", "%s still needs new discrete states after %d calls",
                    S->name[FMI_UPDATE_DISCRETE_STATES], n);
            return;
        }
    if (in->phase == EVENT_MODE) enter_continuous_time_mode(fc, in);
}

static fmi_status set_time(fuzz_case *fc, instance *in, double t)
{
    call k;
    fmi_status s;
    int expectation = in_phase(in, EVENT_MODE | CONTINUOUS_TIME);
    if (expectation == EITHER && in->phase != UNKNOWN) expectation = isfinite(t) ? MUST_OK : MUST_FAIL;
    begin(W(fc), &k, S->name[FMI_SET_TIME], "%c, %.17g", in->label, t);
    s = end(&k, S->set_time(in->c, t), expectation);
    after(in, s);
    if (s == FMI_OK) in->time = t;
    return s;
}

/* The phases in which the state, its derivatives and its nominals may be read. */
#define ME_READABLE (INITIALIZATION | EVENT_MODE | CONTINUOUS_TIME | TERMINATED | ERROR_STATE)

/* An array length the call must accept (nx) or refuse (any other). */
static size_t some_length(fuzz_case *fc)
{
    return chance(&fc->r, 0.85) ? M.nx : chance(&fc->r, 0.5) ? M.nx + 1 : (M.nx > 0 ? M.nx - 1 : 1);
}

static fmi_status get_continuous_states(fuzz_case *fc, instance *in, double *x, size_t n)
{
    call k;
    fmi_status s;
    int expectation = in_phase(in, ME_READABLE);
    if (expectation == EITHER && in->phase != UNKNOWN) expectation = n == M.nx && (x || n == 0) ? MUST_OK : MUST_FAIL;
    begin(W(fc), &k, S->name[FMI_GET_CONTINUOUS_STATES], "%c, nx = %lu%s", in->label, (unsigned long)n,
          x ? "" : ", NULL");
    s = end(&k, S->get_continuous_states(in->c, x, n), expectation);
    after(in, s);
    return s;
}

/* Sets x (n values) and reads it back: what was set is what is read. */
static fmi_status set_continuous_states(fuzz_case *fc, instance *in, const double *x, size_t n)
{
    call k;
    fmi_status s;
    size_t i;
    int expectation = in_phase(in, CONTINUOUS_TIME), finite = 1;
    double *back;
    for (i = 0; x && i < n; i++) finite &= isfinite(x[i]) != 0;
    if (expectation == EITHER && in->phase != UNKNOWN)
        expectation = n == M.nx && finite && (x || n == 0) ? MUST_OK : MUST_FAIL;
    begin(W(fc), &k, S->name[FMI_SET_CONTINUOUS_STATES], "%c, nx = %lu%s", in->label, (unsigned long)n,
          !x ? ", NULL" : finite ? "" : ", not all finite");
    s = end(&k, S->set_continuous_states(in->c, x, n), expectation);
    after(in, s);
    if (s != FMI_OK || !x || !(back = (double *)malloc((M.nx + 1) * sizeof(double)))) return s;
    if (get_continuous_states(fc, in, back, M.nx) == FMI_OK && memcmp(back, x, M.nx * sizeof(double)) != 0)
        finding(W(fc), "states do not round-trip", "%s does not give back what %s set",
                S->name[FMI_GET_CONTINUOUS_STATES], S->name[FMI_SET_CONTINUOUS_STATES]);
    free(back);
    return s;
}

/* The derivatives, twice: at one state they are the same bits, and finite when the call says FMI_OK. */
static fmi_status get_derivatives(fuzz_case *fc, instance *in, double *dx, size_t n)
{
    call k;
    fmi_status s, again;
    size_t i;
    double *second;
    int expectation = in_phase(in, ME_READABLE);
    if (expectation == EITHER && in->phase != UNKNOWN && n != M.nx) expectation = MUST_FAIL;
    begin(W(fc), &k, S->name[FMI_GET_DERIVATIVES], "%c, nx = %lu", in->label, (unsigned long)n);
    s = end(&k, S->get_derivatives(in->c, dx, n), expectation);
    after(in, s);
    if (s != FMI_OK) return s;
    for (i = 0; i < n; i++)
        if (!isfinite(dx[i])) {
            finding(W(fc), "non-finite output", "%s returned OK with dx[%lu] = %g", S->name[FMI_GET_DERIVATIVES],
                    (unsigned long)i, dx[i]);
            return s;
        }
    if (!(second = (double *)malloc((n + 1) * sizeof(double)))) return s;
    begin(W(fc), &k, S->name[FMI_GET_DERIVATIVES], "%c, again at the same state", in->label);
    again = end(&k, S->get_derivatives(in->c, second, n), MUST_OK);
    after(in, again);
    if (again == FMI_OK && memcmp(second, dx, n * sizeof(double)) != 0)
        finding(W(fc), "derivatives not repeatable", "%s gave other values at the same state",
                S->name[FMI_GET_DERIVATIVES]);
    free(second);
    return s;
}

/* Returns 1 when the FMU asks for a step event. */
static int completed_integrator_step(fuzz_case *fc, instance *in)
{
    call k;
    fmi_status s;
    int enter = 0, terminate = 1;
    begin(W(fc), &k, S->name[FMI_COMPLETED_INTEGRATOR_STEP], "%c", in->label);
    s = end(&k, S->completed_integrator_step(in->c, &enter, &terminate),
            in_phase(in, CONTINUOUS_TIME) == EITHER ? MUST_OK : MUST_FAIL);
    after(in, s);
    if (s != FMI_OK) return 0;
    if (terminate != 0)
        finding(W(fc), "bad event info", "%s asks to terminate the simulation", S->name[FMI_COMPLETED_INTEGRATOR_STEP]);
    return enter == 1;
}

static void nominals_and_indicators(fuzz_case *fc, instance *in)
{
    call k;
    fmi_status s;
    size_t n = some_length(fc), i;
    double *values = (double *)calloc(M.nx + 2, sizeof(double));
    int expectation = in_phase(in, INSTANTIATED | ME_READABLE);
    if (!values) return;
    if (expectation == EITHER && in->phase != UNKNOWN) expectation = n == M.nx ? MUST_OK : MUST_FAIL;
    begin(W(fc), &k, S->name[FMI_GET_NOMINALS], "%c, nx = %lu", in->label, (unsigned long)n);
    s = end(&k, S->get_nominals(in->c, values, n), expectation);
    after(in, s);
    for (i = 0; s == FMI_OK && i < n; i++)
        if (!(values[i] > 0.0)) finding(W(fc), "bad nominal", "the nominal of state %lu is %g", (unsigned long)i,
                                        values[i]);
    n = chance(&fc->r, 0.7) ? 0 : 1 + below(&fc->r, 3);
    expectation = in_phase(in, ME_READABLE);
    if (expectation == EITHER && in->phase != UNKNOWN) expectation = n == 0 ? MUST_OK : MUST_FAIL;
    begin(W(fc), &k, S->name[FMI_GET_EVENT_INDICATORS], "%c, ni = %lu", in->label, (unsigned long)n);
    s = end(&k, S->get_event_indicators(in->c, n ? values : NULL, n), expectation);
    after(in, s);
    free(values);
}

/* One explicit Euler step of h, as a master's solver takes it, with the step event the FMU may ask for. */
static void euler_step(fuzz_case *fc, instance *in, double h)
{
    double *x = (double *)calloc(M.nx + 1, sizeof(double)), *dx = (double *)calloc(M.nx + 1, sizeof(double));
    size_t i;
    if (x && dx && get_continuous_states(fc, in, x, M.nx) == FMI_OK && get_derivatives(fc, in, dx, M.nx) == FMI_OK) {
        for (i = 0; i < M.nx; i++) x[i] += h * dx[i];
        if (set_time(fc, in, in->time + h) == FMI_OK && set_continuous_states(fc, in, x, M.nx) == FMI_OK &&
            completed_integrator_step(fc, in) && enter_event_mode(fc, in) == FMI_OK)
            event_iteration(fc, in);
    }
    free(x);
    free(dx);
}

/* A state perturbed, or not finite, or of the wrong length: the Set call judges it. */
static void random_states(fuzz_case *fc, instance *in)
{
    const size_t n = some_length(fc);
    double *x = (double *)calloc(M.nx + 2, sizeof(double));
    size_t i;
    if (!x) return;
    if (get_continuous_states(fc, in, x, M.nx) == FMI_OK || in->phase != ERROR_STATE) {
        for (i = 0; i < n; i++) {
            const unsigned how = below(&fc->r, 10);
            x[i] = how == 0 ? NAN : how == 1 ? INFINITY : how == 2 ? x[i] * (1.0 + 1e-3 * uniform(&fc->r))
                 : how == 3 ? ldexp(uniform(&fc->r) - 0.5, (int)below(&fc->r, 60)) : x[i];
        }
        set_continuous_states(fc, in, chance(&fc->r, 0.03) ? NULL : x, n);
    }
    free(x);
}

/* A Co-Simulation function called on a Model Exchange instance, or the other way round: refused. */
static void wrong_interface(fuzz_case *fc, instance *in)
{
    call k;
    fmi_status s;
    double value = 0.0, x[1] = {0.0};
    int flag;
    fmi_event_info info;
    const unsigned vr = M.v[0].vr;
    const int order = 1;
    /* The Co-Simulation functions of the standard: FMI 3.0 has no status queries and no input derivatives. */
    const unsigned which = below(&fc->r, !in->me ? 5 : S->set_input_derivatives ? 4 : 2);
    static const fmi_call co_simulation[] = {FMI_DO_STEP, FMI_GET_OUTPUT_DERIVATIVES, FMI_GET_REAL_STATUS,
                                             FMI_SET_INPUT_DERIVATIVES};
    static const fmi_call model_exchange[] = {FMI_GET_DERIVATIVES, FMI_ENTER_EVENT_MODE, FMI_UPDATE_DISCRETE_STATES,
                                              FMI_COMPLETED_INTEGRATOR_STEP, FMI_ENTER_CONTINUOUS_TIME_MODE};
    if (in->me) {
        begin(W(fc), &k, S->name[co_simulation[which]], "%c, a Model Exchange instance", in->label);
        switch (which) {
        case 0: s = S->do_step(in->c, in->time, M.default_step, &value); break;
        case 1: s = S->get_output_derivatives(in->c, &vr, 1, &order, &value, 1); break;
        case 2: s = S->get_last_successful_time(in->c, &value); break;
        default: s = S->set_input_derivatives(in->c, &vr, 1, &order, &value); break;
        }
    } else {
        begin(W(fc), &k, S->name[model_exchange[which]], "%c, a Co-Simulation instance", in->label);
        switch (which) {
        case 0: s = S->get_derivatives(in->c, x, 0); break;
        case 1: s = S->enter_event_mode(in->c); break;
        case 2: s = S->update_discrete_states(in->c, &info); break;
        case 3: s = S->completed_integrator_step(in->c, &flag, &flag); break;
        default: s = S->enter_continuous_time_mode(in->c); break;
        }
    }
    s = end(&k, s, MUST_FAIL);
    after(in, s);
}

static void scenario_model_exchange(fuzz_case *fc)
{
    int calls = 20 + (int)below(&fc->r, 140), c;
    const double h = 0.1 * M.default_step;
    if (M.nx == 0) { /* Co-Simulation only: the Model Exchange functions are refused on its instances */
        instance *in = add_instance(fc);
        if (in) wrong_interface(fc, in);
        return;
    }
    add_instance_as(fc, 1);
    if (chance(&fc->r, 0.3)) add_instance_as(fc, chance(&fc->r, 0.5));
    for (c = 0; c < calls && !fc->abandon; c++) {
        instance *in;
        double *x;
        if (fc->n == 0) {
            add_instance_as(fc, 1);
            continue;
        }
        in = &fc->inst[below(&fc->r, (unsigned)fc->n)];
        if (!in->me) { /* the other interface's functions, and the states of a Model Exchange instance */
            if (chance(&fc->r, 0.5)) wrong_interface(fc, in);
            else if (fc->n > 1 && fc->inst[0].me && fc->inst[0].n_states > 0) foreign_state(fc, &fc->inst[0], in);
            continue;
        }
        if (chance(&fc->r, 0.5)) { /* the natural next call, so that runs get somewhere */
            switch (in->phase) {
            case INSTANTIATED: setup(fc, in, M.start_time, 0, 0.0); enter_initialization(fc, in); break;
            case INITIALIZATION: set_inputs(fc, in, 0, c); exit_initialization(fc, in); break;
            case EVENT_MODE: event_iteration(fc, in); break;
            case CONTINUOUS_TIME: set_inputs(fc, in, 0, c); euler_step(fc, in, h); break;
            case ERROR_STATE: recover(fc, in); break;
            default: reset(fc, in); break;
            }
            continue;
        }
        switch (below(&fc->r, 20)) {
        case 0: setup(fc, in, extreme_time(&fc->r), (int)below(&fc->r, 2), in->time + 100.0 * uniform(&fc->r)); break;
        case 1: enter_initialization(fc, in); break;
        case 2: exit_initialization(fc, in); break;
        case 3: terminate(fc, in); break;
        case 4: set_values(fc, in, chance(&fc->r, 0.8) ? 'R' : 'I', 0.3); break;
        case 5: get_values(fc, in); break;
        case 6: set_time(fc, in, chance(&fc->r, 0.7) ? in->time + h * uniform(&fc->r) : extreme_time(&fc->r)); break;
        case 7:
            if ((x = (double *)calloc(M.nx + 2, sizeof(double))) != NULL) {
                get_continuous_states(fc, in, chance(&fc->r, 0.03) ? NULL : x, some_length(fc));
                free(x);
            }
            break;
        case 8: random_states(fc, in); break;
        case 9:
            if ((x = (double *)calloc(M.nx + 2, sizeof(double))) != NULL) {
                get_derivatives(fc, in, x, some_length(fc));
                free(x);
            }
            break;
        case 10: if (completed_integrator_step(fc, in)) enter_event_mode(fc, in); break;
        case 11: enter_event_mode(fc, in); break;
        case 12: enter_continuous_time_mode(fc, in); break;
        case 13: new_discrete_states(fc, in); break;
        case 14: nominals_and_indicators(fc, in); break;
        case 15: get_state(fc, in, chance(&fc->r, 0.3)); break;
        case 16: if (in->n_states) set_state(fc, in, (int)below(&fc->r, (unsigned)in->n_states)); break;
        case 17:
            if (in->n_states) {
                const int slot = (int)below(&fc->r, (unsigned)in->n_states);
                unsigned char *bytes = serialize(fc, in, slot);
                if (bytes) {
                    const state_record *made = deserialize(fc, in, bytes, M.state_size, &in->states[slot], READ_BACK,
                                                           "its own serialized state");
                    if (made) set_state(fc, in, (int)(made - in->states));
                    free(bytes);
                }
            }
            break;
        case 18: wrong_interface(fc, in); break;
        default: check_outputs(fc, in, "a call of Model Exchange"); break;
        }
    }
}

/* ---- running cases ---- */

typedef enum {
    SEQUENCE, CORRUPT, ROUND_TRIP, FOREIGN, EXTREME_TIME, SETTINGS, MANY, MODEL_EXCHANGE, QUIET, N_SCENARIOS
} scenario;

static const char *const scenario_names[] = {"sequence", "corrupt", "round_trip", "foreign", "extreme_time",
                                             "settings", "many", "model_exchange", "quiet"};
static unsigned max_instances = 100;

static scenario pick_scenario(rng *r, unsigned long index)
{
    static const unsigned weights[N_SCENARIOS] = {30, 25, 12, 6, 10, 14, 3, 25, 8};
    unsigned total = 0, i, x;
    if (only_scenario >= 0) return (scenario)only_scenario;
    if (index < N_SCENARIOS) return (scenario)index; /* each scenario once first */
    for (i = 0; i < N_SCENARIOS; i++) total += weights[i];
    x = below(r, total);
    for (i = 0; x >= weights[i]; i++) x -= weights[i];
    return (scenario)i;
}

static void run_case(worker *w, uint64_t seed, unsigned long index)
{
    fuzz_case fc;
    scenario kind;
    int i;
    memset(&fc, 0, sizeof fc);
    fc.w = w;
    fc.r.s = case_seed(seed, index);
    fc.next_label = 'A';
    kind = pick_scenario(&fc.r, index);
    pthread_mutex_lock(&w->lock);
    w->seed = seed;
    w->case_index = index;
    w->scenario = scenario_names[kind];
    w->calls_in_case = 0;
    pthread_mutex_unlock(&w->lock);
    if (w->echo) printf("case %llu:%lu (%s)\n", (unsigned long long)seed, index, scenario_names[kind]);
    switch (kind) {
    case SEQUENCE: scenario_sequence(&fc); break;
    case CORRUPT: scenario_corrupt(&fc); break;
    case ROUND_TRIP: scenario_round_trip(&fc); break;
    case FOREIGN: scenario_foreign(&fc); break;
    case EXTREME_TIME: scenario_extreme_time(&fc); break;
    case SETTINGS: scenario_settings(&fc); break;
    case MODEL_EXCHANGE: scenario_model_exchange(&fc); break;
    case QUIET: scenario_quiet(&fc); break;
    default: scenario_many(&fc, max_instances); break;
    }
    if (fc.abandon) {
        w->abandoned = 1;
        for (i = 0; i < fc.n; i++) {
            int s;
            for (s = 0; s < fc.inst[i].n_states; s++) free_record(&fc.inst[i].states[s]);
        }
    } else {
        while (fc.n > 0) free_instance(&fc, fc.n - 1);
    }
    w->cases++;
}

static uint64_t run_seed;
static double deadline;

static void *work(void *argument)
{
    worker *w = (worker *)argument;
    unsigned long index;
    pthread_mutex_lock(&w->lock); /* the watchdog reads this thread's CPU clock while a call runs */
    pthread_getcpuclockid(pthread_self(), &w->cpu_clock);
    pthread_mutex_unlock(&w->lock);
    for (index = (unsigned long)w->id; wall_now() < deadline; index += (unsigned long)n_workers)
        run_case(w, run_seed, index);
    return NULL;
}

/* ---- the watchdog: slow calls while they run, and hangs ---- */

static pthread_mutex_t done_lock = PTHREAD_MUTEX_INITIALIZER;
static int all_done;

static void print_summary(double started)
{
    int i;
    unsigned long cases = 0, calls = 0;
    for (i = 0; i < n_workers; i++) {
        cases += workers[i].cases;
        calls += workers[i].calls;
    }
    pthread_mutex_lock(&print_lock);
    for (i = 0; i < n_finding_kinds; i++)
        printf("fuzzer: %lu finding(s) [%s]\n", finding_kinds[i].count, finding_kinds[i].oracle);
    printf("fuzzer: %lu cases, %lu calls, %lu findings in %.1f s\n", cases, calls, total_findings,
           wall_now() - started);
    fflush(stdout);
    pthread_mutex_unlock(&print_lock);
}

static double run_started;

static void *watchdog(void *unused)
{
    const struct timespec pause = {0, 50000000L};
    (void)unused;
    for (;;) {
        int i, done;
        nanosleep(&pause, NULL);
        pthread_mutex_lock(&done_lock);
        done = all_done;
        pthread_mutex_unlock(&done_lock);
        if (done) return NULL;
        for (i = 0; i < n_workers; i++) {
            worker *w = &workers[i];
            pthread_mutex_lock(&w->lock);
            if (w->in_call) {
                const double wall = wall_now() - w->call_wall, cpu = seconds_of(w->cpu_clock) - w->call_cpu;
                if (cpu > SLOW_CALL_SECONDS && !w->slow_reported) {
                    char message[128];
                    w->slow_reported = 1;
                    snprintf(message, sizeof message, "the last call below has been running for %.1f s of CPU time",
                             cpu);
                    report_locked(w, "slow call", message);
                }
                if (wall > hang_seconds) {
                    char message[128];
                    snprintf(message, sizeof message, "the last call below has not returned after %.0f s: the run ends",
                             wall);
                    report_locked(w, "hang", message);
                    pthread_mutex_unlock(&w->lock);
                    print_summary(run_started);
                    _exit(1);
                }
            }
            pthread_mutex_unlock(&w->lock);
        }
    }
}

/* The sanitizer is about to end the process: say which cases were running. */
static void on_sanitizer_report(void)
{
    int i;
    for (i = 0; i < n_workers; i++) {
        const worker *w = &workers[i];
        if (!w->scenario) continue;
        printf("FINDING [sanitizer report] case %llu:%lu (%s, thread %d): the sanitizer's report is on stderr\n",
               (unsigned long long)w->seed, w->case_index, w->scenario, w->id);
        print_reproducer(w);
        print_trace(w);
    }
    fflush(stdout);
}

/* ---- the FMU's description and the layout of its state ---- */

static int parse_causality(const char *text)
{
    return strcmp(text, "parameter") == 0 ? PARAMETER : strcmp(text, "input") == 0 ? INPUT
         : strcmp(text, "output") == 0 ? OUTPUT : LOCAL;
}

static void setup_error(const char *format, ...)
{
    va_list args;
    fputs("fuzzer: ", stderr);
    va_start(args, format);
    vfprintf(stderr, format, args);
    va_end(args);
    fputc('\n', stderr);
    exit(2);
}

static void read_variables(const char *path)
{
    FILE *file = fopen(path, "r");
    char line[1024];
    size_t capacity = 0, i, n_values = 0;
    unsigned max_vr = 0;
    if (!file) setup_error("cannot open %s", path);
    M.default_step = 0.0;
    while (fgets(line, sizeof line, file)) {
        char key[32], type[4], causality[32], variability[32], initial[32], min[64], max[64], start[64];
        variable v;
        if (sscanf(line, "%31s", key) != 1) continue;
        if (strcmp(key, "guid") == 0) {
            if (sscanf(line, "guid %127s", M.guid) != 1) setup_error("bad line: %s", line);
        } else if (strcmp(key, "default_step") == 0) {
            M.default_step = strtod(line + strlen("default_step"), NULL);
        } else if (strcmp(key, "start_time") == 0) {
            M.start_time = strtod(line + strlen("start_time"), NULL);
        } else if (strcmp(key, "model_exchange") == 0) {
            M.nx = (size_t)strtoul(line + strlen("model_exchange"), NULL, 10);
        } else if (strcmp(key, "state") == 0 || strcmp(key, "derivative") == 0) {
            unsigned vr;
            size_t j;
            if (sscanf(line, "%*s %u", &vr) != 1) setup_error("bad line: %s", line);
            for (j = 0; j < M.n && M.v[j].vr != vr; j++) continue;
            if (j == M.n) setup_error("%s names value reference %u, which no variable line before it has", key, vr);
            if (key[0] == 's') M.v[j].state = 1;
            else M.v[j].derivative = 1;
        } else if (strcmp(key, "array") == 0) {
            unsigned vr;
            unsigned long count;
            size_t j;
            if (sscanf(line, "array %u %lu", &vr, &count) != 2 || count == 0) setup_error("bad line: %s", line);
            for (j = 0; j < M.n && M.v[j].vr != vr; j++) continue;
            if (j == M.n) setup_error("array names value reference %u, which no variable line before it has", vr);
            M.v[j].count = (size_t)count;
        } else if (strcmp(key, "variable") == 0) {
            memset(&v, 0, sizeof v);
            if (sscanf(line, "variable %u %3s %31s %31s %31s %63s %63s %63s %95s", &v.vr, type, causality,
                       variability, initial, min, max, start, v.name) != 9)
                setup_error("bad line: %s", line);
            v.type = type[0];
            v.causality = parse_causality(causality);
            v.exact = strcmp(initial, "exact") == 0;
            v.min = strtod(min, NULL);
            v.max = strtod(max, NULL);
            v.start = strtod(start, NULL);
            v.offset = -1;
            v.count = 1;
            if (M.n == capacity) {
                capacity = capacity ? 2 * capacity : 64;
                M.v = (variable *)realloc(M.v, capacity * sizeof(variable));
                if (!M.v) setup_error("out of memory");
            }
            M.v[M.n++] = v;
        }
    }
    fclose(file);
    for (i = 0; i < M.n; i++) {
        const unsigned last = M.v[i].vr + (unsigned)M.v[i].count - 1u;
        if (last > max_vr) max_vr = last;
        n_values += M.v[i].count;
    }
    if (!M.n || !M.guid[0] || !(M.default_step > 0.0))
        setup_error("%s lacks the guid, default_step or variables", path);
    M.reals = (unsigned *)calloc(M.n, sizeof(unsigned));
    M.outputs = (unsigned *)calloc(M.n, sizeof(unsigned));
    M.real_value = (const variable **)calloc(n_values + 1, sizeof(variable *));
    M.output_value = (const variable **)calloc(n_values + 1, sizeof(variable *));
    M.inputs = (size_t *)calloc(M.n, sizeof(size_t));
    M.parameters = (size_t *)calloc(M.n, sizeof(size_t));
    if (!M.reals || !M.outputs || !M.real_value || !M.output_value || !M.inputs || !M.parameters)
        setup_error("out of memory");
    M.seed = M.solver = M.max_step = M.rtol = M.atol = -1;
    for (i = 0; i < M.n; i++) {
        const variable *v = &M.v[i];
        size_t j;
        if (v->type == 'R' && !v->derivative) { /* the values a state holds */
            M.reals[M.n_reals++] = v->vr;
            for (j = 0; j < v->count; j++) M.real_value[M.n_real_values++] = v;
        }
        if (v->type == 'R' && v->causality == OUTPUT) {
            M.outputs[M.n_outputs++] = v->vr;
            for (j = 0; j < v->count; j++) M.output_value[M.n_output_values++] = v;
        }
        if (v->type == 'R' && v->causality == INPUT) M.inputs[M.n_inputs++] = i;
        if (v->causality == PARAMETER && (v->type == 'R' || v->type == 'I')) M.parameters[M.n_parameters++] = i;
        if (strcmp(v->name, "seed") == 0 && v->type == 'I') M.seed = (long)i;
        if (strcmp(v->name, "solver") == 0) M.solver = (long)i;
        if (strcmp(v->name, "max_step") == 0) M.max_step = (long)i;
        if (strcmp(v->name, "rtol") == 0) M.rtol = (long)i;
        if (strcmp(v->name, "atol") == 0) M.atol = (long)i;
    }
    if (!M.n_parameters) setup_error("%s has no parameters", path);
    M.unknown_vr = max_vr + 7919u;
}

/* The one place where `pattern` stands in the serialized bytes, or -1 (none, or more than one). */
static long only_place(const unsigned char *bytes, size_t size, const void *pattern, size_t length)
{
    long found = -1;
    size_t at;
    for (at = SERIAL_HEADER + CLOCK_SIZE; at + length <= size - 8; at += 4) {
        if (memcmp(bytes + at, pattern, length) != 0) continue;
        if (found >= 0) return -1;
        found = (long)at;
    }
    return found;
}

/* A value of variable i that no other byte of a state is likely to hold, inside its range. */
static double probe_value(const variable *v, size_t i)
{
    return clamp(v->start + (double)(i + 1) * 0x1p-21 * (fabs(v->start) + 1.0), v->min, v->max);
}

/* Checks that the serialized state is laid out as this fuzzer expects, and finds where each variable
 * is kept in it: the given values by setting values no other byte holds, the calculated outputs by
 * their values after a few steps. */
static void learn_layout(worker *w)
{
    fuzz_case fc;
    instance *a;
    state_record *r;
    unsigned char *bytes;
    size_t i;
    int k;
    memset(&fc, 0, sizeof fc);
    fc.w = w;
    fc.next_label = 'A';
    fc.r.s = 1;
    w->scenario = "layout";
    if (!(a = add_instance(&fc))) setup_error("%s failed", S->name[FMI_INSTANTIATE_CO_SIMULATION]);
    {
        call c;
        size_t size = 0;
        void *s = NULL;
        uint64_t checksum;
        /* FMI 3.0 takes the experiment when initialization starts: the state is taken in Initialization Mode */
        const int probed_phase = S->setup_experiment ? INSTANTIATED : INITIALIZATION;
        if (setup(&fc, a, 1234.5, 1, 98765.25) != FMI_OK) setup_error("the experiment was refused");
        for (i = 0; i < M.n; i++) {
            variable *v = &M.v[i];
            if (!settable(v, INSTANTIATED)) continue;
            if (v->type == 'R')
                set_one(&fc, a, v, probe_value(v, i));
            else if (v->type == 'I')
                set_one(&fc, a, v, 700001.0 + (double)i);
        }
        if (probed_phase == INITIALIZATION && enter_initialization(&fc, a) != FMI_OK)
            setup_error("%s failed", S->name[FMI_ENTER_INITIALIZATION]);
        begin(w, &c, S->name[FMI_GET_STATE], "A");
        end(&c, S->get_state(a->c, &s), MUST_OK);
        begin(w, &c, S->name[FMI_SERIALIZED_SIZE], "A");
        end(&c, S->serialized_size(a->c, s, &size), MUST_OK);
        if (size <= SERIAL_HEADER + CLOCK_SIZE + 8) setup_error("a serialized state of %lu bytes", (unsigned long)size);
        bytes = (unsigned char *)malloc(size);
        if (!bytes) setup_error("out of memory");
        begin(w, &c, S->name[FMI_SERIALIZE], "A");
        end(&c, S->serialize(a->c, s, bytes, size), MUST_OK);
        if (read_double(bytes, SERIAL_HEADER + CLOCK_TIME) != 1234.5 ||
            read_double(bytes, SERIAL_HEADER + CLOCK_STOP) != 98765.25 ||
            read_double(bytes, SERIAL_HEADER + CLOCK_LAST_SUCCESSFUL) != 1234.5 ||
            read_int(bytes, SERIAL_HEADER + CLOCK_STOP_DEFINED) != 1 ||
            read_int(bytes, SERIAL_HEADER + CLOCK_PHASE) != probed_phase)
            setup_error("the serialized state is not laid out as this fuzzer expects: update its CLOCK_ offsets");
        memcpy(&checksum, bytes + size - 8, sizeof checksum);
        if (fnv1a(bytes, size - 8) != checksum)
            setup_error("the serialized state's checksum is not FNV-1a of the bytes before it");
        M.state_size = size;
        for (i = 0; i < M.n; i++) {
            variable *v = &M.v[i];
            if (!settable(v, INSTANTIATED)) continue;
            if (v->type == 'R') {
                const double x = probe_value(v, i);
                v->offset = only_place(bytes, size, &x, sizeof x);
            } else if (v->type == 'I') {
                const int x = 700001 + (int)i;
                v->offset = only_place(bytes, size, &x, sizeof x);
            }
        }
        free(bytes);
        begin(w, &c, S->name[FMI_FREE_STATE], "A");
        end(&c, S->free_state(a->c, &s), MUST_OK);
    }
    reset(&fc, a);
    bring_up(&fc, a, M.start_time);
    for (k = 0; k < 3 && a->phase == STEP_COMPLETE; k++) {
        set_inputs(&fc, a, 0, k);
        do_step(&fc, a, a->time, M.default_step);
    }
    r = get_state(&fc, a, 0);
    if (r && r->values && (bytes = serialize(&fc, a, (int)(r - a->states))) != NULL) {
        for (i = 0; i < M.n; i++) {
            variable *v = &M.v[i];
            size_t j;
            if (v->type != 'R' || v->causality != OUTPUT || v->exact) continue;
            for (j = 0; j < M.n_real_values && M.real_value[j] != v; j++) continue;
            if (j < M.n_real_values && r->values[j] != 0.0)
                v->offset = only_place(bytes, M.state_size, &r->values[j], 8);
        }
        free(bytes);
    }
    free_instance(&fc, 0);
    w->scenario = NULL;
}

/* ---- main ---- */

static void usage(const char *program)
{
    fprintf(stderr,
            "usage: %s <binary.so> <variables.txt> [--seed N] [--seconds S] [--threads T] [--instances N]\n"
            "          [--hang-seconds S] [--scenario NAME] [--replay SEED:CASE] [--trace]\n",
            program);
    exit(2);
}

int main(int argc, char **argv)
{
    void *library;
    const char *missing;
    double seconds = 10.0;
    int threads = 2, i, replay = 0, echo = 0;
    unsigned long long replay_seed = 0;
    unsigned long replay_case = 0;
    pthread_t dog;
    run_seed = 1;
    if (argc < 3) usage(argv[0]);
    program_path = argv[0];
    binary_path = argv[1];
    variables_path = argv[2];
    for (i = 3; i < argc; i++) {
        const char *value = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(argv[i], "--trace") == 0) echo = 1;
        else if (!value) usage(argv[0]);
        else if (strcmp(argv[i], "--seed") == 0) run_seed = strtoull(argv[++i], NULL, 10);
        else if (strcmp(argv[i], "--seconds") == 0) seconds = strtod(argv[++i], NULL);
        else if (strcmp(argv[i], "--threads") == 0) threads = atoi(argv[++i]);
        else if (strcmp(argv[i], "--instances") == 0) max_instances = (unsigned)strtoul(argv[++i], NULL, 10);
        else if (strcmp(argv[i], "--hang-seconds") == 0) hang_seconds = strtod(argv[++i], NULL);
        else if (strcmp(argv[i], "--scenario") == 0) {
            for (only_scenario = 0; only_scenario < N_SCENARIOS; only_scenario++)
                if (strcmp(argv[i + 1], scenario_names[only_scenario]) == 0) break;
            if (only_scenario == N_SCENARIOS) usage(argv[0]);
            i++;
        }
        else if (strcmp(argv[i], "--replay") == 0) {
            if (sscanf(argv[++i], "%llu:%lu", &replay_seed, &replay_case) != 2) usage(argv[0]);
            replay = 1;
        } else usage(argv[0]);
    }
    if (threads < 1 || threads > 64 || max_instances < 2) usage(argv[0]);
    read_variables(variables_path);
    library = dlopen(binary_path, RTLD_NOW | RTLD_LOCAL);
    if (!library) setup_error("dlopen(%s): %s", binary_path, dlerror());
    if ((S = fmi_standard_load(library, &missing)) == NULL) setup_error("the binary does not export %s", missing);

    n_workers = replay ? 1 : threads;
    workers = (worker *)calloc((size_t)n_workers, sizeof(worker));
    if (!workers) setup_error("out of memory");
    for (i = 0; i < n_workers; i++) {
        worker *w = &workers[i];
        w->id = i;
        w->echo = echo;
        pthread_mutex_init(&w->lock, NULL);
        fmi_host_init(&w->host, w, logger);
    }
    __sanitizer_set_death_callback(on_sanitizer_report);
    run_started = wall_now();
    pthread_getcpuclockid(pthread_self(), &workers[0].cpu_clock);
    if (pthread_create(&dog, NULL, watchdog, NULL) != 0) setup_error("pthread_create");
    learn_layout(&workers[0]);

    if (replay) {
        run_case(&workers[0], replay_seed, replay_case);
    } else {
        deadline = wall_now() + seconds;
        printf("fuzzer: seed %llu, %d thread(s), %.0f s, up to %u instances at once\n",
               (unsigned long long)run_seed, n_workers, seconds, max_instances);
        for (i = 0; i < n_workers; i++)
            if (pthread_create(&workers[i].thread, NULL, work, &workers[i]) != 0) setup_error("pthread_create");
        for (i = 0; i < n_workers; i++) pthread_join(workers[i].thread, NULL);
    }
    pthread_mutex_lock(&done_lock);
    all_done = 1;
    pthread_mutex_unlock(&done_lock);
    pthread_join(dog, NULL);
    print_summary(run_started);
    for (i = 0; i < n_workers; i++)
        if (workers[i].abandoned) {
            /* Instances were left unfreed on purpose (freeing them could crash): skip the leak check. */
            fflush(stdout);
            _exit(1);
        }
    /* The library stays loaded: LeakSanitizer runs at exit and symbolizes leaks only in modules still mapped. */
    return total_findings ? 1 : 0;
}
