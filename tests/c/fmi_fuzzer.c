/* A seeded, reproducible fuzzer of the FMI 2.0 API (Co-Simulation and Model Exchange) of one vesselfmu FMU
 * binary built with AddressSanitizer and UBSan (tests/fmi/test_fuzzer.py builds it and runs it on every FMU).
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
 *
 * Oracles (each violation is a finding, printed with its reproducer and the last calls of its case):
 *   - no sanitizer report, no crash (the sanitizer's death callback prints the cases that were running);
 *   - no hang: a call still running after --hang-seconds of wall time ends the run; a call that takes
 *     more than a second of its thread's CPU time is a finding (a DoStep of the default step must never);
 *   - every status is fmi2OK, fmi2Warning, fmi2Discard or fmi2Error; a call the state machine or its
 *     arguments forbid returns fmi2Error; fmi2Error comes with a logged line that names the function,
 *     and fmi2OK with none;
 *   - a call that returns fmi2OK never leaves NaN or Inf in an output (after initialization every
 *     output; before it, the outputs the FMU calculates);
 *   - what the layer serialized it deserializes again, in the same and in another instance, and the
 *     restored instance reads back the values it had;
 *   - fmi2LastSuccessfulTime is t + h, later than t, after a DoStep(t, h) that returned fmi2OK;
 *   - Model Exchange: fmi2GetDerivatives gives the same bits twice at one state, finite when fmi2OK;
 *     fmi2GetContinuousStates gives back what fmi2SetContinuousStates set; nominals are positive;
 *   - an FMU state is refused by an instance that did not make it;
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

#include "fmi_api.h"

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
    fmi2ValueReference vr;
    char type; /* 'R', 'I' or 'B' */
    int causality;
    int exact; /* initial="exact": a start value that may be set before initialization ends */
    double min, max, start;
    long offset; /* byte offset in the serialized state, -1 where not found */
    int state;      /* a continuous state of Model Exchange */
    int derivative; /* der(x) of one: computed when read */
} variable;

typedef struct {
    char guid[128];
    double default_step, start_time;
    variable *v;
    size_t n;
    fmi2ValueReference *reals; /* every Real, in table order */
    size_t n_reals;
    fmi2ValueReference *outputs; /* every Real output */
    int *output_exact;
    size_t n_outputs;
    size_t *inputs, n_inputs;         /* indices of the Real inputs */
    size_t *parameters, n_parameters; /* indices of the Real and Integer parameters */
    long seed, solver, max_step, rtol, atol; /* indices of these parameters, or -1 */
    fmi2ValueReference unknown_vr;   /* a value reference no variable has */
    size_t state_size;               /* of a serialized state */
    size_t nx;                       /* continuous states of Model Exchange; 0: Co-Simulation only */
} model;

static model M;
static fmi2_api F;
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
    fmi2CallbackFunctions callbacks;
    uint64_t seed;
    unsigned long case_index;
    const char *scenario;
    int echo; /* print every call as it is made (--trace) */
    /* the logger's view */
    int errors;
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

static void logger(fmi2ComponentEnvironment environment, fmi2String instance_name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    worker *w = (worker *)environment;
    char text[1024];
    va_list args;
    (void)instance_name;
    (void)category;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "(null message)", args);
    va_end(args);
    if (status == fmi2Error || status == fmi2Fatal) {
        w->errors++;
        snprintf(w->last_error, sizeof w->last_error, "%s", text);
    }
    if (w->echo) printf("      log %s: %s\n", fmi2_status_name(status), text);
}

/* ---- one FMI call: traced, timed, and judged ---- */

enum { MUST_OK, MUST_FAIL, EITHER };

typedef struct {
    worker *w;
    const char *function;
    int errors_before;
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

/* The end of a call whose result is not an fmi2Status (fmi2Instantiate, fmi2FreeInstance). */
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

static int is_status(fmi2Status s) { return s == fmi2OK || s == fmi2Warning || s == fmi2Discard || s == fmi2Error; }

static fmi2Status end(call *k, fmi2Status status, int expectation)
{
    worker *w = k->w;
    char result[64];
    snprintf(result, sizeof result, " -> %s", fmi2_status_name(status));
    end_untimed(k, result);
    if (!is_status(status)) {
        finding(w, "bad status", "%s returned %s (%d)", k->function, fmi2_status_name(status), (int)status);
        return status;
    }
    if (status == fmi2Error) {
        if (w->errors == k->errors_before)
            finding(w, "silent error", "%s returned fmi2Error without logging an error", k->function);
        else if (!strstr(w->last_error, k->function))
            finding(w, "error names another function", "%s returned fmi2Error; its log line \"%s\" does not name it",
                    k->function, w->last_error);
    } else if (w->errors != k->errors_before) {
        finding(w, "error logged on success", "%s returned %s but logged the error \"%s\"", k->function,
                fmi2_status_name(status), w->last_error);
    }
    if (expectation == MUST_FAIL && status != fmi2Error)
        finding(w, "forbidden call accepted", "%s returned %s where the standard asks for fmi2Error", k->function,
                fmi2_status_name(status));
    if (expectation == MUST_OK && status != fmi2OK)
        finding(w, "legal call refused", "%s returned %s (log: \"%s\")", k->function, fmi2_status_name(status),
                w->errors != k->errors_before ? w->last_error : "");
    return status;
}

/* ---- the fuzzer's model of each instance and of the FMU states it made ---- */

typedef struct {
    fmi2FMUstate s;
    int phase, initialized, stop_defined;
    double time, stop;
    double *values; /* every Real as read right after the state was taken, or NULL */
} state_record;

typedef struct {
    fmi2Component c;
    char label;
    int me; /* instantiated for Model Exchange */
    int phase;
    int initialized; /* left fmi2ExitInitializationMode since the last reset: every output is computed */
    int stop_defined;
    double time, stop;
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

static void after(instance *in, fmi2Status status)
{
    if (status == fmi2Error) in->phase = ERROR_STATE;
}

static const variable *find(fmi2ValueReference vr)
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
    fmi2Component c;
    char name[32];
    snprintf(name, sizeof name, "%c", fc->next_label);
    begin(W(fc), &k, "fmi2Instantiate", "\"%s\", %s", name, me ? "fmi2ModelExchange" : "fmi2CoSimulation");
    c = F.instantiate(name, me ? fmi2ModelExchange : fmi2CoSimulation, M.guid, "", &W(fc)->callbacks, fmi2False,
                      fmi2False);
    end_untimed(&k, c ? " -> an instance" : " -> NULL");
    if (!c) {
        finding(W(fc), "legal call refused", "fmi2Instantiate returned NULL for a valid GUID");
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
    begin(W(fc), &k, "fmi2FreeInstance", "%c", in->label);
    F.freeInstance(in->c);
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

static fmi2Status setup(fuzz_case *fc, instance *in, double start, int stop_defined, double stop)
{
    call k;
    fmi2Status s;
    int expectation = in_phase(in, INSTANTIATED);
    begin(W(fc), &k, "fmi2SetupExperiment", "%c, start %.17g, stop %s%.17g", in->label, start,
          stop_defined ? "" : "(undefined) ", stop);
    s = end(&k, F.setupExperiment(in->c, fmi2False, 0.0, start, stop_defined ? fmi2True : fmi2False, stop),
            expectation);
    after(in, s);
    if (s == fmi2OK) {
        in->time = start;
        in->stop_defined = stop_defined;
        in->stop = stop_defined ? stop : 0.0;
    }
    return s;
}

/* A call that only moves the instance from one state to the next (`allowed`: the states it may be made in,
 * 0 for all of them). Every such function of the API has this type. */
typedef fmi2Status phase_change(fmi2Component);

static fmi2Status change_phase(fuzz_case *fc, instance *in, const char *function, phase_change *f, int allowed,
                               int to)
{
    call k;
    fmi2Status s;
    const int expectation = allowed ? in_phase(in, allowed) : MUST_OK;
    begin(W(fc), &k, function, "%c", in->label);
    s = end(&k, f(in->c), expectation);
    after(in, s);
    if (s == fmi2OK) in->phase = to;
    return s;
}

static fmi2Status enter_initialization(fuzz_case *fc, instance *in)
{
    return change_phase(fc, in, "fmi2EnterInitializationMode", F.enterInitializationMode, INSTANTIATED,
                        INITIALIZATION);
}

static void check_outputs(fuzz_case *fc, instance *in, const char *after_what);

static fmi2Status exit_initialization(fuzz_case *fc, instance *in)
{
    const fmi2Status s = change_phase(fc, in, "fmi2ExitInitializationMode", F.exitInitializationMode,
                                      INITIALIZATION, in->me ? EVENT_MODE : STEP_COMPLETE);
    if (s == fmi2OK) {
        in->initialized = 1;
        check_outputs(fc, in, "fmi2ExitInitializationMode");
    }
    return s;
}

static fmi2Status terminate(fuzz_case *fc, instance *in)
{
    return change_phase(fc, in, "fmi2Terminate", F.terminate, RUNNING, TERMINATED);
}

static fmi2Status reset(fuzz_case *fc, instance *in)
{
    const fmi2Status s = change_phase(fc, in, "fmi2Reset", F.reset, 0, INSTANTIATED);
    if (s == fmi2OK) {
        in->initialized = 0;
        in->time = 0.0;
        in->stop_defined = 0;
        in->stop = 0.0;
    }
    return s;
}

/* Reads every Real output; after initialization each must be finite, before it those the FMU calculates. */
static void check_outputs(fuzz_case *fc, instance *in, const char *after_what)
{
    double *y;
    call k;
    fmi2Status s;
    size_t i;
    int expectation;
    if (M.n_outputs == 0 || !(in->phase & (INITIALIZATION | RUNNING | TERMINATED | ERROR_STATE))) return;
    /* Pure reads after initialization; in Initialization Mode a read computes the outputs, which may fail, and
     * so in Model Exchange at the states and inputs the master set. */
    expectation = in->phase == INITIALIZATION || in->me ? EITHER : MUST_OK;
    y = (double *)malloc(M.n_outputs * sizeof(double));
    if (!y) return;
    begin(W(fc), &k, "fmi2GetReal", "%c, the %lu outputs", in->label, (unsigned long)M.n_outputs);
    s = end(&k, F.getReal(in->c, M.outputs, M.n_outputs, y), expectation);
    after(in, s);
    if (s == fmi2OK)
        for (i = 0; i < M.n_outputs; i++) {
            const variable *v = find(M.outputs[i]);
            if (!isfinite(y[i]) && (in->initialized || !M.output_exact[i])) {
                finding(W(fc), "non-finite output", "output %s = %g read with fmi2OK (instance %c, %s, after %s)",
                        v ? v->name : "?", y[i], in->label, phase_name(in->phase), after_what);
                break;
            }
        }
    free(y);
}

static fmi2Status do_step(fuzz_case *fc, instance *in, double t, double h)
{
    call k;
    fmi2Status s;
    double last = NAN;
    int expectation = in_phase(in, STEP_COMPLETE);
    const double tolerance = 1e-6 * (1.0 + fabs(in->time));
    if (expectation == EITHER && in->phase != UNKNOWN) {
        if (!(h > 0.0) || !isfinite(h) || !isfinite(t) || !(fabs(t - in->time) <= tolerance)) expectation = MUST_FAIL;
        else if (in->stop_defined && t + h > in->stop + 1e-9 * (1.0 + fabs(in->stop))) expectation = MUST_FAIL;
    }
    begin(W(fc), &k, "fmi2DoStep", "%c, %.17g, %.17g", in->label, t, h);
    s = end(&k, F.doStep(in->c, t, h, fmi2False), expectation);
    after(in, s);
    if (s != fmi2OK) return s;
    begin(W(fc), &k, "fmi2GetRealStatus", "%c, fmi2LastSuccessfulTime", in->label);
    s = end(&k, F.getRealStatus(in->c, fmi2LastSuccessfulTime, &last), MUST_OK);
    after(in, s);
    if (s == fmi2OK && !(last == t + h && last > t))
        finding(W(fc), "time stands still",
                "fmi2DoStep(%.17g, %.17g) returned fmi2OK, but fmi2LastSuccessfulTime is %.17g (t + h = %.17g)", t,
                h, last, t + h);
    in->time = t + h;
    check_outputs(fc, in, "fmi2DoStep");
    return fmi2OK;
}

/* The Real outputs into y, read as a step left them (1 if they could be). */
static int read_outputs(fuzz_case *fc, instance *in, double *y)
{
    call k;
    fmi2Status s;
    begin(W(fc), &k, "fmi2GetReal", "%c, the %lu outputs", in->label, (unsigned long)M.n_outputs);
    s = end(&k, F.getReal(in->c, M.outputs, M.n_outputs, y), MUST_OK);
    after(in, s);
    return s == fmi2OK;
}

/* Every Real value, as it reads now (NULL if it cannot be read in this state). */
static double *read_all_reals(fuzz_case *fc, instance *in)
{
    double *values;
    call k;
    fmi2Status s;
    if (!(in->phase & (RUNNING | TERMINATED | ERROR_STATE))) return NULL;
    values = (double *)malloc((M.n_reals + 1) * sizeof(double));
    if (!values) return NULL;
    begin(W(fc), &k, "fmi2GetReal", "%c, all %lu Reals", in->label, (unsigned long)M.n_reals);
    s = end(&k, F.getReal(in->c, M.reals, M.n_reals, values), in->me ? EITHER : MUST_OK);
    after(in, s);
    if (s != fmi2OK) {
        free(values);
        return NULL;
    }
    return values;
}

static state_record *get_state(fuzz_case *fc, instance *in, int reuse)
{
    call k;
    fmi2Status s;
    state_record *r;
    fmi2FMUstate state;
    int slot;
    if (reuse && in->n_states > 0) {
        slot = (int)below(&fc->r, (unsigned)in->n_states);
    } else {
        if (in->n_states >= MAX_STATES) return NULL;
        slot = in->n_states;
    }
    state = slot < in->n_states ? in->states[slot].s : NULL;
    begin(W(fc), &k, "fmi2GetFMUstate", "%c, %s", in->label, state ? "its own state again" : "&NULL");
    s = end(&k, F.getFMUstate(in->c, &state), EITHER);
    after(in, s);
    if (s != fmi2OK) return NULL;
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
    fmi2Status s;
    const state_record *r = &in->states[slot];
    begin(W(fc), &k, "fmi2SetFMUstate", "%c, its state %d", in->label, slot);
    s = end(&k, F.setFMUstate(in->c, r->s), MUST_OK);
    after(in, s);
    if (s != fmi2OK) return;
    in->phase = r->phase;
    in->initialized = r->initialized;
    in->time = r->time;
    in->stop_defined = r->stop_defined;
    in->stop = r->stop;
    if (r->values) {
        double *now = read_all_reals(fc, in);
        size_t i;
        if (now && memcmp(now, r->values, M.n_reals * sizeof(double)) != 0) {
            for (i = 0; i < M.n_reals && memcmp(&now[i], &r->values[i], sizeof(double)) == 0; i++) continue;
            finding(W(fc), "restored state differs", "after fmi2SetFMUstate Real vr %u reads %a, it read %a when taken",
                    (unsigned)M.reals[i], now[i], r->values[i]);
        }
        free(now);
    }
    check_outputs(fc, in, "fmi2SetFMUstate");
}

static void free_state(fuzz_case *fc, instance *in, int slot)
{
    call k;
    fmi2Status s;
    fmi2FMUstate state = in->states[slot].s;
    begin(W(fc), &k, "fmi2FreeFMUstate", "%c, its state %d", in->label, slot);
    s = end(&k, F.freeFMUstate(in->c, &state), MUST_OK);
    after(in, s);
    if (s == fmi2OK) {
        if (state != NULL) finding(W(fc), "legal call refused", "fmi2FreeFMUstate left the pointer non-NULL");
        drop_state(in, slot);
    }
}

/* The serialized bytes of a state of `in` (NULL when refused). */
static unsigned char *serialize(fuzz_case *fc, instance *in, int slot)
{
    call k;
    fmi2Status s;
    size_t size = 0;
    unsigned char *bytes;
    begin(W(fc), &k, "fmi2SerializedFMUstateSize", "%c, its state %d", in->label, slot);
    s = end(&k, F.serializedFMUstateSize(in->c, in->states[slot].s, &size), MUST_OK);
    after(in, s);
    if (s != fmi2OK) return NULL;
    if (size != M.state_size) {
        finding(W(fc), "legal call refused", "fmi2SerializedFMUstateSize gave %lu bytes, earlier %lu",
                (unsigned long)size, (unsigned long)M.state_size);
        return NULL;
    }
    bytes = (unsigned char *)malloc(size);
    if (!bytes) return NULL;
    begin(W(fc), &k, "fmi2SerializeFMUstate", "%c, its state %d, %lu bytes", in->label, slot, (unsigned long)size);
    s = end(&k, F.serializeFMUstate(in->c, in->states[slot].s, (fmi2Byte *)bytes, size), MUST_OK);
    after(in, s);
    if (s != fmi2OK) {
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
    fmi2Status s;
    fmi2FMUstate state = NULL;
    state_record described = *r, *made;
    /* `r` may be a record of `in`, which making room below can move or free: keep a copy. */
    described.values = NULL;
    if (r->values && (described.values = (double *)malloc(M.n_reals * sizeof(double))) != NULL)
        memcpy(described.values, r->values, M.n_reals * sizeof(double));
    if (in->n_states >= MAX_STATES) free_state(fc, in, 0);
    begin(W(fc), &k, "fmi2DeSerializeFMUstate", "%c, %s, %lu bytes", in->label, what, (unsigned long)size);
    s = end(&k, F.deSerializeFMUstate(in->c, (const fmi2Byte *)bytes, size, &state),
            expectation == READ_BACK ? EITHER : expectation);
    after(in, s);
    if (s != fmi2OK && expectation == READ_BACK)
        finding(W(fc), "serialized state not read back",
                "fmi2DeSerializeFMUstate refused the bytes fmi2SerializeFMUstate wrote for a state taken in %s (log: "
                "\"%s\")", phase_name(described.phase), W(fc)->last_error);
    if (s != fmi2OK) {
        if (state != NULL) finding(W(fc), "state made on refusal", "a refused fmi2DeSerializeFMUstate made a state");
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

static void describe_values(char *text, size_t size, const fmi2ValueReference *vr, const double *value,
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

/* The expectation of a fmi2Set<type> call on these references in the instance's state. */
static int set_expectation(const instance *in, const fmi2ValueReference *vr, size_t n, char type)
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

/* fmi2SetReal or fmi2SetInteger of one to three values, mostly of variables the state lets be set. */
static void set_values(fuzz_case *fc, instance *in, char type, double p_bad)
{
    fmi2ValueReference vr[3];
    double real[3];
    fmi2Integer integer[3];
    char text[TRACE_WIDTH];
    size_t n = 1 + below(&fc->r, 3), i;
    call k;
    fmi2Status s;
    int expectation;
    for (i = 0; i < n; i++) {
        const variable *v = pick_variable(fc, in, type);
        vr[i] = chance(&fc->r, 0.03) ? M.unknown_vr : v->vr;
        real[i] = any_real(&fc->r, v, p_bad);
        integer[i] = any_integer(&fc->r, v);
    }
    expectation = set_expectation(in, vr, n, type);
    describe_values(text, sizeof text, vr, real, type == 'I' ? integer : NULL, n);
    begin(W(fc), &k, type == 'I' ? "fmi2SetInteger" : "fmi2SetReal", "%c, %s", in->label, text);
    s = end(&k, type == 'I' ? F.setInteger(in->c, vr, n, integer) : F.setReal(in->c, vr, n, real), expectation);
    after(in, s);
}

/* No vesselfmu FMU has a Boolean or String variable: every reference is refused. */
static void set_boolean_or_string(fuzz_case *fc, instance *in)
{
    const variable *v = &M.v[below(&fc->r, (unsigned)M.n)];
    const fmi2Boolean b = (fmi2Boolean)below(&fc->r, 3);
    const fmi2String text = "x";
    int expectation = in_phase(in, INSTANTIATED | INITIALIZATION | RUNNING);
    call k;
    fmi2Status s;
    if (expectation == EITHER && in->phase != UNKNOWN && v->type != 'B') expectation = MUST_FAIL;
    if (chance(&fc->r, 0.5)) {
        begin(W(fc), &k, "fmi2SetBoolean", "%c, %u %s = %d", in->label, (unsigned)v->vr, v->name, (int)b);
        s = end(&k, F.setBoolean(in->c, &v->vr, 1, &b), expectation);
    } else {
        if (in->phase != UNKNOWN && expectation == EITHER) expectation = MUST_FAIL;
        begin(W(fc), &k, "fmi2SetString", "%c, %u %s = \"x\"", in->label, (unsigned)v->vr, v->name);
        s = end(&k, F.setString(in->c, &v->vr, 1, &text), expectation);
    }
    after(in, s);
}

static void get_values(fuzz_case *fc, instance *in)
{
    const variable *v = &M.v[below(&fc->r, (unsigned)M.n)];
    const fmi2ValueReference vr = chance(&fc->r, 0.05) ? M.unknown_vr : v->vr;
    const variable *found = find(vr);
    int expectation = in_phase(in, INITIALIZATION | RUNNING | TERMINATED | ERROR_STATE);
    unsigned which = below(&fc->r, 4);
    const char *function = which == 0 ? "fmi2GetReal" : which == 1 ? "fmi2GetInteger"
                         : which == 2 ? "fmi2GetBoolean" : "fmi2GetString";
    const char type = which == 0 ? 'R' : which == 1 ? 'I' : which == 2 ? 'B' : 'S';
    double real = 0.0;
    fmi2Integer integer = 0;
    fmi2Boolean boolean = 0;
    fmi2String string = NULL;
    call k;
    fmi2Status s;
    if (expectation == EITHER && in->phase != UNKNOWN) {
        if (!found || found->type != type) expectation = MUST_FAIL;
        /* A derivative is computed when read, at a state where the model may not give one, and so are
         * Model Exchange's outputs at the states and inputs the master set. */
        else if (in->phase != INITIALIZATION && !found->derivative && !in->me) expectation = MUST_OK;
    }
    begin(W(fc), &k, function, "%c, %u %s", in->label, (unsigned)vr, found ? found->name : "(unknown)");
    switch (which) {
    case 0: s = F.getReal(in->c, &vr, 1, &real); break;
    case 1: s = F.getInteger(in->c, &vr, 1, &integer); break;
    case 2: s = F.getBoolean(in->c, &vr, 1, &boolean); break;
    default: s = F.getString(in->c, &vr, 1, &string); break;
    }
    s = end(&k, s, expectation);
    after(in, s);
    if (s == fmi2OK && which == 0 && found && (found->causality == OUTPUT || found->derivative) &&
        !isfinite(real) && (in->initialized || !found->exact))
        finding(W(fc), "non-finite output", "%s = %g read with fmi2OK (instance %c, %s)", found->name, real,
                in->label, phase_name(in->phase));
}

/* Calls with a NULL array or result where the count says there is one: each must be refused. */
static void null_arguments(fuzz_case *fc, instance *in)
{
    const fmi2ValueReference vr = M.v[0].vr;
    double real = 0.0;
    size_t size = 0;
    fmi2FMUstate none = NULL;
    unsigned which = below(&fc->r, 12);
    call k;
    fmi2Status s;
    const char *function;
    static const char *const names[] = {
        "fmi2GetReal", "fmi2GetReal", "fmi2SetReal", "fmi2SetReal", "fmi2GetInteger", "fmi2SetInteger",
        "fmi2SetDebugLogging", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2SerializedFMUstateSize",
        "fmi2DeSerializeFMUstate", "fmi2GetRealStatus"};
    function = names[which];
    begin(W(fc), &k, function, "%c, a NULL argument (variant %u)", in->label, which);
    switch (which) {
    case 0: s = F.getReal(in->c, NULL, 1, &real); break;
    case 1: s = F.getReal(in->c, &vr, 1, NULL); break;
    case 2: s = F.setReal(in->c, NULL, 1, &real); break;
    case 3: s = F.setReal(in->c, &vr, 1, NULL); break;
    case 4: s = F.getInteger(in->c, &vr, 2, NULL); break;
    case 5: s = F.setInteger(in->c, NULL, 2, NULL); break;
    case 6: s = F.setDebugLogging(in->c, fmi2True, 2, NULL); break;
    case 7: s = F.getFMUstate(in->c, NULL); break;
    case 8: s = F.setFMUstate(in->c, NULL); break;
    case 9: s = F.serializedFMUstateSize(in->c, NULL, &size); break;
    case 10: s = F.deSerializeFMUstate(in->c, NULL, M.state_size, &none); break;
    default: s = F.getRealStatus(in->c, fmi2LastSuccessfulTime, NULL); break;
    }
    s = end(&k, s, MUST_FAIL);
    after(in, s);
}

static void debug_logging(fuzz_case *fc, instance *in)
{
    static const fmi2String names[] = {"logStatusError", "logStatusWarning", "logCalls", "logEverything", ""};
    fmi2String chosen[2];
    size_t n = below(&fc->r, 3), i;
    const fmi2Boolean on = (fmi2Boolean)below(&fc->r, 2);
    call k;
    fmi2Status s;
    for (i = 0; i < n; i++) chosen[i] = names[below(&fc->r, sizeof names / sizeof names[0])];
    begin(W(fc), &k, "fmi2SetDebugLogging", "%c, %s, %lu categories%s%s", in->label, on ? "on" : "off",
          (unsigned long)n, n ? ": " : "", n ? chosen[0] : "");
    s = end(&k, F.setDebugLogging(in->c, on, n, chosen), EITHER);
    after(in, s);
}

static void status_query(fuzz_case *fc, instance *in)
{
    const int expectation = in_phase(in, STEP_COMPLETE | TERMINATED);
    const unsigned which = below(&fc->r, 5);
    const fmi2StatusKind kind = (fmi2StatusKind)below(&fc->r, 4);
    fmi2Status status_value = fmi2OK;
    fmi2Real real = 0.0;
    fmi2Integer integer = 0;
    fmi2Boolean boolean = 0;
    fmi2String string = NULL;
    static const char *const names[] = {"fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
                                        "fmi2GetBooleanStatus", "fmi2GetStringStatus"};
    call k;
    fmi2Status s;
    begin(W(fc), &k, names[which], "%c, kind %d", in->label, (int)kind);
    switch (which) {
    case 0: s = F.getStatus(in->c, kind, &status_value); break;
    case 1: s = F.getRealStatus(in->c, kind, &real); break;
    case 2: s = F.getIntegerStatus(in->c, kind, &integer); break;
    case 3: s = F.getBooleanStatus(in->c, kind, &boolean); break;
    default: s = F.getStringStatus(in->c, kind, &string); break;
    }
    s = end(&k, s, expectation);
    after(in, s);
}

/* Capabilities no vesselfmu FMU declares: each call is refused. */
static void unsupported(fuzz_case *fc, instance *in)
{
    const unsigned which = below(&fc->r, 2);
    fmi2Real value = 0.0;
    const fmi2ValueReference vr = M.v[0].vr;
    static const char *const names[] = {"fmi2CancelStep", "fmi2GetDirectionalDerivative"};
    call k;
    fmi2Status s;
    begin(W(fc), &k, names[which], "%c", in->label);
    s = which == 0 ? F.cancelStep(in->c) : F.getDirectionalDerivative(in->c, &vr, 1, &vr, 1, &value, &value);
    s = end(&k, s, MUST_FAIL);
    after(in, s);
}

/* The derivatives of inputs (first-order hold over the next step) and of the outputs that are states: order
 * 1 of a model integrated by a solver (which has Model Exchange too); any other order, variable or value, and
 * every such call of a generator, is refused. */
static void input_or_output_derivative(fuzz_case *fc, instance *in)
{
    const int input = chance(&fc->r, 0.6);
    const variable *v = input && M.n_inputs && chance(&fc->r, 0.8) ? &M.v[M.inputs[below(&fc->r, (unsigned)M.n_inputs)]]
                                                                  : &M.v[below(&fc->r, (unsigned)M.n)];
    const fmi2Integer order = chance(&fc->r, 0.85) ? 1 : (fmi2Integer)below(&fc->r, 4) - 1;
    fmi2Real value = chance(&fc->r, 0.9) ? 0.1 * (fabs(v->start) + 1.0) * (2.0 * uniform(&fc->r) - 1.0)
                                        : bad_real(&fc->r, v);
    const int fine = M.nx > 0 && order == 1 && v->type == 'R';
    call k;
    fmi2Status s;
    int expectation;
    if (input) {
        expectation = in_phase(in, INSTANTIATED | INITIALIZATION | STEP_COMPLETE);
        if (expectation == EITHER && in->phase != UNKNOWN)
            expectation = fine && v->causality == INPUT && isfinite(value) ? MUST_OK : MUST_FAIL;
        begin(W(fc), &k, "fmi2SetRealInputDerivatives", "%c, %u %s, order %d, %.17g", in->label, (unsigned)v->vr,
              v->name, (int)order, value);
        s = end(&k, F.setRealInputDerivatives(in->c, &v->vr, 1, &order, &value), expectation);
    } else {
        /* computed at the current state, where the model may have none: either, but finite when fmi2OK */
        expectation = in_phase(in, INITIALIZATION | STEP_COMPLETE | TERMINATED | ERROR_STATE);
        if (expectation == EITHER && in->phase != UNKNOWN && !(fine && v->causality == OUTPUT && v->state))
            expectation = MUST_FAIL;
        begin(W(fc), &k, "fmi2GetRealOutputDerivatives", "%c, %u %s, order %d", in->label, (unsigned)v->vr, v->name,
              (int)order);
        s = end(&k, F.getRealOutputDerivatives(in->c, &v->vr, 1, &order, &value), expectation);
        if (s == fmi2OK && !isfinite(value))
            finding(W(fc), "non-finite output", "the derivative of output %s = %g read with fmi2OK", v->name, value);
    }
    after(in, s);
}

/* fmi2Instantiate with something wrong: NULL, and (where there is a logger) a line naming it. */
static void bad_instantiation(fuzz_case *fc)
{
    fmi2CallbackFunctions no_allocator = W(fc)->callbacks;
    const unsigned which = below(&fc->r, 6);
    static const char *const what[] = {"a wrong GUID", "fmi2ModelExchange", "a NULL instance name",
                                       "an empty instance name", "NULL callbacks", "no allocateMemory"};
    fmi2Component c;
    call k;
    const int errors = W(fc)->errors;
    no_allocator.allocateMemory = NULL;
    begin(W(fc), &k, "fmi2Instantiate", "%s", what[which]);
    switch (which) {
    case 0:
        c = F.instantiate("x", fmi2CoSimulation, "{00000000-0000-0000-0000-000000000000}", "", &W(fc)->callbacks,
                          fmi2False, fmi2False);
        break;
    case 1: c = F.instantiate("x", fmi2ModelExchange, M.guid, "", &W(fc)->callbacks, fmi2False, fmi2False); break;
    case 2: c = F.instantiate(NULL, fmi2CoSimulation, M.guid, "", &W(fc)->callbacks, fmi2False, fmi2False); break;
    case 3: c = F.instantiate("", fmi2CoSimulation, M.guid, "", &W(fc)->callbacks, fmi2False, fmi2False); break;
    case 4: c = F.instantiate("x", fmi2CoSimulation, M.guid, "", NULL, fmi2False, fmi2False); break;
    default: c = F.instantiate("x", fmi2CoSimulation, M.guid, "", &no_allocator, fmi2False, fmi2False); break;
    }
    end_untimed(&k, c ? " -> an instance" : " -> NULL");
    if (c && which == 1 && M.nx > 0) { /* a model with Model Exchange: a legal instantiation */
        F.freeInstance(c);
    } else if (c) {
        finding(W(fc), "forbidden call accepted", "fmi2Instantiate with %s returned an instance", what[which]);
        F.freeInstance(c);
    } else if (which == 1 && M.nx > 0) {
        finding(W(fc), "legal call refused", "fmi2Instantiate for Model Exchange returned NULL (log: \"%s\")",
                W(fc)->last_error);
    } else if (which < 4 && (W(fc)->errors == errors || !strstr(W(fc)->last_error, "fmi2Instantiate"))) {
        finding(W(fc), "silent error", "fmi2Instantiate with %s returned NULL without a log line naming it",
                what[which]);
    }
}

/* ---- FMU states across instances ---- */

/* Another instance handed a state of `owner`: it must refuse, whatever it is asked to do with it. */
static void foreign_state(fuzz_case *fc, instance *owner, instance *other)
{
    const int slot = (int)below(&fc->r, (unsigned)owner->n_states);
    fmi2FMUstate state = owner->states[slot].s;
    const unsigned which = below(&fc->r, 5);
    static const char *const names[] = {"fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize",
                                        "fmi2SerializeFMUstate", "fmi2GetFMUstate"};
    unsigned char *buffer = (unsigned char *)malloc(M.state_size);
    size_t size = 0;
    call k;
    fmi2Status s;
    if (!buffer) return;
    begin(W(fc), &k, names[which], "%c, a state of %c", other->label, owner->label);
    switch (which) {
    case 0: s = F.setFMUstate(other->c, state); break;
    case 1: s = F.freeFMUstate(other->c, &state); break;
    case 2: s = F.serializedFMUstateSize(other->c, state, &size); break;
    case 3: s = F.serializeFMUstate(other->c, state, (fmi2Byte *)buffer, M.state_size); break;
    default: s = F.getFMUstate(other->c, &state); break;
    }
    s = end(&k, s, EITHER);
    after(other, s);
    free(buffer);
    if (s != fmi2Error) {
        finding(W(fc), "foreign FMU state accepted",
                "instance %c accepted a state that instance %c made: %s returned %s", other->label, owner->label,
                names[which], fmi2_status_name(s));
        fc->abandon = 1; /* the instances' bookkeeping may now be corrupt: freeing them could crash */
    }
}

/* ---- bringing an instance into a state ---- */

static fmi2Status set_one(fuzz_case *fc, instance *in, const variable *v, double value)
{
    call k;
    fmi2Status s;
    const int expectation = set_expectation(in, &v->vr, 1, v->type);
    if (v->type == 'I') {
        const fmi2Integer integer = (fmi2Integer)clamp(value, (double)INT_MIN, (double)INT_MAX);
        begin(W(fc), &k, "fmi2SetInteger", "%c, %u %s = %d", in->label, (unsigned)v->vr, v->name, (int)integer);
        s = end(&k, F.setInteger(in->c, &v->vr, 1, &integer), expectation);
    } else {
        begin(W(fc), &k, "fmi2SetReal", "%c, %u %s = %.17g", in->label, (unsigned)v->vr, v->name, value);
        s = end(&k, F.setReal(in->c, &v->vr, 1, &value), expectation);
    }
    after(in, s);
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
        case 10: set_boolean_or_string(fc, in); break;
        case 11: get_values(fc, in); break;
        case 12: check_outputs(fc, in, "a random sequence"); break;
        case 13: null_arguments(fc, in); break;
        case 14: debug_logging(fc, in); break;
        case 15: status_query(fc, in); break;
        case 16: if (chance(&fc->r, 0.3)) unsupported(fc, in); else input_or_output_derivative(fc, in); break;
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
        default: bad_instantiation(fc); break;
        }
    }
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
    double *y = (double *)calloc((size_t)n * (M.n_outputs + 1), sizeof(double));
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
        if (all[i].phase == STEP_COMPLETE) read_outputs(fc, &all[i], &y[(size_t)i * M.n_outputs]);
    for (check = 0; check < 2 && made > 0; check++) {
        instance alone;
        double *mine = (double *)calloc(M.n_outputs + 1, sizeof(double));
        i = below(&fc->r, made);
        if (!mine) break;
        if (all[i].phase == STEP_COMPLETE && instantiate(fc, &alone)) {
            bring_up_seeded(fc, &alone, i);
            for (k = 0; k < steps && alone.phase == STEP_COMPLETE; k++) {
                set_inputs(fc, &alone, (int)i, k);
                do_step(fc, &alone, alone.time, M.default_step);
            }
            if (alone.phase == STEP_COMPLETE && read_outputs(fc, &alone, mine)) {
                if (memcmp(mine, &y[(size_t)i * M.n_outputs], M.n_outputs * sizeof(double)) != 0)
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

static fmi2Status enter_event_mode(fuzz_case *fc, instance *in)
{
    return change_phase(fc, in, "fmi2EnterEventMode", F.enterEventMode, EVENT_MODE | CONTINUOUS_TIME, EVENT_MODE);
}

static fmi2Status enter_continuous_time_mode(fuzz_case *fc, instance *in)
{
    return change_phase(fc, in, "fmi2EnterContinuousTimeMode", F.enterContinuousTimeMode, EVENT_MODE,
                        CONTINUOUS_TIME);
}

/* One fmi2NewDiscreteStates; returns 1 while the FMU needs another. */
static int new_discrete_states(fuzz_case *fc, instance *in)
{
    call k;
    fmi2Status s;
    fmi2EventInfo info;
    memset(&info, 0x5a, sizeof info);
    begin(W(fc), &k, "fmi2NewDiscreteStates", "%c", in->label);
    s = end(&k, F.newDiscreteStates(in->c, &info), in_phase(in, EVENT_MODE) == EITHER ? MUST_OK : MUST_FAIL);
    after(in, s);
    if (s != fmi2OK) return 0;
    if (info.terminateSimulation != fmi2False || info.nominalsOfContinuousStatesChanged != fmi2False ||
        info.nextEventTimeDefined != fmi2False ||
        (info.newDiscreteStatesNeeded != fmi2False && info.newDiscreteStatesNeeded != fmi2True) ||
        (info.valuesOfContinuousStatesChanged != fmi2False && info.valuesOfContinuousStatesChanged != fmi2True))
        finding(W(fc), "bad event info", "fmi2NewDiscreteStates: terminate %d, nominals changed %d, time event %d, "
                "needed %d, values changed %d", info.terminateSimulation, info.nominalsOfContinuousStatesChanged,
                info.nextEventTimeDefined, info.newDiscreteStatesNeeded, info.valuesOfContinuousStatesChanged);
    return info.newDiscreteStatesNeeded == fmi2True;
}

/* The event iteration, then Continuous-Time Mode; an iteration that does not end is a finding. */
static void event_iteration(fuzz_case *fc, instance *in)
{
    int n = 0;
    while (in->phase == EVENT_MODE && new_discrete_states(fc, in))
        if (++n == 100) {
            finding(W(fc), "endless event iteration", "fmi2NewDiscreteStates still needs new discrete states after "
                    "%d calls", n);
            return;
        }
    if (in->phase == EVENT_MODE) enter_continuous_time_mode(fc, in);
}

static fmi2Status set_time(fuzz_case *fc, instance *in, double t)
{
    call k;
    fmi2Status s;
    int expectation = in_phase(in, EVENT_MODE | CONTINUOUS_TIME);
    if (expectation == EITHER && in->phase != UNKNOWN) expectation = isfinite(t) ? MUST_OK : MUST_FAIL;
    begin(W(fc), &k, "fmi2SetTime", "%c, %.17g", in->label, t);
    s = end(&k, F.setTime(in->c, t), expectation);
    after(in, s);
    if (s == fmi2OK) in->time = t;
    return s;
}

/* The phases in which the state, its derivatives and its nominals may be read. */
#define ME_READABLE (INITIALIZATION | EVENT_MODE | CONTINUOUS_TIME | TERMINATED | ERROR_STATE)

/* An array length the call must accept (nx) or refuse (any other). */
static size_t some_length(fuzz_case *fc)
{
    return chance(&fc->r, 0.85) ? M.nx : chance(&fc->r, 0.5) ? M.nx + 1 : (M.nx > 0 ? M.nx - 1 : 1);
}

static fmi2Status get_continuous_states(fuzz_case *fc, instance *in, double *x, size_t n)
{
    call k;
    fmi2Status s;
    int expectation = in_phase(in, ME_READABLE);
    if (expectation == EITHER && in->phase != UNKNOWN) expectation = n == M.nx && (x || n == 0) ? MUST_OK : MUST_FAIL;
    begin(W(fc), &k, "fmi2GetContinuousStates", "%c, nx = %lu%s", in->label, (unsigned long)n, x ? "" : ", NULL");
    s = end(&k, F.getContinuousStates(in->c, x, n), expectation);
    after(in, s);
    return s;
}

/* Sets x (n values) and reads it back: what was set is what is read. */
static fmi2Status set_continuous_states(fuzz_case *fc, instance *in, const double *x, size_t n)
{
    call k;
    fmi2Status s;
    size_t i;
    int expectation = in_phase(in, CONTINUOUS_TIME), finite = 1;
    double *back;
    for (i = 0; x && i < n; i++) finite &= isfinite(x[i]) != 0;
    if (expectation == EITHER && in->phase != UNKNOWN)
        expectation = n == M.nx && finite && (x || n == 0) ? MUST_OK : MUST_FAIL;
    begin(W(fc), &k, "fmi2SetContinuousStates", "%c, nx = %lu%s", in->label, (unsigned long)n,
          !x ? ", NULL" : finite ? "" : ", not all finite");
    s = end(&k, F.setContinuousStates(in->c, x, n), expectation);
    after(in, s);
    if (s != fmi2OK || !x || !(back = (double *)malloc((M.nx + 1) * sizeof(double)))) return s;
    if (get_continuous_states(fc, in, back, M.nx) == fmi2OK && memcmp(back, x, M.nx * sizeof(double)) != 0)
        finding(W(fc), "states do not round-trip", "fmi2GetContinuousStates does not give back what "
                "fmi2SetContinuousStates set");
    free(back);
    return s;
}

/* The derivatives, twice: at one state they are the same bits, and finite when the call says fmi2OK. */
static fmi2Status get_derivatives(fuzz_case *fc, instance *in, double *dx, size_t n)
{
    call k;
    fmi2Status s, again;
    size_t i;
    double *second;
    int expectation = in_phase(in, ME_READABLE);
    if (expectation == EITHER && in->phase != UNKNOWN && n != M.nx) expectation = MUST_FAIL;
    begin(W(fc), &k, "fmi2GetDerivatives", "%c, nx = %lu", in->label, (unsigned long)n);
    s = end(&k, F.getDerivatives(in->c, dx, n), expectation);
    after(in, s);
    if (s != fmi2OK) return s;
    for (i = 0; i < n; i++)
        if (!isfinite(dx[i])) {
            finding(W(fc), "non-finite output", "fmi2GetDerivatives returned fmi2OK with dx[%lu] = %g",
                    (unsigned long)i, dx[i]);
            return s;
        }
    if (!(second = (double *)malloc((n + 1) * sizeof(double)))) return s;
    begin(W(fc), &k, "fmi2GetDerivatives", "%c, again at the same state", in->label);
    again = end(&k, F.getDerivatives(in->c, second, n), MUST_OK);
    after(in, again);
    if (again == fmi2OK && memcmp(second, dx, n * sizeof(double)) != 0)
        finding(W(fc), "derivatives not repeatable", "fmi2GetDerivatives gave other values at the same state");
    free(second);
    return s;
}

/* Returns 1 when the FMU asks for a step event. */
static int completed_integrator_step(fuzz_case *fc, instance *in)
{
    call k;
    fmi2Status s;
    fmi2Boolean enter = fmi2False, terminate = fmi2True;
    begin(W(fc), &k, "fmi2CompletedIntegratorStep", "%c", in->label);
    s = end(&k, F.completedIntegratorStep(in->c, fmi2True, &enter, &terminate),
            in_phase(in, CONTINUOUS_TIME) == EITHER ? MUST_OK : MUST_FAIL);
    after(in, s);
    if (s != fmi2OK) return 0;
    if (terminate != fmi2False)
        finding(W(fc), "bad event info", "fmi2CompletedIntegratorStep asks to terminate the simulation");
    return enter == fmi2True;
}

static void nominals_and_indicators(fuzz_case *fc, instance *in)
{
    call k;
    fmi2Status s;
    size_t n = some_length(fc), i;
    double *values = (double *)calloc(M.nx + 2, sizeof(double));
    int expectation = in_phase(in, INSTANTIATED | ME_READABLE);
    if (!values) return;
    if (expectation == EITHER && in->phase != UNKNOWN) expectation = n == M.nx ? MUST_OK : MUST_FAIL;
    begin(W(fc), &k, "fmi2GetNominalsOfContinuousStates", "%c, nx = %lu", in->label, (unsigned long)n);
    s = end(&k, F.getNominalsOfContinuousStates(in->c, values, n), expectation);
    after(in, s);
    for (i = 0; s == fmi2OK && i < n; i++)
        if (!(values[i] > 0.0)) finding(W(fc), "bad nominal", "the nominal of state %lu is %g", (unsigned long)i,
                                        values[i]);
    n = chance(&fc->r, 0.7) ? 0 : 1 + below(&fc->r, 3);
    expectation = in_phase(in, ME_READABLE);
    if (expectation == EITHER && in->phase != UNKNOWN) expectation = n == 0 ? MUST_OK : MUST_FAIL;
    begin(W(fc), &k, "fmi2GetEventIndicators", "%c, ni = %lu", in->label, (unsigned long)n);
    s = end(&k, F.getEventIndicators(in->c, n ? values : NULL, n), expectation);
    after(in, s);
    free(values);
}

/* One explicit Euler step of h, as a master's solver takes it, with the step event the FMU may ask for. */
static void euler_step(fuzz_case *fc, instance *in, double h)
{
    double *x = (double *)calloc(M.nx + 1, sizeof(double)), *dx = (double *)calloc(M.nx + 1, sizeof(double));
    size_t i;
    if (x && dx && get_continuous_states(fc, in, x, M.nx) == fmi2OK && get_derivatives(fc, in, dx, M.nx) == fmi2OK) {
        for (i = 0; i < M.nx; i++) x[i] += h * dx[i];
        if (set_time(fc, in, in->time + h) == fmi2OK && set_continuous_states(fc, in, x, M.nx) == fmi2OK &&
            completed_integrator_step(fc, in) && enter_event_mode(fc, in) == fmi2OK)
            event_iteration(fc, in);
    }
    free(x);
    free(dx);
}

/* A state perturbed, or not finite, or of the wrong length: fmi2SetContinuousStates judges it. */
static void random_states(fuzz_case *fc, instance *in)
{
    const size_t n = some_length(fc);
    double *x = (double *)calloc(M.nx + 2, sizeof(double));
    size_t i;
    if (!x) return;
    if (get_continuous_states(fc, in, x, M.nx) == fmi2OK || in->phase != ERROR_STATE) {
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
    fmi2Status s;
    double value = 0.0, x[1] = {0.0};
    fmi2Boolean flag;
    fmi2EventInfo info;
    const fmi2ValueReference vr = M.v[0].vr;
    const fmi2Integer order = 1;
    const unsigned which = below(&fc->r, 4);
    if (in->me) {
        static const char *const names[] = {"fmi2DoStep", "fmi2GetRealStatus", "fmi2SetRealInputDerivatives",
                                            "fmi2CancelStep"};
        begin(W(fc), &k, names[which], "%c, a Model Exchange instance", in->label);
        switch (which) {
        case 0: s = F.doStep(in->c, in->time, M.default_step, fmi2False); break;
        case 1: s = F.getRealStatus(in->c, fmi2LastSuccessfulTime, &value); break;
        case 2: s = F.setRealInputDerivatives(in->c, &vr, 1, &order, &value); break;
        default: s = F.cancelStep(in->c); break;
        }
    } else {
        static const char *const names[] = {"fmi2GetDerivatives", "fmi2EnterEventMode", "fmi2NewDiscreteStates",
                                            "fmi2CompletedIntegratorStep"};
        begin(W(fc), &k, names[which], "%c, a Co-Simulation instance", in->label);
        switch (which) {
        case 0: s = F.getDerivatives(in->c, x, 0); break;
        case 1: s = F.enterEventMode(in->c); break;
        case 2: s = F.newDiscreteStates(in->c, &info); break;
        default: s = F.completedIntegratorStep(in->c, fmi2True, &flag, &flag); break;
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
    SEQUENCE, CORRUPT, ROUND_TRIP, FOREIGN, EXTREME_TIME, SETTINGS, MANY, MODEL_EXCHANGE, N_SCENARIOS
} scenario;

static const char *const scenario_names[] = {"sequence", "corrupt", "round_trip", "foreign", "extreme_time",
                                             "settings", "many", "model_exchange"};
static unsigned max_instances = 100;

static scenario pick_scenario(rng *r, unsigned long index)
{
    static const unsigned weights[N_SCENARIOS] = {30, 25, 12, 6, 10, 14, 3, 25};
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
    size_t capacity = 0, i;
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
            if (M.n == capacity) {
                capacity = capacity ? 2 * capacity : 64;
                M.v = (variable *)realloc(M.v, capacity * sizeof(variable));
                if (!M.v) setup_error("out of memory");
            }
            M.v[M.n++] = v;
            if (v.vr > max_vr) max_vr = v.vr;
        }
    }
    fclose(file);
    if (!M.n || !M.guid[0] || !(M.default_step > 0.0))
        setup_error("%s lacks the guid, default_step or variables", path);
    M.reals = (fmi2ValueReference *)calloc(M.n, sizeof(fmi2ValueReference));
    M.outputs = (fmi2ValueReference *)calloc(M.n, sizeof(fmi2ValueReference));
    M.output_exact = (int *)calloc(M.n, sizeof(int));
    M.inputs = (size_t *)calloc(M.n, sizeof(size_t));
    M.parameters = (size_t *)calloc(M.n, sizeof(size_t));
    if (!M.reals || !M.outputs || !M.output_exact || !M.inputs || !M.parameters) setup_error("out of memory");
    M.seed = M.solver = M.max_step = M.rtol = M.atol = -1;
    for (i = 0; i < M.n; i++) {
        const variable *v = &M.v[i];
        if (v->type == 'R' && !v->derivative) M.reals[M.n_reals++] = v->vr; /* the values a state holds */
        if (v->type == 'R' && v->causality == OUTPUT) {
            M.output_exact[M.n_outputs] = v->exact;
            M.outputs[M.n_outputs++] = v->vr;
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
    if (!(a = add_instance(&fc))) setup_error("fmi2Instantiate failed");
    {
        call c;
        size_t size = 0;
        fmi2FMUstate s = NULL;
        uint64_t checksum;
        begin(w, &c, "fmi2SetupExperiment", "A, 1234.5, stop 98765.25");
        end(&c, F.setupExperiment(a->c, fmi2False, 0.0, 1234.5, fmi2True, 98765.25), MUST_OK);
        for (i = 0; i < M.n; i++) {
            variable *v = &M.v[i];
            if (!settable(v, INSTANTIATED)) continue;
            if (v->type == 'R')
                set_one(&fc, a, v, probe_value(v, i));
            else if (v->type == 'I')
                set_one(&fc, a, v, 700001.0 + (double)i);
        }
        begin(w, &c, "fmi2GetFMUstate", "A");
        end(&c, F.getFMUstate(a->c, &s), MUST_OK);
        begin(w, &c, "fmi2SerializedFMUstateSize", "A");
        end(&c, F.serializedFMUstateSize(a->c, s, &size), MUST_OK);
        if (size <= SERIAL_HEADER + CLOCK_SIZE + 8) setup_error("a serialized state of %lu bytes", (unsigned long)size);
        bytes = (unsigned char *)malloc(size);
        if (!bytes) setup_error("out of memory");
        begin(w, &c, "fmi2SerializeFMUstate", "A");
        end(&c, F.serializeFMUstate(a->c, s, (fmi2Byte *)bytes, size), MUST_OK);
        if (read_double(bytes, SERIAL_HEADER + CLOCK_TIME) != 1234.5 ||
            read_double(bytes, SERIAL_HEADER + CLOCK_STOP) != 98765.25 ||
            read_double(bytes, SERIAL_HEADER + CLOCK_LAST_SUCCESSFUL) != 1234.5 ||
            read_int(bytes, SERIAL_HEADER + CLOCK_STOP_DEFINED) != 1 ||
            read_int(bytes, SERIAL_HEADER + CLOCK_PHASE) != INSTANTIATED)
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
        begin(w, &c, "fmi2FreeFMUstate", "A");
        end(&c, F.freeFMUstate(a->c, &s), MUST_OK);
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
            for (j = 0; j < M.n_reals && M.reals[j] != v->vr; j++) continue;
            if (j < M.n_reals && r->values[j] != 0.0) v->offset = only_place(bytes, M.state_size, &r->values[j], 8);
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
    if ((missing = fmi2_api_load(library, &F)) != NULL) setup_error("the binary does not export %s", missing);

    n_workers = replay ? 1 : threads;
    workers = (worker *)calloc((size_t)n_workers, sizeof(worker));
    if (!workers) setup_error("out of memory");
    for (i = 0; i < n_workers; i++) {
        worker *w = &workers[i];
        w->id = i;
        w->echo = echo;
        pthread_mutex_init(&w->lock, NULL);
        w->callbacks.logger = logger;
        w->callbacks.allocateMemory = calloc;
        w->callbacks.freeMemory = free;
        w->callbacks.componentEnvironment = w;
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
